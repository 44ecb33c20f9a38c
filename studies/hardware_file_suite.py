"""How many damaged takes, robot logs and references the hardware loop refuses, reads correctly or ingests wrong (issue 43).

Each variant is one realistic damage to one file of a trial (cut, lines lost or repeated, bytes flipped, a value
NaN, infinite or far off, a unit or an axis mislabelled, columns swapped, the clock shifted, another trial's or
run's file): Motive CSV takes (the surrogate's and the two public Motive exports of ``../shared``), C3D takes
(ezc3d's writer), robot logs as CSV and as ROS 2 bags (rosbags' writer: sqlite3 and MCAP), and MATLAB references
in the lab's layout. A take or a log goes through what ``jumpilc hw next-trial`` does before the learner
(:class:`jumpilc_core.hardware.MotiveFiles`: read, check against the robot and the pending command, settle the
clock, build the trial log) with the other file of the trial intact; a reference through ``reference import``.

Outcomes, against the intact files read the same way:

* **refused**: an error whose message names the file;
* **read correctly**: accepted, and the trial agrees with the intact files' (the trunk's x and z within 5 mm and
  its pitch within 1 deg at every sample, plus what its motion covers in the clock tolerance; e_x, e_z within a
  quarter of their tolerances, 0.25 and 0.5 cm, e_theta within 0.5 deg; the joints within 0.02 rad, the torques
  1 N*m, the foot forces 10 N where both files have them, as the learner reads them: each leg pair's left and right
  averaged, so a left/right swap, which a symmetric jump cannot show, reads as the mirrored robot it is);
  a reference: the same arrays to 1e-5 rad or m (angles, positions), 1e-4 in rates, 0.1 N and 0.1 N*m (a byte's
  flip in a float's last digits changes nothing the learner could see, and no checksum in a .mat tells it);
* **silently wrong**: accepted with numbers outside those bounds (the count the loop must keep at 0);
* an error that does not name the file counts as **unclear** (also kept at 0).

``main()`` writes ``studies/results/hardware_file_suite.md``; ``tests/test_file_suite.py`` runs every third variant.
The trial: trial 1 of a forward 60 cm run on the paper surrogate (simulation).
"""

from __future__ import annotations

import dataclasses
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

CHOOSES: tuple[str, ...] = ()
"""The tuned values this study chose (none: it measures; every tuned value is chosen by make tuning on the tuning set)."""

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

PUBLIC = ROOT.parent / "shared" / "data" / "mocap_public"
LAB = ROOT.parent / "shared" / "data" / "drcl_a1_references"
FORMATS = ("Motive CSV", "Motive CSV (public exports)", "C3D", "robot-log CSV", "ROS 2 bag", ".mat reference")
OUTCOMES = ("refused", "read correctly", "silently wrong", "unclear")


# ------------------------------------------------------------------------------------------------- the trial
@dataclasses.dataclass
class Trial:
    """The intact trial: run folder (trial 1 pending), take, robot log, their C3D and bag copies, the reference."""

    run: Path
    take: Path
    log: Path
    c3d: Path
    bag: Path
    bag_sqlite: Path
    other_log: Path  # another run's trial 1 (mild surrogate): a log of another command
    mat: Path
    work: Path


def make_trial(work: Path) -> Trial:
    """Run trial 1 of a forward 60 cm run on the paper surrogate and write its files in every format."""
    import scipy.io

    from jumpilc_core import experiments, hardware, ilc, to
    from jumpilc_core.io import mocap
    from jumpilc_core.sim import surrogate
    from jumpilc_core.to import mat_import

    run = work / "run"
    hardware.init(run, ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz"), ilc.Target(0.6))
    take, log = hardware.surrogate_run_trial(run, surrogate.level("paper"))
    tk = mocap.read_take(take, "Robot")
    c3d = mocap.write_c3d(work / "take.c3d", tk.t, tk.pos, tk.quat)
    rl = mocap.read_robot_log(log)
    bag = mocap.write_bag(work / "bag_mcap", rl, storage="mcap")
    bag_sqlite = mocap.write_bag(work / "bag_sqlite", rl, storage="sqlite3")
    other = work / "other"
    hardware.init(other, ilc.Start.from_reference(experiments.REFERENCES / "fwd60.npz"), ilc.Target(0.6))
    _, other_log = hardware.surrogate_run_trial(other, surrogate.level("mild"))
    mat = work / "ref.mat"
    src = LAB / "jumpingFull_A1_1ms_h00_d60_interp.mat"
    if src.is_file():
        raw = scipy.io.loadmat(src)
        scipy.io.savemat(mat, {k: raw[k] for k in ("Q", "F", "tau", "pf", "vf")})
    else:  # our forward 60 cm in the lab's layout
        scipy.io.savemat(mat, mat_import.lab_layout(to.Reference.load(experiments.REFERENCES / "fwd60.npz")))
    return Trial(run, take, log, c3d, bag, bag_sqlite, other_log, mat, work)


# ----------------------------------------------------------------------------------------------- evaluation
def ingest(trial: Trial, take: Path, log: Path | None, offset=None):
    """The trial log ``jumpilc hw next-trial`` would build from these files (everything before the learner)."""
    from jumpilc_core import hardware, ilc
    from jumpilc_core.hardware import loop

    cfg_d, start, cfg, target = loop._load(trial.run)
    src = hardware.MotiveFiles(1, take, log, "Robot", {}, str(trial.run), offset_s=offset,
                               params=start.robot_params.nominal(),
                               clock_tolerance_s=loop.clock_tolerance(start, target, cfg),
                               body_ref=start.target_state(target, cfg.target_velocity_shift))
    cmd = ilc.load_command(trial.run, 1)
    log = src.trial(1, cmd)
    row = ilc.summary_row(1, 1, log, start.target_state(target, cfg.target_velocity_shift), ilc.Schedule.of(cmd).n,
                          None)
    return log, row


def _pairs(log, key: str) -> np.ndarray:
    """What the learner reads of a per-joint or per-foot array: the left/right means of each pair's joints (sagittal,
    abduction as its magnitude) or each pair's summed normal force."""
    a = getattr(log, key)
    if key == "foot_force":
        fz = a[:, :, 2]
        return np.stack([fz[:, 0] + fz[:, 1], fz[:, 2] + fz[:, 3]], axis=1)
    j = a.reshape(-1, 4, 3)
    return np.concatenate([(j[:, 0::2, 1:] + j[:, 1::2, 1:]).reshape(len(a), -1) / 2,
                           (np.abs(j[:, 0::2, :1]) + np.abs(j[:, 1::2, :1])).reshape(len(a), -1) / 2], axis=1)


def agree(a, ra, b, rb, names=("q", "qd", "tau_applied"), clock_tolerance_s: float = 0.0) -> str | None:
    """None if trial log ``b`` (row ``rb``) agrees with ``a`` (``ra``) within the suite's bounds, else what differs.

    The trunk's x, z within 5 mm plus its speed times the clock tolerance (a clock offset found within the tolerance
    moves a sample by that much), pitch within 1 deg plus its rate times the tolerance; the row's errors at N within
    a quarter of their tolerances; the joints, torques and foot forces as the learner reads them (:func:`_pairs`).
    """
    n = min(len(a), len(b))
    for key, rate, tol in (("x", "xd", 0.005), ("z", "zd", 0.005), ("pitch", "pitchd", np.deg2rad(1.0))):
        d = np.abs(getattr(a, key)[:n] - getattr(b, key)[:n])
        lim = tol + np.abs(getattr(a, rate)[:n]) * clock_tolerance_s
        if (d > lim).any():
            i = int(np.argmax(d - lim))
            return f"{key} off by {d[i]:.4g} at t = {a.t[i]:.3f} s"
    for key, tol in (("e_x_cm", 0.25), ("e_z_cm", 0.5), ("e_theta_deg", 0.5)):
        if abs(ra[key] - rb[key]) > tol:
            return f"{key} {rb[key]:.3f} against {ra[key]:.3f}"
    for key, tol in (("q", 0.02), ("qd", 2.0), ("tau_applied", 1.0), ("tau_cmd", 1.0), ("foot_force", 10.0)):
        if key in names:
            d = float(np.abs(_pairs(a, key)[:n] - _pairs(b, key)[:n]).max())
            if d > tol:
                return f"{key} off by {d:.4g}"
    return None


def classify(fn, path: Path) -> tuple[str, str]:
    """(outcome, detail) of calling ``fn()`` (None: accepted and agreeing; a string: accepted, what differs)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            diff = fn()
    except Exception as e:  # noqa: BLE001 - every refusal is counted, its message judged
        msg = str(e)
        return ("refused" if str(path) in msg or path.name in msg else "unclear"), f"{type(e).__name__}: {msg}"
    return ("read correctly", "") if diff is None else ("silently wrong", diff)


# ------------------------------------------------------------------------------------------------- variants
def _rows(path: Path) -> tuple[list[str], str]:
    text = path.read_bytes().decode("utf-8")
    nl = "\r\n" if "\r\n" in text else "\n"
    return text.split(nl), nl


def _write(dest: Path, rows: list[str], nl: str) -> Path:
    dest.write_bytes(nl.join(rows).encode())
    return dest


def _cells(rows, i, fn, cols):
    c = rows[i].split(",")
    for j in cols:
        c[j] = fn(c[j])
    rows[i] = ",".join(c)


def motive_variants(src: Path, out: Path, first_data: int, pos_cols=(6, 7, 8), quat_cols=(2, 3, 4, 5),
                    semantic: bool = True) -> dict:
    """name -> a damaged copy of the Motive export ``src`` (its data rows start at line ``first_data`` + 1).

    ``semantic``: also the mislabels only a jump can show wrong (units, frame rate, axes, quaternion order); a public
    export is not a jump, and without a robot nothing can tell them from a true capture."""
    rows, nl = _rows(src)
    data = rows[first_data:]
    n = len([r for r in data if r.strip()])
    mid = first_data + n // 2
    raw = src.read_bytes()
    v: dict[str, Path] = {}

    def put(name, rs=None, blob=None):
        p = out / f"{name}.csv"
        if blob is not None:
            p.write_bytes(blob)
        else:
            _write(p, rs, nl)
        v[name] = p

    for f in (0.1, 0.5, 0.9, 0.999):
        put(f"cut at {100 * f:g}% of its bytes", blob=raw[: int(len(raw) * f)])
    put("last 20 rows cut at a row boundary", rows[:first_data + n - 20] + [""])
    put("empty", blob=b"")
    put("header only", rows[:first_data] + [""])
    put("one data row lost", rows[:mid] + rows[mid + 1:])
    put("30 data rows lost (125 ms at 240 Hz)", rows[:mid] + rows[mid + 30:])
    put("a data row repeated", rows[:mid + 1] + rows[mid:])
    r = rows[:]
    r[mid], r[mid + 1] = r[mid + 1], r[mid]
    put("two data rows swapped", r)
    for name, val in (("a position NaN", "nan"), ("a position inf", "inf"), ("a position 1e308", "1e308"),
                      ("a position text", "abc")):
        r = rows[:]
        _cells(r, mid, lambda c, val=val: val, [pos_cols[0]])
        put(name, r)
    for name, dv in (("a 99 m spike in one frame", 99.0), ("a 5 cm spike in one frame", 0.05),
                     ("a 2 cm spike in one frame", 0.02)):
        r = rows[:]
        _cells(r, mid, lambda c, dv=dv: repr(float(c) + dv), [pos_cols[2]])
        put(name, r)
    r = rows[:]
    _cells(r, mid, lambda c: "0.7071", [quat_cols[0]])
    _cells(r, mid, lambda c: "0.7071", [quat_cols[3]])
    put("one frame's orientation turned 90 deg", r)
    head = rows[0]
    if not semantic:
        return _common_tail(v, put, rows, data, first_data, raw)
    for name, a, b in (("Length Units Centimeters (data in m)", "Length Units,Meters", "Length Units,Centimeters"),
                       ("Length Units Millimeters (data in m)", "Length Units,Meters", "Length Units,Millimeters"),
                       ("Rotation Type XYZ (quaternion data)", "Rotation Type,Quaternion", "Rotation Type,XYZ"),
                       ("Coordinate Space Local", "Coordinate Space,Global", "Coordinate Space,Local")):
        if a in head:
            put(name, [head.replace(a, b)] + rows[1:])
    rate = head.split("Export Frame Rate,")[1].split(",")[0]
    put("Export Frame Rate halved (Time column kept)",
        [head.replace(f"Export Frame Rate,{rate}", f"Export Frame Rate,{float(rate) / 2:.6f}")] + rows[1:])
    r = [head.replace(f"Export Frame Rate,{rate}", f"Export Frame Rate,{float(rate) / 2:.6f}")] + rows[1:first_data]
    for row in rows[first_data:]:
        c = row.split(",")
        if len(c) > 2 and c[1]:
            c[1] = f"{2 * float(c[1]):.6f}"
        r.append(",".join(c))
    put("frame rate and Time column halved together (time stretched)", r)
    for scale, name in ((100.0, "all positions x100 (cm labelled m)"), (0.001, "all positions x0.001 (km labelled m)")):
        r = rows[:first_data]
        for row in rows[first_data:]:
            c = row.split(",")
            if len(c) > pos_cols[2] and c[pos_cols[0]].strip():
                for j in pos_cols:
                    c[j] = repr(float(c[j]) * scale)
            r.append(",".join(c))
        put(name, r)
    r = rows[:first_data]
    for row in rows[first_data:]:
        c = row.split(",")
        if len(c) > pos_cols[2] and c[pos_cols[0]].strip():
            c[pos_cols[1]], c[pos_cols[2]] = c[pos_cols[2]], c[pos_cols[1]]
        r.append(",".join(c))
    put("position Y and Z columns swapped", r)
    r = rows[:first_data]
    for row in rows[first_data:]:
        c = row.split(",")
        if len(c) > pos_cols[2] and c[pos_cols[0]].strip():
            c[pos_cols[0]] = repr(-float(c[pos_cols[0]]))
            c[quat_cols[2]] = repr(-float(c[quat_cols[2]]))
            c[quat_cols[1]] = repr(-float(c[quat_cols[1]]))
        r.append(",".join(c))
    put("X mirrored (the robot facing -x)", r)
    r = rows[:first_data]
    for row in rows[first_data:]:
        c = row.split(",")
        if len(c) > quat_cols[3] and c[quat_cols[0]].strip():
            c[quat_cols[0]], c[quat_cols[3]] = c[quat_cols[3]], c[quat_cols[0]]
        r.append(",".join(c))
    put("quaternion W and X columns swapped", r)
    return _common_tail(v, put, rows, data, first_data, raw)


def _common_tail(v: dict, put, rows: list[str], data: list[str], first_data: int, raw: bytes) -> dict:
    """The header and byte damage every Motive export gets."""
    put("the rigid body renamed", [rows[0]] + [x.replace("Robot", "Robo").replace("RigidBody", "RigidBod") for x in
                                               rows[1:first_data]] + rows[first_data:])
    put("the axis row lost", [x for i, x in enumerate(rows) if i != first_data - 1])
    put("the Type row lost", [x for x in rows if not x.startswith(",Type,")])
    put("an extra cell on every data row", rows[:first_data] + [x + ",0" if x.strip() else x for x in data])
    put("a byte not UTF-8", blob=raw[: len(raw) // 2] + b"\xff\xfe" + raw[len(raw) // 2 + 2:])
    blob = bytearray(raw)
    for k in range(1, 6):
        blob[len(blob) * k // 7] ^= 0x55
    put("five bytes flipped", blob=bytes(blob))
    put("line ends LF instead of CRLF", blob=raw.replace(b"\r\n", b"\n"))
    put("a UTF-8 byte-order mark", blob=b"\xef\xbb\xbf" + raw)
    return v


def robot_log_variants(src: Path, out: Path, other: Path) -> dict:
    """name -> a damaged copy of the robot-log CSV ``src`` (``other``: another run's log)."""
    from jumpilc_core.io import mocap

    rows, nl = _rows(src)
    raw = src.read_bytes()
    header = rows[0].split(",")
    col = {h: i for i, h in enumerate(header)}
    mid = len(rows) // 3
    rl = mocap.read_robot_log(src)
    v: dict[str, Path] = {}

    def put(name, rs=None, blob=None, log=None):
        p = out / f"{name}.csv"
        if log is not None:
            mocap.write_robot_log(p, log, overwrite=True)
        elif blob is not None:
            p.write_bytes(blob)
        else:
            _write(p, rs, nl)
        v[name] = p

    for f in (0.1, 0.5, 0.9):
        put(f"cut at {100 * f:g}% of its bytes", blob=raw[: int(len(raw) * f)])
    put("cut at a row boundary after the evaluation instant", rows[:1200] + [""])
    put("cut at a row boundary before the evaluation instant", rows[:600] + [""])
    put("empty", blob=b"")
    put("header only", rows[:1] + [""])
    put("one row lost", rows[:mid] + rows[mid + 1:])
    put("a row repeated", rows[:mid + 1] + rows[mid:])
    r = rows[:]
    r[mid], r[mid + 1] = r[mid + 1], r[mid]
    put("two rows swapped", r)
    for name, val in (("a value NaN", "nan"), ("a value inf", "inf"), ("a value text", "x")):
        r = rows[:]
        _cells(r, mid, lambda c, val=val: val, [col["q_FR_thigh_joint"]])
        put(name, r)
    r = rows[:]
    _cells(r, mid, lambda c: repr(float(c) + 1.0), [col["q_RR_calf_joint"]])
    put("a 1 rad joint spike in one row", r)
    put("time in ms", log=dataclasses.replace(rl, t=rl.t * 1e3))
    put("time in us", log=dataclasses.replace(rl, t=rl.t * 1e6))
    put("clock 10 ms late", log=dataclasses.replace(rl, t=rl.t + 0.010))
    put("clock 300 ms early", log=dataclasses.replace(rl, t=rl.t - 0.300))
    put("clock 2 s late", log=dataclasses.replace(rl, t=rl.t + 2.0))
    put("joint angles in degrees", log=dataclasses.replace(rl, q=np.rad2deg(rl.q)))
    put("joint speeds in deg/s", log=dataclasses.replace(rl, qd=np.rad2deg(rl.qd)))
    put("torques in N*mm", log=dataclasses.replace(rl, tau=rl.tau * 1e3))
    put("foot forces in raw counts (x100)", log=dataclasses.replace(rl, foot_force_z=rl.foot_force_z * 100))
    put("foot forces in kN", log=dataclasses.replace(rl, foot_force_z=rl.foot_force_z / 1e3))
    put("foot forces all zero", log=dataclasses.replace(rl, foot_force_z=np.zeros_like(rl.foot_force_z)))
    fr = np.r_[6:12, 0:6]
    put("front and rear legs swapped", log=dataclasses.replace(rl, q=rl.q[:, fr], qd=rl.qd[:, fr], tau=rl.tau[:, fr],
                                                               tau_cmd=rl.tau_cmd[:, fr],
                                                               foot_force_z=rl.foot_force_z[:, [2, 3, 0, 1]]))
    lr = np.r_[3:6, 0:3, 9:12, 6:9]
    put("left and right legs swapped", log=dataclasses.replace(rl, q=rl.q[:, lr] * np.tile([-1, 1, 1], 4),
                                                               qd=rl.qd[:, lr] * np.tile([-1, 1, 1], 4),
                                                               tau=rl.tau[:, lr] * np.tile([-1, 1, 1], 4),
                                                               tau_cmd=rl.tau_cmd[:, lr] * np.tile([-1, 1, 1], 4),
                                                               foot_force_z=rl.foot_force_z[:, [1, 0, 3, 2]]))
    q = rl.q.copy()
    q[:, 1] = -q[:, 1]
    put("one thigh angle's sign flipped", log=dataclasses.replace(rl, q=q))
    put("commanded torques doubled", log=dataclasses.replace(rl, tau_cmd=2 * rl.tau_cmd))
    put("commanded torques dropped", log=dataclasses.replace(rl, tau_cmd=None))
    put("foot forces dropped", log=dataclasses.replace(rl, foot_force_z=None))
    order = list(range(len(header)))
    order = [0] + order[1:][::-1]
    put("columns in another order", [",".join(row.split(",")[j] for j in order) if row.strip() else row for row in rows])
    put("an unknown extra column", [rows[0] + ",battery_v"] + [x + ",24.1" if x.strip() else x for x in rows[1:]])
    put("a required column missing", [",".join(c for j, c in enumerate(x.split(",")) if j != col["tau_RL_calf_joint"])
                                      for x in rows])
    put("a column renamed", [rows[0].replace("q_FL_calf_joint", "q_FL_knee")] + rows[1:])
    blob = bytearray(raw)
    for k in range(1, 6):
        blob[len(blob) * k // 7] ^= 0x55
    put("five bytes flipped", blob=bytes(blob))
    v["another run's log"] = other
    return v


def c3d_variants(trial: Trial, out: Path) -> dict:
    """name -> a damaged C3D copy of the trial's take (ezc3d writes each)."""
    import ezc3d

    from jumpilc_core.io import mocap

    raw = trial.c3d.read_bytes()
    tk = mocap.read_take(trial.take, "Robot")
    v: dict[str, Path] = {}

    def edit(name, fn):
        c = ezc3d.c3d(str(trial.c3d))
        fn(c)
        p = out / f"{name}.c3d"
        c.write(str(p))
        v[name] = p

    for f in (0.1, 0.5, 0.9, 0.999):
        p = out / f"cut at {100 * f:g}% of its bytes.c3d"
        p.write_bytes(raw[: int(len(raw) * f)])
        v[p.stem] = p
    blob = bytearray(raw)
    for k in range(1, 6):
        blob[len(blob) * k // 7] ^= 0x55
    (out / "five bytes flipped.c3d").write_bytes(bytes(blob))
    v["five bytes flipped"] = out / "five bytes flipped.c3d"
    blob = bytearray(raw)
    blob[2:4] = b"\x00\x00"
    (out / "header damaged.c3d").write_bytes(bytes(blob))
    v["header damaged"] = out / "header damaged.c3d"
    (out / "text.c3d").write_text("not a c3d file\n")
    v["not a C3D file"] = out / "text.c3d"

    def points(c):
        return np.array(c["data"]["points"])

    def set_points(c, p):
        c["data"]["points"] = p

    edit("units m (data in mm)", lambda c: c["parameters"]["POINT"]["UNITS"].__setitem__("value", ["m"]))
    edit("units cm (data in mm)", lambda c: c["parameters"]["POINT"]["UNITS"].__setitem__("value", ["cm"]))

    def relabel(k):
        def fn(c):
            labels = list(c["parameters"]["POINT"]["LABELS"]["value"])
            for i in range(k):
                labels[i] = f"Other:M{i + 1}"
            c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
        return fn

    edit("one marker relabelled (three left)", relabel(1))
    edit("two markers relabelled (two left)", relabel(2))
    edit("all markers relabelled", relabel(4))

    def swap_from(c):
        p = points(c)
        n = p.shape[2] // 2
        p[:, [0, 3], n:] = p[:, [3, 0], n:]
        set_points(c, p)

    edit("two markers' labels swapped mid-take", swap_from)

    def spike(dv):
        def fn(c):
            p = points(c)
            p[2, 0, p.shape[2] // 2] += dv
            set_points(c, p)
        return fn

    edit("a 99 m spike on one marker", spike(99000.0))
    edit("a 3 cm spike on one marker", spike(30.0))

    def lose(n, markers):
        def fn(c):
            p = points(c)
            m = p.shape[2] // 2
            p[:3, markers, m:m + n] = np.nan
            c["data"]["points"] = p
        return fn

    edit("one marker lost for 20 frames", lose(20, [1]))
    edit("every marker lost for 5 frames", lose(5, [0, 1, 2, 3]))
    edit("every marker lost for 40 frames", lose(40, [0, 1, 2, 3]))

    def scale(s):
        def fn(c):
            p = points(c)
            p[:3] *= s
            set_points(c, p)
        return fn

    edit("all coordinates x10", scale(10.0))
    edit("Y_SCREEN +Y on Z-up data", lambda c: c["parameters"]["POINT"]["Y_SCREEN"].__setitem__("value", ["+Y"]))
    p = out / "rate doubled.c3d"
    mocap.write_c3d(p, tk.t / 2, tk.pos, tk.quat, rate_hz=2 * tk.rate_hz)
    v["frame rate doubled (time squeezed)"] = p
    return v


def bag_variants(trial: Trial, out: Path) -> dict:
    """name -> a damaged ROS 2 bag (rosbags' writer; MCAP storage unless named sqlite3)."""
    from jumpilc_core.io import mocap
    from jumpilc_core.model import robot

    rl = mocap.read_robot_log(trial.log)
    v: dict[str, Path] = {}

    def write(name, log, storage="mcap", **kw):
        p = out / name.replace(" ", "_").replace("/", "-")
        mocap.write_bag(p, log, storage=storage, **kw)
        v[name] = p
        return p

    mcap_file = next(trial.bag.glob("*.mcap"))
    raw = mcap_file.read_bytes()
    for f in (0.1, 0.5, 0.9):
        d = out / f"mcap cut {100 * f:g}%"
        shutil.copytree(trial.bag, d)
        next(d.glob("*.mcap")).write_bytes(raw[: int(len(raw) * f)])
        v[f"MCAP storage cut at {100 * f:g}% of its bytes"] = d
    d = out / "mcap flipped"
    shutil.copytree(trial.bag, d)
    blob = bytearray(raw)
    for k in range(1, 6):
        blob[len(blob) * k // 7] ^= 0x55
    next(d.glob("*.mcap")).write_bytes(bytes(blob))
    v["MCAP storage: five bytes flipped"] = d
    db = next(trial.bag_sqlite.glob("*.db3"))
    d = out / "db3 cut"
    shutil.copytree(trial.bag_sqlite, d)
    next(d.glob("*.db3")).write_bytes(db.read_bytes()[: db.stat().st_size // 2])
    v["sqlite3 storage cut at 50% of its bytes"] = d
    d = out / "no metadata"
    shutil.copytree(trial.bag_sqlite, d)
    (d / "metadata.yaml").unlink()
    v["sqlite3 bag without metadata.yaml"] = d
    d = out / "bad metadata"
    shutil.copytree(trial.bag_sqlite, d)
    (d / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")
    v["metadata.yaml damaged"] = d
    q = rl.q.copy()
    q[len(q) // 3, 1] = np.nan
    write("a joint angle NaN", dataclasses.replace(rl, q=q))
    t = rl.t.copy()
    t[len(t) // 3], t[len(t) // 3 + 1] = t[len(t) // 3 + 1], t[len(t) // 3]
    write("two messages' stamps swapped", dataclasses.replace(rl, t=t))
    write("stamps in ms", dataclasses.replace(rl, t=rl.t * 1e3))
    write("joint positions in degrees", dataclasses.replace(rl, q=np.rad2deg(rl.q)))
    write("efforts in N*mm", dataclasses.replace(rl, tau=rl.tau * 1e3))
    write("commanded torques doubled", dataclasses.replace(rl, tau_cmd=2 * rl.tau_cmd))
    write("the joint topic renamed", rl, joint_topic="/joints")
    fr = np.r_[6:12, 0:6]
    write("front and rear joints mislabelled", dataclasses.replace(rl, q=rl.q[:, fr], qd=rl.qd[:, fr], tau=rl.tau[:, fr],
                                                                   tau_cmd=rl.tau_cmd[:, fr]))
    write("clock 10 ms late", dataclasses.replace(rl, t=rl.t + 0.010))
    write("sqlite3 storage, intact", rl, storage="sqlite3")
    p = write("foot force of one leg missing", rl)
    import sqlite3  # noqa: F401  (the MCAP variant: rewrite without one topic)

    shutil.rmtree(p)
    _bag_without(p, rl, skip=f"/foot_force/{robot.LEGS[2]}")
    v["foot force of one leg missing"] = p
    return v


def _bag_without(path: Path, rl, skip: str) -> None:
    """``rl`` as an MCAP bag without the topic ``skip`` (rosbags' writer)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from jumpilc_core.io.mocap import ros2_bag
    from jumpilc_core.model import robot

    ts = ros2_bag._typestore()
    JointState, Header, Time = (ts.types[n] for n in (ros2_bag.JOINT_STATE, "std_msgs/msg/Header",
                                                      "builtin_interfaces/msg/Time"))
    Wrench, WrenchStamped, Vector3 = (ts.types[n] for n in ("geometry_msgs/msg/Wrench", ros2_bag.WRENCH,
                                                            "geometry_msgs/msg/Vector3"))
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        cj = w.add_connection("/joint_states", ros2_bag.JOINT_STATE, typestore=ts)
        legs = [(i, w.add_connection(f"/foot_force/{leg}", ros2_bag.WRENCH, typestore=ts))
                for i, leg in enumerate(robot.LEGS) if f"/foot_force/{leg}" != skip]
        for i, t in enumerate(rl.t):
            ns = int(1_767_261_600_000_000_000 + round(t * 1e9))
            hdr = Header(stamp=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id="base")
            w.write(cj, ns, ts.serialize_cdr(JointState(header=hdr, name=list(robot.JOINT_NAMES), position=np.ascontiguousarray(rl.q[i]),
                                                        velocity=np.ascontiguousarray(rl.qd[i]), effort=np.ascontiguousarray(rl.tau[i])), ros2_bag.JOINT_STATE))
            for leg, c in legs:
                m = WrenchStamped(header=hdr, wrench=Wrench(force=Vector3(x=0.0, y=0.0, z=float(rl.foot_force_z[i, leg])),
                                                            torque=Vector3(x=0.0, y=0.0, z=0.0)))
                w.write(c, ns, ts.serialize_cdr(m, ros2_bag.WRENCH))


def mat_variants(src: Path, out: Path) -> dict:
    """name -> a damaged copy of the lab-layout reference ``src`` (scipy.io.savemat writes each)."""
    import scipy.io

    raw = scipy.io.loadmat(src)
    good = {k: raw[k] for k in raw if not k.startswith("__")}
    blob = src.read_bytes()
    v: dict[str, Path] = {}

    def put(name, d=None, data=None):
        p = out / f"{name}.mat"
        if data is not None:
            p.write_bytes(data)
        else:
            scipy.io.savemat(p, d)
        v[name] = p

    for f in (0.1, 0.5, 0.9):
        put(f"cut at {100 * f:g}% of its bytes", data=blob[: int(len(blob) * f)])
    b = bytearray(blob)
    for k in range(1, 6):
        b[len(b) * k // 7] ^= 0x55
    put("five bytes flipped", data=bytes(b))
    put("not a .mat file", data=b"MATLAB 5.0 MAT-file, but not really\n" * 10)
    for key in ("Q", "F", "tau"):
        put(f"no {key}", {k: x for k, x in good.items() if k != key})
    Q, F = good["Q"], good["F"]
    put("Q transposed", {**good, "Q": Q.T})
    put("Q 13 rows", {**good, "Q": Q[:13]})
    put("50 samples", {k: x[:, :50] for k, x in good.items()})
    bad = Q.copy()
    bad[4, 300] = np.nan
    put("a NaN in Q", {**good, "Q": bad})
    bad = Q.copy()
    bad[0, 300] = 1e308
    put("a 1e308 in Q", {**good, "Q": bad})
    put("Q integers", {**good, "Q": np.round(Q).astype(np.int32)})
    put("Q complex", {**good, "Q": Q + 0.5j})
    put("Q text", {**good, "Q": "Q"})
    put("Q a cell array", {**good, "Q": np.array([Q, "x"], dtype=object)})
    s = Q.copy()
    s[3:7], s[10:14] = -s[3:7], -s[10:14]
    put("joint signs flipped (the lab's kept)", {**good, "Q": s})
    s = Q.copy()
    s[2:7], s[9:14] = np.rad2deg(s[2:7]), np.rad2deg(s[9:14])
    put("angles in degrees", {**good, "Q": s})
    s = Q.copy()
    s[0:2], s[7:9] = 1000 * s[0:2], 1000 * s[7:9]
    put("x and z in mm", {**good, "Q": s})
    put("F of the wrong sign", {**good, "F": -F})
    put("F front and rear rows swapped", {**good, "F": F[[2, 3, 0, 1]]})
    put("time reversed", {k: x[:, ::-1] for k, x in good.items()})
    if "pf" in good:
        put("pf damaged", {**good, "pf": good["pf"] + 0.05})
        put("pf and vf removed (intact otherwise)", {k: x for k, x in good.items() if k not in ("pf", "vf")})
    put("an extra array (intact otherwise)", {**good, "notes": np.arange(3.0)})
    return v


# --------------------------------------------------------------------------------------------------- suite
def run_suite(work: Path, every: int = 1) -> dict:
    """Every ``every``-th variant of each format, classified: {format: [(variant, outcome, detail)]}."""
    from jumpilc_core.io import mocap
    from jumpilc_core.to import mat_import

    trial = make_trial(work)
    base_log, base_row = ingest(trial, trial.take, trial.log)
    tol_s = base_log.meta["clock"]["tolerance_s"]
    results: dict[str, list] = {f: [] for f in FORMATS}

    def take_case(path):
        def fn():
            log, row = ingest(trial, path, trial.log)
            return agree(base_log, base_row, log, row, clock_tolerance_s=tol_s)
        return fn

    def log_case(path, names):
        def fn():
            log, row = ingest(trial, trial.take, path)
            rl = mocap.read_robot_log_file(path)
            have = [n for n in names if n not in ("tau_cmd", "foot_force")
                    or (n == "tau_cmd" and rl.tau_cmd is not None) or (n == "foot_force" and rl.foot_force_z is not None)]
            return agree(base_log, base_row, log, row, have, tol_s)
        return fn

    def pick(d: dict) -> dict:
        return {k: p for i, (k, p) in enumerate(d.items()) if i % every == 0}

    for fmt, variants, case in (
            ("Motive CSV", pick(motive_variants(trial.take, _dir(work, "motive"), 7)), take_case),
            ("C3D", pick(c3d_variants(trial, _dir(work, "c3d"))), take_case)):
        for name, path in variants.items():
            results[fmt].append((name, *classify(case(path), path)))
    names = ("q", "qd", "tau_applied", "tau_cmd", "foot_force")
    for fmt, variants in (("robot-log CSV", pick(robot_log_variants(trial.log, _dir(work, "robot"), trial.other_log))),
                          ("ROS 2 bag", pick(bag_variants(trial, _dir(work, "bag"))))):
        for name, path in variants.items():
            results[fmt].append((name, *classify(log_case(path, names), path)))
    for src in sorted(PUBLIC.glob("*.csv")) if PUBLIC.is_dir() else ():
        base = mocap.read_take(src, "RigidBody")
        for name, path in pick(motive_variants(src, _dir(work, f"public_{src.stem[:14]}"), 7,
                                               pos_cols=(6, 7, 8), quat_cols=(2, 3, 4, 5), semantic=False)).items():
            results["Motive CSV (public exports)"].append((f"{src.stem[:14]}: {name}",
                                                            *classify(_public_case(base, path), path)))
    ref0 = mat_import.from_mat(trial.mat)
    for name, path in pick(mat_variants(trial.mat, _dir(work, "mat"))).items():
        results[".mat reference"].append((name, *classify(_mat_case(ref0, path, work), path)))
    return results


def _dir(work: Path, name: str) -> Path:
    d = work / name
    d.mkdir(parents=True, exist_ok=True)
    return d


def _public_case(base, path: Path):
    """A damaged public export read as the take (not a jump: the reader and the robot-independent checks) and compared
    with the intact file's take (positions within 5 mm, orientation within 1 deg, the same frames)."""
    from jumpilc_core.io import mocap
    from jumpilc_core.io.mocap import plausibility

    def fn():
        take = mocap.read_take(path, "RigidBody")
        plausibility.check_take(take)
        if len(take) != len(base) or not np.array_equal(take.t, base.t):
            return f"{len(take)} frames against {len(base)}"
        dp = float(np.abs(take.pos - base.pos).max())
        dq = float(np.rad2deg(2 * np.arccos(np.clip(np.abs(np.sum(take.quat * base.quat, axis=1)), 0, 1))).max())
        return None if dp <= 0.005 and dq <= 1.0 else f"positions off by {dp:.4g} m, orientations by {dq:.3g} deg"
    return fn


def _mat_case(ref0, path: Path, work: Path):
    """``reference import`` of a damaged file: the converted arrays against the intact file's (1e-6)."""
    from jumpilc_core.to import mat_import

    def fn():
        out = work / "mat_out" / f"{path.stem}.npz"
        out.parent.mkdir(exist_ok=True)
        ref = mat_import.import_reference(path, out, overwrite=True)
        for key, tol in (("q", 1e-5), ("v", 1e-4), ("body", 1e-5), ("f", 0.1), ("tau", 0.1)):
            a, b = getattr(ref0, key), getattr(ref, key)
            if a.shape != b.shape:
                return f"{key} is {b.shape}, not {a.shape}"
            d = float(np.abs(a - b).max())
            if d > tol:
                return f"{key} off by {d:.4g}"
        return None
    return fn


def counts(results: dict) -> dict:
    """{format: {outcome: n}} of :func:`run_suite`'s results."""
    return {f: {o: sum(1 for r in rows if r[1] == o) for o in OUTCOMES} for f, rows in results.items()}


def main() -> None:
    """Run the whole suite and write ``studies/results/hardware_file_suite.md``."""
    from studies import results_file

    with tempfile.TemporaryDirectory() as tmp:
        results = run_suite(Path(tmp))
    c = counts(results)
    lines = ["Counts per format (each variant: one damage to one file of the trial; the other file intact):", "",
             "| format | variants | refused | read correctly | silently wrong | unclear |", "|---|---|---|---|---|---|"]
    for f in FORMATS:
        n = sum(c[f].values())
        lines.append(f"| {f} | {n} | {c[f]['refused']} | {c[f]['read correctly']} | {c[f]['silently wrong']} | "
                     f"{c[f]['unclear']} |")
    tot = {o: sum(c[f][o] for f in FORMATS) for o in OUTCOMES}
    lines.append(f"| all | {sum(tot.values())} | {tot['refused']} | {tot['read correctly']} | {tot['silently wrong']} | "
                 f"{tot['unclear']} |")
    for f in FORMATS:
        lines += ["", f"## {f}", "", "| variant | outcome | message or difference |", "|---|---|---|"]
        for name, outcome, detail in results[f]:
            detail = detail.replace("|", "/").replace("\n", " ")
            for tmp_prefix in (str(Path(tempfile.gettempdir())),):
                detail = detail.replace(tmp_prefix, "TMP")
            lines.append(f"| {name} | {outcome} | {detail[:220]}{'...' if len(detail) > 220 else ''} |")
    results_file.write(__file__, __doc__, "\n".join(lines) + "\n", source=results_file.SIMULATION)
    print("\n".join(lines[:len(FORMATS) + 5]))


if __name__ == "__main__":
    main()
