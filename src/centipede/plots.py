"""Figures of one run, drawn from its saved arrays (never from a live simulation)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from . import measures  # noqa: E402
from .results import FOOTFALL, PHASES  # noqa: E402, F401


def save_figure(fig, path: str | Path, *, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path`` (folders created) and free it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def stance(phase: np.ndarray) -> np.ndarray:
    """The controller's stance: a leg is in stance while its phase is in (pi, 2pi)."""
    return phase > math.pi


def contact(force: np.ndarray) -> np.ndarray:
    """A foot is on the ground (or the pole) while its recorded contact force is > 0."""
    return force > 0


def _gait_panel(ax, on: np.ndarray, t: np.ndarray, title: str) -> None:
    """One side's legs: black while ``on`` (T, N), tail (bottom) to head (top)."""
    n = on.shape[1]
    dt = t[1] - t[0] if len(t) > 1 else 0.02
    ax.imshow(on.T.astype(float), aspect="auto", origin="lower", cmap="Greys", vmin=0,
              vmax=1, extent=(t[0], t[-1] + dt, -0.5, n - 0.5), interpolation="nearest")
    ax.set_title(title, fontsize=10)
    ax.set_yticks(range(n))
    ax.set_yticklabels([("tail " if i == 0 else "head " if i == n - 1 else "") + str(i)
                        for i in range(n)], fontsize=8 if n <= 24 else 6)


def gait_rows(ts: dict, *, last: float = 10.0, phase: bool = True):
    """What the footfall diagram draws: ``(t, rows)`` over the last ``last`` seconds,
    each row ``(name, legend label, {"left": on, "right": on})`` with ``on`` (T, N) bool.
    First the recorded foot contact (force > 0) when foot forces are recorded; then,
    with ``phase`` (or when there are no forces), the phase-based stance."""
    t = ts["t"]
    keep = t >= t[-1] - last + 1e-9
    rows = []
    if "foot_force_left" in ts:
        rows.append(("contact", "black: the foot touches (contact force > 0)",
                     {s: contact(ts[f"foot_force_{s}"][keep]) for s in ("left", "right")}))
    if phase or not rows:
        rows.append(("phase stance", "black: phase stance (leg phase in (π, 2π))",
                     {s: stance(ts[f"phase_{s}"][keep]) for s in ("left", "right")}))
    return t[keep], rows


def footfall_figure(ts: dict, *, last: float = 10.0, title: str = "", phase: bool = True):
    """The footfall diagram as a matplotlib figure (see :func:`footfall`)."""
    t, rows = gait_rows(ts, last=last, phase=phase)
    n = ts["phase_left"].shape[1]
    fig, axes = plt.subplots(len(rows), 2, figsize=(10, 1.0 + (1.2 + 0.13 * n) * len(rows)),
                             sharex=True, sharey=True, squeeze=False)
    for (name, _, on), row in zip(rows, axes):
        for ax, side in zip(row, ("left", "right")):
            _gait_panel(ax, on[side], t, f"{side} legs: {name}")
        row[0].set_ylabel("segment")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    where = ("top row: ", "bottom row: ") if len(rows) == 2 else ("",)
    handles = [Patch(facecolor="black", edgecolor="black", label=w + label)
               for w, (_, label, _) in zip(where, rows)]
    white = {"contact": "off the ground", "phase stance": "swing"}
    handles.append(Patch(facecolor="white", edgecolor="grey", label="white: " + " / ".join(
        white[name] for name, _, _ in rows)))
    fig.suptitle(title or "footfall diagram")
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8,
               frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def footfall(ts: dict, path: str | Path, *, last: float = 10.0, title: str = "",
             phase: bool = True) -> Path:
    """The gait diagram over the last ``last`` seconds, tail (bottom) to head (top), left
    and right side by side, with a legend (kept whatever the title). Top row: each
    foot's recorded contact (black: contact force > 0, the foot touches the ground or
    pole). With ``phase`` (and always when no foot forces are recorded) a second row
    shows the controller's phase-based stance (black: phase in (pi, 2pi), the half of
    the cycle in which the leg pushes back), which is not the same: a leg in stance need
    not touch. Retrograde waves run down towards the tail as time goes on; direct waves
    run up."""
    return save_figure(footfall_figure(ts, last=last, title=title, phase=phase), path)


def _no_wrap_jumps(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Break a line of angles where it wraps (a jump > pi), so that a mean hovering
    around +-pi draws as two flat lines at the edges, not a wall of verticals."""
    jump = np.flatnonzero(np.abs(np.diff(y)) > math.pi)
    return np.insert(t.astype(float), jump + 1, np.nan), np.insert(y, jump + 1, np.nan)


def phase_differences(ts: dict, path: str | Path, *, title: str = "") -> Path:
    """IPD and CPD over time: the circular mean over segments of each step (in (-pi,
    pi]; anti-phase reads as a flat line at +-pi) and, on the right axis, the mean
    resultant length R (1: all segments agree; near 0: spread all round)."""
    return save_figure(phase_figure(ts, title=title), path)


def phase_figure(ts: dict, *, title: str = ""):
    """The phase-difference figure (see :func:`phase_differences`)."""
    t = ts["t"]
    series = {"ipd": measures.ipd(ts["phase_left"], ts["phase_right"]),
              "cpd": measures.cpd(ts["phase_left"], ts["phase_right"])}
    fig, axes = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    for ax, key, label in zip(axes, ("ipd", "cpd"),
                              ("IPD (ipsilateral)", "CPD (contralateral)")):
        mean, r = measures.circular_per_step(series[key])
        color = "C0" if key == "ipd" else "C3"
        ax.plot(*_no_wrap_jumps(t, mean), lw=0.9, color=color, label="circular mean")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylim(-math.pi - 0.15, math.pi + 0.15)
        ax.set_yticks([-math.pi, -math.pi / 2, 0, math.pi / 2, math.pi],
                      ["−π", "−π/2", "0", "π/2", "π"])
        ax.set_ylabel(f"{label}\n(rad)")
        rax = ax.twinx()
        rax.plot(t, r, lw=0.7, color="0.55", label="R (agreement)")
        rax.set_ylim(0, 1.05)
        rax.set_ylabel("R", color="0.4")
        if key == "ipd":
            lines = ax.get_lines()[:1] + rax.get_lines()
            ax.legend(lines, [ln.get_label() for ln in lines], loc="upper right",
                      fontsize=8, ncol=2)
    axes[1].set_xlabel("time (s)")
    fig.suptitle(title or "phase differences (circular mean over segments)")
    fig.tight_layout()
    return fig


def run_figures(ts: dict, folder: str | Path, *, title: str = "") -> list[Path]:
    """Every per-run figure into ``folder``."""
    folder = Path(folder)
    return [footfall(ts, folder / FOOTFALL, title=title),
            phase_differences(ts, folder / PHASES, title=title)]
