"""Single-rigid-body (SRB) error model of a jump (paper Appendix A, Sec. III-D-1), built from trial logs.

State x = (x, z, pitch, xd, zd, pitchd) of the trunk CoM (the trial log's body state), input u =
(front x, front z, rear x, rear z), the ground force on the robot per 2D leg. In the sagittal plane

    m (xdd, zdd) = u_front + u_rear + m g,      I pitchdd = sum_i (r_iz u_ix - r_ix u_iz),

with r_i the foot position relative to the CoM (world frame) and pitch positive nose-down about +y
(the paper writes sigma_i = I^-1 (-r_iz, r_ix) for a pitch measured the other way round; with our
convention it is I^-1 (r_iz, -r_ix)). First-order discretisation at the log's 1 ms:
x_{t+1} = A x_t + B_{k,t} u_t + c, A = I + dt [[0, I], [0, 0]], B_{k,t} = dt B_c(r_{k,t}). Gravity
(c) cancels in the trial-to-trial difference used by the learner:

    e_{k+1,t} = e_{k,t} - sum_{j < min(t, N_c)} A^{t-1-j} B_{k,j} Delta_u_j     (no input in flight).

``m`` is the URDF's total mass and ``I`` the whole robot's pitch inertia about its CoM in the start
posture (Pinocchio's composite inertia of the 2D model): the learner's model, which knows nothing of
payloads or ground compliance. Foot positions come from the log's measured joint angles and trunk
pose through the URDF leg kinematics, exactly as on hardware.

:func:`lifted_matrix` builds the lifted G (rows of the chosen instants) by the recursion
G_{t+1} = A G_t + [.. B_t ..]: never by matrix powers or nested dense loops.

Leg kinematics of a moved body (used by the learner's leg-workspace rows and its joint-reference
change): :func:`com_in_trunk` (the trunk CoM in the trunk frame, from the log), :func:`moved_trunk`
(the trunk origin and pitch of the logged body moved by Delta x, the one CoM-to-origin transform),
:func:`stance_leg_angles` (the leg posture that keeps a foot where the log measured it, by the URDF
leg's inverse kinematics) and :func:`knee_heights`.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from . import legs, robot

GRAVITY = 9.81


@dataclass(frozen=True)
class SRBParams:
    """The learner's rigid-body model: mass (kg) and pitch inertia about the CoM (kg*m^2)."""

    mass: float
    inertia: float

    @classmethod
    def from_robot(cls, posture=None, params: robot.RobotParams | None = None) -> "SRBParams":
        """URDF total mass and the 2D model's composite pitch inertia in ``posture`` (4 joints, rad)."""
        import pinocchio as pin

        pm = robot.sagittal_model(params)
        pd = pm.createData()
        if posture is None:
            s = legs.standing_configuration((params or robot.RobotParams.default()).crouch_height, params)
            posture = [s["hip"], s["knee"]] * 2
        q = np.r_[0.0, 0.3, 0.0, np.asarray(posture, float)]
        pin.ccrba(pm, pd, q, np.zeros(pm.nv))
        return cls(float(pd.Ig.mass), float(pd.Ig.inertia[1, 1]))


_FEET: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
"""Trial log -> {robot params: its :func:`foot_positions`} (a trial log is immutable; an update asks several times)."""


def foot_positions(log, params: robot.RobotParams | None = None) -> np.ndarray:
    """(N, 2, 2) world (x, z) of the front and rear foot centres per step, m, from the log's joints and pose.

    Each 2D leg's foot is the mean of its left and right feet; planar kinematics of the URDF legs
    (abduction ignored; it is held at 0). Computed once per log and robot (read-only result).
    """
    try:
        memo = _FEET.setdefault(log, {})
    except TypeError:  # not weak-referenceable: no memo
        memo = {}
    if params not in memo:
        out = _foot_positions(log, params)
        out.flags.writeable = False
        memo[params] = out
    return memo[params]


def _foot_positions(log, params: robot.RobotParams | None) -> np.ndarray:
    g = legs.leg_geometry(params)
    th = log.pitch
    c, s = np.cos(th), np.sin(th)
    q = log.sagittal_q()
    out = np.empty((len(th), 2, 2))
    for i, pair in enumerate(("front", "rear")):
        bx, bz = g.foot(pair, q[:, 2 * i], q[:, 2 * i + 1])
        out[:, i, 0] = log.base_pos[:, 0] + c * bx + s * bz
        out[:, i, 1] = log.base_pos[:, 2] - s * bx + c * bz
    return out


def continuous_input_matrix(r: np.ndarray, model: SRBParams) -> np.ndarray:
    """B_c (..., 6, 4): d(state)/dt per unit force, feet at r (..., 2 legs, (x, z)) from the CoM, m."""
    r = np.asarray(r, float)
    B = np.zeros(r.shape[:-2] + (6, 4))
    B[..., 3, 0] = B[..., 3, 2] = 1.0 / model.mass
    B[..., 4, 1] = B[..., 4, 3] = 1.0 / model.mass
    for leg in range(2):
        B[..., 5, 2 * leg] = r[..., leg, 1] / model.inertia
        B[..., 5, 2 * leg + 1] = -r[..., leg, 0] / model.inertia
    return B


def input_matrices(log, n_c: int, model: SRBParams, dt: float = 0.001,
                   params: robot.RobotParams | None = None) -> np.ndarray:
    """B_{k,t} for t < n_c: (n_c, 6, 4), from the log's feet relative to its CoM."""
    feet = foot_positions(log, params)[:n_c]
    r = feet - np.stack([log.x[:n_c], log.z[:n_c]], axis=1)[:, None, :]  # (n_c, 2 legs, (x, z))
    return dt * continuous_input_matrix(r, model)


def state_matrix(dt: float = 0.001) -> np.ndarray:
    """A = I + dt [[0, I], [0, 0]] (6x6)."""
    A = np.eye(6)
    A[0, 3] = A[1, 4] = A[2, 5] = dt
    return A


def lifted_matrix(B: np.ndarray, rows, dt: float = 0.001) -> np.ndarray:
    """Rows ``rows`` (instants t, 1..N) of the lifted G with Delta_x_t = G_t Delta_u: (len(rows), 6, n_c*4).

    Recursion G_{t+1} = A G_t + E_t B_t (E_t puts B_t in column block t, zero for t >= n_c).
    """
    rows = sorted(set(int(r) for r in rows))
    n_c = B.shape[0]
    A = state_matrix(dt)
    G = np.zeros((6, n_c * 4))
    out = {}
    want = set(rows)
    for t in range(max(rows)):
        G = A @ G
        if t < n_c:
            G[:, 4 * t:4 * t + 4] += B[t]
        if t + 1 in want:
            out[t + 1] = G.copy()
    return np.stack([out[r] for r in rows])


def predict_state_change(B: np.ndarray, du: np.ndarray, n: int, dt: float = 0.001) -> np.ndarray:
    """Delta_x_t for t = 0..n (n+1, 6) from input changes du (n_c, 4): the model's forward simulation."""
    A = state_matrix(dt)
    dx = np.zeros((n + 1, 6))
    for t in range(n):
        dx[t + 1] = A @ dx[t] + (B[t] @ du[t] if t < len(du) else 0.0)
    return dx


# --------------------------------------------------------------------------------------------
# Leg kinematics of a moved body (feet where the log measured them)
# --------------------------------------------------------------------------------------------
def com_in_trunk(log, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) of the trunk CoM in the trunk frame at instants t, m (world = origin + R b, pitch nose-down)."""
    c, s = np.cos(log.pitch[t]), np.sin(log.pitch[t])
    wx, wz = log.x[t] - log.base_pos[t, 0], log.z[t] - log.base_pos[t, 2]
    return c * wx - s * wz, s * wx + c * wz


def moved_trunk(log, t: np.ndarray, dx: np.ndarray):
    """Trunk origin (world x, z, m) and cos/sin of the pitch of the logged body moved by ``dx`` at instants t.

    ``dx`` (len(t), >= 3): the change of the CoM's (x, z, pitch). Returns (ox, oz, cos, sin); a trunk
    point b (trunk frame x, z) is then at (ox + c b_x + s b_z, oz - s b_x + c b_z) in the world.
    """
    dbx, dbz = com_in_trunk(log, t)
    th = log.pitch[t] + dx[:, 2]
    c, s = np.cos(th), np.sin(th)
    ox = log.x[t] + dx[:, 0] - (c * dbx + s * dbz)
    oz = log.z[t] + dx[:, 1] - (-s * dbx + c * dbz)
    return ox, oz, c, s


def stance_leg_angles(log, t: np.ndarray, dx: np.ndarray, pair: str, foot: np.ndarray, geometry: legs.LegGeometry):
    """Thigh and calf angles (rad) of the ``pair`` leg with the body moved by ``dx`` and the foot at ``foot``.

    ``foot`` (len(t), 2): world (x, z) of the foot centre, e.g. where trial k measured it. The URDF
    leg's inverse kinematics (:meth:`jumpilc_core.model.legs.LegGeometry.inverse`, clamped to the calf
    range). Returns (q1, q2, oz, cos, sin), the last three from :func:`moved_trunk`.
    """
    ox, oz, c, s = moved_trunk(log, t, dx)
    rx, rz = foot[:, 0] - ox, foot[:, 1] - oz
    q1, q2 = geometry.inverse(pair, c * rx - s * rz, s * rx + c * rz)
    return q1, q2, oz, c, s


def knee_gradients(log, t: np.ndarray, pair: str, foot: np.ndarray, params: robot.RobotParams | None = None) -> np.ndarray:
    """d (world z of the ``pair`` knee) / d (x, z, pitch) at instants t, the body as logged, foot fixed (len(t), 3):
    :func:`knee_heights`' derivative at dx = 0, compiled (:func:`jumpilc_core.model.kernels.knee_gradient_kernel`)."""
    from .kernels import knee_gradient_kernel

    g = legs.leg_geometry(params)
    t, foot = np.asarray(t), np.asarray(foot, float)
    out = np.empty((len(t), 3))
    knee_gradient_kernel(log.pitch[t], log.x[t], log.z[t], log.base_pos[t, 0], log.base_pos[t, 2],
                         np.ascontiguousarray(foot[:, 0]), np.ascontiguousarray(foot[:, 1]), float(g.hip_x[pair]),
                         float(g.hip_z[pair]), float(g.thigh_length), float(g.calf_length), out)
    return out


def knee_heights(log, t: np.ndarray, dx: np.ndarray, pair: str, foot: np.ndarray,
                 params: robot.RobotParams | None = None) -> np.ndarray:
    """World z (m) of the ``pair`` knee at instants t with the body moved by dx (len(t), 3: x, z, pitch), foot fixed.

    The geometric knee (the leg's inverse kinematics not clamped to the calf range): where the
    logged calf is beyond its joint limit (a deep crouch), the knee is where the leg really is. Compiled
    (:func:`jumpilc_core.model.kernels.knee_heights_kernel`: :func:`moved_trunk` and the leg's inverse row by row).
    """
    from .kernels import knee_heights_kernel

    g = legs.leg_geometry(params)
    t = np.asarray(t)
    dx, foot = np.asarray(dx, float), np.asarray(foot, float)
    out = np.empty(len(t))
    knee_heights_kernel(log.pitch[t], log.x[t], log.z[t], log.base_pos[t, 0], log.base_pos[t, 2],
                        np.ascontiguousarray(dx[:, :3]), np.ascontiguousarray(foot[:, 0]),
                        np.ascontiguousarray(foot[:, 1]), float(g.hip_x[pair]), float(g.hip_z[pair]),
                        float(g.thigh_length), float(g.calf_length), out)
    return out
