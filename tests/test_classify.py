"""The classifier on synthetic phase patterns: all seven outcomes from arrays."""

import math

import numpy as np
import pytest

from centipede import measures
from centipede.classify import OUTCOMES, classify, most_frequent

T, N = 250, 12


def _synthetic(ipd: float, cpd: float, bend_deg: float, contraction: float,
               noise: float = 0.0, seed: int = 0) -> dict:
    """Phases with a given wave, body points with a given undulation and peristalsis."""
    rng = np.random.default_rng(seed)
    t = np.arange(T) * 0.02
    base = math.pi * t[:, None] - ipd * np.arange(N)[None, :]
    if noise:
        base = base + rng.uniform(-noise, noise, (T, N))
    right = np.mod(base, 2 * math.pi)
    left = np.mod(base + cpd, 2 * math.pi)
    # a chain of unit segments bending alternately by bend_deg; lengths oscillate
    lengths = 1.0 + contraction * np.sin(math.pi * t[:, None] - 1.3 * np.arange(N))
    ang = np.radians(bend_deg) * np.where(np.arange(N) % 2 == 0, 1.0, -1.0)
    heading = np.cumsum(ang)
    back = np.zeros((T, N, 3))
    front = np.zeros((T, N, 3))
    pos = np.zeros((T, 3))
    for i in range(N):
        back[:, i] = pos
        step = np.stack([np.cos(heading[i]) * lengths[:, i],
                         np.sin(heading[i]) * lengths[:, i], np.zeros(T)], axis=-1)
        pos = pos + step
        front[:, i] = pos
    return {"t": t, "phase_left": left, "phase_right": right,
            "segment_front": front, "segment_back": back}


CASES = {
    "in_phase": dict(ipd=-0.8, cpd=0.0, bend_deg=0.5, contraction=0.0),
    "peristaltic": dict(ipd=-0.8, cpd=0.1, bend_deg=0.5, contraction=0.08),
    "direct_low": dict(ipd=0.6, cpd=math.pi, bend_deg=1.0, contraction=0.0),
    "direct_high": dict(ipd=0.6, cpd=math.pi, bend_deg=6.0, contraction=0.0),
    "retrograde_low": dict(ipd=-0.6, cpd=math.pi, bend_deg=1.0, contraction=0.0),
    "retrograde_high": dict(ipd=-0.6, cpd=math.pi, bend_deg=6.0, contraction=0.0),
    "not_converged": dict(ipd=0.0, cpd=math.pi, bend_deg=1.0, contraction=0.0, noise=math.pi),
}


@pytest.mark.parametrize("expected", OUTCOMES)
def test_every_outcome_from_synthetic_arrays(expected):
    m = measures.summarize(_synthetic(**CASES[expected]))
    assert classify(m) == expected


def test_measures_recover_synthetic_values():
    m = measures.summarize(_synthetic(ipd=-0.6, cpd=math.pi, bend_deg=6.0, contraction=0.0))
    assert m["ipd_mean"] == pytest.approx(-0.6, abs=1e-9)
    assert m["ipd_std"] == pytest.approx(0.0, abs=1e-9)
    assert m["undulation_mean"] == pytest.approx(6.0, abs=1e-6)
    assert m["segment_length_std"] == pytest.approx(0.0, abs=1e-9)
    assert not (m["cpd_std"] < 0.7 and abs(m["cpd_mean"]) < 0.6)   # anti-phase


def test_ipd_sign_convention():
    """IPD = wrap(theta_i - theta_{i+1}): a wave reaching the tail last is retrograde."""
    # phase decreasing towards the tail means the tail lags (head leads): retrograde
    ts = _synthetic(ipd=-0.5, cpd=0.0, bend_deg=0.0, contraction=0.0)
    ipd = measures.ipd(ts["phase_left"], ts["phase_right"])
    np.testing.assert_allclose(ipd, -0.5, atol=1e-9)


def test_phase_std_is_circular():
    """[impl]: arithmetic mean of wrapped differences, deviations wrapped around it."""
    d = np.array([[0.3, -0.1, 0.4]])
    mean, std = measures.phase_stats(d)
    assert mean[0] == pytest.approx(0.2)
    assert std[0] == pytest.approx(math.sqrt((0.01 + 0.09 + 0.04) / 3))
    d = np.array([[math.pi - 0.01, -math.pi + 0.01]])
    mean, std = measures.phase_stats(d)
    assert mean[0] == pytest.approx(0.0, abs=1e-12)
    assert std[0] == pytest.approx(math.pi - 0.01)


def test_most_frequent():
    assert most_frequent(["direct_low", "not_converged", "direct_low", "in_phase"]) == \
        "direct_low"
    assert most_frequent(["not_converged", None]) is None
