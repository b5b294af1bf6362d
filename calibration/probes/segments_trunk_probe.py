"""Probe: does the segments body's inter-segment stiffness decide its two walking misses
(A beta 0 leg 6 direct; A+C beta 2.5 leg 1.5 retrograde)?

Scales chosen directions of the six-way inter-segment springs (``table.inter_segment``'s
joint_k and joint_d) by a factor, runs the walking conditions over seeds, prints hits.
A probe, not a model option: it patches the table for the process.

    nice python calibration/probes/segments_trunk_probe.py --dirs yaw --scales 1 0.5 0.25
    nice python calibration/probes/segments_trunk_probe.py --config configs/segments-calibrated.toml \
        --dirs sway --scales 0.5 0.25 --conditions "A+C b2.5 L1.5 retrograde" \
        "climb A+C b2.5 peristaltic" "climb C b2.5 >= 3" "climb A b2.5" >> calibration/probes/segments_trunk_probe.jsonl

Without --config the body has the table's physics (the segments body's defaults when the
first rows of segments_trunk_probe.jsonl were measured); a row names its config when it
had one.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter

import numpy as np

from centipede import load_toml, measures, resolve, sim
from centipede.config import TABLE_PHYSICS
from centipede.creature import table

COLUMN = {"slide": 0, "sway": 1, "heave": 2, "roll": 3, "pitch": 4, "yaw": 5}
CLIMB = dict(scenario="climb", incline=90.0, leg_length=1.5, beta=2.5)
CONDITIONS = {         # run parameters and the rule of a hit (measures.shows)
    "A b0 L6 direct": (dict(variant="A", beta=0.0, leg_length=6.0), "pattern:direct"),
    "A+C b2.5 L1.5 retrograde": (dict(variant="A+C", beta=2.5, leg_length=1.5),
                                 "pattern:retrograde"),
    "A b2 L3 retrograde": (dict(variant="A", beta=2.0, leg_length=3.0), "pattern:retrograde"),
    "climb C b2.5 >= 3": (dict(CLIMB, variant="C"), "climb>=3"),
    # the environment switch's climbing half, and A's climb (C must out-climb it)
    "climb A+C b2.5 peristaltic": (dict(CLIMB, variant="A+C"), "pattern:in_phase|peristaltic"),
    "climb A b2.5": (dict(CLIMB, variant="A"), "climb>=3"),
}


def patched(dirs, scale):
    orig = table.inter_segment

    def f(body):
        s = orig(body)
        for d in dirs:
            s.joint_k[COLUMN[d]] *= scale
            s.joint_d[COLUMN[d]] *= scale
        return s
    return f


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--dirs", nargs="+", default=["yaw"], choices=tuple(COLUMN))
    p.add_argument("--scales", nargs="+", type=float, default=[1.0, 0.5, 0.25])
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--conditions", nargs="+", default=list(CONDITIONS))
    p.add_argument("--nthread", type=int, default=1)
    p.add_argument("--config", help="base config TOML (default: the table's physics)")
    a = p.parse_args(argv)
    base = load_toml(a.config) if a.config else \
        {"body": {"model": "segments"}, "physics": dict(TABLE_PHYSICS)}
    orig = table.inter_segment
    for scale in a.scales:
        table.inter_segment = patched(a.dirs, scale)
        sim._compiled.cache_clear()
        for name in a.conditions:
            over, rule = CONDITIONS[name]
            cfgs = [resolve(base, seed=s, duration=100.0, **over) for s in range(a.seeds)]
            runs = [r.summary for r in sim.run_batch(cfgs, nthread=a.nthread, record="tail")]
            hits = sum(measures.shows(rule, s) for s in runs)
            pats = Counter(s["pattern"] or s["status"] for s in runs)
            extra = {"config": a.config} if a.config else {}
            print(json.dumps({**extra, "dirs": a.dirs, "scale": scale, "condition": name,
                              "hits": hits, "seeds": a.seeds, "patterns": dict(pats),
                              "distance": round(float(np.mean([s["distance"] or 0
                                                               for s in runs])), 1)}),
                  flush=True)
    table.inter_segment = orig


if __name__ == "__main__":
    main()
