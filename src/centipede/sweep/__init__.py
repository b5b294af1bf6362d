"""Experiments 1-4 (SPEC §7) as sweeps: the grids, the engine, the store, the data,
the paper's figures and the reproduction report.

    from centipede import sweep
    sweep.run("leg-length", store="leg.db", grid="quick")      # or dask="tcp://..."
    ds = sweep.load_dataset("leg.db", "leg-length")             # xarray.Dataset
    df = sweep.load_frame("leg.db")                             # pandas.DataFrame

Pipeline: experiments (grids as data) -> engine (workers, resume, retries) -> store
(SQLite) -> data (xarray / pandas) -> figures -> report; ``cli`` adds the subcommands.
"""

import importlib as _importlib

# public name -> submodule; loaded on first use (PEP 562), so that the CLI's parser can
# import the experiments without the engine, the store or the sweep extra's packages
_FROM = {"EXPERIMENTS": "experiments", "GRIDS": "experiments", "Experiment": "experiments",
         "Spec": "experiments", "SweepResult": "engine", "open_pool": "engine",
         "run": "engine", "Store": "store", "StoreError": "store"}
_SUBMODULES = ("cli", "data", "engine", "experiments", "figures", "report", "store")
__all__ = sorted([*_FROM, "load_dataset", "load_frame"])
EXTRA_HINT = "pip install 'centipede[sweep]'"


def __getattr__(name: str):
    if name in _FROM:
        value = getattr(_importlib.import_module(f".{_FROM[name]}", __name__), name)
    elif name in _SUBMODULES:
        value = _importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'centipede.sweep' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted({*__all__, *_SUBMODULES})


def load_dataset(store, experiment):
    """An experiment's grid as an ``xarray.Dataset`` (see ``data.load_dataset``)."""
    from .data import load_dataset as _load
    return _load(store, experiment)


def load_frame(store, experiment=None):
    """Runs as a ``pandas.DataFrame``, one row per run (see ``data.load_frame``)."""
    from .data import load_frame as _load
    return _load(store, experiment)
