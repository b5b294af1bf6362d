"""Circular statistics and foot contact: what people read next to the classifier's
linear statistics (which stay exactly as the study defined them)."""

import math

import numpy as np
import pytest

from centipede import measures
from centipede.classify import classify

T, N = 300, 12


def _antiphase(jitter: float = 0.3, seed: int = 0) -> dict:
    """Left and right legs in anti-phase (CPD = pi + noise), a retrograde wave of 0.5 rad
    per segment, a body that does not move."""
    rng = np.random.default_rng(seed)
    t = np.arange(T) * 0.02
    right = math.pi * t[:, None] + 0.5 * np.arange(N)[None, :]
    left = right + math.pi + rng.uniform(-jitter, jitter, (T, N))
    front = np.zeros((T, N, 3))
    front[..., 0] = np.arange(N) + 1.0
    back = front.copy()
    back[..., 0] -= 1.0
    return {"t": t, "phase_left": np.mod(left, 2 * math.pi),
            "phase_right": np.mod(right, 2 * math.pi), "segment_front": front,
            "segment_back": back}


def test_circular_mean_of_antiphase_is_pi_where_the_linear_mean_is_not():
    ts = _antiphase()
    m = measures.summarize(ts)
    # the linear mean of wrapped angles near +-pi is near 0 with a huge std...
    assert abs(m["cpd_mean"]) < 1.0 and m["cpd_std"] > 2.0
    # ...while the circular mean says anti-phase, and R that the segments agree
    assert abs(abs(m["cpd_circ_mean"]) - math.pi) < 0.05
    assert m["cpd_circ_r"] > 0.95
    assert m["ipd_circ_mean"] == pytest.approx(-0.5, abs=0.02)      # retrograde
    assert m["ipd_circ_r"] > 0.9


def test_classifier_statistics_unchanged_by_the_circular_ones():
    ts = _antiphase()
    m = measures.summarize(ts)
    tail = {k: v[-200:] for k, v in ts.items() if k != "t"}
    steps = measures.per_step(tail)
    for k in ("ipd_mean", "ipd_std", "cpd_mean", "cpd_std", "undulation_mean",
              "segment_length_std"):
        assert m[k] == float(np.mean(steps[k]))                      # bit for bit
    lin = {k: m[k] for k in ("ipd_mean", "ipd_std", "cpd_mean", "cpd_std",
                             "undulation_mean", "segment_length_std")}
    assert classify(m) == classify(lin)


def test_circular_basics():
    mean, r = measures.circular(np.array([math.pi - 0.1, -math.pi + 0.1]))
    assert abs(abs(mean) - math.pi) < 1e-9 and r == pytest.approx(math.cos(0.1))
    mean, r = measures.circular(np.array([0.0, math.pi / 2, math.pi, -math.pi / 2]))
    assert r == pytest.approx(0.0, abs=1e-12)                       # spread all round
    mean, r = measures.circular_per_step(np.full((5, 3, 2), 1.0))
    assert mean.shape == r.shape == (5,) and np.allclose(mean, 1.0) and np.allclose(r, 1)


def test_circular_stats_use_the_last_200_steps():
    ts = _antiphase(jitter=0.0)
    ts["phase_left"][:-200] = ts["phase_right"][:-200]               # in phase early on
    m = measures.summarize(ts)
    assert abs(abs(m["cpd_circ_mean"]) - math.pi) < 1e-9 and m["cpd_circ_r"] > 0.999


def test_feet_in_contact_counts_positive_forces_over_the_window():
    ts = _antiphase()
    left = np.zeros((T, N))
    right = np.zeros((T, N))
    left[-200:, :3] = 5.0                     # 3 of 24 feet touch in the window
    right[:-200] = 1.0                        # before the window: all right feet (ignored)
    ts.update(foot_force_left=left, foot_force_right=right)
    assert measures.feet_in_contact(ts).shape == (T,)
    assert measures.summarize(ts)["feet_in_contact"] == pytest.approx(3 / 24)


def test_phenomenon_rules():
    from centipede.measures import shows
    ok = {"status": "ok", "pattern": "retrograde_high", "distance": 3.5}
    fell = {"status": "fell", "pattern": None, "distance": 0.2}
    assert shows("pattern:in_phase|retrograde", ok) and not shows("pattern:direct", ok)
    assert not shows("pattern:retrograde", fell)
    assert shows("climb>=3", ok) and not shows("climb<1", ok)
    assert shows("held", ok) and not shows("held", fell) and not shows("climb<1", fell)
    with pytest.raises(ValueError, match="rule"):
        shows("fast", ok)
