"""The robot's world as data: the ground's contact model, box obstacles and an unknown payload (SI units).

Plans (the TO's box clearance) and the simulated plant (:mod:`jumpilc_core.sim.plant`) read the same records.
"""

from __future__ import annotations

from dataclasses import dataclass



@dataclass(frozen=True)
class Ground:
    """Compliant ground per foot: normal stiffness (N/m) and damping (N*s/m), friction coefficient.

    ``tangential_stiffness`` (N/m) and ``tangential_damping`` (N*s/m) set the stick spring of the
    friction model; they are ours (the paper gives only the normal pair).

    ``friction`` is the floor's: 0.8, rubber feet on a lab floor (MuJoCo Menagerie's A1 gives its
    feet 0.8, with contact priority over the floor). The planners' cone is the paper's
    mu = 0.6 (TO and learner), which the paper enforces "to prevent slippery": a plan on that cone
    must not slide on the floor it was made for: on a floor of 0.6 the references' stance feet, planned on the
    cone, slide in the push-off (``studies/foot_slip.py``, ``studies/results/foot_slip.md``).
    """

    stiffness: float = 2e4
    damping: float = 3e3
    friction: float = 0.8
    tangential_stiffness: float = 5e4
    tangential_damping: float = 1e3

    @classmethod
    def hard(cls) -> "Ground":
        """The paper's hard ground: (2e4 N/m, 3e3 N*s/m)."""
        return cls(2e4, 3e3)

    @classmethod
    def soft(cls) -> "Ground":
        """The paper's soft ground: (2e3 N/m, 5e2 N*s/m)."""
        return cls(2e3, 5e2)

    @classmethod
    def named(cls, name: str) -> "Ground":
        """'hard' or 'soft'."""
        if name not in ("hard", "soft"):
            raise ValueError(f"unknown ground {name!r}: use 'hard', 'soft' or Ground(stiffness, damping)")
        return getattr(cls, name)()


@dataclass(frozen=True)
class Box:
    """A box obstacle: front edge at x = ``front_x`` (m), top at ``height`` (m), centred on y = 0."""

    front_x: float
    height: float
    depth: float = 1.0
    width: float = 1.2
    rigid_margin: float = 0.05


@dataclass(frozen=True)
class Payload:
    """A mass (kg) rigidly attached to the trunk at ``offset`` (m, trunk frame); a uniform box of ``size`` (m)."""

    mass: float = 2.0
    offset: tuple[float, float, float] = (0.0, 0.0, 0.08)
    size: tuple[float, float, float] = (0.12, 0.10, 0.05)


