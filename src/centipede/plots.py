"""Figures of one run, drawn from its saved arrays (never from a live simulation)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import measures  # noqa: E402

FOOTFALL = "footfall.png"
PHASES = "phase_differences.png"


def save_figure(fig, path: str | Path, *, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path`` (folders created) and free it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def stance(phase: np.ndarray) -> np.ndarray:
    """SPEC §4: a leg is in stance while its phase is in (pi, 2pi)."""
    return phase > math.pi


def footfall(ts: dict, path: str | Path, *, last: float = 10.0, title: str = "") -> Path:
    """The classic gait diagram: stance (black) and swing (white) of every leg over the
    last ``last`` seconds, tail (bottom) to head (top), left and right side by side.
    Retrograde waves run down towards the tail as time goes on; direct waves run up."""
    t = ts["t"]
    keep = t >= t[-1] - last + 1e-9
    t = t[keep]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    for ax, side in zip(axes, ("left", "right")):
        st = stance(ts[f"phase_{side}"][keep]).T.astype(float)   # (N, T)
        n = st.shape[0]
        ax.imshow(st, aspect="auto", origin="lower", cmap="Greys", vmin=0, vmax=1,
                  extent=(t[0], t[-1] + (t[1] - t[0] if len(t) > 1 else 0.02), -0.5,
                          n - 0.5), interpolation="nearest")
        ax.set_title(f"{side} legs")
        ax.set_xlabel("time (s)")
        ax.set_yticks(range(n))
        ax.set_yticklabels([("tail " if i == 0 else "head " if i == n - 1 else "") + str(i)
                            for i in range(n)])
    axes[0].set_ylabel("segment")
    fig.suptitle(title or "footfall (black: stance)")
    fig.tight_layout()
    return save_figure(fig, path)


def phase_differences(ts: dict, path: str | Path, *, title: str = "") -> Path:
    """IPD and CPD over time: mean over segments with a +-std band."""
    steps = measures.per_step(ts)
    t = ts["t"]
    fig, axes = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    for ax, key, label in zip(axes, ("ipd", "cpd"), ("IPD (ipsilateral)", "CPD (contralateral)")):
        mean, std = steps[f"{key}_mean"], steps[f"{key}_std"]
        ax.plot(t, mean, lw=0.8, color="C0" if key == "ipd" else "C3")
        ax.fill_between(t, mean - std, mean + std, alpha=0.25,
                        color="C0" if key == "ipd" else "C3", lw=0)
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylim(-math.pi, math.pi)
        ax.set_ylabel(f"{label}\n(rad)")
    axes[1].set_xlabel("time (s)")
    fig.suptitle(title or "phase differences (mean ± std over segments)")
    fig.tight_layout()
    return save_figure(fig, path)


def run_figures(ts: dict, folder: str | Path, *, title: str = "") -> list[Path]:
    """Every per-run figure into ``folder``."""
    folder = Path(folder)
    return [footfall(ts, folder / FOOTFALL, title=title),
            phase_differences(ts, folder / PHASES, title=title)]
