"""The numerical kernels are pinned (jumpilc_core.determinism): a run gives the same bits whatever CPU-dependent
kernel the machine would otherwise pick, and a process that is not pinned is told why."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from jumpilc_core import determinism

ROOT = Path(__file__).resolve().parents[1]
PRODUCT = """
import hashlib
import jumpilc_core  # first, as every entry point does
import numpy as np
rng = np.random.default_rng(0)
a, b = rng.standard_normal((64, 1001)), rng.standard_normal((1001, 64))
print(hashlib.sha256((a @ b).tobytes()).hexdigest()[:16])
"""
"""A matrix product through OpenBLAS: its bits tell the kernels."""
RUN = """
from jumpilc_core import experiments, ilc, sim
from jumpilc_core.model import srb
start, target = ilc.Start.from_reference(experiments.REFERENCES / "fwd50.npz"), ilc.Target(0.5)
sched = ilc.Schedule.of(start.command)
cmd = start.command.with_u(start.command.u[: sched.n_c])
log = sim.run_trial(sim.Plant(sim.plant_for(target)), cmd, 1.5)
u, _ = ilc.ilc_update(log, cmd.u, start.target_state(target), sched, 1, ilc.ILCConfig(),
                      srb.SRBParams.from_robot(cmd.q_ref[0]))
h = hashlib.sha256()
for x in (log.x, log.zd, log.pitch, log.q, u):
    h.update(np.ascontiguousarray(x, float).tobytes())
print(h.hexdigest())
"""
"""A trial and the update after it: the simulator, the controller, the SRB model and PIQP."""


def _digest(probe: str, **env) -> list[str]:
    clean = {k: v for k, v in os.environ.items() if k not in determinism.MODES["x86-64-v2"] and k != "JUMPILC_FP"}
    out = subprocess.run([sys.executable, "-c", probe], env={**clean, **env}, cwd=ROOT, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout.split()


@pytest.mark.skipif(not {"avx2", "fma"} <= determinism._cpu_flags(), reason="the x86-64-v3 reference needs AVX2 and FMA")
def test_a_machine_that_would_pick_other_kernels_gets_the_same_bits():
    """OpenBLAS's Sandybridge kernels and PIQP's baseline build are what a CPU without AVX2 would load: with the pins
    a trial, an update and a matrix product are bitwise the default's; without them (JUMPILC_FP=off) the product
    is not (the probe sees the kernels, so the test can fail)."""
    pinned = _digest(PRODUCT + RUN)
    assert _digest(PRODUCT + RUN, OPENBLAS_CORETYPE="Sandybridge") == pinned
    assert _digest(PRODUCT, JUMPILC_FP="off", OPENBLAS_CORETYPE="Sandybridge") != pinned[:1]  # unpinned: other bits


def test_an_unpinned_process_is_told_why():
    st = {"openblas": {"libopenblas.so": "SkylakeX"}, "piqp": "piqp.piqp_python_avx512", "libm": "0" * 16,
          "numpy_x86_v3": True, "numpy_x86_v4": True}
    bad = determinism.problems(st)
    assert len(bad) == 4 and "SkylakeX" in bad[0] and "avx512" in bad[1] and "libm" in bad[2] and "numpy" in bad[3]
    assert determinism.problems({**st, "openblas": {"x": "Haswell"}, "piqp": "piqp.piqp_python_avx2",
                                 "libm": determinism.LIBM_FINGERPRINT["x86-64-v3"], "numpy_x86_v4": False}) == []
