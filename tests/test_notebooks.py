"""Notebooks: committed without outputs, parameterised for Papermill, and (quick mode) runnable."""

import json
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def _notebooks():
    return sorted(NOTEBOOKS.glob("*.ipynb"))


def test_there_are_notebooks():
    assert _notebooks(), f"no notebooks in {NOTEBOOKS}"


@pytest.mark.parametrize("path", _notebooks(), ids=lambda p: p.name)
def test_committed_notebooks_carry_no_outputs_and_have_parameters(path):
    nb = json.loads(path.read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in code), f"{path.name} has outputs"
    tagged = [c for c in code if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, f"{path.name}: one cell tagged 'parameters' expected"
    assert "quick" in "".join(tagged[0]["source"]), f"{path.name}: the parameters cell has no 'quick' switch"


def _kernel() -> str:
    from jupyter_client.kernelspec import KernelSpecManager

    names = KernelSpecManager().find_kernel_specs()
    return "jumpilc" if "jumpilc" in names else "python3"


def test_hardware_notebook_runs_quick(tmp_path):
    """06_hardware_logs in quick mode: surrogate runs and figures appear, labelled as simulation."""
    import papermill as pm

    out = tmp_path / "06"
    pm.execute_notebook(str(NOTEBOOKS / "06_hardware_logs.ipynb"), str(tmp_path / "06.ipynb"),
                        parameters={"quick": True, "out": str(out), "workers": 1}, kernel_name=_kernel(),
                        progress_bar=False)
    done = out.parent / (out.name + "_quick")
    assert (done / "fwd40_sim_to_surrogate.png").stat().st_size > 10_000
    assert (done / "table2_exp_from_skill.png").exists()
    rows = json.loads((done / "table2_exp.json").read_text())
    assert rows[0]["plant"] == "surrogate (simulation)" and rows[0]["from_skill"]["trials"] == 2
    summary = json.loads((done / "surrogate_fwd40" / "surrogate_summary.json").read_text())
    assert summary["plant"] == "surrogate (simulation)"
    text = (tmp_path / "06.ipynb").read_text()
    assert "surrogate" in text and "Traceback" not in text
