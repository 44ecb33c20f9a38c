"""Where the motors clip (jumpilc_core.analysis.saturation): the census counts a motor's command beyond what it gave, per phase."""

import numpy as np

from jumpilc_core.analysis import saturation
from jumpilc_core.io import trial_log
from jumpilc_core.ilc import Schedule


def _log(n: int, tau_cmd: np.ndarray, tau_applied: np.ndarray) -> trial_log.TrialLog:
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    zeros = np.zeros((n, 3))
    return trial_log.TrialLog.from_rows(np.arange(n) * 1e-3, zeros + [0, 0, 0.2], quat, zeros, zeros, np.zeros((n, 12)),
                                    np.zeros((n, 12)), np.zeros((n, 4, 3)), tau_cmd=tau_cmd, tau_applied=tau_applied)


def test_the_census_finds_the_rear_calves_clipped_in_the_push_and_nothing_else():
    sched = Schedule(n_dc=40, n_c=60, n=100)
    got = np.full((100, 12), 5.0)
    cmd = got + 0.3  # within the learner's threshold: not clipped (a latency-sized difference)
    cmd[45:60, [8, 11]] = got[45:60, [8, 11]] + 10.0  # the rear calves, in three quarters of the rear-only push
    cells = saturation.census(_log(100, cmd, got), sched)
    assert set(cells) == {f"all-leg {k}" for k in saturation.KINDS} | {"rear-only rear thigh", "rear-only rear calf"}
    assert cells["rear-only rear calf"]["clipped"] == 0.75
    assert abs(cells["rear-only rear calf"]["excess_nm"] - (0.75 * 10.0 + 0.25 * 0.3)) < 1e-9  # the push's mean
    others = [c for name, c in cells.items() if name != "rear-only rear calf"]
    assert all(c["clipped"] == 0.0 and abs(c["excess_nm"] - 0.3) < 1e-9 for c in others)
    line = saturation.push_line([{"k": 1, **cells}, {"k": 2, **cells}])
    assert line == "8 -> 8 N·m short on average (75 % -> 75 % flagged clipped)"


def test_the_qp_rows_at_their_torque_bound_are_summed_per_joint_kind_and_told_for_the_last_update():
    """qp_bound_rows: an update report's active_torque_rows (per motor) summed over each kind's two motors; push_line
    names the last update that has them, and says nothing of them for reports made before they were recorded."""
    from jumpilc_core.model import robot

    rep = {"active_torque_rows": {"RR_calf_joint": 48, "RL_calf_joint": 120, "FR_thigh_joint": 2}}
    got = saturation.qp_bound_rows(rep)
    assert got["rear calf"] == 168 and got["front thigh"] == 2 and got["rear thigh"] == 0 and got["front calf"] == 0
    assert set(got) == set(saturation.KINDS) and saturation.qp_bound_rows({}) is None
    assert all(robot.JOINT_NAMES[m].split("_")[1] == k.split()[1] for k, ms in saturation.KINDS.items() for m in ms)
    cell = {"clipped": 0.5, "excess_nm": 10.0}
    cells = {f"rear-only {k}": cell for k in ("rear thigh", "rear calf")}
    rows = [{"k": 1, **cells, "qp_at_bound": got}, {"k": 2, **cells, "qp_at_bound": None}]
    assert saturation.push_line(rows).endswith(", 168 of the QP's rear calf torque rows at their bound in the last update")
    assert "QP" not in saturation.push_line([{**r, "qp_at_bound": None} for r in rows])
