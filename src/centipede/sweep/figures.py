"""The paper's figures, drawn from a store (never from a live simulation).

Experiments 1-3: a 2 x (variants) grid — top row the mean distance per condition, bottom
row its most frequent pattern (categorical, legend naming the six patterns), one column
per variant, beta on the vertical axis; blank where no trial converged (pattern) or
where most trials did not end ok (distance: unstable, or climbing, fell off the pole).
Experiment 4: IPD and CPD over time (mean over trials of the per-step mean over
segments, with a band of the mean per-step std) for the 22-segment body's front and back
halves, and for each half simulated alone.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from .. import classify  # noqa: E402
from ..plots import save_figure  # noqa: E402
from . import data  # noqa: E402
from .experiments import EXPERIMENTS  # noqa: E402

# one colour per pattern, in classify.PATTERNS order: peristalsis types warm, direct
# waves green, retrograde waves blue; low undulation lighter than high
PATTERN_COLOURS = ("#f4a261", "#d62828", "#95d5b2", "#2d6a4f", "#90caf9", "#1d3557")
LABELS = {"in_phase": "in-phase", "peristaltic": "peristaltic",
          "direct_low": "direct, low undulation", "direct_high": "direct, high undulation",
          "retrograde_low": "retrograde, low undulation",
          "retrograde_high": "retrograde, high undulation"}


def grids(cond, ds, variant: str):
    """(distance, pattern index) arrays [beta, axis] of one variant (NaN = blank)."""
    axis = ds.attrs["axis"]
    betas, values = list(ds["beta"].values), list(ds[axis].values)
    dist = np.full((len(betas), len(values)), np.nan)
    pat = np.full_like(dist, np.nan)
    for r in cond[cond["variant"] == variant].itertuples(index=False):
        r = r._asdict()
        i, j = betas.index(r["beta"]), values.index(r[axis])
        if r["held"] >= 0.5:
            dist[i, j] = r["distance"]
        if r["pattern"]:
            pat[i, j] = classify.PATTERNS.index(r["pattern"])
    return dist, pat


def _ticks(ax, values, betas, *, x: bool, y: bool):
    def thin(n):
        step = max(1, math.ceil(n / 8))
        return list(range(0, n, step)) + ([n - 1] if (n - 1) % step else [])
    if x:
        xs = thin(len(values))
        ax.set_xticks(xs)
        ax.set_xticklabels([f"{values[i]:g}" for i in xs], fontsize=8)
    else:
        ax.set_xticks([])
    if y:
        ys = thin(len(betas))
        ax.set_yticks(ys)
        ax.set_yticklabels([f"{betas[i]:g}" for i in ys], fontsize=8)
    else:
        ax.set_yticks([])


def heatmaps(store, experiment: str, path: str | Path) -> Path:
    """The 2 x variants figure of Exp. 1-3 into ``path`` (PNG)."""
    ds = data.load_dataset(store, experiment)
    cond = data.conditions(ds)
    exp = EXPERIMENTS[experiment]
    variants = [str(v) for v in ds["variant"].values]
    betas = [float(b) for b in ds["beta"].values]
    values = [float(v) for v in ds[ds.attrs["axis"]].values]
    maps = {v: grids(cond, ds, v) for v in variants}
    finite = [m[0][np.isfinite(m[0])] for m in maps.values()]
    finite = np.concatenate(finite) if finite else np.array([])
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if vmax <= vmin:
        vmax = vmin + 1.0
    cmap_d = plt.get_cmap("viridis").copy()
    cmap_d.set_bad("white")
    cmap_p = ListedColormap(PATTERN_COLOURS)
    cmap_p.set_bad("white")

    nv = len(variants)
    fig, axes = plt.subplots(2, nv, figsize=(3.4 * nv + 1.2, 6.8), squeeze=False)
    extent = (-0.5, len(values) - 0.5, -0.5, len(betas) - 0.5)
    for c, v in enumerate(variants):
        dist, pat = maps[v]
        top, bottom = axes[0, c], axes[1, c]
        im = top.imshow(np.ma.masked_invalid(dist), origin="lower", aspect="auto",
                        cmap=cmap_d, vmin=vmin, vmax=vmax, extent=extent,
                        interpolation="nearest")
        bottom.imshow(np.ma.masked_invalid(pat), origin="lower", aspect="auto", cmap=cmap_p,
                      vmin=-0.5, vmax=len(classify.PATTERNS) - 0.5, extent=extent,
                      interpolation="nearest")
        top.set_title(f"{v}", fontsize=11)
        for ax in (top, bottom):
            _ticks(ax, values, betas, x=True, y=c == 0)
            ax.set_facecolor("white")
        bottom.set_xlabel(exp.axis_label)
        if c == 0:
            top.set_ylabel("β  (distance)")
            bottom.set_ylabel("β  (pattern)")
    what = "up-slope distance" if exp.climbing else "distance"
    fig.subplots_adjust(left=0.08, right=0.88, top=0.88, bottom=0.2, hspace=0.28, wspace=0.08)
    box = axes[0, -1].get_position()
    cb = fig.colorbar(im, cax=fig.add_axes((0.9, box.y0, 0.015, box.height)))
    cb.set_label(f"mean {what} in {ds.attrs['duration']:g} s")
    blank = ("blank: no trial converged / most trials fell" if exp.climbing
             else "blank: no trial converged")
    handles = [Patch(facecolor=PATTERN_COLOURS[i], label=LABELS[p])
               for i, p in enumerate(classify.PATTERNS)]
    handles.append(Patch(facecolor="white", edgecolor="0.6", label=blank))
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    trials = ds.sizes["trial"]
    fig.suptitle(f"Experiment {exp.number}: {exp.title} — grid {ds.attrs['grid']}, "
                 f"{trials} trial{'s' if trials != 1 else ''} per condition"
                 + _calibration_line(ds), fontsize=11)
    return save_figure(fig, path)


def _calibration_line(ds) -> str:
    """A second title line naming the grid's base config when it is not the default
    calibration, so that a figure never passes for the default's."""
    import json
    flat = []

    def walk(d, prefix=""):
        for k, v in sorted(d.items()):
            if isinstance(v, dict):
                walk(v, f"{prefix}{k}.")
            else:
                flat.append(f"{prefix}{k} = {v:g}" if isinstance(v, float)
                            else f"{prefix}{k} = {v}")
    walk(json.loads(ds.attrs.get("base_config", "{}")))
    return ("\nNOT the default calibration: base config " + ", ".join(flat)) if flat else ""


def timeseries(store, experiment: str, path: str | Path) -> Path:
    """Exp. 4's IPD/CPD time series into ``path`` (PNG): rows IPD, CPD; columns the
    22-segment body and the halves alone; front half and back half in each panel."""
    sr = data.load_series(store, experiment)
    exp = EXPERIMENTS[experiment]
    v, b = str(sr["variant"].values[0]), float(sr["beta"].values[0])
    one = sr.sel(variant=v, beta=b)
    t = sr["t"].values
    fig, axes = plt.subplots(2, 2, figsize=(12, 6), sharex=True, sharey=True)
    colours = {"front": "C3", "back": "C0"}
    titles = {"mixed": "22 segments: front half legs 3, back half legs 1",
              "alone": "each half alone (11 segments)"}
    for c, body in enumerate(("mixed", "alone")):
        for r, q in enumerate(("ipd", "cpd")):
            ax = axes[r, c]
            for half in ("front", "back"):
                part = one.sel(part=f"{body}/{half}")
                mean = part[f"{q}_mean"].values
                std = part[f"{q}_std"].values
                if not np.isfinite(mean).any():
                    continue
                m = np.nanmean(mean, axis=0)
                s = np.nanmean(std, axis=0)
                ax.plot(t, m, lw=0.7, color=colours[half], label=f"{half} half")
                ax.fill_between(t, m - s, m + s, color=colours[half], alpha=0.2, lw=0)
            ax.axhline(0, color="k", lw=0.5)
            ax.set_ylim(-math.pi, math.pi)
            if c == 0:
                ax.set_ylabel(f"{q.upper()} (rad)")
            if r == 0:
                ax.set_title(titles[body], fontsize=10)
            if r == 1:
                ax.set_xlabel("time (s)")
    for ax in axes[0]:
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper right", fontsize=8)
            break
    else:
        axes[0, 0].text(0.5, 0.5, "no run ended ok", transform=axes[0, 0].transAxes,
                        ha="center")
    trials = sr.sizes["trial"]
    fig.suptitle(f"Experiment {exp.number}: {v}, β {b:g} — mean ± std over segments, "
                 f"averaged over {trials} trial{'s' if trials != 1 else ''} "
                 f"(grid {sr.attrs['grid']})", fontsize=11)
    fig.tight_layout()
    return save_figure(fig, path)


def figure(store, experiment: str, path: str | Path) -> Path:
    """The experiment's figure: heatmaps (Exp. 1-3) or time series (Exp. 4)."""
    if EXPERIMENTS[experiment].timeseries:
        return timeseries(store, experiment, path)
    return heatmaps(store, experiment, path)
