"""Whether A and A+C converge at β 0 with short and middle legs: the runs behind finding
1.11 of the reproduction ("β = 0 still converges, to direct waves for A and A+C").

At β 0 the body controller does nothing (c = β tanh(γN) = 0): the muscles hold their rest
length, and the only coupling between the legs is the angle detector reading how the
legs' own pushing bends the trunk. Every body calibrated so far converges there (to
direct waves) with legs 5.5 and longer and not with legs 4.5 and shorter (the
leg-length grid's β 0 row), one leg length short of finding 1.11's "at least half of the
nine". This probe runs A and A+C at β 0 with legs 2.5, 3.5 and 4.5 (and legs 6.5 as a
control that converges) for a config with overrides, and prints per condition the
patterns over seeds and the mean std of the ipsilateral phase differences (the
classifier's test: below 0.7 a wave has formed), and how many of the six short-leg cells
converge by the report's rule (a cell's pattern is its most frequent converged one: one
converged seed of three is enough). With 3 trials of the medium grid, finding 1.11 needs
five of the nine leg lengths to converge for A and for A+C: those of 5.5 and longer plus
one of 1-4.5.

    nice python calibration/probes/beta0.py run --label trial16 \\
        --config calibration/findings-pgs-trial16.toml
    nice python calibration/probes/beta0.py run --label trial16+yaw0.35 \\
        --config calibration/findings-pgs-trial16.toml --set physics.link_yaw_scale=0.35
    python calibration/probes/beta0.py table

The controller's own constants go the same way (trial 17 of the two-trial findings
study, seeds 0-9 for sigma_a 4.5, 6.75 and 13.5, seeds 0-2 for the others):

    nice python calibration/probes/beta0.py run --label trial17+sigma_a6.75 \
        --config calibration/findings2-pgs-trial17.toml --set controller.sigma_a=6.75 \
        --seeds 0-9

and the mass-point body with trial 17's legs (`--label mass_points+trial17 --config
calibration/mass-points-trial17.toml`); docs/body-models.md, "The controller's own
constants".

Output: one JSON line per run in beta0.jsonl (the fields of direct_band.jsonl); a
(label, condition, seed) already stored with the same key is not run again. 24 runs a
setting on seeds 0-2.
"""

from __future__ import annotations

import sys
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from probe_common import cli, rows_by_label, run_chosen, short_pattern

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "beta0.jsonl"

LEGS = (2.5, 3.5, 4.5, 6.5)
# (name, variant, beta, leg length)
CONDITIONS = [(f"{v}_b0_L{leg}", v, 0.0, leg) for v in ("A", "A+C") for leg in LEGS]


def cmd_run(args) -> None:
    run_chosen(RESULTS, CONDITIONS, args)


def cmd_table(args) -> None:
    labels, rows = rows_by_label(RESULTS)
    names = [c[0] for c in CONDITIONS]
    print("| setting | " + " | ".join(names) + " | short-leg cells converged (of 6) |")
    print("|---|" + "---|" * (len(names) + 1))
    for lab in labels:
        by = defaultdict(list)
        for r in rows[lab]:
            by[r["condition"]].append(r)
        cells, conv = [], 0
        for n in names:
            rs = by.get(n, [])
            if not rs:
                cells.append("")
                continue
            pats = Counter(short_pattern(r["pattern"] or r["status"]) for r in rs)
            std = np.mean([r["ipd_std"] for r in rs if r["ipd_std"] is not None])
            if not n.endswith("L6.5") and any(k != "nc" for k in pats):
                conv += 1           # the report's rule: a condition's pattern is its most
                                    # frequent converged one, blank only if none converged
            cells.append(" ".join(f"{k} {v}" for k, v in pats.most_common())
                         + f", std {std:.2f}")
        print(f"| {lab} | " + " | ".join(cells) + f" | {conv} |")


def main(argv=None) -> int:
    return cli(__doc__, cmd_run, cmd_table, seeds="0-2", conditions=True, argv=argv)


if __name__ == "__main__":
    sys.exit(main())
