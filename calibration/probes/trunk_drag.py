"""Does the trunk touch the ground when the legs walk uncoordinated? (findings 1.2, 1.11)

With short legs at low β the variants walk within a few per cent of each other and mostly
do not converge (docs/body-models.md, "What no body has held"): distance there is the legs'
stroke whatever the coordination. One way coordination could matter is support: legs out
of step leave stretches of the trunk unsupported, the trunk sags onto the ground (friction
0.7 against the feet's 5) and drags. This probe measures whether it does.

Each run records qpos every control step (0.02 s); every frame is replayed through
mj_forward on the compiled model (collision only: contacts are geometric) and counted:
the share of frames where any trunk or hip geom touches the floor, the mean number of
such contacts, the mean number of feet on the floor, and the trunk's mean height (the
segments' centres above the floor), after the first 10 s. Also the run's pattern and
distance.

    nice python calibration/probes/trunk_drag.py [--config FILE] [--set table.field=value ...]
        [--seeds 0-1] [--out FILE.json]

Output: a markdown table on stdout (and the rows as JSON with --out).
"""

from __future__ import annotations

import argparse
import json

import mujoco
import numpy as np

from centipede import config, names, sim
from probe_common import base, compiled, seed_range

CONDITIONS = [(v, b, L) for b, L in ((0.0, 1.5), (0.0, 2.5), (0.4, 2.5), (0.0, 6.5),
                                     (2.0, 2.5)) for v in ("A", "C", "A+C")]
SKIP_S = 10.0


def measure(cfg) -> dict:
    res = sim.run(cfg, frame_rate=1.0 / cfg.sim.control_dt)
    m, lay = compiled(cfg)                   # the model the run stepped
    d = mujoco.MjData(m)
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, names.FLOOR)
    foot = np.zeros(m.ngeom, dtype=bool)
    foot[lay.foot_geom.ravel()] = True
    skip = int(SKIP_S / cfg.sim.control_dt)
    n_trunk, n_feet, height = [], [], []
    for q in res.frames["qpos"][skip:]:
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        c = d.contact[:d.ncon]
        other = np.where(c.geom1 == floor, c.geom2, np.where(c.geom2 == floor, c.geom1, -1))
        other = other[(other >= 0) & (c.dist <= 0)]
        n_trunk.append(int((~foot[other]).sum()))
        n_feet.append(len(set(other[foot[other]].tolist())))
        height.append(float(d.xpos[lay.segment_body, 2].mean()))
    s = res.summary
    return {"pattern": s.get("pattern"), "distance": s.get("distance"),
            "trunk_touch_share": float(np.mean(np.array(n_trunk) > 0)),
            "trunk_contacts": float(np.mean(n_trunk)),
            "feet_on_floor": float(np.mean(n_feet)), "trunk_height": float(np.mean(height))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config")
    ap.add_argument("--set", nargs="*", default=[], dest="sets")
    ap.add_argument("--seeds", default="0-1")
    ap.add_argument("--out")
    a = ap.parse_args()
    seeds = seed_range(a.seeds)
    tables = base(a.config, a.sets)
    rows = []
    print("| variant | β | legs | seed | pattern | distance | trunk on the floor (share of "
          "frames) | trunk contacts | feet on the floor | trunk height |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for v, b, L in CONDITIONS:
        for seed in seeds:
            cfg = config.resolve(tables, variant=v, beta=b, leg_length=L, seed=seed)
            r = {"variant": v, "beta": b, "legs": L, "seed": seed, **measure(cfg)}
            rows.append(r)
            print(f"| {v} | {b:g} | {L:g} | {seed} | {r['pattern']} | {r['distance']:.1f} | "
                  f"{r['trunk_touch_share']:.2f} | {r['trunk_contacts']:.2f} | "
                  f"{r['feet_on_floor']:.1f} | {r['trunk_height']:.3f} |", flush=True)
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"config": a.config, "set": a.sets, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
