"""What a skill transfers to a new target (issue 15): the skill itself, or its correction on the target's TO reference."""

import dataclasses
import json
import warnings

import numpy as np
import pytest

from jumpilc_core import experiments, ilc, sim, to
from jumpilc_core.ilc import transfer
from jumpilc_core.io import files

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")
CORRECTION = ilc.ILCConfig(stages="goal", transfer="correction")


@pytest.fixture(scope="module")
def skill40(tmp_path_factory):
    """The forward 40 cm jump learned from its TO reference (simulation), exported as a skill."""
    return experiments.simple_skill(tmp_path_factory.mktemp("skills"), "fwd40")


def test_the_correction_is_what_the_skill_learned_put_on_the_targets_reference(skill40, tmp_path):
    skill = ilc.Start.from_skill(skill40)
    source = transfer.skill_reference(skill)
    assert source.digest == json.loads(str(files.read_npz(skill40)["meta_json"]))["source"]["digest"]
    target = ilc.Target(0.5, 0.2)
    start, _, info = transfer.start_for(skill, target, tmp_path / "run", CORRECTION)
    assert info["transfer"] == "correction" and start.kind == "skill" and start.prior_log is None
    ref_t = ilc.Start.from_reference(experiments.REFERENCES / "box50x20.npz")
    assert info["target_reference"] == str(experiments.REFERENCES / "box50x20.npz")
    n_c = int(round(skill.command.t_contact / 1e-3))
    # forces: the target's reference plus the skill's own change of its reference's forces, sample by sample
    # (where that sum leaves the learner's force set, brought into it: test_a_transferred_force_profile_...)
    want_u = ref_t.command.u[:n_c] + (skill.command.u[:n_c] - source.command.u[:n_c])
    cfg = ilc.ILCConfig()
    inside = np.ones(n_c, bool)
    for i in (0, 2):
        inside &= (np.abs(want_u[:, i]) <= cfg.mu * want_u[:, i + 1]) | (want_u[:, i + 1] == 0)
        inside &= (want_u[:, i + 1] == 0) | ((want_u[:, i + 1] >= cfg.f_min) & (want_u[:, i + 1] <= cfg.f_max))
    assert inside.mean() > 0.5
    assert np.allclose(start.command.u[:n_c][inside], want_u[inside])
    got, stance = start.command.u[:n_c], ilc.Schedule.of(start.command).stance_mask()
    for i in (0, 2):  # and every stance sample within the force bounds and the friction cone (12 % were outside)
        on = stance[:, i + 1]
        assert np.all((got[on, i + 1] >= cfg.f_min) & (got[on, i + 1] <= cfg.f_max))
        assert np.all(np.abs(got[on, i]) <= cfg.mu * got[on, i + 1] + 1e-12)
    assert not np.allclose(start.command.u[:n_c], skill.command.u[:n_c])
    # joints: the skill's offset from its reference, on the target's reference (independent interpolation)
    t = start.command.t_ref[: n_c]
    for j in range(4):
        offset = np.interp(t, skill.command.t_ref, skill.command.q_ref[:, j]) - np.interp(t, source.command.t_ref,
                                                                                          source.command.q_ref[:, j])
        want_q = np.interp(t, ref_t.command.t_ref, ref_t.command.q_ref[:, j]) + offset
        assert np.allclose(start.command.q_ref[:n_c, j], want_q, atol=1e-9)
    assert np.array_equal(start.body_ref, ref_t.body_ref)
    assert start.source_target == ilc.Target(0.5, 0.2)
    # the run folder keeps it: a rerun reuses the file, another transfer into it is refused
    again, _, _ = transfer.start_for(skill, target, tmp_path / "run", CORRECTION)
    assert again.digest == start.digest
    with pytest.raises(FileExistsError, match="transfer.npz holds another transfer"):
        transfer.start_for(skill, ilc.Target(0.6, 0.1), tmp_path / "run", CORRECTION)


def test_a_transferred_force_profile_is_brought_into_the_learners_force_set():
    """Issue 15, thirteenth session: a correction on another jump's reference can leave the friction cone (the paper
    surrogate's forward 60 cm from its 40 cm jump: up to 21 N, and the update after trial 1 infeasible)."""
    from jumpilc_core.ilc.constraints import within_force_limits

    mask = np.array([[True, True, True, True], [False, False, True, True]])
    u = np.array([[50.0, 60.0, -10.0, 2.0],   # |f_x| > mu f_z; f_z below f_min
                  [9.0, 9.0, 100.0, 900.0]])  # swing front leg; f_z above f_max
    got = within_force_limits(u, mask, mu=0.6, f_min=5.0, f_max=500.0)
    np.testing.assert_allclose(got, [[36.0, 60.0, -3.0, 5.0], [0.0, 0.0, 100.0, 500.0]])
    inside = np.array([[10.0, 60.0, -1.0, 20.0], [0.0, 0.0, 3.0, 400.0]])
    np.testing.assert_array_equal(within_force_limits(inside, mask, 0.6, 5.0, 500.0), inside)


def test_the_skills_own_reference_transfers_the_skill_and_the_paper_transfer_is_the_skill(skill40, tmp_path):
    skill = ilc.Start.from_skill(skill40)
    cfg = ilc.ILCConfig(stages="goal", transfer="correction", qu=3e-6, skill_qu=1e-8)
    start, c, info = transfer.start_for(skill, ilc.Target(0.4), tmp_path / "own", cfg)
    assert start is skill and "skill's own" in info["reason"]  # same reference: the skill, with its prior
    assert c.qu == 1e-8  # learning from the skill's own command: its Q^u
    start, c, info = transfer.start_for(skill, ilc.Target(0.6), tmp_path / "paper",
                                            dataclasses.replace(cfg, transfer="skill"))
    assert start is skill and info == {"transfer": "skill"} and c.qu == 1e-8
    assert transfer.start_for(skill, ilc.Target(0.6), tmp_path / "corr", cfg)[1].qu == 3e-6
    assert transfer.start_for(skill, ilc.Target(0.6), tmp_path / "p2",
                                  dataclasses.replace(cfg, transfer="skill", skill_qu=None))[1].qu == 3e-6
    ref = ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz")
    assert transfer.start_for(ref, ilc.Target(0.6), tmp_path / "ref", cfg) == (ref, cfg, None)
    with pytest.raises(ValueError, match="transfer must be one of"):
        transfer._start_for(skill, ilc.Target(0.6), tmp_path / "bad", "both")
    with pytest.raises(ValueError, match="ILCConfig.transfer must be"):
        ilc.ILCConfig(transfer="both")
    assert ilc.ILCConfig().paper_literal().transfer == "skill"


def test_a_skill_whose_reference_changed_is_refused_naming_both_digests(skill40, tmp_path):
    z = dict(files.read_npz(skill40))
    meta = json.loads(str(z["meta_json"]))
    meta["source"] = {**meta["source"], "digest": "0000000000000000"}
    z["meta_json"] = np.array(files.to_json(meta))
    files.atomic_write_npz(tmp_path / "stale.npz", z)
    skill = dataclasses.replace(ilc.Start.from_skill(skill40), source=str(tmp_path / "stale.npz"))
    with pytest.raises(ValueError, match="digest '0000000000000000'.*relearn the skill"):
        transfer.start_for(skill, ilc.Target(0.5), tmp_path / "run", CORRECTION)


def test_a_target_the_to_cannot_solve_learns_from_the_skill_and_says_why(skill40, tmp_path, monkeypatch):
    solves = []

    def fail(*args, **kwargs):
        solves.append(args)
        raise RuntimeError("trajectory optimisation of box90x60 failed: Infeasible_Problem_Detected")

    monkeypatch.setattr(to, "reference", fail)
    monkeypatch.setattr(ilc.transfer, "SOLVED", tmp_path / "solved")
    skill = ilc.Start.from_skill(skill40)
    start, _, info = transfer.start_for(skill, ilc.Target(0.9, 0.6), tmp_path / "run", CORRECTION)
    assert start is skill and info["transfer"] == "skill" and "Infeasible_Problem_Detected" in info["reason"]
    # the failure is recorded with its digest: the next run falls back without solving again, and says where
    record = tmp_path / "solved" / "box90x60.failed.json"
    assert files.read_json(record)["digest"] and len(solves) == 1
    _, _, again = transfer.start_for(skill, ilc.Target(0.9, 0.6), tmp_path / "run2", CORRECTION)
    assert len(solves) == 1 and "Infeasible_Problem_Detected" in again["reason"] and str(record) in again["reason"]
    # a record of another digest (other code or robot) is not trusted: the TO is solved again
    files.atomic_write_json(record, {**files.read_json(record), "digest": "0000000000000000"})
    transfer.start_for(skill, ilc.Target(0.9, 0.6), tmp_path / "run3", CORRECTION)
    assert len(solves) == 2


def test_a_run_records_its_transfer_and_trial_1_runs_the_transferred_command(skill40, tmp_path):
    target = ilc.Target(0.5)
    cfg = ilc.ILCConfig(stages="goal", transfer="correction")
    sim.learn(ilc.Start.from_skill(skill40), target, tmp_path / "run", sim.plant_for(target), cfg, max_trials=1)
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["transfer"]["transfer"] == "correction" and config["ilc"]["transfer"] == "correction"
    start = ilc.Start.from_run(tmp_path / "run")
    transferred = ilc.Start.from_skill(tmp_path / "run" / "transfer.npz")
    assert start.digest == transferred.digest
    cmd1 = ilc.load_command(tmp_path / "run", 1)
    assert np.allclose(cmd1.u, transferred.command.u[: cmd1.u.shape[0]])
    # resuming with the same skill start learns on from the same transfer
    s = sim.learn(ilc.Start.from_skill(skill40), target, tmp_path / "run", sim.plant_for(target), cfg, max_trials=2)
    assert len(s["trials"]) >= 1


def test_a_skill_learned_from_a_skill_or_a_transfer_is_measured_against_the_reference_underneath(skill40, tmp_path):
    """A skill learned from a skill (e.g. the surrogate's, from the simulation's) or from a transfer has the TO
    reference underneath the chain as its own."""
    cfg = ilc.ILCConfig(stages="goal")
    sim.learn(ilc.Start.from_skill(skill40), ilc.Target(0.4), tmp_path / "again", sim.plant_for(ilc.Target(0.4)),
              cfg, max_trials=1)
    again = ilc.Start.from_skill(ilc.export_skill(tmp_path / "again", tmp_path / "again.npz"))
    assert transfer.skill_reference(again).digest == transfer.skill_reference(
        ilc.Start.from_skill(skill40)).digest
    sim.learn(ilc.Start.from_skill(skill40), ilc.Target(0.5), tmp_path / "t50", sim.plant_for(ilc.Target(0.5)),
              cfg, max_trials=1)
    t50 = ilc.Start.from_skill(ilc.export_skill(tmp_path / "t50", tmp_path / "t50.npz"))
    assert transfer.skill_reference(t50).source == str(experiments.REFERENCES / "fwd50.npz")


def test_a_skills_target_reference_is_planned_as_the_skills_own_was(skill40, tmp_path, monkeypatch):
    """A skill learned on a reference planned with a torque margin gets its targets' references planned with that
    margin (ilc.transfer.planned_with), solved under a name with their digest beside the code's own references."""
    monkeypatch.setattr(ilc.transfer, "SOLVED", tmp_path / "solved")
    m = 0.85 if to.TOConfig().torque_margin != 0.85 else 0.8  # a margin that is not the code's
    cfg = to.TOConfig(torque_margin=m)
    to.reference(0.4, 0.0, out=tmp_path / "fwd40.npz", config=cfg)
    ref40 = ilc.Start.from_reference(tmp_path / "fwd40.npz")
    assert transfer.planned_with(ref40) == cfg.for_robot()
    assert transfer.planned_with(ilc.Start.from_reference(experiments.REFERENCES / "fwd40.npz")) == \
        to.TOConfig().for_robot()
    path = transfer.target_reference(ilc.Target(0.45, 0.15), ref40.robot_params, cfg)
    assert path.parent == tmp_path / "solved" and path.name.startswith("box45x15_") and path.name != "box45x15.npz"
    planned = to.Reference.load(path)
    assert planned.meta["config"]["torque_margin"] == m
    assert abs(planned.motor_torque_voltage()[0]).max() <= m * ref40.robot_params.torque_limit[0] + 1e-6
    # the code's own TO finds the file of data/references
    assert transfer.target_reference(ilc.Target(0.45, 0.15), ref40.robot_params) == \
        experiments.REFERENCES / "box45x15.npz"
    # a transfer asks for its target's reference with the TO settings of the skill's own reference (here taken to
    # be the margin's)
    asked = []
    monkeypatch.setattr(ilc.transfer, "target_reference", lambda t, p, c=None: asked.append(c) or path)
    monkeypatch.setattr(ilc.transfer, "skill_reference", lambda skill: ref40)
    transfer.start_for(ilc.Start.from_skill(skill40), ilc.Target(0.45, 0.15), tmp_path / "run", CORRECTION)
    assert asked == [cfg.for_robot()]


def test_the_committed_cache_is_used_only_where_its_digest_is_current(skill40, tmp_path, monkeypatch):
    """Issue 40: a target's reference (or its TO's failure) is read from the committed cache (transfer.CACHE, make
    map-references) when its digest is the target's, so that a clean clone solves none of the map's; a file or record
    of another digest is not trusted: the TO is solved into build/references as before."""
    solves = []
    real = to.reference

    def counted(*args, **kwargs):
        solves.append(args)
        return real(*args, **kwargs)

    monkeypatch.setattr(to, "reference", counted)
    monkeypatch.setattr(ilc.transfer, "SOLVED", tmp_path / "solved")
    monkeypatch.setattr(ilc.transfer, "CACHE", tmp_path / "cache")
    params = ilc.Start.from_skill(skill40).robot_params
    target = ilc.Target(0.47, 0.12)
    cached = transfer.cache_reference(target, params, root=tmp_path / "cache")
    assert cached == tmp_path / "cache" / "box47x12.npz" and len(solves) == 1
    assert transfer.target_reference(target, params) == cached and len(solves) == 1  # read, not solved
    assert transfer.cache_reference(ilc.Target(0.5), params, root=tmp_path / "cache") == \
        experiments.REFERENCES / "fwd50.npz"  # a task's own reference is not copied into the cache
    # a cached file of another digest is not used: solved into build/references
    ref = to.Reference.load(cached)
    ref.meta["digest"] = "0" * 16
    ref.save(cached)
    assert transfer.target_reference(target, params) == tmp_path / "solved" / "box47x12.npz" and len(solves) == 2
    # a failure record of the target's digest in the cache: raised at once, naming the record
    digest = to.Reference.load(tmp_path / "solved" / "box47x12.npz").meta["digest"]
    record = tmp_path / "cache" / "box47x12.failed.json"
    files.atomic_write_json(record, {"digest": digest, "error": "trajectory optimisation of box47x12 failed: X"})
    with pytest.raises(RuntimeError, match="box47x12.failed.json"):
        transfer.target_reference(target, params)
    assert len(solves) == 2
