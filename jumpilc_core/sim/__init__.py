"""The simulated robot: the MuJoCo plant, one trial with the controller in the loop, the hardware surrogate's gaps,
and simulated learning runs.

* :mod:`.plant` -- :class:`PlantConfig`, :class:`Plant` (compliant ground, motors, latency; only the plant carries
  mis-modelling), :func:`plant_for` (a target's plant); :mod:`.kernels` -- its compiled kernels.
* :mod:`.rollout` -- :func:`run_trial`: one trial into a trial log (the controller runs on the nominal model).
* :mod:`.surrogate` -- the hardware surrogate's spec: how a simulated A1 differs from the learner's model.
* :mod:`.learning` -- :func:`learn`: the learner's loop fed by the plant. Imports no plotting.
"""

from .learning import SimulatedTrials, learn
from .plant import Plant, PlantConfig, build_model, plant_for
from .rollout import run_trial

__all__ = ["SimulatedTrials", "learn", "Plant", "PlantConfig", "build_model", "plant_for", "run_trial"]
