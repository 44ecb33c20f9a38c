"""The jumpilc command line: demo writes a labelled simulation trial and its plot; help and errors;
argument validation and the option groups shared by the sub-commands; the progress of the long commands."""

import argparse
import io
import json
import logging
import re
import subprocess
import sys
from pathlib import Path

import pytest

from jumpilc_core import cli
from jumpilc_core.io import trial_log
from jumpilc_core.cli import args
from jumpilc_core.cli import output

DEMO_KEYS = {"mode", "ground", "takeoff_s", "touchdown_s", "jump_dx_cm", "landing_pitch_deg", "bad_landing",
             "crashed", "max_abs_torque_nm", "max_abs_voltage_v", "files", "source"}
ROOT = Path(__file__).resolve().parent.parent


def test_demo_writes_log_plot_and_json(tmp_path, capsys):
    out = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(out), "--mode", "planar", "--duration", "1.0"]) == 0
    npz, png, pdf = out / "demo_trial.npz", out / "demo_jump.png", out / "demo_jump.pdf"
    for f in (npz, png, pdf):
        assert f.is_file() and f.stat().st_size > 0, f
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert pdf.read_bytes()[:5] == b"%PDF-"
    assert not list(out.glob(".*.tmp")), "temporary files left behind"
    log = trial_log.TrialLog.load(npz)
    assert log.meta["source"] == "simulation"
    assert log.meta["plant"] == "planar"
    assert len(log) == 1000
    last = capsys.readouterr().out.strip().splitlines()[-1]
    summary = json.loads(last)
    assert DEMO_KEYS <= set(summary)
    assert summary["source"] == "simulation"
    assert summary["mode"] == "planar" and summary["ground"] == "hard"
    assert sorted(summary["files"]) == sorted(str(f) for f in (npz, png, pdf))
    assert summary["jump_dx_cm"] == pytest.approx(100 * (log.x[-1] - log.x[0]), abs=0.01)
    assert summary["max_abs_torque_nm"] <= 33.5 + 1e-9


@pytest.mark.parametrize("argv, options", [
    ([], ["--debug", "demo", "info"]),
    (["demo"], ["--out", "--mode", "--ground", "--duration", "--distance", "m)", " s)"]),
    (["info"], ["JSON"]),
])
def test_help_exits_zero_and_documents_options(argv, options, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main([*argv, "--help"])
    assert e.value.code == 0
    text = " ".join(capsys.readouterr().out.split())  # independent of argparse's line wrapping
    for opt in options:
        assert opt in text, (argv, opt)


def test_every_registered_command_has_help(capsys):
    for name in cli.COMMANDS:
        with pytest.raises(SystemExit) as e:
            cli.main([name, "--help"])
        assert e.value.code == 0, name
        assert name in capsys.readouterr().out


def test_module_entry_point_help():
    r = subprocess.run([sys.executable, "-m", "jumpilc_core", "--help"], capture_output=True, text=True,
                       cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "demo" in r.stdout and "info" in r.stdout


@pytest.mark.parametrize("argv", [
    ["demo", "--out", "x", "--ground", "mud"],
    ["demo", "--out", "x", "--mode", "2d"],
    ["demo", "--out", "x", "--duration", "-1"],
    ["demo"],  # --out missing
    [],  # no command
])
def test_invalid_arguments_exit_2(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    assert e.value.code == 2
    assert "error" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_command_failure_is_one_line_error(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert cli.main(["demo", "--out", str(blocker / "sub"), "--duration", "0.01"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("jumpilc: error: ") and "Traceback" not in err
    with pytest.raises(OSError):
        cli.main(["--debug", "demo", "--out", str(blocker / "sub"), "--duration", "0.01"])


def test_info_prints_robot_facts(capsys):
    assert cli.main(["info"]) == 0
    facts = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert facts["total_mass_kg"] == pytest.approx(13.741, abs=1e-6)
    assert len(facts["joint_names"]) == 12
    assert facts["limits"]["torque_nm"] == {"hip": 33.5, "thigh": 33.5, "calf": 33.5}
    assert {"mujoco", "pinocchio"} <= set(facts["versions"])


@pytest.mark.parametrize("name,mass,calf_nm,volts", [("go1", 13.100529, 35.55, 22.2), ("go2", 16.085, 45.43, 28.8)])
def test_info_of_other_robots_names_mass_limits_motor_and_sources(capsys, name, mass, calf_nm, volts):
    """Issue 17: `jumpilc info --robot go1|go2` prints mass, limits and motor figures, each with its source."""
    assert cli.main(["info", "--robot", name]) == 0
    facts = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert facts["robot"] == name and facts["total_mass_kg"] == pytest.approx(mass, abs=1e-6)
    assert facts["limits"]["torque_nm"] == {"hip": 23.7, "thigh": 23.7, "calf": calf_nm}
    assert facts["limits"]["battery_voltage_v"] == volts
    assert set(facts["motor"]) >= {"gear_ratio", "torque_constant_nm_per_a", "winding_resistance_ohm"}
    for key in ("gear_ratio", "torque_constant", "winding_resistance", "battery_voltage", "torque_limit",
                "joint_speed_limit"):
        assert len(facts["sources"][key]) > 20, key  # a sentence naming where the figure comes from
    assert "PROVISIONAL" not in json.dumps(facts["sources"])


# ------------------------------------------------------------------ argument validation, shared groups
LEARN = ["learn", "--reference", "r.npz", "--target-x", "0.6", "--out", "o"]
MPC = ["mpc", "--reference", "r.npz", "--target-x", "0.6", "--out", "o"]
HW_INIT = ["hw", "init", "--reference", "r.npz", "--target-x", "0.6", "--out", "o"]
INGEST = ["ingest", "--mocap", "t.csv", "--rigid-body", "RB", "--out", "o.npz"]
SWEEP = ["sweep", "--skill", "s.npz", "--grid", "g.yaml", "--out", "sw"]


def _subparser(path: list[str]) -> argparse.ArgumentParser:
    """The parser of the (sub-)sub-command ``path``, e.g. ["hw", "init"]."""
    p = cli.build_parser()
    for name in path:
        p = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction)).choices[name]
    return p


def _option(path: list[str], option: str) -> argparse.Action:
    """The action of ``option`` in the sub-command ``path``."""
    return next(a for a in _subparser(path)._actions if option in a.option_strings)


@pytest.mark.parametrize("kwargs, good, bad", [
    ({}, {"0": 0.0, "-2.5": -2.5, "1e3": 1000.0}, ["nan", "inf", "-inf", "NaN", "1e400", "abc", ""]),
    ({"minimum": 0, "minimum_inclusive": False}, {"0.25": 0.25, "1e-9": 1e-9}, ["0", "-0.0", "-1", "nan", "inf"]),
    ({"minimum": 0}, {"0": 0.0, "3": 3.0}, ["-1e-12", "-1", "nan", "inf"]),
    ({"kind": int, "minimum": 1}, {"1": 1, "20": 20, " 7 ": 7}, ["0", "-3", "2.5", "1e3", "nan", "inf", "x"]),
    ({"kind": int, "minimum": 0}, {"0": 0, "12": 12}, ["-1", "0.5"]),
    ({"minimum": 0, "finite": False}, {"inf": float("inf"), "2": 2.0}, ["-1", "nan"]),
])
def test_number_validator(kwargs, good, bad):
    parse = cli.number(**kwargs)
    for text, value in good.items():
        got = parse(text)
        assert got == value and type(got) is kwargs.get("kind", float), text
    for text in bad:
        with pytest.raises(argparse.ArgumentTypeError) as e:
            parse(text)
        assert repr(text) in str(e.value), (text, str(e.value))
    with pytest.raises(TypeError):
        cli.number(str)


@pytest.mark.parametrize("argv, option, value", [
    ([*LEARN, "--target-pitch", "nan"], "--target-pitch", "nan"),
    ([*HW_INIT, "--target-pitch", "inf"], "--target-pitch", "inf"),
    ([*LEARN, "--target-x", "0"], "--target-x", "0"),
    ([*MPC, "--target-x", "-0.6"], "--target-x", "-0.6"),
    ([*HW_INIT, "--target-z=-inf"], "--target-z", "-inf"),
    ([*MPC, "--target-z", "-0.1"], "--target-z", "-0.1"),
    ([*LEARN, "--payload-kg", "nan"], "--payload-kg", "nan"),
    ([*MPC, "--ground", "nan,500"], "--ground", "nan,500"),
    ([*LEARN, "--ground", "2e4,inf"], "--ground", "2e4,inf"),
    ([*LEARN, "--max-trials", "0"], "--max-trials", "0"),
    ([*LEARN, "--max-trials", "-3"], "--max-trials", "-3"),
    ([*LEARN, "--max-trials", "2.5"], "--max-trials", "2.5"),
    ([*LEARN, "--qu", "0"], "--qu", "0"),
    ([*LEARN, "--kp", "inf"], "--kp", "inf"),
    ([*LEARN, "--duration", "nan"], "--duration", "nan"),
    (["skill", "simple", "fwd40", "--max-trials", "0"], "--max-trials", "0"),
    (["surrogate", "loop", "h", "--max-trials", "0"], "--max-trials", "0"),
    (["surrogate", "run-trial", "h", "--seed", "-2"], "--seed", "-2"),
    ([*SWEEP, "--workers", "0"], "--workers", "0"),
    ([*SWEEP, "--within", "-1"], "--within", "-1"),
    (["demo", "--out", "x", "--duration", "inf"], "--duration", "inf"),
    (["demo", "--out", "x", "--distance", "nan"], "--distance", "nan"),
    (["reference", "--x", "0.6", "--out", "r", "--pitch", "nan"], "--pitch", "nan"),
    (["reference", "--x", "0.6", "--out", "r", "--box-height", "-1"], "--box-height", "-1"),
    ([*INGEST, "--offset-ms", "nan"], "--offset-ms", "nan"),
    ([*INGEST, "--marker-to-com", "0", "inf", "0"], "--marker-to-com/--marker-offset", "inf"),
    ([*INGEST, "--marker-offset", "0", "0", "nan"], "--marker-to-com/--marker-offset", "nan"),
    ([*MPC, "--period-ms", "inf"], "--period-ms", "inf"),
])
def test_invalid_numbers_exit_2_naming_option_and_value(argv, option, value, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert f"error: argument {option}: " in err and repr(value) in err, err
    assert not any(tmp_path.iterdir()), "nothing may be written on invalid arguments"


def test_boundary_values_still_parse():
    a = cli.build_parser().parse_args([*LEARN, "--target-z", "0", "--target-pitch", "-5", "--payload-kg", "0",
                                       "--kp", "0", "--kd", "0", "--max-trials", "1", "--ground", "1000,0"])
    assert (a.target_z, a.target_pitch, a.payload_kg, a.kp, a.kd, a.max_trials) == (0.0, -5.0, 0.0, 0.0, 0.0, 1)
    assert isinstance(a.max_trials, int) and (a.ground.stiffness, a.ground.damping) == (1000.0, 0.0)
    a = cli.build_parser().parse_args([*SWEEP, "--workers", "1", "--within", "1"])
    assert (a.workers, a.within) == (1, 1)
    a = cli.build_parser().parse_args(["surrogate", "run-trial", "h", "--seed", "0"])
    assert a.seed == 0
    a = cli.build_parser().parse_args([*INGEST, "--offset-ms", "-12.5", "--max-gap-ms", "0"])
    assert (a.offset_ms, a.max_gap_ms, a.marker_to_com) == (-12.5, 0.0, (0.0, 0.0, 0.0))


def _same_option(paths: list[list[str]], option: str, ignore_help: bool = False) -> argparse.Action:
    """Assert ``option`` is declared identically (help, metavar, default, type, ...) in every sub-command."""
    actions = [_option(path, option) for path in paths]
    fields = ["dest", "metavar", "default", "required", "type", "choices", "nargs"] + ([] if ignore_help else ["help"])
    for a in actions[1:]:
        for f in fields:
            assert getattr(a, f) == getattr(actions[0], f), (option, f, paths)
    return actions[0]


def test_target_group_is_shared():
    takers = [["learn"], ["mpc"], ["hw", "init"]]
    x = _same_option(takers, "--target-x")
    assert x.help == "forward jump distance, m" and x.required and x.type is args.POSITIVE
    assert _same_option(takers, "--target-z").type is args.NONNEGATIVE
    assert _same_option([["learn"], ["hw", "init"]], "--target-pitch").type is args.FINITE
    assert not any("--target-pitch" in a.option_strings for a in _subparser(["mpc"])._actions)


def test_start_ground_cap_seed_and_axis_groups_are_shared(tmp_path, capsys, monkeypatch):
    for option in ("--reference", "--skill"):
        _same_option([["learn"], ["hw", "init"]], option)
    for option in ("--ground", "--payload-kg"):  # help names who it is hidden from: the learner, the MPC
        _same_option([["learn"], ["mpc"]], option, ignore_help=True)
    assert _option(["mpc"], "--ground").type is args.ground
    cap = _same_option([["learn"], ["surrogate", "loop"]], "--max-trials")
    assert cap.type is args.COUNT and cap.default == 20
    assert _option(["skill", "simple"], "--max-trials").type is args.COUNT
    assert _same_option([["surrogate", "run-trial"], ["surrogate", "loop"]], "--seed").type is args.SEED
    for option in ("--up-axis", "--forward-axis"):
        _same_option([["ingest"], ["hw", "next-trial"]], option)
    monkeypatch.chdir(tmp_path)
    for argv in (["learn", "--target-x", "0.6", "--out", "o"], [*HW_INIT, "--skill", "s.npz"]):
        with pytest.raises(SystemExit) as e:  # exactly one of --reference / --skill
            cli.main(argv)
        assert e.value.code == 2 and "--reference" in capsys.readouterr().err


def test_qp_solver_choices_are_the_learners():
    from jumpilc_core import ilc
    from jumpilc_core.cli import args
    from jumpilc_core.ilc import solve

    assert args.QP_SOLVERS == solve.SOLVERS and args.QP_SOLVERS[0] == ilc.ILCConfig().solver


def test_parser_imports_no_heavy_module():
    code = ("import sys\nfrom jumpilc_core import cli\ncli.build_parser()\n"
            "try:\n    cli.main(['learn', '--help'])\nexcept SystemExit:\n    pass\n"
            "heavy = {'mujoco', 'pinocchio', 'numba', 'casadi', 'matplotlib', 'dask'}\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in heavy\n"
            "             or (m.startswith('jumpilc_core.') and not m.startswith('jumpilc_core.cli')\n"
            "                 and m not in ('jumpilc_core.determinism', 'jumpilc_core.offscreen')))\n"
            "print(bad, file=sys.stderr)\nraise SystemExit(1 if bad else 0)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr


# ------------------------------------------------------------------ progress of the long commands
COUNTER = r"\[(\d+)/(\d+), \d+ s(?:, ~\d+ s left)?\]"


class _Terminal(io.StringIO):
    """A stream that says it is a terminal (tqdm draws its bar into it)."""

    def isatty(self):
        return True


def _counted(text: str) -> list[tuple[int, int, str]]:
    """``(i, total, rest)`` of every ``[i/total, t s, ~r s left] rest`` line of ``text``."""
    return [(int(m[1]), int(m[2]), m[3]) for m in re.finditer(rf"^{COUNTER} (.*)$", text, re.M)]


def test_progress_off_a_terminal_prints_one_counted_line_per_step():
    s = io.StringIO()
    with output.progress(3, "job", "step", stream=s) as p:
        assert not p.tty
        p.update("first")
        p.write("a log line")
        p.update()
        p.update("third")
    lines = s.getvalue().splitlines()
    assert len(lines) == 4 and lines[1] == "a log line"
    for line in (lines[0], lines[2], lines[3]):
        assert re.fullmatch(r"\[\d/3, \d+ s, ~\d+ s left\] .+", line), line
    assert _counted(s.getvalue()) == [(1, 3, "first"), (2, 3, "job"), (3, 3, "third")]
    s = io.StringIO()
    with output.progress(5, "resumed", stream=s, initial=2) as p:  # a resumed run counts on from its done steps
        p.update("x")
    assert _counted(s.getvalue()) == [(3, 5, "x")]


def test_progress_on_a_terminal_draws_a_tqdm_bar_with_lines_above_it():
    s = _Terminal()
    with output.progress(3, "job", "step", stream=s) as p:
        assert p.tty
        p.update("first done")
        p.write("a log line")
        p.update()
        p.update()
    text = s.getvalue()
    assert "%|" in text and "3/3" in text and "job" in text
    assert re.search(r"\[\d\d:\d\d<\d\d:\d\d", text)  # elapsed < remaining estimate
    assert "first done" in text and "a log line" in text
    assert not _counted(text), "no plain counter lines on a terminal"


def test_run_tasks_calls_on_done_once_per_job_with_increasing_counts():
    from jumpilc_core import experiments

    calls = []
    rows = experiments.run_tasks(lambda j: {"job": j}, [3, 1, 2], workers=1,
                                 on_done=lambda done, total, row: calls.append((done, total, row)))
    assert rows == [{"job": 3}, {"job": 1}, {"job": 2}]
    assert calls == [(1, 3, {"job": 3}), (2, 3, {"job": 1}), (3, 3, {"job": 2})]


def test_learn_off_a_terminal_counts_trials_on_stderr_and_keeps_stdout(tmp_path, capsys):
    run = tmp_path / "run"
    assert cli.main(["learn", "--reference", str(ROOT / "data" / "references" / "fwd40.npz"), "--target-x", "0.4",
                     "--max-trials", "2", "--all-trials", "--out", str(run)]) == 0
    out, err = capsys.readouterr()
    lines = out.strip().splitlines()
    assert [line.split()[:2] for line in lines[:-1]] == [["trial", "1"], ["trial", "2"]]  # stdout as before
    assert json.loads(lines[-1])["trials"] == 2
    assert _counted(err) == [(1, 2, "learn run"), (2, 2, "learn run")]
    assert "%|" not in err


def test_surrogate_loop_off_a_terminal_counts_its_trials_and_resumes_the_count(tmp_path, capsys):
    from jumpilc_core import hardware, ilc

    run = tmp_path / "hw"
    hardware.init(run, ilc.Start.from_reference(ROOT / "data" / "references" / "fwd40.npz"), ilc.Target(0.4))
    assert cli.main(["surrogate", "loop", str(run), "--max-trials", "1"]) == 0  # the mild surrogate: not reached
    err = capsys.readouterr().err
    counted = _counted(err)
    assert [(i, n) for i, n, _ in counted] == [(1, 1)], err
    assert counted[0][2].startswith("trial   1  stage ") and counted[0][2].endswith("(surrogate, simulation)")
    assert cli.main(["surrogate", "loop", str(run), "--max-trials", "2"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out.strip().splitlines()[-1])["trials"] == 2
    assert [(i, n) for i, n, _ in _counted(err)] == [(2, 2)], err  # trial 1 was done before: counted, not rerun


@pytest.fixture(scope="module")
def skill_fwd40(tmp_path_factory):
    """A one-trial simple skill (its learning run in a temporary folder)."""
    from jumpilc_core import experiments

    return experiments.simple_skill(tmp_path_factory.mktemp("skill"), "fwd40", 1)


@pytest.mark.parametrize("terminal", [False, True])
def test_sweep_counts_cells_naming_each_and_prints_no_line_twice(tmp_path, capsys, monkeypatch, skill_fwd40, terminal):
    """`jumpilc sweep`: one line per finished cell naming it; the cells' trial lines once; no "[i/n done]" lines."""
    from jumpilc_core import viz
    from jumpilc_core.experiments import runner, sweep

    def fake_cell(job):
        out, skill, cell, cap, _formulation = job
        runner._trial_line(cell.id)({"k": 1, "stage": 3, "e_x_cm": 1.0, "e_z_cm": 0.5, "e_theta_deg": 2.0})
        return {"cell": cell.id, "x_cm": round(100 * cell.x, 3), "z_cm": round(100 * cell.z, 3),
                "ground": cell.ground_name, "payload_kg": cell.payload_kg, "max_trials": cap,
                "reached_at": 1 if cell.x < 0.5 else None, "trials": 1 if cell.x < 0.5 else cap, "bad_landings": 0,
                "error": None}

    monkeypatch.setattr(sweep, "run_cell", fake_cell)
    monkeypatch.setattr(viz, "plot_generalisation_map", lambda rows, path, title: Path(path))
    grid = tmp_path / "grid.yaml"
    grid.write_text("x_cm: [45, 50]\nground: [soft]\npayload_kg: 1\nmax_trials: 3\n")
    stream = _Terminal() if terminal else None
    if terminal:
        monkeypatch.setattr(sys, "stderr", stream)
    assert cli.main(["sweep", "--skill", str(skill_fwd40), "--grid", str(grid), "--out", str(tmp_path / "sw"),
                     "--workers", "1"]) == 0
    out, err = capsys.readouterr()
    err = stream.getvalue() if terminal else err
    assert json.loads(out.strip().splitlines()[-1])["cells"] == 2
    assert " done, " not in err  # run_tasks' own counter lines are left out: the progress counts the cells
    for cell in ("x045_z000_soft_p1", "x050_z000_soft_p1"):
        assert err.count(f"{cell}: trial  1 stage 3") == 1, err
    first = "cell x 45 cm, z 0 cm, soft ground, payload 1 kg: reached at trial 1"
    second = "cell x 50 cm, z 0 cm, soft ground, payload 1 kg: not reached in 3 trials"
    assert err.count(first) == 1 and err.count(second) == 1, err
    if terminal:
        assert "%|" in err and "2/2" in err and not _counted(err)
    else:
        assert _counted(err) == [(1, 2, first), (2, 2, second)]
    assert not any(getattr(h, "_jumpilc", False) for h in logging.getLogger("jumpilc").handlers)


def test_clean_runs_removes_only_other_code_versions(tmp_path, capsys):
    """`jumpilc clean-runs`: every */code-<key>/ but the current key's goes (after a dry run that removes nothing)."""
    from jumpilc_core import experiments

    keep = f"code-{experiments.code_key()}"
    for rel in (f"05_x/{keep}/run/a.npz", "05_x/code-000000000000/run/b.npz", "07_y/code-111111111111/c.json",
                f"07_y/{keep}/d.json"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_bytes(b"x" * 10)
    assert cli.main(["clean-runs", "--root", str(tmp_path), "--dry-run"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["bytes"] == 20 and len(out["would_remove"]) == 2 and (tmp_path / "05_x/code-000000000000").exists()
    assert cli.main(["clean-runs", "--root", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert sorted(out["removed"]) == sorted(str(tmp_path / p) for p in ("05_x/code-000000000000", "07_y/code-111111111111"))
    assert (tmp_path / f"05_x/{keep}/run/a.npz").exists() and (tmp_path / f"07_y/{keep}/d.json").exists()
    assert not (tmp_path / "07_y/code-111111111111").exists()
    assert cli.main(["clean-runs", "--root", str(tmp_path / "missing")]) == 1
    assert "missing: no such folder" in capsys.readouterr().err


def test_learn_takes_the_controllers_swing_lead_and_records_it(tmp_path, capsys):
    run = tmp_path / "run"
    args = ["learn", "--reference", str(ROOT / "data" / "references" / "fwd40.npz"), "--target-x", "0.4",
            "--max-trials", "1", "--all-trials", "--out", str(run)]
    assert cli.main(args + ["--swing-lead", "0.04"]) == 0
    assert json.loads((run / "config.json").read_text())["controller"]["swing_lead"] == 0.04
    capsys.readouterr()
    with pytest.raises(SystemExit, match="swing-lead 0.3.*swing_lead must be in"):
        cli.main(args[:-1] + [str(tmp_path / "other"), "--swing-lead", "0.3"])


def test_learn_and_hw_init_take_what_a_skill_transfers_and_record_it(tmp_path, capsys, skill_fwd40):
    """``--transfer``: the skill's correction on the target's TO reference, or the skill itself (the paper's)."""
    for kind in ("correction", "skill"):
        run = tmp_path / f"learn_{kind}"
        assert cli.main(["learn", "--skill", str(skill_fwd40), "--target-x", "0.5", "--max-trials", "1",
                         "--all-trials", "--out", str(run), "--transfer", kind]) == 0
        config = json.loads((run / "config.json").read_text())
        assert config["ilc"]["transfer"] == kind and config["transfer"]["transfer"] == kind
        assert (run / "transfer.npz").exists() == (kind == "correction")
        hw = tmp_path / f"hw_{kind}"
        assert cli.main(["hw", "init", "--skill", str(skill_fwd40), "--target-x", "0.5", "--out", str(hw),
                         "--transfer", kind]) == 0
        assert json.loads((hw / "config.json").read_text())["transfer"]["transfer"] == kind
    capsys.readouterr()
    with pytest.raises(SystemExit):
        cli.main(["learn", "--skill", str(skill_fwd40), "--target-x", "0.5", "--out", str(tmp_path / "x"),
                  "--transfer", "both"])
    assert "invalid choice: 'both'" in capsys.readouterr().err


def test_clean_runs_warns_about_old_run_folders_and_removes_nothing(tmp_path, capsys):
    """`jumpilc clean-runs --warn-over GB` (make runs it before each notebook): one line on stderr when the other
    code versions' run folders exceed GB, nothing otherwise; nothing removed; no folder yet is no warning."""
    (tmp_path / "00_t/code-000000000000").mkdir(parents=True)
    (tmp_path / "00_t/code-000000000000/big.npz").write_bytes(b"x" * 2000)
    assert cli.main(["clean-runs", "--root", str(tmp_path), "--warn-over", "1e-6"]) == 0
    err = capsys.readouterr().err
    assert "GB of run folders of other code versions" in err and "make clean-runs" in err
    assert cli.main(["clean-runs", "--root", str(tmp_path), "--warn-over", "1"]) == 0
    assert capsys.readouterr().err == "" and (tmp_path / "00_t/code-000000000000/big.npz").exists()
    assert cli.main(["clean-runs", "--root", str(tmp_path / "missing"), "--warn-over", "1"]) == 0
