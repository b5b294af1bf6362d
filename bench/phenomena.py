"""Counts over seeds of the walking phenomena the test suite checks, for one installed
MuJoCo: the figures to record when the physics engine's version changes.

    python bench/phenomena.py --seeds 10 [--config FILE.toml] [--set walk|climb|all] [--json]

Each condition prints how many of the seeds show the accepted pattern, the pattern counts
and the mean distance; also the perturbed physics (solver iterations x2 with tolerance /10;
the physics timestep halved) with --perturb. Each condition, once counted, is also
reported on stderr with the time so far.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter

import mujoco
import numpy as np

from centipede import load_toml, measures, resolve, sim

# (name, flat overrides, what makes a run a hit: a measures.shows rule) -- the walking
# conditions of tests/test_phenomena.py
CONDITIONS = [
    ("A b2 L3 retrograde", dict(variant="A", beta=2.0, leg_length=3.0), "pattern:retrograde"),
    ("A b0 L6 direct", dict(variant="A", beta=0.0, leg_length=6.0), "pattern:direct"),
    ("C b2 L3 in-phase", dict(variant="C", beta=2.0, leg_length=3.0),
     "pattern:in_phase|peristaltic"),
    ("A+C b3 L8 in-phase", dict(variant="A+C", beta=3.0, leg_length=8.0),
     "pattern:in_phase|peristaltic"),
    ("A+C b2.5 L1.5 retrograde", dict(variant="A+C", beta=2.5, leg_length=1.5),
     "pattern:retrograde"),
]
# the climbing ones (vertical pole, leg 1.5)
POLE = dict(scenario="climb", incline=90.0, leg_length=1.5)
CLIMBING = [
    ("climb A+C b2.5 in-phase", dict(POLE, variant="A+C", beta=2.5),
     "pattern:in_phase|peristaltic"),
    ("climb C b2.5 >= 3", dict(POLE, variant="C", beta=2.5), "climb>=3"),
    ("climb A b2.5", dict(POLE, variant="A", beta=2.5), "held"),
    ("climb A b0 < 1", dict(POLE, variant="A", beta=0.0), "climb<1"),
    ("climb C b0 < 1", dict(POLE, variant="C", beta=0.0), "climb<1"),
    ("climb A+C b0 < 1", dict(POLE, variant="A+C", beta=0.0), "climb<1"),
]
SETS = {"walk": CONDITIONS, "climb": CLIMBING, "all": CONDITIONS + CLIMBING}


PERTURBATIONS = ("nominal", "solver x2, tol /10", "timestep / 2")


def _perturbed(base: dict, name: str) -> dict:
    cfg = resolve(base)
    phys = dict(base.get("physics", {}))
    if name == "solver x2, tol /10":
        phys.update(iterations=2 * cfg.physics.iterations,
                    tolerance=cfg.physics.tolerance / 10)
    elif name == "timestep / 2":
        phys.update(timestep=cfg.physics.timestep / 2)
    return {**base, "physics": phys}


def count(base: dict, seeds: int, conditions=CONDITIONS, nthread: int = 2,
          label: str = "nominal") -> list[dict]:
    rows = []
    t0 = time.perf_counter()
    for name, over, ok in conditions:
        cfgs = [resolve(base, seed=s, **over) for s in range(seeds)]
        runs = [r.summary for r in sim.run_batch(cfgs, nthread=nthread, record="tail")]
        pats = [s["pattern"] or s["status"] for s in runs]
        rows.append({"condition": name, "hits": sum(measures.shows(ok, s) for s in runs),
                     "seeds": seeds, "patterns": dict(Counter(pats)),
                     # unstable runs have no distance: 0, as the scorecard counts them
                     "distance": round(float(np.mean([s["distance"] or 0.0
                                                      for s in runs])), 1)})
        # progress on stderr (stdout stays the report or the JSON): a long run shows
        # where it is
        print(f"[{label}] {name}: {rows[-1]['hits']}/{seeds} "
              f"({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--config", help="base config TOML")
    p.add_argument("--perturb", action="store_true", help="also the perturbed physics")
    p.add_argument("--set", choices=tuple(SETS), default="walk",
                   help="which phenomena: the walking ones (default), climbing, or all")
    p.add_argument("--nthread", type=int, default=2)
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    base = load_toml(a.config) if a.config else {}
    out = {"mujoco": mujoco.__version__, "seeds": a.seeds, "results": {}}
    for pert in (PERTURBATIONS if a.perturb else ["nominal"]):
        out["results"][pert] = count(_perturbed(base, pert), a.seeds, SETS[a.set],
                                     a.nthread, pert)
    if a.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"mujoco {out['mujoco']}, seeds 0-{a.seeds - 1}")
    for pert, rows in out["results"].items():
        print(f"## {pert}")
        for r in rows:
            print(f"  {r['condition']:26s} {r['hits']:2d}/{r['seeds']}  "
                  f"{r['patterns']}  distance {r['distance']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
