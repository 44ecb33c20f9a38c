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

Two nuisance terms join the mean (the ground height and marker placement): what the planar kinematics leave
out that moves with the push-off, the feet's compression under load (a term in proportion to the rear feet's
logged normal force, when the log has foot forces) and a calf-length error (a deforming foot: the term
cos(theta + q_thigh + q_calf), the height change per metre of calf). Without them the estimate leaned +2 to +5 ms
on synchronised surrogate clocks (the simulated feet sink 3-5 mm during the push-off); with them +1.7 to +2.5 ms
on a forward 60 cm trial of the ideal, mild, paper and tuning surrogates (``tests/test_clock.py``).

How it is used (:func:`clock_offset`; ``--offset-ms`` of ``jumpilc ingest`` and ``hw next-trial``):

* **The tolerance** (:func:`clock_tolerance`): a clock error of d s moves the trunk's measured state at
  the evaluation instant N by d times its speed there, so e_x by d |xd(N)|; the tolerance is the clock
  error that moves e_x by a quarter of the x tolerance (``ILCConfig.tol_x``, 1 cm): 0.25 cm / 1.34 m/s =
  1.9 ms on forward 60 cm (the reference's speed at N), at least 1 ms (the log's period). Without a run
  (``jumpilc ingest``) the speed is the take's own largest horizontal speed.
* **By default** the offset is found from the data and applied (to 0.1 ms), and stated (``meta["clock"]``,
  the command's JSON line), when the search finds it: a best fit within :data:`MAX_MISMATCH_M` and, with
  foot forces, :data:`MAX_RESIDUAL_M` after the nuisance terms (else the take and the log are not of one
  trial: refused), inside the +-:data:`SEARCH_S` search (not at its edge),
  and an uncertainty within the tolerance (half the difference between the estimates with and without the
  nuisance terms: how much the answer depends on what the leg model leaves out; plus
  :data:`NO_FORCE_UNCERTAINTY_S` for a log without foot forces, whose compression term cannot be made: such a
  log needs ``--offset-ms``). Otherwise the call is
  refused, naming both files, what was found and what to do. ``--offset-ms auto`` is the same.
* ``--offset-ms MS`` applies MS as given (clocks synchronised otherwise: PTP, a shared trigger); a found
  offset further than the tolerance plus its uncertainty from it is reported (``disagrees``), not refused.

The trial's time zero is the start of the robot log, which must be the command's start; the take is
sampled at the robot log's instants plus the offset (:func:`jumpilc_core.io.mocap.build_trial_log`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from . import kernels
from ...model import legs, robot
from .motive import MocapTake
from .robot_log import RobotLog
from .rotations import pitch_from_quat

SEARCH_S = 0.5
"""s: the offsets tried are within +- this."""
X_TOLERANCE_M = 0.01
"""m: the x tolerance the clock tolerance is a quarter of, without a run (``ILCConfig.tol_x``'s default)."""
MIN_TOLERANCE_S = 0.001
"""s: the smallest clock tolerance (the robot log's 1 ms period)."""
MAX_MISMATCH_M = 0.003
"""m: the largest r.m.s. height mismatch (less its mean alone) at the best offset for the take and the log to be
of one trial. The surrogates' own pairs fit to 0.5-2.2 mm (a tall box's push-off worst); a take with the log of the
same command on another surrogate to 2.1-28 mm, the legs swapped front for rear to 9 mm. It does not tell the
trials of one run apart (late trials are alike: another trial's log fits from 0.7 mm): the digests and the logged
commanded torques do (``jumpilc_core.hardware``)."""
MAX_RESIDUAL_M = 0.0015
"""m: with foot forces, the largest r.m.s. height mismatch left by the full fit (the mean and the nuisance terms) for
the take and the log to be of one trial: the surrogates' own pairs leave 0.5-1.1 mm (31 trials of forward 40 and 60
cm and three boxes, paper and mild), a take with the log of the same command on the other surrogate 1.8-17 mm."""
NO_FORCE_UNCERTAINTY_S = 0.003
"""s: added to the uncertainty of an offset found from a log without foot forces: the foot-compression term it cannot
have moved the estimate by 2-3 ms on the surrogates' forward 60 cm trials (+4.5 ms without it, +2.4 with it, on
synchronised clocks), so such an estimate is that much less certain."""
CONTACT_N = 10.0
"""N: a foot carries weight above this normal force."""
FLIGHT_S = 0.05
"""s: the rear feet unloaded this long is the flight (shorter: chatter at the lift-off)."""


class ClockError(ValueError):
    """The robot log's clock against the MoCap's cannot be settled from the data; names both files."""


@dataclass(frozen=True)
class Found:
    """What the search found: the offset (MoCap minus robot time, s), its r.m.s. mismatch and its uncertainty."""

    offset_s: float
    mismatch_m: float  # r.m.s., less the mean alone (the one-trial check: MAX_MISMATCH_M)
    uncertainty_s: float
    at_edge: bool  # the best offset is the search's first or last
    residual_m: float = 0.0  # r.m.s., less the mean and the nuisance terms (at offset_s)
    with_force: bool = True  # the fit had the foot-compression term (the log has foot forces)


@dataclass(frozen=True)
class ClockOffset:
    """MoCap time = robot time + ``offset_s``; how it was chosen and what the data said."""

    offset_s: float  # applied
    found_s: float | None  # from the data (None: not enough stance in the log to tell)
    mismatch_m: float | None  # r.m.s. height mismatch at the found offset
    source: str  # "found" (from the data, the default) or "given"
    disagrees: bool = False  # a given offset further than the tolerance (plus the uncertainty) from the found one
    tolerance_s: float | None = None  # the clock tolerance (clock_tolerance)
    uncertainty_s: float | None = None  # the found offset's uncertainty

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return asdict(self)

    def statement(self) -> str:
        """One line saying which offset was applied and why (the command line prints it)."""
        ms = lambda v: f"{1000 * v:+.1f} ms"  # noqa: E731
        if self.source == "found":
            return (f"robot-log clock: MoCap time = robot time {ms(self.offset_s)}, found from the data (+-"
                    f"{1000 * self.uncertainty_s:.1f} ms; tolerance {1000 * self.tolerance_s:.1f} ms) and applied")
        found = "not found from the data" if self.found_s is None else f"the data say {ms(self.found_s)}"
        return (f"robot-log clock: MoCap time = robot time {ms(self.offset_s)}, as given ({found}"
                + ("; THEY DISAGREE by more than the tolerance" if self.disagrees else "") + ")")


def clock_tolerance(speed_mps: float, tol_x_m: float = X_TOLERANCE_M) -> float:
    """s: the clock error that moves e_x by a quarter of ``tol_x_m`` at the trunk's speed ``speed_mps`` (module
    docstring), at least :data:`MIN_TOLERANCE_S`."""
    speed = abs(float(speed_mps))
    return max(MIN_TOLERANCE_S, 0.25 * tol_x_m / speed) if speed > 0 else 1.0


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


def _costs(take_t, base_z, pitch, t_robot, bx, bz, calf, force, grid) -> tuple[np.ndarray, np.ndarray]:
    """R.m.s. mismatch per offset of ``grid``: the mean alone, and with the nuisance terms (inf: no full coverage).

    The mismatch at offset d is z(t + d) - h(t), h = sin(theta) b_x - cos(theta) b_z the trunk origin's height
    above the rear feet (theta the MoCap pitch), less its least-squares fit on [1] (plain) or on [1, cos(theta +
    calf angle), force] (full; force None: without it). Compiled: :func:`.kernels.offset_costs`.
    """
    plain, full = np.full(len(grid), np.inf), np.full(len(grid), np.inf)
    covered = (t_robot[0] + grid >= take_t[0]) & (t_robot[-1] + grid <= take_t[-1])
    if not covered.any():
        return plain, full
    f64 = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    p, f = np.empty(int(covered.sum())), np.empty(int(covered.sum()))
    kernels.offset_costs(f64(take_t), f64(base_z), f64(pitch), f64(t_robot), f64(bx), f64(bz), f64(calf),
                         f64(np.empty(0) if force is None else force), f64(grid[covered]), p, f)
    plain[covered], full[covered] = p, f
    return plain, full


def _best(grid: np.ndarray, cost: np.ndarray) -> tuple[float, float, bool] | None:
    """(offset, its cost, at the edge) of the least cost, refined by a parabola through the three best; None if none."""
    if not np.isfinite(cost).any():
        return None
    i = int(np.argmin(cost))
    best, step = float(grid[i]), float(grid[1] - grid[0])
    if 0 < i < len(grid) - 1 and np.all(np.isfinite(cost[i - 1:i + 2])):
        a, b, c = cost[i - 1], cost[i], cost[i + 1]
        den = a - 2 * b + c
        if den > 0:
            best += step * 0.5 * (a - c) / den
    edge = i == 0 or i == len(grid) - 1 or not np.isfinite(cost[max(i - 1, 0)]) or not np.isfinite(cost[min(i + 1, len(grid) - 1)])
    return best, float(cost[i]), edge


def find_offset(take: MocapTake, rl: RobotLog, params: robot.RobotParams | None = None) -> Found | None:
    """The offset that best lays the log's stance height on the take's (module docstring); None under 0.1 s of stance."""
    from .. import trial_log

    sel = rl.t <= rear_stance_end(rl)
    if not sel.any() or rl.t[sel][-1] - rl.t[0] < 0.1:
        return None
    bx, bz = rear_foot(rl, params)
    q = rl.q.reshape(-1, 4, 3)
    calf = (q[:, 2, 1] + q[:, 3, 1] + q[:, 2, 2] + q[:, 3, 2]) / 2  # thigh + calf angle of the rear legs
    force = None if rl.foot_force_z is None else rl.foot_force_z[sel][:, 2:].mean(axis=1) / 100.0
    c = np.array(robot.load_description(params).links["trunk"].com)
    base_z = take.pos[:, 2] - (trial_log.quat_to_matrix(take.quat) @ c)[:, 2]  # the MoCap's CoM back to the trunk origin
    pitch = pitch_from_quat(take.quat)
    grid = np.arange(-SEARCH_S, SEARCH_S + 1e-9, 0.001)
    plain, full = _costs(take.t, base_z, pitch, rl.t[sel], bx[sel], bz[sel], calf[sel], force, grid)
    b_full, b_plain = _best(grid, full), _best(grid, plain)
    if b_full is None or b_plain is None:
        return None
    unc = abs(b_full[0] - b_plain[0]) / 2 + (NO_FORCE_UNCERTAINTY_S if force is None else 0.0)
    return Found(offset_s=b_full[0], mismatch_m=b_plain[1], uncertainty_s=unc, at_edge=b_full[2] or b_plain[2],
                 residual_m=b_full[1], with_force=force is not None)


def clock_offset(take: MocapTake, rl: RobotLog, given: float | str | None = None,
                 params: robot.RobotParams | None = None, tolerance_s: float | None = None) -> ClockOffset:
    """The offset to apply: ``given`` None or "auto" (found from the data, the default) or seconds (as given).

    ``tolerance_s``: the clock tolerance (:func:`clock_tolerance`; default from the take's largest horizontal
    speed and :data:`X_TOLERANCE_M`). See the module docstring for what is refused (:class:`ClockError`).
    """
    if tolerance_s is None:
        from .timeline import filtered_velocities

        tolerance_s = clock_tolerance(float(np.abs(filtered_velocities(take)[0][:, 0]).max()) if len(take) > 1 else 0.0)
    found = find_offset(take, rl, params)
    names = f"{take.meta.get('file', 'the take')} and {rl.meta.get('file', 'the robot log')}"
    ms = lambda v: f"{1000 * v:+.1f} ms"  # noqa: E731
    if given is None or given == "auto":
        if found is None:
            raise ClockError(f"{names}: the clock offset cannot be found from the data: the robot log has no 0.1 s of "
                             f"rear-leg stance that the take covers within +-{1000 * SEARCH_S:.0f} ms; pass "
                             "--offset-ms MS (the MoCap time minus the robot's at one instant, measured otherwise)")
        if found.mismatch_m > MAX_MISMATCH_M or (found.with_force and found.residual_m > MAX_RESIDUAL_M):
            raise ClockError(f"{names}: these do not look like one trial: the robot log's rear legs explain the "
                             f"take's trunk height to {1000 * found.mismatch_m:.1f} mm r.m.s. at best (at "
                             f"{ms(found.offset_s)}; {1000 * found.residual_m:.1f} mm with the foot compression and "
                             f"calf terms), more than {1000 * MAX_MISMATCH_M:.0f} mm ({1000 * MAX_RESIDUAL_M:.1f} mm) "
                             "(another trial's take or log, legs swapped or mislabelled, or a robot unlike its URDF); "
                             "if they are one trial, pass --offset-ms MS with the clock offset measured otherwise")
        if found.at_edge:
            raise ClockError(f"{names}: the best clock offset lies at the edge of the +-{1000 * SEARCH_S:.0f} ms "
                             f"search ({ms(found.offset_s)}): the clocks differ by more; pass --offset-ms MS")
        if found.uncertainty_s > tolerance_s:
            raise ClockError(f"{names}: the clock offset found from the data, {ms(found.offset_s)}, is uncertain by "
                             f"+-{1000 * found.uncertainty_s:.1f} ms, more than the clock tolerance "
                             f"{1000 * tolerance_s:.1f} ms (a quarter of the x tolerance at the trunk's speed); "
                             "synchronise the clocks and pass --offset-ms MS")
        return ClockOffset(round(found.offset_s, 4), round(found.offset_s, 4), round(found.mismatch_m, 6), "found",
                           False, tolerance_s, round(found.uncertainty_s, 4))
    applied = float(given)
    if found is None:
        return ClockOffset(applied, None, None, "given", False, tolerance_s, None)
    far = found.mismatch_m <= MAX_MISMATCH_M and abs(applied - found.offset_s) > tolerance_s + found.uncertainty_s
    return ClockOffset(applied, round(found.offset_s, 4), round(found.mismatch_m, 6), "given", bool(far), tolerance_s,
                       round(found.uncertainty_s, 4))
