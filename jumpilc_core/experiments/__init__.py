"""TODO: docstring of jumpilc_core.experiments."""
from .cache import (PRESENTATION, REFERENCES, ROOT, SIMPLE, SKILLS, cached_skill, code_key, run_root, simple_skill)
from .references import (LAB_PAIRS, LAB_REFERENCES, lab_comparison, reference_summary)
from .results import (jump_limits, save_results, skill_info, target_point, trial_logs)
from .runner import (dask_client, log, run_tasks, show_progress)
from .surrogate_runs import (first_trial, gap_sources, sim_to_surrogate, surrogate_run, table2_exp)
from .table1 import (table1, table1_plant)
from .table2 import (mpc_vs_ilc, table2, task_run)
from .tasks import (CONDITIONS, EXP_TASKS, GAPS, LITERAL, METHODS, PAPER_SIM_TO_HW, REFERENCE_NAMES, REPORT_TRIALS, TABLE1_METHODS, TABLE2_TASKS, Task)
