"""The hardware surrogate's spec: how a simulated A1 differs from the learner's model (SI units, JSON files).

Design
------
* :class:`Surrogate` is one frozen record of plant-only differences (mass and CoM, leg length,
  joint losses, actuation latency, motor strength and torque-speed, gear losses, battery sag,
  ground) and of the simulated motion capture that observes it (rate, noise, occlusions, seed).
  :meth:`Surrogate.plant_config` turns it into a :class:`jumpilc_core.sim.PlantConfig`; the robot's
  controller and the learner never see it (they run on the nominal model and read files only).
* Levels (:data:`LEVEL_NAMES`): ``mild`` (the surrogate of issue #6, today's default), ``paper`` (the hardware regime
  of issue 41: calibrated on the paper's first hardware trial, the forward 40 cm jump learned in simulation landing at
  19 cm with a landing angle under 10 deg, by :mod:`jumpilc_core.experiments.calibration`, ``make calibrate``; read
  from :data:`HARDWARE_SPEC`, its sources, ranges and reasons in the file), ``tuning`` (the tuning set's gap plant,
  :mod:`jumpilc_core.experiments.tuning`: every :data:`PLANT_SOURCES` kind at values unlike ``paper``'s and
  ``mild``'s; used to choose tuned values and in no table) and ``ideal`` (the nominal robot, clean MoCap: for checks
  of the file path itself). There is no factor on the result. The ``paper`` level before issue 41 (eleven sources
  set on the 19 cm alone, whose first jump tipped over) is in ``docs/decisions.md``.
* Files: :func:`save` writes every field (plus ``level`` and comment keys starting with ``_``);
  :func:`load` refuses unknown or missing fields and bad values, naming the file and the field.
  ``jumpilc surrogate spec --level LEVEL --out SPEC.json`` writes a built-in one.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from . import plant
from ..io import files
from ..model import robot, world

CONTROL_DT = plant.PlantConfig().control_dt


def _nominal_voltage() -> float:
    return robot.RobotParams.default().battery_voltage


@dataclass(frozen=True)
class Surrogate:
    """A simulated A1 deliberately unlike the learner's model, and the MoCap that observes it (SI units).

    Defaults are the ``mild`` level. Every field is plant-only (or MoCap-only): the controller runs
    on the nominal model (:func:`jumpilc_core.sim.run_trial`), the learner reads the CSV files only.
    """

    trunk_mass_scale: float = 1.08  # trunk mass (and inertia) / the URDF's
    trunk_com_shift_m: tuple[float, float, float] = (0.01, 0.0, 0.0)  # trunk CoM shift, trunk frame
    calf_length_delta_m: float = -0.005  # calf length change (< 0: a deforming foot)
    joint_damping_nms: float = 0.05  # viscous loss per leg joint, N*m*s/rad
    joint_friction_nm: float = 0.1  # dry friction per leg joint, N*m
    latency_s: float = 0.003  # command to actuation, a whole number of 1 ms control periods
    motor_torque_scale: float = 1.0  # peak joint torque available / nominal (driver current limit)
    gear_efficiency: float = 1.0  # joint torque out / motor torque x gear ratio while driving
    battery_voltage_v: float = field(default_factory=_nominal_voltage)  # under load
    ground_k_npm: float = 1.2e4  # ground normal stiffness per foot, N/m
    ground_d_nspm: float = 2.0e3  # ground normal damping per foot, N*s/m
    ground_friction: float = 0.8  # Coulomb friction coefficient foot-ground (the floor's; sim.Ground)
    mocap_rate_hz: float = 240.0
    mocap_noise_pos_m: float = 0.0005
    mocap_noise_rot_deg: float = 0.2
    mocap_occlusion_rate: float = 0.005  # fraction of frames lost (isolated single frames)
    seed: int = 0  # MoCap noise seed (trial k uses seed + k)

    def __post_init__(self):
        for name, value in dataclasses.asdict(self).items():
            _check_value(name, value)

    @property
    def latency_steps(self) -> int:
        """The latency in control periods."""
        return int(round(self.latency_s / CONTROL_DT))

    @property
    def ground(self) -> world.Ground:
        """The surrogate's ground."""
        return world.Ground(stiffness=self.ground_k_npm, damping=self.ground_d_nspm, friction=self.ground_friction)

    def plant_config(self, target, params: robot.RobotParams | None = None) -> plant.PlantConfig:
        """The surrogate's plant for an :class:`jumpilc_core.ilc.Target` (a box under the landing for z > 0)
        on robot ``params`` (default: the A1, the robot the built-in levels were chosen for)."""
        from . import plant

        params = params or robot.RobotParams.default()
        return dataclasses.replace(plant.plant_for(target, ground=self.ground, params=params),
                                   **self.robot_changes(params))

    def robot_changes(self, params: robot.RobotParams | None = None) -> dict:
        """The plant-config fields this surrogate changes except the ground (e.g. for Table I's cases)."""
        params = params or robot.RobotParams.default()
        return {"robot": params.replace(mass_scale=(("trunk", self.trunk_mass_scale),),
                                        com_shift=(("trunk", tuple(self.trunk_com_shift_m)),),
                                        calf_length_delta=self.calf_length_delta_m),
                "joint_damping": self.joint_damping_nms, "joint_friction": self.joint_friction_nm,
                "latency_steps": self.latency_steps, "motor_torque_scale": self.motor_torque_scale,
                "gear_efficiency": self.gear_efficiency,
                "battery_voltage": None if self.battery_voltage_v == params.battery_voltage else self.battery_voltage_v}

    def to_dict(self) -> dict:
        """JSON-ready dict of every field."""
        d = dataclasses.asdict(self)
        d["trunk_com_shift_m"] = list(self.trunk_com_shift_m)
        return d

    @classmethod
    def from_dict(cls, d: dict, where: str = "surrogate spec") -> "Surrogate":
        """The spec a dict holds; unknown or missing fields and bad values are errors naming ``where``."""
        if not isinstance(d, dict):
            raise ValueError(f"{where}: a surrogate spec is a JSON object, got {type(d).__name__}")
        fields = {f.name for f in dataclasses.fields(cls)}
        given = {k: v for k, v in d.items() if not k.startswith("_") and k != "level"}
        unknown = sorted(set(given) - fields)
        if unknown:
            raise ValueError(f"{where}: unknown field(s) {', '.join(unknown)} (known: {', '.join(sorted(fields))})")
        missing = sorted(fields - set(given))
        if missing:
            raise ValueError(f"{where}: missing field(s) {', '.join(missing)} (start from "
                             f"`jumpilc surrogate spec --level mild --out SPEC.json`)")
        shift = given["trunk_com_shift_m"]
        try:  # every value is checked by __post_init__
            return cls(**given | {"trunk_com_shift_m": tuple(shift) if isinstance(shift, list) else shift})
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None


# value checks: (low, high, low inclusive, high inclusive) per float field
_RANGES = {
    "trunk_mass_scale": (0.5, 2.0, False, True), "calf_length_delta_m": (-0.05, 0.05, True, True),
    "joint_damping_nms": (0.0, 10.0, True, True), "joint_friction_nm": (0.0, 10.0, True, True),
    "latency_s": (0.0, 0.05, True, True), "motor_torque_scale": (0.0, 1.5, False, True),
    "gear_efficiency": (0.0, 1.0, False, True), "battery_voltage_v": (1.0, 100.0, True, True),
    "ground_k_npm": (10.0, 1e7, True, True), "ground_d_nspm": (0.0, 1e6, True, True),
    "ground_friction": (0.0, 5.0, False, True), "mocap_rate_hz": (30.0, 10000.0, True, True),
    "mocap_noise_pos_m": (0.0, 0.05, True, True), "mocap_noise_rot_deg": (0.0, 10.0, True, True),
    "mocap_occlusion_rate": (0.0, 0.5, True, False),
}


def _number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def _check_value(name: str, value) -> None:
    """Raise ValueError (naming the field and the value) unless ``value`` is a valid ``name``."""
    if name == "seed":
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ValueError(f"seed must be an integer >= 0, got {value!r}")
        return
    if name == "trunk_com_shift_m":
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise ValueError(f"trunk_com_shift_m must be [x, y, z] in m, got {value!r}")
        if any(abs(_number(name, v)) > 0.1 for v in value):
            raise ValueError(f"trunk_com_shift_m must be within 0.1 m per axis, got {list(value)!r}")
        return
    lo, hi, lo_in, hi_in = _RANGES[name]
    v = _number(name, value)
    if v < lo or v > hi or (v == lo and not lo_in) or (v == hi and not hi_in):
        raise ValueError(f"{name} must be in {'[' if lo_in else '('}{lo:g}, {hi:g}{']' if hi_in else ')'}, "
                         f"got {value!r}")
    if name == "latency_s" and abs(v / CONTROL_DT - round(v / CONTROL_DT)) > 1e-6:
        raise ValueError(f"latency_s must be a whole number of {CONTROL_DT * 1e3:g} ms control periods, got {value!r}")


# --------------------------------------------------------------------------------------------
# Levels
# --------------------------------------------------------------------------------------------
HARDWARE_SPEC = Path(__file__).resolve().parents[2] / "data" / "surrogate" / "hardware.json"
"""The ``paper`` level: the hardware regime calibrated on the paper's first hardware trial (issue 41, item 1; written
by ``make calibrate``, :mod:`jumpilc_core.experiments.calibration`, with its sources, ranges and reasons)."""


def hardware_calibration(path: str | Path = HARDWARE_SPEC) -> dict:
    """The calibrated hardware regime's file: ``spec`` (every field), ``sources`` (the calibrated fields and values),
    ``ranges`` (field -> [low, high], the values that still meet the observations), ``reasons``, ``calibration``."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: the hardware regime is not calibrated here (make calibrate)")
    return json.loads(path.read_text())


PLANT_SOURCES = tuple(f.name for f in dataclasses.fields(Surrogate) if not f.name.startswith("mocap_") and f.name != "seed")
"""The surrogate's plant fields, in the class's order (the rest is the MoCap and its seed)."""

TUNING_GAP: dict[str, object] = {
    "trunk_mass_scale": 1.05, "trunk_com_shift_m": (-0.01, 0.0, 0.0), "calf_length_delta_m": -0.003,
    "joint_damping_nms": 0.08, "joint_friction_nm": 0.4, "latency_s": 0.002, "motor_torque_scale": 0.9,
    "gear_efficiency": 0.8, "battery_voltage_v": 20.0, "ground_k_npm": 1.5e4, "ground_d_nspm": 2.5e3,
}
"""The ``tuning`` level (issue 15, ninth session): the ``paper`` level's sources at other values, each between the
model's and ``paper``'s or beside them (the CoM shifted back, where ``mild`` shifts it forward). Chosen as a plant
only, before any tuning on it: the forward 40 cm jump learned in simulation first lands at about 25 cm on it
(simulation state; ``paper``: a bad landing at 38 deg, ``mild``: 41 cm) and the code's learner then reached
40 cm at trial 7. It is not a table's plant: the tables' surrogates stay ``mild`` and ``paper``."""

LEVELS: dict[str, Surrogate] = {
    "mild": Surrogate(),
    "tuning": Surrogate(**TUNING_GAP),
    "ideal": Surrogate(trunk_mass_scale=1.0, trunk_com_shift_m=(0.0, 0.0, 0.0), calf_length_delta_m=0.0,
                       joint_damping_nms=0.0, joint_friction_nm=0.0, latency_s=0.0,
                       ground_k_npm=world.Ground.hard().stiffness, ground_d_nspm=world.Ground.hard().damping,
                       ground_friction=world.Ground.hard().friction, mocap_noise_pos_m=0.0, mocap_noise_rot_deg=0.0,
                       mocap_occlusion_rate=0.0),
}
"""The built-in specs: ``mild`` (issue #6's surrogate), ``paper`` (a hardware-sized gap), ``tuning`` (the tuning
set's gap plant), ``ideal`` (the model)."""


LEVEL_NAMES = ("mild", "paper", "tuning", "ideal")
"""Every built-in level: :data:`LEVELS` and ``paper``, read from :data:`HARDWARE_SPEC`."""


def level(name: str) -> Surrogate:
    """A built-in spec by name (``paper``: the calibrated hardware regime's centre, :func:`hardware_calibration`)."""
    if name == "paper":
        return Surrogate.from_dict(hardware_calibration()["spec"], where=str(HARDWARE_SPEC))
    if name not in LEVELS:
        raise ValueError(f"unknown surrogate level {name!r}: use one of {', '.join(LEVEL_NAMES)}")
    return LEVELS[name]


def save(spec: Surrogate, path: str | Path, level_name: str | None = None, overwrite: bool = False) -> Path:
    """Write ``spec`` as JSON (every field, SI units; refuses an existing file unless ``overwrite``)."""
    d = {"_comment": "jumpilc hardware-surrogate spec (simulation): plant-only differences from the A1 model "
                     "and the simulated MoCap, SI units; see jumpilc_core.sim.surrogate",
         **({"level": level_name} if level_name else {}), **spec.to_dict()}
    if level_name == "paper":
        d["_sources"] = hardware_calibration()["reasons"]
    files.atomic_write_json(Path(path), d, overwrite=overwrite)
    return Path(path)


def load(path: str | Path) -> Surrogate:
    """The spec a JSON file holds (errors name the file and the field)."""
    path = Path(path)
    try:
        d = json.loads(path.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such surrogate spec file") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    return Surrogate.from_dict(d, where=str(path))


def resolve(name_or_path: str | Path) -> Surrogate:
    """A built-in level by name (mild, paper, ideal) or a spec file."""
    return level(str(name_or_path)) if str(name_or_path) in LEVEL_NAMES else load(name_or_path)
