"""How fast do the bodies of our creature turn? PhysX caps every rigid body's angular
speed at 7 rad/s by default (ORIGINAL.md, "Simulator settings"); MuJoCo has no such cap.
If our bodies never turn that fast, the cap cannot matter and is not a lever.

Each run records qpos every control step (0.02 s); the body orientations are recomputed
with mj_kinematics and each body's angular speed is the rotation between consecutive
frames divided by 0.02 s (a 0.02-s average, as a per-step cap would see it). Printed per
run: the share of (step, body) samples above the cap, the 99.9th percentile and the
maximum, after the first 2 s (the settling drop) and over all of it.

    python calibration/probes/angular_speed.py [--body-model segments] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json

import mujoco
import numpy as np

from centipede import model, sim
from centipede.config import TABLE_PHYSICS, from_dict

CAP = 7.0          # rad/s, PhysX's default maxAngularVelocity
CONDITIONS = {
    "walk_default": {},
    "walk_A_b0_L6": {"controller": {"variant": "A", "beta": 0.0}, "body": {"leg_length": 6.0}},
    "walk_AC_b2.5_L1.5": {"controller": {"variant": "A+C", "beta": 2.5},
                          "body": {"leg_length": 1.5}},
    "climb_C_b2.5": {"controller": {"variant": "C", "beta": 2.5}, "body": {"leg_length": 1.5},
                     "scenario": {"name": "climb", "incline": 90.0}},
}


def speeds(cfg) -> np.ndarray:
    """[frames - 1, bodies] angular speed (rad/s) of every body but the world."""
    res = sim.run(cfg, frame_rate=1.0 / cfg.sim.control_dt)
    m, _ = model.build(cfg)
    d = mujoco.MjData(m)
    quats = []
    for q in res.frames["qpos"]:
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        quats.append(d.xquat[1:].copy())
    quats = np.array(quats)
    # relative rotation angle between frames: 2 acos |<q0, q1>|
    dots = np.abs(np.sum(quats[1:] * quats[:-1], axis=-1)).clip(0, 1)
    return 2 * np.arccos(dots) / cfg.sim.control_dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--body-model", default="segments")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--out", help="also write the figures as JSON here")
    a = ap.parse_args()
    rows = {}
    for name, over in CONDITIONS.items():
        # the table's physics: both compliant models' defaults when this probe ran
        d = {"body": {"model": a.body_model}, "sim": {"seed": a.seed, "duration": a.duration},
             "physics": dict(TABLE_PHYSICS)}
        for sec, vals in over.items():
            d.setdefault(sec, {}).update(vals)
        w = speeds(from_dict(d))
        late = w[int(2.0 / 0.02):]
        rows[name] = {
            "over_cap_share": float(np.mean(late > CAP)),
            "over_cap_share_all": float(np.mean(w > CAP)),
            "p999": float(np.quantile(late, 0.999)),
            "max": float(late.max()),
            "max_all": float(w.max()),
            "median": float(np.median(late)),
        }
        r = rows[name]
        print(f"{a.body_model:12s} {name:18s} share > {CAP:g} rad/s: {r['over_cap_share']:.2e} "
              f"(incl. settling {r['over_cap_share_all']:.2e}); median {r['median']:.2f}, "
              f"p99.9 {r['p999']:.2f}, max {r['max']:.2f} (incl. settling {r['max_all']:.2f})")
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"body_model": a.body_model, "seed": a.seed, "duration": a.duration,
                       "cap": CAP, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
