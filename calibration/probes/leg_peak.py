"""Where walking distance peaks in leg length: the runs behind finding 1.3 of the
reproduction ("the fastest legs are about 5.5-6.5 long", docs/reproduction/REPORT.md).

Every body calibrated so far walks farther the longer its legs, up to the grid's 8.75
(distance about proportional to leg length). This probe runs the three variants at four
β (0.4, 1.3, 2.2, 3.1: the medium grid's β every other step) and five long leg lengths
(4.5, 5.5, 6.5, 7.5, 8.75) for a config with overrides, and prints per setting the mean
distance per leg length (over β and variants, as finding 1.3 reads it), the leg length
where it peaks overall and per variant, and the ratio of the distance at legs 8.75 to
that at 6.5 (below 1: the long legs have turned slower); and, for A, the highest β where
most seeds walk a direct wave (finding 1.7 wants 1-2 with long legs; "none": no direct
wave at β ≥ 0.4) and the distance of A's direct runs over its retrograde ones (1.9 wants
below 0.5). A physics lever's effect is measured here before it goes into a calibration.

    nice python calibration/probes/leg_peak.py run --label trial12 \\
        --config calibration/findings-pgs-trial12.toml
    nice python calibration/probes/leg_peak.py run --label trial12+legrot0.08 \\
        --config calibration/findings-pgs-trial12.toml --set physics.leg_rot_scale=0.08
    python calibration/probes/leg_peak.py table

Trial 17 of the two-trial findings study and its controller's gamma at 0.0075 and 0.01
(`--label trial17+gamma0.01 --config calibration/findings2-pgs-trial17.toml --set
controller.gamma=0.01`) are stored too; docs/body-models.md, "The controller's own
constants".

Output: one JSON line per run in leg_peak.jsonl (the fields of direct_band.jsonl); a
(label, condition, seed) already stored with the same key is not run again. 60 runs a
seed: about a minute a seed of the PGS body here with 2 threads, two of the Newton body.
"""

from __future__ import annotations

import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from probe_common import cli, rows_by_label, run_chosen

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "leg_peak.jsonl"

VARIANTS = ("A", "C", "A+C")
BETAS = (0.4, 1.3, 2.2, 3.1)
LEGS = (4.5, 5.5, 6.5, 7.5, 8.75)
# (name, variant, beta, leg length)
CONDITIONS = [(f"{v}_b{b}_L{leg}", v, b, leg) for v in VARIANTS for b in BETAS for leg in LEGS]


def cmd_run(args) -> None:
    run_chosen(RESULTS, CONDITIONS, args)


def summarise(rows) -> dict:
    """One setting's runs -> mean distance per leg (over β, variants and seeds), the peak
    leg overall and per variant, the 8.75 / 6.5 ratio, the runs that did not finish."""
    cond = {c[0]: c for c in CONDITIONS}
    by_leg, by_var_leg = defaultdict(list), defaultdict(list)
    bad = 0
    for r in rows:
        _, v, _, leg = cond[r["condition"]]
        if r["status"] != "ok" or r["distance"] is None:
            bad += 1
            continue
        by_leg[leg].append(r["distance"])
        by_var_leg[(v, leg)].append(r["distance"])
    mean = {leg: float(np.mean(by_leg[leg])) for leg in LEGS if by_leg[leg]}
    peak = max(mean, key=mean.get) if mean else None
    per_var = {}
    for v in VARIANTS:
        m = {leg: np.mean(by_var_leg[(v, leg)]) for leg in LEGS if by_var_leg[(v, leg)]}
        per_var[v] = max(m, key=m.get) if m else None
    ratio = mean[8.75] / mean[6.5] if 8.75 in mean and 6.5 in mean else None
    seeds = sorted({r["seed"] for r in rows})
    # A's direct waves (findings 1.7 and 1.9 read on these conditions): the highest β of
    # a condition where most of A's seeds walk a direct wave, and A's mean distance of
    # its direct runs over that of its retrograde runs
    pats, dist = defaultdict(list), {"direct": [], "retrograde": []}
    for r in rows:
        _, v, b, leg = cond[r["condition"]]
        if v != "A":
            continue
        fam = (r.get("pattern") or "").split("_")[0]
        pats[(b, leg)].append(fam)
        if fam in dist and r["distance"] is not None:
            dist[fam].append(r["distance"])
    direct_b = [b for (b, leg), f in pats.items() if 2 * f.count("direct") > len(f)]
    direct_ratio = (float(np.mean(dist["direct"]) / np.mean(dist["retrograde"]))
                    if dist["direct"] and dist["retrograde"] else None)
    return {"mean": mean, "peak": peak, "per_variant": per_var, "ratio": ratio,
            "seeds": seeds, "not_ok": bad, "direct_to": max(direct_b, default=None),
            "direct_ratio": direct_ratio}


def cmd_table(args) -> None:
    labels, by = rows_by_label(RESULTS)
    print("| setting | seeds | " + " | ".join(f"L {leg}" for leg in LEGS)
          + " | peak (A, C, A+C) | 8.75 / 6.5 | A direct to β | A direct / retro |")
    print("|---|---|" + "---|" * len(LEGS) + "---|---|---|---|")
    for lab in labels:
        s = summarise(by[lab])
        seeds = f"{s['seeds'][0]}-{s['seeds'][-1]}" if s["seeds"] else ""
        cells = [f"{s['mean'][leg]:.0f}" if leg in s["mean"] else "" for leg in LEGS]
        pv = ", ".join(str(s["per_variant"][v]) for v in VARIANTS)
        ratio = f"{s['ratio']:.2f}" if s["ratio"] is not None else ""
        extra = f" ({s['not_ok']} not ok)" if s["not_ok"] else ""
        to = "none" if s["direct_to"] is None else f"{s['direct_to']:g}"
        dr = "" if s["direct_ratio"] is None else f"{s['direct_ratio']:.2f}"
        print(f"| {lab}{extra} | {seeds} | " + " | ".join(cells)
              + f" | **{s['peak']}** ({pv}) | {ratio} | {to} | {dr} |")


def main(argv=None) -> int:
    return cli(__doc__, cmd_run, cmd_table, seeds="0-1", argv=argv)


if __name__ == "__main__":
    sys.exit(main())
