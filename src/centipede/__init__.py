"""centipede: a decentralised, bio-inspired centipede simulator on MuJoCo.

    import centipede
    result = centipede.simulate(variant="A", beta=2.0, leg_length=3.0, seed=0)
    result.summary["pattern"], result.timeseries["phase_left"].shape

The pipeline, one module per stage: config -> model (MjSpec) -> controller -> sim
(mujoco.batch loop) -> measures -> classify -> results / plots.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from .config import (Body, ConfigError, Connection, Controller, Physics, RunConfig,
                     Scenario, Sim, from_dict, load_toml, resolve)
from .video import import_mujoco as _import_mujoco

_import_mujoco()  # first: a MUJOCO_GL whose library is missing disables rendering, no crash
from .sim import Result, run, run_batch  # noqa: E402

__all__ = ["Body", "ConfigError", "Connection", "Controller", "Physics", "Result",
           "RunConfig", "Scenario", "Sim", "from_dict", "load_toml", "resolve", "run",
           "run_batch", "simulate"]
__version__ = "0.1.0"


def simulate(config: RunConfig | Mapping | str | Path | None = None, *,
             out: str | Path | None = None, **params: Any) -> Result:
    """Run one evaluation and return its :class:`Result` (``summary``, ``timeseries``).

    config: a RunConfig, nested mapping in the TOML layout, or a TOML file path.
    params: flat overrides (scenario, incline, fold, variant, beta, leg_length, segments,
        trunk_mass, duration, seed). out: if given, the run folder to write
        (summary.json, timeseries.npz, config.toml and the figures).
    """
    if isinstance(config, RunConfig):
        cfg = resolve(config.to_dict(), **params) if params else config
    elif isinstance(config, (str, Path)):
        cfg = resolve(load_toml(config), **params)
    else:
        cfg = resolve(config, **params)
    result = run(cfg)
    if out is not None:
        from . import plots, results
        results.save_run(out, cfg, result.summary, result.timeseries)
        plots.run_figures(result.timeseries, out)
    return result
