"""SPEC §6's gait classifier (six patterns + not converged) and its registry."""

from __future__ import annotations

from collections import Counter
from typing import Iterable, Mapping

PATTERNS = ("in_phase", "peristaltic", "direct_low", "direct_high", "retrograde_low",
            "retrograde_high")
NOT_CONVERGED = "not_converged"
OUTCOMES = PATTERNS + (NOT_CONVERGED,)
DESCRIPTIONS = {
    "in_phase": "contralaterally in phase, little peristalsis",
    "peristaltic": "contralaterally in phase, segment lengths vary (peristalsis)",
    "direct_low": "undulatory wave tail -> head, low undulation",
    "direct_high": "undulatory wave tail -> head, high undulation",
    "retrograde_low": "undulatory wave head -> tail, low undulation",
    "retrograde_high": "undulatory wave head -> tail, high undulation",
    NOT_CONVERGED: "no consistent phase relation",
}

CPD_STD_MAX = 0.7
CPD_MEAN_MAX = 0.6
PERISTALSIS_MIN = 0.02
IPD_STD_MAX = 0.7
UNDULATION_MIN = 2.0


def classify(m: Mapping[str, float]) -> str:
    """Pattern from the 200-step means: cpd_mean, cpd_std, ipd_mean, ipd_std,
    undulation_mean (degrees) and segment_length_std."""
    if m["cpd_std"] < CPD_STD_MAX and abs(m["cpd_mean"]) < CPD_MEAN_MAX:
        return "peristaltic" if m["segment_length_std"] > PERISTALSIS_MIN else "in_phase"
    if m["ipd_std"] < IPD_STD_MAX:
        wave = "direct" if m["ipd_mean"] > 0 else "retrograde"
        return f"{wave}_{'high' if m['undulation_mean'] > UNDULATION_MIN else 'low'}"
    return NOT_CONVERGED


def most_frequent(patterns: Iterable[str | None]) -> str | None:
    """A condition's pattern: the most frequent converged one over its trials (ties go to
    the pattern listed first in PATTERNS); None if no trial converged."""
    counts = Counter(p for p in patterns if p in PATTERNS)
    if not counts:
        return None
    top = max(counts.values())
    return next(p for p in PATTERNS if counts.get(p) == top)
