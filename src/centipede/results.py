"""Saving and loading one run's folder: summary.json, timeseries.npz, config.toml.

Nothing here executes code on load: JSON, TOML and ``np.load(allow_pickle=False)``.
A folder holds one run: :func:`prepare_out` refuses (before anything is simulated) to
write into a folder whose files belong to a different run unless told to replace them.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from .config import RunConfig, from_stored, load_toml, to_toml

SUMMARY = "summary.json"
TIMESERIES = "timeseries.npz"
CONFIG = "config.toml"
FOOTFALL = "footfall.png"
PHASES = "phase_differences.png"
VIDEO = "run.mp4"                        # video.VIDEO
RUN_FILES = (SUMMARY, TIMESERIES, CONFIG, FOOTFALL, PHASES, VIDEO)


class OutputExists(ValueError):
    """The output folder holds a different run; the message is one line with the fix."""


def default_name(cfg: RunConfig) -> str:
    """A run folder's default name: readable parameters plus the first 8 hex digits of
    the resolved config's hash (``RunConfig.key``), so that two configs that differ in
    anything (leg length, duration, a --config file...) never share a folder:
    ``walk_AC_beta2_leg3_seed0_1f2e3d4c``."""
    c, b = cfg.controller, cfg.body
    where = (f"climb{cfg.scenario.incline:g}" if cfg.scenario.climbing
             else cfg.scenario.name)
    legs = (f"leg{b.leg_length:g}" if isinstance(b.leg_length, float)
            else f"leg{min(b.leg_length):g}-{max(b.leg_length):g}")
    return (f"{where}_{c.variant.replace('+', '')}_beta{c.beta:g}_{legs}_seed{cfg.sim.seed}"
            f"_{cfg.key()[:8]}")


def _differences(old: dict, new: dict, prefix: str = "") -> list[str]:
    out = []
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{k}.")
        elif a != b:
            out.append(f"{prefix}{k} {a!r} -> {b!r}")
    return out


def prepare_out(out: str | Path, cfg: RunConfig, *, force: bool = False) -> str:
    """Check that run ``cfg`` may be written into folder ``out``, before simulating.

    Returns "new" (no run files there), "same" (the folder holds this very run, same
    resolved config: it is rewritten with identical results) or "replaced" (``force``:
    the other run's files were deleted). Raises :class:`OutputExists` if the folder holds
    run files of another config (or unreadable ones) and ``force`` is false. Files that
    are not run files are left alone."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputExists(f"{out} exists and is not a folder")
    present = [f for f in RUN_FILES if (out / f).exists()]
    if not present:
        return "new"
    why = None
    if not (out / CONFIG).is_file():
        why = f"it has {', '.join(present)} but no {CONFIG}"
    else:
        try:
            old = from_stored(load_toml(out / CONFIG))
        except ValueError as exc:
            why = f"its {CONFIG} cannot be read ({' '.join(str(exc).split())})"
        else:
            if old.key() == cfg.key():
                return "same"
            diff = _differences(old.to_dict(), cfg.to_dict())
            why = ("config differs: " + "; ".join(diff[:3])
                   + (f" (+{len(diff) - 3} more)" if len(diff) > 3 else ""))
    if not force:
        raise OutputExists(f"{out} holds a different run ({why}); choose another folder, "
                           "or --force to replace it")
    for f in present:
        (out / f).unlink()
    return "replaced"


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
    cfg = from_stored(load_toml(folder / CONFIG))
    summary = json.loads((folder / SUMMARY).read_text())
    return cfg, summary, load_timeseries(folder)
