"""The tuning set (issue 13, fix 5): disjoint from the tables, its criterion, and the code's defaults are its choice."""

import json
from pathlib import Path

import pytest

from jumpilc_core import experiments
from jumpilc_core.experiments import tuning, tuning_set

ROOT = Path(__file__).resolve().parents[1]


def _table_targets():
    """(x, z) of every Table I and Table II task, m."""
    t1 = {(0.6, 0.0)}  # Table I: forward 60 cm (soft, hard, payload)
    t2 = {(t.x, t.z) for t in experiments.TABLE2_TASKS}
    return t1 | t2


def test_the_tuning_set_is_disjoint_from_every_table_task():
    tables = _table_targets()
    assert len(tables) == 6
    for t in tuning_set.TUNING_TASKS:
        assert all(abs(t.x - x) > 1e-9 or abs(t.z - z) > 1e-9 for x, z in tables), t.name
    for name, (x, z) in {**tuning_set.TUNING_REFERENCES, **tuning_set.LAB_TUNING_REFERENCES}.items():
        assert (x, z) not in tables and (ROOT / "data" / "references" / f"{name}.npz").exists()
    table_inputs = {"lab_fwd40", "lab_fwd60", "lab_box60x20"}  # the lab's files the tables start from (issue 41)
    assert not {t.reference for t in tuning_set.TUNING_TASKS} & table_inputs
    assert {t.reference for t in tuning_set.BASELINE_TASKS} <= set(tuning_set.TUNING_REFERENCES)


def test_the_tuning_sets_gap_plant_is_no_tables_plant():
    from jumpilc_core.sim import surrogate

    gaps = {t.plant for t in tuning_set.TUNING_TASKS} - {"nominal"}
    assert gaps == {"tuning"}  # the tables' surrogates are "mild" and "paper"
    for t in tuning_set.TUNING_TASKS:
        plant = tuning_set._plant(t)
        if t.plant == "nominal":
            assert plant.motor_torque_scale == 1.0 and plant.latency_steps == 0, t.name
        else:
            assert plant.ground == surrogate.level(t.plant).ground and plant.gear_efficiency < 1.0, t.name
        assert len(plant.boxes) == (t.z > 0), t.name


def test_the_criterion_counts_unreached_and_bad_trials_and_ties_keep_the_first():
    rows = [{"bad_landing": False, "crashed": False}] * 4
    assert tuning.run_cost({"reached_at_trial": 4, "trials": rows}, 10) == 4
    bad = rows[:2] + [{"bad_landing": True, "crashed": False}, {"bad_landing": False, "crashed": True}]
    assert tuning.run_cost({"reached_at_trial": None, "trials": bad}, 10) == 10 + 5 + 2 * 3
    a, b = {"cost": 7, "changes": {"qu": 1}}, {"cost": 7, "changes": {"qu": 2}}
    assert tuning.choose([a, b]) is a and tuning.choose([{"cost": 9}, b])["changes"]["qu"] == 2


def test_the_codes_tuned_values_are_the_ones_the_study_chose():
    path = ROOT / "figures" / "tuning.json"
    assert path.exists(), "figures/tuning.json is missing: make figures (notebook 00_tuning, then jumpilc report)"
    chosen = json.loads(path.read_text())["chosen"]
    now = tuning.current_defaults()
    groups = ("controller", "ilc", "paper_transfer", "pd_ilc", "mpc")
    assert set(chosen) == set(groups), "figures/tuning.json predates the paper transfer's study"
    assert chosen["ilc"]["transfer"] == now["ilc"]["transfer"]
    for group in groups:
        for k, v in chosen[group].items():
            want = v if isinstance(v, str) else pytest.approx(v)
            assert now[group][k] == want, f"{group}.{k}: code {now[group][k]}, study chose {v}"


def test_the_tuning_set_has_runs_from_a_jump_learned_on_its_gap_plant():
    """Table II's surrogate rows start from the 40 cm jump learned on the surrogate; the tuning set has that kind too."""
    starts = {t.start for t in tuning_set.TUNING_TASKS}
    assert starts == set(tuning_set.START_TEXT) == {"skill", "reference", "plant_skill"}
    plant_skill = [t for t in tuning_set.TUNING_TASKS if t.start == "plant_skill"]
    assert plant_skill and all(t.plant != "nominal" for t in plant_skill)
    assert any(t.z > 0 for t in plant_skill) and any(t.z == 0 for t in plant_skill)


def test_every_candidates_folder_name_is_short_and_names_every_tuned_field_once():
    """A candidate's folder (tuning._slug) stays within the file system's 255 characters for the longest value of
    every candidate list, and every tuned field has its own short name (no two fields share one)."""
    from jumpilc_core.experiments import tuning, tuning_set

    fields = (*tuning_set.CONTROLLER_CANDIDATES, *tuning_set.TUNED_ILC_FIELDS, "skill_qu")
    assert set(tuning.SLUG_KEYS) == set(fields) and len(set(tuning.SLUG_KEYS.values())) == len(fields)
    cands = {**tuning_set.CONTROLLER_CANDIDATES, **tuning_set.TRANSFER_CANDIDATES, **tuning_set.STAGE_CANDIDATES,
             "qu": tuning_set.QU_CANDIDATES, **tuning_set.ILC_CANDIDATES}
    longest = {k: max(v, key=lambda x: len(tuning.text(x))) for k, v in cands.items()}
    assert len(tuning._slug(longest)) < 255


def test_the_baselines_studies_run_on_the_controller_the_ilc_study_chose(monkeypatch, tmp_path):
    """Issue 15, fifteenth session: the PD-type ILC's and the SRB-MPC's studies ran on the code's controller, so a
    pass of make tuning that moved the controller's values chose their gains for the controller it had replaced."""
    from jumpilc_core import control

    lead = next(v for v in tuning_set.CONTROLLER_CANDIDATES["swing_lead"] if v != control.ControllerConfig().swing_lead)
    chosen = control.ControllerConfig(swing_lead=lead)
    monkeypatch.setattr(tuning, "ilc_study", lambda *a, **k: {"chosen": {"swing_lead": lead}, "rows": []})
    monkeypatch.setattr(tuning, "paper_transfer_study", lambda *a, **k: {"chosen": {}, "rows": []})
    seen = {}

    class Dispatched(Exception):
        pass

    def run_tasks(job, args, workers, scheduler):
        seen[job.__name__] = {a[-1] for a in args}  # the controller each run is given
        raise Dispatched

    from jumpilc_core.experiments import runner

    monkeypatch.setattr(runner, "run_tasks", run_tasks)
    with pytest.raises(Dispatched):
        tuning.study(tmp_path)
    assert seen["_pd_job"] == {chosen}
    with pytest.raises(Dispatched):
        tuning.mpc_study(tmp_path, controller=chosen)
    assert seen["_mpc_job"] == {chosen}
    assert f"lead{tuning.text(lead)}_" in tuning._controller_folder(chosen)  # its runs do not resume another's


def test_a_plant_copy_moves_trunk_mass_ground_and_friction_within_its_bounds_and_copy_0_is_the_plant():
    """The tuning study's noise is measured on seeded perturbed copies of its plants (studies/tuning_noise.py)."""
    import dataclasses

    nominal, gap = (tuning_set._plant(t) for t in (tuning_set.TUNING_TASKS[0], tuning_set.TUNING_TASKS[10]))
    assert gap.joint_friction > 0 and nominal.joint_friction == 0
    assert tuning_set.perturbed(nominal, 0) is nominal and tuning_set._plant(tuning_set.TUNING_TASKS[10], 0) == gap
    for copy in (1, 2, 3):
        p, g = tuning_set.perturbed(nominal, copy), tuning_set.perturbed(gap, copy)
        k_n, k_g = p.ground.stiffness / nominal.ground.stiffness, g.ground.stiffness / gap.ground.stiffness
        m_n = dict(p.robot.mass_scale)["trunk"]
        m_g = dict(g.robot.mass_scale)["trunk"] / dict(gap.robot.mass_scale)["trunk"]
        assert k_n == pytest.approx(k_g) and m_n == pytest.approx(m_g)  # one copy draws once for every plant
        assert 0 < abs(k_n - 1) <= tuning_set.PERTURBATION["ground_stiffness"]
        assert 0 < abs(m_n - 1) <= tuning_set.PERTURBATION["trunk_mass"]
        assert 0 < abs(g.joint_friction / gap.joint_friction - 1) <= tuning_set.PERTURBATION["joint_friction"]
        assert p.joint_friction == 0 and dataclasses.replace(p, robot=nominal.robot, ground=nominal.ground) == nominal
        assert dict(g.robot.com_shift) == dict(gap.robot.com_shift)  # only the three drawn values move
    assert tuning_set.perturbed(nominal, 1) != tuning_set.perturbed(nominal, 2)
    assert tuning._folder("o", {}, 0).name == tuning._slug({}) and tuning._folder("o", {}, 2).name.endswith("_copy2")


def test_a_candidate_replaces_the_codes_value_only_when_it_wins_by_more_than_the_margin():
    code, better, best = ({"cost": c, "changes": {"qu": q}} for c, q in ((60, 1), (57, 2), (55, 3)))
    assert tuning.choose([code, better, best], 0.0) is best
    assert tuning.choose([code, better], 3.0) is code  # by exactly the margin: kept
    assert tuning.choose([code, better, best], 3.0) is best and tuning.choose([code, best], 5.0) is code
    assert tuning.choose([best, code], 100.0) is best  # the code's value is never replaced by a worse one
    assert tuning_set.choice_margin(4) == pytest.approx(2 * tuning_set.choice_margin(1)) and tuning_set.choice_margin(1) > 0
