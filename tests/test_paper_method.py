"""The paper's method as written (issue 41, item 4): every field of the learner's and the controller's configs read
one way (the paper's value, an addition of ours switched off, or ours where the paper is silent), the paper's values
as ``data/paper/paper.json`` gives them, and no addition left on."""

from __future__ import annotations

import dataclasses

import pytest

from jumpilc_core import control, ilc
from jumpilc_core.control import controller
from jumpilc_core.experiments import paper
from jumpilc_core.ilc import config

KINDS = {"paper", "addition", "silent", "unused"}


def _paper_value(field: str):
    """The paper's number for a config field, from the paper's numbers file (None: the file has no number)."""
    n = paper.numbers()
    return {"stage1_trials": n["schedule"]["stage1_trials"], "stage2_trials": n["schedule"]["stage2_trials"],
            "qu": n["weights"]["qu"], "qe": tuple(float(v) for v in n["weights"]["qe"]),
            "kp": float(n["low_level"]["kp"]), "kd": float(n["low_level"]["kd"])}.get(field)


@pytest.mark.parametrize("cls, reading", [(ilc.ILCConfig, config.PAPER_READING),
                                          (control.ControllerConfig, controller.PAPER_READING)])
def test_every_field_has_one_reading(cls, reading):
    fields = {f.name for f in dataclasses.fields(cls)}
    assert set(reading) == fields, (sorted(fields - set(reading)), sorted(set(reading) - fields))
    assert {kind for kind, _ in reading.values()} <= KINDS
    assert all(why.strip() for _, why in reading.values())


@pytest.mark.parametrize("make, reading", [(lambda: ilc.ILCConfig().paper_literal(), config.PAPER_READING),
                                           (lambda: control.ControllerConfig().paper_literal(),
                                            controller.PAPER_READING)])
def test_the_paper_literal_config_field_by_field(make, reading):
    """Paper fields at the paper's numbers; additions at their off value, which the default config does not hold
    for every one (so the test sees a switch left on); silent fields at our default."""
    lit, ours = make(), type(make())()
    off = {"follow_reference": False, "reach_margin": None, "knee_margin": None, "stance_trust": 0.0,
           "ballistic_after_touchdown": False, "target_velocity_shift": False, "relax_band": False,
           "relax_workspace": False, "fallback_solver": False, "accept_almost_solved": False, "skill_prior": False,
           "transfer": "skill", "skill_qu": None, "history_trials": 0, "goal_gain": (1.0, 1.0, 1.0),
           "formulation": "1ms", "swing_lead": 0.0, "takeoff_guard": False}
    for field, (kind, _) in reading.items():
        value = getattr(lit, field)
        if kind == "paper" and _paper_value(field) is not None:
            assert value == pytest.approx(_paper_value(field)), field
        elif kind == "addition":
            assert value == off[field], field
        elif kind in ("silent", "unused"):
            assert value == getattr(ours, field), field
    changed = [f for f, (kind, _) in reading.items() if kind == "addition" and getattr(ours, f) != off[f]]
    assert changed, "no addition of ours differs from the paper's: the reading would not be tested"


def test_every_addition_is_in_additions_and_counts_for_is_paper_literal():
    additions = [f for f, (kind, _) in config.PAPER_READING.items() if kind == "addition"]
    assert set(additions) == set(config.ADDITIONS)
    lit = ilc.ILCConfig().paper_literal()
    assert lit.is_paper_literal
    for f in config.ADDITIONS:  # one addition switched back on: no longer the paper's method
        on = getattr(ilc.ILCConfig(), f)
        if on != getattr(lit, f):
            assert not dataclasses.replace(lit, **{f: on}).is_paper_literal, f
    assert not dataclasses.replace(lit, goal_gain=(1.0, 1.0, 1.5)).is_paper_literal  # issue 41: it was missing
