"""The model: the 7-DoF sagittal A1 as CasADi expressions (inverse dynamics, mass matrix, bias forces, points).

Derived by Newton-Euler from the parameters of :func:`jumpilc_core.model.robot.sagittal_model` (the one
robot source): a forward pass gives every body's CoM acceleration and angular acceleration, each
joint's generalised force is the moment of its subtree's inertial and gravity wrenches about the
joint (the root's: their sum), i.e. M(q) a + h(q, v). M = d(ID)/da, h = ID(q, v, 0). Units: SI.
"""

from __future__ import annotations

import numpy as np

from ..model import robot


class SagittalDynamics:
    """CasADi functions of the 2D lumped A1: inverse dynamics, mass matrix, bias forces, kinematics (SI)."""

    def __init__(self, params: robot.RobotParams | None = None):
        import casadi as ca

        self.params = params = params or robot.RobotParams.default()
        pm = robot.sagittal_model(params)
        self.nq = nq = pm.nq
        q, v, a = (ca.SX.sym(n_, nq) for n_ in ("q", "v", "a"))
        pos, ang, om, al, vel, acc = _forward_pass(pm, q, v, a)
        com, force, moment = _body_wrenches(pm, pos, ang, om, al, acc)
        tau_id = _generalised_forces(pm, pos, com, force, moment)
        self.inverse_dynamics = ca.Function("rnea", [q, v, a], [tau_id])  # = M(q) a + h(q, v)
        self.M = ca.Function("M", [q], [ca.jacobian(tau_id, a)])
        self.h = ca.Function("h", [q, v], [ca.substitute(tau_id, a, ca.SX.zeros(nq))])
        pts = _points(pm, params, pos, ang)
        self.points = {k: ca.Function(k, [q], [p]) for k, p in pts.items()}
        self.foot_jacobian = {k: ca.Function(f"J_{k}", [q], [ca.jacobian(pts[k], q)])
                              for k in ("front_foot", "rear_foot")}
        self.pin_model = pm


def _cross(w, r):
    """(w about +y) x r, for r = (x, z)."""
    import casadi as ca

    return w * ca.vertcat(r[1], -r[0])


def _forward_pass(pm, q, v, a):
    """Per joint: frame origin, angle, angular rate/acceleration, origin velocity/acceleration (dicts by joint)."""
    import casadi as ca

    pos, ang, om, al, vel, acc = {}, {}, {}, {}, {}, {}
    pos[1], ang[1], om[1], al[1] = ca.vertcat(q[0], q[1]), q[2], v[2], a[2]
    vel[1], acc[1] = ca.vertcat(v[0], v[1]), ca.vertcat(a[0], a[1])
    for j in range(2, pm.njoints):
        par = pm.parents[j]
        t = pm.jointPlacements[j].translation
        r = _rot(ang[par]) @ ca.DM([t[0], t[2]])
        pos[j] = pos[par] + r
        vel[j] = vel[par] + _cross(om[par], r)
        acc[j] = acc[par] + _cross(al[par], r) - om[par] ** 2 * r
        iq = j + 1  # joint j >= 2 has configuration index j + 1 (the root takes 0..2)
        ang[j], om[j], al[j] = ang[par] + q[iq], om[par] + v[iq], al[par] + a[iq]
    return pos, ang, om, al, vel, acc


def _body_wrenches(pm, pos, ang, om, al, acc):
    """Body CoMs and the inertial + gravity wrench (force, moment about +y) of each body."""
    import casadi as ca

    grav = ca.DM([0.0, -9.81])
    com, force, moment = {}, {}, {}
    for j in range(1, pm.njoints):
        I = pm.inertias[j]
        rc = _rot(ang[j]) @ ca.DM([I.lever[0], I.lever[2]])
        com[j] = pos[j] + rc
        ac = acc[j] + _cross(al[j], rc) - om[j] ** 2 * rc
        force[j] = I.mass * (ac - grav)
        moment[j] = I.inertia[1, 1] * al[j]
    return com, force, moment


def _generalised_forces(pm, pos, com, force, moment):
    """ID(q, v, a): root force and moment, then each joint's subtree moment about the joint."""
    import casadi as ca

    def subtree(j):
        out = [j]
        for c in range(j + 1, pm.njoints):
            if pm.parents[c] in out:
                out.append(c)
        return out

    def moment_about(o, bodies):  # sum of (c - o) x F + I alpha, about +y
        tot = 0
        for b_ in bodies:
            r = com[b_] - o
            tot += r[1] * force[b_][0] - r[0] * force[b_][1] + moment[b_]
        return tot

    everyone = list(range(1, pm.njoints))
    gen = [sum(force[b_][0] for b_ in everyone), sum(force[b_][1] for b_ in everyone),
           moment_about(pos[1], everyone)]
    gen += [moment_about(pos[j], subtree(j)) for j in range(2, pm.njoints)]
    return ca.vertcat(*gen)


def _points(pm, params: robot.RobotParams, pos, ang) -> dict:
    """World (x, z) of the feet, knees, trunk CoM and the four trunk-box corners."""
    import casadi as ca

    pts = {}
    for f in pm.frames:
        if f.name in ("front_foot", "rear_foot", "front_knee", "rear_knee"):
            t = f.placement.translation
            pts[f.name] = pos[f.parentJoint] + _rot(ang[f.parentJoint]) @ ca.DM([t[0], t[2]])
    trunk_com = np.array(robot.load_description(params).links["trunk"].com)
    pts["trunk_com"] = pos[1] + _rot(ang[1]) @ ca.DM([trunk_com[0], trunk_com[2]])
    hx, hz = params.trunk_box[0] / 2, params.trunk_box[2] / 2
    for i, (sx, sz) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        pts[f"trunk_corner{i}"] = pos[1] + _rot(ang[1]) @ ca.DM([sx * hx, sz * hz])
    return pts


def _rot(a):
    """2D rotation (x, z) of a right-hand rotation by ``a`` about +y."""
    import casadi as ca

    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, s), ca.horzcat(-s, c))
