"""A tall box reached (issue 15): box (60, 30) cm from the learned 60 cm jump (simulation), no bad landing."""

import warnings

from jumpilc_core import experiments

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


def test_box_60_30_reached_from_the_60_cm_jump(tmp_path):
    task = next(t for t in experiments.TABLE2_TASKS if t.name == "box (60, 30) cm")
    experiments.simple_skill(tmp_path, "fwd60")
    row = experiments.task_run(tmp_path, task, "skill", max_trials=20)
    assert row["reached_at"] is not None, row["final_cm_cm_deg"]
    # trial 1 (the 60 cm jump itself) hits the box: counted as a crash trial; the reaching trial is clean
    assert row["bad_landings"] == 0 and row["reached_at"] not in row["crash_trials"]
    final = row["errors"][row["reached_at"] - 1]
    assert abs(final[0]) <= 1.0 and abs(final[1]) <= 2.0 and abs(final[2]) <= 2.0
