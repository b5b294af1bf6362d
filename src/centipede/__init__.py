"""centipede: a decentralised, bio-inspired centipede simulator on MuJoCo.

    import centipede
    result = centipede.simulate(variant="A", beta=2.0, leg_length=3.0, seed=0)
    result.summary["pattern"], result.timeseries["phase_left"].shape

The pipeline, one module per stage: config -> model (MjSpec) -> controller -> sim
(mujoco.batch loop) -> measures -> classify -> results / plots.

Nothing heavy is imported with the package: the names below are loaded on first use
(PEP 562), so that ``centipede --help`` does not pay for mujoco, numba or matplotlib.
Whatever needs mujoco first imports it through ``video.import_mujoco`` (a ``MUJOCO_GL``
naming a missing backend then disables rendering instead of crashing the import).
"""

import importlib as _importlib

__version__ = "0.1.0"

# public name -> the submodule that defines it
_FROM = {
    "Body": "config", "ConfigError": "config", "Connection": "config",
    "Controller": "config", "Physics": "config", "RunConfig": "config",
    "Scenario": "config", "Sim": "config", "from_dict": "config", "load_toml": "config",
    "resolve": "config",
    "Result": "sim", "run": "sim", "run_batch": "sim",
}
__all__ = sorted([*_FROM, "simulate"])

# submodules reachable as attributes (``centipede.results``); those that import mujoco
# go through video.import_mujoco first
_SUBMODULES = ("bench", "classify", "cli", "config", "controller", "measures", "model",
               "names", "plots", "results", "sim", "sweep", "video")
_NEED_MUJOCO = ("bench", "model", "sim")


def _module(name: str):
    if name in _NEED_MUJOCO:
        from .video import import_mujoco
        import_mujoco()
    return _importlib.import_module(f".{name}", __name__)


def __getattr__(name: str):
    if name in _FROM:
        value = getattr(_module(_FROM[name]), name)
    elif name in _SUBMODULES:
        value = _module(name)
    else:
        raise AttributeError(f"module 'centipede' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted({*__all__, *_SUBMODULES, "__version__"})


def simulate(config=None, *, out=None, force: bool = False, **params):
    """Run one evaluation and return its :class:`Result` (``summary``, ``timeseries``).

    config: a RunConfig, nested mapping in the TOML layout, or a TOML file path.
    params: flat overrides (scenario, incline, fold, variant, beta, leg_length, segments,
        trunk_mass, duration, seed); incline and fold need scenario "climb".
    out: if given, the run folder to write (summary.json, timeseries.npz, config.toml and
        the figures). A folder that holds a different run is refused with
        ``results.OutputExists`` before simulating, unless ``force`` (then its run files
        are replaced); the same run again is rewritten (identical results).
    """
    from pathlib import Path

    from .config import RunConfig, load_toml, resolve
    if isinstance(config, RunConfig):
        cfg = resolve(config.to_dict(), **params) if params else config
    elif isinstance(config, (str, Path)):
        cfg = resolve(load_toml(config), **params)
    else:
        cfg = resolve(config, **params)
    if out is not None:
        from . import results
        results.prepare_out(out, cfg, force=force)
    result = __getattr__("run")(cfg)
    if out is not None:
        from . import plots, results
        results.save_run(out, cfg, result.summary, result.timeseries)
        if result.summary["simulated"] > 0:
            plots.run_figures(result.timeseries, out)
    return result
