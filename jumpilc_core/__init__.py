"""jumpilc: iterative learning control for precise quadruped target jumping (the reference implementation).

Layers, each a folder, data flowing down the list (a layer imports only the ones above it; ``tests/test_layers.py``):
model, control, io, to, ilc, sim, baselines, hardware, experiments, analysis, viz, report, cli. :mod:`.determinism`
is imported first: it pins the numerical libraries' CPU-dependent kernels before any of them loads; :mod:`.offscreen`
next: it settles whether MuJoCo may load a GL backend (rendering is optional; physics needs none).
"""

from . import determinism  # noqa: F401  (first: before numpy, scipy, MuJoCo, numba or PIQP load)
from . import offscreen  # noqa: F401  (before MuJoCo loads: MUJOCO_GL disabled when its library is missing)
