"""The paper's tables and the paper-vs-ours comparison, rebuilt from the experiments' result files.

Design: every experiment notebook saves its rows as ``<results>/<notebook>.json``
(:func:`jumpilc_core.experiments.save_results`). This module only reads those files, the paper's
numbers (``data/paper/paper.json``, :mod:`jumpilc_core.experiments.paper`; checked against the paper's text in
``data/paper/TARGETS.md``) and the executed notebooks (for the manifest), and writes:

* ``table1.{csv,md,tex}`` and ``table2.{csv,md,tex}``: laid out like the paper's tables, the
  paper's row and ours (simulation; Table II's [Exp] rows also on the hardware surrogate, which is
  simulation too) side by side;
* ``paper_vs_ours.md``: every number of the paper next to ours, with how far apart they are;
* ``manifest.json`` and ``timings.md`` (:mod:`jumpilc_core.report.manifest`): for every output file, the
  notebook that made it, its parameters, the code version and the time;
* ``reproduce.md`` (:mod:`jumpilc_core.report.reproduce`): claim -> command -> output -> minutes (from ``timings.md``).

One module per output (the package is what ``jumpilc report`` runs):

* :mod:`.inputs` -- the paper's numbers and the result files;
* :mod:`.format` -- csv, markdown and LaTeX writers, shared cell formats;
* :mod:`.table1`, :mod:`.table2` -- the paper's two tables (and Table II's per-run detail);
* :mod:`.side_tables` -- the surrogate's sources, the lab's references next to ours, and the goals missed
  (``goal_misses.md``, diagnosed by :mod:`jumpilc_core.analysis.response` in notebooks 05 and 06);
* :mod:`.qp` -- the QP updates that were not a plain solve, and the solve times;
* :mod:`.paper_vs_ours` -- ``paper_vs_ours.md`` and our fixed settings;
* this module -- :func:`write_all` and :func:`write_tuning`, which write the files.

Nothing here computes a result: a number missing from the results is printed as "not run".
Units: cm and degrees (reports), as in the paper.
"""

from __future__ import annotations

from pathlib import Path

from ..ilc.config import ILCConfig
from ..io import files

from . import manifest, reproduce
from .format import NOT_RUN, _fmt, _md, _write_table
from .inputs import PAPER, ROOT, TRIALS, load_results, paper_numbers
from .paper_vs_ours import our_settings, paper_vs_ours
from .qp import _qp_runs, qp_note, qp_time_line
from .side_tables import gap_sources_md, goal_misses_md, lab_references_md
from .table1 import GAP_SOURCE, LAB_SOURCE, LITERAL, TO_SOURCE, _table1_ours, table1_rows
from .table2 import ON_BOX_CLEARANCE, SURROGATES, _detail, skills_note, table2_detail_rows, table2_rows

TRANSFER_TEXT = {"correction": "the simple jump's learned correction on the task's own TO reference (jumpilc_core.ilc.transfer)",
                 "skill": "the simple jump's own command, as the paper does"}
"""Table II's caption: what a run from the simple jump starts from, per ``ILCConfig.transfer`` (the runs use the default)."""

__all__ = ["GAP_SOURCE", "LAB_SOURCE", "TO_SOURCE", "LITERAL", "NOT_RUN", "ON_BOX_CLEARANCE", "PAPER", "ROOT", "SURROGATES", "TRIALS",
           "gap_sources_md", "lab_references_md", "load_results", "our_settings", "paper_numbers", "paper_vs_ours",
           "qp_note", "qp_time_line", "table1_rows", "table2_detail_rows", "table2_rows", "write_all", "write_tuning"]


def _write_extras(fig_dir: Path, res: dict, paper: dict, h1: list, rows1: list) -> list[Path]:
    """The README's generated files: Table I's hard-ground rows, the findings, the tuning study."""
    from . import findings

    hard = [r for r in rows1 if r[0] == "hard ground"]
    from . import claims

    out = [files.atomic_write_bytes(fig_dir / "table1_hard_ground.md", _md(h1, hard).encode()),
           files.atomic_write_bytes(fig_dir / "claims.md", claims.markdown(res, paper).encode()),
           files.atomic_write_bytes(fig_dir / "findings.md",
                                    findings.markdown(res, paper, fig_dir / "tuning.json").encode())]
    return out + _write_tuning(fig_dir, res)


def _write_tuning(fig_dir: Path, res: dict) -> list[Path]:
    """The tuning study's files (``tuning.md``, ``tuning_qu.md``, ``tuning.json``) from notebook 00's results."""
    from ..experiments import tuning as study
    from . import tuning

    t = (res.get("00_tuning") or {}).get("tuning")
    if not t or t.get("quick"):  # a smoke run never replaces the study's files
        return []
    return [files.atomic_write_bytes(fig_dir / "tuning.md", tuning.markdown(t).encode()),
            files.atomic_write_bytes(fig_dir / "tuning_qu.md", tuning.qu_markdown(t).encode()),
            files.atomic_write_json(fig_dir / "tuning.json", study.summary(t))]


def write_tuning(results: str | Path, fig_dir: str | Path) -> list[Path]:
    """Only the tuning study's files (``make tuning``): the tables, whose notebooks may not have run, stay as they are."""
    fig_dir = Path(fig_dir)
    fig_dir.mkdir(parents=True, exist_ok=True)
    paths = _write_tuning(fig_dir, load_results(results))
    if not paths:
        raise FileNotFoundError(f"{Path(results) / '00_tuning.json'}: no full tuning study in the results (run make tuning)")
    return paths


def write_all(results: str | Path, fig_dir: str | Path, notebooks: str | Path | None = None,
              paper_path: str | Path = PAPER, started: float | None = None,
              setup_stamp: str | Path | None = None) -> list[Path]:
    """Write Table I and II (csv/md/tex), ``paper_vs_ours.md`` and (with ``notebooks``) ``timings.md`` and
    ``manifest.json`` (``started``, ``setup_stamp``: :func:`jumpilc_core.report.manifest.timings_md`)."""
    fig_dir = Path(fig_dir)
    fig_dir.mkdir(parents=True, exist_ok=True)
    res, paper = load_results(results), paper_numbers(paper_path)
    note = ("Table I, forward 60 cm: |e_x| (cm), |e_z| (cm), |e_θ| (deg) at trials 1-20. "
            "'ours' rows are MuJoCo simulation (`make figures`, notebooks 02 and 03). "
            f"'{LAB_SOURCE}': the paper's simulation regime (jumpilc_core.experiments.regimes): the paper's lab's own "
            "forward 60 cm reference on the URDF's A1; its trial columns are copy 0 (the sources' centres), its "
            "population columns count over the seeded plant copies (trunk mass, ground stiffness and damping, payload "
            "position drawn within declared ranges; trials to target over the copies that reached it). "
            f"'{TO_SOURCE}': our TO's reference on the nominal plant (one plant; planned on the simulator's own model). "
            f"'{GAP_SOURCE}': the same with the `paper` surrogate's robot-side gap "
            "(jumpilc_core.sim.surrogate: mass, foot, joint losses, latency, motors, battery; simulation state, no MoCap). "
            "The paper's method as written: its QP at 1 ms, stages 5 / 5, Q^u, Q^e and its low-level controller "
            "(no swing lead; jumpilc_core.ilc.config.PAPER_READING).")
    h, rows = table1_rows(res, paper)
    per_case = max(1, sum(r[0] == rows[0][0] for r in rows)) if rows else 8
    out = _write_table(fig_dir, "table1", h, rows,
                       r"Errors $\{e_x, e_z, e_\theta\}$ (cm, cm, deg) for forward 60 cm: paper vs ours (MuJoCo simulation).",
                       "tab:table1", note, colspec="lll" + "c" * len(TRIALS) + "cccl" + "cccc", group_rule_every=per_case)
    note2 = ("Table II, trials to reach the target (|e_x| ≤ 1 cm, |e_z| ≤ 2 cm, |e_θ| ≤ 2°). 'ours (sim)': MuJoCo "
             "simulation (notebook 05), the paper's simulation regime: our learner from the lab's file where the lab has "
             "the task (forward 60 cm, the payload), else from our TO planned on the model the lab's files imply "
             "(jumpilc_core.experiments.lab_model, figures/calibration.md), and from the lab's forward 40 / 60 cm "
             "learned in simulation, on the URDF's A1 "
             "(the cell: copy 0's count; in brackets the population over seeded plant copies, jumpilc_core.experiments."
             "regimes: trunk mass, ground stiffness and damping, payload position; median and IQR over the copies that "
             "reached the target). Per start the paper's protocol comes first: from scratch the paper's stages (5 / 5 "
             "trials), from the simple jump the skill's own command and joint reference, trial 1 the skill's command (no "
             "new TO). The next column adds what its header says: our stages "
             f"({ILCConfig().stage1_trials} / {ILCConfig().stage2_trials}, chosen on the tuning set); "
             f"from the simple jump the skill prior (trial 1 already an update from the skill's own trial), and "
             f"{TRANSFER_TEXT[ILCConfig().transfer]} (ILCConfig.transfer = {ILCConfig().transfer!r}) where the "
             "skill's grid allows it (its header says). 'ours (mild / paper surrogate)': the "
             "hardware surrogate at the two gap levels of jumpilc_core.sim.surrogate, through MoCap files, also "
             "simulation (notebook 06), our stages and our transfer. 'ours (hardware regime, ...)': the paper's protocol "
             "over the hardware regime's seeded copies (the calibrated `paper` level's source drawn within its range; "
             "notebook 06, section 2c; surrogate, simulation). [Exp] rows start from the learned forward 40 cm "
             "jump, [Sim] rows from 60 cm. " + skills_note(res)).strip()
    h2, rows2 = table2_rows(res, paper)
    n_scratch = sum(h.startswith("from scratch") for h in h2)
    out += _write_table(fig_dir, "table2", h2, rows2,
                        "Trials to reach the target from scratch and from the learned simple jump: paper vs ours "
                        "(simulation and hardware surrogate, both simulated).", "tab:table2", note2,
                        colspec="ll" + "c" * (len(h2) - 3) + "l",
                        top_header=(r" & & \multicolumn{%d}{c}{from scratch} & \multicolumn{%d}{c}{from the simple jump} & "
                                    % (n_scratch, len(h2) - 3 - n_scratch)))
    hd, rowsd = table2_detail_rows(res, paper)
    out.append(files.atomic_write_bytes(fig_dir / "table2_detail.md", (
        "Table II runs in detail (simulation; the surrogates are simulation too): the trial that reached the full "
        "target, the first within the position tolerances only (|e_x| ≤ 1 cm, |e_z| ≤ 2 cm, pitch ignored), the "
        f"first that ended on the box (CoM at least {ON_BOX_CLEARANCE * 100:.0f} cm above the box top, no crash; "
        "paper, simulation, box (60, 30) cm from the 60 cm jump: on the box after "
        f"{paper['box_60_30_from_60cm_jump']['on_the_box_attempt']} attempts), bad landings and "
        "crash trials. A run stops at the trial that reached.\n\n" + _md(hd, rowsd)).encode()))
    gap_md = gap_sources_md(res)
    if gap_md:
        out.append(files.atomic_write_bytes(fig_dir / "surrogate_sources.md", gap_md.encode()))
    from ..sim import surrogate as surrogates
    from . import calibration

    if surrogates.HARDWARE_SPEC.exists():
        text = calibration.markdown(surrogates.hardware_calibration(),
                                    res.get("06_hardware_logs", {}).get("hardware_regime"), paper["sim_to_hardware"])
        from ..experiments import lab_model

        if lab_model.MODEL_FILE.exists():
            text += "\n" + calibration.lab_model_markdown(lab_model.read(),
                                                          res.get("01_references", {}).get("lab_model_checks"))
        out.append(files.atomic_write_bytes(fig_dir / "calibration.md", text.encode()))
    misses_md = goal_misses_md(res)
    if misses_md:
        out.append(files.atomic_write_bytes(fig_dir / "goal_misses.md", misses_md.encode()))
    lab_md = lab_references_md(res)
    if lab_md:
        out.append(files.atomic_write_bytes(fig_dir / "lab_references.md", lab_md.encode()))
    out.append(files.atomic_write_bytes(fig_dir / "paper_vs_ours.md",
                                        paper_vs_ours(res, paper, our_settings(res)).encode()))
    out += _write_extras(fig_dir, res, paper, h, rows)
    if notebooks is not None:
        out.append(files.atomic_write_bytes(fig_dir / "timings.md", manifest.timings_md(notebooks, started, setup_stamp).encode()))
        out.append(files.atomic_write_bytes(fig_dir / "reproduce.md", reproduce.markdown(fig_dir / "timings.md").encode()))
        out.append(files.atomic_write_json(fig_dir / "manifest.json", manifest.manifest(fig_dir, notebooks), overwrite=True))
    return out
