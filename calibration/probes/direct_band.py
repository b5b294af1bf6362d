"""Where A's direct waves end in β: the walking runs that decide findings 1.3, 1.4, 1.7 and
1.9 of the reproduction (docs/reproduction/REPORT.md).

The paper finds A's direct waves up to β ≈ 1.5 with long legs, walking drastically slower
than the retrograde waves above them. The default segments body shows them only up to
β 0.4. This probe runs A with long legs at low and middle β (and two control conditions:
A β 2.2 legs 3, which should stay retrograde, and A β 0 legs 6, direct) for a config with
overrides, and prints per condition the patterns over seeds, the mean distance and the
mean IPD (negative: retrograde, positive: direct), so that a physics lever's effect on
the direct band is measured before it goes into a calibration.

    nice python calibration/probes/direct_band.py run --label default --seeds 0-2
    nice python calibration/probes/direct_band.py run --label yaw0.5 \\
        --set physics.link_yaw_scale=0.48
    python calibration/probes/direct_band.py table

Output: one JSON line per run in direct_band.jsonl (label, overrides, condition, seed,
pattern, distance, ipd_mean, ipd_std, undulation_mean, the run's key); a (label,
condition, seed) already stored with the same key is not run again.
"""

from __future__ import annotations

import sys
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from probe_common import cli, rows_by_label, run_chosen

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "direct_band.jsonl"

# (name, variant, beta, leg length)
CONDITIONS = [
    ("A_b0.4_L6.5", "A", 0.4, 6.5), ("A_b0.9_L6.5", "A", 0.9, 6.5), ("A_b1.3_L6.5", "A", 1.3, 6.5),
    ("A_b0.4_L8.75", "A", 0.4, 8.75), ("A_b0.9_L8.75", "A", 0.9, 8.75),
    ("A_b1.3_L8.75", "A", 1.3, 8.75),
    ("A_b0_L6", "A", 0.0, 6.0),          # control: direct (scorecard)
    ("A_b2.2_L3", "A", 2.2, 3.0),        # control: retrograde (scorecard: β 2)
]


def cmd_run(args) -> None:
    run_chosen(RESULTS, CONDITIONS, args)


def _short(p: str) -> str:
    """retrograde_high -> retroH, not_converged -> nc (a status passes through)."""
    if p == "not_converged":
        return "nc"
    return p.replace("retrograde", "retro").replace("_low", "L").replace("_high", "H")


def cmd_table(args) -> None:
    labels, rows = rows_by_label(RESULTS)
    by = defaultdict(list)
    for lab in labels:
        for r in rows[lab]:
            by[(lab, r["condition"])].append(r)
    names = [c[0] for c in CONDITIONS]
    print("| setting | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for lab in labels:
        cells = []
        for n in names:
            rs = by.get((lab, n), [])
            if not rs:
                cells.append("")
                continue
            pats = Counter(_short(r["pattern"] or r["status"]) for r in rs)
            dist = np.mean([r["distance"] for r in rs if r["distance"] is not None])
            ipd = np.mean([r["ipd_mean"] for r in rs if r["ipd_mean"] is not None])
            cells.append(" ".join(f"{k} {v}" for k, v in pats.most_common())
                         + f", {dist:.0f}, ipd {ipd:+.2f}")
        print(f"| {lab} | " + " | ".join(cells) + " |")


def main(argv=None) -> int:
    return cli(__doc__, cmd_run, cmd_table, seeds="0-2", conditions=True, argv=argv)


if __name__ == "__main__":
    sys.exit(main())
