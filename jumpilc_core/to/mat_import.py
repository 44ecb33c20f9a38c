"""Jump references from MATLAB (.mat) in the layout of the paper's lab (DRCL-USC), converted to ours.

The lab publishes 2D full-body jump trajectories at 1 ms (``../shared/data/drcl_a1_references``):
``Q`` (14 x N: trunk x, z, pitch, front hip, front knee, rear hip, rear knee, then their rates),
``F`` (4 x N: front x, z, rear x, z, per 2D leg), ``tau`` (4 x N, per 2D leg), ``pf``/``vf``
(feet). :func:`from_mat` turns one into a :class:`jumpilc_core.to.Reference` (knots every 1 ms,
``dt`` = 0.001), which ``jumpilc learn --reference`` then uses like one of ours.

Conventions, established against our model (``tests/test_mat_reference.py`` re-derives each on the
lab's files when ``../shared`` is there, and on a small file of this layout written by the test):

* **Joint angles: the negatives of ours.** With q_ours = -q_lab, our URDF leg's forward kinematics
  puts each foot at the lab's ``pf`` (foot relative to its hip, trunk frame) within 0.6 mm over
  every sample of the eleven files; with the lab's signs it misses by up to 0.6 m. Torques follow the joints: tau_ours = -tau_lab.
* **Pitch: the same** (nose-down positive; the rear-leg phase pitches nose-up, negative, in both).
* **Forces: the negatives of ours** (``F`` is the force of the feet on the ground): in stance,
  -sum F_z equals m (a_z + g) of the whole robot's CoM with m = 12.2 kg (our model: 13.74 kg).
* **x, z: the trunk frame origin, from the start.** x and z start at 0 and end at the target. The
  data cannot tell the trunk origin from the trunk CoM (1.3 cm apart in x; in flight the whole-body
  CoM falls at -9.75 m/s^2 either way); we take the origin, as our ``Reference.q``, and add the
  start height from our kinematics (feet on the ground, our foot radius). The landing surface is
  where the feet are at the last sample (touch-down): 0.000 m for the ten flat files, 0.200 m for
  ``h20_d60``, as their names say (and as in our own references).
* **Contact schedule** from the forces: front legs loaded until N_dc, rear until N_c, then flight.

The mass parameters the lab's optimisation used are not in the file; the implied total mass above
says they differ from our URDF's. :func:`import_reference` re-checks the converted reference with
our own constraint check (:func:`jumpilc_core.to.check_reference`) and records the result: the
dynamics rows of our model are not those of the lab's, so they do not hold to solver accuracy, and
the report says by how much.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ..io import files
from ..model import legs, robot

DT = 0.001
"""s: the lab's sample period (one column per ms)."""
SHAPES = {"Q": 14, "F": 4, "tau": 4}
"""Required keys and their row counts (columns: one per sample)."""
LOADED_N = 1e-6
"""N: a leg whose |F_z| is above this carries load (the lab's flight forces are exactly zero)."""
MAX_FEET_VS_PF_M = 0.005
"""m: the largest distance of our feet (from the converted joints) from the file's ``pf``: the lab's eleven files give
0.26-0.56 mm; the lab's joint signs (not negated) give 0.6-0.7 m."""
IMPORT_LIMITS = {"joint_angle": 0.05, "joint_speed": 1.0, "friction": 1.0, "stance_feet": 0.05, "dynamics": 2.0,
                 "initial": 0.5, "min_normal_force": 50.0}
"""The largest value of each of our checks (:func:`jumpilc_core.to.check_reference`, its units) a converted reference
may show and still be imported. The lab's eleven files show at most: joint_angle, joint_speed and friction 0,
stance_feet 0.003, dynamics 0.215 (their mass parameters are not ours), initial 0.077, min_normal_force 7.9. A file
whose joint signs are flipped shows joint_angle 3.3 and initial 4.7; Q in degrees, dynamics 47 and joint_speed 800;
F of the wrong sign, friction 236."""
CHECK_HINTS = {"joint_angle": "joint angles outside the URDF's ranges: signs flipped, or degrees?",
               "joint_speed": "joint speeds beyond the motors': degrees/s?",
               "friction": "forces outside the friction cone: F of the wrong sign (F is the feet's force on the ground)?",
               "stance_feet": "stance feet that move: signs or units of the joints?",
               "dynamics": "the trunk's motion does not follow from the forces: units of Q or F?",
               "initial": "the start pose is not a standing pose: signs or units of the joints?",
               "min_normal_force": "normal forces far below zero: F of the wrong sign?"}


def read_mat(path: str | Path) -> dict:
    """The arrays of a lab reference (``Q``, ``F``, ``tau``; ``pf`` if present) as floats; errors name the file."""
    import scipy.io

    path = Path(path)
    try:
        raw = scipy.io.loadmat(path)
    except FileNotFoundError:
        raise
    except (ValueError, TypeError, OSError, NotImplementedError, scipy.io.matlab.MatReadError) as e:
        raise files.FileContentError(f"{path}: cannot read this .mat file ({e})") from None
    out, n = {}, None
    for key, rows in {**SHAPES, **({"pf": 4} if "pf" in raw else {})}.items():
        if key not in raw:
            raise files.FileContentError(f"{path}: no {key!r} array (the lab's layout has {', '.join(SHAPES)})")
        a = np.asarray(raw[key])
        if a.dtype.kind != "f":
            what = {"i": "integers", "u": "integers", "b": "booleans", "c": "complex numbers", "U": "text",
                    "S": "text", "O": "a cell array or struct", "V": "a struct"}.get(a.dtype.kind, str(a.dtype))
            raise files.FileContentError(f"{path}: {key!r} holds {what} ({a.dtype}, shape {a.shape}); the lab's layout "
                                         "has double-precision real arrays")
        a = a.astype(float)
        if a.ndim != 2 or a.shape[0] != rows or (n is not None and a.shape[1] != n):
            raise files.FileContentError(f"{path}: {key!r} is {a.shape}; expected ({rows}, N) with one column per "
                                         f"ms{'' if n is None else f' and N = {n} as in Q'}")
        if not np.all(np.isfinite(a)):
            raise files.FileContentError(f"{path}: {key!r} holds NaN or inf")
        n = a.shape[1]
        out[key] = a
    if n < 100:
        raise files.FileContentError(f"{path}: {n} samples; a jump reference at 1 ms has hundreds")
    return out


def contact_schedule(f: np.ndarray, path: str | Path = "") -> tuple[int, int, int]:
    """(n_dc, n_sc, n_fl) in samples from the forces (4, N): front loaded until n_dc, rear until n_dc + n_sc."""
    n = f.shape[1]
    front, rear = np.abs(f[1]) > LOADED_N, np.abs(f[3]) > LOADED_N
    n_dc = int(np.argmin(front)) if not front.all() else n
    n_c = int(np.argmin(rear)) if not rear.all() else n
    if not (front[:n_dc].all() and not front[n_dc:].any() and rear[:n_c].all() and not rear[n_c:].any()
            and 0 < n_dc < n_c < n - 1):
        raise files.FileContentError(f"{path}: the forces do not show one all-leg phase, one rear-leg phase "
                                     f"and a flight (front loaded until {n_dc}, rear until {n_c} of {n} samples)")
    return n_dc, n_c - n_dc, n - 1 - n_c


def joints_ours(q_lab: np.ndarray) -> np.ndarray:
    """Our sagittal joint angles (or rates) from the lab's: the negatives (module docstring)."""
    return -np.asarray(q_lab, float)


def foot_from_hip(q: np.ndarray, params: robot.RobotParams | None = None) -> np.ndarray:
    """(4, N) front x, z and rear x, z of each foot relative to its hip, trunk frame, from our (N, 4) joints."""
    g = legs.leg_geometry(params)
    rows = []
    for i, pair in enumerate(("front", "rear")):
        bx, bz = g.foot(pair, q[:, 2 * i], q[:, 2 * i + 1])
        rows += [bx - g.hip_x[pair], bz - g.hip_z[pair]]
    return np.array(rows)


def start_height(q0: np.ndarray, params: robot.RobotParams | None = None) -> float:
    """Trunk-origin height (m) of the start pose with both feet on flat ground (our foot radius)."""
    g = legs.leg_geometry(params)
    _, bz = g.foot("rear", q0[2], q0[3])
    return float(-bz + (params or robot.RobotParams.default()).foot_radius)


def landing_surface(q_end: np.ndarray, params: robot.RobotParams | None = None) -> float:
    """Height (m, to the mm) of the surface under the feet at the end (touch-down): mean foot centre less its radius."""
    g = legs.leg_geometry(params)
    th, z = q_end[2], []
    for i, pair in enumerate(("front", "rear")):
        bx, bz = g.foot(pair, q_end[3 + 2 * i], q_end[4 + 2 * i])
        z.append(q_end[1] - np.sin(th) * bx + np.cos(th) * bz)
    return round(float(np.mean(z)) - (params or robot.RobotParams.default()).foot_radius, 3) + 0.0  # (no -0.0)


JOINT_MARGIN_RAD = 0.35
"""rad: how far past the URDF's range a converted joint angle may be (the lab's files stay inside it)."""


def _check_joint_ranges(path: Path, joints: np.ndarray, params: robot.RobotParams | None) -> None:
    """Refuse converted joint angles (N, 4) beyond the URDF's ranges: the lab's signs kept, or degrees."""
    lo, hi = legs.sagittal_joint_limits(params)
    bad = (joints < lo - JOINT_MARGIN_RAD) | (joints > hi + JOINT_MARGIN_RAD)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        names = ("front hip", "front knee", "rear hip", "rear knee")
        raise files.FileContentError(
            f"{path}: 'Q' row {3 + j} ({names[j]}) at column {i}: {-joints[i, j]:.4g} in the file, {joints[i, j]:.4g} rad "
            f"in ours, outside the joint's range [{lo[j]:.3g}, {hi[j]:.3g}] rad: not imported (joint signs flipped, or "
            "angles in degrees?)")


def _digest(path: Path) -> str:
    h = hashlib.sha256(path.read_bytes())
    h.update(Path(__file__).read_bytes())  # the conversion
    return h.hexdigest()[:16]


def from_mat(path: str | Path, params: robot.RobotParams | None = None):
    """The :class:`jumpilc_core.to.Reference` of a lab .mat file (conventions: module docstring)."""
    from . import result
    from .task import TOConfig

    path = Path(path)
    d = read_mat(path)
    params = params or robot.RobotParams.default()
    Q, n_tot = d["Q"], d["Q"].shape[1]
    n_dc, n_sc, n_fl = contact_schedule(d["F"], path)
    joints, rates = joints_ours(Q[3:7].T), joints_ours(Q[10:14].T)
    _check_joint_ranges(path, joints, params)
    z0 = start_height(joints[0], params)
    q = np.column_stack([Q[0], Q[1] + z0, Q[2], joints])
    v = np.column_stack([Q[7], Q[8], Q[9], rates])
    c = np.array(robot.load_description(params).links["trunk"].com)
    th, w = Q[2], Q[9]
    rcx, rcz = np.cos(th) * c[0] + np.sin(th) * c[2], -np.sin(th) * c[0] + np.cos(th) * c[2]
    body = np.column_stack([q[:, 0] + rcx, q[:, 1] + rcz, th, v[:, 0] + w * rcz, v[:, 1] - w * rcx, w])
    body[:, 0] -= body[0, 0]
    surface = landing_surface(q[-1], params)
    task = {"x": round(float(Q[0, -1]), 3) + 0.0, "z": surface, "pitch": float(Q[2, -1]), "box_height": None}
    cfg = {**TOConfig().to_dict(), "torque_margin": 1.0, "dt": DT, "n_dc": n_dc, "n_sc": n_sc, "n_fl": n_fl,
           "start_height": z0, "landing_height": float(q[-1, 1] - surface)}
    meta = {"name": path.stem, "task": task, "config": cfg, "digest": _digest(path), "robot": params.to_dict(),
            "source": {"kind": "matlab (DRCL-USC layout)", "file": str(path), "n_samples": n_tot},
            "phases_s": [n_dc * DT, n_sc * DT, n_fl * DT]}
    if "pf" in d:  # the joint-sign convention, checked on this file: our feet against the lab's
        meta["feet_vs_pf_m"] = float(np.abs(foot_from_hip(joints, params) - d["pf"]).max())
    return result.Reference(t=np.arange(n_tot) * DT, q=q, v=v, body=body, f=-d["F"][:, :-1].T,
                        tau=joints_ours(d["tau"][:, :-1].T), n_dc=n_dc, n_sc=n_sc, n_fl=n_fl, dt=DT, meta=meta)


def lab_layout(ref) -> dict:
    """A :class:`jumpilc_core.to.Reference` in the lab's layout at 1 ms (``Q`` (14, N), ``F``, ``tau`` (4, N)): the
    conventions of :func:`from_mat` inverted (z from the start, joints, rates and forces negated; torques zero). The
    tests and the corrupted-file suite (``studies/hardware_file_suite.py``) write our references as lab files with it."""
    t = np.arange(int(round(ref.t[-1] / DT)) + 1) * DT
    q = np.stack([np.interp(t, ref.t, ref.q[:, j]) for j in range(7)])
    v = np.stack([np.interp(t, ref.t, ref.v[:, j]) for j in range(7)])
    q[1] -= q[1, 0]
    q[3:], v[3:] = -q[3:], -v[3:]
    f = np.zeros((4, len(t)))
    f[:, : len(ref.force_1ms())] = -ref.force_1ms().T
    return {"Q": np.vstack([q, v]), "F": f, "tau": np.zeros((4, len(t)))}


def import_reference(path: str | Path, out: str | Path, params: robot.RobotParams | None = None,
                     overwrite: bool = False):
    """Convert a lab .mat file, re-check it with our constraint check (``meta["checks"]``), write ``out``; it."""
    from . import check

    out = Path(out)
    if out.exists() and not overwrite:
        raise FileExistsError(f"{out} exists; pass --overwrite to replace it")
    ref = from_mat(path, params)
    ref.meta["checks"] = {k: float(v) for k, v in check.check_reference(ref, params).items()}
    refuse_implausible(path, ref)
    ref.save(out)
    return ref


def refuse_implausible(path: str | Path, ref) -> None:
    """Refuse a converted reference whose checks say it is not the lab's layout (:data:`IMPORT_LIMITS`,
    :data:`MAX_FEET_VS_PF_M`): a :class:`jumpilc_core.io.files.FileContentError` naming the file, each check, its
    value and what it suggests."""
    bad = [f"{k} {ref.meta['checks'][k]:.4g} (at most {lim:g}: {CHECK_HINTS[k]})"
           for k, lim in IMPORT_LIMITS.items() if ref.meta["checks"].get(k, 0.0) > lim]
    feet = ref.meta.get("feet_vs_pf_m")
    if feet is not None and feet > MAX_FEET_VS_PF_M:
        bad.insert(0, f"feet {feet:.3f} m from the file's pf (at most {MAX_FEET_VS_PF_M:g} m: joint signs flipped, or "
                      "another unit?)")
    if bad:
        raise files.FileContentError(f"{path}: not imported, the converted reference fails our checks: "
                                     + "; ".join(bad))
