"""``centipede calibrate``: calibration as a reproducible, resumable Optuna study.

    from centipede import calibrate
    space = calibrate.load_space("calibration/space.toml")
    targets = calibrate.load_targets("calibration/targets.toml")
    res = calibrate.calibrate(space=space, targets=targets, trials=200, workers=2,
                              study="S.db", out="DIR")

Pipeline: space (parameters as data) -> targets (conditions and findings as data) ->
objective (runs through the sweep engine, robust score) -> study (Optuna, SQLite,
resume) -> outputs (best.toml, trials.csv, figures, CALIBRATION.md). Optuna is imported
only when a study runs (the ``[calibrate]`` extra).
"""

from __future__ import annotations

from .objective import PERTURBATIONS, Evaluation, Outcome, condition_outcome, evaluate, score
from .space import Param, Space, load_space, parse_space
from .targets import Condition, Finding, Targets, load_targets, parse_targets

__all__ = ["PERTURBATIONS", "Condition", "Evaluation", "Finding", "Outcome", "Param",
           "Space", "Targets", "calibrate", "condition_outcome", "evaluate", "load_space",
           "load_targets", "parse_space", "parse_targets", "score"]


def calibrate(**kw):
    """Run or resume a study (see ``study.calibrate``)."""
    from .study import calibrate as _run
    return _run(**kw)
