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

import sys
from pathlib import Path

import numpy as np

from beta0 import CONDITIONS
from probe_common import cli, rows_by_label, run_missing, seed_range

from centipede import measures

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "beta0_locking.jsonl"
LAST = 1000          # steps (20 s) over which locking is measured


def locking(ts: dict, last: int = LAST) -> dict:
    """lock, lock_min and defects (see the module's docstring) of one run's timeseries."""
    d = measures.ipd(ts["phase_left"], ts["phase_right"])[-last:]     # (T, N-1, 2)
    pair_mean, r = measures.circular(d.reshape(d.shape[0], -1), axis=0)  # per pair (22)
    body_mean, _ = measures.circular(pair_mean)
    off = np.abs(measures.wrap(pair_mean - body_mean))
    return {"lock": round(float(r.mean()), 3), "lock_min": round(float(r.min()), 3),
            "defects": int((off > np.pi / 2).sum())}


def cmd_run(args) -> None:
    run_missing(RESULTS, args.label, args.config, args.set, CONDITIONS,
                seed_range(args.seeds), args.duration, args.nthread, record="full",
                extra=lambda r: locking(r.timeseries))


def cmd_table(args) -> None:
    labels, rows = rows_by_label(RESULTS)
    print("| setting | condition | runs | converged | lock (mean) | runs with every pair "
          "locked (lock_min > 0.9) | defects (mean) | IPD std (mean) |")
    print("|---|---|---|---|---|---|---|---|")
    for lab in labels:
        for name, *_ in CONDITIONS:
            rs = [r for r in rows[lab] if r["condition"] == name and r["status"] == "ok"]
            if not rs:
                continue
            conv = sum(r["pattern"] != "not_converged" for r in rs)
            held = sum(r["lock_min"] > 0.9 for r in rs)
            print(f"| {lab} | {name} | {len(rs)} | {conv} | "
                  f"{np.mean([r['lock'] for r in rs]):.2f} | {held} | "
                  f"{np.mean([r['defects'] for r in rs]):.1f} | "
                  f"{np.mean([r['ipd_std'] for r in rs]):.2f} |")


def main(argv=None) -> int:
    return cli(__doc__, cmd_run, cmd_table, seeds="0-9", argv=argv)


if __name__ == "__main__":
    sys.exit(main())
