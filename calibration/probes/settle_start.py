"""Probe: does the original's start (spawned 0.35 above the floor, 20 settling steps with
the drives at rest before the controller starts; ORIGINAL.md) change which gait the
default body falls into on the plane?

The runner starts the controller at once from the rest pose on the floor. This probe
emulates the original's start without changing the runner: it lifts the compiled model's
rest pose (qpos0) by 0.35, steps 20 control steps with every drive at its rest target
(muscles at length 1, legs and feet at 0), and makes the settled pose the model's qpos0,
so that ``sim.run_batch`` starts from it (at rest: the settling velocities are dropped).
The leg phases are the run's seed's, as always.

    nice python calibration/probes/settle_start.py --seeds 10
"""

from __future__ import annotations

import argparse
import json
from collections import Counter

import mujoco
import numpy as np

from probe_common import compiled, runs_on

from centipede import measures, names, resolve, sim

CONDITIONS = {         # run parameters and the rule of a hit (measures.shows; None: none)
    "A+C b2.5 L1.5 retrograde": (dict(variant="A+C", beta=2.5, leg_length=1.5),
                                 "pattern:retrograde"),
    "A b0 L6 direct": (dict(variant="A", beta=0.0, leg_length=6.0), "pattern:direct"),
    "default walk": (dict(), None),
}
LIFT, SETTLE_STEPS = 0.35, 20


def settled(m: mujoco.MjModel, lay, cfg) -> mujoco.MjModel:
    """A copy of ``m`` (with its layout ``lay``) whose qpos0 is the pose after the
    original's drop and settling."""
    out = m.__copy__()
    d = mujoco.MjData(out)
    adr = out.jnt_qposadr[out.joint(names.ROOT_JOINT).id]
    d.qpos[adr + 2] += LIFT
    n = cfg.body.segments
    ctrl = np.zeros((1, out.nu))
    sim.actuate(ctrl, np.ones((1, n - 1, 2)), np.zeros((1, n, 2)), np.zeros((1, n, 2)),
                sim.geometry([cfg], lay), sim.pack_indices(lay))
    d.ctrl[:] = ctrl[0]
    for _ in range(SETTLE_STEPS * cfg.substeps):
        mujoco.mj_step(out, d)
    out.qpos0[:] = d.qpos
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--conditions", nargs="+", default=list(CONDITIONS))
    a = p.parse_args(argv)
    for name in a.conditions:
        over, rule = CONDITIONS[name]
        cfgs = [resolve(seed=s, **over) for s in range(a.seeds)]
        m, lay = compiled(cfgs[0])
        for start, model in (("runner", m), ("settled", settled(m, lay, cfgs[0]))):
            with runs_on(model, lay):
                runs = [r.summary for r in sim.run_batch(cfgs, nthread=2, record="tail")]
            pats = Counter(s["pattern"] or s["status"] for s in runs)
            print(json.dumps({"condition": name, "start": start, "seeds": a.seeds,
                              "hits": sum(bool(rule) and measures.shows(rule, s)
                                          for s in runs),
                              "patterns": dict(pats),
                              "distance": round(float(np.mean([s["distance"] or 0
                                                               for s in runs])), 1)}),
                  flush=True)


if __name__ == "__main__":
    main()
