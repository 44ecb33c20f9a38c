"""Every figure, strobe and video: one style (:mod:`.style`), each figure a function of result rows or run folders.

* :mod:`.style` -- colours and marks per method and source, figure helpers; :mod:`.trials` -- one trial, MoCap takes;
  :mod:`.learning` -- learning curves and error bars; :mod:`.forces` -- forces and motors over trials;
  :mod:`.diagnostics` -- saturation and response; :mod:`.diagrams` -- the paper's Fig. 2 and 3; :mod:`.grid` -- the map and the tuning heat map;
  :mod:`.references` -- the TO references; :mod:`.story` -- the paper's Fig. 1, 8-11 stand-ins;
  :mod:`.render` -- MuJoCo strobes; :mod:`.video` -- MP4s of a run.

Nothing below :mod:`jumpilc_core.experiments` imports this package.
"""

from .diagnostics import plot_response, plot_saturation
from .diagrams import plot_framework, plot_simple_to_complex
from .forces import plot_grf, plot_rear_motor_over_trials, plot_torque_speed
from .grid import plot_generalisation_map, plot_tuning
from .learning import (plot_body_over_trials, plot_error_bars, plot_learning_errors, plot_table2_learning,
                       plot_table2_trials, plot_hardware_regime)
from .references import plot_reference, plot_reference_pairs, plot_robot_references
from .render import render_strobe, run_log, run_plant, run_strobe, run_summary, target_x
from .story import (plot_rear_forces, plot_snapshots, plot_story, run_rear_forces, run_snapshots, run_story,
                    story_trials)
from .style import JOINT_LABELS, STYLE, FigureStyle, figure, lighter, limit_lines, plot_image, save_figure, task_label
from .trials import plot_takes, plot_trial
from .video import write_run_video

__all__ = ["plot_response", "plot_saturation", "plot_framework", "plot_simple_to_complex", "plot_grf", "plot_rear_motor_over_trials", "plot_torque_speed",
           "plot_generalisation_map", "plot_tuning", "plot_body_over_trials", "plot_error_bars",
           "plot_learning_errors", "plot_table2_learning", "plot_table2_trials", "plot_hardware_regime", "plot_reference", "plot_reference_pairs",
           "plot_robot_references", "render_strobe", "run_log", "run_plant", "run_strobe", "run_summary", "target_x",
           "plot_rear_forces", "plot_snapshots", "plot_story", "run_rear_forces", "run_snapshots", "run_story",
           "story_trials", "JOINT_LABELS", "STYLE", "FigureStyle", "figure", "lighter", "limit_lines", "plot_image",
           "save_figure", "task_label", "plot_takes", "plot_trial", "write_run_video"]
