"""Score body models against the paper's walking and climbing phenomena.

Reads body_scorecard.toml (variants x conditions); ``run`` simulates the missing
(variant, condition, seed) triples with ``sim.run_batch`` and appends one JSON line per
run to body_scorecard.jsonl (so a run can be stopped and resumed); ``table`` prints the
scorecard as markdown (hits / seeds per condition, mean distance, falls, and
feet_in_contact in the default walk: the fraction of the 24 feet with a contact force,
mean over the last 200 steps).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import tomllib
from collections import defaultdict
from pathlib import Path

import numpy as np

from probe_common import seed_range

from centipede import config, measures, sim

HERE = Path(__file__).resolve().parent
CONFIG = HERE / "body_scorecard.toml"
RESULTS = HERE / "body_scorecard.jsonl"


def _cfg(spec: dict, variant: str, cond: str, seed: int) -> config.RunConfig:
    """A variant is config tables over the table's physics (config.TABLE_PHYSICS: every
    body model's defaults when the scorecard was made; the segments body has its own
    since); ``config = "configs/X.toml"`` (from the repository root) puts that file under
    them instead, so a shipped config is scored as it is."""
    base = dict(spec["variants"][variant])
    if "config" in base:
        shipped = config.resolve(config.load_toml(HERE.parents[1] / base.pop("config")))
        base = shipped.replace(**base).to_dict()
    else:
        base["physics"] = {**config.TABLE_PHYSICS, **base.get("physics", {})}
    flat = dict(spec["conditions"][cond]["run"], seed=seed, duration=spec["duration"])
    return config.resolve(base, **flat)


hit = measures.shows


def feet_in_contact(ts: dict) -> float | None:
    f = np.concatenate([ts["foot_force_left"], ts["foot_force_right"]], axis=1)
    return float((f > 0).mean()) if len(f) else None


def _current(spec: dict) -> list[dict]:
    """The stored rows whose config key is still the one the (variant, condition, seed)
    resolves to today: a row from older code, or of a variant since redefined, is stale."""
    if not RESULTS.exists():
        return []
    rows = [json.loads(line) for line in RESULTS.read_text().splitlines() if line]
    keys: dict = {}
    out = []
    for r in rows:
        t = (r["variant"], r["condition"], r["seed"])
        if r["variant"] not in spec["variants"] or r["condition"] not in spec["conditions"]:
            continue
        if t not in keys:
            keys[t] = _cfg(spec, *t).key()
        if r["key"] == keys[t]:
            out.append(r)
    return out


def _done(spec: dict) -> set[tuple[str, str, int]]:
    return {(r["variant"], r["condition"], r["seed"]) for r in _current(spec)}


def cmd_run(args, spec) -> None:
    done = _done(spec)
    conds = args.conditions or list(spec["conditions"])
    for variant in args.variants:
        for cond in conds:
            seeds = [s for s in seed_range(args.seeds) if (variant, cond, s) not in done]
            if not seeds:
                continue
            cfgs = [_cfg(spec, variant, cond, s) for s in seeds]
            t0 = time.perf_counter()
            res = sim.run_batch(cfgs, nthread=args.nthread, record="tail")
            wall = time.perf_counter() - t0
            with RESULTS.open("a") as fh:
                for seed, r in zip(seeds, res):
                    s = r.summary
                    row = {"variant": variant, "condition": cond, "seed": seed,
                           "status": s["status"], "reason": s.get("reason"),
                           "pattern": s["pattern"], "distance": s["distance"],
                           "simulated": s["simulated"],
                           "feet_in_contact": feet_in_contact(r.timeseries),
                           "hit": hit(spec["conditions"][cond]["hit"], s),
                           "key": r.config.key()}
                    fh.write(json.dumps(row) + "\n")
            print(f"{variant:20s} {cond:20s} seeds {seeds[0]}-{seeds[-1]}  "
                  f"{wall:6.1f} s", flush=True)


def cmd_table(args, spec) -> None:
    rows = _current(spec)
    by = defaultdict(list)
    for r in rows:
        by[(r["variant"], r["condition"])].append(r)
    variants = [v for v in spec["variants"] if any(k[0] == v for k in by)]
    print("| condition | " + " | ".join(variants) + " |")
    print("|---|" + "---|" * len(variants))
    for cond in spec["conditions"]:
        cells = []
        for v in variants:
            rs = sorted(by.get((v, cond), []), key=lambda r: r["seed"])
            if not rs:
                cells.append("")
                continue
            hits = sum(hit(spec["conditions"][cond]["hit"], r) for r in rs)
            dist = [r["distance"] for r in rs if r["distance"] is not None]
            fell = sum(r["status"] == "fell" for r in rs)
            bad = sum(r["status"] == "unstable" for r in rs)
            pats = defaultdict(int)
            for r in rs:
                pats[(r["pattern"] or r["status"]).replace("_high", "").replace("_low", "")] += 1
            top = max(pats, key=pats.get)
            mean = f"{np.mean(dist):.1f}" if dist else "-"
            cell = f"{hits}/{len(rs)} ({top} {pats[top]}), {mean}"
            if fell:
                cell += f", fell {fell}"
            if bad:
                cell += f", unstable {bad}"
            if cond == "walk_default":
                cell += f", feet {np.mean([r['feet_in_contact'] for r in rs]):.2f}"
            cells.append(cell)
        print(f"| {cond} | " + " | ".join(cells) + " |")
    # the paper's climbing comparison: C climbs >= 3 on average and farther than A
    for v in variants:
        # unstable runs have no distance: they count as 0
        c = [r["distance"] or 0.0 for r in by.get((v, "climb_C_b2.5"), [])]
        a = [r["distance"] or 0.0 for r in by.get((v, "climb_A_b2.5"), [])]
        if c and a:
            ok = np.mean(c) >= 3 and np.mean(c) > np.mean(a)
            print(f"\n{v}: C climbs {np.mean(c):.1f}, A {np.mean(a):.1f} -> "
                  f"{'holds' if ok else 'does not hold'}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="simulate the missing runs")
    r.add_argument("--variants", nargs="+", required=True)
    r.add_argument("--conditions", nargs="*")
    r.add_argument("--seeds", default="0-4", help="first-last, e.g. 0-9")
    r.add_argument("--nthread", type=int, default=2)
    sub.add_parser("table", help="print the scorecard (markdown)")
    args = p.parse_args(argv)
    with CONFIG.open("rb") as fh:
        spec = tomllib.load(fh)
    if args.cmd == "run":
        unknown = [v for v in args.variants if v not in spec["variants"]]
        if unknown:
            p.error(f"--variants: unknown {unknown[0]}; allowed: {', '.join(spec['variants'])}")
        cmd_run(args, spec)
    else:
        cmd_table(args, spec)
    return 0


if __name__ == "__main__":
    sys.exit(main())
