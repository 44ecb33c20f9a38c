"""The conventions a reviewer checks first: a licence, a valid CITATION.cff, "Reproduce a claim", ``make smoke``.

Fast (no notebook is run here: the notebooks' quick runs in ``test_notebooks.py`` go through ``make smoke``'s code).
"""

import json
import re
import subprocess
import tomllib
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = Path(__file__).with_name("data") / "cff-1.2.0.schema.json"
"""The CFF 1.2.0 JSON schema (citation-file-format.github.io/1.2.0/schema.json, as shipped in the PyPI package
cffconvert 2.0.0, cffconvert/schemas/1.2.0/schema.json)."""


def _cff() -> dict:
    return yaml.safe_load((ROOT / "CITATION.cff").read_text())


def test_citation_cff_is_valid_cff_1_2_0():
    import jsonschema

    schema = json.loads(SCHEMA.read_text())
    assert schema["$id"].endswith("/1.2.0/schema.json")
    cff = _cff()
    jsonschema.validate(cff, schema, format_checker=jsonschema.Draft7Validator.FORMAT_CHECKER)
    broken = dict(cff, authors=[{"given-names": 3}])  # the validator does reject a bad file
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(broken, schema)


def test_citation_cites_the_software_and_prefers_the_paper_as_in_paper_tex():
    cff, pyproject = _cff(), tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert cff["type"] == "software" and str(cff["version"]) == pyproject["version"] and cff["license"] == "MIT"
    pref = cff["preferred-citation"]
    tex = ROOT.parent / "shared" / "paper" / "paper.tex"
    title = " ".join(pref["title"].split())
    names = [f"{a['given-names']} {a['family-names']}" for a in pref["authors"]]
    assert names == ["Chuong Nguyen", "Lingfan Bao", "Quan Nguyen"]
    if tex.is_file():  # ../shared beside the clone: the title and authors as the paper's source spells them
        src = tex.read_text()
        m = re.search(r"\\title\{\\LARGE \\bf(.*?)\}\s*\n\s*\\author\{(.*?)%", src, re.S)
        assert " ".join(m[1].replace("\\\\", " ").split()) == title
        assert re.sub(r"\$\^\{\*\}\$", "", m[2]).replace(" ,", ",").split(", ") == names
    else:  # data/paper/TARGETS.md is the project's copy of the paper's numbers and its title line
        assert title in (ROOT / "data" / "paper" / "TARGETS.md").read_text()


def test_licence_is_mit_and_the_package_says_so():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "WITHOUT WARRANTY OF ANY KIND" in text
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT" and project["license-files"] == ["LICENSE"]
    readme = (ROOT / "README.md").read_text()
    assert "## Licence and citation" in readme and "MPL-2.0" in readme and "example-robot-data" in readme


def test_smoke_covers_one_notebook_per_experiment_and_make_runs_it():
    from jumpilc_core.report import smoke
    from jumpilc_core.report import reproduce

    names = sorted(p.stem for p in (ROOT / "notebooks").glob("*.ipynb"))
    assert set(smoke.SMOKE) <= set(names) and len(set(smoke.SMOKE)) == len(smoke.SMOKE)
    # every claim's notebooks but the tuning study and 03 (02's learners with a payload) are in the smoke set
    claimed = {n for c in reproduce.CLAIMS for n in c.notebooks} - {"00_tuning", "03_unknown_payload"}
    assert claimed == set(smoke.SMOKE)
    assert all("quick" in smoke.parameters(n) for n in smoke.SMOKE)
    dry = subprocess.run(["make", "-n", "smoke", "PY=python"], cwd=ROOT, capture_output=True, text=True)
    assert dry.returncode == 0, dry.stderr
    assert "-m jumpilc_core.report.smoke --out build/smoke" in dry.stdout


def test_smoke_problems_names_what_is_missing(tmp_path):
    from jumpilc_core.report import smoke

    bad = smoke.problems(tmp_path, ("05_simple_to_hard",))
    assert any("05_simple_to_hard: wrote no figure" in b for b in bad)
    assert any("table2.md" in b for b in bad)
    (tmp_path / "figures").mkdir()
    (tmp_path / "results").mkdir()
    (tmp_path / "executed").mkdir()
    (tmp_path / "figures" / "05_x.png").write_bytes(b"png")
    (tmp_path / "results" / "05_simple_to_hard.json").write_text(json.dumps({"quick": False}))
    (tmp_path / "executed" / "05_simple_to_hard.ipynb").write_text("{}")
    for t in ("table1.md", "table2.md", "paper_vs_ours.md"):
        (tmp_path / "figures" / t).write_text("ours (simulation)")
    assert smoke.problems(tmp_path, ("05_simple_to_hard",)) == ["05_simple_to_hard: its results are not marked quick"]
    md = smoke.summary_md({"05_simple_to_hard": 30.0}, 42.0, [])
    assert "| 05_simple_to_hard | 0.5 |" in md and "**0.7**" in md and md.rstrip().endswith("passed")


def test_reproduce_table_takes_its_minutes_from_timings(tmp_path):
    from jumpilc_core.report import reproduce

    t = tmp_path / "timings.md"
    t.write_text("| step | duration (min) |\n|---|---|\n| notebooks/02_ground_uncertainty.ipynb | 1.3 |\n"
                 "| notebooks/05_simple_to_hard.ipynb | 0.4 |\n| **`make figures`, start to this report** | **9.9** |\n")
    md = reproduce.markdown(t)
    row = next(line for line in md.splitlines() if "make build/notebooks/02_ground_uncertainty.ipynb" in line)
    assert row.endswith("| 1.3 |")
    assert "| `make figures` | `figures/` | 9.9 |" in md
    row03 = next(line for line in md.splitlines() if "03_unknown_payload.ipynb" in line)
    assert "not timed" in row03  # absent from that timings file: no number is made up
    assert (ROOT / "figures" / "reproduce.md").read_text() == reproduce.markdown(ROOT / "figures" / "timings.md")
