"""Agreement of the MuJoCo Warp backend with the CPU engine on an experiment's grid.

Runs every run of the grid (``--grid``, ``--trials`` seeds 0..N-1, ``--duration``) through
both engines: the CPU path (``sim.run_batch``, one mujoco.batch per model) and the Warp
backend (``warp_backend.run_batch`` on ``--device``). Per condition (variant, beta, axis
value) it compares the most frequent pattern over the seeds and the mean distance, and
writes the raw per-run results and the per-condition table as JSON to ``--out``
(default bench/results/warp-agreement-<experiment>.json).

    nice python bench/warp_agreement.py leg-length --grid quick --trials 2 --device cpu

``--cpu-baseline`` instead compares the CPU engine with itself on the next seeds, the
agreement that seed-to-seed variation alone allows with this many seeds.
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import json
import platform
import time
from pathlib import Path

import mujoco

from centipede import sim, warp_backend
from centipede.sweep import experiments

ROOT = Path(__file__).resolve().parent


def _cpu(cfgs):
    """sim.run_batch over batches of one model (the engine's shape rule)."""
    out = [None] * len(cfgs)
    groups = collections.defaultdict(list)
    for i, c in enumerate(cfgs):
        groups[(c.body, c.scenario, c.physics)].append(i)
    for idx in groups.values():
        for i, r in zip(idx, sim.run_batch([cfgs[i] for i in idx], record="tail")):
            out[i] = r.summary
    return out


def _row(s: dict) -> dict:
    return {k: s.get(k) for k in ("status", "reason", "pattern", "distance", "simulated")}


def _mode(patterns):
    c = collections.Counter(patterns)
    if not c:
        return None
    best = max(c.values())
    return sorted(p for p, n in c.items() if n == best)[0]


def compare(exp: str, *, grid: str, trials: int | None, duration: float | None,
            device: str) -> dict:
    spec = experiments.get(exp).spec(grid, trials=trials, duration=duration)
    runs = spec.runs()
    cfgs = [r.config for r in runs]
    t0 = time.perf_counter()
    cpu = _cpu(cfgs)
    t_cpu = time.perf_counter() - t0
    t0 = time.perf_counter()
    wrp = [r.summary for r in warp_backend.run_batch(cfgs, device=device)]
    t_warp = time.perf_counter() - t0
    table = _table(exp, runs, cpu, wrp, ("cpu", "warp"))
    n = len(table)
    return {
        "experiment": exp, "grid": grid, "trials": spec.trials, "duration": spec.duration,
        "device": device, "runs": len(runs), "conditions": n,
        "pattern_agreement": sum(t["pattern_agrees"] for t in table) / n,
        "distance_within_10pct": sum(t["distance_within_10pct"] for t in table) / n,
        "cpu_wall_s": t_cpu, "warp_wall_s": t_warp,
        "versions": _versions(), "table": table,
        "raw": [{"key": r.key, "variant": r.variant, "beta": r.beta, "value": r.value,
                 "seed": r.trial, "cpu": _row(a), "warp": _row(b)}
                for r, a, b in zip(runs, cpu, wrp)],
    }


def _table(exp, runs, first, second, names) -> list[dict]:
    """Per condition (variant, beta, axis value) over its seeds: each side's most frequent
    pattern and mean distance (over its runs that have one), and whether they agree."""
    x, y = names
    conds = collections.defaultdict(list)
    for r, a, b in zip(runs, first, second):
        conds[(r.variant, r.beta, r.value)].append((a, b))
    table = []
    for (variant, beta, value), pairs in conds.items():
        mode_a = _mode([a["pattern"] for a, _ in pairs if a["pattern"]])
        mode_b = _mode([b["pattern"] for _, b in pairs if b["pattern"]])
        da = [a["distance"] for a, _ in pairs if a["distance"] is not None]
        db = [b["distance"] for _, b in pairs if b["distance"] is not None]
        ma = sum(da) / len(da) if da else None
        mb = sum(db) / len(db) if db else None
        rel = abs(mb - ma) / max(abs(ma), 1e-9) if ma is not None and mb is not None else None
        table.append({"variant": variant, "beta": beta, spec_axis(exp): value,
                      f"{x}_pattern": mode_a, f"{y}_pattern": mode_b,
                      "pattern_agrees": mode_a == mode_b,
                      f"{x}_status": [a["status"] for a, _ in pairs],
                      f"{y}_status": [b["status"] for _, b in pairs],
                      f"{x}_mean_distance": ma, f"{y}_mean_distance": mb,
                      "distance_rel_diff": rel,
                      "distance_within_10pct": rel is not None and rel <= 0.10})
    return table


def baseline(exp: str, *, grid: str, trials: int | None, duration: float | None) -> dict:
    """The CPU engine against itself on other seeds: seeds 0..T-1 against T..2T-1 per
    condition, the agreement that seed-to-seed variation alone allows."""
    spec = experiments.get(exp).spec(grid, trials=trials, duration=duration)
    runs = spec.runs()
    other = dataclasses.replace(spec, trials=2 * spec.trials).runs()[len(runs):]
    t0 = time.perf_counter()
    first = _cpu([r.config for r in runs])
    second = _cpu([r.config for r in other])
    table = _table(exp, runs, first, second, ("seeds_a", "seeds_b"))
    n = len(table)
    return {
        "experiment": exp, "grid": grid, "trials": spec.trials, "duration": spec.duration,
        "seeds_a": list(range(spec.trials)), "seeds_b": list(range(spec.trials,
                                                                    2 * spec.trials)),
        "conditions": n, "cpu_wall_s": time.perf_counter() - t0,
        "pattern_agreement": sum(t["pattern_agrees"] for t in table) / n,
        "distance_within_10pct": sum(t["distance_within_10pct"] for t in table) / n,
        "versions": {"mujoco": mujoco.__version__}, "table": table,
    }


def _stats(res: dict, first: str, second: str) -> dict:
    t = res["table"]
    rel = sorted(r["distance_rel_diff"] for r in t if r["distance_rel_diff"] is not None)
    stops = {}
    for side in (first, second):
        flat = [s for r in t for s in r[f"{side}_status"]]
        stops[side] = {k: flat.count(k) for k in ("ok", "fell", "unstable")}
    return {"pattern": res["pattern_agreement"], "within10": res["distance_within_10pct"],
            "median_rel": rel[len(rel) // 2] if rel else None, "stops": stops,
            "n": res["conditions"], "trials": res["trials"], "duration": res["duration"]}


def report(exp: str) -> str:
    """Markdown rows: Warp against CPU, and CPU against CPU on other seeds."""
    res = ROOT / "results"
    rows = []
    for name, first, second, label in (
            (f"warp-agreement-{exp}.json", "cpu", "warp", "Warp (CPU device) vs CPU"),
            (f"cpu-seed-agreement-{exp}.json", "seeds_a", "seeds_b", "")):
        path = res / name
        if not path.is_file():
            continue
        data = json.loads(path.read_text())
        if "seeds_a" in data:
            a, b = data["seeds_a"], data["seeds_b"]
            label = f"CPU seeds {a[0]}-{a[-1]} vs CPU seeds {b[0]}-{b[-1]}"
        s = _stats(data, first, second)
        st = " / ".join(f"{s['stops'][k]['ok']} ok, {s['stops'][k]['fell']} fell, "
                        f"{s['stops'][k]['unstable']} unstable" for k in (first, second))
        rows.append(f"| {exp} | {label} | {s['n']} × {s['trials']} seeds, {s['duration']:g} s "
                    f"| {s['pattern']:.0%} | {s['within10']:.0%} | {s['median_rel']:.1%} "
                    f"| {st} |")
    head = ("| experiment | comparison | conditions | most frequent pattern agrees | mean "
            "distance within 10 % | median distance difference | runs (first / second) |\n"
            "|---|---|---|---|---|---|---|")
    return "\n".join([head, *rows])


def spec_axis(exp: str) -> str:
    return experiments.get(exp).axis


def _versions() -> dict:
    import mujoco_warp
    import warp
    return {"mujoco": mujoco.__version__, "mujoco_warp": mujoco_warp.__version__,
            "warp": warp.__version__, "python": platform.python_version(),
            "machine": platform.machine()}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("experiment", choices=("leg-length", "mass", "climb"))
    p.add_argument("--grid", default="quick", choices=experiments.GRIDS)
    p.add_argument("--trials", type=int, help="seeds per condition (default: the grid's)")
    p.add_argument("--duration", type=float, help="simulated seconds (default 100)")
    p.add_argument("--device", default="cpu", help="Warp device: cpu, cuda, cuda:N")
    p.add_argument("--out", help="JSON file (default bench/results/warp-agreement-<exp>.json)")
    p.add_argument("--cpu-baseline", action="store_true",
                   help="instead: the CPU engine against itself on the next seeds (seeds "
                        "0..T-1 against T..2T-1), to bench/results/cpu-seed-agreement-<exp>.json")
    p.add_argument("--report", action="store_true",
                   help="instead: print the markdown table of docs/gpu.md from the JSON "
                        "results of both comparisons in bench/results")
    a = p.parse_args()
    if a.report:
        print(report(a.experiment))
        return
    if a.cpu_baseline:
        res = baseline(a.experiment, grid=a.grid, trials=a.trials, duration=a.duration)
        out = Path(a.out) if a.out else (ROOT / "results" /
                                         f"cpu-seed-agreement-{a.experiment}.json")
        out.write_text(json.dumps(res, indent=1) + "\n")
        print(f"{a.experiment} CPU seeds {res['seeds_a']} vs {res['seeds_b']}: pattern agrees "
              f"in {res['pattern_agreement']:.0%} of {res['conditions']} conditions, mean "
              f"distance within 10 % in {res['distance_within_10pct']:.0%} -> {out}")
        return
    res = compare(a.experiment, grid=a.grid, trials=a.trials, duration=a.duration,
                  device=a.device)
    out = Path(a.out) if a.out else ROOT / "results" / f"warp-agreement-{a.experiment}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1) + "\n")
    print(f"{a.experiment} ({a.grid}, {res['trials']} seed(s), {res['duration']:g} s, "
          f"{a.device}): pattern agrees in {res['pattern_agreement']:.0%} of "
          f"{res['conditions']} conditions, mean distance within 10 % in "
          f"{res['distance_within_10pct']:.0%}; cpu {res['cpu_wall_s']:.0f} s, warp "
          f"{res['warp_wall_s']:.0f} s -> {out}")


if __name__ == "__main__":
    main()
