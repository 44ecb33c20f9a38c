"""`jumpilc video RUN --trials 1,last --out FILE.mp4`: trials of a run replayed as an H.264 MP4 (MuJoCo offscreen),
labelled with the trial and its source (never hardware), the target drawn; refusals name the file or the value."""

import json
import warnings

import numpy as np
import pytest

from jumpilc_core import cli, experiments, hardware, ilc, offscreen, viz
from jumpilc_core.io import trial_log
from jumpilc_core.sim import surrogate
from jumpilc_core.viz import video

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")

needs_gl = pytest.mark.skipif(not offscreen.available(), reason=offscreen.MESSAGE)
W, H, FPS = 160, 96, 10
SMALL = ["--fps", str(FPS), "--width", str(W), "--height", str(H)]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A two-trial simulation run of the forward 40 cm jump on the planar plant (about 2 s)."""
    out = tmp_path_factory.mktemp("video") / "run"
    assert cli.main(["learn", "--reference", str(experiments.REFERENCES / "fwd40.npz"), "--target-x", "0.4",
                     "--planar", "--max-trials", "2", "--all-trials", "--duration", "1.1", "--out", str(out)]) == 0
    return out


def _decode(path):
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    return meta, [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in reader]


@needs_gl
def test_video_of_first_and_last_trial_decodes_small_labelled_and_not_blank(run, tmp_path, capsys):
    from jumpilc_core import sim

    out = tmp_path / "clip.mp4"
    assert cli.main(["video", str(run), "--out", str(out), *SMALL]) == 0  # default --trials 1,last
    facts = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert facts["path"] == str(out) and facts["bytes"] == out.stat().st_size < 2_000_000
    assert facts["trials"] == [1, 2] and facts["source"] == "simulation"
    assert not list(tmp_path.glob(".*")), "temporary files left behind"
    meta, frames = _decode(out)
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p") and meta["size"] == (W, H)
    logs = [trial_log.TrialLog.load(run / "trials" / f"trial_{k:03d}.npz") for k in (1, 2)]
    want = sum(len(video.frame_times(log, FPS)) + round(video.HOLD_S * FPS) for log in logs)
    assert len(frames) == facts["frames"] == want
    assert facts["duration_s"] == pytest.approx(want / FPS, abs=0.11)
    assert want == pytest.approx(FPS * (logs[0].t[-1] + logs[1].t[-1] + 2 * video.HOLD_S), abs=2)
    assert all(f.std() > 20 for f in frames), "a blank frame"
    assert frames[0][: H // 3].mean() > 200  # the light sky, not MuJoCo's black

    # the same first frame rendered without a label: the label's strip differs, the scene below it does not
    pc, source = viz.run_plant(run)
    assert pc.mode == "3d" and source == "simulation"  # the planar run is shown on the 3D plant
    plant = sim.Plant(pc)
    target_x = float(logs[0].x[0] + 0.4)
    bare = next(video.trial_frames(plant, logs[0], FPS, W, H, target_x)).astype(float)
    got = frames[0].astype(float)
    strip = np.s_[: H // 6, : W // 2]
    assert np.abs(got[strip] - bare[strip]).mean() > 10  # "trial 1 of 2 — proposed ILC — simulation"
    scene = np.s_[H // 4: 3 * H // 4]
    assert np.abs(got[scene] - bare[scene]).mean() < 4  # codec loss only
    assert video.trial_label(1, 2, video.method_name({"method": "proposed"}), source) == \
        "trial 1 of 2 \N{EM DASH} proposed ILC \N{EM DASH} simulation"
    green = (bare[..., 1] > 120) & (bare[..., 0] < 100) & (bare[..., 2] < 130)
    assert green.sum() > 3  # the target post


@needs_gl
def test_existing_video_is_refused_unless_overwrite(run, tmp_path, capsys):
    out = tmp_path / "clip.mp4"
    out.write_bytes(b"keep me")
    assert cli.main(["video", str(run), "--trials", "last", "--out", str(out), *SMALL]) == 1
    err = capsys.readouterr().err
    assert err.startswith("jumpilc: error: ") and str(out) in err and "--overwrite" in err
    assert out.read_bytes() == b"keep me"
    assert cli.main(["video", str(run), "--trials", "last", "--out", str(out), "--overwrite", *SMALL]) == 0
    assert out.read_bytes()[4:8] == b"ftyp"  # an MP4 now


def test_trials_not_in_the_run_and_missing_folders_are_errors_naming_them(run, tmp_path, capsys):
    out = tmp_path / "clip.mp4"
    assert cli.main(["video", str(run), "--trials", "1,7", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "trial 7 is not in" in err and str(run) in err and "1-2" in err
    assert cli.main(["video", str(tmp_path / "nowhere"), "--out", str(out)]) == 1
    assert str(tmp_path / "nowhere") in capsys.readouterr().err
    empty = tmp_path / "empty"
    (empty / "trials").mkdir(parents=True)
    (empty / "config.json").write_text((run / "config.json").read_text())
    assert cli.main(["video", str(empty), "--out", str(out)]) == 1
    assert "no trials" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("argv, value", [(["--trials", "1,x"], "'x'"), (["--trials", "0"], "'0'"),
                                         (["--width", "161"], "'161'"), (["--fps", "0"], "'0'")])
def test_malformed_options_exit_2_naming_the_value(argv, value, tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["video", str(tmp_path), "--out", str(tmp_path / "v.mp4"), *argv])
    assert e.value.code == 2
    assert value in capsys.readouterr().err


def test_help_lists_the_command_and_its_options(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    assert "video" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        cli.main(["video", "--help"])
    assert e.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    for option in ("RUN", "--trials", "1,last", "--out", "FILE.mp4", "--fps", "--width", "--height", "--overwrite"):
        assert option in text, option


def test_hardware_runs_are_surrogate_simulation_or_refused(tmp_path):

    hw = hardware.init(tmp_path / "hw", ilc.Start.from_reference(experiments.REFERENCES / "fwd40.npz"),
                       ilc.Target(0.4))
    with pytest.raises(ValueError, match="hardware run with robot data"):
        viz.run_plant(hw)  # robot data: not rendered as if it were simulation
    surrogate.save(surrogate.level("paper"), hw / "surrogate.json")
    pc, source = viz.run_plant(hw)
    assert source == "paper surrogate (simulation)" and pc.mode == "3d"
    assert pc.joint_damping == surrogate.level("paper").joint_damping_nms  # the surrogate's own plant
