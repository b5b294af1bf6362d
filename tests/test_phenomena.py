"""The paper's gait phenomena (SPEC §8 / issue targets), over seeds 0-4 by majority.

Slow (tens of 100-s evaluations): marked ``phenomena``; CI runs them.
"""

from collections import Counter

import numpy as np
import pytest

from centipede import resolve, sim

pytestmark = pytest.mark.phenomena
SEEDS = range(5)


def _runs(**kw):
    cfgs = [resolve(seed=s, **kw) for s in SEEDS]
    return [r.summary for r in sim.run_batch(cfgs, nthread=2, record="tail")]


def _majority(runs, ok):
    hits = sum(bool(s["pattern"] and ok(s["pattern"])) for s in runs)
    return hits > len(runs) / 2, Counter(s["pattern"] or s["status"] for s in runs)


def test_A_beta2_leg3_retrograde_and_walks():
    runs = _runs(variant="A", beta=2.0, leg_length=3.0)
    held, counts = _majority(runs, lambda p: p.startswith("retrograde"))
    assert held, counts
    assert np.mean([s["distance"] for s in runs]) >= 24.0


def test_A_beta0_leg6_direct():
    held, counts = _majority(_runs(variant="A", beta=0.0, leg_length=6.0),
                             lambda p: p.startswith("direct"))
    assert held, counts


def test_C_beta2_leg3_in_phase():
    held, counts = _majority(_runs(variant="C", beta=2.0, leg_length=3.0),
                             lambda p: p in ("in_phase", "peristaltic"))
    assert held, counts


def test_AC_beta3_leg8_in_phase():
    held, counts = _majority(_runs(variant="A+C", beta=3.0, leg_length=8.0),
                             lambda p: p in ("in_phase", "peristaltic"))
    assert held, counts
