"""``centipede bench``: the cost of an evaluation, ours against bare MuJoCo.

For each scenario the same compiled model is stepped twice over the same simulated time:
once through our runner (controller, sensing, recording, health checks, measures and
classification included) and once by a bare ``mj_step`` loop that replays the very
controls the runner applied, so both follow the same trajectory and meet the same
contacts (``replay_head_drift`` checks it). Throughput is measured twice: ``batch``
evaluations as one ``mujoco.batch`` on 1 and 2 threads, and as 1 and 2 worker processes
(how ``centipede sweep`` scales out). Every body model (``body.model``) is timed this way;
``dominant_stage`` names MuJoCo's most expensive stage of its step. ``--gym`` instead times
the Gymnasium vector env (``centipede.gym``) under the paper's controller against
``run_batch`` for the same runs.
"""

from __future__ import annotations

import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

import mujoco
import numpy as np

from . import measures, model, sim
from .config import BODY_MODELS, RunConfig, resolve

SCENARIOS = {
    "walk": {},
    # a climb that stays on the vertical pole for the whole 100 s (at beta 2.5 every
    # variant falls within ~20 s, see README "Climbing"), so a full evaluation is timed
    "climb": {"scenario": "climb", "incline": 90.0, "leg_length": 1.5, "variant": "C",
              "beta": 0.0, "seed": 1},
}


def _warm(cfg: RunConfig) -> None:
    sim.run(cfg.replace(sim={"duration": 0.1}), record="tail")


def _evaluate(cfgs: list[RunConfig]) -> int:
    return len(sim.run_batch(cfgs, record="tail"))


def _bare(m: mujoco.MjModel, u: np.ndarray, nsub: int) -> tuple[float, mujoco.MjData]:
    d = mujoco.MjData(m)
    t0 = time.perf_counter()
    for k in range(u.shape[0]):
        d.ctrl[:] = u[k]
        for _ in range(nsub):
            mujoco.mj_step(m, d)
    return time.perf_counter() - t0, d


def _profile(d: mujoco.MjData) -> dict[str, float]:
    """MuJoCo's own stage timers of the last bare replay, microseconds per call."""
    out = {}
    for name in ("STEP", "POSITION", "VELOCITY", "ACTUATION", "CONSTRAINT", "ADVANCE",
                 "POS_KINEMATICS", "POS_INERTIA", "POS_COLLISION", "POS_MAKE"):
        tm = d.timer[int(getattr(mujoco.mjtTimer, f"mjTIMER_{name}"))]
        out[name.lower()] = tm.duration / max(tm.number, 1) * 1e6
    return out


def bench_scenario(cfg: RunConfig, *, repeat: int = 3, batch: int = 8) -> dict:
    sim.run(cfg.replace(sim={"duration": 1.0}))                # compile the kernels
    res = sim.run_batch([cfg], record_controls=True)[0]        # untimed: the controls
    m, lay = model.build(cfg)
    u = res.controls
    # alternate ours and bare so that both see the same machine load; the ratio is the
    # median of the per-pair ratios, the times the fastest of each
    walls, bares, ratios, d = [], [], [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        sim.run(cfg)
        walls.append(time.perf_counter() - t0)
        w, d = _bare(m, u, cfg.substeps)
        bares.append(w)
        ratios.append(walls[-1] / w)
    ours, bare = min(walls), min(bares)
    # the bare replay must meet the same physics: the head's displacement must agree
    along, _ = measures.displacement(res.timeseries["segment_front"][0, -1],
                                     d.sensordata[lay.front[-1]],
                                     climbing=cfg.scenario.climbing,
                                     incline_deg=cfg.scenario.incline)
    drift = abs(along - res.summary["distance"])
    cfgs = [cfg.replace(sim={"seed": s}) for s in range(batch)]
    thr, proc = {}, {}
    with ProcessPoolExecutor(2, initializer=_warm, initargs=(cfg,)) as pool:
        list(pool.map(_warm, [cfg, cfg]))     # both workers up and compiled
        for n in (1, 2, 1, 2):                # twice each, interleaved; keep the best
            t0 = time.perf_counter()
            sim.run_batch(cfgs, nthread=n, record="tail")
            thr[n] = max(thr.get(n, 0.0), batch / (time.perf_counter() - t0))
            t0 = time.perf_counter()
            halves = [cfgs] if n == 1 else [cfgs[0::2], cfgs[1::2]]
            list(pool.map(_evaluate, halves))
            proc[n] = max(proc.get(n, 0.0), batch / (time.perf_counter() - t0))
    return {
        "evaluation_wall_s": ours,
        "bare_mj_step_wall_s": bare,
        "overhead_ratio": statistics.median(ratios),
        "overhead_ratio_best": ours / bare,
        "overhead_ratio_pairs": ratios,
        "realtime_factor": res.summary["simulated"] / ours,
        "bare_realtime_factor": res.summary["simulated"] / bare,
        "physics_dt": cfg.physics.timestep,
        "control_dt": cfg.sim.control_dt,
        "simulated_s": res.summary["simulated"],
        "nv": m.nv,
        "replay_head_drift": drift,
        "status": res.summary["status"],
        "pattern": res.summary["pattern"],
        "throughput_evals_per_s": {"1": thr[1], "2": thr[2]},
        "speedup_2_workers": thr[2] / thr[1],
        "process_throughput_evals_per_s": {"1": proc[1], "2": proc[2]},
        "process_speedup_2_workers": proc[2] / proc[1],
        "batch_size": batch,
        "profile_us_per_step": (prof := _profile(d)),
        "dominant_stage": max(STAGES, key=prof.get),
        "body_model": cfg.body.model,
    }


# mj_step's top-level stages (the pos_* timers are parts of "position")
STAGES = ("position", "velocity", "actuation", "constraint", "advance")


def bench(*, repeat: int = 3, duration: float = 100.0, batch: int = 8,
          models: tuple[str, ...] = BODY_MODELS, base: dict | None = None) -> dict:
    """Both scenarios' figures (see bench_scenario) for every body model in ``models``:
    ``out[scenario]`` for the default body, ``out["models"][model][scenario]`` for each;
    plus the machine's core count. ``base`` (a config file's tables, e.g.
    ``configs/segments-calibrated.toml``) is applied under each model's runs."""
    out: dict = {"models": {}}
    default = resolve().body.model
    base = dict(base or {})
    for body_model in models:
        per = out["models"][body_model] = {}
        for name, flat in SCENARIOS.items():
            tables = {**base, "body": {**base.get("body", {}), "model": body_model}}
            cfg = resolve(tables, duration=duration, **flat)
            per[name] = bench_scenario(cfg, repeat=repeat, batch=batch)
            if body_model == default:
                out[name] = per[name]
    out["cpu_count"] = os.cpu_count()
    out["mujoco"] = mujoco.__version__
    return out


def gym_throughput(cfg: RunConfig, *, batch: int = 8, repeat: int = 3) -> dict:
    """The Gymnasium vector env (``centipede.gym``, ``batch`` worlds in one mujoco.batch)
    driven by its PaperController against ``run_batch`` for the same ``batch`` runs
    (seeds 0..batch-1), alternated ``repeat`` times: the best evaluations per second of
    each, the median of the per-pair ratios (wall and CPU time), and whether the env's
    distances equal the runner's to the bit."""
    from . import gym as cgym
    cfgs = [cfg.replace(sim={"seed": s}) for s in range(batch)]

    def episodes(c: RunConfig) -> np.ndarray:
        env = cgym.CentipedeVectorEnv(batch, config=c)
        obs, _ = env.reset(seed=0)
        policy = cgym.PaperController(env)
        policy.reset(seed=0)
        done, dist = np.zeros(batch, dtype=bool), np.full(batch, np.nan)
        while not done.all():
            obs, _, term, trunc, info = env.step(policy(obs))
            end = (term | trunc) & ~done
            dist[end] = info["distance"][end]
            done |= end
        env.close()
        return dist

    short = cfg.replace(sim={"duration": 0.2})           # compile and cache first
    sim.run_batch([short] * batch, record="tail")
    episodes(short)
    # alternated, so that each pair sees the same machine load; the ratios are the
    # medians of the per-pair ratios, the rates the best of each. CPU seconds as well as
    # wall seconds: both run on one thread, and on a shared machine CPU time is what
    # other jobs inflate least
    best = {"runner": [0.0, 0.0], "env": [0.0, 0.0]}
    pairs = []
    for _ in range(repeat):
        rates = {}
        for name in ("runner", "env"):
            w0, c0 = time.perf_counter(), time.process_time()
            if name == "runner":
                res = sim.run_batch(cfgs, record="tail")
            else:
                dist = episodes(cfg)
            rates[name] = (batch / (time.perf_counter() - w0),
                           batch / (time.process_time() - c0))
            best[name] = [max(a, r) for a, r in zip(best[name], rates[name])]
        pairs.append([e / r for e, r in zip(rates["env"], rates["runner"])])
    ref = np.array([np.nan if r.summary["distance"] is None else r.summary["distance"]
                    for r in res])
    return {"batch_size": batch, "run_batch_evals_per_s": best["runner"][0],
            "vector_env_evals_per_s": best["env"][0],
            "vector_env_ratio": statistics.median(p[0] for p in pairs),
            "vector_env_ratio_cpu": statistics.median(p[1] for p in pairs),
            "vector_env_ratio_pairs": [p[0] for p in pairs],
            "distances_equal": bool(np.array_equal(dist, ref, equal_nan=True))}


def gym_bench(*, repeat: int = 3, duration: float = 100.0, batch: int = 8) -> dict:
    """gym_throughput for both bench scenarios."""
    out = {name: gym_throughput(resolve(duration=duration, **flat), batch=batch,
                                repeat=repeat) for name, flat in SCENARIOS.items()}
    out["cpu_count"] = os.cpu_count()
    out["mujoco"] = mujoco.__version__
    return out


def scaling(*, duration: float = 20.0) -> list[dict]:
    """Real-time factor of one evaluation against segment count and leg length."""
    rows = []
    for n in (6, 12, 24, 48):
        rows.append(_rtf(resolve(segments=n, duration=duration)) | {"segments": n,
                                                                     "leg_length": 3.0})
    for leg in (1.0, 3.0, 6.0, 8.75):
        rows.append(_rtf(resolve(leg_length=leg, duration=duration)) | {"segments": 12,
                                                                         "leg_length": leg})
    return rows


def _rtf(cfg: RunConfig) -> dict:
    sim.run(cfg.replace(sim={"duration": 0.2}))
    t0 = time.perf_counter()
    r = sim.run(cfg)
    wall = time.perf_counter() - t0
    m, _ = model.build(cfg)
    return {"realtime_factor": cfg.sim.duration / wall, "nv": m.nv,
            "us_per_control_step": wall / cfg.sim.steps * 1e6,
            "status": r.summary["status"]}


def format_table(result: dict) -> str:
    rows = ["model       scenario  eval(s)  bare(s)  overhead  realtime  dt     evals/s 1w  2w   "
            "speedup  processes 1w  2w   speedup  nv   dominant stage"]
    for body_model, per in result["models"].items():
        for name in SCENARIOS:
            rows.append(f"{body_model:<11s} {name:<8s}  " + _row(per[name]))
    return "\n".join(rows)


def _row(r: dict) -> str:
    return (f"{r['evaluation_wall_s']:6.3f}   {r['bare_mj_step_wall_s']:6.3f}"
            f"   {r['overhead_ratio']:6.3f}   {r['realtime_factor']:7.1f}x  "
            f"{r['physics_dt']:<5g}  {r['throughput_evals_per_s']['1']:6.2f}  "
            f"{r['throughput_evals_per_s']['2']:5.2f}  {r['speedup_2_workers']:5.2f}"
            f"  {r['process_throughput_evals_per_s']['1']:6.2f}"
            f"  {r['process_throughput_evals_per_s']['2']:5.2f}"
            f"  {r['process_speedup_2_workers']:5.2f}  {r['nv']:4d} {r['dominant_stage']}")


WARP_WORLDS = (1024, 4096, 8192)


def warp_bench(*, worlds: tuple[int, ...] = WARP_WORLDS, device: str = "cuda:0",
               duration: float = 10.0, grid_runs: int = 30720) -> dict:
    """The MuJoCo Warp backend on ``device``: for each world count, one batch of the
    default 12-segment walker (seeds 0..W-1) over ``duration`` simulated seconds, timed
    end to end (upload, graph capture, stepping, readout and summaries) and the stepping
    loop alone. world-steps/s counts physics steps; 100-s evaluations/s divides by the
    steps of a 100-s run. ``exp1_full_grid_s`` estimates the full Experiment 1 grid
    (``grid_runs`` 100-s runs, packed into batches of the largest world count: leg
    lengths share a batch, see warp_backend.groups) at the largest count's rate."""
    import mujoco_warp
    import warp as wp

    from . import warp_backend
    device = warp_backend.check_device(device)
    base = resolve(duration=duration)
    warp_backend.run_batch([base.replace(sim={"duration": 0.1})] * 2, device=device)  # load
    full = resolve()
    per_100s = full.sim.steps * full.substeps
    steps = base.sim.steps * base.substeps
    rows = {}
    for w in worlds:
        cfgs = [base.replace(sim={"seed": s}) for s in range(w)]
        timings: list = []
        t0 = time.perf_counter()
        res = warp_backend.run_batch(cfgs, device=device, timings=timings)
        wall = time.perf_counter() - t0
        loop = sum(t["step_s"] for t in timings)
        status = [r.summary["status"] for r in res]
        rows[str(w)] = {
            "worlds": w, "simulated_s": duration, "wall_s": wall, "step_loop_s": loop,
            "world_steps_per_s": w * steps / wall,
            "world_steps_per_s_loop": w * steps / loop,
            "evals_100s_per_s": w * steps / wall / per_100s,
            "evals_100s_per_s_loop": w * steps / loop / per_100s,
            "ok": status.count("ok"), "unstable": status.count("unstable"),
            "graph": all(t["graph"] for t in timings),
        }
    best = rows[str(max(worlds))]
    dev = wp.get_device(device)
    return {
        "backend": "warp", "device": device, "device_name": dev.name,
        "duration": duration, "worlds": rows,
        "exp1_full_grid_runs": grid_runs,
        "exp1_full_grid_s": grid_runs * per_100s / best["world_steps_per_s"],
        "mujoco": mujoco.__version__, "mujoco_warp": mujoco_warp.__version__,
        "warp": wp.config.version,
    }
