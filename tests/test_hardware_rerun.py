"""Issue 16: `hw next-trial` is idempotent and a killed call, rerun, gives the run an uninterrupted call gives."""

import json
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from jumpilc_core import cli, experiments, hardware, ilc, sim
from jumpilc_core.io import files, trial_log
from jumpilc_core.sim import surrogate

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")


class Killed(BaseException):
    """A kill: no handler of the code under test runs (it is not an Exception)."""


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """A run whose trial 1 was executed (surrogate, simulation) but not ingested: the folder and its two files."""
    run = tmp_path_factory.mktemp("hw") / "run"
    hardware.init(run, ilc.Start.from_reference(experiments.REFERENCES / "fwd40.npz"), ilc.Target(0.4))
    take, rlog = hardware.surrogate_run_trial(run, surrogate.level("ideal"))
    return run, take.relative_to(run), rlog.relative_to(run)


def _copy(executed, dest: Path):
    run, take, rlog = executed
    shutil.copytree(run, dest)
    return dest, dest / take, dest / rlog


def _timeless(obj):
    if isinstance(obj, dict):
        return {k: _timeless(v) for k, v in obj.items() if not k.endswith("_s")}
    if isinstance(obj, list):
        return [_timeless(v) for v in obj]
    return obj


def _state(run: Path) -> dict:
    """Every file of a run folder: JSON without timings, npz arrays, else bytes (the folder's own path as RUN)."""
    out = {}
    for p in sorted(run.rglob("*")):
        if p.is_file():
            rel = str(p.relative_to(run))
            if p.suffix == ".npz":  # arrays; a trial log's meta names files in its run folder, which differs here
                z = files.read_npz(p)
                out[rel] = {k: (v.tobytes() if k != "meta_json" else str(v).replace(str(run), "RUN"))
                            for k, v in z.items()}
            elif p.suffix == ".json":
                out[rel] = _timeless(json.loads(p.read_text().replace(str(run), "RUN")))
            else:
                out[rel] = p.read_bytes()
    return out


def _kill_after(monkeypatch, obj, name: str, match, nth: int = 1):
    """Make ``obj.name`` do its work and then be killed, the ``nth`` time ``match(args)`` holds."""
    real, seen = getattr(obj, name), []

    def wrapped(*args, **kw):
        out = real(*args, **kw)
        if match(args):
            seen.append(1)
            if len(seen) == nth:
                raise Killed(name)
        return out

    monkeypatch.setattr(obj, name, wrapped)


def _named(filename: str):
    return lambda args: Path(args[0]).name == filename


KILL_POINTS = {
    "takes.json recorded": (files, "atomic_write_json", _named("takes.json"), 1),
    "trial log written": (trial_log.TrialLog, "save", lambda args: True, 1),
    "next command written, no report": (files, "atomic_write_npz", _named("trial_002.npz"), 1),
    "update report written": (files, "atomic_write_json", _named("updates.json"), 1),
    "summary written, no PNG": (files, "atomic_write_json", _named("summary.json"), 2),
}


def test_same_take_twice_is_a_no_op_and_a_stale_take_an_error(executed, tmp_path, capsys):
    run, take, rlog = _copy(executed, tmp_path / "run")
    row = hardware.next_trial(run, take, rlog, "Robot")
    assert row["k"] == 1 and "already_ingested" not in row
    before = _state(run)
    again = hardware.next_trial(run, take, rlog, "Robot")
    assert again["already_ingested"] and again["k"] == 1 and _state(run) == before
    capsys.readouterr()
    assert cli.main(["hw", "next-trial", str(run), "--mocap", str(take), "--robot-log", str(rlog)]) == 0
    out = capsys.readouterr()
    assert "already ingested as trial 1" in out.err and json.loads(out.out)["already_ingested"] is True
    after = _state(run)
    assert after.pop("reports/trial_001.png").startswith(b"\x89PNG") and after == before  # the command line's report
    take2, rlog2 = hardware.surrogate_run_trial(run, surrogate.level("ideal"))
    assert hardware.next_trial(run, take2, rlog2, "Robot")["k"] == 2
    with pytest.raises(ValueError, match=r"was ingested as trial 1; the run has 2 trials"):
        hardware.next_trial(run, take, rlog, "Robot")


@pytest.mark.parametrize("point", list(KILL_POINTS))
def test_a_killed_next_trial_rerun_gives_the_uninterrupted_run(executed, tmp_path, monkeypatch, point):
    ref, take, rlog = _copy(executed, tmp_path / "ref")
    want = hardware.next_trial(ref, take, rlog, "Robot")
    run, take, rlog = _copy(executed, tmp_path / "run")
    obj, name, match, nth = KILL_POINTS[point]
    with monkeypatch.context() as m:
        _kill_after(m, obj, name, match, nth)
        with pytest.raises(Killed):
            hardware.next_trial(run, take, rlog, "Robot")
    got = hardware.next_trial(run, take, rlog, "Robot")
    assert got["k"] == want["k"] == 1
    assert _state(run) == _state(ref)
    np.testing.assert_array_equal(np.load(run / "forces" / "u_002.npy"), np.load(ref / "forces" / "u_002.npy"))


def test_a_failed_step_leaves_the_run_as_it_was(executed, tmp_path, monkeypatch):
    """A take too short, or an update the learner cannot make: nothing written, the same call works once fixed."""
    from jumpilc_core.ilc import loop as ilc_run

    run, take, rlog = _copy(executed, tmp_path / "run")
    before = _state(run)
    short = take.with_name("short_take.csv")
    lines = take.read_text().splitlines()
    short.write_text("\n".join(lines[:200]) + "\n")  # cut: the reader refuses it
    with pytest.raises(ValueError, match="short_take.csv:200: .*truncated or edited export"):
        hardware.next_trial(run, short, rlog, "Robot")
    assert _state(run) == {**before, **{str(short.relative_to(run)): short.read_bytes()}}

    def failing(*a, **kw):
        raise ilc.ILCError("trial 1: the QP is infeasible (simulated failure)")

    with monkeypatch.context() as m:
        m.setattr(ilc_run, "next_command", failing)
        with pytest.raises(ilc.ILCError, match="simulated failure"):
            hardware.next_trial(run, take, rlog, "Robot")
    assert not ilc.trial_path(run, 1).exists() and hardware.pending_trial(run) == 1
    assert _state(run) == {**before, **{str(short.relative_to(run)): short.read_bytes()}}
    assert hardware.next_trial(run, take, rlog, "Robot")["k"] == 1  # the same command, now it works


def _learn(out):
    return sim.learn(ilc.Start.from_reference(experiments.REFERENCES / "fwd40.npz"), ilc.Target(0.4), out,
                     sim.plant_for(ilc.Target(0.4), mode="planar"), max_trials=3, duration=1.1,
                     stop_when_reached=False)


@pytest.mark.parametrize("point", ["trial 2's log written", "command 3 written, no report"])
def test_a_killed_learn_rerun_gives_the_uninterrupted_run(tmp_path, monkeypatch, point):
    from jumpilc_core.ilc import loop as ilc_run

    ref = tmp_path / "a" / "run"
    _learn(ref)
    run = tmp_path / "b" / "run"
    with monkeypatch.context() as m:
        if point == "trial 2's log written":
            _kill_after(m, trial_log.TrialLog, "save", lambda args: Path(args[1]).name == "trial_002.npz")
        else:
            _kill_after(m, ilc_run, "save_command", lambda args: args[1] == 3)
        with pytest.raises(Killed):
            _learn(run)
    _learn(run)
    assert _state(run) == _state(ref)


@pytest.mark.parametrize("point", ["trial 2's take written", "trial 2's log written"])
def test_a_killed_surrogate_loop_rerun_gives_the_uninterrupted_run(executed, tmp_path, monkeypatch, point):
    from jumpilc_core.io import mocap

    ref, _, _ = _copy(executed, tmp_path / "ref")
    hardware.surrogate_loop(ref, 3, surrogate.level("ideal"))
    run, _, _ = _copy(executed, tmp_path / "run")
    with monkeypatch.context() as m:
        if point == "trial 2's take written":
            _kill_after(m, mocap, "write_take", lambda args: Path(args[0]).name == "trial_002_take.csv")
        else:
            _kill_after(m, trial_log.TrialLog, "save", lambda args: Path(args[1]).name == "trial_002.npz")
        with pytest.raises(Killed):
            hardware.surrogate_loop(run, 3, surrogate.level("ideal"))
    hardware.surrogate_loop(run, 3, surrogate.level("ideal"))
    assert _state(run) == _state(ref)
