"""Issue 16: jump references from MATLAB in the layout of the paper's lab (jumpilc_core.to.mat_import)."""

import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from jumpilc_core import cli, experiments, ilc, sim, to
from jumpilc_core.ilc import transfer
from jumpilc_core.io import files
from jumpilc_core.model import robot
from jumpilc_core.to import mat_import

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")

LAB = Path(__file__).resolve().parents[2] / "shared" / "data" / "drcl_a1_references"
lab = pytest.mark.skipif(not LAB.is_dir(), reason=f"the lab's references are not at {LAB} (../shared)")


def test_a_file_of_the_labs_layout_imports_with_its_schedule_and_conventions(tmp_path):
    ours = to.Reference.load(experiments.REFERENCES / "fwd40.npz")
    mat = tmp_path / "fwd40.mat"
    scipy.io.savemat(mat, mat_import.lab_layout(ours))
    ref = mat_import.import_reference(mat, tmp_path / "fwd40_lab.npz")
    assert (ref.n_dc, ref.n_sc) == (ours.n_dc * 10, ours.n_sc * 10) and ref.dt == 0.001
    assert ref.meta["task"]["x"] == pytest.approx(0.4) and ref.meta["task"]["z"] == 0.0
    np.testing.assert_allclose(ref.joints[::10], ours.joints, atol=1e-9)  # joint signs restored
    np.testing.assert_allclose(ref.force_1ms(), ours.force_1ms(), atol=1e-9)  # force signs restored
    assert ref.q[0, 1] == pytest.approx(ours.q[0, 1], abs=1e-9)  # the start height from our kinematics
    assert set(ref.meta["checks"]) == set(to.VIOLATIONS)
    back = ilc.Start.from_reference(tmp_path / "fwd40_lab.npz")
    assert back.source_target.x == pytest.approx(0.4) and back.kind == "reference"


def test_bad_mat_files_are_named_with_what_is_wrong(tmp_path):
    good = mat_import.lab_layout(to.Reference.load(experiments.REFERENCES / "fwd40.npz"))
    cases = {"no_F": ({k: v for k, v in good.items() if k != "F"}, "no 'F' array"),
             "short_Q": ({**good, "Q": good["Q"][:10]}, r"'Q' is \(10, \d+\); expected \(14, N\)"),
             "nan": ({**good, "tau": good["tau"] * np.nan}, "'tau' holds NaN"),
             "no_flight": ({**good, "F": np.ones_like(good["F"])}, "do not show one all-leg phase")}
    for name, (d, msg) in cases.items():
        path = tmp_path / f"{name}.mat"
        scipy.io.savemat(path, d)
        with pytest.raises(files.FileContentError, match=rf"{path}: .*{msg}"):
            mat_import.from_mat(path)
    (tmp_path / "text.mat").write_text("not a mat file")
    with pytest.raises(files.FileContentError, match="text.mat: cannot read this .mat file"):
        mat_import.from_mat(tmp_path / "text.mat")


@lab
def test_the_labs_conventions_hold_on_its_files(tmp_path):
    """Re-derived here from the files: joint signs (feet vs pf), force sign and mass, pitch sign, schedule."""
    paths = sorted(LAB.glob("*.mat"))
    assert len(paths) == 11
    pm = robot.sagittal_model()
    pd = pm.createData()
    import pinocchio as pin

    for path in paths:
        d = mat_import.read_mat(path)
        q_lab = d["Q"][3:7].T
        ours = np.abs(mat_import.foot_from_hip(mat_import.joints_ours(q_lab)) - d["pf"]).max()
        theirs = np.abs(mat_import.foot_from_hip(q_lab) - d["pf"]).max()
        assert ours < 1e-3 < 0.01 < theirs, path.name
        assert mat_import.contact_schedule(d["F"], path) == (494, 302, 403)
        ref = mat_import.from_mat(path)
        assert ref.q[ref.n_dc + ref.n_sc // 2, 2] < -0.3  # the rear-leg phase pitches nose-up: negative, as ours
        com = np.array([pin.centerOfMass(pm, pd, q) for q in ref.q[::5]])[:, 2]
        az = np.gradient(np.gradient(com, 0.005), 0.005)[10:90]  # all-leg stance, 50-450 ms
        fz = -(d["F"][1] + d["F"][3])[::5][10:90]
        mass = np.polyfit(az + 9.81, fz, 1)[0]
        assert 11.0 < mass < 13.5, (path.name, mass)  # the ground pushes up on the robot: -F is our force


@lab
def test_learning_from_the_labs_60_cm_reference_reaches_the_target(tmp_path, capsys):
    out = tmp_path / "lab60.npz"
    assert cli.main(["reference", "import", str(LAB / "jumpingFull_A1_1ms_h00_d60_interp.mat"), "--out", str(out)]) == 0
    s = sim.learn(ilc.Start.from_reference(out), ilc.Target(0.6), tmp_path / "run", max_trials=20)
    assert s["reached_at_trial"] is not None and not any(r["bad_landing"] for r in s["trials"])


def test_a_skill_learned_from_a_1_ms_lab_file_transfers_as_the_skill_itself_at_once(tmp_path, monkeypatch):
    """Issue 15, fifteenth session: a skill's targets are planned with its reference's TO settings; an imported lab
    file's are a 1 ms grid, on which the TO ran 1000 iterations (330 s) unconverged. The transfer says so at once
    and starts from the skill, without solving anything."""
    import dataclasses

    ours = to.Reference.load(experiments.REFERENCES / "fwd40.npz")
    mat = tmp_path / "fwd40.mat"
    scipy.io.savemat(mat, mat_import.lab_layout(ours))
    mat_import.import_reference(mat, tmp_path / "fwd40_lab.npz")
    lab_ref = ilc.Start.from_reference(tmp_path / "fwd40_lab.npz")
    assert transfer.planned_with(lab_ref).dt == 0.001 != to.TOConfig().dt
    skill = dataclasses.replace(lab_ref, kind="skill")  # a skill learned from it (only its reference is read)
    monkeypatch.setattr(ilc.transfer, "skill_reference", lambda s: lab_ref)

    def no_solve(*a, **k):
        raise AssertionError("the target's reference was asked for")

    monkeypatch.setattr(ilc.transfer, "target_reference", no_solve)
    start, _, info = transfer.start_for(skill, ilc.Target(0.45), tmp_path / "run", ilc.ILCConfig())
    assert start is skill and info["transfer"] == "skill"
    assert "1 ms grid" in info["reason"] and "fwd40_lab.npz" in info["reason"]
