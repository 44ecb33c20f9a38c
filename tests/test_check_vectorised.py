"""The vectorised independent check (jumpilc_core.ilc.check) against the loop implementation it replaced.

The reference functions below are copies of the former loop/set code of check.py (force profile,
row coverage, leg reach and knee clearance); the new code must give the same values (within 1e-9
absolute or 1e-12 relative) on the real QP of a simulated forward 60 cm first trial, on force
profiles and state changes that violate every family, and on problems whose rows were tampered.
"""

import dataclasses
import warnings

import numpy as np
import pytest

from jumpilc_core import control, experiments, ilc, sim
from jumpilc_core.io import trial_log
from jumpilc_core.model import legs, robot, srb
from jumpilc_core.ilc import check
from jumpilc_core.ilc import ILCError
from jumpilc_core.ilc import build_problem

warnings.filterwarnings("ignore", category=UserWarning, module="qpsolvers")

FORCE_KEYS = ("swing_zero", "normal_force", "friction", "torque", "voltage")


# ============================================================================================
# The reference: the former loop implementation, verbatim but for names
# ============================================================================================
def ref_check_force_profile(u, log, sched, cfg, params=None, u_relax=None):
    p = params or robot.RobotParams.default()
    desc = robot.load_description(params)
    g = legs.leg_geometry(params)
    ly = [desc.joint(f"{leg}_thigh_joint").xyz[1] for leg in robot.LEGS]
    mask = sched.stance_mask()
    viol = {"swing_zero": 0.0, "normal_force": 0.0, "friction": 0.0, "torque": 0.0, "voltage": 0.0}
    swing = np.abs(u[~mask]).max() if (~mask).any() else 0.0
    viol["swing_zero"] = float(swing)
    R_all = trial_log.quat_to_matrix(log.base_quat[: sched.n_c])
    J = np.empty((3, 3))
    for t in range(sched.n_c):
        for pair in (0, 1):
            if not mask[t, 2 * pair]:
                continue
            fx, fz = u[t, 2 * pair], u[t, 2 * pair + 1]
            viol["normal_force"] = max(viol["normal_force"], cfg.f_min - fz, fz - cfg.f_max)
            viol["friction"] = max(viol["friction"], abs(fx) - cfg.mu * fz)
            f_world = np.array([fx, 0.0, fz]) / 2
            for leg in ((0, 1) if pair == 0 else (2, 3)):
                q = log.q[t, 3 * leg:3 * leg + 3]
                control.leg_jacobian(q[0], q[1], q[2], ly[leg], g.thigh_length, g.calf_length, J)
                tau = -J.T @ (R_all[t].T @ f_world)
                qd = log.qd[t, 3 * leg:3 * leg + 3]
                t_hi = np.array(p.torque_limit, float)  # (hip, thigh, calf)
                v_hi = np.full(3, p.battery_voltage)
                t_lo, v_lo = -t_hi, -v_hi
                if u_relax is not None:
                    tau_r = -J.T @ (R_all[t].T @ (np.array([u_relax[t, 2 * pair], 0.0, u_relax[t, 2 * pair + 1]]) / 2))
                    volt_r = p.rho_kind * tau_r + p.sigma_kind * qd
                    t_hi, t_lo = np.maximum(t_hi, tau_r), np.minimum(t_lo, tau_r)
                    v_hi, v_lo = np.maximum(v_hi, volt_r), np.minimum(v_lo, volt_r)
                viol["torque"] = max(viol["torque"], float(np.max(np.r_[tau - t_hi, t_lo - tau])))
                volt = p.rho_kind * tau + p.sigma_kind * qd
                viol["voltage"] = max(viol["voltage"], float(np.max(np.r_[volt - v_hi, v_lo - volt])))
    return {k: max(0.0, float(v)) for k, v in viol.items()}


def ref_expected_rows(family, sched):
    mask = sched.stance_mask()
    if family in ("leg reach", "knee clearance"):
        return {(int(t), i, -1, 1) for i, _, end in sched.stance_legs() for t in range(1, end)}
    if family == "friction":
        return {(int(t), p, -1, sd) for p in (0, 1) for t in np.flatnonzero(mask[:, 2 * p]) for sd in (1, -1)}
    if family == "torque/voltage":
        return {(int(t), leg // 2, 3 * leg + j, sd) for leg in range(4) for t in np.flatnonzero(mask[:, 2 * (leg // 2)])
                for j in range(3) for sd in (1, -1)}
    raise ILCError(f"no independent check for the QP row family {family!r}")


def ref_row_coverage(problem, sched, cfg):
    wanted = ["friction", "torque/voltage"] + [f for f, m in (("leg reach", cfg.reach_margin),
                                                              ("knee clearance", cfg.knee_margin)) if m is not None]
    fam = np.array(problem.families)
    bad = sum(1 for f in set(problem.families) if f not in wanted)
    for f in wanted:
        m = fam == f
        have = set(zip(*(problem.meta[k][m].tolist() for k in ("t", "leg", "motor", "side"))))
        bad += len(have ^ ref_expected_rows(f, sched))
    n_chain = len(problem.layout.chain)
    bad += abs(problem.Aeq.shape[0] - 6 * n_chain) // 6
    return float(bad)


def _ref_moved_hip(log, t, dx, pair, g):
    c0, s0 = np.cos(log.pitch[t]), np.sin(log.pitch[t])
    wx, wz = log.x[t] - log.base_pos[t, 0], log.z[t] - log.base_pos[t, 2]
    vx = g.hip_x[pair] - (c0 * wx - s0 * wz)
    vz = g.hip_z[pair] - (s0 * wx + c0 * wz)
    c, s = np.cos(log.pitch[t] + dx[:, 2]), np.sin(log.pitch[t] + dx[:, 2])
    return np.stack([log.x[t] + dx[:, 0] + c * vx + s * vz, log.z[t] + dx[:, 1] - s * vx + c * vz], axis=1)


def _ref_first_order(f, dx, h=1e-6):
    zero = np.zeros_like(dx)
    out = f(zero)
    for j in range(3):
        d = np.zeros_like(dx)
        d[:, j] = h
        out = out + (f(d) - f(-d)) / (2 * h) * dx[:, j]
    return out


def _ref_leg_rows(problem, family, leg):
    m = problem.rows_of(family) & (problem.meta["leg"] == leg)
    return problem.meta["t"][m]


def ref_reach_violation(problem, log, dx, margin, params=None):
    g = legs.leg_geometry(params)
    q2 = g.calf_range[1]
    d_max = float(np.hypot(g.calf_length * np.sin(q2), g.thigh_length + g.calf_length * np.cos(q2)))
    feet = check._sagittal_feet(log, problem.layout.n_c, g)
    worst = 0.0
    for i, pair in ((0, "front"), (1, "rear")):
        t = _ref_leg_rows(problem, "leg reach", i)
        if len(t):
            dist = _ref_first_order(lambda d: np.linalg.norm(_ref_moved_hip(log, t, d, pair, g) - feet[t, i], axis=1),
                                    dx[t, :3])
            worst = max(worst, float((dist - (d_max - margin)).max()))
    return worst


def _ref_knee(hip, foot, l1, l2, branch):
    d = foot - hip
    dist = np.linalg.norm(d, axis=1)
    e = d / dist[:, None]
    a = (l1 ** 2 - l2 ** 2 + dist ** 2) / (2 * dist)
    h = np.sqrt(np.maximum(l1 ** 2 - a ** 2, 0.0))
    normal = np.stack([-e[:, 1], e[:, 0]], axis=1)
    return hip + a[:, None] * e + (branch * h)[:, None] * normal


def ref_knee_violation(problem, log, dx, margin, params=None):
    p = params or robot.RobotParams.default()
    g = legs.leg_geometry(params)
    l1, l2 = g.thigh_length, g.calf_length
    feet = check._sagittal_feet(log, problem.layout.n_c, g)
    q = log.q.reshape(len(log), 4, 3)
    worst = 0.0
    for i, pair, (a, b) in ((0, "front", (0, 1)), (1, "rear", (2, 3))):
        t = _ref_leg_rows(problem, "knee clearance", i)
        if not len(t):
            continue
        hip0, foot = _ref_moved_hip(log, t, np.zeros((len(t), 3)), pair, g), feet[t, i]
        q1 = 0.5 * (q[t, a, 1] + q[t, b, 1])
        c, s = np.cos(log.pitch[t]), np.sin(log.pitch[t])
        kb = np.stack([g.hip_x[pair] - l1 * np.sin(q1), g.hip_z[pair] - l1 * np.cos(q1)], axis=1)
        knee0 = np.stack([log.base_pos[t, 0] + c * kb[:, 0] + s * kb[:, 1],
                          log.base_pos[t, 2] - s * kb[:, 0] + c * kb[:, 1]], axis=1)
        up = _ref_knee(hip0, foot, l1, l2, np.ones(len(t)))
        down = _ref_knee(hip0, foot, l1, l2, -np.ones(len(t)))
        branch = np.where(np.linalg.norm(up - knee0, axis=1) <= np.linalg.norm(down - knee0, axis=1), 1.0, -1.0)
        height = _ref_first_order(lambda d: _ref_knee(_ref_moved_hip(log, t, d, pair, g), foot, l1, l2, branch)[:, 1],
                                  dx[t, :3])
        floor = foot[:, 1] - p.foot_radius + p.thigh_capsule_radius + margin
        worst = max(worst, float((floor - height).max()))
    return worst


def ref_check_solution(problem, z, u_k, log, sched, cfg, model, relaxed=False):
    lay = problem.layout
    u_next = u_k + lay.input_change(z)
    u_next[~sched.stance_mask()] = 0.0
    checks = ref_check_force_profile(u_next, log, sched, cfg, u_relax=u_k if relaxed else None)
    dx = check.srb_prediction(log, u_next - u_k, sched, model)
    checks["srb_dynamics"] = float(np.abs(lay.state_change(z) - dx[lay.chain]).max())
    if "leg reach" in problem.families:
        checks["leg_reach"] = max(0.0, ref_reach_violation(problem, log, dx, cfg.reach_margin))
    if "knee clearance" in problem.families:
        checks["knee_clearance"] = max(0.0, ref_knee_violation(problem, log, dx, cfg.knee_margin))
    checks["row_coverage"] = ref_row_coverage(problem, sched, cfg)
    return checks, dx


def assert_same(new, ref):
    """Same keys; each value within 1e-9 absolute or 1e-12 relative of the reference."""
    assert list(new) == list(ref)
    for k in ref:
        assert abs(new[k] - ref[k]) <= max(1e-9, 1e-12 * abs(ref[k])), (k, new[k], ref[k])


# ============================================================================================
# The real QP of the forward 60 cm first trial
# ============================================================================================
@pytest.fixture(scope="module")
def fwd60():
    start = ilc.Start.from_reference(experiments.ROOT / "data/references/fwd60.npz")
    plant = sim.Plant(sim.plant_for(ilc.Target(0.6)))
    log = sim.run_trial(plant, start.command, 1.5)
    sched = ilc.Schedule.of(start.command)
    model = srb.SRBParams.from_robot(start.command.q_ref[0])
    u = np.array(start.command.u[: sched.n_c], float)
    cfg = ilc.ILCConfig()
    pb = build_problem(log, u, start.target_state(ilc.Target(0.6)), sched, 1, cfg, model)
    return log, sched, model, u, cfg, pb


def _profiles(u, sched, cfg, rng):
    """Force profiles (name, u) that each violate some family (and the trial's own, which violates none)."""
    n_dc, n_c = sched.n_dc, sched.n_c
    out = [("trial k", u.copy())]
    a = u.copy()
    a[n_dc + 10:n_dc + 20, 0:2] = (5.0, 30.0)  # front pair pushing in rear-leg contact
    out.append(("swing", a))
    a = u.copy()
    a[50, 1] = cfg.f_min - 7.0
    a[n_dc + 30, 3] = cfg.f_max + 11.0
    out.append(("normal force", a))
    a = u.copy()
    a[120, 0] = 2.0 * cfg.mu * a[120, 1] + 3.0
    a[n_c - 20, 2] = -1.7 * cfg.mu * a[n_c - 20, 3] - 1.0
    out.append(("friction", a))
    out.append(("torque and voltage", 3.0 * u))
    for i in range(3):
        out.append((f"random {i}", u + rng.normal(scale=(20.0, 60.0, 20.0, 60.0), size=u.shape)))
    return out


def test_force_profile_matches_the_loop_reference(fwd60):
    log, sched, model, u, cfg, pb = fwd60
    rng = np.random.default_rng(7)
    worst = dict.fromkeys(FORCE_KEYS, 0.0)
    for name, prof in _profiles(u, sched, cfg, rng):
        for relax_name, relax in (("no relax", None), ("relax to u_k", u), ("relax to 2.5 u_k", 2.5 * u),
                                  ("relax to a random profile", u + rng.normal(scale=80.0, size=u.shape))):
            ref = ref_check_force_profile(prof, log, sched, cfg, u_relax=relax)
            new = ilc.check_force_profile(prof, log, sched, cfg, u_relax=relax)
            assert_same(new, ref)
            if relax is None:
                worst = {k: max(worst[k], ref[k]) for k in FORCE_KEYS}
    # every family was violated somewhere, so the comparison could fail
    assert all(v > 1e-3 for v in worst.values()), worst
    # and the relaxed band is used: 3 u_k is outside its band, less so relative to 2.5 u_k
    big = 3.0 * u
    assert (ilc.check_force_profile(big, log, sched, cfg, u_relax=2.5 * u)["torque"]
            < ilc.check_force_profile(big, log, sched, cfg)["torque"])


def test_feedforward_kernel_is_the_controllers_logged_feedforward(fwd60):
    """control.feedforward_torques reproduces the tau_ff the controller logged (proposed method: no tau_j)."""
    log, sched, model, u, cfg, pb = fwd60
    n = sched.n_c
    desc, g = robot.load_description(), legs.leg_geometry()
    ly = np.array([desc.joint(f"{leg}_thigh_joint").xyz[1] for leg in robot.LEGS])
    out = np.empty((n, 12))
    control.feedforward_torques(np.ascontiguousarray(log.q[:n]), np.ascontiguousarray(log.base_quat[:n]),
                                np.ascontiguousarray(log.u[:n]), ly, g.thigh_length, g.calf_length, out)
    assert np.abs(log.tau_ff[:n]).max() > 10.0
    np.testing.assert_allclose(out, log.tau_ff[:n], rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="instants"):  # a short profile is refused, not read past its end
        ilc.check_force_profile(u, log, sched, cfg, u_relax=u[:-1])


def _z_of(pb, du, dx, rng=None, noise=0.0):
    lay = pb.layout
    z = np.r_[du.ravel()[lay.free], dx[lay.chain].ravel()]
    if rng is not None:
        z[lay.nu:] += noise * rng.normal(size=len(z) - lay.nu)
    return z


def test_check_solution_and_workspace_match_the_reference(fwd60):
    log, sched, model, u, cfg, pb = fwd60
    rng = np.random.default_rng(3)
    worst = {"leg_reach": 0.0, "knee_clearance": 0.0, "srb_dynamics": 0.0}
    for scale in (0.0, 1.0, 20.0, 60.0, 150.0):
        for rep in range(2):
            du = scale * rng.normal(size=u.shape) + (scale * np.array([0.5, -1.0, 0.5, -1.0]) if rep else 0.0)
            du[~sched.stance_mask()] = 0.0
            dx = check.srb_prediction(log, du, sched, model)
            z = _z_of(pb, du, dx, rng, noise=1e-3 * scale)
            for relaxed in (False, True):
                ref, dx_ref = ref_check_solution(pb, z, u, log, sched, cfg, model, relaxed=relaxed)
                new, dx_new = ilc.check_solution(pb, z, u, log, sched, cfg, model, relaxed=relaxed)
                assert_same(new, ref)
                np.testing.assert_array_equal(dx_new, dx_ref)
                worst = {k: max(worst[k], ref[k]) for k in worst}
            for margin in (0.0, 0.003, 0.05):  # the workspace rows directly, at other margins too
                for f_new, f_ref in ((check.reach_violation, ref_reach_violation),
                                     (check.knee_violation, ref_knee_violation)):
                    a, b = f_new(pb, log, dx, margin), f_ref(pb, log, dx, margin)
                    assert abs(a - b) <= max(1e-9, 1e-12 * abs(b)), (f_new.__name__, margin, a, b)
    assert all(v > 1e-4 for v in worst.values()), worst


# ============================================================================================
# Row coverage on tampered rows
# ============================================================================================
def _with_rows(pb, families, meta):
    return dataclasses.replace(pb, families=tuple(families), meta={k: np.asarray(v) for k, v in meta.items()})


def _take(pb, idx):
    """The problem with its rows (families and metadata) taken at ``idx`` (drops, duplicates, reorders)."""
    return _with_rows(pb, np.array(pb.families, dtype=object)[idx], {k: v[idx] for k, v in pb.meta.items()})


def _edit(pb, i, **changes):
    """Row ``i`` appended again with some fields changed (family and/or metadata)."""
    fam = list(pb.families) + [changes.pop("family", pb.families[i])]
    meta = {k: np.r_[v, changes.get(k, v[i])] for k, v in pb.meta.items()}
    return _with_rows(pb, fam, meta)


def test_row_coverage_matches_the_set_reference_on_tampered_rows(fwd60):
    log, sched, model, u, cfg, pb = fwd60
    n = len(pb.families)
    fam = np.array(pb.families)
    reach0 = int(np.flatnonzero((fam == "leg reach") & (pb.meta["t"] == 50) & (pb.meta["leg"] == 0))[0])
    fric = int(np.flatnonzero(fam == "friction")[10])
    torq = int(np.flatnonzero(fam == "torque/voltage")[100])
    everything = np.arange(n)
    cases = {  # name: (problem, config, the count today's set-based code gives)
        "as built": (pb, cfg, 0),
        "one reach row dropped": (_take(pb, np.delete(everything, reach0)), cfg, 1),
        "a reach row at t = 50 dropped on both legs": (
            _take(pb, np.flatnonzero(~((fam == "leg reach") & (pb.meta["t"] == 50)))), cfg, 2),
        "a row duplicated (a set: counts nothing)": (_take(pb, np.r_[everything, torq]), cfg, 0),
        "rows reversed": (_take(pb, everything[::-1]), cfg, 0),
        "a row dropped and another duplicated": (_take(pb, np.r_[np.delete(everything, fric), torq]), cfg, 1),
        "a whole family dropped": (_take(pb, np.flatnonzero(fam != "knee clearance")), cfg, None),
        "a row moved to another instant": (_edit(_take(pb, np.delete(everything, torq)), torq - 1,
                                                 t=pb.meta["t"][torq - 1] + 1), cfg, None),
        "a friction row relabelled torque/voltage": (_edit(pb, fric, family="torque/voltage"), cfg, 1),
        "a row at t < 0": (_edit(pb, fric, t=-3), cfg, 1),
        "a row past N_c, twice": (_edit(_edit(pb, fric, t=10 ** 6), fric, t=10 ** 6), cfg, 1),
        "a row with motor 99": (_edit(pb, torq, motor=99), cfg, 1),
        "a row with leg 7 and side 0": (_edit(pb, torq, leg=7, side=0), cfg, 1),
        "a row with side 0": (_edit(pb, reach0, side=0), cfg, 1),
        "an unknown family, twice": (_edit(_edit(pb, fric, family="new family"), fric, family="new family"), cfg, 1),
        "no knee margin": (pb, dataclasses.replace(cfg, knee_margin=None), 1),
        "no reach nor knee margin": (pb, dataclasses.replace(cfg, reach_margin=None, knee_margin=None), 2),
        "one SRB block short": (dataclasses.replace(pb, Aeq=pb.Aeq[:-6]), cfg, 1),
        "no rows": (_take(pb, np.array([], int)), cfg, None),
    }
    for name, (problem, c, want) in cases.items():
        ref = ref_row_coverage(problem, sched, c)
        new = check.row_coverage(problem, sched, c)
        assert new == ref, (name, new, ref)
        if want is not None:
            assert ref == want, (name, ref)
    # random tampering: rows dropped, duplicated and edited (inside and outside the required table)
    rng = np.random.default_rng(11)
    for seed in range(25):
        idx = np.r_[rng.choice(n, n - rng.integers(0, 30), replace=False), rng.integers(0, n, rng.integers(0, 30))]
        problem = _take(pb, idx)
        meta = {k: v.copy() for k, v in problem.meta.items()}
        rows = rng.integers(0, len(idx), rng.integers(0, 20))
        for k, lo, hi in (("t", -5, sched.n_c + 5), ("leg", -1, 3), ("motor", -2, 13), ("side", -2, 3)):
            pick = rows[rng.random(len(rows)) < 0.4]
            meta[k][pick] = rng.integers(lo, hi, len(pick))
        families = list(problem.families)
        for r in rows[rng.random(len(rows)) < 0.2]:
            families[r] = str(rng.choice(["friction", "torque/voltage", "leg reach", "knee clearance", "other"]))
        problem = _with_rows(problem, families, meta)
        for c in (cfg, dataclasses.replace(cfg, knee_margin=None)):
            ref, new = ref_row_coverage(problem, sched, c), check.row_coverage(problem, sched, c)
            assert new == ref, (seed, new, ref)


def test_check_solution_counts_tampered_rows_as_today(fwd60):
    log, sched, model, u, cfg, pb = fwd60
    du = np.zeros_like(u)
    z = _z_of(pb, du, check.srb_prediction(log, du, sched, model))
    fam = np.array(pb.families)
    short = _take(pb, np.flatnonzero(~((fam == "leg reach") & (pb.meta["t"] == 50))))
    for problem in (pb, short, _take(pb, np.r_[np.arange(len(fam)), 5])):
        ref, _ = ref_check_solution(problem, z, u, log, sched, cfg, model)
        new, _ = ilc.check_solution(problem, z, u, log, sched, cfg, model)
        assert_same(new, ref)
    assert ilc.check_solution(short, z, u, log, sched, cfg, model)[0]["row_coverage"] == 2
    with pytest.raises(ILCError, match="no independent check"):
        ilc.check_solution(_edit(pb, 0, family="new family"), z, u, log, sched, cfg, model)
