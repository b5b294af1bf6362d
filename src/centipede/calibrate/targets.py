"""Targets as data: what a calibrated setting must reproduce, and how robustly.

A targets file (TOML)::

    [objective]
    seeds = 5                          # or a list [0, 1, 2, 3, 4]; default for conditions
    duration = 100.0                   # simulated seconds per run (default for all targets)
    perturbations = ["solver", "timestep"]   # physics the setting must also hold under
    nominal_weight = 0.5               # share of a target's score from the nominal physics

    [grid]                             # the small grid the findings are evaluated on
    grid = "quick"                     # quick | medium | full (sweep grids)
    trials = 5                         # seeds 0 .. trials-1 per grid cell

    [[target]]                         # a phenomenon condition
    name = "A-beta2-leg3-retrograde"
    weight = 2
    config = { variant = "A", beta = 2.0, leg_length = 3.0 }   # resolve() keywords or dotted
    patterns = ["retrograde_low", "retrograde_high"]           # accepted (majority of seeds)
    distance_min = 24.0                # mean distance test(s); also distance_max
    farther_than = "A-beta2-climb"     # mean distance above another condition's
    all_ok = true                      # every seed ends ok (no fall, not unstable)

    [[target]]                         # a finding of the reproduction report
    finding = "1.4"                    # an id of centipede.sweep.report.FINDINGS
    weight = 1

Each target is evaluated on the nominal physics and on each perturbation (see
``objective``); errors are one-line :class:`~centipede.config.ConfigError`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..classify import PATTERNS
from ..config import FLAT, ConfigError
from .space import _check_values, check_keys, field_default, flatten, read_toml

TOP_KEYS = ("objective", "grid", "target")
OBJECTIVE_KEYS = ("seeds", "duration", "perturbations", "nominal_weight")
GRID_KEYS = ("grid", "trials", "variants", "duration")
CONDITION_KEYS = ("name", "weight", "config", "seeds", "duration", "patterns",
                  "pattern_share", "distance_min", "distance_max", "farther_than", "all_ok")
FINDING_KEYS = ("name", "weight", "finding")
MAX_SEEDS = 1000


def _perturbations():
    from .objective import PERTURBATIONS
    return PERTURBATIONS


@dataclass(frozen=True)
class Condition:
    """A phenomenon condition: one config run over seeds, and the tests it must pass.

    config: dotted overrides of the condition (variant, beta, leg length, scenario, ...),
    applied over the setting being scored. patterns: accepted gait patterns, held when
    more than half of the seeds show one (at least ``pattern_share`` of them if set).
    distance_min / distance_max: bounds on the mean distance over stable runs.
    farther_than: another condition whose mean distance this one must exceed.
    all_ok: every seed must end ``ok``."""

    name: str
    weight: float
    config: Mapping[str, Any]
    seeds: tuple[int, ...]
    duration: float
    patterns: tuple[str, ...] | None = None
    pattern_share: float | None = None
    distance_min: float | None = None
    distance_max: float | None = None
    farther_than: str | None = None
    all_ok: bool = False

    kind = "condition"

    def describe(self) -> str:
        cfg = ", ".join(f"{k.split('.')[-1]} {v}" for k, v in self.config.items())
        tests = []
        if self.patterns:
            share = (f"≥ {self.pattern_share:.0%}" if self.pattern_share else "majority")
            tests.append(f"{' / '.join(self.patterns)} ({share} of seeds)")
        if self.distance_min is not None:
            tests.append(f"mean distance ≥ {self.distance_min:g}")
        if self.distance_max is not None:
            tests.append(f"mean distance ≤ {self.distance_max:g}")
        if self.farther_than:
            tests.append(f"farther than {self.farther_than}")
        if self.all_ok:
            tests.append("every seed ok")
        return (f"{cfg}; seeds {_seeds_text(self.seeds)}, {self.duration:g} s: "
                + "; ".join(tests))

    def to_dict(self) -> dict:
        return {"kind": self.kind, "name": self.name, "weight": self.weight,
                "what": self.describe(), "config": dict(self.config), "seeds": list(self.seeds),
                "duration": self.duration, "patterns": self.patterns,
                "pattern_share": self.pattern_share, "distance_min": self.distance_min,
                "distance_max": self.distance_max, "farther_than": self.farther_than,
                "all_ok": self.all_ok}


@dataclass(frozen=True)
class Finding:
    """A finding of SPEC §8, evaluated by ``centipede.sweep.report`` on the small grid."""

    name: str
    weight: float
    finding: str
    experiments: tuple[str, ...]
    claim: str

    kind = "finding"

    def describe(self) -> str:
        return f"finding {self.finding}: {self.claim}"

    def to_dict(self) -> dict:
        return {"kind": self.kind, "name": self.name, "weight": self.weight,
                "what": self.describe(), "finding": self.finding}


@dataclass(frozen=True)
class FindingGrid:
    """The grid finding targets are evaluated on (a sweep grid of each experiment)."""

    grid: str = "quick"
    trials: int = 5
    variants: tuple[str, ...] | None = None
    duration: float = 100.0


@dataclass(frozen=True)
class Targets:
    targets: tuple[Condition | Finding, ...]
    perturbations: tuple[str, ...] = ("solver", "timestep")
    nominal_weight: float = 0.5
    grid: FindingGrid = field(default_factory=FindingGrid)
    path: str = ""

    @property
    def conditions(self) -> tuple[Condition, ...]:
        return tuple(t for t in self.targets if isinstance(t, Condition))

    @property
    def findings(self) -> tuple[Finding, ...]:
        return tuple(t for t in self.targets if isinstance(t, Finding))

    @property
    def physics(self) -> tuple[str, ...]:
        """The physics every target is evaluated under: nominal first."""
        return ("nominal",) + self.perturbations

    def experiments(self) -> tuple[str, ...]:
        """Sweep experiments the finding targets need, in registry order."""
        from ..sweep.experiments import EXPERIMENTS
        need = {e for f in self.findings for e in f.experiments}
        return tuple(e for e in EXPERIMENTS if e in need)

    def to_dict(self) -> dict:
        g = self.grid
        return {"targets": [t.to_dict() for t in self.targets],
                "perturbations": list(self.perturbations),
                "nominal_weight": self.nominal_weight,
                "grid": {"grid": g.grid, "trials": g.trials,
                         "variants": list(g.variants) if g.variants else None,
                         "duration": g.duration} if self.findings else None}

    def fingerprint(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True, default=str)


def _seeds_text(seeds) -> str:
    s = list(seeds)
    return f"{s[0]}–{s[-1]}" if s == list(range(s[0], s[0] + len(s))) and len(s) > 2 \
        else ", ".join(map(str, s))


def _number(label: str, v: Any, lo: float, hi: float, *, lo_open: bool = False) -> float:
    ok = not isinstance(v, bool) and isinstance(v, (int, float)) and \
        (lo < v if lo_open else lo <= v) and v <= hi
    if not ok:
        rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
        raise ConfigError(label, f"must be a number in {rng}, got {v!r}")
    return float(v)


def _seeds(label: str, v: Any) -> tuple[int, ...]:
    if isinstance(v, int) and not isinstance(v, bool):
        if not 1 <= v <= MAX_SEEDS:
            raise ConfigError(label, f"must be a count in [1, {MAX_SEEDS}] or a list of "
                              f"seeds, got {v!r}")
        return tuple(range(v))
    if isinstance(v, list) and v and len(v) <= MAX_SEEDS and all(
            isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in v) \
            and len(set(v)) == len(v):
        return tuple(v)
    raise ConfigError(label, f"must be a count in [1, {MAX_SEEDS}] or a list of distinct "
                      f"integers >= 0, got {v!r}")


def _condition_config(label: str, cfg: Any) -> dict[str, Any]:
    """A condition's overrides as dotted names (flat resolve() keywords translated)."""
    if not isinstance(cfg, Mapping):
        raise ConfigError(label, f"must be a table of parameters, got {cfg!r}")
    out = {}
    for k, v in flatten(cfg).items():
        if k in FLAT:
            sec, name = FLAT[k]
            k = f"{sec}.{name}"
        else:
            field_default(k, f"{label}.")
        if k in ("sim.seed", "sim.duration"):
            raise ConfigError(f"{label}.{k}", "is set by the target's seeds / duration")
        out[k] = v
    _check_values(out, f"{label}: ")
    return out


def _finding(label: str, t: Mapping, weight: float) -> Finding:
    from ..sweep.report import FINDINGS
    ids = {f[0]: f for f in FINDINGS}
    fid = t["finding"]
    fid = str(fid) if not isinstance(fid, bool) else fid
    if fid not in ids:
        raise ConfigError(f"{label}.finding", f"must be one of {', '.join(ids)}; got "
                          f"{t['finding']!r}")
    _, exp, claim, _, _ = ids[fid]
    # 3.10 compares walking and climbing
    exps = ("leg-length", "climb") if fid == "3.10" else (exp,)
    return Finding(str(t.get("name", f"finding-{fid}")), weight, fid, exps, claim)


def parse_targets(data: Mapping[str, Any], *, path: str = "") -> Targets:
    """A :class:`Targets` from a TOML mapping; ``path`` names the file in errors."""
    where = f"{path}: " if path else ""
    check_keys(where, data, TOP_KEYS)
    obj = data.get("objective", {})
    if not isinstance(obj, Mapping):
        raise ConfigError(f"{where}objective", "must be a table")
    check_keys(f"{where}objective.", obj, OBJECTIVE_KEYS)
    seeds = _seeds(f"{where}objective.seeds", obj.get("seeds", 5))
    duration = _number(f"{where}objective.duration", obj.get("duration", 100.0), 0.02, 1e4)
    known = _perturbations()
    pert = obj.get("perturbations", ["solver", "timestep"])
    if not isinstance(pert, list) or any(p not in known or p == "nominal" for p in pert) \
            or len(set(pert)) != len(pert):
        raise ConfigError(f"{where}objective.perturbations", f"must be a list of distinct "
                          f"names from {', '.join(k for k in known if k != 'nominal')}; "
                          f"got {pert!r}")
    nominal_weight = _number(f"{where}objective.nominal_weight",
                             obj.get("nominal_weight", 0.5), 0, 1)
    if not pert and nominal_weight != 1.0:
        nominal_weight = 1.0
    g = data.get("grid", {})
    if not isinstance(g, Mapping):
        raise ConfigError(f"{where}grid", "must be a table")
    check_keys(f"{where}grid.", g, GRID_KEYS)
    from ..config import VARIANTS
    from ..sweep.experiments import GRIDS, MAX_TRIALS
    if g.get("grid", "quick") not in GRIDS:
        raise ConfigError(f"{where}grid.grid", f"must be one of {', '.join(GRIDS)}; got "
                          f"{g.get('grid')!r}")
    trials = g.get("trials", len(seeds))
    if isinstance(trials, bool) or not isinstance(trials, int) or not 1 <= trials <= MAX_TRIALS:
        raise ConfigError(f"{where}grid.trials", f"must be an integer in [1, {MAX_TRIALS}], "
                          f"got {trials!r}")
    variants = g.get("variants")
    if variants is not None and (not isinstance(variants, list) or not variants or
                                 any(v not in VARIANTS for v in variants) or
                                 len(set(variants)) != len(variants)):
        raise ConfigError(f"{where}grid.variants", f"must be a list of distinct "
                          f"{', '.join(VARIANTS)}; got {variants!r}")
    grid = FindingGrid(g.get("grid", "quick"), trials,
                       tuple(variants) if variants else None,
                       _number(f"{where}grid.duration", g.get("duration", duration), 0.02, 1e4))

    raw = data.get("target")
    if not isinstance(raw, list) or not raw or not all(isinstance(t, Mapping) for t in raw):
        raise ConfigError(f"{where}target", "needs at least one [[target]] table")
    targets: list = []
    for i, t in enumerate(raw):
        label = f"{where}target[{i}]"
        weight = _number(f"{label}.weight", t.get("weight", 1.0), 0, 1e6, lo_open=True)
        if "finding" in t:
            check_keys(f"{label}.", t, FINDING_KEYS)
            targets.append(_finding(label, t, weight))
            continue
        check_keys(f"{label}.", t, CONDITION_KEYS)
        if "name" not in t or not isinstance(t["name"], str) or not t["name"].strip():
            raise ConfigError(f"{label}.name", "a condition needs a name (a non-empty string)")
        cfg = _condition_config(f"{label}.config", t.get("config", {}))
        pats = t.get("patterns")
        if pats is not None and (not isinstance(pats, list) or not pats or
                                 any(p not in PATTERNS for p in pats)):
            raise ConfigError(f"{label}.patterns", f"must be a non-empty list from "
                              f"{', '.join(PATTERNS)}; got {pats!r}")
        share = t.get("pattern_share")
        if share is not None:
            share = _number(f"{label}.pattern_share", share, 0, 1, lo_open=True)
            if pats is None:
                raise ConfigError(f"{label}.pattern_share", "needs patterns")
        dmin = t.get("distance_min")
        dmax = t.get("distance_max")
        dmin = None if dmin is None else _number(f"{label}.distance_min", dmin, -1e6, 1e6)
        dmax = None if dmax is None else _number(f"{label}.distance_max", dmax, -1e6, 1e6)
        all_ok = t.get("all_ok", False)
        if not isinstance(all_ok, bool):
            raise ConfigError(f"{label}.all_ok", f"must be true or false, got {all_ok!r}")
        farther = t.get("farther_than")
        if farther is not None and not isinstance(farther, str):
            raise ConfigError(f"{label}.farther_than", f"must be a condition's name, got "
                              f"{farther!r}")
        if pats is None and dmin is None and dmax is None and farther is None and not all_ok:
            raise ConfigError(label, "a condition needs a test: patterns, distance_min, "
                              "distance_max, farther_than or all_ok")
        targets.append(Condition(
            t["name"], weight, cfg,
            _seeds(f"{label}.seeds", t["seeds"]) if "seeds" in t else seeds,
            _number(f"{label}.duration", t.get("duration", duration), 0.02, 1e4),
            tuple(pats) if pats else None, share, dmin, dmax, farther, all_ok))
    names = [t.name for t in targets]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ConfigError(f"{where}target", f"two targets are named {dup[0]!r}")
    conds = {t.name for t in targets if isinstance(t, Condition)}
    for i, t in enumerate(targets):
        if isinstance(t, Condition) and t.farther_than is not None:
            if t.farther_than not in conds or t.farther_than == t.name:
                raise ConfigError(f"{where}target[{i}].farther_than", f"must name another "
                                  f"condition target; got {t.farther_than!r}")
    return Targets(tuple(targets), tuple(pert), nominal_weight, grid, path)


def load_targets(path: str | Path) -> Targets:
    """Read and validate a targets file."""
    return parse_targets(read_toml(path, "--targets"), path=str(path))
