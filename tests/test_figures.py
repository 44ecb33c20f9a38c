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

    def keep(fig, path_png, pdf=True, dpi=None):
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


def test_table2_curves_mark_bad_landings_and_crashes_in_task_colours(captured):
    errs = [[-3.0, 1.0, 5.0], [-1.5, 0.5, 3.0], [-0.5, 0.2, 1.0]]
    rows = [{"task": "box (50, 20) cm", "paper_from_skill": 9,
             "from_skill": {"errors": errs, "bad_landing_trials": [2], "crash_trials": [1]}},
            {"task": "forward 50 cm", "paper_from_skill": None, "from_skill": {"errors": errs}}]
    viz.plot_table2_learning(rows, "from_skill", "x.png", "t", stage_bounds=())
    ax = captured[0].axes[0]  # e_x
    assert not _points(ax, "D")  # the paper's counts are in plot_table2_trials, not piled up on the curves
    assert (2.0, -1.5) in _points(ax, "x") and (1.0, -3.0) in _points(ax, "s")
    names = [t.get_text() for t in captured[0].legends[0].get_texts()]
    assert any("bad landing" in n for n in names) and any("crash" in n for n in names)
    runs = [line for line in ax.get_lines() if line.get_label() in ("box (50, 20) cm", "forward 50 cm")]
    assert [line.get_color() for line in runs] == list(viz.STYLE.task[:2])
    assert not set(viz.STYLE.task) & set(viz.STYLE.method.values())  # a task never takes a method's colour


def test_learning_curves_spell_out_our_stages_and_the_papers_beside_them(captured):
    from jumpilc_core.viz import learning

    viz.plot_learning_errors({"proposed ILC": [[1.0, 1.0, 1.0]] * 4}, "x.png", stage_bounds=(1, 3))
    fig = captured[0]
    assert not [t for ax in fig.axes for t in ax.texts if "Stage" in t.get_text()]  # no label on the panels
    names = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "stages, ours (I: 1, II: 2-3, III: 4-)" in names
    assert "stages, the paper's (I: 1-5, II: 6-10, III: 11-)" in names and learning.PAPER_STAGE_BOUNDS == (5, 10)
    xs = sorted({float(line.get_xdata()[0]) for line in fig.axes[0].get_lines() if line.get_linestyle() in (":", "-.")})
    assert xs == [1.5, 3.5, 5.5, 10.5]


def test_table2_bars_put_the_papers_count_beside_ours_and_mark_not_reached(captured):
    def row(task, tag, paper, ours, cap=20, scratch=True):
        return {"task": task, "tag": tag, "paper_from_scratch": paper[0], "paper_from_skill": paper[1], "max_trials": cap,
                "from_scratch": {"reached_at": ours[0]} if scratch else None, "from_skill": {"reached_at": ours[1]}}

    mild = [row("forward 50 cm", "Exp", (15, 3), (6, 1)), row("box (50, 20) cm", "Exp", (19, 9), (6, 3))]
    paper = [row("forward 50 cm", "Exp", (15, 3), (4, 2)), row("box (50, 20) cm", "Exp", (19, 9), (None, None),
                                                              scratch=True)]
    paper[1]["from_skill"] = None  # not run
    viz.plot_table2_trials({"mild surrogate": mild, "paper surrogate": paper}, "x.png", "t")
    fig = captured[0]
    scratch, skill = fig.axes[:2]
    bars = [(round(b.get_width()), b.get_facecolor()[:3]) for b in scratch.patches]
    import matplotlib.colors as mc

    rgb = lambda c: tuple(round(v, 3) for v in mc.to_rgb(c))  # noqa: E731
    got = [(w, tuple(round(v, 3) for v in c)) for w, c in bars]
    assert (15, rgb(viz.STYLE.source["paper"])) in got and (6, rgb(viz.STYLE.source["mild surrogate"])) in got
    assert (4, rgb(viz.STYLE.source["paper surrogate"])) in got
    hatched = [b for b in scratch.patches if b.get_hatch()]
    assert [round(b.get_width()) for b in hatched] == [20]  # box from scratch on the paper surrogate: not in 20
    texts = [t.get_text() for t in scratch.texts] + [t.get_text() for t in skill.texts]
    assert "not in 20" in texts and "not run" in texts and "19" in texts
    assert [t.get_text() for t in scratch.get_yticklabels()] == ["forward 50 cm [Exp]", "box (50, 20) cm [Exp]"]
    names = [t.get_text() for t in fig.legends[0].get_texts()]
    assert names[0].startswith("paper (its Table II") and "not reached within the trial cap" in names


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


def _map_rows():
    rows = []
    for ground, pay in (("hard", 0.0), ("K5000_D1000", 0.0), ("hard", 2.0)):
        for x in (30.0, 40.0, 50.0):
            rows.append({"x_cm": x, "z_cm": 0.0, "ground": ground, "payload_kg": pay, "max_trials": 10,
                         "reached_at": 3, "bad_landings": 0, "error": None})
    rows[1].update(reached_at=None)  # not reached
    rows[2].update(reached_at=None, error="QP failed")
    return rows


def test_the_map_tells_not_reached_from_qp_failed_and_names_grounds_for_a_reader(captured):
    from jumpilc_core.viz import grid, legibility

    viz.plot_generalisation_map(_map_rows(), "x.png", "t")
    fig = captured[0]
    ax = fig.axes[0]
    fills = {tuple(round(v, 3) for v in p.get_facecolor()[:3]) for p in ax.patches}
    import matplotlib.colors as mc

    assert {tuple(round(v, 3) for v in mc.to_rgb(c)) for c in (grid.NOT_REACHED, grid.QP_FAILED)} <= fills
    assert grid.NOT_REACHED != grid.QP_FAILED
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert "ground 5000 N/m, 1000 N·s/m, 0 kg" in labels and not any("K5000" in s for s in labels)
    assert legibility.check(fig) == []


def test_the_fixed_figures_are_legible(captured):
    """Table II bars, the goal-miss response (busy and empty) and the tuning map pass the legibility check."""
    from jumpilc_core.viz import legibility

    row = {"task": "box (50, 20) cm", "tag": "Exp", "paper_from_scratch": 19, "paper_from_skill": 9, "max_trials": 20,
           "from_scratch": {"reached_at": None}, "from_skill": {"reached_at": 3}, "from_skill_paper": {"reached_at": 4}}
    viz.plot_table2_trials({"ours (simulation)": [row, {**row, "task": "forward 50 cm"}]}, "x.png", "Table II")
    rng = np.random.default_rng(0)
    comps = {c: {"tolerance": t} for c, t in zip(("x", "z", "pitch"), (1.0, 2.0, 2.0))}
    moves = [{"asked": rng.normal(0, 0.03, 3).tolist(), "answered": rng.normal(0, 0.01, 3).tolist()} for _ in range(3)]
    viz.plot_response([{"task": "box (50, 40) cm", "start": "from the simple jump", "plant": "simulation",
                        "moves": moves, "stall": {"components": comps}}], "x.png", "misses")
    viz.plot_response([], "x.png", "misses (mild surrogate, simulation)")
    assert len(captured[-1].axes) == 1  # nothing to show: one panel that says so, not three empty ones
    assert all(not lab.get_text() or "-0.0" not in lab.get_text() for lab in captured[1].axes[0].get_xticklabels())
    runs = [{"task": f"task {j} from the 40 cm jump", "reached_at": j or None, "bad_landings": j % 2} for j in range(6)]
    study = {"chosen": {"qu": 1e-6}, "qu": [{"changes": {"qu": q}, "cost": 10 + i, "runs": runs}
                                            for i, q in enumerate((1e-6, 1e-5, 1e-7))]}
    viz.plot_tuning(study, "x.png", "ILC values on the tuning set (simulation)")
    viz.plot_framework("x.png")  # Fig. 2 and 3 stand-ins, drawn by code
    viz.plot_simple_to_complex("x.png")
    for fig in captured:
        assert legibility.check(fig) == [], fig.get_suptitle()


def test_findings_name_the_maps_grounds_for_a_reader():
    from jumpilc_core.report import findings

    env = {"K5000_D1000, payload 0 kg": {"reached_within": 6, "cells": 6, "within_trials": 10, "largest_x_cm_flat": 80,
                                         "largest_z_cm": 0, "bad_landing_cells": 0}}
    line, = findings.envelope_claims({"07_generalisation_map": {"envelope": env}})
    assert line.startswith("Generalisation map, ground 5000 N/m, 1000 N·s/m, payload 0 kg: 6 of 6") and "K5000" not in line


def test_table2_bars_draw_the_populations_median_and_iqr(captured):
    """Issue 44 (with issue 41's populations): a Table II run over seeded plant copies draws its copies' median and
    IQR over copy 0's bar, and the legend says what the whisker is; a single plant draws none."""
    from jumpilc_core.experiments import regimes
    from jumpilc_core.viz import legibility

    pop = regimes.population([{"reached_at": k, "trials_run": k or 20, "bad_landings": 0, "all_errors": []}
                              for k in (4, 5, 7, 9, None)], 20)
    row = {"task": "box (50, 20) cm", "tag": "Exp", "paper_from_scratch": 19, "paper_from_skill": 9, "max_trials": 20,
           "from_scratch": {"reached_at": 3}, "from_scratch_paper": {"reached_at": 10},
           "from_skill": {"reached_at": 5}, "from_skill_paper": {"reached_at": None},
           "population": {"from_skill": pop, "from_skill_paper": pop}}
    viz.plot_table2_trials({"ours (simulation)": [row]}, "x.png", "Table II (simulation)")
    fig = captured[-1]
    whiskers = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_label() == "_whisker"]
    assert len(whiskers) == 4  # two runs with copies: a line and a tick each
    assert any("median and IQR" in t.get_text() for leg in fig.legends for t in leg.get_texts())
    assert legibility.check(fig) == []
    viz.plot_table2_trials({"ours (simulation)": [{k: v for k, v in row.items() if k != "population"}]}, "x.png", "T")
    assert not [ln for ax in captured[-1].axes for ln in ax.get_lines() if ln.get_label() == "_whisker"]
