"""Which findings any measured body holds: the 23 findings of every reproduction store
given, pooled over its trials and on each single trial, as one matrix. Nothing is
simulated; seconds per store.

The point is the findings no setting has held. If k findings fail on every store, a
setting of the same kind can hold at most 23 - k: the issue's 18 needs one of those k
to move, whatever the calibration finds among the others.

    python calibration/probes/findings_matrix.py docs/reproduction/store.db \\
        docs/reproduction-pgs/store.db docs/reproduction-pgs-trial1/store.db \\
        docs/reproduction-rigid/store.db docs/reproduction-foot-pressure/store.db \\
        docs/reproduction-findings-pgs-trial12/store.db \\
        docs/reproduction-findings-pgs-trial16/store.db \\
        docs/reproduction-findings2-pgs-trial17/store.db \\
        calibration/probes/switch-hold-force.db calibration/probes/switch-category4-code.db \\
        calibration/probes/findings-pgs-trial16-hold.db \\
        calibration/probes/findings-pgs-12to9-exp1.db \\
        calibration/probes/findings-pgs-trial16-slide0.6.db \\
        docs/reproduction-segments/store.db calibration/probes/mass-points-grid.db \\
        > calibration/probes/findings_matrix.md

Cells: Y holds pooled over the store's trials, y holds on at least one single trial only,
. fails on all, blank: the store cannot tell (one experiment's grid only).
"""

from __future__ import annotations

import sys
from pathlib import Path

from probe_common import stores_main
from seed_spread import judged, load

from centipede.sweep.report import FINDINGS


def verdicts(store: Path) -> tuple[dict[str, str], int]:
    """finding -> cell (Y, y, . or blank) and the store's number of trials."""
    views, _ = load(store)
    pooled = judged(views, None)
    single = [judged(views, (k,)) for k in range(views.trials)] if views.trials > 1 else []
    cells = {}
    for fid, *_ in FINDINGS:
        if pooled[fid] is None:
            cells[fid] = ""
        elif pooled[fid]:
            cells[fid] = "Y"
        else:
            cells[fid] = "y" if any(s[fid] for s in single) else "."
    return cells, views.trials


def _label(store: Path) -> str:
    return store.parent.name if store.name == "store.db" else store.stem


def matrix(stores: list[Path]) -> str:
    cols = [(_label(s), *verdicts(s)) for s in stores]
    head = "| finding | " + " | ".join(f"{c} ({n})" for c, _, n in cols) + " | held pooled |"
    lines = [head, "|---" * (len(cols) + 2) + "|"]
    never = []
    for fid, *_ in FINDINGS:
        row = [cells[fid] for _, cells, _ in cols]
        told = [c for c in row if c]
        held = sum(c == "Y" for c in row)
        if told and held == 0:
            never.append(fid + ("" if "y" not in row else " (y)"))
        lines.append(f"| {fid} | " + " | ".join(row) + f" | {held} of {len(told)} |")
    totals = [sum(c == "Y" for c in cells.values()) for _, cells, _ in cols]
    lines.append("| **held** | " + " | ".join(map(str, totals)) + " | |")
    lines += ["", f"Held pooled by no store ({len(never)}; '(y)': on some single trial): "
              + ", ".join(never), f"So a body like these holds at most "
              f"{len(FINDINGS) - len(never)} of {len(FINDINGS)} unless one of them moves."]
    return "\n".join(lines)


def main(argv=None) -> int:
    return stores_main(__doc__, matrix, argv)


if __name__ == "__main__":
    sys.exit(main())
