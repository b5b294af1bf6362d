"""Probe: would friction between the trunk and the pole give the environment switch?

SPEC §3 makes the trunk <-> pole contact frictionless [impl] (worlds/pole.py gives the
trunk's and knees' geoms condim 1 and priority 1 on the pole). This probe, on the
compiled climbing model only (the runner and its defaults unchanged), gives those geoms
condim 3 and a friction coefficient, and runs the vertical pole at beta 2.5, legs 1.5,
over seeds, for a config with overrides (e.g. the soft trunk yaw under which A+C walks
retrograde on the plane). A measurement for a decision, not a model option.

    nice python calibration/probes/trunk_pole_friction.py --friction 0 0.7 \\
        --set physics.link_yaw_scale=0.35 --seeds 4
"""

from __future__ import annotations

import argparse
import json
from collections import Counter

import numpy as np

from probe_common import compiled, overrides, runs_on

from centipede import resolve, sim

VARIANTS = ("A+C", "C", "A")


def with_trunk_friction(m, mu: float):
    """A copy of the climbing model whose frictionless creature geoms (condim 1) take
    condim 3 and sliding friction ``mu``."""
    out = m.__copy__()
    trunk = out.geom_condim == 1
    out.geom_condim[trunk] = 3
    out.geom_friction[trunk, 0] = mu
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--friction", nargs="+", type=float, default=[0.0, 0.7])
    p.add_argument("--set", nargs="*", default=[], metavar="SECTION.FIELD=VALUE")
    p.add_argument("--seeds", type=int, default=4)
    a = p.parse_args(argv)
    base = overrides(a.set)
    for mu in a.friction:
        for variant in VARIANTS:
            cfgs = [resolve(base, seed=s, scenario="climb", incline=90.0, leg_length=1.5,
                            beta=2.5, variant=variant) for s in range(a.seeds)]
            m, lay = compiled(cfgs[0])
            with runs_on(with_trunk_friction(m, mu) if mu > 0 else m, lay):
                runs = [r.summary for r in sim.run_batch(cfgs, nthread=2, record="tail")]
            print(json.dumps({"set": a.set, "trunk_pole_friction": mu, "variant": variant,
                              "seeds": a.seeds,
                              "patterns": dict(Counter(s["pattern"] or s["status"]
                                                       for s in runs)),
                              "distance": round(float(np.mean([s["distance"] or 0
                                                               for s in runs])), 1)}),
                  flush=True)


if __name__ == "__main__":
    main()
