"""MoCap ingest: real Motive exports, synthetic exports (formats, units, Euler orders, axes), errors, robot logs."""

import csv
import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from jumpilc_core import cli
from jumpilc_core.io import mocap, trial_log
from jumpilc_core.model import robot

SHARED = Path(__file__).resolve().parents[2] / "shared" / "data" / "mocap_public"
DS1 = SHARED / "decar_dataset1_position_calibration.csv"
DS2 = SHARED / "decar_dataset2_imu_position_calibration.csv"
needs_real = pytest.mark.skipif(not (DS1.is_file() and DS2.is_file()),
                                reason=f"real Motive exports not available under {SHARED}")
INGEST_KEYS = {"frames", "dropped_frames", "rate_hz", "duration_s", "dx_m", "dz_m", "pitch_deg", "takeoff_s",
               "touchdown_s"}

# Motive -> project axes, written out by hand (rows: our x, y, z in Motive X, Y, Z), independent of the module.
MAPPING = {
    ("y", "+x"): [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
    ("y", "-x"): [[-1, 0, 0], [0, 0, 1], [0, 1, 0]],
    ("y", "+z"): [[0, 0, 1], [1, 0, 0], [0, 1, 0]],
    ("y", "-z"): [[0, 0, -1], [-1, 0, 0], [0, 1, 0]],
    ("z", "+x"): [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ("z", "-x"): [[-1, 0, 0], [0, -1, 0], [0, 0, 1]],
    ("z", "+y"): [[0, 1, 0], [-1, 0, 0], [0, 0, 1]],
    ("z", "-y"): [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
}
SCALE = {"Meters": 1.0, "Centimeters": 0.01, "Millimeters": 0.001}
ORDERS = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


# ------------------------------------------------------------------------------------------ generator
def motive_csv(pos, rot, *, frames=None, rate=120.0, fmt="1.23", rotation_type="Quaternion", units="Meters",
               rigid_body="RigidBody", timecode=False, quote=True, rot_axes=None, blank=(), nan=()) -> str:
    """Text of a Motive CSV export (CRLF) holding one rigid body plus an 'Other' body, its markers and loose markers.

    ``pos``: (N, 3) Motive-frame positions in ``units``; ``rot``: (N, 4) quaternion X, Y, Z, W or (N, 3)
    Euler angles about X, Y, Z in degrees; ``rot_axes`` the order of the rotation columns; ``blank``/``nan``:
    frame indices whose rigid-body cells are blank / 'NaN'. Data start at line 8 (1.23) or 9 (1.25).
    """
    pos, rot = np.asarray(pos, float), np.asarray(rot, float)
    n = len(pos)
    frames = np.arange(n) if frames is None else np.asarray(frames)
    euler = rotation_type != "Quaternion"
    rot_axes = rot_axes or (("X", "Y", "Z") if euler else ("X", "Y", "Z", "W"))

    def qn(name):
        return f'"{name}"' if quote or "," in name else name

    cols = []  # (type, name, id, parent, component, axis, values per frame or None, is rigid-body pose)
    for a in rot_axes:
        cols.append(("Rigid Body", rigid_body, "1", "", "Rotation", a, rot[:, "XYZW".index(a)], True))
    for i, a in enumerate("XYZ"):
        cols.append(("Rigid Body", rigid_body, "1", "", "Position", a, pos[:, i], True))
    cols.append(("Rigid Body", rigid_body, "1", "", "Mean Marker Error", "", np.full(n, 1e-4 / SCALE[units]), False))
    other_rot = np.zeros((n, 4)) if not euler else np.zeros((n, 3))
    if not euler:
        other_rot[:, 3] = 1.0
    for a in rot_axes:
        cols.append(("Rigid Body", "Other", "2", "", "Rotation", a, other_rot[:, "XYZW".index(a)], False))
    for i, a in enumerate("XYZ"):
        cols.append(("Rigid Body", "Other", "2", "", "Position", a, np.full(n, 1.0 + i), False))
    for m in (1, 2):
        for i, a in enumerate("XYZ"):
            cols.append(("Rigid Body Marker", f"{rigid_body}:Marker{m}", "1", rigid_body, "Position", a,
                         pos[:, i] + 0.01 * m, False))
        cols.append(("Rigid Body Marker", f"{rigid_body}:Marker{m}", "1", rigid_body, "Marker Quality", "",
                     np.full(n, 0.98), False))
    for m in (1, 2):
        for i, a in enumerate("XYZ"):
            cols.append(("Marker", f"{rigid_body}:Marker{m}", f"C{m}", "", "Position", a, pos[:, i] - 0.01 * m, False))

    pre = [""] if timecode else []
    meta = ["Format Version", fmt, "Take Name", "Take synthetic", "Take Notes", "", "Capture Frame Rate",
            f"{rate:.6f}", "Export Frame Rate", f"{rate:.6f}", "Capture Start Time", "2024-01-01 10.00.00.000 AM"]
    if fmt == "1.25":
        meta += ["Capture Start Frame", str(int(frames[0]))]
    meta += ["Total Frames in Take", str(n), "Total Exported Frames", str(n), "Rotation Type", rotation_type,
             "Length Units", units, "Coordinate Space", "Global"]
    lines = [",".join(meta), ""]
    lines.append(",".join(["", "Type"] + pre + [c[0] for c in cols]))
    lines.append(",".join(["", "Name"] + pre + [qn(c[1]) for c in cols]))
    lines.append(",".join(["", "ID"] + pre + [qn(c[2]) for c in cols]))
    if fmt == "1.25":
        lines.append(",".join(["", "Parent"] + pre + [qn(c[3]) if c[3] else "" for c in cols]))
    lines.append(",".join(["", ""] + pre + [c[4] for c in cols]))
    lines.append(",".join(["Frame", "Time (Seconds)"] + (["TimeCode"] if timecode else []) + [c[5] for c in cols]))
    for k in range(n):
        cells = [str(int(frames[k])), f"{frames[k] / rate:.6f}"]
        if timecode:
            cells.append(f"00:00:{int(frames[k] / rate):02d}:{int(frames[k]) % int(rate):02d}")
        for typ, name, _, _, comp, _, vals, pose in cols:
            if k in blank and name.startswith(rigid_body) and typ != "Marker":
                cells.append("")
            elif k in nan and pose:
                cells.append("NaN")
            else:
                cells.append(repr(float(vals[k])))
        lines.append(",".join(cells))
    return "\r\n".join(lines) + "\r\n"


def data_line(k: int, fmt: str = "1.23") -> int:
    """1-based file line of data row ``k`` in a generated export."""
    return (8 if fmt == "1.23" else 9) + k


def to_motive(p, R, up, fwd):
    """Project-frame positions (N, 3) and rotations (N, 3, 3) -> Motive-frame positions and rotations."""
    M = np.array(MAPPING[(up, fwd)], float)
    return p @ M, np.einsum("ji,njk,kl->nil", M, R, M)  # M^T p, M^T R M


def rot_cells(R_m, rotation_type, rot_axes=None):
    """Motive rotation cells (N, 4) X, Y, Z, W or (N, 3) Euler X, Y, Z degrees of Motive-frame rotations."""
    r = Rotation.from_matrix(R_m)
    if rotation_type == "Quaternion":
        return r.as_quat()  # scalar last: X, Y, Z, W
    ang = r.as_euler(rotation_type, degrees=True)  # intrinsic, in sequence order
    out = np.zeros((len(R_m), 3))
    for i, a in enumerate(rotation_type):
        out[:, "XYZ".index(a)] = ang[:, i]
    return out


def write(tmp: Path, text: str, name: str = "take.csv") -> Path:
    p = tmp / name
    p.write_bytes(text.encode())
    return p


def axis_angle(axis, deg):
    """(4,) Motive quaternion cells X, Y, Z, W of a rotation by ``deg`` about ``axis`` (Motive coordinates)."""
    axis = np.asarray(axis, float)
    h = math.radians(deg) / 2
    return np.array([*(axis * math.sin(h)), math.cos(h)])


def run_cli(argv, capsys):
    rc = cli.main(argv)
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


# ------------------------------------------------------------------------------------------ real exports
def raw_rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


@needs_real
@pytest.mark.parametrize("path, frames, occluded", [(DS1, 712, [4]), (DS2, 2194, [5])])
def test_real_exports(path, frames, occluded):
    take = mocap.read_take(path, "RigidBody")
    rows = raw_rows(path)
    data = rows[7:]
    assert rows[6][:2] == ["Frame", "Time (Seconds)"] and rows[3][2] == "RigidBody"
    # independent reading of the file: which frames have blank rigid-body cells
    blank = [k for k, r in enumerate(data) if all(c == "" for c in r[2:9])]
    assert blank == occluded
    assert len(take) == frames == len(data)
    assert take.rate_hz == 120.0 and take.meta["export_frame_rate_hz"] == 120.0
    assert np.flatnonzero(take.dropped).tolist() == occluded
    assert take.meta["dropped_frames"] == len(occluded) and take.meta["trimmed_frames"] == [0, 0]
    assert take.meta["rigid_body"] == "RigidBody" and take.meta["rigid_bodies"] == ["RigidBody"]
    assert take.meta["length_units"] == "Meters" and take.meta["length_scale_m"] == 1.0
    assert take.meta["format_version"] == "1.23" and take.meta["rotation_type"] == "Quaternion"
    # time = Frame / rate; the rounded Time column agrees with it
    fr = np.array([int(r[0]) for r in data])
    tcol = np.array([float(r[1]) for r in data])
    np.testing.assert_allclose(take.t, fr / 120.0, rtol=0, atol=1e-12)
    assert np.abs(tcol - fr / 120.0).max() < 1e-6 and take.meta["time_column_max_error_s"] < 1e-6
    # meters, Y-up, forward +x: ours = (X, -Z, Y), straight from the file's cells
    k = 0
    X, Y, Z = (float(data[k][j]) for j in (6, 7, 8))
    np.testing.assert_allclose(take.pos[k], [X, -Z, Y], atol=1e-12)
    qx, qy, qz, qw = (float(data[k][j]) for j in (2, 3, 4, 5))
    s = 1 if qw >= 0 else -1  # sign-normalised: w >= 0 at the first frame
    np.testing.assert_allclose(take.quat[k], s * np.array([qw, qx, -qz, qy]) / np.linalg.norm([qw, qx, qy, qz]),
                               atol=1e-12)
    # the occluded frame is interpolated between its neighbours, orientation continuous and unit
    for i in occluded:
        np.testing.assert_allclose(take.pos[i], (take.pos[i - 1] + take.pos[i + 1]) / 2, atol=1e-12)
        assert np.dot(take.quat[i], take.quat[i - 1]) > 0.999 and np.dot(take.quat[i], take.quat[i + 1]) > 0.999
    np.testing.assert_allclose(np.linalg.norm(take.quat, axis=1), 1.0, atol=1e-12)
    assert np.all(np.sum(take.quat[1:] * take.quat[:-1], axis=1) > 0)
    # a calibration take: no ballistic segment
    assert mocap.detect_flight(take) == mocap.FlightEvents(None, None)


@needs_real
def test_real_unknown_rigid_body_lists_available():
    with pytest.raises(mocap.MotiveCsvError) as e:
        mocap.read_take(DS2, "Robot")
    msg = str(e.value)
    assert msg.startswith(f"{DS2}:4:") and "'RigidBody'" in msg and "'Robot'" in msg
    assert e.value.line == 4


@needs_real
def test_real_cli_ingest_end_to_end(tmp_path, capsys):
    out = tmp_path / "trials" / "ds1.npz"
    rc, stdout, _ = run_cli(["ingest", "--mocap", str(DS1), "--rigid-body", "RigidBody", "--out", str(out)], capsys)
    assert rc == 0
    summary = json.loads(stdout.strip().splitlines()[-1])
    assert INGEST_KEYS <= set(summary)
    assert summary["frames"] == 712 and summary["dropped_frames"] == 1 and summary["rate_hz"] == 120.0
    assert summary["duration_s"] == pytest.approx(711 / 120, abs=1e-4)
    assert summary["takeoff_s"] is None and summary["touchdown_s"] is None
    assert abs(summary["dx_m"]) < 1e-3 and abs(summary["dz_m"]) < 1e-3  # a static calibration take
    log = trial_log.TrialLog.load(out)
    assert log.meta["source"] == "hardware" and log.meta["joints_available"] is False
    assert len(log) == 5926 and np.allclose(np.diff(log.t), 1e-3)
    assert summary["pitch_deg"] == pytest.approx(np.rad2deg(log.pitch[-1]), abs=0.01)
    assert not list(out.parent.glob(".*.tmp"))


@needs_real
def test_real_truncated_copy_is_rejected(tmp_path, capsys):
    text = DS1.read_bytes()
    cut = text[: text.rstrip().rfind(b",", 0, len(text) - 40)]  # the last row loses its final cells
    bad = tmp_path / "truncated.csv"
    bad.write_bytes(cut)
    out = tmp_path / "t.npz"
    rc, _, err = run_cli(["ingest", "--mocap", str(bad), "--rigid-body", "RigidBody", "--out", str(out)], capsys)
    assert rc == 1 and err.startswith(f"jumpilc: error: {bad}:719:") and "truncated" in err
    assert not out.exists()


# ------------------------------------------------------------------------------------------ conventions
@pytest.mark.parametrize("up, fwd, left_axis, fwd_axis, up_axis", [
    ("y", "+x", (0, 0, -1), (1, 0, 0), (0, 1, 0)),
    ("y", "-x", (0, 0, 1), (-1, 0, 0), (0, 1, 0)),
    ("y", "+z", (1, 0, 0), (0, 0, 1), (0, 1, 0)),
    ("z", "+x", (0, 1, 0), (1, 0, 0), (0, 0, 1)),
    ("z", "+y", (-1, 0, 0), (0, 1, 0), (0, 0, 1)),
])
@pytest.mark.parametrize("rotation_type", ["Quaternion", "XYZ", "ZYX"])
def test_nose_down_pitch_and_forward_motion(tmp_path, up, fwd, left_axis, fwd_axis, up_axis, rotation_type):
    n = 12
    s = np.linspace(0, 0.5, n)[:, None]
    pos_m = s * np.array(fwd_axis) + 0.3 * np.array(up_axis) + 0.2 * s * np.array(left_axis)
    q = np.tile(axis_angle(left_axis, 10.0), (n, 1))  # +10 deg right-hand about the robot's left axis
    rot = q if rotation_type == "Quaternion" else rot_cells(Rotation.from_quat(q).as_matrix(), rotation_type)
    f = write(tmp_path, motive_csv(pos_m, rot, rotation_type=rotation_type))
    take = mocap.read_take(f, "RigidBody", up_axis=up, forward_axis=fwd)
    np.testing.assert_allclose(np.rad2deg(mocap.pitch_from_quat(take.quat)), 10.0, atol=1e-9)
    np.testing.assert_allclose(take.pos[:, 0], s[:, 0], atol=1e-12)  # forward is +x
    np.testing.assert_allclose(take.pos[:, 1], 0.2 * s[:, 0], atol=1e-12)  # left is +y
    np.testing.assert_allclose(take.pos[:, 2], 0.3, atol=1e-12)  # up is +z
    log = mocap.build_trial_log(take)
    np.testing.assert_allclose(np.rad2deg(log.pitch), 10.0, atol=1e-6)
    np.testing.assert_allclose(log.x, 0.5 * log.t / take.t[-1], atol=1e-9)  # 1 kHz grid, CoM = MoCap position
    assert np.all(log.xd > 0)
    s_ = mocap.summarize(take)
    assert s_["dx_m"] == pytest.approx(0.5) and s_["pitch_deg"] == pytest.approx(10.0)


def test_axis_mapping_table_matches_docstring():
    for (up, fwd), m in MAPPING.items():
        np.testing.assert_array_equal(mocap.axis_mapping(up, fwd), np.array(m, float))
        assert np.linalg.det(np.array(m)) == pytest.approx(1.0)
    for up, fwd in (("y", "+y"), ("z", "-z"), ("x", "+x"), ("y", "sideways")):
        with pytest.raises(ValueError):
            mocap.axis_mapping(up, fwd)


# ------------------------------------------------------------------------------------------ round trips
quat4 = st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4).filter(lambda v: np.linalg.norm(v) > 0.2)
vec3 = st.tuples(*[st.floats(-5, 5, allow_nan=False)] * 3)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(poses=st.lists(st.tuples(vec3, quat4), min_size=2, max_size=6),
       rotation_type=st.sampled_from(("Quaternion",) + ORDERS), units=st.sampled_from(tuple(SCALE)),
       axes=st.sampled_from(tuple(MAPPING)), fmt=st.sampled_from(("1.23", "1.25")), timecode=st.booleans(),
       quote=st.booleans(), name=st.sampled_from(("RigidBody", "A1 trunk", "robot,1")),
       col_order=st.permutations("XYZ"), rate=st.sampled_from((100.0, 120.0, 240.0)))
def test_synthetic_round_trip(poses, rotation_type, units, axes, fmt, timecode, quote, name, col_order, rate):
    p = np.array([v for v, _ in poses], float)
    R = Rotation.from_quat(np.array([q for _, q in poses], float)).as_matrix()
    up, fwd = axes
    p_m, R_m = to_motive(p, R, up, fwd)
    if rotation_type != "Quaternion":  # stay away from gimbal lock, where Euler cells lose precision
        mid = Rotation.from_matrix(R_m).as_euler(rotation_type, degrees=True)[:, 1]
        assume(np.all(np.abs(np.abs(mid) - 90) > 1.0))
    rot = rot_cells(R_m, rotation_type)
    rot_axes = tuple(col_order) if rotation_type != "Quaternion" else None
    text = motive_csv(p_m / SCALE[units], rot, rate=rate, fmt=fmt, rotation_type=rotation_type, units=units,
                      rigid_body=name, timecode=timecode, quote=quote, rot_axes=rot_axes)
    with tempfile.TemporaryDirectory() as d:
        take = mocap.read_take(write(Path(d), text), name, up_axis=up, forward_axis=fwd)
    assert len(take) == len(p) and not take.dropped.any() and take.rate_hz == rate
    np.testing.assert_allclose(take.t, np.arange(len(p)) / rate, atol=1e-12)
    np.testing.assert_allclose(take.pos, p, atol=1e-6)
    np.testing.assert_allclose(trial_log.quat_to_matrix(take.quat), R, atol=1e-6)
    assert take.quat[0, 0] >= 0 and take.meta["format_version"] == fmt
    assert take.meta["extra_columns"] == (["TimeCode"] if timecode else [])
    assert take.meta["rigid_bodies"] == sorted([name, "Other"])


def test_formats_units_and_up_axis_explicit(tmp_path):
    """1.25 with Parent row + TimeCode + millimetres + Z-up + Euler ZYX, read back exactly."""
    p = np.array([[0.1, 0.2, 0.3], [0.4, -0.5, 0.6], [1.0, 1.5, 0.25]])
    R = Rotation.from_euler("zyx", [[10, 20, 30], [-40, 5, 60], [0, 0, 0]], degrees=True).as_matrix()
    p_m, R_m = to_motive(p, R, "z", "+x")
    f = write(tmp_path, motive_csv(p_m * 1000, rot_cells(R_m, "ZYX"), fmt="1.25", rotation_type="ZYX",
                                   units="Millimeters", timecode=True))
    assert f.read_text().splitlines()[5].startswith(",Parent,")
    take = mocap.read_take(f, "RigidBody", up_axis="z")
    np.testing.assert_allclose(take.pos, p, atol=1e-12)
    np.testing.assert_allclose(trial_log.quat_to_matrix(take.quat), R, atol=1e-12)
    assert take.meta["length_units"] == "Millimeters" and take.meta["extra_columns"] == ["TimeCode"]
    f2 = write(tmp_path, motive_csv(p_m * 100, rot_cells(R_m, "Quaternion"), units="Centimeters"), "cm.csv")
    np.testing.assert_allclose(mocap.read_take(f2, "RigidBody", up_axis="z").pos, p, atol=1e-12)


def test_marker_to_com_and_origin(tmp_path):
    n = 5
    pos_m = np.column_stack([np.linspace(1, 2, n), np.full(n, 0.3), np.zeros(n)])  # Y-up
    q = np.tile(axis_angle((0, 1, 0), 90.0), (n, 1))  # yaw +90 deg: the robot faces our +y
    f = write(tmp_path, motive_csv(pos_m, q))
    base = mocap.read_take(f, "RigidBody")
    com = mocap.read_take(f, "RigidBody", marker_to_com=(0.1, 0.0, -0.02))
    np.testing.assert_allclose(com.pos - base.pos, np.tile([0.0, 0.1, -0.02], (n, 1)), atol=1e-12)
    first = mocap.read_take(f, "RigidBody", origin="first")
    np.testing.assert_allclose(first.pos[0], 0.0, atol=1e-12)
    xy = mocap.read_take(f, "RigidBody", origin="first_xy")
    np.testing.assert_allclose(xy.pos[:, 2], 0.3, atol=1e-12)
    np.testing.assert_allclose(xy.pos[0, :2], 0.0, atol=1e-12)
    pt = mocap.read_take(f, "RigidBody", origin=(1.0, 0.0, 0.1))
    np.testing.assert_allclose(pt.pos, base.pos - [1.0, 0.0, 0.1], atol=1e-12)


# ------------------------------------------------------------------------------------------ gaps
def spinning_take(n=30, rate=120.0):
    """Motive cells of a body moving along X at 1 m/s and spinning about Y at 2 rad/s (Y-up)."""
    t = np.arange(n) / rate
    pos_m = np.column_stack([t, np.full(n, 0.3), np.zeros(n)])
    q = np.array([axis_angle((0, 1, 0), math.degrees(2.0 * ti)) for ti in t])
    return t, pos_m, q


def test_short_gaps_interpolated_and_flagged(tmp_path):
    t, pos_m, q = spinning_take()
    full = mocap.read_take(write(tmp_path, motive_csv(pos_m, q), "full.csv"), "RigidBody")
    gaps = {10, 11, 12}
    f = write(tmp_path, motive_csv(pos_m, q, blank=gaps, nan={20}))
    take = mocap.read_take(f, "RigidBody")
    assert np.flatnonzero(take.dropped).tolist() == [10, 11, 12, 20]
    np.testing.assert_allclose(take.pos, full.pos, atol=1e-12)  # linear motion: lerp is exact
    np.testing.assert_allclose(take.quat, full.quat, atol=1e-12)  # constant-rate spin: slerp is exact
    # frames absent from the Frame column are occluded frames too
    keep = [k for k in range(len(t)) if k not in (5, 6)]
    f2 = write(tmp_path, motive_csv(pos_m[keep], q[keep], frames=np.array(keep)), "holes.csv")
    take2 = mocap.read_take(f2, "RigidBody")
    assert len(take2) == len(t) and np.flatnonzero(take2.dropped).tolist() == [5, 6]
    np.testing.assert_allclose(take2.pos, full.pos, atol=1e-12)
    # leading/trailing occlusions cannot be interpolated: trimmed
    f3 = write(tmp_path, motive_csv(pos_m, q, blank={0, 1, 29}), "edges.csv")
    take3 = mocap.read_take(f3, "RigidBody")
    assert len(take3) == 27 and take3.meta["trimmed_frames"] == [2, 1] and take3.t[0] == pytest.approx(2 / 120)


def test_long_gap_limit(tmp_path):
    t, pos_m, q = spinning_take()
    f = write(tmp_path, motive_csv(pos_m, q, blank=set(range(10, 16))))  # 6 frames = 50 ms: allowed
    assert mocap.read_take(f, "RigidBody").dropped.sum() == 6
    f = write(tmp_path, motive_csv(pos_m, q, blank=set(range(10, 17))))  # 7 frames = 58 ms
    with pytest.raises(mocap.MotiveCsvError) as e:
        mocap.read_take(f, "RigidBody")
    assert e.value.line == data_line(10) and str(e.value).startswith(f"{f}:{data_line(10)}:")
    assert mocap.read_take(f, "RigidBody", max_gap_s=0.1).dropped.sum() == 7
    with pytest.raises(mocap.MotiveCsvError, match="50 ms"):
        mocap.read_take(f, "RigidBody", max_gap_s=0.05)


# ------------------------------------------------------------------------------------------ resample, velocities
def test_resample_and_velocities(tmp_path):
    t, pos_m, q = spinning_take(n=25)
    take = mocap.read_take(write(tmp_path, motive_csv(pos_m, q)), "RigidBody")
    r = mocap.resample(take, 1000.0)
    assert r.rate_hz == 1000.0 and len(r) == int(24 / 120 * 1000) + 1
    np.testing.assert_allclose(np.diff(r.t), 1e-3, atol=1e-12)
    np.testing.assert_allclose(r.pos[:, 0], r.t, atol=1e-12)
    np.testing.assert_allclose(mocap.pitch_from_quat(r.quat), 0.0, atol=1e-12)
    lin, ang = mocap.take_velocities(r)
    np.testing.assert_allclose(lin, np.tile([1.0, 0.0, 0.0], (len(r), 1)), atol=1e-9)
    # spin about Motive +Y = our +z (up) at 2 rad/s
    np.testing.assert_allclose(ang, np.tile([0.0, 0.0, 2.0], (len(r), 1)), atol=1e-9)
    # a dropped sample marks the resampled samples it influences
    gap = mocap.read_take(write(tmp_path, motive_csv(pos_m, q, blank={10}), "gap.csv"), "RigidBody")
    rg = mocap.resample(gap)
    flagged = rg.t[rg.dropped]
    assert flagged.min() > 9 / 120 and flagged.max() < 11 / 120


# ------------------------------------------------------------------------------------------ flight detection
def jump_trajectory(rate=120.0, noise=1e-4, seed=0):
    """Motive cells (Y-up, forward +x) of a stand - push - flight - land - stand vertical CoM profile."""
    g, z0, t_push, t_to, a_push, a_land, z_td = 9.81, 0.3, 0.4, 0.55, 15.0, 30.0, 0.40
    v_to = a_push * (t_to - t_push)
    z_to = z0 + 0.5 * a_push * (t_to - t_push) ** 2
    tau = (v_to + math.sqrt(v_to**2 + 2 * g * (z_to - z_td))) / g
    t_td = t_to + tau
    v_td = v_to - g * tau
    t = np.arange(int(1.5 * rate)) / rate
    z = np.full_like(t, z0)
    x = np.zeros_like(t)
    m = (t >= t_push) & (t < t_to)
    z[m] = z0 + 0.5 * a_push * (t[m] - t_push) ** 2
    m = (t >= t_to) & (t < t_td)
    z[m] = z_to + v_to * (t[m] - t_to) - 0.5 * g * (t[m] - t_to) ** 2
    x[m] = 1.0 * (t[m] - t_to)
    t_stop = t_td - v_td / a_land
    m = (t >= t_td) & (t < t_stop)
    z[m] = z_td + v_td * (t[m] - t_td) + 0.5 * a_land * (t[m] - t_td) ** 2
    x[t >= t_td] = t_td - t_to
    z[t >= t_stop] = z_td - v_td**2 / (2 * a_land)
    z = z + np.random.default_rng(seed).normal(0, noise, len(t))
    pos_m = np.column_stack([x, z, np.zeros_like(t)])
    q = np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))
    return pos_m, q, t_to, t_td


def test_detect_flight_from_vertical_trajectory(tmp_path, capsys):
    pos_m, q, t_to, t_td = jump_trajectory()
    f = write(tmp_path, motive_csv(pos_m, q))
    take = mocap.read_take(f, "RigidBody")
    fl = mocap.detect_flight(take)
    assert fl.takeoff_s == pytest.approx(t_to, abs=0.02) and fl.touchdown_s == pytest.approx(t_td, abs=0.02)
    log = mocap.build_trial_log(take)  # no foot forces: events from the MoCap fallback
    assert log.meta["events_from"] == "mocap_vertical_acceleration"
    assert log.takeoff_t == pytest.approx(fl.takeoff_s) and log.touchdown_t == pytest.approx(fl.touchdown_s)
    assert log.meta["landing_pitch"] == pytest.approx(0.0, abs=1e-9) and not log.bad_landing
    out = tmp_path / "jump.npz"
    rc, stdout, _ = run_cli(["ingest", "--mocap", str(f), "--rigid-body", "RigidBody", "--out", str(out)], capsys)
    s = json.loads(stdout.strip().splitlines()[-1])
    assert rc == 0 and s["takeoff_s"] == pytest.approx(t_to, abs=0.02)
    assert s["dx_m"] == pytest.approx(t_td - t_to, abs=1e-3)
    # no flight: standing still, or a segment shorter than 50 ms
    still = mocap.read_take(write(tmp_path, motive_csv(np.tile([0, 0.3, 0], (60, 1)), q[:60]), "still.csv"),
                            "RigidBody")
    assert mocap.detect_flight(still) == mocap.FlightEvents(None, None)
    assert mocap.detect_flight(take, min_flight_s=1.0) == mocap.FlightEvents(None, None)


# ------------------------------------------------------------------------------------------ bad input
def _good(**kw):
    t, pos_m, q = spinning_take(n=12)
    return motive_csv(pos_m, q, **kw)


def _case_truncated():
    text = _good()
    return text[: len(text) - 25], data_line(11), "truncated"


def _case_missing_name_row():
    lines = _good().split("\r\n")
    del lines[3]
    return "\r\n".join(lines), 6, "Name"


def _case_missing_axis_row():
    lines = _good().split("\r\n")
    del lines[6]
    return "\r\n".join(lines), 7, "axis row"


def _case_rotation_type():
    return _good().replace("Rotation Type,Quaternion", "Rotation Type,Matrix", 1), 1, "Rotation Type"


def _case_units():
    return _good().replace("Length Units,Meters", "Length Units,Furlongs", 1), 1, "Length Units"


def _case_non_monotonic():
    lines = _good().split("\r\n")
    lines[data_line(5) - 1], lines[data_line(6) - 1] = lines[data_line(6) - 1], lines[data_line(5) - 1]
    return "\r\n".join(lines), data_line(6), "non-monotonic"


def _case_nan_burst():
    t, pos_m, q = spinning_take(n=20)
    return motive_csv(pos_m, q, nan=set(range(3, 12))), data_line(3), "NaN"


def _case_missing_rigid_body():
    return _good(rigid_body="Dog"), 4, "available rigid bodies: 'Dog', 'Other'"


def _case_time_column():
    return _good().replace("Export Frame Rate,120.000000", "Export Frame Rate,60.000000", 1), data_line(1), "Time"


def _case_cut_in_last_cell():  # every cell there, the last one cut short: it would still parse as a number
    return _good()[:-4], data_line(11), "no line end"


def _case_short_at_row_boundary():  # cut after a complete row: parses cleanly, but 3 of 12 frames are missing
    lines = _good().split("\r\n")
    del lines[data_line(9) - 1: data_line(11)]
    return "\r\n".join(lines), data_line(8), "Total Exported Frames"


def _case_euler_on_quaternion_export():
    return _good().replace("Rotation Type,Quaternion", "Rotation Type,XYZ", 1), 7, "Rotation W"


BAD = {"truncated": _case_truncated, "missing_name_row": _case_missing_name_row,
       "cut_in_last_cell": _case_cut_in_last_cell, "short_at_row_boundary": _case_short_at_row_boundary,
       "euler_on_quaternion_export": _case_euler_on_quaternion_export,
       "missing_axis_row": _case_missing_axis_row, "rotation_type": _case_rotation_type, "units": _case_units,
       "non_monotonic": _case_non_monotonic, "nan_burst": _case_nan_burst,
       "missing_rigid_body": _case_missing_rigid_body, "time_column": _case_time_column}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_names_file_and_line(tmp_path, capsys, case):
    text, line, needle = BAD[case]()
    f = write(tmp_path, text)
    with pytest.raises(mocap.MotiveCsvError) as e:
        mocap.read_take(f, "RigidBody")
    assert isinstance(e.value, ValueError) and e.value.line == line
    assert str(e.value).startswith(f"{f}:{line}: ") and needle in str(e.value), str(e.value)
    out_dir = tmp_path / "out"
    out = out_dir / "trial.npz"
    rc, stdout, err = run_cli(["ingest", "--mocap", str(f), "--rigid-body", "RigidBody", "--out", str(out)], capsys)
    assert rc == 1 and stdout == ""
    assert err.startswith(f"jumpilc: error: {f}:{line}: ") and len(err.strip().splitlines()) == 1
    assert not out.exists() and not (out_dir.exists() and any(out_dir.iterdir()))


def test_trimmed_occlusions_are_in_the_ingest_summary(tmp_path, capsys):
    t, pos_m, q = spinning_take(n=20)
    f = write(tmp_path, motive_csv(pos_m, q, blank={0, 1, 19}))
    take = mocap.read_take(f, "RigidBody")
    assert len(take) == 17 and mocap.summarize(take)["trimmed_frames"] == [2, 1]
    argv = ["ingest", "--mocap", str(f), "--rigid-body", "RigidBody", "--out", str(tmp_path / "o.npz")]
    rc, stdout, _ = run_cli(argv, capsys)
    assert rc == 0 and json.loads(stdout.strip().splitlines()[-1])["trimmed_frames"] == [2, 1]


def test_cli_refuses_overwrite(tmp_path, capsys):
    f = write(tmp_path, _good())
    out = tmp_path / "trial.npz"
    argv = ["ingest", "--mocap", str(f), "--rigid-body", "RigidBody", "--out", str(out)]
    assert run_cli(argv, capsys)[0] == 0
    before = out.read_bytes()
    rc, _, err = run_cli(argv, capsys)
    assert rc == 1 and "exists" in err and "--overwrite" in err and out.read_bytes() == before
    assert run_cli([*argv, "--overwrite", "--forward-axis=-x"], capsys)[0] == 0
    assert trial_log.TrialLog.load(out).x[-1] < trial_log.TrialLog.load(out).x[0]  # moving along Motive +X = backwards


# ------------------------------------------------------------------------------------------ robot log
def make_robot_log(n=50, rate=500.0, t0=0.0, seed=1, optional=True):
    rng = np.random.default_rng(seed)
    t = t0 + np.arange(n) / rate
    return mocap.RobotLog(t=t, q=rng.normal(size=(n, 12)), qd=rng.normal(size=(n, 12)), tau=rng.normal(size=(n, 12)),
                          tau_cmd=rng.normal(size=(n, 12)) if optional else None,
                          foot_force_z=rng.uniform(0, 80, size=(n, 4)) if optional else None,
                          phase=rng.integers(0, 4, n) if optional else None)


@pytest.mark.parametrize("optional", [True, False])
def test_robot_log_round_trip(tmp_path, optional):
    log = make_robot_log(optional=optional)
    p = mocap.write_robot_log(tmp_path / "robot.csv", log)
    header = p.read_text().splitlines()[0].split(",")
    assert header[:2] == ["time", f"q_{robot.JOINT_NAMES[0]}"] and ("foot_force_FR_z" in header) == optional
    back = mocap.read_robot_log(p)
    for k in ("t", "q", "qd", "tau", "tau_cmd", "foot_force_z", "phase"):
        a, b = getattr(log, k), getattr(back, k)
        assert (a is None and b is None) or np.array_equal(a, b), k
    with pytest.raises(FileExistsError):
        mocap.write_robot_log(p, log)


def test_robot_log_errors(tmp_path):
    p = mocap.write_robot_log(tmp_path / "robot.csv", make_robot_log())
    lines = p.read_text().splitlines()
    header = lines[0].split(",")
    j = header.index("qd_FL_calf_joint")
    drop = "\n".join(",".join(c for i, c in enumerate(ln.split(",")) if i != j) for ln in lines) + "\n"
    bad = tmp_path / "missing.csv"
    bad.write_text(drop)
    with pytest.raises(mocap.RobotLogError) as e:
        mocap.read_robot_log(bad)
    assert str(e.value).startswith(f"{bad}:1: missing columns: qd_FL_calf_joint")
    j = header.index("foot_force_RL_z")
    bad.write_text("\n".join(",".join(c for i, c in enumerate(ln.split(",")) if i != j) for ln in lines) + "\n")
    with pytest.raises(mocap.RobotLogError, match=r":1: incomplete optional columns foot_force_z"):
        mocap.read_robot_log(bad)
    swapped = lines[:]
    swapped[3], swapped[4] = swapped[4], swapped[3]
    bad.write_text("\n".join(swapped) + "\n")
    with pytest.raises(mocap.RobotLogError, match=rf"^{bad}:5: .*increase strictly"):
        mocap.read_robot_log(bad)
    bad.write_text("\n".join(lines[:10] + [lines[10][:30]]) + "\n")
    with pytest.raises(mocap.RobotLogError, match=rf"^{bad}:11: .*truncated"):
        mocap.read_robot_log(bad)


def test_align_and_build_trial_log_with_robot_log(tmp_path):
    rate = 120.0
    t, pos_m, q = spinning_take(n=121, rate=rate)  # MoCap 0..1 s
    take = mocap.resample(mocap.read_take(write(tmp_path, motive_csv(pos_m, q)), "RigidBody"), 1000.0)
    n = 601
    tr = np.arange(n) / 500.0  # robot clock 0..1.2 s
    a, b = np.arange(12) * 0.1, np.linspace(-1, 1, 12)
    ff = np.where(((tr >= 0.3) & (tr < 0.5))[:, None], 0.0, 60.0) * np.ones((1, 4))
    rl = mocap.RobotLog(t=tr, q=a + np.outer(tr, b), qd=np.tile(b, (n, 1)), tau=np.outer(tr, b),
                        foot_force_z=ff, phase=(tr >= 0.3).astype(int) + (tr >= 0.5))
    offset = 0.25  # MoCap time = robot time + 0.25 s: overlap 0.25..1.0 s
    tk, al = mocap.align(take, rl, offset_s=offset)
    assert tk.t[0] == pytest.approx(0.25) and tk.t[-1] == pytest.approx(1.0) and np.array_equal(al.t, tk.t)
    np.testing.assert_allclose(al.q, a + np.outer(tk.t - offset, b), atol=1e-12)
    np.testing.assert_array_equal(al.phase, (tk.t - offset >= 0.3 - 1e-12).astype(int) + (tk.t - offset >= 0.5 - 1e-12))
    with pytest.raises(ValueError, match="no overlap"):
        mocap.align(take, rl, offset_s=5.0)
    log = mocap.build_trial_log(take, rl, offset_s=offset, meta={"target_m": 0.3})
    assert log.meta["source"] == "hardware" and log.meta["events_from"] == "foot_force"
    assert log.meta["joints_available"] is True and log.meta["target_m"] == 0.3
    assert log.meta["t0_s"] == pytest.approx(0.25)
    assert len(log) == len(tk) and log.t[0] == 0.0
    np.testing.assert_allclose(log.q, al.q)
    np.testing.assert_allclose(log.tau_applied, al.tau)
    assert log.takeoff_t == pytest.approx(0.3 + offset - 0.25, abs=2e-3)
    assert log.touchdown_t == pytest.approx(0.5 + offset - 0.25, abs=2e-3)
    np.testing.assert_allclose(log.x, tk.pos[:, 0], atol=1e-12)  # the log's CoM is the MoCap CoM
    np.testing.assert_allclose(log.z, tk.pos[:, 2], atol=1e-12)
    np.testing.assert_allclose(log.xd[1:-1], 1.0, atol=1e-9)
    with pytest.raises(ValueError, match="hardware"):
        mocap.build_trial_log(take, meta={"source": "simulation"})
    saved = trial_log.TrialLog.load(log.save(tmp_path / "hw.npz"))
    assert saved.equals(log)
