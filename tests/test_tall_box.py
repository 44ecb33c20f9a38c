"""The tall boxes reached (issue 15): boxes (60, 30) and (50, 40) cm from the learned 60 cm jump (simulation), within
the paper's counts (4 and 5 trials), with no bad landing; trial 1 is the skill's correction on the box's TO reference."""

import warnings

import pytest

from jumpilc_core import experiments

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


@pytest.fixture(scope="module")
def skills(tmp_path_factory):
    d = tmp_path_factory.mktemp("skills")
    experiments.simple_skill(d, "fwd60")
    return d


@pytest.mark.parametrize("name", ["box (60, 30) cm", "box (50, 40) cm"])
def test_a_tall_box_is_reached_from_the_60_cm_jump_within_the_papers_count(skills, name):
    task = next(t for t in experiments.TABLE2_TASKS if t.name == name)
    row = experiments.task_run(skills, task, "skill", max_trials=task.paper_from_skill)
    assert row["reached_at"] is not None, row["final_cm_cm_deg"]
    assert row["bad_landings"] == 0 and not row["crash_trials"]
    final = row["errors"][row["reached_at"] - 1]
    assert abs(final[0]) <= 1.0 and abs(final[1]) <= 2.0 and abs(final[2]) <= 2.0
