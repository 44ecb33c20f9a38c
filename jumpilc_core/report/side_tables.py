"""The smaller generated tables: the ``paper`` surrogate's sources one at a time, and our references next to the lab's."""

from __future__ import annotations

from ..experiments.paper import value as paper_value
from .format import _md

def gap_sources_md(res: dict) -> str | None:
    """The ``paper`` surrogate's physical sources, each alone and all together, on the first 40 cm trial."""
    rows = res.get("06_hardware_logs", {}).get("gap_sources")
    if not rows:
        return None
    header = ["source", "value (SI)", "why it is plausible for an A1", "lands at (cm of 40)", "e_z (cm)", "e_θ (deg)",
              "bad landing / crash", "all sources but this one: lands at (cm), e_θ (deg)"]
    body = [[r["source"], "—" if r["value"] is None else r["value"], r["why"] or "—", f"{r['landing_x_cm']:.1f}",
             f"{r['e_z_cm']:+.1f}", f"{r['e_theta_deg']:+.1f}",
             f"{'yes' if r['bad_landing'] else 'no'} / {'yes' if r['crashed'] else 'no'}",
             f"{r['without_landing_x_cm']:.1f}, {r['without_e_theta_deg']:+.1f}" if "without_landing_x_cm" in r else "—"]
            for r in rows]
    return ("The `paper` surrogate level, the hardware regime calibrated on the paper's first hardware trial "
            "(data/surrogate/hardware.json, figures/calibration.md), one physical source at a time: "
            "trial 1 of the forward 40 cm jump learned in simulation from the lab's reference, on the nominal plant (hard ground) with only "
            "that source changed, then with all of them (simulation state, no MoCap; notebook 06); the last column: "
            "the level with every source but that one, what the source adds to the others (sources interact). "
            f"Paper, hardware: {paper_value('sim_to_hardware', 'first_jump_cm'):g} cm.\n\n" + _md(header, body))


def lab_references_md(res: dict) -> str | None:
    """Our TO references next to the paper's lab's (MATLAB) at the same targets (notebook 01)."""
    rows = res.get("01_references", {}).get("lab_comparison")
    if not rows:
        return None
    from ..model import robot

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
            f"targets both have (notebook 01; figure `01_lab_vs_ours.png`). Limits: {robot.kind_text(p.torque_limit, 'g')} N m and "
            f"{p.battery_voltage:g} V per motor.\n\n"
            + _md(header, body))


def goal_misses_md(res: dict) -> str | None:
    """``goal_misses.md`` from notebooks 05 and 06's ``goal_misses`` and ``unsafe`` (:mod:`jumpilc_core.analysis.response`);
    None when neither ran."""
    from ..analysis import response

    misses = response.saved(res, "goal_misses")
    return None if misses is None else response.markdown(misses, response.saved(res, "unsafe") or [])
