"""The jumpilc command line: demo writes a labelled simulation trial and its plot; help and errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from jumpilc_core import cli, trial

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
    log = trial.TrialLog.load(npz)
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
    assert facts["limits"]["torque_nm"] == 33.5
    assert {"mujoco", "pinocchio"} <= set(facts["versions"])
