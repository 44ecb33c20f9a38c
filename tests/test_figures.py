"""The figure style and the story figures (issue 18): one colour per method and source, the paper's values and
the bad-landing / crash marks drawn where the rows say, the trials a story shows, the rear-force figure."""

import numpy as np
import pytest

from jumpilc_core import experiments, viz
from jumpilc_core.io.trial_log import TrialLog


@pytest.fixture
def captured(monkeypatch):
    """The figures the plot functions would save (nothing written)."""
    figs = []

    def keep(fig, path_png, pdf=True):
        figs.append(fig)
        return path_png

    import importlib
    import pkgutil

    for m in pkgutil.iter_modules(viz.__path__):
        mod = importlib.import_module(f"jumpilc_core.viz.{m.name}")
        if hasattr(mod, "save_figure"):
            monkeypatch.setattr(mod, "save_figure", keep)
    return figs


def test_every_method_and_source_has_one_fixed_colour():
    for m in (*experiments.TABLE1_METHODS, "SRB-MPC"):
        assert viz.STYLE.color(m) == viz.STYLE.method[m]
    assert viz.STYLE.color("paper surrogate (simulation), from the skill") == viz.STYLE.source["paper surrogate"]
    assert viz.STYLE.color("paper") == viz.STYLE.source["paper"]
    assert viz.STYLE.color("simulation (nominal A1)") == viz.STYLE.source["simulation"]
    assert viz.STYLE.color("forward 50 cm", 1) == viz.STYLE.series[1]  # neither: the series cycle
    shades = viz.STYLE.trial_shades(5)
    assert len(shades) == 5 and sum(shades[0][:3]) > sum(shades[-1][:3])  # early trials lighter
    with pytest.raises(TypeError):
        viz.STYLE.method["proposed ILC"] = "#000000"  # read-only


def _points(ax, marker):
    return {(float(x), float(y)) for line in ax.get_lines() if line.get_marker() == marker
            for x, y in zip(line.get_xdata(), line.get_ydata())}


def test_table2_curves_mark_the_papers_count_bad_landings_and_crashes(captured):
    errs = [[-3.0, 1.0, 5.0], [-1.5, 0.5, 3.0], [-0.5, 0.2, 1.0]]
    rows = [{"task": "box (50, 20) cm", "paper_from_skill": 9,
             "from_skill": {"errors": errs, "bad_landing_trials": [2], "crash_trials": [1]}},
            {"task": "forward 50 cm", "paper_from_skill": None, "from_skill": {"errors": errs}}]
    viz.plot_table2_learning(rows, "from_skill", "x.png", "t", stage_bounds=())
    ax = captured[0].axes[0]  # e_x
    assert (9.0, 0.0) in _points(ax, "D")  # the paper reached box (50, 20) cm at trial 9
    assert len(_points(ax, "D")) == 1  # not for a task the paper did not reach
    assert (2.0, -1.5) in _points(ax, "x") and (1.0, -3.0) in _points(ax, "s")
    names = [t.get_text() for t in captured[0].legends[0].get_texts()]
    assert any("bad landing" in n for n in names) and any("crash" in n for n in names)
    assert any("paper: reached" in n for n in names)


def test_table1_curves_show_the_papers_unsigned_errors_as_plus_minus(captured):
    errs = [[-2.0, 1.0, 3.0]] * 5
    viz.plot_learning_errors({"proposed ILC": errs}, "x.png", paper={"proposed ILC": {1: [16.0, 18.0, 3.0],
                                                                                        5: [1.5, 2.0, 26.0]}})
    ax_x, _, ax_th = captured[0].axes[:3]
    # our |e_x| <= 2 cm sets the axis at 3 tolerances (3 cm): the paper's 16 cm sits clipped at its edge
    assert {(5.0, 1.5), (5.0, -1.5), (1.0, 3.0), (1.0, -3.0)} <= _points(ax_x, "D")
    assert {(1.0, 3.0), (1.0, -3.0), (5.0, 6.0), (5.0, -6.0)} <= _points(ax_th, "D")  # 26 deg clipped at 6
    names = [t.get_text() for t in captured[0].legends[0].get_texts()]
    assert any("paper: ±|e|" in n and "clipped" in n for n in names)


@pytest.mark.parametrize("n, reached, want", [(8, 8, [1, 4, 8]), (20, None, [1, 10, 20]), (6, 3, [1, 2, 3]),
                                              (1, 1, [1]), (2, None, [1, 2])])
def test_a_story_shows_the_first_a_middle_and_the_reached_or_last_trial(n, reached, want):
    assert viz.story_trials(n, reached) == want


def _log(scale: float) -> TrialLog:
    """A synthetic log: rear command (40, 200) N * scale until 0.6 s, measured = commanded (split over two feet)."""
    import dataclasses

    t = np.arange(0.0, 1.0, 0.001)
    n = len(t)
    shapes = {"t": (n,), "base_pos": (n, 3), "base_quat": (n, 4), "base_linvel": (n, 3), "base_angvel": (n, 3),
              "foot_force": (n, 4, 3), "u": (n, 4)}
    fields = {f.name: np.zeros(shapes.get(f.name, (n, 12) if f.name.startswith(("q", "tau", "volt")) else (n,)))
              for f in dataclasses.fields(TrialLog) if f.name != "meta"}
    fields["t"], fields["phase"], fields["crash"] = t, np.where(t < 0.6, 1, 2), np.zeros(n, bool)
    fields["u"][t < 0.6, 2], fields["u"][t < 0.6, 3] = 40.0 * scale, 200.0 * scale
    for foot in (2, 3):
        fields["foot_force"][:, foot, 0] = fields["u"][:, 2] / 2
        fields["foot_force"][:, foot, 2] = fields["u"][:, 3] / 2
    return TrialLog(**fields, meta={"takeoff_t": 0.6})


def test_rear_forces_figure_draws_command_measurement_and_the_friction_cone(captured):
    logs = {1: _log(0.8), 2: _log(1.0)}
    viz.plot_rear_forces(logs, "x.png", "t", mu=0.6)
    ax_x, ax_z = captured[0].axes[:2]
    ys = [line.get_ydata() for line in ax_z.get_lines()]
    assert any(np.isclose(np.max(y), 200.0) for y in ys) and any(np.isclose(np.max(y), 160.0) for y in ys)
    cone = [line for line in ax_x.get_lines() if line.get_linestyle() == ":"]
    assert len(cone) == 2 and np.isclose(np.max(cone[0].get_ydata()), 0.6 * 200.0)


def test_the_torque_speed_figure_draws_the_motor_envelope_and_each_trials_stance_path(captured):
    """The envelope is the motor model's (torque limit, then (V - sigma qd) / rho); each trial adds its applied
    (solid) and commanded (dotted) stance path, nothing after take-off."""
    from jumpilc_core.model import robot

    p = robot.RobotParams.default()
    log = _log(1.0)
    log.qd[:, 8] = np.linspace(0.0, 20.0, len(log.t))
    log.tau_cmd[:, 8] = 30.0
    log.tau_applied[:, 8] = np.minimum(30.0, (p.battery_voltage - p.sigma_kind[2] * log.qd[:, 8]) / p.rho_kind[2])
    viz.plot_torque_speed({"trial 1": log}, "x.png", "t", motors=((8, "rear calf"),))
    ax = captured[0].axes[0]
    env = ax.get_lines()[0]
    qd, hi = env.get_xdata(), env.get_ydata()
    want = np.minimum(p.torque_limit[2], (p.battery_voltage - p.sigma_kind[2] * qd) / p.rho_kind[2])
    np.testing.assert_allclose(hi, want)
    solid = [ln for ln in ax.get_lines()[2:] if ln.get_linestyle() == "-"]
    dotted = [ln for ln in ax.get_lines()[2:] if ln.get_linestyle() == ":"]
    assert len(solid) == len(dotted) == 1
    assert solid[0].get_xdata().max() <= log.qd[log.t <= 0.6, 8].max() + 1e-9  # the stance only
    assert np.allclose(dotted[0].get_ydata(), 30.0)


def test_a_png_with_the_same_pixels_is_not_rewritten(tmp_path):
    """A committed figure changes only when its pixels do: the same pixels in other PNG bytes (another encoder) stay."""
    from PIL import Image

    from jumpilc_core.viz import style

    fig, ax = style.figure(1, 1)
    path = tmp_path / "f.png"
    style.save_figure(fig, path, pdf=False)
    Image.open(path).save(path, compress_level=1)  # the same pixels, other bytes
    other = path.read_bytes()
    style.save_figure(fig, path, pdf=False)
    assert path.read_bytes() == other
    ax[0, 0].plot([0, 1], [0, 1])
    style.save_figure(fig, path, pdf=False)
    assert path.read_bytes() != other
