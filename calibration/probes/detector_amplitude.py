"""Probe: how large the two detectors' signals are on the plane and on the pole.

The environment switch (A+C at beta 2.5 with legs 1.5: retrograde walking, peristaltic
climbing) needs the angle detector A_i (right minus left actuator lengths, SPEC §4) to
win on the plane and the contraction detector C_i (behind minus front) on the pole. This
prints, per setting and environment, over seeds: the std of A_i and C_i over the last
10 s (all segments), the mean tanh(gamma N) of the feet in contact (the contraction the
feet command), the share of feet in contact and the gaits (rows from before the
share was printed lack it).

    nice python calibration/probes/detector_amplitude.py --seeds 4 \\
        [--config FILE.toml] [--set physics.link_yaw_scale=0.35 ...] [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from probe_common import base

from centipede import controller, resolve, sim

CONDITIONS = {
    "walk": dict(variant="A+C", beta=2.5, leg_length=1.5),
    "climb": dict(variant="A+C", beta=2.5, leg_length=1.5, scenario="climb", incline=90.0),
}


def detectors(ts: dict, cfg, last: int = 500) -> tuple[float, float, float]:
    """(std of A_i, std of C_i, mean tanh(gamma N) in contact) over the last steps, the
    detectors as the controller computes them (controller.detectors, each recorded step
    one batch row)."""
    length = np.stack([ts["actuator_length_left"], ts["actuator_length_right"]], -1)[-last:]
    p = np.repeat(controller.params([cfg]), len(length), axis=0)
    a, c = controller.detectors(np.ascontiguousarray(length), p)
    f = np.hstack([ts["foot_force_left"], ts["foot_force_right"]])[-last:]
    pressed = f[f > 0]
    return (float(a.std()), float(c.std()),
            float(np.tanh(cfg.controller.gamma * pressed).mean()) if pressed.size else 0.0)


def main(argv=None) -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", type=int, default=4)
    p.add_argument("--config", help="base config TOML (default: the defaults)")
    p.add_argument("--set", nargs="*", default=[], metavar="SECTION.FIELD=VALUE",
                   help="overrides on top (numbers or true/false), e.g. "
                   "physics.link_yaw_scale=0.35 controller.hold_force=true")
    p.add_argument("--nthread", type=int, default=2)
    a = p.parse_args(argv)
    tables = base(a.config, a.set)
    for name, kw in CONDITIONS.items():
        cfgs = [resolve(tables, seed=s, **kw) for s in range(a.seeds)]
        runs = sim.run_batch(cfgs, nthread=a.nthread)
        vals = np.array([detectors(r.timeseries, c) for r, c in zip(runs, cfgs)])
        print(json.dumps({"config": a.config, "set": a.set, "condition": name,
                          "seeds": a.seeds, "A_std": round(float(vals[:, 0].mean()), 4),
                          "C_std": round(float(vals[:, 1].mean()), 4),
                          "tanh_gamma_N": round(float(vals[:, 2].mean()), 3),
                          "feet_in_contact": round(float(np.mean(
                              [r.summary["feet_in_contact"] for r in runs])), 3),
                          "patterns": [r.summary["pattern"] or r.summary["status"]
                                       for r in runs],
                          "distance": round(float(np.mean([r.summary["distance"]
                                                           for r in runs])), 1)}),
              flush=True)


if __name__ == "__main__":
    main()
