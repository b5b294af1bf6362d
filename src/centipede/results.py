"""Saving and loading one run's folder: summary.json, timeseries.npz, config.toml.

Nothing here executes code on load: JSON, TOML and ``np.load(allow_pickle=False)``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .config import RunConfig, from_dict, load_toml, to_toml

SUMMARY = "summary.json"
TIMESERIES = "timeseries.npz"
CONFIG = "config.toml"


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def save_run(out: str | Path, cfg: RunConfig, summary: dict,
             timeseries: dict[str, np.ndarray]) -> list[Path]:
    """Write a run's files into ``out`` (created); returns the paths written."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / SUMMARY, out / TIMESERIES, out / CONFIG]
    _atomic_write(paths[0], (json.dumps(summary, indent=2) + "\n").encode())
    tmp = out / (TIMESERIES + ".tmp.npz")
    np.savez_compressed(tmp, **{k: np.ascontiguousarray(v) for k, v in timeseries.items()})
    os.replace(tmp, paths[1])
    _atomic_write(paths[2], to_toml(cfg).encode())
    return paths


def load_timeseries(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of a ``timeseries.npz`` (or of the run folder holding it)."""
    p = Path(path)
    if p.is_dir():
        p = p / TIMESERIES
    with np.load(p, allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def load_run(folder: str | Path) -> tuple[RunConfig, dict, dict[str, np.ndarray]]:
    """(config, summary, timeseries) of a saved run folder."""
    folder = Path(folder)
    cfg = from_dict(load_toml(folder / CONFIG))
    summary = json.loads((folder / SUMMARY).read_text())
    return cfg, summary, load_timeseries(folder)
