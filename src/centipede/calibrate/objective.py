"""The robust objective: how well a setting meets the targets, nominally and perturbed.

For every target t (weight w_t) and every physics p (``nominal`` and each perturbation),
the evaluators give ``holds`` h(t,p) in {0, 1} and ``support`` s(t,p) in [0, 1] (the share
of seeds that meet the target's tests; for a finding, the share of single-seed grids on
which it holds). Then

    m(t,p)   = (h(t,p) + s(t,p)) / 2
    score(t) = nw * m(t, nominal) + (1 - nw) * mean over perturbations p of m(t,p)
    score    = sum_t w_t score(t) / sum_t w_t                   (in [0, 1])

with nw = ``nominal_weight`` (0.5). A target held by 5 of 5 seeds under every physics
scores 1; one held by 3 of 5 seeds nominally that falls to 2 of 5 when the solver is
tightened or the step halved scores 0.5 * 0.8 + 0.5 * 0.2 = 0.5 (a knife edge), and one
that never holds scores at most half its seed share. ``holds`` (the weighted share of
targets met on the nominal physics) and ``robust`` (met under every physics) are
reported beside the score. See docs/calibration-tool.md.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from ..config import RunConfig, resolve
from .space import Space, flatten, nest
from .targets import Condition, Finding, Targets

# physics -> (description, the changed physics fields given the setting's Physics)
PERTURBATIONS: dict[str, tuple[str, Callable]] = {
    "nominal": ("the setting as it is", lambda ph: {}),
    "solver": ("solver iterations x2 and tolerance /10",
               lambda ph: {"iterations": min(1000, 2 * ph.iterations),
                           "tolerance": ph.tolerance / 10}),
    "timestep": ("physics timestep halved (twice the substeps per control step)",
                 lambda ph: {"timestep": ph.timestep / 2}),
}


@dataclass(frozen=True)
class Outcome:
    """A target under one physics: whether it holds, its support in [0, 1], and the
    numbers it rests on."""

    holds: bool
    support: float
    detail: str = ""

    @property
    def merit(self) -> float:
        return 0.5 * (float(self.holds) + self.support)

    def to_dict(self) -> dict:
        return {"holds": self.holds, "support": self.support, "detail": self.detail}


@dataclass(frozen=True)
class Score:
    score: float
    holds: float
    robust: float
    per_target: Mapping[str, float]


def score(targets: Targets, outcomes: Mapping[str, Mapping[str, Outcome]]) -> Score:
    """The objective (module docstring) from every target's outcome under every physics:
    ``outcomes[target name][physics]``."""
    nw = targets.nominal_weight
    per, total_w, sum_s, sum_h, sum_r = {}, 0.0, 0.0, 0.0, 0.0
    for t in targets.targets:
        o = outcomes[t.name]
        nom = o["nominal"].merit
        pert = [o[p].merit for p in targets.perturbations]
        s = nom if not pert else nw * nom + (1 - nw) * sum(pert) / len(pert)
        per[t.name] = s
        total_w += t.weight
        sum_s += t.weight * s
        sum_h += t.weight * o["nominal"].holds
        sum_r += t.weight * all(o[p].holds for p in targets.physics)
    return Score(sum_s / total_w, sum_h / total_w, sum_r / total_w, per)


# --- conditions -----------------------------------------------------------------------

def _mean(xs: Sequence[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def _distances(runs: Sequence[Mapping | None]) -> list[float | None]:
    """Per seed: the distance of a stable run (ok, or fell: measured when it fell)."""
    return [s["distance"] if s and s["status"] in ("ok", "fell") and
            s.get("distance") is not None else None for s in runs]


def _tally(runs: Sequence[Mapping | None]) -> str:
    from collections import Counter
    cnt = Counter((s["pattern"] or s["status"]) if s and s["status"] == "ok" else
                  (s["status"] if s else "failed") for s in runs)
    return ", ".join(f"{k} {v}" for k, v in cnt.most_common())


def condition_outcome(cond: Condition, runs: Sequence[Mapping | None],
                      other: Sequence[Mapping | None] | None = None) -> Outcome:
    """Evaluate a condition from its runs' summaries (one per seed, None = failed);
    ``other``: the runs of the condition named by ``farther_than``."""
    n = len(runs)
    tests: list[tuple[bool, float]] = []
    dist = _distances(runs)
    got = [d for d in dist if d is not None]
    mean = _mean(got)
    notes = [_tally(runs)]
    if cond.patterns:
        hits = sum(bool(s and s["status"] == "ok" and s.get("pattern") in cond.patterns)
                   for s in runs)
        share = hits / n
        ok = share >= cond.pattern_share if cond.pattern_share else share > 0.5
        tests.append((ok, share))
        notes.append(f"{hits}/{n} {'/'.join(cond.patterns)}")
    if cond.distance_min is not None:
        tests.append((mean is not None and mean >= cond.distance_min,
                      sum(d >= cond.distance_min for d in got) / n))
    if cond.distance_max is not None:
        tests.append((mean is not None and mean <= cond.distance_max,
                      sum(d <= cond.distance_max for d in got) / n))
    if mean is not None:
        notes.append(f"mean distance {mean:.2f}")
    if cond.farther_than is not None:
        odist = _distances(other or [])
        ogot = [d for d in odist if d is not None]
        omean = _mean(ogot)
        pairs = [(a, b) for a, b in zip(dist, odist) if a is not None and b is not None]
        tests.append((mean is not None and omean is not None and mean > omean,
                      sum(a > b for a, b in pairs) / n))
        notes.append(f"{cond.farther_than}: " + (f"{omean:.2f}" if omean is not None
                                                 else "no distance"))
    if cond.all_ok:
        oks = sum(bool(s and s["status"] == "ok") for s in runs)
        tests.append((oks == n, oks / n))
    return Outcome(all(h for h, _ in tests), sum(s for _, s in tests) / len(tests),
                   "; ".join(notes))


# --- findings -------------------------------------------------------------------------

def _finding_fn(fid: str):
    from ..sweep.report import FINDINGS
    return next(f[4] for f in FINDINGS if f[0] == fid)


def _loaded(datasets: Mapping[str, Any]):
    """A report ``Data`` over datasets in memory (no store); it caches its condition
    tables, so build one per set of datasets and share it between findings."""
    from ..sweep.report import Data

    class Loaded(Data):
        def __init__(self, ds):
            self.store = None
            self.held = set(ds)
            self._ds = dict(ds)
    return Loaded(datasets)


class Views:
    """The grids of one physics, pooled and one trial (seed) at a time, or any subset of
    the trials, as report Data."""

    def __init__(self, datasets: Mapping[str, Any]):
        self.datasets = dict(datasets)
        self.trials = min((ds.sizes["trial"] for ds in datasets.values()), default=0)
        self._cache: dict = {}

    def get(self, experiments: Sequence[str], trial: int | Sequence[int] | None):
        """The experiments' grids on all trials pooled (None), one trial, or several."""
        sel = None if trial is None else (trial,) if isinstance(trial, int) else tuple(trial)
        key = (tuple(experiments), sel)
        if key not in self._cache:
            need = {e: self.datasets[e] for e in experiments}
            if sel is not None:
                need = {e: ds.isel(trial=list(sel)) for e, ds in need.items()}
            self._cache[key] = _loaded(need)
        return self._cache[key]


def _judge(fid: str, d) -> tuple[bool | None, str]:
    from ..sweep.report import NA
    try:
        holds, numbers = _finding_fn(fid)(d)
    except NA as why:
        return None, f"n/a: {why}"
    return bool(holds), numbers


def finding_outcome(target: Finding, datasets: Mapping[str, Any] | Views) -> Outcome:
    """Evaluate a finding on its grid(s) (``datasets``: experiment -> xarray.Dataset, or
    shared ``Views``): it holds if the report's evaluator says so on all trials pooled;
    its support is the share of single-trial grids (one seed each) on which it holds."""
    views = datasets if isinstance(datasets, Views) else Views(
        {e: datasets[e] for e in target.experiments})
    exps = target.experiments
    holds, numbers = _judge(target.finding, views.get(exps, None))
    trials = min(views.datasets[e].sizes["trial"] for e in exps)
    per = [_judge(target.finding, views.get(exps, k))[0] for k in range(trials)]
    support = sum(p is True for p in per) / trials
    return Outcome(holds is True, support,
                   f"{numbers} (single seeds: {sum(p is True for p in per)}/{trials})")


# --- planning and evaluating a setting ------------------------------------------------

def conflicts(space: Space, targets: Targets) -> list[tuple[str, str]]:
    """(parameter, target) pairs where a target sets a parameter the space searches or
    fixes: the target would silently override it."""
    from ..config import FLAT
    from ..sweep.experiments import EXPERIMENTS
    mine = set(space.names) | set(space.fixed)
    out = []
    for t in targets.conditions:
        out += [(k, t.name) for k in t.config if k in mine]
        out += [(k, t.name) for k in ("sim.seed", "sim.duration") if k in mine]
    for name in targets.experiments():
        exp = EXPERIMENTS[name]
        keys = set(exp.fixed) | {"variant", "beta", "duration", "seed"}
        if not exp.bodies:
            keys.add(exp.axis)
        dotted = {".".join(FLAT[k]) for k in keys if k in FLAT}
        out += [(k, f"the {name} grid") for k in sorted(dotted & mine)]
    return out


def perturbed(cfg: RunConfig, physics: str) -> dict:
    """The physics fields a perturbation changes, for a resolved config."""
    return PERTURBATIONS[physics][1](cfg.physics)


@dataclass
class Plan:
    """Every run one setting needs: unique configs, and where each target finds its."""

    configs: dict[str, RunConfig] = field(default_factory=dict)
    conditions: dict[tuple[str, str], list[str]] = field(default_factory=dict)
    grids: dict[tuple[str, str], tuple[Any, list]] = field(default_factory=dict)

    def add(self, cfg: RunConfig) -> str:
        k = cfg.key()
        self.configs.setdefault(k, cfg)
        return k


def plan(space: Space, targets: Targets, values: Mapping[str, Any]) -> Plan:
    """The runs that evaluate the setting ``values`` (parameter -> value) on ``targets``."""
    from ..sweep.experiments import EXPERIMENTS
    setting = space.setting(values)
    base = resolve(setting)
    out = Plan()
    for physics in targets.physics:
        pert = perturbed(base, physics)
        for c in targets.conditions:
            over = nest({**flatten(setting), **c.config, "sim.duration": c.duration})
            keys = []
            for seed in c.seeds:
                cfg = resolve(over, seed=seed)
                if pert:
                    cfg = cfg.replace(physics=perturbed(cfg, physics))
                keys.append(out.add(cfg))
            out.conditions[(c.name, physics)] = keys
        g = targets.grid
        for name in targets.experiments():
            gbase = nest({**flatten(setting), **{f"physics.{k}": v for k, v in pert.items()}})
            spec = EXPERIMENTS[name].spec(g.grid, variants=g.variants, trials=g.trials,
                                          duration=g.duration, base=gbase)
            runs = spec.runs()
            for r in runs:
                out.add(r.config)
            out.grids[(name, physics)] = (spec, runs)
    return out


@dataclass
class Evaluation:
    """What one setting scored, target by target and physics by physics."""

    score: float
    holds: float
    robust: float
    per_target: dict[str, float]
    outcomes: dict[str, dict[str, Outcome]]
    runs: int
    wall_s: float

    def to_dict(self) -> dict:
        return {"score": self.score, "holds": self.holds, "robust": self.robust,
                "runs": self.runs, "wall_s": self.wall_s,
                "targets": {t: {"score": self.per_target[t],
                                **{p: o.to_dict() for p, o in by.items()}}
                            for t, by in self.outcomes.items()}}


def judge(targets: Targets, p: Plan, summaries: Mapping[str, Mapping | None]
          ) -> dict[str, dict[str, Outcome]]:
    """Every target's outcome under every physics from the runs' summaries."""
    from ..sweep import data
    out: dict[str, dict[str, Outcome]] = {t.name: {} for t in targets.targets}
    for physics in targets.physics:
        datasets = {}
        for name in targets.experiments():
            spec, runs = p.grids[(name, physics)]
            rows = []
            for r in runs:
                s = summaries.get(r.key)
                rows.append({"variant": r.variant, "beta": r.beta, "value": r.value,
                             "trial": r.trial, "key": r.key,
                             "status": s["status"] if s else "failed", "attempts": 1,
                             "summary": s})
            datasets[name] = data.dataset(spec, rows)
        views = Views(datasets)
        for t in targets.targets:
            if isinstance(t, Condition):
                runs = [summaries.get(k) for k in p.conditions[(t.name, physics)]]
                other = ([summaries.get(k) for k in p.conditions[(t.farther_than, physics)]]
                         if t.farther_than else None)
                out[t.name][physics] = condition_outcome(t, runs, other)
            else:
                out[t.name][physics] = finding_outcome(t, views)
    return out


def evaluate(space: Space, targets: Targets, values: Mapping[str, Any], *, store,
             pool=None, workers: int | None = None, dask=None, chunk: int | None = None,
             progress: bool = False, command: str | None = None) -> Evaluation:
    """Run (or read from ``store``) every run of the setting and score it."""
    from ..sweep import engine
    t0 = time.perf_counter()
    p = plan(space, targets, values)
    summaries = engine.run_configs(list(p.configs.values()), store=store, pool=pool,
                                   workers=workers, dask=dask, chunk=chunk,
                                   progress=progress, desc="  runs of this trial",
                                   label="calibrate", command=command, bar_position=1)
    outcomes = judge(targets, p, summaries)
    s = score(targets, outcomes)
    return Evaluation(s.score, s.holds, s.robust, dict(s.per_target), outcomes,
                      len(p.configs), time.perf_counter() - t0)
