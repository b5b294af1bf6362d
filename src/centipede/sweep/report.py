"""SPEC §8's findings, each evaluated from stored results, and the reproduction report.

Every finding is a function of the loaded data returning (holds, numbers): True or False
with the numbers it rests on, or None where the store cannot tell (an experiment or a
variant not swept, no condition of the kind the claim is about). The criteria (how a
claim in words becomes a test) are written next to each claim and printed in the report.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from .. import classify
from . import data
from .experiments import EXPERIMENTS
from .store import Store

UNDULATION = ("direct_low", "direct_high", "retrograde_low", "retrograde_high")
PERISTALSIS = ("in_phase", "peristaltic")
DIRECT = ("direct_low", "direct_high")
RETROGRADE = ("retrograde_low", "retrograde_high")

ONLY = 0.95          # "only X": at least this share of converged conditions are X
LONG_LEG = 4.875     # the upper half of Exp. 1's legs (1 ... 8.75)
LOW_BETA = 1.55      # the lower half of beta (0 ... 3.1)
FASTEST_LEGS = (5.25, 6.75)   # "about 5.5-6.5", one full-grid step either side


def family(p: str | None) -> str | None:
    """in-phase-type, direct or retrograde."""
    if p in PERISTALSIS:
        return "in-phase"
    if p in DIRECT:
        return "direct"
    if p in RETROGRADE:
        return "retrograde"
    return None


@dataclass(frozen=True)
class Finding:
    id: str
    experiment: str
    claim: str
    criterion: str
    holds: bool | None
    numbers: str

    @property
    def verdict(self) -> str:
        return {True: "holds", False: "does not hold", None: "n/a"}[self.holds]


class Data:
    """Lazily loaded datasets and condition tables of a store, by experiment."""

    def __init__(self, store: Store):
        self.store = store
        self.held = set(store.experiments())
        self._ds: dict = {}

    def ds(self, name: str):
        if name not in self.held:
            return None
        if name not in self._ds:
            self._ds[name] = data.load_dataset(self.store, name)
        return self._ds[name]

    def cond(self, name: str, variant: str | None = None):
        ds = self.ds(name)
        if ds is None:
            return None
        key = ("cond", name)
        if key not in self._ds:
            self._ds[key] = data.conditions(ds)
        c = self._ds[key]
        return c if variant is None else c[c["variant"] == variant]


class NA(Exception):
    """The store cannot tell (message: why)."""


def _need(d: Data, name: str, *variants: str):
    c = d.cond(name)
    if c is None:
        raise NA(f"no {name} sweep in the store")
    for v in variants:
        if not (c["variant"] == v).any():
            raise NA(f"variant {v} not swept")
    return c


def _pct(a: int, b: int) -> str:
    return f"{a}/{b} ({100 * a / b:.0f} %)" if b else f"{a}/0"


def _patterns(c) -> list[str]:
    return [p for p in c["pattern"] if p]


def _count_text(pats) -> str:
    cnt = Counter(pats)
    return ", ".join(f"{p} {cnt[p]}" for p in classify.PATTERNS if cnt[p]) or "none converged"


def _fastest(c, axis: str):
    """Per condition (beta, axis) with a distance for every variant: the fastest variant."""
    piv = c.pivot_table(index=["beta", axis], columns="variant", values="distance")
    piv = piv.dropna()
    if piv.empty:
        raise NA("no condition with a distance for every variant")
    return piv.idxmax(axis=1), piv


def _only(d: Data, name: str, variant: str, allowed, label: str):
    c = _need(d, name, variant)
    pats = _patterns(c[c["variant"] == variant])
    if not pats:
        raise NA(f"no {variant} condition converged")
    hits = sum(p in allowed for p in pats)
    return hits / len(pats) >= ONLY, (f"{label} in {_pct(hits, len(pats))} of {variant}'s "
                                      f"converged conditions; {_count_text(pats)}")


# --- Experiment 1 ------------------------------------------------------------------------

def e1_a_fastest(d: Data):
    c = _need(d, "leg-length", "A", "C", "A+C")
    win, _ = _fastest(c, "leg_length")
    cnt = Counter(win)
    n = len(win)
    return cnt["A"] > n / 2, ("fastest in " + ", ".join(f"{v} {_pct(cnt[v], n)}"
                                                          for v in ("A", "C", "A+C")))


def e1_c_long_low(d: Data):
    c = _need(d, "leg-length", "A", "C", "A+C")
    win, _ = _fastest(c, "leg_length")
    cells = [idx for idx, v in win.items() if v == "C"]
    inside = sum(1 for b, leg in cells if leg > LONG_LEG and b < LOW_BETA)
    if not cells:
        return False, "C is fastest in no condition"
    return inside / len(cells) >= 0.75, (f"C fastest in {len(cells)} conditions, "
                                         f"{_pct(inside, len(cells))} of them with leg > "
                                         f"{LONG_LEG:g} and beta < {LOW_BETA:g}")


def e1_fastest_legs(d: Data):
    c = _need(d, "leg-length")
    by_leg = c.groupby("leg_length")["distance"].mean().dropna()
    if by_leg.empty:
        raise NA("no distances")
    best = float(by_leg.idxmax())
    per = c.groupby(["variant", "leg_length"])["distance"].mean().dropna()
    per_v = ", ".join(f"{v} {float(per[v].idxmax()):g}" for v in ("A", "C", "A+C")
                      if v in per.index.get_level_values(0))
    return FASTEST_LEGS[0] <= best <= FASTEST_LEGS[1], (
        f"fastest leg length (mean over beta and variants) {best:g} "
        f"({by_leg.max():.1f} units); per variant: {per_v}")


def e1_a_undulation_only(d: Data):
    holds, text = _only(d, "leg-length", "A", UNDULATION, "undulation-type")
    c = d.cond("leg-length", "A")
    missing = [p for p in UNDULATION if p not in set(_patterns(c))]
    if missing:
        return False, text + f"; missing: {', '.join(missing)}"
    return holds, text + "; all four undulation patterns appear"


def e1_c_inphase_only(d: Data):
    return _only(d, "leg-length", "C", PERISTALSIS, "in-phase or peristaltic")


def _wave_betas(c, axis: str):
    """Per axis value: betas of direct and of retrograde conditions."""
    out = {}
    for x, g in c.groupby(axis):
        fam = g["pattern"].map(family)
        out[x] = (sorted(g["beta"][fam == "direct"]), sorted(g["beta"][fam == "retrograde"]))
    return out


def e1_a_direct_low_retro_high(d: Data):
    c = _need(d, "leg-length", "A")
    a = c[c["variant"] == "A"]
    waves = _wave_betas(a, "leg_length")
    both = {x: w for x, w in waves.items() if w[0] and w[1]}
    fam = a["pattern"].map(family)
    mean_d = a["beta"][fam == "direct"].mean()
    mean_r = a["beta"][fam == "retrograde"].mean()
    if not both:
        return False, (f"no leg length shows both direct and retrograde waves "
                       f"(mean beta: direct {mean_d:.2f}, retrograde {mean_r:.2f})")
    ordered = sum(1 for dr, rt in both.values() if max(dr) < min(rt))
    return ordered / len(both) >= 0.75, (
        f"direct below retrograde at {_pct(ordered, len(both))} of the leg lengths showing "
        f"both; mean beta: direct {mean_d:.2f}, retrograde {mean_r:.2f}")


def e1_a_direct_band_long(d: Data):
    c = _need(d, "leg-length", "A")
    a = c[(c["variant"] == "A") & (c["leg_length"] > LONG_LEG)]
    betas = a["beta"][a["pattern"].map(family) == "direct"]
    if betas.empty:
        return False, f"no direct condition with leg > {LONG_LEG:g}"
    top = float(betas.max())
    return 1.0 <= top <= 2.0, f"highest beta with a direct wave at leg > {LONG_LEG:g}: {top:g}"


def e1_a_gap(d: Data):
    c = _need(d, "leg-length", "A")
    a = c[c["variant"] == "A"]
    both = {x: w for x, w in _wave_betas(a, "leg_length").items() if w[0] and w[1]}
    if not both:
        raise NA("no leg length shows both direct and retrograde waves")
    gaps = 0
    for x, (dr, rt) in both.items():
        g = a[(a["leg_length"] == x) & (a["beta"] > max(dr)) & (a["beta"] < min(rt))]
        gaps += bool((g["not_converged"] >= 0.5).any())
    return gaps / len(both) >= 0.5, (f"a not-converged condition between the direct and the "
                                     f"retrograde band at {_pct(gaps, len(both))} of the leg "
                                     f"lengths showing both")


def e1_direct_slower(d: Data):
    c = _need(d, "leg-length", "A")
    a = c[c["variant"] == "A"]
    fam = a["pattern"].map(family)
    dd, rr = a["distance"][fam == "direct"].mean(), a["distance"][fam == "retrograde"].mean()
    if not (np.isfinite(dd) and np.isfinite(rr)):
        raise NA("A shows no direct or no retrograde condition")
    return dd < 0.5 * rr, (f"A's mean distance: direct {dd:.1f}, retrograde {rr:.1f} "
                           f"(ratio {dd / rr:.2f})" if rr else "retrograde distance 0")


def _spearman(x, y) -> float:
    rx = np.argsort(np.argsort(x)).astype(float)
    ry = np.argsort(np.argsort(y)).astype(float)
    if rx.std() == 0 or ry.std() == 0:
        return float("nan")
    return float(np.corrcoef(rx, ry)[0, 1])


def e1_direct_undulation_grows(d: Data):
    ds = d.ds("leg-length")
    if ds is None:
        raise NA("no leg-length sweep in the store")
    if "A" not in list(ds["variant"].values):
        raise NA("variant A not swept")
    a = ds.sel(variant="A")
    pat = a["pattern"].values
    und = a["undulation_mean"].values
    legs = a["leg_length"].values
    means = []
    for k, leg in enumerate(legs):
        sel = np.isin(pat[:, k, :], DIRECT)
        if sel.any():
            means.append((float(leg), float(und[:, k, :][sel].mean())))
    if len(means) < 3:
        raise NA(f"direct runs of A at only {len(means)} leg length(s) (need 3)")
    rho = _spearman([m[0] for m in means], [m[1] for m in means])
    text = ", ".join(f"{x:g}: {u:.1f}°" for x, u in means)
    return rho >= 0.5, f"Spearman rho {rho:.2f}; mean undulation of A's direct runs by leg: {text}"


def e1_beta0_direct(d: Data):
    c = _need(d, "leg-length", "A", "A+C")
    if not (c["beta"] == 0).any():
        raise NA("beta 0 not swept")
    parts, ok = [], True
    for v in ("A", "A+C"):
        z = c[(c["variant"] == v) & (c["beta"] == 0)]
        pats = _patterns(z)
        direct = sum(p in DIRECT for p in pats)
        ok &= len(pats) >= 0.5 * len(z) and direct >= 0.5 * max(1, len(pats))
        parts.append(f"{v}: converged {_pct(len(pats), len(z))}, direct {direct}"
                     f" ({_count_text(pats)})")
    return bool(ok), "; ".join(parts)


def e1_ac_like_a(d: Data):
    c = _need(d, "leg-length", "A", "A+C")
    a = c[c["variant"] == "A"].set_index(["beta", "leg_length"])["pattern"].map(family)
    ac = c[c["variant"] == "A+C"].set_index(["beta", "leg_length"])["pattern"].map(family)
    both = a.notna() & ac.reindex(a.index).notna()
    n = int(both.sum())
    if not n:
        raise NA("no condition where both A and A+C converged")
    same = int((a[both] == ac.reindex(a.index)[both]).sum())
    return same / n >= 0.5, (f"A+C's pattern type (in-phase / direct / retrograde) equals A's "
                             f"in {_pct(same, n)} of the conditions where both converged")


def e1_ac_long_high_inphase(d: Data):
    c = _need(d, "leg-length", "A+C")
    z = c[(c["variant"] == "A+C") & (c["leg_length"] >= 6) & (c["beta"] >= 2)]
    if z.empty:
        raise NA("no condition with leg >= 6 and beta >= 2")
    pats = _patterns(z)
    if not pats:
        return False, f"none of {len(z)} A+C conditions with leg >= 6, beta >= 2 converged"
    hits = sum(p in PERISTALSIS for p in pats)
    return hits / len(pats) >= 0.5, (f"in-phase or peristaltic in {_pct(hits, len(pats))} of "
                                     f"A+C's converged conditions with leg >= 6 and beta >= 2 "
                                     f"({_count_text(pats)})")


# --- Experiment 3 ------------------------------------------------------------------------

def _climb_means(d: Data):
    c = _need(d, "climb", "A", "C", "A+C")
    m = c.groupby("variant")["distance"].mean()
    fell = c.groupby("variant")["fell"].sum() / c.groupby("variant")["finished"].sum()
    if m.isna().any():
        raise NA("a variant has no stable climbing run")
    text = "; ".join(f"{v} {m[v]:.1f} (fell {100 * fell[v]:.0f} %)" for v in ("A", "C", "A+C"))
    return m, "mean up-slope distance: " + text


def e3_c_best(d: Data):
    m, text = _climb_means(d)
    return bool(m["C"] > 0 and m["C"] > m["A+C"] and m["C"] > m["A"]), text


def e3_ac_slightly_less(d: Data):
    m, text = _climb_means(d)
    return bool(m["A+C"] <= m["C"] and m["A+C"] >= 0.7 * m["C"] and m["C"] > 0), \
        text + (f"; A+C / C = {m['A+C'] / m['C']:.2f}" if m["C"] else "")


def e3_both_beat_a(d: Data):
    m, text = _climb_means(d)
    ok = all(m[v] > 0 and m["A"] < 0.5 * m[v] for v in ("C", "A+C"))
    return bool(ok), text


def e3_low_beta_nobody(d: Data):
    c = _need(d, "climb")
    low = c[c["beta"] <= 0.5].groupby("variant")["distance"].mean()
    high = c[c["beta"] >= 1.5].groupby("variant")["distance"].mean()
    if low.empty or high.empty:
        raise NA("the grid lacks beta <= 0.5 or beta >= 1.5")
    ref = float(high.max())
    ok = ref > 0 and bool((low < 0.1 * ref).all())
    return ok, ("mean up-slope distance at beta <= 0.5: "
                + ", ".join(f"{v} {low[v]:.1f}" for v in low.index)
                + f"; best variant at beta >= 1.5: {ref:.1f} (threshold 10 %)")


def e3_a_undulation(d: Data):
    return _only(d, "climb", "A", UNDULATION, "undulation-type")


def e3_c_peristalsis(d: Data):
    return _only(d, "climb", "C", PERISTALSIS, "peristalsis-type")


def e3_no_direct(d: Data):
    c = _need(d, "climb")
    pats = _patterns(c)
    if not pats:
        raise NA("no climbing condition converged")
    hits = sum(p in DIRECT for p in pats)
    return hits / len(pats) <= 1 - ONLY, (f"direct in {_pct(hits, len(pats))} of all "
                                          f"converged conditions")


def e3_ac_retro_peristaltic(d: Data):
    c = _need(d, "climb", "A+C")
    pats = _patterns(c[c["variant"] == "A+C"])
    if not pats:
        raise NA("no A+C climbing condition converged")
    r = sum(p in RETROGRADE for p in pats)
    p = sum(x == "peristaltic" for x in pats)
    ok = r > 0 and p > 0 and (r + p) / len(pats) >= 0.9
    return ok, (f"retrograde {r}, peristaltic {p} of {len(pats)} converged A+C conditions "
                f"({_count_text(pats)})")


def e3_ac_peristaltic_steep_high(d: Data):
    c = _need(d, "climb", "A+C")
    z = c[(c["variant"] == "A+C") & c["pattern"].notna()]
    if z.empty:
        raise NA("no A+C climbing condition converged")

    def share(sel):
        s = z[sel]
        return (float((s["pattern"] == "peristaltic").mean()) if len(s) else float("nan"),
                len(s))
    mid_i = float(np.median(c["incline"].unique()))
    mid_b = float(np.median(c["beta"].unique()))
    steep, shallow = share(z["incline"] > mid_i), share(z["incline"] <= mid_i)
    high, low = share(z["beta"] > mid_b), share(z["beta"] <= mid_b)
    ok = steep[0] > shallow[0] and high[0] > low[0]
    return bool(ok), (f"peristaltic share of converged A+C conditions: incline > {mid_i:g} "
                      f"{steep[0]:.2f} (n={steep[1]}) vs <= {mid_i:g} {shallow[0]:.2f} "
                      f"(n={shallow[1]}); beta > {mid_b:g} {high[0]:.2f} (n={high[1]}) vs "
                      f"<= {mid_b:g} {low[0]:.2f} (n={low[1]})")


def e3_same_body(d: Data):
    walk = _need(d, "leg-length", "A+C")
    climb = _need(d, "climb", "A+C")
    w = walk[(walk["variant"] == "A+C") & np.isclose(walk["leg_length"], 1.5)]
    if w.empty:
        raise NA("the leg-length grid has no leg 1.5")
    wp = classify.most_frequent(_patterns(w))
    cp = classify.most_frequent(_patterns(climb[climb["variant"] == "A+C"]))
    ok = family(wp) == "retrograde" and cp == "peristaltic"
    return ok, (f"A+C, leg 1.5: walking most often {wp or 'none converged'} "
                f"({_count_text(_patterns(w))}); climbing most often "
                f"{cp or 'none converged'}")


FINDINGS: list[tuple[str, str, str, str, Callable]] = [
    ("1.1", "leg-length", "A walks fastest in most conditions.",
     "A has the highest mean distance in more than half of the conditions.", e1_a_fastest),
    ("1.2", "leg-length", "Only long legs with low β favour C.",
     f"C is fastest somewhere, and >= 75 % of those conditions have leg > {LONG_LEG:g} and "
     f"β < {LOW_BETA:g}.", e1_c_long_low),
    ("1.3", "leg-length", "The fastest legs are about 5.5-6.5 long.",
     f"The leg length with the highest mean distance (over β and variants) is in "
     f"[{FASTEST_LEGS[0]:g}, {FASTEST_LEGS[1]:g}].", e1_fastest_legs),
    ("1.4", "leg-length", "A shows only undulation-type patterns, all four of them.",
     f">= {ONLY:.0%} of A's converged conditions are undulation-type and each of the four "
     f"appears.", e1_a_undulation_only),
    ("1.5", "leg-length", "C shows only in-phase / peristaltic patterns.",
     f">= {ONLY:.0%} of C's converged conditions are in-phase or peristaltic.",
     e1_c_inphase_only),
    ("1.6", "leg-length", "A: direct waves at low β, retrograde above.",
     "At >= 75 % of the leg lengths showing both, every direct condition lies below every "
     "retrograde one in β.", e1_a_direct_low_retro_high),
    ("1.7", "leg-length", "A's direct waves reach up to β ≈ 1.5 for long legs.",
     f"The highest β of a direct condition with leg > {LONG_LEG:g} is in [1, 2].",
     e1_a_direct_band_long),
    ("1.8", "leg-length", "A: a band with no convergence between direct and retrograde.",
     "At >= 50 % of the leg lengths showing both, a condition between the two bands has >= "
     "half of its trials not converged.", e1_a_gap),
    ("1.9", "leg-length", "Direct waves walk drastically slower.",
     "A's mean distance over direct conditions is < 50 % of that over retrograde ones.",
     e1_direct_slower),
    ("1.10", "leg-length", "The direct wave's undulation grows with leg length.",
     "Spearman ρ >= 0.5 between leg length and the mean undulation of A's direct runs "
     "(>= 3 leg lengths).", e1_direct_undulation_grows),
    ("1.11", "leg-length", "β = 0 still converges, to direct waves for A and A+C.",
     "At β = 0, for A and for A+C: >= 50 % of conditions converge, >= 50 % of those direct.",
     e1_beta0_direct),
    ("1.12", "leg-length", "A+C behaves mostly like A.",
     "A+C's pattern type equals A's in >= 50 % of the conditions where both converged.",
     e1_ac_like_a),
    ("1.13", "leg-length", "A+C: long legs with high β turn in-phase.",
     ">= 50 % of A+C's converged conditions with leg >= 6 and β >= 2 are in-phase or "
     "peristaltic.", e1_ac_long_high_inphase),
    ("3.1", "climb", "C climbs best.",
     "C's mean up-slope distance (over all conditions; a run that fell counts with the "
     "distance it reached) is positive and the highest.", e3_c_best),
    ("3.2", "climb", "A+C climbs slightly less well than C.",
     "A+C's mean is <= C's and >= 70 % of it.", e3_ac_slightly_less),
    ("3.3", "climb", "C and A+C climb far better than A.",
     "A's mean is < 50 % of C's and of A+C's.", e3_both_beat_a),
    ("3.4", "climb", "With low β no variant climbs.",
     "At β <= 0.5 every variant's mean is < 10 % of the best variant's mean at β >= 1.5.",
     e3_low_beta_nobody),
    ("3.5", "climb", "A shows only undulation-type patterns.",
     f">= {ONLY:.0%} of A's converged conditions are undulation-type.", e3_a_undulation),
    ("3.6", "climb", "C shows only peristalsis-type patterns.",
     f">= {ONLY:.0%} of C's converged conditions are in-phase or peristaltic.",
     e3_c_peristalsis),
    ("3.7", "climb", "Nobody shows direct waves.",
     f"<= {1 - ONLY:.0%} of all converged conditions are direct.", e3_no_direct),
    ("3.8", "climb", "A+C shows retrograde and peristaltic patterns.",
     "Both appear and make >= 90 % of A+C's converged conditions.", e3_ac_retro_peristaltic),
    ("3.9", "climb", "A+C is peristaltic more often on steeper poles and at higher β.",
     "The peristaltic share of A+C's converged conditions is higher above the median "
     "incline than below, and above the median β than below.",
     e3_ac_peristaltic_steep_high),
    ("3.10", "climb", "The same body (leg 1.5, A+C) is retrograde walking, peristaltic "
     "climbing.", "Exp. 1 at leg 1.5: A+C's most frequent pattern is retrograde; Exp. 3: "
     "A+C's most frequent pattern is peristaltic.", e3_same_body),
]


def evaluate(store) -> list[Finding]:
    """Every SPEC §8 finding evaluated from ``store`` (a path or an open Store)."""
    with data.reading(store) as st:
        d = Data(st)
        out = []
        for fid, exp, claim, criterion, fn in FINDINGS:
            try:
                holds, numbers = fn(d)
            except NA as why:
                holds, numbers = None, f"cannot tell: {why}"
            out.append(Finding(fid, exp, claim, criterion, None if holds is None
                               else bool(holds), numbers))
        return out


# --- the report --------------------------------------------------------------------------

def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def _sessions_text(st: Store, name: str) -> str:
    ss = [s for s in st.sessions(name) if s["ended"] and s["computed"]]
    if not ss:
        return "no finished sweep session that computed runs"
    wall = sum(s["ended"] - s["started"] for s in ss)
    comp = sum(s["computed"] for s in ss)
    last = ss[-1]
    return (f"{comp} runs computed in {len(ss)} session(s), {wall:.0f} s of wall time "
            f"(last: {last['backend']}, {last['workers']} worker(s))")


def _total_cost(st: Store, names) -> str:
    """What computing every run in the store took: all sweep sessions of its grids."""
    ss = [s for n in names for s in st.sessions(n) if s["ended"] and s["computed"]]
    if not ss:
        return "no finished sweep session that computed runs is recorded"
    wall = sum(s["ended"] - s["started"] for s in ss)
    comp = sum(s["computed"] for s in ss)
    total = sum(st.counts(n)["total"] for n in names)
    again = (f" (the store holds {total} runs; {comp - total} computations were repeats, "
             "e.g. runs reset after a model change)" if comp > total else "")
    workers = sorted({s["workers"] for s in ss})
    return (f"{wall:.0f} s ({wall / 60:.1f} min) of sweep wall time with "
            f"{'/'.join(str(w) for w in workers)} worker(s): {comp} runs computed in "
            f"{len(ss)} session(s){again}")


def _md(s: str) -> str:
    return str(s).replace("|", "\\|")


def _exp2_text(d: Data) -> list[str]:
    c = d.cond("mass")
    lines = []
    try:
        win, _ = _fastest(c, "trunk_mass")
        cnt = Counter(win)
        lines.append("- fastest variant per condition: " + ", ".join(
            f"{v} {_pct(cnt[v], len(win))}" for v in ("A", "C", "A+C")))
    except NA as why:
        lines.append(f"- fastest variant: cannot tell ({why})")
    for v in c["variant"].unique():
        z = c[c["variant"] == v]
        light = z[z["trunk_mass"] == z["trunk_mass"].min()]["distance"].mean()
        heavy = z[z["trunk_mass"] == z["trunk_mass"].max()]["distance"].mean()
        lines.append(f"- {v}: patterns {_count_text(_patterns(z))}; mean distance at trunk "
                     f"mass {z['trunk_mass'].min():g}: {light:.1f}, at "
                     f"{z['trunk_mass'].max():g}: {heavy:.1f}")
    return lines


def _exp4_text(d: Data) -> list[str]:
    ds = d.ds("mixed")
    rows = ["| body | half | most frequent pattern (trials) | IPD mean | CPD mean | "
            "distance |", "|---|---|---|---|---|---|"]
    for body in [str(b) for b in ds["body"].values]:
        one = ds.sel(body=body)
        for half in ("front", "back"):
            pats = [str(p) for p in np.ravel(one[f"{half}_pattern"].values) if str(p)]
            if not pats:
                continue
            top = classify.most_frequent(pats)
            top = f"{top} ({_count_text(pats)})" if top else "none converged"
            ipd = float(np.nanmean(one[f"{half}_ipd_mean"].values))
            cpd = float(np.nanmean(one[f"{half}_cpd_mean"].values))
            dist = float(np.nanmean(one["distance"].values))
            label = "22 segments" if body == "mixed" else "alone, 11 segments"
            rows.append(f"| {label} | {half} | {top} | {ipd:+.2f} | "
                        f"{cpd:+.2f} | {dist:.1f} |")
    return rows


def write(store, out: str | Path, *, command: str | None = None,
          wall_s: float | None = None, computed: int | None = None,
          figures: dict[str, str] | None = None) -> Path:
    """Write ``out/REPORT.md`` from ``store``: the findings table, each experiment's
    figure (``figures``: experiment -> file name in ``out``) and run counts, and how the
    results were produced."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    findings = evaluate(store)
    with data.reading(store) as st:
        d = Data(st)
        grids = sorted({st.spec(n).grid for n in st.experiments()})
        specs = {n: st.spec(n) for n in st.experiments()}
        n_hold = sum(f.holds is True for f in findings)
        n_not = sum(f.holds is False for f in findings)
        n_na = sum(f.holds is None for f in findings)
        any_spec = next(iter(specs.values()), None)
        lines = [
            "# Reproduction report",
            "",
            f"Norstein et al., *Behaviour diversity in a walking and climbing centipede-like "
            f"virtual creature*: the paper's four experiments on grid "
            f"**{', '.join(grids)}** and the findings the paper states about them, each "
            f"evaluated automatically from the stored results.",
            "",
            f"- generated: {_dt.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')}",
            f"- machine: {_machine()}",
        ]
        if command:
            lines.append(f"- command: `{command}`")
        lines.append(f"- cost of the whole reproduction: {_total_cost(st, specs)}")
        if wall_s is not None:
            total = sum(st.counts(n)["total"] for n in specs)
            rate = (f"; it computed {computed} of the {total} runs"
                    + (f" ({computed / wall_s:.2f} runs/s)" if computed and wall_s > 0 else "")
                    if computed is not None else "")
            resumed = (", the rest were already in the store" if computed is not None
                       and computed < total else "")
            lines.append(f"- wall time of the last command: {wall_s:.0f} s "
                         f"({wall_s / 60:.1f} min){rate}{resumed}")
        if any_spec:
            lines.append(f"- simulated time per run: {any_spec.duration:g} s")
        lines.append(f"- store: `{Path(st.path).name}` (SQLite; `centipede export --store "
                     f"{Path(st.path).name} --format csv` for a table)")
        if "quick" in grids:
            lines += ["", "> The quick grid (4 × 4 conditions, one trial each) is a smoke test "
                      "of the pipeline: each verdict below rests on a handful of runs. Run "
                      "`centipede reproduce --grid medium` (or full) before reading them as "
                      "results."]
        lines += ["", f"**{n_hold} of {len(findings)} findings hold, {n_not} do not"
                  + (f", {n_na} cannot be judged from this store" if n_na else "") + ".**", ""]
        if n_not:
            lines += ["Findings that do **not** hold with this physics and grid: "
                      + ", ".join(f.id for f in findings if f.holds is False) + ".", ""]
        lines += ["| # | finding (the paper) | criterion | verdict | numbers |",
                  "|---|---|---|---|---|"]
        for f in findings:
            verdict = {True: "✅ holds", False: "❌ **does not hold**", None: "– n/a"}[f.holds]
            lines.append(f"| {f.id} | {_md(f.claim)} | {_md(f.criterion)} | {verdict} | "
                         f"{_md(f.numbers)} |")
        for name, exp in EXPERIMENTS.items():
            if name not in specs:
                continue
            spec = specs[name]
            cnt = st.counts(name)
            lines += ["", f"## Experiment {exp.number}: {exp.title}", ""]
            if figures and name in figures:
                lines += [f"![Experiment {exp.number}]({figures[name]})", ""]
            axis = (f"{exp.axis_label} {', '.join(f'{v:g}' for v in spec.values)}"
                    if not exp.timeseries else "bodies: " + ", ".join(spec.values))
            lines += [f"- grid {spec.grid}: variants {', '.join(spec.variants)}; β "
                      f"{', '.join(f'{b:g}' for b in spec.betas)}; {axis}; "
                      f"{spec.trials} trial(s) (seeds 0-{spec.trials - 1}); "
                      f"{spec.duration:g} s per run",
                      f"- runs: {cnt['total']} in the grid, {cnt['done']} finished "
                      f"({cnt['unstable']} unstable, {cnt['fell']} fell), {cnt['failed']} "
                      f"failed, {cnt['pending']} pending",
                      f"- sweeps: {_sessions_text(st, name)}"]
            if name == "mass":
                lines += ["- the paper states no finding for this experiment; what the data "
                          "shows:"] + ["  " + x for x in _exp2_text(d)]
            elif name == "mixed":
                table = _exp4_text(d)
                lines += (["- the paper states no finding for this experiment; each half's "
                           "200-step measures:", ""] + table if len(table) > 2 else
                          ["- the paper states no finding for this experiment; no run ended ok"])
            else:
                mine = [f for f in findings if f.experiment == name]
                lines.append("- findings: " + ", ".join(f"{f.id} {f.verdict}" for f in mine))
        phys, bodies = {}, {}
        for n in specs:
            keys = [r["key"] for r in st.rows(n)][:1]
            for cfg in st.configs(keys).values():
                phys.setdefault(json.dumps(cfg["physics"]), []).append(n)
                bodies.setdefault(cfg["body"].get("model", "rigid"), []).append(n)
        bases = {json.dumps(s.base, sort_keys=True) for s in specs.values()}
        if phys:
            lines += ["", "## Physics used", ""]
            if bodies:
                lines.append("- body model: " + "; ".join(
                    (f"{m} ({', '.join(ns)})" if len(bodies) > 1 else m)
                    for m, ns in bodies.items()))
            for blob in sorted(bases):
                if blob != "{}":
                    lines.append(f"- base config under every run (`--config`): `{blob}`")
            lines += ["", "`physics` of the runs' resolved configs (every run's full config "
                      "is in the store):", ""]
            for blob, names in phys.items():
                if len(phys) > 1:
                    lines.append(f"{', '.join(names)}:")
                lines += ["```", ", ".join(f"{k}={v}" for k, v in json.loads(blob).items()),
                          "```"]
        lines += ["", "## Reproduce", "", "```bash",
                  command or "centipede reproduce --grid " + (grids[0] if grids else "medium"),
                  "```", "",
                  "Every run is keyed by a hash of its resolved config and seed; rerunning the "
                  "command resumes from the store and recomputes nothing that is finished. "
                  "The criteria above turn the paper's words into tests; their thresholds are "
                  "constants in `centipede/sweep/report.py`.", ""]
    path = out / "REPORT.md"
    path.write_text("\n".join(lines))
    return path


def reproduce(*, out: str | Path = "reproduction", grid: str = "medium",
              store: str | Path | None = None, workers: int | None = None, dask=None,
              backend: str = "cpu", device: str | None = None, worlds: int | None = None,
              duration: float | None = None, trials: int | None = None,
              base: Mapping | None = None, progress: bool = True,
              command: str | None = None) -> Path:
    """Run all four experiments into one store, draw their figures and write REPORT.md
    into ``out``; returns the report's path. Resumes like ``run``. base: a nested config
    mapping (e.g. ``{"body": {"model": "segments"}}``) under every run, as in ``run``;
    each experiment's own parameters override it. backend, device, worlds: as in
    ``engine.open_pool`` (backend "warp": MuJoCo Warp)."""
    import time
    from . import engine, figures as figs
    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    store = Path(store) if store else out / "store.db"
    computed = 0
    with engine.SharedPool(workers=workers, dask=dask, backend=backend, device=device,
                           worlds=worlds) as pool:
        for name in EXPERIMENTS:
            computed += engine.run(name, store=store, grid=grid, trials=trials,
                                   duration=duration, base=base, progress=progress,
                                   command=command, pool=pool).computed
    made = {}
    for name in EXPERIMENTS:
        made[name] = figs.figure(store, name, out / f"{name}.png").name
    return write(store, out, command=command, wall_s=time.perf_counter() - t0,
                 computed=computed, figures=made)
