"""Strobe snapshots (issue 18): a light sky, the robot in the asked colour, the target marked (MuJoCo offscreen)."""

import numpy as np
import pytest

from jumpilc_core import control, offscreen, sim, viz
from jumpilc_core.model import world

pytestmark = pytest.mark.skipif(not offscreen.available(), reason=offscreen.MESSAGE)


def test_strobe_has_a_light_sky_the_robot_in_its_colour_and_a_green_target_post():
    plant = sim.Plant(sim.PlantConfig(boxes=(world.Box(front_x=0.45, height=0.1),)))
    log = sim.run_trial(plant, control.handset_jump(0.36), 1.0)
    img = viz.render_strobe(plant, log, np.linspace(0.3, 0.9, 4), 320, 160, color="#c44e52",
                               target_x=float(log.x[0] + 0.36)).astype(int)
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    assert img[:10].mean() > 200  # the sky above the floor is light, not MuJoCo's black
    assert np.sum((r > 150) & (g < 120) & (b < 120)) > 200  # the robot in red
    assert np.sum((g > 120) & (r < 100) & (b < 130)) > 5  # the green target post
    assert np.sum((r > 180) & (g > 80) & (g < 160) & (b < 60)) > 5  # the orange post on the box's front edge
