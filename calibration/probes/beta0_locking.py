"""Whether the legs that "do not converge" at β 0 drift, or lock into a wave with
defects: what finding 1.11's short legs do (docs/body-models.md, "The controller's own
constants").

The classifier calls a run a wave when the std over the body of its ipsilateral phase
differences (IPD, both sides pooled) is below 0.7 on the last 200 steps. That std is
high both when the legs' phases still slip against each other and when every pair of
neighbours holds a fixed difference that varies along the body (a wave broken into
pieces). This probe runs beta0.py's conditions (A and A+C at β 0 with legs 2.5, 3.5,
4.5 and 6.5) keeping every step and reports per run, over the last 1000 steps (20 s):

- ``lock``: the mean over the 22 neighbour pairs (11 a side) of |mean exp(i IPD)| over
  time: 1 when every pair holds its difference, about 0.1 when the phases slip freely;
- ``lock_min``: the least-locked pair's value;
- ``defects``: how many of the 22 pairs hold a mean difference more than π/2 away from
  the body's mean (circular), i.e. the pieces the wave is broken into;
- the classifier's pattern and IPD std, from the run's summary.

    nice python calibration/probes/beta0_locking.py run --label trial17 \\
        --config calibration/findings2-pgs-trial17.toml --seeds 0-9
    python calibration/probes/beta0_locking.py table

Output: one JSON line per run in beta0_locking.jsonl; a (label, condition, seed) already
stored with the same key is not run again. 80 runs a setting on seeds 0-9 (about 2
minutes on the PGS body here).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from beta0 import CONDITIONS
from probe_common import base, seed_range

from centipede import config, measures, sim

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "beta0_locking.jsonl"
LAST = 1000          # steps (20 s) over which locking is measured


def locking(ts: dict, last: int = LAST) -> dict:
    """lock, lock_min and defects (see the module's docstring) of one run's timeseries."""
    d = measures.ipd(ts["phase_left"], ts["phase_right"])[-last:]     # (T, N-1, 2)
    z = np.exp(1j * d.reshape(d.shape[0], -1))                         # (T, 22)
    mean_t = z.mean(axis=0)
    r = np.abs(mean_t)
    pair_mean = np.angle(mean_t)
    body_mean = np.angle(np.exp(1j * pair_mean).mean())
    off = np.abs(measures.wrap(pair_mean - body_mean))
    return {"lock": round(float(r.mean()), 3), "lock_min": round(float(r.min()), 3),
            "defects": int((off > np.pi / 2).sum())}


def cmd_run(args) -> None:
    tables = base(args.config, args.set)
    done = set()
    if RESULTS.exists():
        for line in RESULTS.read_text().splitlines():
            r = json.loads(line)
            done.add((r["label"], r["condition"], r["seed"], r["key"]))
    todo = []
    for name, variant, beta, leg in CONDITIONS:
        for seed in seed_range(args.seeds):
            cfg = config.resolve(tables, variant=variant, beta=beta, leg_length=leg,
                                 seed=seed, duration=args.duration)
            if (args.label, name, seed, cfg.key()) not in done:
                todo.append((name, seed, cfg))
    if not todo:
        return
    res = sim.run_batch([t[2] for t in todo], nthread=args.nthread, record="full")
    with RESULTS.open("a") as f:
        for (name, seed, cfg), r in zip(todo, res):
            s = r.summary
            row = {"label": args.label, "set": args.set, "config": args.config,
                   "condition": name, "seed": seed, "status": s["status"],
                   "pattern": s["pattern"], "ipd_std": s["ipd_std"], "key": cfg.key()}
            if s["status"] == "ok":
                row.update(locking(r.timeseries))
            f.write(json.dumps(row) + "\n")


def cmd_table(args) -> None:
    rows = defaultdict(lambda: defaultdict(list))
    labels = []
    if RESULTS.exists():
        for line in RESULTS.read_text().splitlines():
            r = json.loads(line)
            if r["label"] not in labels:
                labels.append(r["label"])
            rows[r["label"]][r["condition"]].append(r)
    print("| setting | condition | runs | converged | lock (mean) | runs with every pair "
          "locked (lock_min > 0.9) | defects (mean) | IPD std (mean) |")
    print("|---|---|---|---|---|---|---|---|")
    for lab in labels:
        for name, *_ in CONDITIONS:
            rs = [r for r in rows[lab].get(name, []) if r["status"] == "ok"]
            if not rs:
                continue
            conv = sum(r["pattern"] != "not_converged" for r in rs)
            held = sum(r["lock_min"] > 0.9 for r in rs)
            print(f"| {lab} | {name} | {len(rs)} | {conv} | "
                  f"{np.mean([r['lock'] for r in rs]):.2f} | {held} | "
                  f"{np.mean([r['defects'] for r in rs]):.1f} | "
                  f"{np.mean([r['ipd_std'] for r in rs]):.2f} |")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="simulate the missing runs of one setting")
    r.add_argument("--label", required=True, help="the setting's name in the table")
    r.add_argument("--config", help="a config TOML under the overrides")
    r.add_argument("--set", nargs="*", default=[], help="table.field=value overrides")
    r.add_argument("--seeds", default="0-9", help="first-last")
    r.add_argument("--duration", type=float, default=100.0)
    r.add_argument("--nthread", type=int, default=2)
    sub.add_parser("table", help="print the table (markdown)")
    args = p.parse_args(argv)
    (cmd_run if args.cmd == "run" else cmd_table)(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
