"""Does a faster MuJoCo solver setting simulate the same physics? For the default body's
default walk (or --config), replays the runner's own controls with bare ``mj_step``
under each setting and reports the step's cost and how far the state departs from
the default integrator and cone solved tightly (Newton, tolerance 1e-10), after 1, 10
and 250 steps; then PGS against Newton (both tight) under each integrator and cone.

    python bench/solver_agreement.py [--config FILE.toml] [--duration 20] [--json OUT]

A setting that converges to the same solution departs by about the solver's tolerance
(Newton at 1e-6: ~1e-6 after 10 steps); one that solves a different problem departs
from the first step. The speed figures are per physics step on one core (MuJoCo's own
STEP and CONSTRAINT timers), all from one run so that they compare.
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np

from centipede import bench, load_toml, model, resolve, sim

# (name, mjOption overrides): the default, the solver's other settings, and the
# integrators MuJoCo offers besides "discrete"
SETTINGS = [
    ("Newton (default)", {}),
    ("Newton, tolerance 1e-4", {"tolerance": 1e-4}),
    ("Newton, 1 iteration", {"iterations": 1}),
    ("CG", {"solver": mujoco.mjtSolver.mjSOL_CG}),
    ("PGS", {"solver": mujoco.mjtSolver.mjSOL_PGS}),
    ("PGS, tolerance 1e-10, 1000 iterations",
     {"solver": mujoco.mjtSolver.mjSOL_PGS, "tolerance": 1e-10, "iterations": 1000}),
    ("pyramidal cones", {"cone": mujoco.mjtCone.mjCONE_PYRAMIDAL}),
    ("implicitfast", {"integrator": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}),
    ("islands off", {"disableflags": mujoco.mjtDisableBit.mjDSBL_ISLAND}),
]
REFERENCE = {"tolerance": 1e-10, "iterations": 200}
CHECK_STEPS = (1, 10, 250)
# PGS against Newton, both solved tightly, under each integrator and cone: where the two
# solve the same problem they agree to round-off
CROSS_INTEGRATORS = ("euler", "implicitfast", "discrete")
CROSS_CONES = ("pyramidal", "elliptic")
TIGHT = {"tolerance": 1e-10}


def replay(cfg, controls: np.ndarray, options: dict) -> tuple[np.ndarray, dict]:
    """qpos after every physics step and MuJoCo's timers, us per step."""
    m, _ = model.build(cfg)
    for k, v in options.items():
        if k == "disableflags":               # a flag more, the model's own kept
            m.opt.disableflags |= int(v)
        else:
            setattr(m.opt, k, v)
    d = mujoco.MjData(m)
    qpos = np.empty((controls.shape[0] * cfg.substeps, m.nq))
    n = 0
    for u in controls:
        d.ctrl[:] = u
        for _ in range(cfg.substeps):
            mujoco.mj_step(m, d)
            qpos[n] = d.qpos
            n += 1
    timers = bench._profile(d)
    warnings = {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(d.warning)
                if w.number}
    return qpos, {**timers, "warnings": warnings}


def cross_check(cfg, controls: np.ndarray, steps: int = 10) -> list[dict]:
    """max |qpos(PGS) - qpos(Newton)| after 1 and ``steps`` steps, both solved tightly,
    for each integrator and cone."""
    rows = []
    for integ in CROSS_INTEGRATORS:
        for cone in CROSS_CONES:
            opts = {**TIGHT,
                    "integrator": getattr(mujoco.mjtIntegrator, f"mjINT_{integ.upper()}"),
                    "cone": getattr(mujoco.mjtCone, f"mjCONE_{cone.upper()}")}
            newton, _ = replay(cfg, controls[:steps], {**opts, "iterations": 200})
            pgs, _ = replay(cfg, controls[:steps], {
                **opts, "iterations": 2000, "solver": mujoco.mjtSolver.mjSOL_PGS})
            dev = np.abs(pgs - newton).max(axis=1)
            rows.append({"integrator": integ, "cone": cone, "after_1": float(dev[0]),
                         f"after_{steps}": float(dev[steps - 1])})
            print(f"PGS vs Newton, {integ:12s} {cone:9s} max|dqpos| after 1: {dev[0]:.1e}, "
                  f"{steps}: {dev[steps - 1]:.1e}")
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--config", help="base config TOML (default: the default walk)")
    p.add_argument("--duration", type=float, default=20.0)
    p.add_argument("--json", help="write the rows here")
    a = p.parse_args(argv)
    base = load_toml(a.config) if a.config else {}
    cfg = resolve(base, duration=a.duration)
    controls = sim.run_batch([cfg], record_controls=True)[0].controls
    ref, _ = replay(cfg, controls, REFERENCE)
    rows = []
    for name, options in SETTINGS:
        t0 = time.perf_counter()
        qpos, timers = replay(cfg, controls, options)
        wall = time.perf_counter() - t0
        steps = [s for s in CHECK_STEPS if s <= len(qpos)]
        dev = {str(s): float(np.abs(qpos[s - 1] - ref[s - 1]).max()) for s in steps}
        finite = bool(np.isfinite(qpos).all())
        if not options:                                     # SETTINGS[0]: the default
            default = qpos
        same = bool(np.array_equal(qpos, default))
        rows.append({"setting": name, "options": {k: int(v) if not isinstance(v, float)
                                                  else v for k, v in options.items()},
                     "us_per_step": timers["step"], "constraint_us": timers["constraint"],
                     "realtime_factor": cfg.sim.duration / wall, "max_dqpos": dev,
                     "finite": finite, "bit_identical_to_default": same,
                     "warnings": timers["warnings"]})
        print(f"{name:40s} {timers['step']:7.0f} us/step ({timers['constraint']:4.0f} "
              f"constraint) {cfg.sim.duration / wall:5.1f}x  max|dqpos| after "
              + ", ".join(f"{s}: {v:.1e}" for s, v in dev.items())
              + ("  (bit-identical to the default)" if same and options else "")
              + ("" if not timers["warnings"] else f"  warnings {timers['warnings']}"))
    cross = cross_check(cfg, controls)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"mujoco": mujoco.__version__, "config": a.config or "default",
                       "duration": a.duration, "rows": rows, "pgs_vs_newton": cross},
                      f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
