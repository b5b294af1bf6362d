"""What the calibrated segments body (configs/segments-calibrated.toml; docs/body-models.md,
"Calibrating the segments body") is measured to reproduce, seeds 0-9, each phenomenon held
in >= 7 of 10 (the issue's bar). Its one documented miss, A+C's retrograde walk with legs
1.5 (0 of 10, in phase), is in the scorecard, not here.

Slow (about 100 100-s evaluations of the 360-DoF body): marked ``phenomena``.
"""

from pathlib import Path

import numpy as np
import pytest

from centipede import load_toml, resolve, sim

pytestmark = pytest.mark.phenomena
SEEDS = range(10)
CONFIG = Path(__file__).resolve().parents[1] / "configs" / "segments-calibrated.toml"
WALKING = {
    "A-beta2-leg3-retrograde": (dict(variant="A", beta=2.0, leg_length=3.0), ("retrograde",)),
    "A-beta0-leg6-direct": (dict(variant="A", beta=0.0, leg_length=6.0), ("direct",)),
    "C-beta2-leg3-in-phase": (dict(variant="C", beta=2.0, leg_length=3.0),
                              ("in_phase", "peristaltic")),
    "AC-beta3-leg8-in-phase": (dict(variant="A+C", beta=3.0, leg_length=8.0),
                               ("in_phase", "peristaltic")),
}


def _runs(**kw):
    base = load_toml(CONFIG)
    cfgs = [resolve(base, seed=s, **kw) for s in SEEDS]
    return [r.summary for r in sim.run_batch(cfgs, nthread=2, record="tail")]


def _climb(**kw):
    return _runs(scenario="climb", incline=90.0, leg_length=1.5, **kw)


def _hits(runs, kinds):
    return sum(s["status"] == "ok" and bool(s["pattern"]) and s["pattern"].startswith(kinds)
               for s in runs)


@pytest.mark.parametrize("name", list(WALKING))
def test_walking(name):
    kw, kinds = WALKING[name]
    runs = _runs(**kw)
    assert _hits(runs, kinds) >= 7, [s["pattern"] for s in runs]


def test_C_climbs_the_vertical_pole_farther_than_A():
    c, a = _climb(variant="C", beta=2.5), _climb(variant="A", beta=2.5)
    assert sum(s["status"] == "ok" and s["distance"] >= 3.0 for s in c) >= 7, \
        [(s["status"], s["distance"]) for s in c]
    dc, da = (np.mean([s["distance"] or 0.0 for s in x]) for x in (c, a))
    assert dc >= 3.0 and dc > da, (dc, da)


def test_AC_climbs_in_phase_or_peristaltic():
    runs = _climb(variant="A+C", beta=2.5)
    assert _hits(runs, ("in_phase", "peristaltic")) >= 7, [s["pattern"] for s in runs]


@pytest.mark.parametrize("variant", ["A", "C", "A+C"])
def test_nobody_climbs_at_beta0(variant):
    runs = _climb(variant=variant, beta=0.0)
    assert sum(s["status"] == "ok" and s["distance"] < 1.0 for s in runs) >= 7, \
        [(s["status"], s["distance"]) for s in runs]


def test_feet_touch_the_ground_in_the_default_walk():
    runs = _runs()
    assert np.mean([s["feet_in_contact"] for s in runs]) >= 0.25
