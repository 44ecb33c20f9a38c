"""The robot written into a MuJoCo ``MjSpec``: the URDF's bodies, joints and inertias, simple collision geometry.

The URDF's meshes are ``.dae``/``.stl`` (MuJoCo cannot load the former), so collision geometry is simple: a trunk
box, thigh and calf capsules, foot spheres; masses and inertias are exactly the URDF's. The world (ground, boxes,
payload, actuators) is added by :mod:`jumpilc_core.sim.plant`.
"""

from __future__ import annotations

import numpy as np

from .robot import Joint, LEGS, Link, RobotParams, load_description, rpy_to_matrix


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Rotation matrix to a unit quaternion (w, x, y, z), MuJoCo's order."""
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, dtype=float).reshape(9))
    return q


# --------------------------------------------------------------------------------------------
# MuJoCo
# --------------------------------------------------------------------------------------------
ROBOT_CONTYPE = 1
"""Collision bit of robot geoms that touch ground and obstacles rigidly (trunk, thighs)."""
FOOT_CONTYPE = 2
"""Collision bit of feet and calves: rigid against obstacles' sides only (the ground is compliant)."""


def add_robot_to_spec(spec, root: str = "free", params: RobotParams | None = None, base_height: float = 0.3):
    """Write the A1 link tree into ``spec`` (a ``mujoco.MjSpec``); ``root`` is 'free' or 'planar'.

    Returns the trunk ``MjsBody``. Adds sites ``<leg>_foot``, ``<leg>_knee`` and ``trunk``.
    """
    import mujoco

    desc = load_description(params)
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.fusestatic = True
    spec.compiler.autolimits = True
    spec.compiler.degree = False  # URDF angles are radians
    trunk = spec.worldbody.add_body(name="trunk", pos=[0.0, 0.0, base_height])
    _set_inertial(trunk, desc.links["trunk"])
    if root == "free":
        trunk.add_freejoint(name="root")
    elif root == "planar":
        trunk.add_joint(name="root_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
        trunk.add_joint(name="root_z", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
        trunk.add_joint(name="root_pitch", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0])
    else:
        raise ValueError(f"root must be 'free' or 'planar', got {root!r}")
    bx = np.array(desc.params.trunk_box) / 2
    trunk.add_geom(name="trunk", type=mujoco.mjtGeom.mjGEOM_BOX, size=bx, contype=ROBOT_CONTYPE, conaffinity=0)
    trunk.add_site(name="trunk", pos=[0, 0, 0])
    _add_children(trunk, "trunk", desc)
    return trunk


def _set_inertial(body, link: Link) -> None:
    """The URDF link's mass, CoM and full inertia on a spec body (collision-only links: none; the compiler fuses them)."""
    if link.mass == 0.0:
        return
    body.mass = link.mass
    body.ipos = link.com
    I = np.array(link.inertia)
    body.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
    body.explicitinertial = True


def _add_children(body, link_name: str, desc) -> None:
    """The links below ``link_name`` as bodies of ``body`` (recursively), with their joints, geoms and sites."""
    import mujoco

    p = desc.params
    for j in _legs_in_order(desc.children(link_name)):
        child = body.add_body(name=j.child, pos=list(j.xyz), quat=list(matrix_to_quat(rpy_to_matrix(j.rpy))))
        _set_inertial(child, desc.links[j.child])
        if j.type in ("revolute", "continuous"):
            child.add_joint(name=j.name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(j.axis), range=[j.lower, j.upper])
        elif j.type != "fixed":
            raise ValueError(f"unsupported joint type {j.type} in the A1 URDF")
        leg = j.child[:2]
        if j.child.endswith("_thigh"):
            knee = desc.joint(f"{leg}_calf_joint").xyz
            child.add_geom(name=j.child, type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, *knee],
                           size=[p.thigh_capsule_radius, 0, 0], contype=ROBOT_CONTYPE, conaffinity=0)
        elif j.child.endswith("_calf"):
            foot = np.array(desc.joint(f"{leg}_foot_fixed").xyz)
            end = foot * (1 - (p.foot_radius + p.calf_capsule_radius) / np.linalg.norm(foot))
            # calves sink into compliant ground with the feet: they collide only with obstacle sides
            child.add_geom(name=j.child, type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, *end],
                           size=[p.calf_capsule_radius, 0, 0], contype=FOOT_CONTYPE, conaffinity=0)
            child.add_site(name=f"{leg}_knee", pos=[0, 0, 0])
        elif j.child.endswith("_foot"):
            child.add_geom(name=j.child, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[p.foot_radius, 0, 0],
                           contype=FOOT_CONTYPE, conaffinity=0)
            child.add_site(name=j.child, pos=[0, 0, 0])
        _add_children(child, j.child, desc)


def _legs_in_order(joints: list[Joint]) -> list[Joint]:
    """``joints`` with the leg joints (names starting FR, FL, RR, RL) in :data:`LEGS` order, each in its own
    slot: MuJoCo's joint, body and site order is then the same for every robot (the Go2's URDF lists FL first)."""
    slots = [i for i, j in enumerate(joints) if j.name[:2] in LEGS]
    legs = sorted((joints[i] for i in slots), key=lambda j: LEGS.index(j.name[:2]))
    out = list(joints)
    for i, j in zip(slots, legs):
        out[i] = j
    return out


