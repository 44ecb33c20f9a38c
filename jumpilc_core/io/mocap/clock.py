"""The robot log's clock against the MoCap's, found from the data: the stance legs' kinematics vs the measured height.

The robot and the MoCap PC keep their own clocks; an offset of 50-300 ms (issue 16) moves the joint
angles, torques and foot forces against the pose and gave three different trial errors for one
trial. While the rear feet are on the ground (from the log's start to the rear legs' lift-off), the
trunk's height is fixed by the rear leg's joint angles: with the URDF leg's forward kinematics
(b_x, b_z of the foot in the trunk frame, :meth:`jumpilc_core.model.legs.LegGeometry.foot`) and the
pitch theta, the trunk origin stands at h(t) = sin(theta) b_x - cos(theta) b_z above the feet. The
MoCap gives the trunk origin's height z(t) (the CoM it measures, less the URDF trunk CoM offset). :func:`find_offset` slides the robot log's
time line over the take's and keeps the offset (1 ms grid, then a parabola through the three
best) whose height mismatch z(t + offset) - h(t), less its mean (the ground height and marker
placement), has the least root-mean-square: the crouch and push-off make that signal distinctive.

How it is used (:func:`clock_offset`; ``--offset-ms`` of ``jumpilc ingest`` and ``hw next-trial``):
by default the two clocks are taken as one (offset 0) and checked: a found offset further than
:data:`TOLERANCE_S` (25 ms) from 0 is an error that names both files and the offset to pass.
``--offset-ms auto`` applies the found offset (whole ms, the log's 1 kHz period); ``--offset-ms MS``
applies MS as given (an override), the found one still reported and flagged if it is further than
the tolerance. Every trial log records the result (``meta["clock"]``). A best mismatch above
:data:`MAX_MISMATCH_M` (a slip or fall during stance, legs unlike the URDF's) means the data does
not tell: nothing is checked then, and "auto" is an error.

Accuracy (surrogate takes, identical clocks): one forward 40 cm trial gives +2.0 ms on the nominal
robot and +3.7 to +4.5 ms on the mild and paper surrogates (0.35 to 0.73 mm r.m.s. mismatch); over
the 244 takes of notebook 06, median +5.0 ms, at most +11.6 ms (6 takes of trials that never took
off cleanly: not found). Where the bias comes from is not established: a sinkage term in
proportion to the logged force (the compliant simulated ground) did not remove it (mild +4.4 ms);
what the planar kinematics leave out (abduction, the foot sphere rolling) is the next suspect. It matters: the trial's time
zero is the start of the robot log, so near take-off speeds of 1 m/s each millisecond of clock
error moves e_x at t = N by about 0.1 cm, and "auto"'s few ms are worth 0.2-0.5 cm (a quarter of
the 1 cm tolerance is 0.25 cm). Where the clocks can be synchronised (PTP, a shared trigger), do
so and keep the default check; "auto" is for a log whose clock is plainly off.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ...model import legs, robot
from .motive import MocapTake
from .robot_log import RobotLog
from .rotations import pitch_from_quat

SEARCH_S = 0.5
"""s: the offsets tried are within +- this."""
TOLERANCE_S = 0.025
"""s: the largest difference between the applied and the found offset taken as agreement: above the
bias of the estimate on the compliant simulated ground (at most 11.6 ms over the 244 surrogate
takes of a ``make figures`` run), below the 50-300 ms offsets that issue 16 saw change a trial."""
MAX_MISMATCH_M = 0.01
"""m: the largest r.m.s. height mismatch at the best offset for the take and the log to be of one trial."""
CONTACT_N = 10.0
"""N: a foot carries weight above this normal force."""
FLIGHT_S = 0.05
"""s: the rear feet unloaded this long is the flight (shorter: chatter at the lift-off)."""


@dataclass(frozen=True)
class ClockOffset:
    """MoCap time = robot time + ``offset_s``; how it was chosen and what the data said."""

    offset_s: float  # applied
    found_s: float | None  # from the data (None: not enough stance in the log to tell)
    mismatch_m: float | None  # r.m.s. height mismatch at the found offset
    source: str  # "checked" (0, found within the tolerance or not found), "data" (auto) or "given"
    disagrees: bool = False  # a given offset further than TOLERANCE_S from the found one

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return asdict(self)


def rear_stance_end(rl: RobotLog) -> float:
    """Robot time (s) the rear legs lift off: foot forces if logged, else the commanded phase, else the log's end."""
    if rl.foot_force_z is not None:
        free = np.r_[False, rl.foot_force_z[:, 2:].max(axis=1) <= CONTACT_N, False]
        d = np.diff(free.astype(np.int8))
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        long = np.flatnonzero(rl.t[np.minimum(ends, len(rl.t)) - 1] - rl.t[starts] >= FLIGHT_S)
        if len(long):  # the first unloaded interval of the rear feet long enough to be the flight: its start
            return float(rl.t[starts[long[0]]])
    if rl.phase is not None and np.any(rl.phase >= 2):
        return float(rl.t[np.argmax(rl.phase >= 2)])
    return float(rl.t[-1])


def rear_foot(rl: RobotLog, params: robot.RobotParams | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(b_x, b_z) (N,) each: the rear feet's mean position in the trunk frame (m) from the log's rear joint angles."""
    q = rl.q.reshape(-1, 4, 3)
    q1, q2 = (q[:, 2, 1] + q[:, 3, 1]) / 2, (q[:, 2, 2] + q[:, 3, 2]) / 2
    return legs.leg_geometry(params).foot("rear", q1, q2)


def _mismatch(take_t, base_z, pitch, t_robot: np.ndarray, bx: np.ndarray, bz: np.ndarray, offset: float) -> float:
    """R.m.s. of z(t + offset) - h(t) less its mean over the stance samples; inf without full coverage.

    h = sin(theta) b_x - cos(theta) b_z: the trunk origin's height above the rear feet, theta the MoCap pitch.
    """
    t = t_robot + offset
    if t[0] < take_t[0] or t[-1] > take_t[-1]:
        return np.inf
    th = np.interp(t, take_t, pitch)
    r = np.interp(t, take_t, base_z) - (np.sin(th) * bx - np.cos(th) * bz)
    return float(np.sqrt(np.mean((r - r.mean()) ** 2)))


def find_offset(take: MocapTake, rl: RobotLog, params: robot.RobotParams | None = None) -> tuple[float, float] | None:
    """(offset s, r.m.s. mismatch m) that best lays the log's stance height on the take's; None if under 0.1 s of stance."""
    from .. import trial_log

    sel = rl.t <= rear_stance_end(rl)
    if not sel.any() or rl.t[sel][-1] - rl.t[0] < 0.1:
        return None
    bx, bz = rear_foot(rl, params)
    c = np.array(robot.load_description(params).links["trunk"].com)
    base_z = take.pos[:, 2] - (trial_log.quat_to_matrix(take.quat) @ c)[:, 2]  # the MoCap's CoM back to the trunk origin
    pitch = pitch_from_quat(take.quat)
    grid = np.arange(-SEARCH_S, SEARCH_S + 1e-9, 0.001)
    cost = np.array([_mismatch(take.t, base_z, pitch, rl.t[sel], bx[sel], bz[sel], d) for d in grid])
    if not np.isfinite(cost).any():
        return None
    i = int(np.argmin(cost))
    best = float(grid[i])
    if 0 < i < len(grid) - 1 and np.all(np.isfinite(cost[i - 1:i + 2])):  # a parabola through the three best
        a, b, c2 = cost[i - 1], cost[i], cost[i + 1]
        den = a - 2 * b + c2
        if den > 0:
            best += 0.001 * 0.5 * (a - c2) / den
    return best, float(cost[i])


def clock_offset(take: MocapTake, rl: RobotLog, given: float | str | None = None,
                 params: robot.RobotParams | None = None) -> ClockOffset:
    """The offset to apply: ``given`` None (the clocks are taken as one, checked), "auto" (the found one) or seconds.

    None: 0, and a found offset further than :data:`TOLERANCE_S` from it is an error naming both
    files and the offset to pass. "auto": the found offset in whole ms (an error if the data does
    not tell). A number: used as given (an override); a found offset further than the tolerance
    is reported (``disagrees``).
    """
    found = find_offset(take, rl, params)
    names = f"{take.meta.get('file', 'the take')} and {rl.meta.get('file', 'the robot log')}"
    if found is not None and found[1] > MAX_MISMATCH_M:
        found = None  # the legs' kinematics do not explain the height (a fall, a slip): the data does not tell
    found_s, mism = (None, None) if found is None else (round(found[0], 4), round(found[1], 6))
    if given == "auto":
        if found_s is None:
            raise ValueError(f"{names}: the clock offset cannot be found from the data (no rear-leg stance of "
                             f"0.1 s whose height the joints explain within {1000 * MAX_MISMATCH_M:.0f} mm); "
                             f"pass --offset-ms MS")
        return ClockOffset(round(found_s, 3), found_s, mism, "data")
    applied = 0.0 if given is None else float(given)
    far = found_s is not None and abs(applied - found_s) > TOLERANCE_S
    if given is None and far:
        raise ValueError(f"{names}: the clocks disagree: the robot log's time plus {1000 * found_s:+.1f} ms lays "
                         f"its stance legs on the MoCap's height ({1000 * mism:.1f} mm r.m.s.), more than "
                         f"{1000 * TOLERANCE_S:.0f} ms from 0; pass --offset-ms {1000 * found_s:.0f} (or auto)")
    return ClockOffset(applied, found_s, mism, "given" if given is not None else "checked", far)
