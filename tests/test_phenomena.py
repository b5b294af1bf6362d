"""The paper's gait phenomena with the default body (the segments body with its
calibrated physics, config.MODEL_PHYSICS; docs/body-models.md, "Calibrating the segments
body") over seeds 0-9, each held in >= 7 of 10 (the issue's bar).

Slow (the 360-DoF body; about 130 100-s evaluations in all): marked ``phenomena``. The
same phenomena with the solver's iterations doubled and its tolerance divided by 10, and
with the timestep halved, are counted by ``bench/phenomena.py --perturb`` (minutes, not
in the suite). The one the default body misses, A+C's retrograde walk at beta 2.5 with
legs 1.5 (0 of 10: it walks in phase), is a strict xfail: an XPASS fails the suite so
that the mark goes once it holds.
"""

import numpy as np
import pytest

from centipede import measures, resolve, sim

pytestmark = pytest.mark.phenomena
SEEDS = range(10)
WALKING = {
    "A-beta2-leg3-retrograde": (dict(variant="A", beta=2.0, leg_length=3.0),
                                "pattern:retrograde"),
    "A-beta0-leg6-direct": (dict(variant="A", beta=0.0, leg_length=6.0), "pattern:direct"),
    "C-beta2-leg3-in-phase": (dict(variant="C", beta=2.0, leg_length=3.0),
                              "pattern:in_phase|peristaltic"),
    "AC-beta3-leg8-in-phase": (dict(variant="A+C", beta=3.0, leg_length=8.0),
                               "pattern:in_phase|peristaltic"),
}


def _runs(**kw):
    cfgs = [resolve(seed=s, **kw) for s in SEEDS]
    return [r.summary for r in sim.run_batch(cfgs, nthread=2, record="tail")]


def _climb(**kw):
    return _runs(scenario="climb", incline=90.0, leg_length=1.5, **kw)


def _hits(runs, rule):
    """Runs that ended ok and show the phenomenon (measures.shows)."""
    return sum(s["status"] == "ok" and measures.shows(rule, s) for s in runs)


def test_the_default_body_is_the_calibrated_segments_body():
    cfg = resolve()
    assert cfg.body.model == "segments"
    assert (cfg.physics.link_yaw_scale, cfg.physics.leg_rot_scale) == (0.9665, 0.1193)


@pytest.mark.parametrize("name", list(WALKING))
def test_walking(name):
    kw, rule = WALKING[name]
    runs = _runs(**kw)
    assert _hits(runs, rule) >= 7, [s["pattern"] for s in runs]


def test_C_climbs_the_vertical_pole_farther_than_A():
    c, a = _climb(variant="C", beta=2.5), _climb(variant="A", beta=2.5)
    assert _hits(c, "climb>=3") >= 7, [(s["status"], s["distance"]) for s in c]
    dc, da = (np.mean([s["distance"] or 0.0 for s in x]) for x in (c, a))
    assert dc >= 3.0 and dc > da, (dc, da)


@pytest.mark.parametrize("variant", ["A", "C", "A+C"])
def test_nobody_climbs_at_beta0(variant):
    runs = _climb(variant=variant, beta=0.0)
    assert _hits(runs, "climb<1") >= 7, [(s["status"], s["distance"]) for s in runs]


def test_environment_switch_AC_climbs_in_phase_or_peristaltic():
    runs = _climb(variant="A+C", beta=2.5)
    assert _hits(runs, "pattern:in_phase|peristaltic") >= 7, \
        [(s["status"], s["pattern"]) for s in runs]


@pytest.mark.xfail(strict=True, reason="the calibrated segments body walks in phase here "
                   "(0 of 10 retrograde; docs/body-models.md, 'The trade')")
def test_environment_switch_AC_walks_retrograde_with_short_legs():
    runs = _runs(variant="A+C", beta=2.5, leg_length=1.5)
    assert _hits(runs, "pattern:retrograde") >= 7, [s["pattern"] for s in runs]


def test_feet_touch_the_ground_in_the_default_walk():
    runs = _runs()
    assert np.mean([s["feet_in_contact"] for s in runs]) >= 0.25
