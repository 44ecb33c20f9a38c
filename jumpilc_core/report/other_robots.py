"""``figures/other_robots.md``: the Go1 and Go2 next to the A1 (references against each robot's limits, trials to
target).
"""

from __future__ import annotations

from pathlib import Path


from ..io import files
from ..experiments.other_robots import SCRATCH_CAP, SKILL_CAP


def _fmt_reached(r: dict) -> str:
    return f"{r['reached_at']}" if r["reached_at"] is not None else f"not in {r['trials']}"


def table_md(rows: list[dict]) -> str:
    """Trials to target per robot and task (simulation), bad landings and crash trials; Markdown."""
    head = "| robot | task | start | trials to target (cap) | bad landings | crash trials | final e_x, e_z, e_θ (cm, cm, °) |"
    lines = [head, "|---|---|---|---|---|---|---|"]
    for r in rows:
        crashes = ", ".join(str(k) for k in r["crash_trials"]) or "none"
        e = ", ".join(f"{v:+.2f}" for v in r["final_cm_cm_deg"])
        lines.append(f"| {r['robot']} | {r['task']} | {r['start']} | {_fmt_reached(r)} ({r['cap']}) | "
                     f"{r['bad_landings']} | {crashes} | {e} |")
    return "\n".join(lines) + "\n"


def references_md(rows: list[dict]) -> str:
    """Each robot's references against its own limits (peak / limit; 1.00: on the limit); Markdown."""
    head = ("| robot | task | IPOPT status | take-off v_x, v_z (m/s) | torque thigh / calf | speed thigh / calf "
            "| voltage | friction cone (mu 0.6) |")
    lines = [head, "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['robot']} | {r['task']} | {r['status']} | {r['takeoff_vx_mps']:.2f}, "
                     f"{r['takeoff_vz_mps']:.2f} | {r['torque_thigh']:.2f} / {r['torque_calf']:.2f} | "
                     f"{r['speed_thigh']:.2f} / {r['speed_calf']:.2f} | {r['voltage']:.2f} | "
                     f"{r['friction_cone']:.2f} |")
    return "\n".join(lines) + "\n"


def write_tables(folder: str | Path, learning: list[dict], refs: list[dict]) -> Path:
    """``folder/other_robots.md``: the learning table and the references table (atomic write)."""
    path = Path(folder) / "other_robots.md"
    text = ("## Trials to target per robot (simulation, nominal plant, hard ground; notebook 08)\n\n"
            "The same learner, settings and controller gains on each robot; forward 40 cm from its TO reference "
            f"(cap {SCRATCH_CAP}), then forward 50 cm and box (50, 20) cm from that robot's learned 40 cm jump "
            f"(Stage III only, cap {SKILL_CAP}). Reached: |e_x| <= 1 cm, |e_z| <= 2 cm, |e_θ| <= 2°.\n\n"
            + table_md(learning)
            + "\n## Each robot's TO references against its own limits (peak / limit)\n\n" + references_md(refs))
    files.atomic_write_bytes(path, text.encode(), overwrite=True)
    return path
