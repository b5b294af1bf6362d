"""What the rigid body (body.model = "rigid", the default until the segments body replaced
it; configs/rigid.toml) is measured to reproduce: the four walking phenomena, over seeds
0-4 by majority, and what its alternative climbing calibration does.

With its own calibration the rigid body does not hold on to the vertical pole (most
climbing runs fall; docs/climbing.md): the paper's climbing phenomena are the default
body's (tests/test_phenomena.py). Slow (tens of 100-s evaluations): marked ``phenomena``.
"""

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from centipede import load_toml, resolve, sim

pytestmark = pytest.mark.phenomena
SEEDS = range(5)
RIGID = {"body": {"model": "rigid"}}


def _runs(base=None, **kw):
    cfgs = [resolve(base or RIGID, seed=s, **kw) for s in SEEDS]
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


# ---- the alternative climbing calibration (configs/climbing.toml; docs/climbing.md):
# what it is documented to do. Not the paper's targets: with it A out-climbs C and the
# walking phenomena break, which is why it is not the default.
CLIMBING = Path(__file__).resolve().parents[1] / "configs" / "climbing.toml"


def _climb(**kw):
    return _runs(scenario="climb", incline=90.0, leg_length=1.5, **kw)


def test_climbing_calibration_holds_on_and_gaits_are_the_papers_kinds():
    base = load_toml(CLIMBING)
    c = _climb(base=base, variant="C", beta=2.5)
    assert all(s["status"] == "ok" for s in c), [s.get("reason") for s in c]
    assert np.mean([s["distance"] for s in c]) >= 10.0, [s["distance"] for s in c]
    assert all(s["pattern"] == "peristaltic" for s in c), [s["pattern"] for s in c]
    a = [s for s in _climb(base=base, variant="A", beta=2.5) if s["status"] == "ok"]
    assert len(a) >= 3 and all(s["pattern"].startswith("retrograde") for s in a), a
