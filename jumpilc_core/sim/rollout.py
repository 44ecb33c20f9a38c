"""One simulated trial: the 1 kHz controller on the plant, compiled into one loop that calls MuJoCo's C step
functions, into a :class:`jumpilc_core.io.trial_log.TrialLog` (:func:`run_trial`).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import mujoco
import numba
import numpy as np

from .. import control
from ..io import files, trial_log
from .kernels import _ground_kernel, _motor_apply_kernel, _motor_pd_kernel, _sense_kernel
from .plant import Plant


def run_trial(plant: Plant, command: control.JumpCommand, duration: float = 1.5,
              controller_config: control.ControllerConfig | None = None, start: dict | None = None,
              meta: dict | None = None, compiled: bool = True, on_step=None) -> trial_log.TrialLog:
    """Simulate one jump trial of ``duration`` s with the 1 kHz controller; return its trial log.

    ``start`` overrides the initial state: dict(x=, pitch=, q=(4,)); by default the robot starts at
    rest at x = 0 in the command's first posture, feet on the ground, statically loaded.
    ``compiled`` runs the loop (sense, control, actuate, two physics steps) in one numba-compiled
    function that calls MuJoCo's C step functions directly; ``compiled=False`` runs the same
    kernels step by step through :meth:`Plant.sense` and :meth:`Plant.step` (identical results).
    ``on_step(k, t, sensor_row, controller)``, if given, is called at every control step between
    sensing and the controller (step-by-step loop): an online planner such as the SRB-MPC baseline
    writes its forces into ``controller.u`` there.
    """
    cfg = controller_config or control.ControllerConfig()
    nominal = plant.params.nominal()  # the robot's controller knows its nominal model only; the plant carries the rest
    ctrl = control.JumpController(command, cfg, nominal)
    start = dict(start or {})
    q0 = np.asarray(start.get("q", command.q_ref[0]), float)
    pitch0 = float(start.get("pitch", 0.0))
    z0 = plant.settle_height(pitch0, q0)
    plant.reset(float(start.get("x", 0.0)), z0, pitch0, q0)
    n = int(round(duration / plant.config.control_dt))
    sensors = np.empty((n, control.SENSOR_SIZE))
    commands = np.empty((n, control.COMMAND_SIZE))
    applied = np.empty((n, 12))
    crash = np.zeros(n, np.bool_)
    dt = plant.config.control_dt
    t = np.arange(n) * dt
    if compiled and on_step is None:
        qpos, qvel, xmat, act_len, act_vel, act_force, site_xpos, gainprm, ctrl_buf = plant._bufs
        _rollout_loop()(plant.model._address, plant.data._address, n, plant.n_sub, dt,
                        plant.config.latency_steps, qpos, qvel, xmat, act_len,
                        act_vel, act_force, site_xpos, gainprm, ctrl_buf, plant._iidx, plant._fprm, plant._mprm,
                        plant._boxes, plant._gstate, ctrl.state, ctrl.packed, ctrl.q_ref, ctrl.qd_ref, ctrl.u, ctrl.tau_j, sensors,
                        commands, applied, crash)
        plant.t = n * dt
    else:
        for k in range(n):
            crash[k] = plant.sense(sensors[k])
            if on_step is not None:
                on_step(k, t[k], sensors[k], ctrl)
            ctrl.compute(t[k], sensors[k], commands[k])
            plant.step(plant.motor_command(commands[max(k - plant.config.latency_steps, 0)]), applied[k])
    L, C = control.SENSOR_LAYOUT, control.COMMAND_LAYOUT
    col = lambda a, lay, key: a[:, lay[key][0]:lay[key][1]]  # noqa: E731
    info = {"source": "simulation", "plant": plant.config.mode, "plant_config": plant.config.to_dict(),
            "controller_config": cfg.to_dict(), "command": command.name, "command_digest": command.digest(),
            "duration_s": duration, "detected_touchdown_t": ctrl.touchdown_time,
            "code_version": files.code_version(), **(meta or {})}
    return trial_log.TrialLog.from_rows(
        t, col(sensors, L, "pos"), col(sensors, L, "quat"), col(sensors, L, "linvel"), col(sensors, L, "angvel"),
        col(sensors, L, "q"), col(sensors, L, "qd"), col(sensors, L, "foot_force"),
        tau_pd=col(commands, C, "tau_pd"), tau_ff=col(commands, C, "tau_ff"), tau_cmd=col(commands, C, "tau_cmd"),
        tau_applied=applied, u=col(commands, C, "u"), phase=commands[:, 40], crash=crash,
        n_eval=command.n_eval, params=nominal, meta=info)


_mj_step1 = numba.types.ExternalFunction("mj_step1", numba.types.void(numba.types.intp, numba.types.intp))
_mj_step2 = numba.types.ExternalFunction("mj_step2", numba.types.void(numba.types.intp, numba.types.intp))


@numba.njit(cache=True)
def _loop(m_ptr, d_ptr, n, n_sub, dt, latency, qpos, qvel, xmat, act_len, act_vel, act_force, site_xpos, gainprm,
          ctrl, iidx, fprm, mprm, boxes, gstate, cstate, cprm, q_ref, qd_ref, u, tau_j, sensors, commands, applied,
          crash):
    """The trial: per 1 ms control step sense, control, the motors (after the latency), then the physics sub-steps,
    MuJoCo's mj_step1 / mj_step2 called by symbol (the ground force between them)."""
    tau_cmd = np.empty(12)
    for k in range(n):
        crash[k] = _sense_kernel(qpos, qvel, xmat, act_force, site_xpos, iidx, fprm, boxes, sensors[k])
        control.control_kernel(k * dt, sensors[k], commands[k], cstate, cprm, q_ref, qd_ref, u, tau_j)
        _motor_pd_kernel(commands[max(k - latency, 0)], qpos, qvel, iidx, tau_cmd)
        _motor_apply_kernel(tau_cmd, qvel, ctrl, iidx, fprm, mprm, applied[k])
        for s in range(n_sub):
            if s:
                _mj_step1(m_ptr, d_ptr)
            _ground_kernel(act_len, act_vel, gainprm, ctrl, iidx, fprm, boxes, gstate)
            _mj_step2(m_ptr, d_ptr)
        _mj_step1(m_ptr, d_ptr)


LOOP_SOURCES = ("sim/kernels.py", "control/kernels.py", "control/layout.py", "sim/rollout.py")
"""The files (in the package) whose code :func:`_loop`'s compiled form holds: numba's disk cache notices a change
of the caller's own file only, so :func:`_rollout_loop` drops the cached loop when any of these changed."""


@lru_cache(maxsize=1)
def _rollout_loop():
    """The compiled trial loop (:func:`_loop`, in numba's disk cache), with MuJoCo's C library made visible to the JIT's
    symbol lookup first (the bindings load it privately). The cache is dropped when the code it was compiled from
    changed (:data:`LOOP_SOURCES`, stamped beside it)."""
    import hashlib

    import llvmlite.binding as llvm

    llvm.load_library_permanently(str(next(Path(mujoco.__file__).parent.glob("libmujoco.so*"))))
    root = Path(__file__).resolve().parents[1]
    stamp = hashlib.sha256(b"".join((root / f).read_bytes() for f in LOOP_SOURCES)).hexdigest()[:16]
    path = Path(_loop._cache._cache_path) / "rollout_loop.sources"
    if not path.exists() or path.read_text() != stamp:
        _loop._cache.flush()
        try:
            files.atomic_write_bytes(path, stamp.encode())
        except OSError:  # a read-only cache: numba then compiles in memory
            pass
    return _loop
