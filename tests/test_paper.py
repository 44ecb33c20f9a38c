"""The paper's numbers live in one file, ``data/paper/paper.json``; this checks it against the paper's text.

The check re-derives every table and quoted line from ``data/paper/TARGETS.md`` with its own parser (the code reads
only the JSON), and every number of the paper's prose the JSON holds must stand in TARGETS.md or paper.tex.
"""

import re
from pathlib import Path

from jumpilc_core.experiments import paper

DATA = Path(__file__).resolve().parents[1] / "data" / "paper"
TEXT = (DATA / "TARGETS.md").read_text()


def _tables(text: str) -> dict[str, list[list[str]]]:
    out, head = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            head = line[3:].strip()
        elif line.startswith("|") and head is not None:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not all(set(c) <= set("-: ") for c in cells):
                out.setdefault(head, []).append(cells)
    return {h: rows[1:] for h, rows in out.items()}


def test_tables_agree_with_the_papers_text():
    tables = _tables(TEXT)
    t1 = next(v for k, v in tables.items() if k.startswith("Table I "))
    t2 = next(v for k, v in tables.items() if k.startswith("Table II"))
    got = paper.numbers()
    assert len(got["table1"]) == len(t1) == 9 and len(got["table2"]) == len(t2) == 7
    for row, cells in zip(got["table1"], t1):
        assert (row["case"], row["method"]) == (cells[0], cells[1])
        for trial, cell in zip((1, 5, 10, 15, 20), cells[2:7]):
            assert row["errors"][trial] == [float(v) for v in cell.split(",")]
        assert row["bad_landings"] == int(cells[7]) and row["reached"] == (cells[8] == "yes")
    for row, cells in zip(got["table2"], t2):
        name, tag = re.match(r"(.*?)\s*\[(Exp|Sim)\]$", cells[0]).groups()
        assert (row["task"], row["tag"]) == (name.replace("box (x, z) = ", "box "), tag)
        assert (row["from_scratch"], row["from_skill"]) == (int(cells[1]), int(cells[2]))
    fixed = next(v for k, v in tables.items() if k.startswith("Fixed settings"))
    assert got["fixed"] == {r[0]: r[1] for r in fixed}


def test_every_number_of_the_prose_stands_in_the_papers_text():
    prose = TEXT.split("## Other reported results", 1)[1]
    also = re.search(r"Also reported: (.*?)\n\n", TEXT, re.S).group(1).replace("\n", " ")
    got = paper.numbers()
    assert got["also"] == also
    assert all(b in prose.replace("\n  ", " ") for b in got["other"])
    flat = TEXT.replace("\n  ", " ").replace("\n", " ")
    hw, pd = got["sim_to_hardware"], got["pd_ilc"]
    assert f"reaches only {hw['first_jump_cm']} cm, then {hw['more_trials']} more trials" in flat
    assert f"hardware: {hw['hardware_from_scratch_trials']} trials" in flat
    assert f"under {hw['landing_angle_below_deg']} degrees" in flat and f"{hw['last_landing_angle_deg']} degree at" in flat
    assert f"about {pd['rear_joint_error_reduction_pct']} %" in flat
    assert "{}-{} cm short".format(*pd["short_of_target_cm"]) in flat
    assert f"at about {got['srb_mpc_box_50_20']['falls_short_at_cm']} cm" in flat
    assert f"after {got['box_60_30_from_60cm_jump']['on_the_box_attempt']} attempts" in flat
    p2 = got["payload_2kg"]
    assert f"only {p2['first_trial_cm']} cm, then {p2['more_trials']} more" in flat
    assert f"about {p2['final_error_cm']} cm" in flat
    assert f"Stage I (contact priority) trials 1-{got['schedule']['stage1_trials']}" in flat
    assert f"{got['bad_landing_pitch_deg']} degrees" in flat
    assert f"Kp = {got['low_level']['kp']}, Kd = {got['low_level']['kd']}" in flat
    assert f"Q^u = {got['weights']['qu']:.0e}".replace("e-05", "e-5") in flat


def test_no_paper_number_is_typed_in_the_report_or_the_experiments():
    """The phrases that quoted the paper's numbers in code before they moved to paper.json stay out of the code."""
    pkg = Path(__file__).resolve().parents[1] / "jumpilc_core"
    typed = re.compile(r"paper[^\"'\n]{0,40}(19 cm|9 more|about 40 cm|62 %|10-15 cm|3 attempts|32 cm)")
    hits = [f"{p}:{i}" for d in ("report", "experiments") for p in (pkg / d).rglob("*.py")
            for i, line in enumerate(p.read_text().splitlines(), 1) if typed.search(line)]
    assert not hits, hits
