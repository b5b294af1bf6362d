"""Whether a larger muscle share of the axial stiffness between segments makes A+C's
low-β climb peristaltic (finding 3.8) without the trunk flying apart at high β.

3.8 wants A+C's climbing patterns to be retrograde or peristaltic in >= 90 % of its
converged conditions. On the findings study's trials A+C climbs in phase at β 0.4 on
every incline: its segments contract, but their length's std over the body (0.0115 on
trial 16) stays under the classifier's 0.02, and that std grows linearly with β. The
original code's reading of category 4 (the back/belly links with the muscles' values)
contracts more and climbs peristaltic there, but it also softens the trunk's pitch (the
links' lever arm) four-fold, and on the grid 67 of its 384 climbing runs flew apart at β
2.7-3.1: a softly bending column under a large axial pull buckles. ``physics.link_slide_scale``
scales only the passive links' axial spring and damper of the segments body (the
muscles' share of the axial stiffness: 2 kp / (2 kp + s * 11000), 0.17 on trial 16 at s
= 1), leaving pitch, roll and yaw as they were: a rigid octahedron lacks the
intra-segment compliance in series with those links that the original's mass points
have.

Conditions (seeds 0-2): A+C on the pole at β 0.4 with inclines 0, 45 and 90 (the
in-phase cells), A+C at β 2.5 on the vertical pole (the environment switch's climb), C
and A+C at β 3.1 on inclines 0 and 90 (where the code's reading flew apart), A at β 2.5
on the vertical pole (finding 3.3 wants A to climb less than half as far as C), and on the
plane A+C β 2.5 legs 1.5 (the switch's retrograde walk), A β 2 legs 3 (retrograde) and C
β 2 legs 3 (in phase). Legs 1.5 on the pole, as in Exp. 3.

    nice python calibration/probes/link_slide.py run --label trial16 \\
        --config calibration/findings-pgs-trial16.toml
    nice python calibration/probes/link_slide.py run --label trial16+slide0.5 \\
        --config calibration/findings-pgs-trial16.toml --set physics.link_slide_scale=0.5
    python calibration/probes/link_slide.py table

The same conditions for the controller's gamma on trial 17 of the two-trial findings
study (`--label trial17+gamma0.01 --config calibration/findings2-pgs-trial17.toml --set
controller.gamma=0.01`, and 0.0075) and for the mass-point body with trial 17's legs
(`--label mass_points+trial17 --config calibration/mass-points-trial17.toml`);
docs/body-models.md, "The controller's own constants".

Output: one JSON line per run in link_slide.jsonl (probe_common.run_missing's fields);
36 runs a setting.
"""

from __future__ import annotations

import sys
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from probe_common import cli, rows_by_label, run_chosen, short_pattern

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "link_slide.jsonl"


def _climb(incline: float) -> dict:
    return {"scenario": "climb", "incline": incline}


# (name, variant, beta, leg length, more keywords)
CONDITIONS = [
    *[(f"climb_AC_b0.4_i{i:g}", "A+C", 0.4, 1.5, _climb(i)) for i in (0.0, 45.0, 90.0)],
    ("climb_AC_b2.5_i90", "A+C", 2.5, 1.5, _climb(90.0)),
    *[(f"climb_{v.replace('+', '')}_b3.1_i{i:g}", v, 3.1, 1.5, _climb(i))
      for v in ("C", "A+C") for i in (0.0, 90.0)],
    ("climb_A_b2.5_i90", "A", 2.5, 1.5, _climb(90.0)),
    ("walk_AC_b2.5_L1.5", "A+C", 2.5, 1.5, {}),
    ("walk_A_b2_L3", "A", 2.0, 3.0, {}),
    ("walk_C_b2_L3", "C", 2.0, 3.0, {}),
]


def cmd_run(args) -> None:
    run_chosen(RESULTS, CONDITIONS, args)


def cmd_table(args) -> None:
    labels, rows = rows_by_label(RESULTS)
    names = [c[0] for c in CONDITIONS]
    print("| setting | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for lab in labels:
        by = defaultdict(list)
        for r in rows[lab]:
            by[r["condition"]].append(r)
        cells = []
        for n in names:
            rs = by.get(n, [])
            if not rs:
                cells.append("")
                continue
            pats = Counter(short_pattern(r["pattern"] or r["status"]) for r in rs)
            sl = [r["segment_length_std"] for r in rs if r.get("segment_length_std") is not None
                  and r["status"] == "ok"]
            dist = [r["distance"] for r in rs if r["distance"] is not None]
            cells.append(" ".join(f"{k} {v}" for k, v in pats.most_common())
                         + (f", sl {np.mean(sl):.3f}" if sl else "")
                         + (f", d {np.mean(dist):.1f}" if dist else ""))
        print(f"| {lab} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    sys.exit(cli(__doc__, cmd_run, cmd_table, seeds="0-2", conditions=True))
