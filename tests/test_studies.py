"""benchmarks/ and studies/: every script imports without running, and their two writers keep their promises.

Import only: a benchmark or study does its work in ``main()`` under ``if __name__ == "__main__":``. The studies'
results writer (:mod:`studies.results_file`) replaces ``studies/results/NAME.md`` in one rename with the header
fields; the benchmarks' record (:mod:`benchmarks.record`) prints and appends one JSON line.
"""

import importlib
import json
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

BENCHMARKS = sorted(p.stem for p in (ROOT / "benchmarks").glob("*.py") if p.stem not in ("__init__", "record"))
STUDIES = sorted(p.stem for p in (ROOT / "studies").glob("*.py") if p.stem not in ("__init__", "results_file"))


def test_the_expected_scripts_are_there():
    assert BENCHMARKS == ["hardware_loop", "ilc_qp", "learn_run", "map_updates", "mpc", "qp_solvers", "rollout", "sweep", "to"]
    assert len(STUDIES) == 17, STUDIES
    assert not (ROOT / "bench").exists()


@pytest.mark.parametrize("name", [f"benchmarks.{n}" for n in BENCHMARKS] + [f"studies.{n}" for n in STUDIES])
def test_script_imports_without_running(name, capsys):
    mod = importlib.import_module(name)
    assert callable(getattr(mod, "main", None)), f"{name}: no main()"
    assert (mod.__doc__ or "").strip(), f"{name}: no docstring"
    assert capsys.readouterr().out == "", f"{name} printed on import"
    src = Path(mod.__file__).read_text()
    assert 'if __name__ == "__main__":' in src


def test_results_file_is_written_atomically_with_its_header(tmp_path, monkeypatch):
    from studies import results_file

    script = tmp_path / "my_study.py"
    folder = tmp_path / "results"
    folder.mkdir()
    target = folder / "my_study.md"
    target.write_text("old results\n")
    renames = []
    real_replace = os.replace

    def replace(src, dst):
        # the new text is complete in a temporary file of the same folder; the old file is untouched until the rename
        assert Path(dst) == target and Path(src).parent == folder and Path(src) != target
        assert "| a | b |" in Path(src).read_text()
        assert target.read_text() == "old results\n"
        renames.append(src)
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    doc = "What my study measures.\n\nMore text."
    path = results_file.write(script, doc, results_file.table([{"a": 1, "b": -0.0}]), argv=["--x", "1 2"],
                              folder=folder)
    assert path == target and len(renames) == 1
    text = target.read_text()
    lines = text.splitlines()
    assert lines[0] == "# Study: my_study"
    header = {ln[2:].split(": ", 1)[0]: ln[2:].split(": ", 1)[1] for ln in lines if ln.startswith("- ")}
    assert tuple(header) == results_file.HEADER_FIELDS
    assert header["What it measures"] == "What my study measures."
    assert header["Command"] == "`.venv/bin/python studies/my_study.py --x '1 2'`"
    assert header["Code version"].strip("`")
    assert header["Date"].endswith("Z") and header["Source"] == "simulation"
    assert "| 1 | 0 |" in text  # a negative zero prints as 0
    assert [p.name for p in folder.iterdir()] == ["my_study.md"]  # no temporary file left


def test_results_file_keeps_the_old_file_when_the_write_fails(tmp_path, monkeypatch):
    from studies import results_file

    target = tmp_path / "my_study.md"
    target.write_text("old results\n")

    def fail(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError):
        results_file.write(tmp_path / "my_study.py", "Doc.", "body", folder=tmp_path)
    assert target.read_text() == "old results\n"
    assert [p.name for p in tmp_path.iterdir()] == ["my_study.md"]


def test_committed_results_files_have_the_header():
    from studies import results_file

    for path in sorted((ROOT / "studies" / "results").glob("*.md")):
        assert path.stem in STUDIES, f"{path.name}: no such study"
        text = path.read_text()
        assert text.startswith(f"# Study: {path.stem}\n")
        for field in results_file.HEADER_FIELDS:
            assert f"\n- {field}: " in text, f"{path.name}: no {field!r}"
        assert f"`.venv/bin/python studies/{path.stem}.py" in text


def test_benchmark_record_prints_and_appends_one_json_line(tmp_path, capsys):
    from benchmarks import record

    path = tmp_path / "build" / "benchmarks.jsonl"
    record.record("demo", {"rtf": 1.5}, path=path)
    record.record("demo", {"rtf": 2.5}, path=path)
    printed = capsys.readouterr().out.strip().splitlines()
    rows = [json.loads(ln) for ln in path.read_text().splitlines()]
    assert [json.loads(ln) for ln in printed] == rows and [r["rtf"] for r in rows] == [1.5, 2.5]
    assert list(rows[0]) == ["benchmark", "rtf", "machine", "code_version", "utc"]
    assert rows[0]["benchmark"] == "demo" and rows[0]["utc"].endswith("Z")
    assert record.JSONL == ROOT / "build" / "benchmarks.jsonl"
    with pytest.raises(ValueError):
        record.line("demo", {"utc": 0})


def test_literal_divergence_runs_the_paper_method_as_written_and_ours_and_measures_a_step_by_its_contraction():
    """The study's "as written" is ``paper_literal()`` with the paper's controller, "ours" the code's defaults, every
    other variant one switch away from one of them (two from the paper's for the following-reference group); its
    tasks are tuning tasks on the nominal plant; a step's contraction is E_k+1 / E_k by least squares."""
    import dataclasses

    from jumpilc_core import control, ilc
    from jumpilc_core.experiments import tuning_set
    from studies import literal_divergence as ld

    v = ld.variants()
    assert set(ld.CHAIN) <= set(v)
    base = {"literal": (ilc.ILCConfig().paper_literal(), control.ControllerConfig().paper_literal()),
            "ours": (ilc.ILCConfig(), control.ControllerConfig())}
    assert v["as written"] == ("literal", {}, {}) and v["ours"] == ("ours", {}, {})
    for name, (b, changes, cc_changes) in v.items():
        cfg = dataclasses.replace(base[b][0], **changes)
        cc = dataclasses.replace(base[b][1], **cc_changes)
        moved = [f.name for f in dataclasses.fields(cfg) if getattr(cfg, f.name) != getattr(base[b][0], f.name)]
        moved += [f.name for f in dataclasses.fields(cc) if getattr(cc, f.name) != getattr(base[b][1], f.name)]
        limit = 2 + ("following joint reference +" in name)  # the stages switch moves two fields
        assert 0 < len(moved) <= limit or name in ("as written", "ours"), (name, moved)
    assert ld.TASKS and all(t in tuning_set.TUNING_TASKS and t.plant == "nominal" for t in ld.TASKS)
    made = [{"error": [2.0, -1.0, 4.0], "answered": [-3.0, 0.5, -2.0]},
            {"error": [-1.0, 1.0, 2.0], "answered": [1.5, -0.5, -1.0]}]
    c = 1 + ld._ratio(made, "answered")
    assert c == pytest.approx([1 - 7.5 / 5, 1 - 1.0 / 2, 1 - 10.0 / 20])
