"""Experiments 1-4 (SPEC §7) as sweeps: the grids, the engine, the store, the data,
the paper's figures and the reproduction report.

    from centipede import sweep
    sweep.run("leg-length", store="leg.db", grid="quick")      # or dask="tcp://..."
    ds = sweep.load_dataset("leg.db", "leg-length")             # xarray.Dataset
    df = sweep.load_frame("leg.db")                             # pandas.DataFrame

Pipeline: experiments (grids as data) -> engine (workers, resume, retries) -> store
(SQLite) -> data (xarray / pandas) -> figures -> report; ``cli`` adds the subcommands.
"""

from __future__ import annotations

from .experiments import EXPERIMENTS, GRIDS, Experiment, Spec
from .engine import SweepResult, open_pool, run
from .store import Store, StoreError

__all__ = ["EXPERIMENTS", "GRIDS", "Experiment", "Spec", "Store", "StoreError",
           "SweepResult", "load_dataset", "load_frame", "open_pool", "run"]


def load_dataset(store, experiment):
    """An experiment's grid as an ``xarray.Dataset`` (see ``data.load_dataset``)."""
    from .data import load_dataset as _load
    return _load(store, experiment)


def load_frame(store, experiment=None):
    """Runs as a ``pandas.DataFrame``, one row per run (see ``data.load_frame``)."""
    from .data import load_frame as _load
    return _load(store, experiment)
