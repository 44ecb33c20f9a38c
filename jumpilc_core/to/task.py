"""What to jump and how to pose the problem: :class:`JumpTask`, :class:`TOConfig`, postures, box, phase schedule."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..model import legs, robot


@dataclass(frozen=True)
class JumpTask:
    """A jump target: trunk-CoM forward distance ``x`` (m), landing-surface height ``z`` (m), final pitch (rad).

    For ``z > 0`` (or ``box_height``) a box is placed so that all four feet land on its top: its front
    edge ``box_margin`` behind the rear feet's landing point.
    """

    x: float
    z: float = 0.0
    pitch: float = 0.0
    box_height: float | None = None
    box_margin: float = 0.06

    @property
    def surface(self) -> float:
        """Height of the landing surface, m."""
        return self.z if self.box_height is None else self.box_height

    @property
    def name(self) -> str:
        """File-friendly name, e.g. 'fwd60' or 'box50x20' (cm)."""
        if self.surface > 0:
            return f"box{round(self.x * 100)}x{round(self.surface * 100)}"
        return f"fwd{round(self.x * 100)}"


@dataclass(frozen=True)
class TOConfig:
    """Settings of the trajectory optimisation (SI units; postures are (front hip, knee, rear hip, knee))."""

    dt: float = 0.01
    n_dc: int = 40
    n_sc: int = 20
    n_fl: int = 40
    start_height: float | None = None  # trunk origin height of the initial crouch, m; None: the robot's crouch_height
    landing_height: float | None = None  # trunk origin height above the surface at touch-down (pre-landing posture),
    # m; None: the robot's landing_height (jumpilc_core.model.robot.RobotParams)
    mu: float = 0.6
    f_min: float = 10.0  # N per stance 2D leg
    clearance: float = 0.02  # m, feet, knees and trunk corners above terrain
    max_pitch: float = 0.45  # rad, |pitch| bound over the whole jump
    torque_margin: float = 1.0  # the reference may use this fraction of each motor's peak torque (1: all of it, the
    # paper's); an actuator margin the plant and the learner can spend (the learner's QP keeps the robot's full
    # limit); a reference records it in its meta "config". Not a tuned value (docs/decisions.md: the torque-margin
    # study); the code plans at 1
    weight_tau: float = 1e-3
    weight_dtau: float = 1e-2
    weight_df: float = 1e-4
    weight_qd: float = 1e-3
    max_iter: int = 1000
    tol: float = 1e-8

    def __post_init__(self):
        if not 0.0 < self.torque_margin <= 1.0:
            raise ValueError(f"TOConfig.torque_margin must be in (0, 1], got {self.torque_margin!r}")

    @classmethod
    def from_dict(cls, d: dict) -> "TOConfig":
        """The config a reference's meta records; one made before ``torque_margin`` existed was planned at 1."""
        return cls(**{"torque_margin": 1.0, **d})

    def for_robot(self, params: robot.RobotParams | None = None) -> "TOConfig":
        """This config with the robot's nominal crouch (``crouch_height``, ``landing_height``) where it has None."""
        p = params or robot.RobotParams.default()
        return dataclasses.replace(self, start_height=p.crouch_height if self.start_height is None else self.start_height,
                                   landing_height=p.landing_height if self.landing_height is None else self.landing_height)

    @property
    def n(self) -> int:
        """Number of intervals N = N_dc + N_sc + N_fl."""
        return self.n_dc + self.n_sc + self.n_fl

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dataclasses.asdict(self)


def initial_posture(cfg: TOConfig, params: robot.RobotParams | None = None) -> np.ndarray:
    """The crouch the jump starts from: feet under the hips, trunk origin at ``cfg.start_height``."""
    s = legs.standing_configuration(cfg.for_robot(params).start_height, params)
    return np.array([s["hip"], s["knee"]] * 2)


def landing_posture(cfg: TOConfig, params: robot.RobotParams | None = None) -> np.ndarray:
    """The pre-landing posture: feet under the hips with the trunk origin ``cfg.landing_height`` above them."""
    s = legs.standing_configuration(cfg.for_robot(params).landing_height, params)
    return np.array([s["hip"], s["knee"]] * 2)


def box_for(task: JumpTask, cfg: TOConfig, params: robot.RobotParams | None = None):
    """The box of a task (``sim.Box``) or None: front edge ``box_margin`` behind the rear feet's landing x."""
    from ..model import world

    if task.surface <= 0:
        return None
    g = legs.leg_geometry(params)
    rear_landing_x = task.x + g.hip_x["rear"]
    return world.Box(front_x=rear_landing_x - task.box_margin, height=task.surface)


def _schedule(cfg: TOConfig) -> tuple[np.ndarray, np.ndarray]:
    """Per interval k: front in stance, rear in stance."""
    k = np.arange(cfg.n)
    front = k < cfg.n_dc
    rear = k < cfg.n_dc + cfg.n_sc
    return front, rear
