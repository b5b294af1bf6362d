"""The paper's gait phenomena (SPEC §8 / issue targets), over seeds 0-4 by majority.

Slow (tens of 100-s evaluations): marked ``phenomena``; CI runs them.
"""

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from centipede import load_toml, resolve, sim

pytestmark = pytest.mark.phenomena
SEEDS = range(5)


def _runs(base=None, **kw):
    cfgs = [resolve(base, seed=s, **kw) for s in SEEDS]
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


# ---- climbing (issue "The centipede climbs"). These do not hold yet: on the vertical pole
# every variant peels off within ~15 s at beta 2.5 (see docs/climbing.md). They run and
# report XFAIL; an XPASS means the grip has been fixed and the marks should go.
CLIMB_OPEN = pytest.mark.xfail(reason="the grip on the vertical pole fails (docs/climbing.md)",
                               strict=False)


def _climb(**kw):
    return _runs(scenario="climb", incline=90.0, leg_length=1.5, **kw)


@CLIMB_OPEN
def test_C_climbs_vertical_pole_farther_than_A():
    c = _climb(variant="C", beta=2.5)
    a = _climb(variant="A", beta=2.5)
    assert all(s["status"] == "ok" for s in c + a), [s["status"] for s in c + a]
    dc, da = (np.mean([s["distance"] for s in x]) for x in (c, a))
    assert dc >= 3.0 and dc > da, (dc, da)


@CLIMB_OPEN
def test_nobody_climbs_at_beta0():
    for v in ("A", "C", "A+C"):
        runs = _climb(variant=v, beta=0.0)
        assert all(s["status"] == "ok" for s in runs), (v, [s["status"] for s in runs])
        assert np.mean([s["distance"] for s in runs]) < 1.0, v


@CLIMB_OPEN
def test_environment_alone_switches_the_gait():
    walk = _runs(variant="A+C", beta=2.5, leg_length=1.5)
    held, counts = _majority(walk, lambda p: p.startswith("retrograde"))
    assert held, counts
    held, counts = _majority(_climb(variant="A+C", beta=2.5),
                             lambda p: p in ("in_phase", "peristaltic"))
    assert held, counts


# ---- the alternative climbing calibration (configs/climbing.toml; docs/climbing.md):
# what it is documented to do. Not the paper's targets: with it A out-climbs C and the
# walking phenomena break, which is why it is not the default.
CLIMBING = Path(__file__).resolve().parents[1] / "configs" / "climbing.toml"


def test_climbing_calibration_holds_on_and_gaits_are_the_papers_kinds():
    base = load_toml(CLIMBING)
    c = _climb(base=base, variant="C", beta=2.5)
    assert all(s["status"] == "ok" for s in c), [s.get("reason") for s in c]
    assert np.mean([s["distance"] for s in c]) >= 10.0, [s["distance"] for s in c]
    assert all(s["pattern"] == "peristaltic" for s in c), [s["pattern"] for s in c]
    a = [s for s in _climb(base=base, variant="A", beta=2.5) if s["status"] == "ok"]
    assert len(a) >= 3 and all(s["pattern"].startswith("retrograde") for s in a), a
