"""A store's runs as an ``xarray.Dataset`` or a ``pandas.DataFrame``, and per condition.

Dataset: dimensions (variant, beta, <axis>, trial), the axis named after the experiment's
swept parameter (leg_length, trunk_mass, incline; body for Exp. 4); one variable per
summary number (NaN where a run is not finished), ``status`` and ``pattern`` as strings
("" where none), ``attempts``. Exp. 4 adds each half's pattern and measures
(``front_pattern``, ``back_ipd_mean``...) and ``load_series`` its per-step IPD/CPD.
"""

from __future__ import annotations

import contextlib
import json

from pathlib import Path

import numpy as np

from .. import classify
from .experiments import EXPERIMENTS
from .store import Store

NUMBERS = ("distance", "height_gain", "speed", "ipd_mean", "ipd_std", "cpd_mean", "cpd_std",
           "undulation_mean", "segment_length_std", "ipd_circ_mean", "ipd_circ_r",
           "cpd_circ_mean", "cpd_circ_r", "feet_in_contact", "simulated", "wall_s")
HALF_NUMBERS = ("ipd_mean", "ipd_std", "cpd_mean", "cpd_std", "undulation_mean",
                "segment_length_std")
HALVES = ("front", "back")
PARTS = ("mixed/front", "mixed/back", "alone/front", "alone/back")


@contextlib.contextmanager
def reading(store):
    """An open Store for ``store`` (a path or an open Store); closed afterwards only if
    it was opened here."""
    st = store if isinstance(store, Store) else Store(store, create=False)
    try:
        yield st
    finally:
        if st is not store:
            st.close()


def load_dataset(store, experiment: str):
    """The experiment's current grid in ``store`` (a path or an open Store)."""
    with reading(store) as st:
        spec = st.spec(experiment)
        rows = st.rows(experiment)
        path = str(Path(st.path))
    return dataset(spec, rows, store=path)


def dataset(spec, rows, *, store: str = ""):
    """The grid ``spec`` as an ``xarray.Dataset`` from its runs' rows (dicts with variant,
    beta, value, trial, key, status, attempts and summary, as ``Store.rows`` gives)."""
    import xarray as xr
    experiment = spec.experiment
    exp = EXPERIMENTS[experiment]
    shape = spec.shape
    index = [{v: i for i, v in enumerate(spec.variants)}, {b: i for i, b in enumerate(spec.betas)},
             {v: i for i, v in enumerate(spec.values)}]
    num = {k: np.full(shape, np.nan) for k in NUMBERS}
    text = {k: np.full(shape, "", dtype=object) for k in ("status", "pattern", "key")}
    attempts = np.zeros(shape, dtype=np.int64)
    halves = {}
    if exp.timeseries:
        halves = {f"{h}_{k}": np.full(shape, np.nan) for h in HALVES for k in HALF_NUMBERS}
        for h in HALVES:
            text[f"{h}_pattern"] = np.full(shape, "", dtype=object)
    for r in rows:
        try:
            at = (index[0][r["variant"]], index[1][r["beta"]], index[2][r["value"]], r["trial"])
        except KeyError:
            continue
        text["status"][at] = r["status"]
        text["key"][at] = r["key"]
        attempts[at] = r["attempts"]
        s = r["summary"]
        if not s:
            continue
        text["pattern"][at] = s.get("pattern") or ""
        for k in NUMBERS:
            if s.get(k) is not None:
                num[k][at] = s[k]
        for h, hs in (s.get("halves") or {}).items():
            text[f"{h}_pattern"][at] = hs.get("pattern") or ""
            for k in HALF_NUMBERS:
                halves[f"{h}_{k}"][at] = hs[k]
    dims = ("variant", "beta", exp.axis, "trial")
    data = {k: (dims, v) for k, v in {**num, **halves}.items()}
    data.update({k: (dims, v.astype(str)) for k, v in text.items()})
    data["attempts"] = (dims, attempts)
    coords = {"variant": list(spec.variants), "beta": list(spec.betas),
              exp.axis: list(spec.values), "trial": list(range(spec.trials)),
              "seed": ("trial", list(range(spec.trials)))}
    attrs = {"experiment": experiment, "number": exp.number, "title": exp.title,
             "grid": spec.grid, "duration": spec.duration, "axis": exp.axis,
             "axis_label": exp.axis_label, "scenario": exp.fixed.get("scenario", "walk"),
             "store": store,
             # the grid's base config (--config): "{}" when it ran the default calibration
             "base_config": json.dumps(spec.base, sort_keys=True)}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def load_frame(store, experiment: str | None = None):
    """One row per run of the grid(s): experiment, variant, beta, the axis (its own
    column: leg_length, trunk_mass, incline or body), trial, seed, key, status, pattern,
    the summary numbers, reason, attempts, error, finished (unix time)."""
    import pandas as pd
    with reading(store) as st:
        names = [experiment] if experiment else st.experiments()
        for n in names:
            st.spec(n)                        # a clear error for an experiment not held
        frames = []
        for name in names:
            axis = EXPERIMENTS[name].axis
            recs = []
            for r in st.rows(name):
                s = r["summary"] or {}
                rec = {"experiment": name, "variant": r["variant"], "beta": r["beta"],
                       axis: r["value"], "trial": r["trial"], "seed": r["trial"],
                       "key": r["key"], "status": r["status"], "pattern": s.get("pattern")}
                rec.update({k: s.get(k) for k in NUMBERS})
                for h, hs in (s.get("halves") or {}).items():
                    rec[f"{h}_pattern"] = hs.get("pattern")
                    rec.update({f"{h}_{k}": hs.get(k) for k in HALF_NUMBERS})
                rec.update(reason=s.get("reason"), attempts=r["attempts"], error=r["error"],
                           finished=r["finished"])
                recs.append(rec)
            frames.append(pd.DataFrame.from_records(recs))
    if not frames:
        return pd.DataFrame()
    df = pd.concat(frames, ignore_index=True)
    for k in NUMBERS + ("beta", "finished"):
        if k in df:
            df[k] = df[k].astype(float)
    return df


def conditions(ds):
    """One row per condition (variant, beta, axis value): trial counts by status,
    ``distance`` (mean over the trials that stayed stable: ok, or climbing fell, whose
    distance is measured when it fell), ``held`` (share of finished trials that ended
    ok), ``pattern`` (most frequent converged pattern of the ok trials, None if none),
    ``converged`` (ok trials that converged), ``not_converged`` (share of ok trials that
    did not), ``undulation`` (mean over ok trials)."""
    import pandas as pd
    axis = ds.attrs["axis"]
    status = ds["status"].values
    pattern = ds["pattern"].values
    dist = ds["distance"].values
    und = ds["undulation_mean"].values
    recs = []
    for i, v in enumerate(ds["variant"].values):
        for j, b in enumerate(ds["beta"].values):
            for k, x in enumerate(ds[axis].values):
                st, pt = status[i, j, k], pattern[i, j, k]
                ok = st == "ok"
                stable = ok | (st == "fell")
                finished = stable | (st == "unstable")
                conv = ok & np.isin(pt, classify.PATTERNS)
                recs.append({
                    "variant": str(v), "beta": float(b),
                    axis: x.item() if hasattr(x, "item") else x,
                    "trials": int(st.size), "finished": int(finished.sum()),
                    "ok": int(ok.sum()), "fell": int((st == "fell").sum()),
                    "unstable": int((st == "unstable").sum()),
                    "failed": int((st == "failed").sum()),
                    "converged": int(conv.sum()),
                    "not_converged": float((ok & ~conv).sum() / ok.sum()) if ok.any() else np.nan,
                    "held": float(ok.sum() / finished.sum()) if finished.any() else np.nan,
                    "distance": float(dist[i, j, k][stable].mean()) if stable.any() else np.nan,
                    "undulation": float(und[i, j, k][ok].mean()) if ok.any() else np.nan,
                    "pattern": classify.most_frequent(pt[ok]),
                })
    df = pd.DataFrame.from_records(recs)
    # None (not NaN) where no trial converged, whatever pandas' string inference
    df["pattern"] = pd.Series([r["pattern"] for r in recs], dtype=object, index=df.index)
    return df


def load_series(store, experiment: str = "mixed"):
    """Exp. 4's per-step IPD/CPD (mean and std over each part's segments) as an
    ``xarray.Dataset`` with dimensions (variant, beta, part, trial, t); part:
    mixed/front, mixed/back (the 22-segment body's halves), alone/front, alone/back
    (each half simulated alone). NaN where a run is missing or stopped early."""
    import xarray as xr
    with reading(store) as st:
        spec = st.spec(experiment)
        got = st.series(experiment)
    steps = max((len(a["t"]) for _, a in got), default=0)
    shape = (len(spec.variants), len(spec.betas), len(PARTS), spec.trials, steps)
    out = {q: np.full(shape, np.nan) for q in ("ipd_mean", "ipd_std", "cpd_mean", "cpd_std")}
    t = np.arange(steps) * 0.02
    for row, arrays in got:
        if row["variant"] not in spec.variants or row["beta"] not in spec.betas:
            continue
        i, j = spec.variants.index(row["variant"]), spec.betas.index(row["beta"])
        body = "mixed" if row["value"] == "mixed" else "alone"
        n = len(arrays["t"])
        if n == steps:
            t = arrays["t"]
        for half in HALVES:
            if f"{half}_ipd_mean" in arrays:
                p = PARTS.index(f"{body}/{half}")
                for q in out:
                    out[q][i, j, p, row["trial"], :n] = arrays[f"{half}_{q}"]
    dims = ("variant", "beta", "part", "trial", "t")
    return xr.Dataset({q: (dims, v) for q, v in out.items()},
                      coords={"variant": list(spec.variants), "beta": list(spec.betas),
                              "part": list(PARTS), "trial": list(range(spec.trials)), "t": t},
                      attrs={"experiment": experiment, "grid": spec.grid,
                             "duration": spec.duration})
