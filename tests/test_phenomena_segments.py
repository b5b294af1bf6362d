"""What the compliant segments body is measured to reproduce, seeds 0-9, each phenomenon
held in >= 7 of 10 (the issue's bar), for the body with the default physics
(body.model = "segments") and calibrated (configs/segments-calibrated.toml;
docs/body-models.md, "Calibrating the segments body").

Slow (the 360-DoF body; about 160 100-s evaluations in all): marked ``phenomena``. The
walking phenomena the default-physics body does not hold (A at beta 0 leg 6 direct, A+C at
beta 2.5 leg 1.5 retrograde) and the calibrated body's one miss (A+C at beta 2.5 leg 1.5
retrograde, 0 of 10, in phase) are in the scorecard, not here.
"""

from pathlib import Path

import numpy as np
import pytest

from centipede import load_toml, measures, resolve, sim

pytestmark = pytest.mark.phenomena
SEEDS = range(10)
CALIBRATED = Path(__file__).resolve().parents[1] / "configs" / "segments-calibrated.toml"
BODIES = {"segments": lambda: {"body": {"model": "segments"}},
          "segments-calibrated": lambda: load_toml(CALIBRATED)}
WALKING = {
    "A-beta2-leg3-retrograde": (dict(variant="A", beta=2.0, leg_length=3.0),
                                "pattern:retrograde"),
    "A-beta0-leg6-direct": (dict(variant="A", beta=0.0, leg_length=6.0), "pattern:direct"),
    "C-beta2-leg3-in-phase": (dict(variant="C", beta=2.0, leg_length=3.0),
                              "pattern:in_phase|peristaltic"),
    "AC-beta3-leg8-in-phase": (dict(variant="A+C", beta=3.0, leg_length=8.0),
                               "pattern:in_phase|peristaltic"),
}


def _runs(body, **kw):
    base = BODIES[body]()
    cfgs = [resolve(base, seed=s, **kw) for s in SEEDS]
    return [r.summary for r in sim.run_batch(cfgs, nthread=2, record="tail")]


def _climb(body, **kw):
    return _runs(body, scenario="climb", incline=90.0, leg_length=1.5, **kw)


def _hits(runs, rule):
    """Runs that ended ok and show the phenomenon (measures.shows)."""
    return sum(s["status"] == "ok" and measures.shows(rule, s) for s in runs)


@pytest.mark.parametrize("body", list(BODIES))
def test_C_climbs_the_vertical_pole_farther_than_A(body):
    c, a = _climb(body, variant="C", beta=2.5), _climb(body, variant="A", beta=2.5)
    assert _hits(c, "climb>=3") >= 7, [(s["status"], s["distance"]) for s in c]
    dc, da = (np.mean([s["distance"] or 0.0 for s in x]) for x in (c, a))
    assert dc >= 3.0 and dc > da, (dc, da)


@pytest.mark.parametrize("body", list(BODIES))
def test_AC_climbs_in_phase_or_peristaltic(body):
    runs = _climb(body, variant="A+C", beta=2.5)
    assert _hits(runs, "pattern:in_phase|peristaltic") >= 7, \
        [(s["status"], s["pattern"]) for s in runs]


@pytest.mark.parametrize("body", list(BODIES))
@pytest.mark.parametrize("variant", ["A", "C", "A+C"])
def test_nobody_climbs_at_beta0(body, variant):
    runs = _climb(body, variant=variant, beta=0.0)
    assert _hits(runs, "climb<1") >= 7, [(s["status"], s["distance"]) for s in runs]


@pytest.mark.parametrize("name", list(WALKING))
def test_calibrated_walking(name):
    kw, rule = WALKING[name]
    runs = _runs("segments-calibrated", **kw)
    assert _hits(runs, rule) >= 7, [s["pattern"] for s in runs]


def test_calibrated_feet_touch_the_ground_in_the_default_walk():
    runs = _runs("segments-calibrated")
    assert np.mean([s["feet_in_contact"] for s in runs]) >= 0.25
