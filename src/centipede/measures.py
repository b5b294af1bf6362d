"""SPEC §5's measures as pure functions of recorded arrays (a run's ``timeseries.npz``).

Per control step each measure is reduced over segments to a mean and a std; the summary
of a run is the mean of those over the last ``window`` (200) steps.
"""

from __future__ import annotations

import math

import numpy as np

SUMMARY_WINDOW = 200


def wrap(x: np.ndarray) -> np.ndarray:
    """Wrap angles to (-pi, pi]: atan2(sin x, cos x)."""
    return np.arctan2(np.sin(x), np.cos(x))


def phase_stats(diff: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-step mean and std of wrapped phase differences (T, ...) pooled over the rest;
    std = sqrt(mean(wrap(x - mean)^2)) [impl]."""
    d = wrap(diff).reshape(diff.shape[0], -1)
    mean = d.mean(axis=1)
    std = np.sqrt(np.mean(wrap(d - mean[:, None]) ** 2, axis=1))
    return mean, std


def ipd(phase_left: np.ndarray, phase_right: np.ndarray) -> np.ndarray:
    """Ipsilateral phase differences wrap(theta_i - theta_{i+1}), (T, N-1, 2); negative:
    retrograde wave (head to tail), positive: direct wave."""
    th = np.stack([phase_left, phase_right], axis=-1)
    return wrap(th[:, :-1] - th[:, 1:])


def cpd(phase_left: np.ndarray, phase_right: np.ndarray) -> np.ndarray:
    """Contralateral phase differences wrap(theta^L_i - theta^R_i), (T, N)."""
    return wrap(phase_left - phase_right)


def undulation(front: np.ndarray, back: np.ndarray) -> np.ndarray:
    """Angle in degrees between consecutive segment axes (back -> front), (T, N-1)."""
    axis = front - back
    a, b = axis[:, :-1], axis[:, 1:]
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    dot = np.sum(a * b, axis=-1)
    return np.degrees(np.abs(np.arctan2(cross, dot)))


def segment_length(front: np.ndarray, back: np.ndarray) -> np.ndarray:
    """|front - back| of every segment, (T, N)."""
    return np.linalg.norm(front - back, axis=-1)


def per_step(ts: dict) -> dict[str, np.ndarray]:
    """Per-step mean and std over segments of every measure, each (T,)."""
    out = {}
    out["ipd_mean"], out["ipd_std"] = phase_stats(ipd(ts["phase_left"], ts["phase_right"]))
    out["cpd_mean"], out["cpd_std"] = phase_stats(cpd(ts["phase_left"], ts["phase_right"]))
    und = undulation(ts["segment_front"], ts["segment_back"])
    out["undulation_mean"], out["undulation_std"] = und.mean(axis=1), und.std(axis=1)
    sl = segment_length(ts["segment_front"], ts["segment_back"])
    out["segment_length_mean"], out["segment_length_std"] = sl.mean(axis=1), sl.std(axis=1)
    return out


def circular(angles: np.ndarray, axis=None) -> tuple[np.ndarray, np.ndarray]:
    """Circular mean in (-pi, pi] and mean resultant length R in [0, 1] of angles (rad)
    over ``axis`` (all by default): the angle and length of the mean of the unit vectors
    e^{i x}. R = 1: all equal; R near 0: spread all round (the mean then says little).
    Unlike the linear mean of wrapped angles, anti-phase (angles near +-pi) gives a mean
    near +-pi, not near 0."""
    z = np.mean(np.exp(1j * np.asarray(angles, float)), axis=axis)
    return np.angle(z), np.abs(z)


def circular_per_step(diff: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-step circular mean and R of phase differences (T, ...) pooled over the rest."""
    return circular(np.asarray(diff).reshape(diff.shape[0], -1), axis=1)


def feet_in_contact(ts: dict) -> np.ndarray:
    """Per-step share of feet touching anything (recorded contact force > 0), (T,)."""
    touch = np.concatenate([ts["foot_force_left"], ts["foot_force_right"]], axis=1) > 0
    return touch.mean(axis=1)


def summarize(ts: dict, *, window: int = SUMMARY_WINDOW) -> dict[str, float]:
    """200-step means of the per-step measures (fewer if the run is shorter): the
    classifier's linear statistics (``ipd_mean`` ... ``segment_length_std``), plus, for
    people, the circular mean and mean resultant length of IPD and CPD over segments
    and the window (``ipd_circ_mean``, ``ipd_circ_r``, ``cpd_circ_mean``, ``cpd_circ_r``)
    and ``feet_in_contact``, the mean share of feet touching (when foot forces are
    recorded)."""
    tail = {k: v[-window:] for k, v in ts.items() if k != "t"}
    out = {k: float(np.mean(v)) for k, v in per_step(tail).items()}
    for key, fn in (("ipd", ipd), ("cpd", cpd)):
        mean, r = circular(fn(tail["phase_left"], tail["phase_right"]))
        out[f"{key}_circ_mean"], out[f"{key}_circ_r"] = float(mean), float(r)
    if "foot_force_left" in tail:
        out["feet_in_contact"] = float(np.mean(feet_in_contact(tail)))
    return out


def up_slope(incline_deg: float) -> np.ndarray:
    """Unit vector of a pole inclined ``incline_deg`` above the horizontal, heading +x."""
    a = math.radians(incline_deg)
    return np.array([math.cos(a), 0.0, math.sin(a)])


def displacement(head_start: np.ndarray, head_end: np.ndarray, *, climbing: bool,
                 incline_deg: float) -> tuple[float, float]:
    """(distance, height_gain) of the head's front point. Walking: Euclidean displacement;
    climbing: displacement along the pole's up-slope axis (negative when sliding down)."""
    d = np.asarray(head_end, float) - np.asarray(head_start, float)
    height = float(d[2])
    if climbing:
        u = up_slope(incline_deg)
        return float(d[0] * u[0] + d[2] * u[2]), height
    return float(np.linalg.norm(d)), height


def shows(rule: str, summary: dict) -> bool:
    """Whether a run (its summary) shows a phenomenon given as a rule:
    "pattern:<prefix>[|<prefix>]" (its gait starts with one of them), "held" (did not
    fall or go unstable), "climb>=X" (held on and climbed at least X) or "climb<X" (held
    on, climbed less than X). The scorecard and bench/phenomena.py count hits with it."""
    s = summary
    if rule.startswith("pattern:"):
        return bool(s["pattern"]) and s["pattern"].startswith(tuple(rule[8:].split("|")))
    if rule.startswith("climb>="):
        return s["status"] == "ok" and s["distance"] >= float(rule[7:])
    if rule == "held":
        return s["status"] == "ok"
    if rule.startswith("climb<"):
        return s["status"] == "ok" and s["distance"] < float(rule[6:])
    raise ValueError(f"unknown phenomenon rule {rule!r}")
