"""The paper's tables and the paper-vs-ours comparison, rebuilt from the experiments' result files.

Design: every experiment notebook saves its rows as ``<results>/<notebook>.json``
(:func:`jumpilc_core.experiments.save_results`). This module only reads those files, the paper's
numbers (``data/paper/TARGETS.md``, a verbatim copy of the project brief's table of the paper's
results, parsed here) and the executed notebooks (for the manifest), and writes:

* ``table1.{csv,md,tex}`` and ``table2.{csv,md,tex}``: laid out like the paper's tables, the
  paper's row and ours (simulation; Table II's [Exp] rows also on the hardware surrogate, which is
  simulation too) side by side;
* ``paper_vs_ours.md``: every number of TARGETS.md next to ours, with how far apart they are;
* ``manifest.json``: for every output file, the notebook that made it, its parameters, the code
  version and the time.

Nothing here computes a result: a number missing from the results is printed as "not run".
Units: cm and degrees (reports), as in the paper.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import re
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from . import files

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "data" / "paper" / "TARGETS.md"
NOTEBOOK_OF = {"table1": ("02_ground_uncertainty", "03_unknown_payload"), "table2": ("05_simple_to_hard", "06_hardware_logs"),
               "table1_hard_ground": ("02_ground_uncertainty",), "tuning": ("00_tuning",), "tuning_qu": ("00_tuning",),
               "generalisation_map": ("07_generalisation_map",), "table2_detail": ("05_simple_to_hard", "06_hardware_logs"),
               "surrogate_sources": ("06_hardware_logs",), "lab_references": ("01_references",)}
OTHER_SOURCES = {"demo_jump.png": "jumpilc demo (make figures)"}
TUNING_FILES = ("tuning", "tuning_qu", "00_tuning_ilc")
"""Outputs of ``make tuning`` (notebook 00_tuning), kept in figures/ when make figures does not rerun it."""
TRIALS = (1, 5, 10, 15, 20)
NOT_RUN = "not run"


# ============================================================================================
# The paper's numbers
# ============================================================================================
def _md_tables(text: str) -> dict[str, list[list[str]]]:
    """Markdown tables under each ``## `` heading: heading -> rows of cells (header and rule removed)."""
    out: dict[str, list[list[str]]] = {}
    head = None
    for line in text.splitlines():
        if line.startswith("## "):
            head = line[3:].strip()
        elif line.startswith("|") and head is not None:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if all(set(c) <= set("-: ") for c in cells):
                continue
            out.setdefault(head, []).append(cells)
    return {h: rows[1:] for h, rows in out.items()}  # first row: the header


def _triple(cell: str) -> list[float]:
    return [float(v) for v in cell.split(",")]


def paper_numbers(path: str | Path = PAPER) -> dict:
    """The paper's Table I, Table II, fixed settings and other results, parsed from TARGETS.md."""
    text = Path(path).read_text()
    tables = _md_tables(text)
    t1 = next(v for k, v in tables.items() if k.startswith("Table I "))
    t2 = next(v for k, v in tables.items() if k.startswith("Table II"))
    fixed = next(v for k, v in tables.items() if k.startswith("Fixed settings"))
    table1 = [{"case": r[0], "method": r[1], "errors": {k: _triple(c) for k, c in zip(TRIALS, r[2:7])},
               "bad_landings": int(r[7]), "reached": r[8] == "yes"} for r in t1]
    table2 = []
    for r in t2:
        m = re.match(r"(.*?)\s*\[(Exp|Sim)\]$", r[0])
        table2.append({"task": m.group(1).replace("box (x, z) = ", "box "), "tag": m.group(2),
                       "from_scratch": int(r[1]), "from_skill": int(r[2])})
    other = text.split("## Other reported results", 1)[1]
    bullets = [b.strip().replace("\n  ", " ") for b in re.split(r"\n- ", "\n" + other.strip()) if b.strip()]
    also = re.search(r"Also reported: (.*?)\n\n", text, re.S)
    return {"table1": table1, "table2": table2, "fixed": {r[0]: r[1] for r in fixed}, "other": bullets,
            "also": also.group(1).replace("\n", " ") if also else ""}


# ============================================================================================
# Writers: csv, markdown, LaTeX (booktabs)
# ============================================================================================
def _csv(header: list[str], rows: list[list]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def _cell(c) -> str:
    return str(c).replace("|", "\\|")  # a literal bar inside a markdown table cell


def _md(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(map(_cell, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def _tex_escape(s) -> str:
    return (str(s).replace("\\", r"\textbackslash{}").replace("&", r"\&").replace("%", r"\%")
            .replace("_", r"\_").replace("#", r"\#").replace("θ", r"$\theta$").replace("°", r"$^\circ$"))


def _tex(header: list[str], rows: list[list], caption: str, label: str, colspec: str | None = None,
         group_rule_every: int | None = None, top_header: str | None = None) -> str:
    colspec = colspec or "l" * len(header)
    out = [r"% generated by jumpilc_core.report: do not edit", r"\begin{table*}[t]", r"\centering",
           rf"\caption{{{caption}}}", rf"\label{{{label}}}", r"\small", rf"\begin{{tabular}}{{{colspec}}}", r"\toprule"]
    if top_header:
        out.append(top_header + r" \\")
        out.append(r"\midrule")
    out.append(" & ".join(_tex_escape(h) for h in header) + r" \\")
    out.append(r"\midrule")
    for i, r in enumerate(rows):
        if group_rule_every and i and i % group_rule_every == 0:
            out.append(r"\midrule")
        out.append(" & ".join(_tex_escape(c) for c in r) + r" \\")
    out += [r"\bottomrule", r"\end{tabular}", r"\end{table*}"]
    return "\n".join(out) + "\n"


def _write_table(fig_dir: Path, name: str, header, rows, caption, label, note: str, **tex) -> list[Path]:
    paths = [files.atomic_write_bytes(fig_dir / f"{name}.csv", _csv(header, rows).encode()),
             files.atomic_write_bytes(fig_dir / f"{name}.md", (f"{note}\n\n" + _md(header, rows)).encode()),
             files.atomic_write_bytes(fig_dir / f"{name}.tex", _tex(header, rows, caption, label, **tex).encode())]
    return paths


def _fmt(v, nd: int = 1) -> str:
    if v is None:
        return "—"
    v = float(v)
    return f"{v:.{nd}f}".rstrip("0").rstrip(".") if abs(v) < 1000 else f"{v:.0f}"


def _err3(e) -> str:
    return NOT_RUN if e is None else ", ".join(_fmt(abs(x)) for x in e)


_STATUS_GROUPS = (("band relaxed", "band relaxed"), ("other solver", "other solver"),
                  ("almost solved", "almost solved"), ("failed", "failed"))


def qp_note(counts: dict | None, stopped: dict | None = None) -> str:
    """How many of a run's QP updates were not a plain solve, by kind: e.g. "2 of 19 (2 band relaxed)"."""
    if not counts:
        return "—" if not stopped else f"stopped after trial {stopped['after_trial']}"
    total = sum(counts.values())
    kinds = []
    for key, label in _STATUS_GROUPS:
        n = sum(v for k, v in counts.items() if key in k)
        if n:
            kinds.append(f"{n} {label}")
    note = f"{total - counts.get('solved', 0)} of {total}" + (f" ({', '.join(kinds)})" if kinds else "")
    if stopped:
        note += f"; stopped after trial {stopped['after_trial']}"
    return note


# ============================================================================================
# Table I
# ============================================================================================
def load_results(results: str | Path) -> dict:
    """``<results>/*.json`` by notebook name (the experiments' saved rows)."""
    results = Path(results)
    return {p.stem: json.loads(p.read_text()) for p in sorted(results.glob("*.json"))} if results.is_dir() else {}


def _table1_ours(res: dict, gap: str = "none") -> dict:
    """Our Table I rows (notebooks 02 and 03) of one regime (``gap``: "none" or a surrogate level) by (case, method)."""
    return {(r["case"], r["method"]): r for nb in NOTEBOOK_OF["table1"] for r in res.get(nb, {}).get("table1", [])
            if r.get("gap", "none") == gap}


GAP_SOURCE = "ours, sim + paper gap"
"""Table I's source label of the runs on the plant with the ``paper`` surrogate's robot-side gap (simulation)."""


LITERAL = " (paper's QP as written)"
"""Our extra Table I rows: the method with the paper's QP as written (``ILCConfig.paper_literal``)."""


def _table1_row(case: str, method: str, source: str, o: dict | None) -> list:
    """One of our Table I rows (simulation): errors at the reported trials, bad landings, reached, QP statuses."""
    if o is None or "errors" not in o:
        why = NOT_RUN if o is None else f"failed: {o.get('error', '')[:60]}"
        return [case, method, source] + [why] * len(TRIALS) + ["—", "—", "—"]
    errs = {int(k): v for k, v in o["errors"].items()}
    stop = (o.get("stopped") or {}).get("after_trial")
    cells = [_err3(errs[k]) if k in errs else ("stopped" if stop and k > stop else NOT_RUN) for k in TRIALS]
    reached = f"yes (trial {o['reached_at']})" if o.get("reached_at") else "no"
    return [case, method, source] + cells + [o["bad_landings"], reached, qp_note(o.get("qp_status_counts"), o.get("stopped"))]


def table1_rows(res: dict, paper: dict) -> tuple[list[str], list[list]]:
    """Table I as (header, rows): per case and method the paper's row, ours, and (QP learners) ours with the paper's QP."""
    ours, gapped = _table1_ours(res), _table1_ours(res, "paper")
    header = (["case", "method", "source"] + [f"trial {k}" for k in TRIALS]
              + ["bad landings", "reached", "QP updates not a plain solve"])
    rows = []
    for p in paper["table1"]:
        rows.append([p["case"], p["method"], "paper"] + [_err3(p["errors"][k]) for k in TRIALS]
                    + [p["bad_landings"], "yes" if p["reached"] else "no", "—"])
        rows.append(_table1_row(p["case"], p["method"], "ours (MuJoCo sim)", ours.get((p["case"], p["method"]))))
        if gapped:
            rows.append(_table1_row(p["case"], p["method"], GAP_SOURCE, gapped.get((p["case"], p["method"]))))
        if p["method"] != "PD-type ILC":
            rows.append(_table1_row(p["case"], p["method"], "ours, paper's QP as written (sim)",
                                    ours.get((p["case"], p["method"] + LITERAL))))
    return header, rows


# ============================================================================================
# Table II
# ============================================================================================
def _count(r: dict | None, cap: int | None) -> str:
    if r is None:
        return NOT_RUN
    if r.get("error"):
        return "QP failed"
    if r.get("reached_at"):
        return str(r["reached_at"])
    if r.get("stopped"):
        return f"QP failed after trial {r['stopped']['after_trial']}"
    return f"not in {r.get('trials') or cap}"


def _qp_short(r: dict | None) -> str:
    """"not plain / updates" of one run (e.g. "2/19"); "—" if it has none."""
    counts = (r or {}).get("qp_status_counts") or {}
    total = sum(counts.values())
    return f"{total - counts.get('solved', 0)}/{total}" if total else "—"


SURROGATES = (("mild", "table2_exp"), ("paper", "table2_exp_paper"))
"""Notebook 06's surrogate levels and the result keys of their Table II [Exp] rows."""


def _qp_cell(s: dict | None, sur: dict[str, dict | None], exp: bool) -> str:
    """Table II's QP column: not-plain / all updates of each run (sim scratch, skill; each surrogate's)."""
    cell = f"sim {_qp_short(s and s.get('from_scratch'))}, {_qp_short(s and s.get('from_skill'))}"
    if exp:
        for lvl, h in sur.items():
            if h is not None:
                cell += f"; {lvl} surrogate {_qp_short(h.get('from_scratch'))}, {_qp_short(h.get('from_skill'))}"
    return cell


def _table2_sources(res: dict) -> tuple[dict, dict[str, dict]]:
    sim = {r["task"]: r for r in res.get("05_simple_to_hard", {}).get("table2", [])}
    nb = res.get("06_hardware_logs", {})
    return sim, {lvl: {r["task"]: r for r in nb.get(key, [])} for lvl, key in SURROGATES}


def table2_rows(res: dict, paper: dict) -> tuple[list[str], list[list]]:
    """Table II as (header, rows): trials to the target from scratch / from the simple jump, paper vs ours."""
    sim, sur = _table2_sources(res)
    header = ["task", "tag"]
    for start in ("from scratch", "from the simple jump"):
        header += [f"{start}: paper", f"{start}: ours (sim)"] + [f"{start}: ours ({lvl} surrogate)" for lvl in sur]
    header.append("QP updates not a plain solve (from scratch, from the simple jump)")
    rows = []
    for p in paper["table2"]:
        s, exp = sim.get(p["task"]), p["tag"] == "Exp"
        hs = {lvl: by.get(p["task"]) for lvl, by in sur.items()}
        row = [p["task"], p["tag"]]
        for kind, paper_n in (("from_scratch", p["from_scratch"]), ("from_skill", p["from_skill"])):
            row += [paper_n, _count(s and s.get(kind), s and s.get("max_trials"))]
            row += [_count(h and h.get(kind), h and h.get("max_trials")) if exp else "—" for h in hs.values()]
        rows.append(row + [_qp_cell(s, hs, exp)])
    return header, rows


ON_BOX_CLEARANCE = 0.15
"""A box trial ended on the box if its CoM ends at least this high (m) above the box top, without a crash."""


def _first(rows_errs: list, pred) -> str:
    return next((str(k + 1) for k, e in enumerate(rows_errs) if pred(k, e)), "no")


def _detail(task: dict, run: dict | None, plant: str, start: str, tol_cm: tuple[float, float]) -> list:
    """One row of the Table II detail: full reach, position-only reach (|e_x|, |e_z| within ``tol_cm``), first
    trial on the box, safety."""
    if run is None or run.get("errors") is None:
        return [task["task"], start, plant, _count(run, None), "—", "—", "—", "—"]
    errs, box_z = run["errors"], task["z"]
    pos = _first(errs, lambda k, e: abs(e[0]) <= tol_cm[0] and abs(e[1]) <= tol_cm[1])
    if box_z > 0 and run.get("end_z_m"):
        crash = set(run.get("crash_trials") or ())
        on_box = _first(errs, lambda k, e: (run["end_z_m"][k] or 0.0) - box_z >= ON_BOX_CLEARANCE and k + 1 not in crash)
    else:
        on_box = "—"
    crashes = run.get("crash_trials")
    return [task["task"], start, plant, _count(run, None), pos, on_box, run.get("bad_landings"),
            "—" if crashes is None else (", ".join(map(str, crashes)) or "none")]


def table2_detail_rows(res: dict, paper: dict) -> tuple[list[str], list[list]]:
    """Per Table II run: trials to the full target, to the position only (pitch ignored), first on the box, safety."""
    from .experiments import TABLE2_TASKS
    from .ilc.config import ILCConfig

    z_of = {t.name: t.z for t in TABLE2_TASKS}
    cfg = ILCConfig()  # the learner's own tolerances (the runs use the defaults)
    tol_cm = (100 * cfg.tol_x, 100 * cfg.tol_z)
    sim, sur = _table2_sources(res)
    header = ["task", "start", "plant", "reached (x, z, θ)", "position only (x, z)", "first trial on the box",
              "bad landings", "crash trials (knee or trunk contact)"]
    rows = []
    for p in paper["table2"]:
        task = {"task": p["task"], "z": z_of.get(p["task"], 0.0)}
        for kind, start in (("from_scratch", "from scratch"), ("from_skill", "from the simple jump")):
            plants = [("simulation", sim.get(p["task"]))]
            if p["tag"] == "Exp":
                plants += [(f"{lvl} surrogate (simulation)", by.get(p["task"])) for lvl, by in sur.items()]
            rows += [_detail(task, (r or {}).get(kind), plant, start, tol_cm) for plant, r in plants if r is not None]
    return header, rows


def gap_sources_md(res: dict) -> str | None:
    """The ``paper`` surrogate's physical sources, each alone and all together, on the first 40 cm trial."""
    rows = res.get("06_hardware_logs", {}).get("gap_sources")
    if not rows:
        return None
    header = ["source", "value (SI)", "why it is plausible for an A1", "lands at (cm of 40)", "e_z (cm)", "e_θ (deg)",
              "bad landing / crash"]
    body = [[r["source"], "—" if r["value"] is None else r["value"], r["why"] or "—", f"{r['landing_x_cm']:.1f}",
             f"{r['e_z_cm']:+.1f}", f"{r['e_theta_deg']:+.1f}",
             f"{'yes' if r['bad_landing'] else 'no'} / {'yes' if r['crashed'] else 'no'}"] for r in rows]
    return ("The `paper` surrogate level (jumpilc_core.surrogate.PAPER_SOURCES), one physical source at a time: "
            "trial 1 of the forward 40 cm jump learned in simulation, on the nominal plant (hard ground) with only "
            "that source changed, then with all of them (simulation state, no MoCap; notebook 06). Paper, hardware: "
            "19 cm.\n\n" + _md(header, body))


def lab_references_md(res: dict) -> str | None:
    """Our TO references next to the paper's lab's (MATLAB) at the same targets (notebook 01)."""
    rows = res.get("01_references", {}).get("lab_comparison")
    if not rows:
        return None
    from . import robot

    p = robot.RobotParams.default()
    header = ["task", "reference", "all-leg / rear-leg / flight (s)", "take-off v_x, v_z (m/s)",
              "peak rear f_z (N)", "max |torque| per motor (N m)", "max |voltage| (V, our motor model)",
              "max |f_x|/f_z"]
    body = [[r["task"], r["source"], f"{r['all_leg_s']:.3f} / {r['rear_leg_s']:.3f} / {r['flight_s']:.3f}",
             f"{r['takeoff_vx_mps']:.2f}, {r['takeoff_vz_mps']:.2f}", f"{r['peak_rear_fz_n']:.0f}",
             f"{r['max_abs_torque_nm']:.1f}", f"{r['max_abs_voltage_v']:.2f}", f"{r['max_friction_ratio']:.2f}"]
            for r in rows]
    return ("Our trajectory-optimised references (CasADi + IPOPT, `jumpilc_core.to`) next to the paper's lab's "
            "(DRCL-USC, MATLAB, `../shared/data/drcl_a1_references`, converted by `jumpilc reference import`) at the "
            f"targets both have (notebook 01; figure `01_lab_vs_ours.png`). Limits: {p.torque_limit:g} N m and "
            f"{p.battery_voltage:g} V per motor.\n\n"
            + _md(header, body))


# ============================================================================================
# Paper vs ours
# ============================================================================================
def _diff3(paper: list[float], ours: list[float] | None) -> str:
    if ours is None:
        return NOT_RUN
    return ", ".join(f"{abs(o) - p:+.1f}" for p, o in zip(paper, ours))


def paper_vs_ours(res: dict, paper: dict, settings: dict) -> str:
    """Every number of TARGETS.md next to ours (markdown); ``settings``: ours for the fixed settings."""
    L = ["# The paper's numbers next to ours", "",
         "Generated by `jumpilc report` from the experiment notebooks' result files (`make figures`).",
         "**All our numbers are simulation** (MuJoCo A1 plant); [Exp] rows are also run on the *hardware",
         "surrogate*, a deliberately mis-modelled simulated A1 reached only through MoCap CSV files: also",
         "simulation, never hardware. Errors are |e_x| (cm), |e_z| (cm), |e_θ| (deg) at the evaluation instant.", ""]
    L += ["## Fixed settings", "", "| setting | paper | ours |", "|---|---|---|"]
    for k, v in paper["fixed"].items():
        L.append(f"| {_cell(k)} | {_cell(v)} | {_cell(settings.get(k, '—'))} |")
    h, rows = table1_rows(res, paper)
    L += ["", "## Table I: forward 60 cm, errors (cm, cm, deg) over trials", "",
          "Paper row, our row (and for the QP learners our row with the paper's QP as written), then ours minus",
          "the paper (per error, in its unit). The last column counts the QP updates that were not a plain solve.", "",
          "| " + " | ".join(h) + " |", "|" + "---|" * len(h)]
    ours = _table1_ours(res)
    for r in rows:
        L.append("| " + " | ".join(_cell(c) for c in r) + " |")
        if r[2] != "ours (MuJoCo sim)":
            continue
        p = next(x for x in paper["table1"] if (x["case"], x["method"]) == (r[0], r[1]))
        o = ours.get((p["case"], p["method"]), {})
        errs = {int(k): v for k, v in o.get("errors", {}).items()}
        L.append("| | | ours − paper | " + " | ".join(_diff3(p["errors"][k], errs.get(k)) for k in TRIALS)
                 + f" | {o['bad_landings'] - p['bad_landings']:+d} |  |  |" if "bad_landings" in o else
                 "| | | ours − paper | " + " | ".join([NOT_RUN] * len(TRIALS)) + " | | | |")
    L += ["", f"Paper, also reported: {paper['also']}", ""]
    pd_rows = [o for o in ours.values() if o.get("method") == "PD-type ILC" and o.get("joint_err_rad")]
    if pd_rows:
        L += ["| case | ours: PD-type ILC's rear thigh / rear calf tracking error ε, reduction from the first to the last trial "
              "| ours: e_x at the last trial (cm) |",
              "|---|---|---|"]
        for o in pd_rows:
            je = o["joint_err_rad"]
            first, last = je["trial_1"], je[[k for k in je if k != "trial_1"][0]]
            red = [100 * (1 - last[j] / first[j]) for j in (2, 3)]
            ex = o["all_errors"][-1][0] if o.get("all_errors") else None
            L.append(f"| {o['case']} | {red[0]:.0f} % / {red[1]:.0f} % lower (paper: about 62 % lower) | "
                     f"{ex:+.1f} (paper: 10-15 cm short) |")
    h2, rows2 = table2_rows(res, paper)
    L += ["", "## Table II: trials to reach the target", "", _md(h2, rows2)]
    L += ["## Other reported results", "", "| paper | ours |", "|---|---|"]
    ours_other = _other_results(res)
    for b in paper["other"]:
        key = next((k for k in ours_other if b.startswith(k)), None)
        L.append(f"| {_cell(b)} | {_cell(ours_other[key]) if key else NOT_RUN} |")
    L.append("")
    L += _qp_status_section(res)
    L += _envelope_section(res)
    return "\n".join(L)


def _envelope_section(res: dict) -> list[str]:
    """Beyond the paper (notebook 07): the reachable envelope of the generalisation map."""
    g = res.get("07_generalisation_map")
    L = ["## Beyond the paper: where one simple jump reaches the target", ""]
    if not g:
        return L + [NOT_RUN, ""]
    cells = g["cells"]
    L += [f"Generalisation map (`figures/generalisation_map.png`, `.csv`): {len(cells)} cells learned from the "
          f"{g['skill'].get('name', 'simple')} jump (Stage III only), each capped at "
          f"{max(c['max_trials'] for c in cells)} trials; simulation. The paper has no such map: its seven tasks "
          "are in Table II.", "",
          "| condition | cells | reached within the budget | largest x on flat ground (cm) | largest x at any height (cm) "
          "| largest box height (cm) | cells with bad landings |", "|---|---|---|---|---|---|---|"]
    for k, v in g["envelope"].items():
        L.append(f"| {k} | {v['cells']} | {v['reached_within']} (≤ {v['within_trials']} trials) | "
                 f"{_fmt(v['largest_x_cm_flat'])} | {_fmt(v['largest_x_cm_any_height'])} | {_fmt(v['largest_z_cm'])} | "
                 f"{v['bad_landing_cells']} |")
    return L + [""]


def _other_results(res: dict) -> dict[str, str]:
    """Ours for each bullet of the paper's "Other reported results" (keyed by the bullet's opening words)."""
    out: dict[str, str] = {}
    hw = res.get("06_hardware_logs", {}).get("story")
    r05 = res.get("05_simple_to_hard", {})
    skills = r05.get("skills", {})
    if hw:
        s, h = hw["simulation"], hw["surrogate"]
        first = h["errors"][0] if h.get("errors") else None
        land = [abs(e[2]) for e in h.get("errors", [])]
        out["Forward 40 cm learned from scratch"] = (
            f"simulation: from scratch reached at trial {s['reached_at']}; moved to the surrogate (simulation): "
            + (f"first jump {40 + first[0]:.1f} cm of 40, reached at trial {h['reached_at']}"
               f" ({'—' if h['reached_at'] is None else h['reached_at'] - 1} more); |e_θ| max {max(land):.1f}°, "
               f"last {land[-1]:.1f}°" if first else NOT_RUN))
    t2 = {r["task"]: r for r in r05.get("table2", [])}
    b = t2.get("box (60, 30) cm")
    if b:
        out["Simulation, box h = 30 cm"] = (f"from the learned 60 cm jump: reached at trial {b['ours_from_skill']}"
                                            if b["ours_from_skill"] else f"not reached in {b['max_trials']}; "
                                            f"final {_err3(b['from_skill'].get('final_cm_cm_deg'))}")
    p = t2.get("2 kg payload, 60 cm")
    if p and p["from_skill"].get("errors"):
        e = p["from_skill"]["errors"]
        out["Simulation, 2 kg payload"] = (f"first trial {60 + e[0][0]:.1f} cm of 60; "
                                           + (f"reached at trial {p['ours_from_skill']} ({p['ours_from_skill'] - 1} more), "
                                              if p["ours_from_skill"] else "not reached, ")
                                           + f"final |e_x| {abs(e[-1][0]):.1f} cm")
    m = res.get("04_mpc_vs_ilc")
    if m:
        mp = m["mpc"]
        out["SRB-MPC tracking the TO reference"] = (
            f"SRB-MPC reaches {50 + mp['e_x_cm']:.1f} cm of 50 (e_z {mp['e_z_cm']:+.1f} cm, e_θ {mp['e_theta_deg']:+.1f}°);"
            " the proposed ILC from the 40 cm jump: " + (f"reached at trial {m['ilc']['reached_at']}" if m["ilc"].get("reached_at")
                                                         else f"not reached in {m['ilc'].get('trials')} trials"))
        lim = m.get("limits")
        if lim:
            out["Box (50, 20) cm: friction cone"] = (
                f"last ILC trial: max |f_x|/f_z {lim['max_friction_ratio']:.2f} (μ 0.6), max |τ| "
                f"{lim['max_abs_torque_nm']:.1f} N·m (33.5), max |V| {lim['max_abs_voltage_v']:.1f} V (21.5)")
    acc = []
    for r in t2.values():
        sk = r.get("from_skill") or {}
        if sk.get("reached_at"):
            acc.append((r["task"], sk["reached_at"], sk.get("final_cm_cm_deg")))
    if acc:
        out["Accuracy claim"] = "; ".join(f"{t}: trial {k}, final {_err3(f)}" for t, k, f in acc)
    if skills:
        out.setdefault("Forward 40 cm learned from scratch", "")
        out["Forward 40 cm learned from scratch"] += "; cached simple jumps: " + ", ".join(
            f"{n} reached at trial {v.get('reached_at')}" for n, v in skills.items())
    return out


def _qp_runs(res: dict) -> list[tuple[str, str, dict]]:
    """Every QP learning run of the results: (method label, run label, its row with qp_solve_s / qp_status)."""
    out = []
    for nb in NOTEBOOK_OF["table1"]:
        for r in res.get(nb, {}).get("table1", []):
            if r.get("method") != "PD-type ILC" and "errors" in r:
                gap = "" if r.get("gap", "none") == "none" else f", {r['gap']} gap"
                out.append((r["method"] + gap, f"Table I, {r['case']}, {r['method']}{gap}", r))
    for r in res.get("05_simple_to_hard", {}).get("table2", []):
        for kind, label in (("from_scratch", "proposed ILC"), ("from_skill", "proposed ILC, Stage III (skill)")):
            if r.get(kind) and r[kind].get("qp_solve_s") is not None:
                out.append((label, f"Table II (sim), {r['task']}, {kind.replace('_', ' ')}", r[kind]))
    for lvl, key in SURROGATES:
        for r in res.get("06_hardware_logs", {}).get(key, []):
            for kind, label in (("from_scratch", "proposed ILC"), ("from_skill", "proposed ILC, Stage III (skill)")):
                if r.get(kind) and r[kind].get("qp_solve_s") is not None:
                    out.append((label + f" ({lvl} surrogate)",
                                f"Table II ({lvl} surrogate), {r['task']}, {kind.replace('_', ' ')}", r[kind]))
    return out


def qp_time_line(res: dict) -> str:
    """Median, 95th percentile and maximum QP solve time per method over every update in the results."""
    by: dict[str, list] = {}
    for method, _, r in _qp_runs(res):
        by.setdefault(method, []).extend(x for x in r.get("qp_solve_s", []) if x is not None)
    parts = [f"{m}: median {np.median(v):.2f} s, p95 {np.percentile(v, 95):.2f} s, max {np.max(v):.2f} s "
             f"({len(v)} updates)" for m, v in by.items() if v]
    return "; ".join(parts) if parts else NOT_RUN


def _qp_status_section(res: dict) -> list[str]:
    """paper_vs_ours.md: every run with an update that was not a plain solve, and how."""
    L = ["## QP updates that were not a plain solve", "",
         "Every learning update is solved, then fully re-checked by independent code (`jumpilc_core.ilc.check`).",
         "Not a plain solve: band rows relaxed to u_k's own side, solved by the other solver, or a stalled solver's",
         "last iterate (\"almost solved\") accepted after the full check; \"failed\": no solution, the run stopped.", "",
         "| run | updates | not a plain solve |", "|---|---|---|"]
    n_runs = n_plain = 0
    for _, label, r in _qp_runs(res):
        counts = r.get("qp_status_counts") or {}
        total = sum(counts.values())
        n_runs += 1
        if total and counts.get("solved", 0) == total:
            n_plain += 1
            continue
        L.append(f"| {_cell(label)} | {total} | {_cell(qp_note(counts, r.get('stopped')))} |")
    L += ["", f"{n_plain} of {n_runs} runs: every update a plain solve (not listed).", ""]
    return L


def our_settings(res: dict) -> dict[str, str]:
    """Ours for the paper's fixed settings, from the code's one source of truth (URDF + config) and the results."""
    from . import control, ilc, robot, sim, to, trial

    p = robot.RobotParams.default()
    desc = robot.load_description(p)
    m = {k: desc.links[k].mass for k in ("trunk", "FR_hip", "FR_thigh", "FR_calf", "FR_foot")}
    c, cfg, tc = control.ControllerConfig(), ilc.ILCConfig(), to.TOConfig()
    hard, soft = sim.Ground.hard(), sim.Ground.soft()
    refs = res.get("01_references", {}).get("references", [])
    fl = sorted({r["flight_s"] for r in refs})
    return {
        "robot": "Unitree A1 (example-robot-data URDF), 3D MuJoCo plant; left/right legs commanded together",
        "body/link length": f"URDF masses: trunk {m['trunk']:.2f} kg, hip {m['FR_hip']:.3f}, thigh {m['FR_thigh']:.3f}, "
                            f"calf {m['FR_calf']:.3f} + foot {m['FR_foot']:.2f} kg per leg; total "
                            f"{desc.total_mass:.2f} kg (the paper's table lumps differently)",
        "torque limit": f"{p.torque_limit} Nm; joint speed {p.joint_speed_limit} rad/s; battery {p.battery_voltage} V",
        "motor model (MDC)": f"same form: rho = {p.rho:.3f} V/(N m), sigma = {p.sigma:.3f} V s/rad",
        "friction": f"mu = {cfg.mu} (linearised cone), f_min = {cfg.f_min} N, f_max = {cfg.f_max} N per 2D leg",
        "phases": "same three phases; no control in flight",
        "aerial period": (f"{', '.join(f'{1000 * v:.0f}' for v in fl)} ms in our references" if fl else NOT_RUN),
        "TO reference": f"full-body 2D (CasADi + IPOPT), {1000 * tc.dt:.0f} ms, interpolated to 1 ms",
        "low-level": f"same law at 1 kHz, Kp = {c.kp:g}, Kd = {c.kd:g}",
        "ILC weights": f"Q^e = diag{tuple(cfg.qe)}; Q^u = {cfg.qu:g} per 1 ms force sample, chosen on the "
                       "tuning set (`figures/tuning.md`); the paper's 1e-5 in the same unit with `--paper-literal`",
        "stage schedule": f"Stage I trials 1-{cfg.stage1_trials}, Stage II {cfg.stage1_trials + 1}-"
                          f"{cfg.stage1_trials + cfg.stage2_trials}, Stage III until reached",
        "bad landing": f"|pitch| above {np.rad2deg(trial.BAD_LANDING_PITCH):.0f} degrees after touch-down",
        "ground models": f"hard ({hard.stiffness:g}, {hard.damping:g}); soft ({soft.stiffness:g}, {soft.damping:g}); "
                         "unknown to the learners",
        "payload": "2 kg on the trunk, unknown to the learners",
        "QP solve time": qp_time_line(res),
    }


# ============================================================================================
# Manifest
# ============================================================================================
def _notebook_record(executed: Path) -> dict:
    nb = json.loads(executed.read_text())
    params: dict = {}
    for cell in nb["cells"]:
        tags = cell.get("metadata", {}).get("tags", [])
        if cell["cell_type"] == "code" and ("parameters" in tags or "injected-parameters" in tags):
            exec("".join(cell["source"]), {}, params)  # noqa: S102 - our own notebooks' parameter cells
    pm = nb.get("metadata", {}).get("papermill", {})
    return {"notebook": f"notebooks/{executed.name}", "executed": str(executed), "parameters": params,
            "started": pm.get("start_time"), "finished": pm.get("end_time"),
            "duration_s": pm.get("duration"), "exception": pm.get("exception")}


def timings_md(notebooks: str | Path) -> str:
    """``figures/timings.md``: each executed notebook's Papermill duration, and their sum."""
    recs = [_notebook_record(p) for p in sorted(Path(notebooks).glob("[0-9][0-9]_*.ipynb"))]
    L = ["| notebook | duration (min) |", "|---|---|"]
    L += [f"| {r['notebook']} | {r['duration_s'] / 60:.1f} |" for r in recs if r.get("duration_s") is not None]
    total = sum(r["duration_s"] or 0 for r in recs)
    return ("Papermill's durations of the notebooks of the last `make figures` (this machine; the environment "
            "and the skill cache not included).\n\n" + "\n".join(L) + f"\n| all | {total / 60:.1f} |\n")


def manifest(fig_dir: str | Path, notebooks: str | Path) -> dict:
    """For every file in ``fig_dir``: the notebook that made it (by its ``NN_`` prefix), parameters, code, time."""
    fig_dir, notebooks = Path(fig_dir), Path(notebooks)
    nbs = {p.name[:2]: _notebook_record(p) for p in sorted(notebooks.glob("[0-9][0-9]_*.ipynb"))}
    entries = {}
    for f in sorted(fig_dir.iterdir()):
        if f.name == "manifest.json" or not f.is_file() or f.name.startswith("."):
            continue
        src = [nbs[n[:2]] for n in NOTEBOOK_OF.get(f.stem, ()) if n[:2] in nbs]
        if not src and f.name[:2] in nbs:
            src = [nbs[f.name[:2]]]
        if f.stem in ("paper_vs_ours", "findings", "timings"):
            src = list(nbs.values())
        by_report = f.suffix in (".csv", ".md", ".tex") or f.name == "tuning.json"
        made_by = [s["notebook"] for s in src] + (["jumpilc report"] if by_report else [])
        if f.stem in TUNING_FILES and "00" not in nbs:  # written by make tuning, not by this make figures
            made_by = ["make tuning (notebooks/00_tuning.ipynb, then jumpilc report)"]
        entries[f.name] = {"made_by": made_by or [OTHER_SOURCES.get(f.name, "unknown: not made by make figures")],
                           "parameters": {s["notebook"]: s["parameters"] for s in src},
                           "notebook_finished": {s["notebook"]: s["finished"] for s in src},
                           "sha256": hashlib.sha256(f.read_bytes()).hexdigest()[:16],
                           "written": datetime.fromtimestamp(f.stat().st_mtime, timezone.utc).isoformat()}
    return {"code_version": files.code_version(), "generated": datetime.now(timezone.utc).isoformat(),
            "notebooks": list(nbs.values()), "outputs": entries}


# ============================================================================================
# Everything
# ============================================================================================
def _write_extras(fig_dir: Path, res: dict, paper: dict, h1: list, rows1: list) -> list[Path]:
    """The README's generated files: Table I's hard-ground rows, the findings, the tuning study."""
    from . import findings, tuning

    hard = [r for r in rows1 if r[0] == "hard ground"]
    out = [files.atomic_write_bytes(fig_dir / "table1_hard_ground.md", _md(h1, hard).encode()),
           files.atomic_write_bytes(fig_dir / "findings.md",
                                    findings.markdown(res, paper, fig_dir / "tuning.json").encode())]
    t = (res.get("00_tuning") or {}).get("tuning")
    if t and not t.get("quick"):  # a smoke run never replaces the study's files
        out.append(files.atomic_write_bytes(fig_dir / "tuning.md", tuning.markdown(t).encode()))
        out.append(files.atomic_write_bytes(fig_dir / "tuning_qu.md", tuning.qu_markdown(t).encode()))
        out.append(files.atomic_write_json(fig_dir / "tuning.json", tuning.summary(t)))
    return out


def write_all(results: str | Path, fig_dir: str | Path, notebooks: str | Path | None = None,
              paper_path: str | Path = PAPER) -> list[Path]:
    """Write Table I and II (csv/md/tex), ``paper_vs_ours.md`` and (with ``notebooks``) ``manifest.json``."""
    fig_dir = Path(fig_dir)
    fig_dir.mkdir(parents=True, exist_ok=True)
    res, paper = load_results(results), paper_numbers(paper_path)
    note = ("Table I, forward 60 cm: |e_x| (cm), |e_z| (cm), |e_θ| (deg) at trials 1-20. "
            "'ours' rows are MuJoCo simulation (`make figures`, notebooks 02 and 03); "
            f"'{GAP_SOURCE}': the same plant (ground, payload) with the `paper` surrogate's robot-side gap "
            "(jumpilc_core.surrogate: mass, foot, joint losses, latency, motors, battery; simulation state, no MoCap).")
    h, rows = table1_rows(res, paper)
    per_case = max(1, sum(r[0] == rows[0][0] for r in rows)) if rows else 8
    out = _write_table(fig_dir, "table1", h, rows,
                       r"Errors $\{e_x, e_z, e_\theta\}$ (cm, cm, deg) for forward 60 cm: paper vs ours (MuJoCo simulation).",
                       "tab:table1", note, colspec="lll" + "c" * len(TRIALS) + "ccl", group_rule_every=per_case)
    note2 = ("Table II, trials to reach the target (|e_x| ≤ 1 cm, |e_z| ≤ 2 cm, |e_θ| ≤ 2°). 'ours (sim)': MuJoCo "
             "simulation (notebook 05); 'ours (mild / paper surrogate)': the hardware surrogate at the two gap levels of "
             "jumpilc_core.surrogate, through MoCap files, also simulation (notebook 06). "
             "[Exp] rows start from the learned forward 40 cm jump, [Sim] rows from 60 cm.")
    h2, rows2 = table2_rows(res, paper)
    out += _write_table(fig_dir, "table2", h2, rows2,
                        "Trials to reach the target from scratch and from the learned simple jump: paper vs ours "
                        "(simulation and hardware surrogate, both simulated).", "tab:table2", note2,
                        colspec="ll" + "c" * (len(h2) - 3) + "l",
                        top_header=(r" & & \multicolumn{%d}{c}{from scratch} & \multicolumn{%d}{c}{from the simple jump} & "
                                    % ((len(h2) - 3) // 2, (len(h2) - 3) // 2)))
    hd, rowsd = table2_detail_rows(res, paper)
    out.append(files.atomic_write_bytes(fig_dir / "table2_detail.md", (
        "Table II runs in detail (simulation; the surrogates are simulation too): the trial that reached the full "
        "target, the first within the position tolerances only (|e_x| ≤ 1 cm, |e_z| ≤ 2 cm, pitch ignored), the "
        f"first that ended on the box (CoM at least {ON_BOX_CLEARANCE * 100:.0f} cm above the box top, no crash; "
        "paper, simulation, box (60, 30) cm from the 60 cm jump: on the box after 3 attempts), bad landings and "
        "crash trials. A run stops at the trial that reached.\n\n" + _md(hd, rowsd)).encode()))
    gap_md = gap_sources_md(res)
    if gap_md:
        out.append(files.atomic_write_bytes(fig_dir / "surrogate_sources.md", gap_md.encode()))
    lab_md = lab_references_md(res)
    if lab_md:
        out.append(files.atomic_write_bytes(fig_dir / "lab_references.md", lab_md.encode()))
    out.append(files.atomic_write_bytes(fig_dir / "paper_vs_ours.md",
                                        paper_vs_ours(res, paper, our_settings(res)).encode()))
    out += _write_extras(fig_dir, res, paper, h, rows)
    if notebooks is not None:
        out.append(files.atomic_write_bytes(fig_dir / "timings.md", timings_md(notebooks).encode()))
        out.append(files.atomic_write_json(fig_dir / "manifest.json", manifest(fig_dir, notebooks), overwrite=True))
    return out
