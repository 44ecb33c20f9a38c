"""The MuJoCo A1 plant: free-base (default) or planar A1, compliant ground, boxes, payload, motor limits.

Design
------
* Model: :func:`jumpilc_core.model.mujoco_spec.add_robot_to_spec` writes the URDF's bodies into an ``MjSpec``;
  this module adds the world (:mod:`jumpilc_core.model.world`): ground, boxes, an optional payload rigidly attached to the trunk
  (present in the plant only; no controller model knows of it), and actuators. Physics step 0.5 ms
  (``PlantConfig.timestep``), control at 1 kHz (``PlantConfig.control_dt``), implicit-fast
  integration.
* Ground (:class:`Ground`): a physical spring-damper per foot contact, in N/m and N*s/m. MuJoCo's own
  soft contact cannot express this: its direct ``solref`` (negative values) is a stiffness and a
  damping per unit *effective mass* of the contact, which changes with the configuration and
  differs between a standing robot and a landing foot. So foot-ground contact is not a MuJoCo
  contact here. Each foot carries three site actuators (``refsite`` = a world frame at the origin):
  their length is the foot centre's world position, their velocity its world velocity, and with an
  affine gain they produce exactly

      f_z = K * (z0 - z) - D * zdot,   clipped to f_z >= 0  (the ground only pushes),
      f_t = K_t * (a - p_xy) - D_t * v_xy  (a stick anchor), limited to |f_t| <= mu * f_z,

  where z0 = terrain height under the foot + foot radius. The actuator's ``ctrl`` switches the
  contact on when the foot penetrates and scales friction back into the cone (updated before every
  0.5 ms physics step); the anchor moves when the foot slides. Damping enters MuJoCo's implicit integrator through the
  actuators' velocity gain, so D = 3e3 N*s/m on a 0.2 kg foot is stable at 0.5 ms. Trunk and thighs
  (knees) collide rigidly with the floor and boxes (a crash); feet collide rigidly with box *sides*
  only: each box has a foot-collision copy whose top is ``Box.rigid_margin`` below its compliant top.
* Motor model (per joint, inside the plant): the commanded torque is clipped to the torque limit and
  to the band that the battery allows, V = rho*tau + sigma*qd with |V| <= V_bat, using the joint
  speed measured at the control step; the clipped torque is held for the control period. Speeds above
  the joint speed limit are counted as violations. Figures in :class:`jumpilc_core.model.robot.RobotParams`.
  Plant-only motor differences (:class:`PlantConfig`; the hardware surrogate's, :mod:`jumpilc_core.sim.surrogate`):
  ``motor_torque_scale`` (peak torque available / nominal), ``battery_voltage`` (under load, in
  the band) and ``gear_efficiency`` (the joint gets eta * tau while the motor drives, tau * qd > 0).
* Command latency (``PlantConfig.latency_steps``): the controller's command row reaches the motors
  that many 1 ms periods late. As on a Unitree robot, whose motor drivers get a LowCmd (per motor
  q, dq, Kp, Kd and a feed-forward tau) and run the joint PD themselves, the late row's set-points,
  gains and feed-forward meet the joint's *present* angle and speed (:func:`_motor_pd_kernel`): the
  latency delays the reference and the feed-forward, not the PD's own feedback. (Until 2026-12-18
  the whole torque computed by the controller was delayed, PD feedback included; the ``paper``
  surrogate's 3 ms then made the swing legs' PD nearly unstable, ``studies/surrogate_learning.py``.)

The plant exposes :meth:`Plant.sense` (one sensor row: what a robot's sensors and motion capture would report) and
:meth:`Plant.step` (apply one control period's torque command); the compiled kernels are in
:mod:`jumpilc_core.sim.kernels`, one trial with the controller in the loop is :func:`jumpilc_core.sim.rollout.run_trial`,
which writes a :class:`jumpilc_core.io.trial_log.TrialLog`. :func:`plant_for` is a target's plant.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .. import to
from ..model import legs, mujoco_spec, robot
from ..model.world import Box, Ground, Payload
from .kernels import (_I_GN, _I_GX, _I_GY, _ground_kernel, _motor_apply_kernel, _motor_kernel, _motor_pd_kernel,
                      _sense_kernel, _terrain)


GROUND_CONAFFINITY = 1  # floor and boxes collide rigidly with trunk and thighs
BOX_FOOT_CONAFFINITY = 2  # the boxes' foot-collision copies collide with feet (their sides)


@dataclass(frozen=True)
class PlantConfig:
    """Everything that defines a plant; ``mode`` is '3d' (free base) or 'planar' (slide x, slide z, hinge pitch)."""

    mode: str = "3d"
    timestep: float = 0.0005
    control_dt: float = 0.001
    ground: Ground = field(default_factory=Ground.hard)
    boxes: tuple[Box, ...] = ()
    payload: Payload | None = None
    robot: robot.RobotParams = field(default_factory=robot.RobotParams.default)
    joint_damping: float = 0.0  # N*m*s/rad viscous loss in every leg joint (plant only)
    joint_friction: float = 0.0  # N*m dry friction (MuJoCo frictionloss) in every leg joint
    latency_steps: int = 0  # control periods between a command row and the motors (their PD uses the present state)
    motor_torque_scale: float = 1.0  # peak joint torque the motors give / the robot's nominal limit (plant only)
    battery_voltage: float | None = None  # V the battery holds under load (plant only); None: the robot's nominal
    gear_efficiency: float = 1.0  # joint torque out / motor torque x gear ratio while the motor drives (plant only)

    def __post_init__(self):
        if self.mode not in ("3d", "planar"):
            raise ValueError(f"mode must be '3d' or 'planar', got {self.mode!r}")
        if self.timestep > 0.0005 + 1e-12:
            raise ValueError("the physics step must be at most 0.5 ms")
        n = self.control_dt / self.timestep
        if abs(n - round(n)) > 1e-9:
            raise ValueError("control_dt must be a whole number of physics steps")
        if self.latency_steps < 0 or self.joint_damping < 0 or self.joint_friction < 0:
            raise ValueError("latency, joint damping and joint friction must be >= 0")
        if not 0.0 < self.motor_torque_scale <= 1.5:
            raise ValueError(f"motor_torque_scale must be in (0, 1.5], got {self.motor_torque_scale!r}")
        if not 0.0 < self.gear_efficiency <= 1.0:
            raise ValueError(f"gear_efficiency must be in (0, 1], got {self.gear_efficiency!r}")
        if self.battery_voltage is not None and not 0.0 < self.battery_voltage < 100.0:
            raise ValueError(f"battery_voltage must be in (0, 100) V, got {self.battery_voltage!r}")

    @property
    def motor_voltage(self) -> float:
        """The battery voltage (V) the plant's motors get under load."""
        return self.robot.battery_voltage if self.battery_voltage is None else self.battery_voltage

    @property
    def motor_torque_limit(self) -> np.ndarray:
        """The peak joint torque (N*m) the plant's motors give, per joint (12,)."""
        return self.robot.per_joint(self.robot.torque_limit) * self.motor_torque_scale

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "PlantConfig":
        """The config :meth:`to_dict` wrote (e.g. a run folder's ``config.json["plant"]``)."""
        d = dict(d)
        r = robot.RobotParams.from_dict(d.pop("robot"))
        pl = d.pop("payload")
        return cls(**d | {"ground": Ground(**d["ground"]), "boxes": tuple(Box(**b) for b in d["boxes"]),
                          "payload": None if pl is None else Payload(**pl | {"offset": tuple(pl["offset"]),
                                                                            "size": tuple(pl["size"])}),
                          "robot": r})


class Plant:
    """A MuJoCo A1 built from a :class:`PlantConfig`; :meth:`step` advances one control period."""

    def __init__(self, config: PlantConfig | None = None):
        self.config = config = config or PlantConfig()
        self.params = p = config.robot
        self.model = m = build_model(config)
        self.data = d = mujoco.MjData(m)
        self.n_sub = int(round(config.control_dt / config.timestep))
        idx = lambda names, get: np.array([get(n) for n in names], dtype=np.int64)  # noqa: E731
        jq = idx(robot.JOINT_NAMES, lambda n: m.jnt_qposadr[m.joint(n).id])
        jv = idx(robot.JOINT_NAMES, lambda n: m.jnt_dofadr[m.joint(n).id])
        motor = idx(robot.JOINT_NAMES, lambda n: m.actuator(f"motor_{n}").id)
        gx, gy, gn = (idx(robot.LEGS, lambda leg, a=a: m.actuator(f"ground_{a}_{leg}").id) for a in "xyn")
        knee = idx(robot.LEGS, lambda leg: m.site(f"{leg}_knee").id)
        self._foot_site = idx(robot.LEGS, lambda leg: m.site(f"{leg}_foot").id)
        self._trunk = m.body("trunk").id
        # packed kernel arguments (layouts: _I_* and _F_* below)
        self._iidx = np.concatenate([jq, jv, motor, gx, gy, gn, knee])
        g = config.ground
        self._mprm = np.stack([p.per_joint(p.rho_kind), p.per_joint(p.sigma_kind), config.motor_torque_limit])
        self._fprm = np.array([config.motor_voltage, g.stiffness, g.damping,
                               g.tangential_stiffness, g.tangential_damping, g.friction, p.foot_radius,
                               *(np.array(p.trunk_box) / 2), p.thigh_capsule_radius, float(config.mode == "planar"),
                               config.gear_efficiency])
        self._boxes = np.array([[b.front_x, b.depth, b.width, b.height] for b in config.boxes], float).reshape(-1, 4)
        self._gstate = np.zeros((4, 3))  # friction anchor x, y; in contact (0/1)
        # live views into MuJoCo's buffers (valid for the plant's lifetime)
        self._bufs = (d.qpos, d.qvel, d.xmat[self._trunk], d.actuator_length, d.actuator_velocity,
                      d.actuator_force, d.site_xpos, m.actuator_gainprm, d.ctrl)
        self.t = 0.0

    # ---------------------------------------------------------------- state
    def reset(self, x: float, z: float, pitch: float, sagittal_q, sagittal_qd=None) -> None:
        """Put the robot at trunk origin (x, z) (m), ``pitch`` (rad), 2D joints (fh, fk, rh, rk) (rad), at rest."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        if self.config.mode == "3d":
            d.qpos[:3] = (x, 0.0, z)
            d.qpos[3:7] = (np.cos(pitch / 2), 0.0, np.sin(pitch / 2), 0.0)
        else:
            d.qpos[:3] = (x, z, pitch)
        jq, jv = self._iidx[0:12], self._iidx[12:24]
        d.qpos[jq] = legs.sagittal_to_joints(sagittal_q)
        if sagittal_qd is not None:
            d.qvel[jv] = legs.sagittal_to_joints(sagittal_qd, abduction=0.0)
        d.ctrl[:] = 0.0
        self._gstate[:] = 0.0
        self.t = 0.0
        mujoco.mj_forward(m, d)
        mujoco.mj_step1(m, d)  # step() expects the step-1 quantities of the current state

    def settle_height(self, pitch: float, sagittal_q) -> float:
        """Trunk height (m) at which the feet carry the robot's weight statically on this ground."""
        m, d = self.model, self.data
        self.reset(0.0, 1.0, pitch, sagittal_q)
        foot = d.site_xpos[self._foot_site]
        weight = float(m.body_subtreemass[self._trunk]) * -float(m.opt.gravity[2])
        sink = weight / 4 / self.config.ground.stiffness
        terrain = self.terrain_height(foot[:, 0], foot[:, 1]).max()
        return 1.0 + terrain + self.params.foot_radius - sink - foot[:, 2].min()

    def terrain_height(self, x, y) -> np.ndarray:
        """Height (m) of the compliant surface under points (x, y): floor 0 or a box top."""
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return np.array([_terrain(a, b, self._boxes) for a, b in zip(x.ravel(), y.ravel())]).reshape(x.shape)

    def sense(self, out: np.ndarray) -> bool:
        """Fill one sensor row (:data:`jumpilc_core.control.SENSOR_LAYOUT`); return whether the robot crashed now.

        Crash: a corner of the trunk box or a knee below the terrain surface under it.
        """
        qpos, qvel, xmat, _, _, act_force, site_xpos, _, _ = self._bufs
        return _sense_kernel(qpos, qvel, xmat, act_force, site_xpos, self._iidx, self._fprm, self._boxes, out)

    def foot_forces(self) -> np.ndarray:
        """Ground force on each foot (4, 3), N, world frame, from the last physics step."""
        f = self.data.actuator_force
        gx, gy, gn = self._iidx[_I_GX:_I_GX + 4], self._iidx[_I_GY:_I_GY + 4], self._iidx[_I_GN:_I_GN + 4]
        return np.stack([f[gx], f[gy], f[gn]], axis=1)

    def foot_positions(self) -> np.ndarray:
        """Foot-centre positions (4, 3), m, world frame."""
        return self.data.site_xpos[self._foot_site].copy()

    # ---------------------------------------------------------------- motors and stepping
    def motor_limits(self, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest joint torque (N*m) the motors can give at joint speeds ``qd`` (rad/s)."""
        v = self.config.motor_voltage
        rho, sigma, tmax = self._mprm
        lo = np.maximum((-v - sigma * np.asarray(qd)) / rho, -tmax)
        hi = np.minimum((v - sigma * np.asarray(qd)) / rho, tmax)
        return lo, hi

    def motor_command(self, row: np.ndarray) -> np.ndarray:
        """The motor drivers' torque command (12,), N*m, for a command row at the present joint state (:func:`_motor_pd_kernel`)."""
        out = np.empty(12)
        qpos, qvel = self._bufs[0], self._bufs[1]
        _motor_pd_kernel(np.asarray(row, float), qpos, qvel, self._iidx, out)
        return out

    def apply_motor_model(self, tau_cmd: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Joint torques (N*m) the motors actually give for ``tau_cmd`` at joint speeds ``qd`` (rad/s)."""
        out = np.empty(12)
        _motor_kernel(np.asarray(tau_cmd, float), np.asarray(qd, float), self._fprm, self._mprm, out)
        return out

    def step(self, tau_cmd: np.ndarray, tau_applied: np.ndarray | None = None) -> np.ndarray:
        """Apply joint torque command ``tau_cmd`` (12,), N*m, for one control period; return applied torques.

        The motor model clips the command (torque limit, battery voltage band at the measured joint
        speed); the ground model switches contacts and friction at the start of the period.
        """
        m, d = self.model, self.data
        out = np.empty(12) if tau_applied is None else tau_applied
        _, qvel, _, act_len, act_vel, _, _, gainprm, ctrl = self._bufs
        _motor_apply_kernel(tau_cmd, qvel, ctrl, self._iidx, self._fprm, self._mprm, out)
        for k in range(self.n_sub):
            if k:
                mujoco.mj_step1(m, d)
            _ground_kernel(act_len, act_vel, gainprm, ctrl, self._iidx, self._fprm, self._boxes, self._gstate)
            mujoco.mj_step2(m, d)
        mujoco.mj_step1(m, d)  # kinematics, actuator lengths/velocities of the new state
        self.t += self.config.control_dt
        return out


def build_model(config: PlantConfig) -> mujoco.MjModel:
    """Compile the MuJoCo model of a plant configuration."""
    spec = mujoco.MjSpec()
    spec.modelname = f"{config.robot.name}_{config.mode}"
    spec.option.timestep = config.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    planar = config.mode == "planar"  # planar slide joints measure from the body frame: put it at the origin
    trunk = mujoco_spec.add_robot_to_spec(spec, root="planar" if planar else "free", params=config.robot,
                                    base_height=0.0 if planar else 0.3)
    if config.joint_damping or config.joint_friction:
        for jn in robot.JOINT_NAMES:
            j = spec.joint(jn)
            j.damping = [config.joint_damping, 0.0, 0.0]  # linear term only
            j.frictionloss = config.joint_friction
    wb = spec.worldbody
    wb.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], contype=0,
                conaffinity=GROUND_CONAFFINITY, friction=[config.ground.friction, 0.005, 0.0001],
                rgba=[0.8, 0.8, 0.8, 1])
    wb.add_site(name="ground_ref", pos=[0, 0, 0])
    for i, b in enumerate(config.boxes):
        centre = [b.front_x + b.depth / 2, 0.0, b.height / 2]
        wb.add_geom(name=f"box{i}", type=mujoco.mjtGeom.mjGEOM_BOX, pos=centre,
                    size=[b.depth / 2, b.width / 2, b.height / 2], contype=0, conaffinity=GROUND_CONAFFINITY,
                    rgba=[0.6, 0.45, 0.3, 1])
        h = max(b.height - b.rigid_margin, 1e-3)
        wb.add_geom(name=f"box{i}_sides", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[centre[0], 0.0, h / 2],
                    size=[b.depth / 2, b.width / 2, h / 2], contype=0, conaffinity=BOX_FOOT_CONAFFINITY,
                    rgba=[0, 0, 0, 0])
    if config.payload is not None:
        pl = config.payload
        body = trunk.add_body(name="payload", pos=list(pl.offset))
        a, b_, c = pl.size
        body.mass = pl.mass
        body.ipos = [0, 0, 0]
        body.inertia = [pl.mass * (b_**2 + c**2) / 12, pl.mass * (a**2 + c**2) / 12, pl.mass * (a**2 + b_**2) / 12]
        body.explicitinertial = True
        body.add_geom(name="payload", type=mujoco.mjtGeom.mjGEOM_BOX, size=[a / 2, b_ / 2, c / 2], contype=0,
                      conaffinity=0, rgba=[0.9, 0.2, 0.2, 1])
    _add_actuators(spec, config.ground)
    return spec.compile()


def _add_actuators(spec: mujoco.MjSpec, g: Ground) -> None:
    """A torque motor per joint, then the three affine ground actuators (n, x, y) per foot."""
    for n in robot.JOINT_NAMES:
        act = spec.add_actuator(name=f"motor_{n}", target=n, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.gainprm[0] = 1.0
        act.biastype = mujoco.mjtBias.mjBIAS_NONE
    for leg in robot.LEGS:
        for axis, gear, K, D in (("n", [0, 0, 1, 0, 0, 0], g.stiffness, g.damping),
                                 ("x", [1, 0, 0, 0, 0, 0], g.tangential_stiffness, g.tangential_damping),
                                 ("y", [0, 1, 0, 0, 0, 0], g.tangential_stiffness, g.tangential_damping)):
            act = spec.add_actuator(name=f"ground_{axis}_{leg}", target=f"{leg}_foot",
                                    trntype=mujoco.mjtTrn.mjTRN_SITE, refsite="ground_ref")
            act.gear = gear
            act.gaintype = mujoco.mjtGain.mjGAIN_AFFINE
            act.gainprm[:3] = [0.0, -K, -D]
            act.biastype = mujoco.mjtBias.mjBIAS_NONE
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [0.0, 1.0]
            if axis == "n":
                act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
                act.forcerange = [0.0, 1e6]


def plant_for(target, ground=None, payload_kg: float = 0.0, mode: str = "3d", params=None) -> PlantConfig:
    """The plant configuration of a target (x, z, pitch; e.g. :class:`jumpilc_core.ilc.Target`): ground, payload,
    and a box under the landing for z > 0."""
    ground = ground or Ground.hard()
    box = to.box_for(to.JumpTask(target.x, target.z, target.pitch), to.TOConfig(), params) if target.z > 0 else None
    return PlantConfig(mode=mode, ground=ground, boxes=() if box is None else (box,),
                       payload=Payload(payload_kg) if payload_kg > 0 else None,
                       robot=params or robot.RobotParams.default())
