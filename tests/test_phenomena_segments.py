"""What the segments body (body.model = "segments") is measured to reproduce on the
vertical pole (docs/body-models.md, scorecard), seeds 0-9, each held in >= 7 of 10.

Slow (60 100-s evaluations of the 360-DoF body): marked ``phenomena``. The walking
phenomena it does not yet hold (A at beta 0 leg 6 direct, A+C at beta 2.5 leg 1.5
retrograde) are in the scorecard, not here.
"""

import numpy as np
import pytest

from centipede import resolve, sim

pytestmark = pytest.mark.phenomena
SEEDS = range(10)
SEGMENTS = {"body": {"model": "segments"}}


def _climb(**kw):
    cfgs = [resolve(SEGMENTS, scenario="climb", incline=90.0, leg_length=1.5, seed=s, **kw)
            for s in SEEDS]
    return [r.summary for r in sim.run_batch(cfgs, nthread=2, record="tail")]


def test_segments_C_climbs_the_vertical_pole_farther_than_A():
    c, a = _climb(variant="C", beta=2.5), _climb(variant="A", beta=2.5)
    held = sum(s["status"] == "ok" and s["distance"] >= 3.0 for s in c)
    assert held >= 7, [(s["status"], s["distance"]) for s in c]
    dc = np.mean([s["distance"] or 0.0 for s in c])
    da = np.mean([s["distance"] or 0.0 for s in a])
    assert dc > da, (dc, da)


def test_segments_AC_climbs_in_phase_or_peristaltic():
    runs = _climb(variant="A+C", beta=2.5)
    held = sum(s["status"] == "ok" and s["pattern"] in ("in_phase", "peristaltic")
               for s in runs)
    assert held >= 7, [(s["status"], s["pattern"]) for s in runs]


@pytest.mark.parametrize("variant", ["A", "C", "A+C"])
def test_segments_nobody_climbs_at_beta0(variant):
    runs = _climb(variant=variant, beta=0.0)
    held = sum(s["status"] == "ok" and s["distance"] < 1.0 for s in runs)
    assert held >= 7, [(s["status"], s["distance"]) for s in runs]
