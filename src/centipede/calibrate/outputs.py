"""A study's outputs, written from the study file alone: best.toml, trials.csv, the
best-so-far curve and parameter importances (PNG) and CALIBRATION.md."""

from __future__ import annotations

import csv
import datetime as _dt
import io
from pathlib import Path

from .objective import PERTURBATIONS
from .space import nest

BEST = "best.toml"
TRIALS = "trials.csv"
CURVE = "best_so_far.png"
IMPORTANCE = "importances.png"
REPORT = "CALIBRATION.md"


def _complete(study):
    from optuna.trial import TrialState
    return sorted(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)),
                  key=lambda t: t.number)


def _pruned(study):
    from optuna.trial import TrialState
    return sorted(study.get_trials(deepcopy=False, states=(TrialState.PRUNED,)),
                  key=lambda t: t.number)


def _partial(t) -> tuple[int, float] | None:
    """A pruned trial's last stage and its score there."""
    k = t.last_step
    return None if k is None else (k, t.intermediate_values[k])


def _best(trials):
    return max(trials, key=lambda t: (t.value, -t.number)) if trials else None


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def write_trials(study, path: Path) -> Path:
    """One row per finished trial: number, state (complete / pruned), score (a pruned
    trial's: its partial score, on the grid trials named in ``pruned_after``), holds,
    robust, runs, wall_s, each parameter, each target's score and, per physics, holds /
    fails (a pruned trial's from its partial evaluation)."""
    space = study.user_attrs["space"]
    targets = study.user_attrs["targets"]
    params = [p["name"] for p in space["parameters"]]
    names = [t["name"] for t in targets["targets"]]
    physics = ["nominal"] + list(targets["perturbations"])
    cols = (["number", "state", "score", "pruned_after", "holds", "robust", "runs",
             "wall_s"] + params + names + [f"{n}@{p}" for n in names for p in physics])
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    rows = sorted(_complete(study) + _pruned(study), key=lambda t: t.number)
    for t in rows:
        r = t.user_attrs.get("result", {})
        tg = r.get("targets", {})
        part = _partial(t) if t.state.name == "PRUNED" else None
        value = part[1] if part else (t.value if t.value is not None else float("nan"))
        row = [t.number, t.state.name.lower(), f"{value:.6f}",
               part[0] if part else "", f"{r.get('holds', float('nan')):.4f}",
               f"{r.get('robust', float('nan')):.4f}", r.get("runs"),
               f"{r.get('wall_s', float('nan')):.1f}"]
        row += [t.params.get(p) for p in params]
        row += [f"{tg[n]['score']:.4f}" if n in tg else "" for n in names]
        row += [("holds" if tg[n][p]["holds"] else "fails") if n in tg else ""
                for n in names for p in physics]
        w.writerow(row)
    path.write_text(buf.getvalue())
    return path


def setting(study, trial) -> dict:
    """A trial's setting as a nested config: the space's fixed overrides and the trial's
    parameters (what its runs simulated)."""
    return nest({**study.user_attrs["space"]["fixed"], **trial.params})


def write_best(study, path: Path, *, study_path: Path | None = None) -> Path | None:
    """The best setting as a config file (fixed overrides + best parameters)."""
    import tomli_w
    best = _best(_complete(study))
    if best is None:
        return None
    head = ["# The best setting of a centipede calibrate study: use it with",
            "#   centipede run --config best.toml",
            f"# study: {study_path.name if study_path else ''}, trial {best.number}, "
            f"score {best.value:.4f} "
            f"(holds {best.user_attrs.get('result', {}).get('holds', float('nan')):.2f}, "
            f"robust {best.user_attrs.get('result', {}).get('robust', float('nan')):.2f})",
            "# Parameters not listed keep their defaults.", ""]
    path.write_text("\n".join(head) + tomli_w.dumps(setting(study, best)))
    return path


def plot_curve(study, path: Path) -> Path:
    from ..plots import save_figure
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    trials = _complete(study)
    pruned = [(t.number, _partial(t)) for t in _pruned(study)]
    pruned = [(n, p[1]) for n, p in pruned if p is not None]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    if pruned:
        ax.plot([n for n, _ in pruned], [v for _, v in pruned], "x", ms=4, color="0.75",
                label="pruned (partial score)")
    if trials:
        xs = [t.number for t in trials]
        ys = [t.value for t in trials]
        best, run = [], float("-inf")
        for y in ys:
            run = max(run, y)
            best.append(run)
        ax.plot(xs, ys, "o", ms=4, color="0.6", label="trial")
        ax.step(xs, best, where="post", color="C0", label="best so far")
        ax.legend(loc="lower right", frameon=False)
    ax.set_xlabel("trial")
    ax.set_ylabel("score")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"{len(trials)} complete trials"
                 + (f", {len(pruned)} pruned" if pruned else ""))
    if pruned and not trials:
        ax.legend(loc="lower right", frameon=False)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def importances(study) -> dict[str, float] | None:
    """PED-ANOVA importances of the parameters (None when the trials cannot tell):
    how differently each parameter is distributed in the best 10 % of the trials than in
    all of them. PED-ANOVA is Optuna's own (fANOVA would need scikit-learn)."""
    import optuna
    trials = _complete(study)
    if len(trials) < 2 or len({t.value for t in trials}) < 2:
        return None
    try:
        ev = optuna.importance.PedAnovaImportanceEvaluator()
        return dict(optuna.importance.get_param_importances(study, evaluator=ev))
    except (ValueError, RuntimeError, ImportError):
        return None


def plot_importances(study, path: Path, imp: dict[str, float] | None) -> Path:
    from ..plots import save_figure
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 0.5 + 0.4 * max(1, len(imp or {}))))
    if imp:
        names = list(imp)[::-1]
        ax.barh(names, [imp[n] for n in names], color="C0")
        ax.set_xlabel("importance (PED-ANOVA, normalised)")
        ax.set_xlim(0, 1)
    else:
        ax.text(0.5, 0.5, "needs >= 2 finished trials with different scores",
                ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()
    fig.tight_layout()
    return save_figure(fig, path)


def _scored_on(targets) -> str:
    pert = targets["perturbations"]
    if not pert:
        return "on the nominal physics only"
    return ("on the nominal physics and perturbed ("
            + "; ".join(f"{p}: {PERTURBATIONS[p][0]}" for p in pert) + ")")


def _still_waiting(waiting: int) -> str:
    """The report's clause on requeued trials not yet run again."""
    if not waiting:
        return ""
    return (f", {waiting} of which wait{'s' if waiting == 1 else ''} to run first when "
            f"the study goes on")


def write_report(study, path: Path, *, study_path: Path | None, imp) -> Path:
    from optuna.trial import TrialState
    space = study.user_attrs["space"]
    targets = study.user_attrs["targets"]
    ident = study.user_attrs["identity"]
    sessions = study.user_attrs.get("sessions", [])
    trials = _complete(study)
    failed = len(study.get_trials(deepcopy=False, states=(TrialState.FAIL,)))
    waiting = len(study.get_trials(deepcopy=False, states=(TrialState.WAITING,)))
    pruned = _pruned(study)
    g = targets.get("grid") or {}
    best = _best(trials)
    wall = sum(s.get("wall_s", 0.0) for s in sessions)
    physics = ["nominal"] + list(targets["perturbations"])
    cmds = [s["command"] for s in sessions if s.get("command")]
    L = ["# Calibration", "",
         f"- generated: {_dt.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')}",
         f"- study: `{study_path.name if study_path else ''}` (Optuna, SQLite; also holds "
         f"every run it computed)",
         f"- space: `{study.user_attrs.get('space_path', '')}`; targets: "
         f"`{study.user_attrs.get('targets_path', '')}`",
         f"- sampler: {ident['sampler']}, seed {ident['seed']}",
         f"- finished trials: {len(trials) + len(pruned)}"
         + (f" ({len(trials)} complete, {len(pruned)} pruned: each scored below the median "
            f"of the complete trials on the first of the findings grid's {g.get('trials')} "
            f"trials, or the first few (`pruned_after` in `trials.csv`, with the partial "
            f"score), and was stopped there)" if pruned else "")
         + (f" ({failed} cut off by an interruption; each was requeued with its parameters "
            f"as a new trial{_still_waiting(waiting)})" if failed else ""),
         f"- wall time: {wall:.0f} s ({wall / 60:.1f} min) over {len(sessions)} "
         f"invocation(s)"]
    if cmds:
        L += ["- command" + ("s" if len(set(cmds)) > 1 else "") + ":", ""]
        L += [f"      {c}" for c in dict.fromkeys(cmds)]
    L += ["", "## Space", "", "| parameter | range |", "|---|---|"]
    for p in space["parameters"]:
        if "choices" in p:
            rng = "one of " + ", ".join(map(str, p["choices"]))
        else:
            kind = "integer" if p.get("integer") else ("log" if p.get("log") else "linear")
            rng = f"{p['low']:g} … {p['high']:g} ({kind})"
        L.append(f"| `{p['name']}` | {rng} |")
    if space["fixed"]:
        L += ["", "Fixed: " + ", ".join(f"`{k}` = {v}" for k, v in space["fixed"].items())]
    L += ["", "## Targets", "",
          f"Each target is scored {_scored_on(targets)}; "
          f"see docs/calibration-tool.md for the formula (nominal weight "
          f"{targets['nominal_weight']:g}).", "", "| target | weight | what |", "|---|---|---|"]
    L += [f"| {t['name']} | {t['weight']:g} | {t.get('what', '')} |".replace("|", "|")
          for t in targets["targets"]]
    L.append("")
    if best is None:
        L += ["No trial has finished yet.", ""]
        path.write_text("\n".join(L))
        return path
    r = best.user_attrs.get("result", {})
    L += [f"## Best setting: trial {best.number}, score {best.value:.4f}", "",
          f"holds on the nominal physics: {r.get('holds', 0):.2f} of the targets' weight; "
          f"under every physics: {r.get('robust', 0):.2f}.", "",
          "| parameter | value |", "|---|---|"]
    L += [f"| `{k}` | {_fmt(v)} |" for k, v in best.params.items()]
    L += ["", "| target | weight | score | " + " | ".join(physics) + " |",
          "|---|---|---|" + "---|" * len(physics)]
    tg = r.get("targets", {})
    for t in targets["targets"]:
        o = tg.get(t["name"], {})
        cells = []
        for p in physics:
            x = o.get(p)
            cells.append("–" if x is None else
                         f"{'✅' if x['holds'] else '❌'} {x['support']:.2f}: "
                         f"{x['detail']}".replace("|", "\\|"))
        L.append(f"| {t['name']} | {t['weight']:g} | {o.get('score', float('nan')):.3f} | "
                 + " | ".join(cells) + " |")
    L += ["", "(✅ holds / ❌ does not; the number is the support: the share of seeds, or of "
          "single-seed grids, that meet it.)", ""]
    first = trials[0]
    if first.number != best.number and space.get("enqueue"):
        fr = first.user_attrs.get("result", {})
        L += [f"Trial {first.number} (the first enqueued setting) scored {first.value:.4f} "
              f"(holds {fr.get('holds', 0):.2f}, robust {fr.get('robust', 0):.2f}).", ""]
    L += ["## Figures", "", f"![best so far]({CURVE})", "", f"![importances]({IMPORTANCE})",
          ""]
    if imp:
        L += ["Importances (PED-ANOVA): " + ", ".join(f"`{k}` {v:.2f}" for k, v in imp.items())
              + (f" — from only {len(trials)} trials (PED-ANOVA compares the best 10 % with "
                 f"all), so read them as a hint" if len(trials) < 30 else ""), ""]
    L += ["## Files", "",
          f"- `{BEST}`: the best setting (`centipede run --config {BEST}`)",
          f"- `{TRIALS}`: one row per finished trial (state, parameters, score, every "
          f"target)",
          "- rerunning the command resumes the study; with `--trials` reached it computes "
          "nothing and rewrites these files", ""]
    path.write_text("\n".join(L))
    return path


def write(study, out: Path, *, study_path: Path | None = None) -> list[Path]:
    """Write every output of ``study`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    imp = importances(study)
    made = [write_trials(study, out / TRIALS), plot_curve(study, out / CURVE),
            plot_importances(study, out / IMPORTANCE, imp)]
    b = write_best(study, out / BEST, study_path=study_path)
    if b is not None:
        made.append(b)
    made.append(write_report(study, out / REPORT, study_path=study_path, imp=imp))
    return made
