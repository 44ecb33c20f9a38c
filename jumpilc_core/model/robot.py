"""The robot model (Unitree A1, Go1 or Go2): one source of truth for Pinocchio, MuJoCo and the 2D sagittal model.

Design
------
* A robot is data: its URDF shipped inside the ``example-robot-data`` wheel (no network) plus one small
  config, ``resources/<robot>.json`` (:data:`ROBOTS`: motor figures, battery voltage, collision sizes,
  the nominal crouch, each with its source in ``_sources``; ``jumpilc info --robot NAME`` prints them).
  Joint torque and speed limits are the URDF's ``effort`` and ``velocity`` per joint kind (hip, thigh,
  calf), read by :meth:`RobotParams.load`, never copied. :func:`load_description` parses the URDF,
  brings its names to one convention (the link carrying the hips is ``trunk``, the foot joints
  ``<leg>_foot_fixed``) and applies the optional :class:`RobotParams` overrides (mass scale, CoM
  shift per link, e.g. for a deliberately mis-modelled "hardware surrogate") *once*; every model
  below is built from that one :class:`Description`.
* Pinocchio (:func:`pinocchio_model`): the (overridden) URDF with a free-flyer root.
* MuJoCo (:func:`add_robot_to_spec`): the same link tree written into a ``mujoco.MjSpec`` body by
  body, legs in :data:`LEGS` order whatever the URDF's order. The URDF's ``floating_base`` joint is
  ``fixed`` (a naive MuJoCo load welds the trunk to the world), so the trunk gets a free joint (or
  the planar slide-x/slide-z/hinge-y triple). The meshes are ``.dae``/``.stl`` (MuJoCo cannot load
  the former), so collision geometry is simple: a trunk box, thigh and calf capsules, foot spheres.
  Masses and inertias are exactly the URDF's (no inertia from geometry); fixed-joint links (IMU,
  rotors, feet) are fused into their parents by MuJoCo's compiler, the same merge Pinocchio makes, so
  bodies correspond one to one.
* The 2D sagittal model (:func:`sagittal_model`): trunk x, z, pitch and, per leg pair (front, rear),
  a hip (thigh) and knee (calf) joint whose links lump the left and right legs with everything fixed
  to them. The abduction (hip) links are rigidly attached to the trunk (abduction held at 0).

Conventions (all modules): x forward, y left, z up; pitch positive nose-down, i.e. a right-hand
rotation about the left-pointing y axis; SI units (m, rad, kg, N, s). Joint order is the URDF's as
written in the URDF file (:data:`JOINT_NAMES`, also Unitree's motor order FR, FL, RR, RL; Pinocchio
orders them differently, see :func:`pinocchio_indices`); legs are named FR, FL, RR, RL; the 2D model's joint
order is (front hip, front knee, rear hip, rear knee).
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np


LEGS: tuple[str, ...] = ("FR", "FL", "RR", "RL")
"""Leg names in URDF order: front-right, front-left, rear-right, rear-left."""
LEG_PAIRS: dict[str, tuple[str, str]] = {"front": ("FR", "FL"), "rear": ("RR", "RL")}
"""Left/right legs lumped into one 2D leg."""
JOINT_KINDS: tuple[str, ...] = ("hip", "thigh", "calf")
JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{kind}_joint" for leg in LEGS for kind in JOINT_KINDS)
"""The 12 actuated joints, in the order used by every array of joint values in this project."""

ROBOTS: tuple[str, ...] = ("a1", "go1", "go2")
"""The robots with a config in ``resources/<name>.json`` (their URDFs ship in ``example-robot-data``)."""
KIND_INDEX: dict[str, int] = {kind: i for i, kind in enumerate(JOINT_KINDS)}

_RESOURCES = Path(__file__).with_name("resources")
_PER_KIND = ("gear_ratio", "torque_limit", "joint_speed_limit")


def _per_kind(value) -> tuple[float, float, float]:
    """A per-joint-kind figure (hip, thigh, calf) from one number or three."""
    vals = tuple(float(v) for v in (value if isinstance(value, (list, tuple)) else (value,) * 3))
    if len(vals) != 3:
        raise ValueError(f"expected one number or three (hip, thigh, calf), got {value!r}")
    return vals


# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RobotParams:
    """One robot's small config (``resources/<name>.json``), its URDF's joint limits, and overrides.

    Motor model, per joint: V = rho*tau + sigma*qd with rho = R/(K_t*g_r) [V/(N*m)] and sigma = K_t*g_r
    [V*s/rad] (back-EMF constant equal to K_t in SI units). Per-kind figures (``gear_ratio``,
    ``torque_limit``, ``joint_speed_limit``) are (hip, thigh, calf) tuples; the torque and speed limits
    are the URDF's ``effort`` and ``velocity`` (filled in by :meth:`load`, never copied into the config).
    ``mass_scale`` and ``com_shift`` are overrides per URDF link name (factor on mass and rotational
    inertia; CoM shift in m, link frame).
    """

    name: str
    urdf: str  # path inside example-robot-data's robots/ folder
    gear_ratio: tuple[float, float, float]
    torque_constant: float  # N*m/A
    winding_resistance: float  # ohm
    battery_voltage: float  # V
    torque_limit: tuple[float, float, float]  # N*m, the URDF's effort per joint kind
    joint_speed_limit: tuple[float, float, float]  # rad/s, the URDF's velocity per joint kind
    foot_radius: float  # m
    trunk_box: tuple[float, float, float]  # m, full side lengths
    thigh_capsule_radius: float  # m
    calf_capsule_radius: float  # m
    crouch_height: float  # m, trunk origin height of the crouch a jump starts from (to.TOConfig.start_height)
    landing_height: float  # m, trunk origin above the surface at touch-down (to.TOConfig.landing_height)
    mass_scale: tuple[tuple[str, float], ...] = ()
    com_shift: tuple[tuple[str, tuple[float, float, float]], ...] = ()
    calf_length_delta: float = 0.0  # m added to every calf (foot joint offset); < 0: e.g. a deforming foot

    @classmethod
    def load(cls, name: str = "a1") -> "RobotParams":
        """The parameters of robot ``name`` (one of :data:`ROBOTS`): its config and its URDF's limits."""
        if name not in ROBOTS:
            raise ValueError(f"unknown robot {name!r}; one of {', '.join(ROBOTS)}")
        return _load(name)

    @classmethod
    def default(cls) -> "RobotParams":
        """The A1 (the paper's robot), without overrides."""
        return cls.load("a1")

    @classmethod
    def from_dict(cls, d: dict) -> "RobotParams":
        """The parameters :meth:`to_dict` wrote (JSON lists back to tuples)."""
        d = dict(d)
        for k in (*_PER_KIND, "trunk_box"):
            d[k] = tuple(float(v) for v in d[k])
        d["mass_scale"] = tuple((k, float(v)) for k, v in d.get("mass_scale", ()))
        d["com_shift"] = tuple((k, tuple(float(x) for x in v)) for k, v in d.get("com_shift", ()))
        return cls(**d)

    def replace(self, **changes) -> "RobotParams":
        """A copy with some fields changed (the only way to override a parameter)."""
        return dataclasses.replace(self, **changes)

    def nominal(self) -> "RobotParams":
        """The robot's nominal model: these parameters without the overrides only a plant carries.

        Mass scale, CoM shift and calf-length change describe how a (simulated) robot differs from
        its model; its on-board controller and sensor processing know only the nominal model.
        """
        return dataclasses.replace(self, mass_scale=(), com_shift=(), calf_length_delta=0.0)

    @property
    def rho_kind(self) -> np.ndarray:
        """Voltage per joint torque, V/(N*m), per joint kind (hip, thigh, calf)."""
        return np.array([self.winding_resistance / (self.torque_constant * g) for g in self.gear_ratio])

    @property
    def sigma_kind(self) -> np.ndarray:
        """Back-EMF voltage per joint speed, V*s/rad, per joint kind (hip, thigh, calf)."""
        return np.array([self.torque_constant * g for g in self.gear_ratio])

    def per_joint(self, per_kind) -> np.ndarray:
        """A per-kind figure (hip, thigh, calf) for the 12 joints of :data:`JOINT_NAMES`, (12,)."""
        return np.tile(np.asarray(per_kind, float), len(LEGS))

    def per_sagittal(self, per_kind) -> np.ndarray:
        """A per-kind figure for the 2D model's joints (front hip, knee, rear hip, knee) = (thigh, calf) x 2, (4,)."""
        v = np.asarray(per_kind, float)
        return np.array([v[1], v[2], v[1], v[2]])

    @property
    def max_torque_limit(self) -> float:
        """The largest joint torque limit of any joint, N*m (axis ranges, summaries)."""
        return float(max(self.torque_limit))

    def to_dict(self) -> dict:
        """JSON-ready dict of all fields."""
        return dataclasses.asdict(self)


def kind_text(values, fmt: str = "") -> str:
    """A per-kind figure as text: one value if hip, thigh and calf share it, else 'hip a, thigh b, calf c'."""
    vals = [float(v) for v in values]
    if len(set(vals)) == 1:
        return format(vals[0], fmt)
    return ", ".join(f"{kind} {format(v, fmt)}" for kind, v in zip(JOINT_KINDS, vals))


def sources(name: str = "a1") -> dict[str, str]:
    """Where each figure of robot ``name``'s config comes from (its ``_sources`` entry)."""
    RobotParams.load(name)  # a known robot
    return dict(json.loads((_RESOURCES / f"{name}.json").read_text()).get("_sources", {}))


@lru_cache(maxsize=None)
def _load(name: str) -> RobotParams:
    raw = json.loads((_RESOURCES / f"{name}.json").read_text())
    raw = {k: v for k, v in raw.items() if not k.startswith("_")}
    if raw.get("name") != name:
        raise ValueError(f"{_RESOURCES / (name + '.json')}: 'name' is {raw.get('name')!r}, expected {name!r}")
    raw["gear_ratio"] = _per_kind(raw["gear_ratio"])
    raw["trunk_box"] = tuple(raw["trunk_box"])
    root = ET.parse(urdf_path(raw["urdf"])).getroot()
    lim = {}
    for kind in JOINT_KINDS:
        el = root.find(f"joint[@name='FR_{kind}_joint']/limit")
        lim[kind] = (float(el.get("effort")), float(el.get("velocity")))
    raw["torque_limit"] = tuple(lim[k][0] for k in JOINT_KINDS)
    raw["joint_speed_limit"] = tuple(lim[k][1] for k in JOINT_KINDS)
    return RobotParams(**raw)


# --------------------------------------------------------------------------------------------
# URDF description
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Link:
    """A URDF link's inertial data: mass (kg), CoM (m) and inertia about the CoM (kg*m^2), link frame."""

    name: str
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[tuple[float, float, float], ...]  # 3x3, about the CoM, in the link frame


@dataclass(frozen=True)
class Joint:
    """A URDF joint: placement of the child frame in the parent frame, axis and limits (rad)."""

    name: str
    type: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float
    upper: float


@dataclass(frozen=True)
class Description:
    """The parsed (and overridden) URDF and the parameters it was built with."""

    params: RobotParams
    links: dict[str, Link] = field(hash=False)
    joints: tuple[Joint, ...]
    urdf_xml: str = field(repr=False)

    def children(self, link: str) -> list[Joint]:
        """Joints whose parent is ``link``, in URDF order."""
        return [j for j in self.joints if j.parent == link]

    @property
    def total_mass(self) -> float:
        """Sum of all link masses, kg."""
        return float(sum(lk.mass for lk in self.links.values()))

    def joint(self, name: str) -> Joint:
        """The joint named ``name``."""
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"no joint {name!r} in {self.params.urdf}")


def urdf_path(rel: str = "a1_description/urdf/a1.urdf") -> Path:
    """Path of the URDF ``rel`` (e.g. 'go1_description/urdf/go1.urdf') inside the installed ``example-robot-data`` wheel."""
    dist = importlib.metadata.distribution("example-robot-data")
    for f in dist.files or ():
        if str(f).endswith(f"robots/{rel}"):
            return Path(dist.locate_file(f))
    raise FileNotFoundError(f"{rel} not found in the example-robot-data wheel; is it installed?")


def _canonical_names(root) -> None:
    """One naming for every robot's URDF: the link carrying the hips is ``trunk`` (Go2: ``base``), the
    calf-to-foot joint ``<leg>_foot_fixed`` (Go2: ``<leg>_foot_joint``). Renamed in place."""
    hip = root.find("joint[@name='FR_hip_joint']/parent")
    old = hip.get("link")
    if old != "trunk":
        if root.find("link[@name='trunk']") is not None:
            raise ValueError(f"the URDF has a link 'trunk' besides the hips' parent {old!r}")
        root.find(f"link[@name='{old}']").set("name", "trunk")
        for el in root.iter():
            if el.tag in ("parent", "child") and el.get("link") == old:
                el.set("link", "trunk")
    for leg in LEGS:
        for j in root.findall("joint"):
            if j.find("child").get("link") == f"{leg}_foot" and j.get("type") == "fixed":
                j.set("name", f"{leg}_foot_fixed")


def _floats(text: str | None, n: int = 3, default: float = 0.0) -> tuple[float, ...]:
    if text is None:
        return (default,) * n
    vals = tuple(float(v) for v in text.split())
    if len(vals) != n:
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return vals


def rpy_to_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw (rad) to a rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@lru_cache(maxsize=16)
def load_description(params: RobotParams | None = None) -> Description:
    """Parse the A1 URDF and apply the overrides in ``params`` (default: none)."""
    params = params or RobotParams.default()
    tree = ET.parse(urdf_path(params.urdf))
    root = tree.getroot()
    _canonical_names(root)
    scale = dict(params.mass_scale)
    shift = dict(params.com_shift)
    known = {el.get("name") for el in root.findall("link")}
    for name in list(scale) + list(shift):
        if name not in known:
            raise KeyError(f"override names unknown link {name!r}; links: {sorted(known)}")
    links = {el.get("name"): _link(el, scale, shift) for el in root.findall("link")}
    joints = [_joint(el, params.calf_length_delta) for el in root.findall("joint")]
    movable = sorted(j.name for j in joints if j.type in ("revolute", "continuous"))
    if movable != sorted(JOINT_NAMES):
        raise ValueError(f"{params.urdf}: unexpected actuated joints {movable}")
    return Description(params, links, tuple(joints), ET.tostring(root, encoding="unicode"))


def _link(el, scale: dict, shift: dict) -> Link:
    """A URDF link element's inertial data with the mass scale and CoM shift applied, written back into the element
    (so that Pinocchio reads exactly the same numbers)."""
    name = el.get("name")
    inert = el.find("inertial")
    if inert is None:
        return Link(name, 0.0, (0.0, 0.0, 0.0), ((0.0,) * 3,) * 3)
    org = inert.find("origin")
    com = np.array(_floats(org.get("xyz") if org is not None else None))
    rpy = _floats(org.get("rpy") if org is not None else None)
    mass_el = inert.find("mass")
    mass = float(mass_el.get("value"))
    i_el = inert.find("inertia")
    ixx, ixy, ixz, iyy, iyz, izz = (float(i_el.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
    I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    Rin = rpy_to_matrix(rpy)
    I = Rin @ I @ Rin.T  # inertia about the CoM, expressed in the link frame
    k = scale.get(name, 1.0)
    mass, I = mass * k, I * k
    com = com + np.array(shift.get(name, (0.0, 0.0, 0.0)))
    if org is None:
        org = ET.SubElement(inert, "origin")
    org.set("xyz", " ".join(repr(float(v)) for v in com))
    org.set("rpy", "0 0 0")
    mass_el.set("value", repr(float(mass)))
    for key, val in zip(("ixx", "ixy", "ixz", "iyy", "iyz", "izz"), (I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2])):
        i_el.set(key, repr(float(val)))
    return Link(name, mass, tuple(com), tuple(tuple(r) for r in I))


def _joint(el, calf_length_delta: float) -> Joint:
    """A URDF joint element (a foot joint moved down by ``calf_length_delta``, written back into the element)."""
    if calf_length_delta and el.get("name", "").endswith("_foot_fixed"):
        o = el.find("origin")
        xyz = np.array(_floats(o.get("xyz")))
        xyz[2] -= calf_length_delta  # the foot hangs below the knee along -z
        o.set("xyz", " ".join(repr(float(v)) for v in xyz))
    org, ax, lim = el.find("origin"), el.find("axis"), el.find("limit")
    return Joint(name=el.get("name"), type=el.get("type"), parent=el.find("parent").get("link"),
                 child=el.find("child").get("link"), xyz=_floats(org.get("xyz") if org is not None else None),
                 rpy=_floats(org.get("rpy") if org is not None else None),
                 axis=_floats(ax.get("xyz")) if ax is not None else (1.0, 0.0, 0.0),
                 lower=float(lim.get("lower", "-inf")) if lim is not None else -np.inf,
                 upper=float(lim.get("upper", "inf")) if lim is not None else np.inf)


# --------------------------------------------------------------------------------------------
# Pinocchio
# --------------------------------------------------------------------------------------------
def pinocchio_model(params: RobotParams | None = None):
    """The 3D A1 as a Pinocchio model with a free-flyer root (nq = 19, nv = 18)."""
    import pinocchio as pin

    desc = load_description(params)
    return pin.buildModelFromXML(desc.urdf_xml, pin.JointModelFreeFlyer())


def _inertia_pin(link: Link):
    import pinocchio as pin

    return pin.Inertia(link.mass, np.array(link.com), np.array(link.inertia))


def pinocchio_indices(model) -> tuple[np.ndarray, np.ndarray]:
    """Indices into Pinocchio's q and v of the 12 joints in :data:`JOINT_NAMES` order."""
    iq = np.array([model.idx_qs[model.getJointId(n)] for n in JOINT_NAMES])
    iv = np.array([model.idx_vs[model.getJointId(n)] for n in JOINT_NAMES])
    return iq, iv


def sagittal_model(params: RobotParams | None = None):
    """The 2D sagittal A1 as a Pinocchio model: q = (x, z, pitch, front hip, front knee, rear hip, rear knee).

    Root: prismatic x, prismatic z and revolute y (pitch) on the trunk frame. The trunk body lumps
    the trunk, the IMU link and the four abduction links (abduction at 0). Each 2D leg lumps a left
    and a right leg: its hip joint sits at the pair's thigh-joint (x, z) in the trunk frame (y is
    dropped, it does not enter sagittal dynamics); link inertias are the sums of the left and right
    links' inertias, each expressed in its own joint frame.
    """
    import pinocchio as pin

    desc = load_description(params)
    model = pin.Model()
    model.name = f"{desc.params.name}_sagittal"
    root = pin.JointModelComposite()
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPZ())
    root.addJoint(pin.JointModelRY())
    j_root = model.addJoint(0, root, pin.SE3.Identity(), "root")
    # trunk + rigidly attached links (everything reachable by fixed joints, and the hip links)
    trunk_inertia = _lump(_fixed_subtree(desc, "trunk"))
    for leg in LEGS:
        trunk_inertia = _lump(_fixed_subtree(desc, f"{leg}_hip", _placement(desc.joint(f"{leg}_hip_joint"))),
                              trunk_inertia)
    model.appendBodyToJoint(j_root, trunk_inertia, pin.SE3.Identity())
    model.addBodyFrame("trunk", j_root, pin.SE3.Identity(), 0)
    for pair, (right, left) in LEG_PAIRS.items():
        # thigh joint placement in the trunk frame, y dropped
        M_th = _placement(desc.joint(f"{right}_hip_joint")) * _placement(desc.joint(f"{right}_thigh_joint"))
        p = M_th.translation.copy()
        p[1] = 0.0
        j_hip = model.addJoint(j_root, pin.JointModelRY(), pin.SE3(np.eye(3), p), f"{pair}_hip")
        thigh = _lump(_fixed_subtree(desc, f"{right}_thigh")) + _lump(_fixed_subtree(desc, f"{left}_thigh"))
        model.appendBodyToJoint(j_hip, thigh, pin.SE3.Identity())
        calf_j = desc.joint(f"{right}_calf_joint")
        j_knee = model.addJoint(j_hip, pin.JointModelRY(), _placement(calf_j), f"{pair}_knee")
        calf = _lump(_fixed_subtree(desc, f"{right}_calf") + _fixed_subtree(desc, f"{left}_calf"), pin.Inertia.Zero())
        model.appendBodyToJoint(j_knee, calf, pin.SE3.Identity())
        foot_M = _placement(desc.joint(f"{right}_foot_fixed"))
        model.addFrame(pin.Frame(f"{pair}_foot", j_knee, 0, foot_M, pin.FrameType.OP_FRAME))
        model.addFrame(pin.Frame(f"{pair}_knee", j_knee, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    model.lowerPositionLimit[:] = -np.inf
    model.upperPositionLimit[:] = np.inf
    return model


def _fixed_subtree(desc: Description, link: str, placement=None) -> list:
    """(placement in the parent joint's frame or None for identity, Link) of ``link`` and of every link
    rigidly attached to it (fixed joints, recursively; e.g. IMU, rotors, feet), in URDF order."""
    out = [(placement, desc.links[link])]
    for j in desc.children(link):
        if j.type == "fixed":
            out += _fixed_subtree(desc, j.child, _placement(j) if placement is None else placement * _placement(j))
    return out


def _lump(parts: list, start=None):
    """The summed spatial inertia of ``parts`` ((placement or None, Link) pairs), added to ``start`` if given."""
    total = start
    for placement, link in parts:
        inertia = _inertia_pin(link) if placement is None else placement.act(_inertia_pin(link))
        if total is None:
            total = inertia
        else:
            total += inertia
    return total


def _placement(j: Joint):
    import pinocchio as pin

    return pin.SE3(rpy_to_matrix(j.rpy), np.array(j.xyz))


