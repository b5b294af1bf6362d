"""How far one seed's findings count is from the three-trial one: the noise of the
findings objective (calibration/findings-targets.toml scores a setting on seed 0 alone).

For each reproduction store given (a `centipede reproduce --grid medium --trials 3`
output), the 23 findings are evaluated by the report's own functions on the trials
pooled (what REPORT.md says), on each single trial (seed 0, 1, 2: what a one-trial
objective sees) and on each pair of trials, and the counts printed with the findings
that flip between them. Nothing is simulated; seconds per store.

    python calibration/probes/seed_spread.py docs/reproduction/store.db \\
        docs/reproduction-pgs/store.db docs/reproduction-pgs-trial1/store.db \\
        docs/reproduction-rigid/store.db docs/reproduction-foot-pressure/store.db \\
        docs/reproduction-findings-pgs-trial12/store.db \\
        docs/reproduction-findings-pgs-trial16/store.db \\
        docs/reproduction-findings2-pgs-trial17/store.db > calibration/probes/seed_spread.txt

Output: seed_spread.txt. The bodies the findings study did not pick hold about as many
findings on seed 0 as on seeds 1 and 2 (the default 11, 11, 12); the study's two best
hold 16-17 on seed 0 and 10-11 on seed 1, and the two-trial study's trial 17 17 on
seed 0, 12 on seed 1: a study scored on seed 0 alone selects seed 0's
luck (docs/body-models.md, "A calibration against the findings").
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

from probe_common import stores_main

from centipede.calibrate.objective import Views, _judge
from centipede.sweep import data
from centipede.sweep.report import FINDINGS

EXPERIMENTS = ("leg-length", "climb")


def judged(views: Views, trials) -> dict[str, bool | None]:
    """Each finding on the given trials (None: all pooled): holds, does not, or None
    where the store cannot tell (a store with one experiment's grid, e.g. a reproduction
    stopped after Exp. 1, cannot tell the other's)."""
    d = views.get(tuple(views.datasets), trials)
    return {fid: _judge(fid, d)[0] for fid, *_ in FINDINGS}


def _held(views: Views, trials) -> set[str]:
    return {fid for fid, ok in judged(views, trials).items() if ok is True}


def load(store: Path) -> tuple[Views, list[str]]:
    """The store's finished experiments as the objective's views, and their names."""
    with data.reading(store) as st:
        have = [e for e in EXPERIMENTS if e in st.experiments()
                and _complete(st, e)]
        return Views({e: data.load_dataset(st, e) for e in have}), have


def spread(store: Path) -> str:
    views, have = load(store)
    n = views.trials
    verdicts = judged(views, None)
    pooled = {fid for fid, ok in verdicts.items() if ok is True}
    told = sum(ok is not None for ok in verdicts.values())
    of = f"{len(FINDINGS)}" if told == len(FINDINGS) else f"the {told} it can tell"
    if len(have) < len(EXPERIMENTS):
        of += f" ({', '.join(have) or 'no'} grid only)"
    which = f"trials pooled (0-{n - 1})" if n > 1 else "one trial (0)"
    lines = [f"## {store}", f"{which}: {len(pooled)} of {of}"]
    for k in (1, 2):
        if k >= n:
            break
        for sub in itertools.combinations(range(n), k):
            h = _held(views, sub)
            gain, loss = sorted(h - pooled, key=_order), sorted(pooled - h, key=_order)
            lines.append(f"trials {', '.join(map(str, sub))}: {len(h)}"
                         + (f"  +{' +'.join(gain)}" if gain else "")
                         + (f"  -{' -'.join(loss)}" if loss else ""))
    return "\n".join(lines)


def _complete(st, experiment: str) -> bool:
    """Every run of the experiment's grid in the store is finished."""
    c = st.counts(experiment)
    return c["total"] > 0 and c["pending"] == 0


def _order(fid: str):
    a, b = fid.split(".")
    return int(a), int(b)


def main(argv=None) -> int:
    return stores_main(__doc__, lambda stores: "\n\n".join(spread(s) for s in stores), argv)


if __name__ == "__main__":
    sys.exit(main())
