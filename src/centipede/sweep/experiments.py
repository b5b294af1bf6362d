"""SPEC §7's four experiments as data: their axes, fixed parameters and grids.

A grid (``quick``, ``medium``, ``full``) picks indices into an experiment's full axis and
into the full beta axis, plus a trial count; quick ⊂ medium ⊂ full, so a store that ran a
smaller grid reuses those runs for a larger one. Trial ``t`` runs with seed ``t``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from ..config import VARIANTS, RunConfig, resolve

GRIDS = ("quick", "medium", "full")
BETAS = tuple(round(0.1 * j, 10) for j in range(32))          # 0, 0.1, ..., 3.1
DURATION = 100.0                                               # SPEC §3: one evaluation
MAX_TRIALS = 1000


def _pick(full: tuple, idx: tuple[int, ...]) -> tuple:
    return tuple(full[i] for i in idx)


@dataclass(frozen=True, kw_only=True)
class Grid:
    """Which conditions a grid runs: indices into the axis and beta lists, and trials."""

    axis: tuple[int, ...]
    beta: tuple[int, ...]
    trials: int


_FULL = tuple(range(32))
# medium (and full) keep both ends of every axis; quick keeps beta 0 and 3.1 and the mass
# ends, but its legs start at 1.5 (the climbing body, kept by medium too) and its
# inclines stop at 90 (the vertical pole), not at 1 and 93
_BETA_MEDIUM = (0, 4, 9, 13, 18, 22, 27, 31)                   # 0 .4 .9 1.3 1.8 2.2 2.7 3.1
_BETA_QUICK = (0, 9, 22, 31)                                   # 0 .9 2.2 3.1


@dataclass(frozen=True, kw_only=True)
class Experiment:
    """One of SPEC §7's experiments.

    name: CLI name; number: the paper's numbering; axis: the swept dimension's name (a
    ``resolve()`` keyword, or ``body`` for Exp. 4's categorical bodies); values: the full
    axis; fixed: ``resolve()`` keywords every run shares; grids: name -> Grid;
    bodies: Exp. 4 only, axis value -> (resolve() keywords, halves) where halves maps
    "front"/"back" to the segment range [a, b) whose IPD/CPD time series is kept.
    """

    name: str
    number: int
    title: str
    axis: str
    axis_label: str
    values: tuple
    fixed: Mapping[str, Any]
    grids: Mapping[str, Grid]
    variants: tuple[str, ...] = VARIANTS
    betas: tuple[float, ...] = BETAS
    bodies: Mapping[str, tuple[Mapping[str, Any], Mapping[str, tuple[int, int]]]] = \
        field(default_factory=dict)

    @property
    def timeseries(self) -> bool:
        """Whether runs keep per-step IPD/CPD series (Exp. 4)."""
        return bool(self.bodies)

    @property
    def climbing(self) -> bool:
        return self.fixed.get("scenario") == "climb"

    def params(self, value) -> dict[str, Any]:
        """resolve() keywords of one axis value."""
        if self.bodies:
            return dict(self.bodies[value][0])
        return {self.axis: value}

    def halves(self, value) -> dict[str, tuple[int, int]] | None:
        return {k: tuple(v) for k, v in self.bodies[value][1].items()} if self.bodies else None

    def spec(self, grid: str = "quick", *, variants=None, trials: int | None = None,
             duration: float | None = None, base: Mapping | None = None) -> "Spec":
        """The concrete grid: every list resolved, overrides applied."""
        g = self.grids[grid]
        return Spec(experiment=self.name, grid=grid,
                    variants=tuple(variants) if variants else self.variants,
                    betas=_pick(self.betas, g.beta), values=_pick(self.values, g.axis),
                    trials=int(trials) if trials else g.trials,
                    duration=float(duration) if duration else DURATION,
                    base=dict(base or {}))


@dataclass(frozen=True)
class Run:
    """One evaluation of a grid: its config and where it sits in the grid."""

    key: str
    config: RunConfig
    variant: str
    beta: float
    value: Any
    trial: int
    halves: dict[str, tuple[int, int]] | None = None

    @property
    def record(self) -> str:
        return "full" if self.halves else "tail"


@dataclass(frozen=True)
class Spec:
    """A grid made concrete (what a store records as "the grid" of an experiment)."""

    experiment: str
    grid: str
    variants: tuple[str, ...]
    betas: tuple[float, ...]
    values: tuple
    trials: int
    duration: float
    base: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, int, int, int]:
        """(variants, betas, values, trials)."""
        return len(self.variants), len(self.betas), len(self.values), self.trials

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def runs(self) -> list[Run]:
        """Every run of the grid, trial-major (a partial sweep covers all conditions)."""
        exp = EXPERIMENTS[self.experiment]
        out = []
        for trial in range(self.trials):
            for variant in self.variants:
                for beta in self.betas:
                    for value in self.values:
                        cfg = resolve(self.base, **exp.fixed, **exp.params(value),
                                      variant=variant, beta=beta, duration=self.duration,
                                      seed=trial)
                        out.append(Run(cfg.key(), cfg, variant, beta, value, trial,
                                       exp.halves(value)))
        return out

    def to_dict(self) -> dict:
        return {"experiment": self.experiment, "grid": self.grid,
                "variants": list(self.variants), "betas": list(self.betas),
                "values": list(self.values), "trials": self.trials,
                "duration": self.duration, "base": self.base}

    @classmethod
    def from_dict(cls, d: Mapping) -> "Spec":
        return cls(experiment=d["experiment"], grid=d["grid"], variants=tuple(d["variants"]),
                   betas=tuple(d["betas"]), values=tuple(d["values"]), trials=int(d["trials"]),
                   duration=float(d["duration"]), base=dict(d.get("base") or {}))


def _grids(medium: tuple[int, ...], quick: tuple[int, ...]) -> dict[str, Grid]:
    return {"quick": Grid(axis=quick, beta=_BETA_QUICK, trials=1),
            "medium": Grid(axis=medium, beta=_BETA_MEDIUM, trials=3),
            "full": Grid(axis=_FULL, beta=_FULL, trials=10)}


_HALF = 11
_MIXED_LEGS = (1.0,) * _HALF + (3.0,) * _HALF                  # tail half short, head half long

EXPERIMENTS: dict[str, Experiment] = {e.name: e for e in (
    Experiment(
        name="leg-length", number=1, title="Walking: leg length x beta",
        axis="leg_length", axis_label="leg length",
        values=tuple(0.25 * (k + 4) for k in range(32)),                 # 1 ... 8.75
        fixed={"scenario": "walk", "segments": 12, "trunk_mass": 0.3},
        grids=_grids(medium=(0, 2, 6, 10, 14, 18, 22, 26, 31), quick=(2, 10, 22, 31))),
    Experiment(
        name="mass", number=2, title="Walking: trunk mass x beta",
        axis="trunk_mass", axis_label="trunk segment mass",
        values=tuple(round(0.3 * (0.2 + 0.4 * k), 10) for k in range(32)),  # 0.06 ... 3.78
        fixed={"scenario": "walk", "segments": 12, "leg_length": 3.0},
        grids=_grids(medium=(0, 2, 6, 10, 14, 18, 22, 26, 31), quick=(0, 2, 14, 31))),
    Experiment(
        name="climb", number=3, title="Climbing: pole incline x beta",
        axis="incline", axis_label="pole incline (deg)",
        values=tuple(3.0 * k for k in range(32)),                        # 0 ... 93
        fixed={"scenario": "climb", "segments": 12, "leg_length": 1.5, "trunk_mass": 0.3},
        grids=_grids(medium=(0, 5, 10, 15, 20, 25, 30, 31), quick=(0, 10, 20, 30))),
    Experiment(
        name="mixed", number=4, title="Mixed legs: front half 3, back half 1 (A+C, beta 3)",
        axis="body", axis_label="body", values=("mixed", "back", "front"),
        fixed={"scenario": "walk", "trunk_mass": 0.3}, variants=("A+C",), betas=(3.0,),
        bodies={"mixed": ({"segments": 2 * _HALF, "leg_length": list(_MIXED_LEGS)},
                          {"back": (0, _HALF), "front": (_HALF, 2 * _HALF)}),
                "back": ({"segments": _HALF, "leg_length": 1.0}, {"back": (0, _HALF)}),
                "front": ({"segments": _HALF, "leg_length": 3.0}, {"front": (0, _HALF)})},
        grids={"quick": Grid(axis=(0, 1, 2), beta=(0,), trials=1),
               "medium": Grid(axis=(0, 1, 2), beta=(0,), trials=3),
               "full": Grid(axis=(0, 1, 2), beta=(0,), trials=10)}),
)}


def get(name: str) -> Experiment:
    try:
        return EXPERIMENTS[name]
    except KeyError:
        raise KeyError(f"unknown experiment {name!r}; one of {', '.join(EXPERIMENTS)}") \
            from None
