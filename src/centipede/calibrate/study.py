"""The calibration study: an Optuna study in an SQLite file, resumable after any kill.

One file holds both the Optuna study (its RDB tables) and the runs it computed (the sweep
store's ``runs`` table, keyed by ``RunConfig.key()``), so a resumed study, or a trial
that repeats a setting, reads finished runs instead of computing them again.

Resuming: one driver at a time holds ``FILE.lock`` (an OS lock, released when the
process dies, ``kill -9`` included). On start the driver fails every trial left RUNNING
(its driver is gone) and puts every failed trial back in the queue with its parameters
(Optuna's ``RetryHeartbeatStaleTrialCallback``, at most ``MAX_RETRY`` times); the
heartbeat (``HEARTBEAT_S``) covers a driver that hangs rather than dies. ``trials`` is
the study's total: only the missing COMPLETE trials are run.

Pruning (``prune="median"``): when the findings are judged on a grid of several trials
(seeds), a trial is first scored on the grid's first trial alone (stage 1), then on the
first two, and so on; after each stage it reports that partial score to Optuna, and the
pruner stops it when the score is below the median of the complete trials' scores at the
same stage (once ``PRUNE_MIN`` complete trials have one). A pruned trial counts as
finished; TPE ranks it below every complete trial. Complete trials from before pruning
was switched on get their stage scores from their stored runs (nothing is simulated).

Reproducibility: trial k (the k-th to finish) draws from a sampler seeded with
``seed + k`` over the finished history, so an interrupted and resumed study proposes the
same settings as an uninterrupted one; runs are bit-identical for a seed, so it scores
them the same.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import json
import os
import statistics
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..config import ConfigError
from .objective import Evaluation, conflicts, evaluate
from .space import Space
from .targets import Targets

STUDY_NAME = "centipede-calibrate"
SAMPLERS = ("tpe", "cmaes", "random")
PRUNERS = ("none", "median")
PRUNE_MIN = 3          # complete trials with a stage score before any trial is pruned
PARTIALS = "partials"  # study attribute: stage scores of trials run before pruning
HEARTBEAT_S = 10
GRACE_S = 60
MAX_RETRY = 3


class StudyError(Exception):
    """The study file cannot be used as asked (one line for the CLI)."""


@dataclass
class Result:
    """What a ``calibrate`` call did and where the best setting is."""

    study: Path
    out: Path | None
    complete: int
    computed: int
    wall_s: float
    best_number: int | None
    best_score: float | None
    best_params: dict
    pruned: int = 0


def make_sampler(kind: str, seed: int):
    import optuna
    if kind == "tpe":
        return optuna.samplers.TPESampler(seed=seed)
    if kind == "cmaes":
        try:
            import cmaes  # noqa: F401 - Optuna's CMA-ES sampler is built on it
        except ImportError:
            raise StudyError("--sampler: cmaes needs the cmaes package: pip install "
                             "cmaes") from None
        return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)
    if kind == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    raise ConfigError("--sampler", f"must be one of {', '.join(SAMPLERS)}; got {kind!r}")


def stages(targets: Targets) -> list[Targets]:
    """The partial objectives a pruned study scores a trial on before the full one: the
    same targets with the findings judged on the grid's first k trials, k = 1 .. T-1
    (none when no finding is a target or the grid has one trial)."""
    g = targets.grid
    if not targets.findings or g.trials < 2:
        return []
    return [dataclasses.replace(targets, grid=dataclasses.replace(g, trials=k))
            for k in range(1, g.trials)]


def _stage_scores(study, step: int) -> list[float]:
    """The complete trials' scores at ``step``: reported while they ran, or (for trials
    run before pruning was switched on) recomputed from their runs by ``_backfill``."""
    from optuna.trial import TrialState
    old = study.user_attrs.get(PARTIALS, {})
    out = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        v = t.intermediate_values.get(step, old.get(str(t.number), {}).get(str(step)))
        if v is not None:
            out.append(float(v))
    return out


def make_pruner(kind: str):
    """Optuna's no-op pruner, or a median rule over the complete trials' stage scores
    (Optuna's MedianPruner reads only scores reported while a trial ran, so it could not
    use the trials a study ran before pruning was switched on)."""
    import optuna
    if kind == "none":
        return optuna.pruners.NopPruner()
    if kind != "median":
        raise ConfigError("--prune", f"must be one of {', '.join(PRUNERS)}; got {kind!r}")

    class MedianOfStages(optuna.pruners.BasePruner):
        def prune(self, study, trial) -> bool:
            step = trial.last_step
            if step is None:
                return False
            others = _stage_scores(study, step)
            if len(others) < PRUNE_MIN:
                return False
            return trial.intermediate_values[step] < statistics.median(others)

    return MedianOfStages()


def _backfill(study, space: Space, parts: list[Targets], *, store: Path, pool,
              chunk: int | None, command: str | None) -> int:
    """Stage scores of complete trials that ran without pruning, from their stored runs
    (a run missing from the store is computed). Returns how many trials it scored."""
    from optuna.trial import TrialState
    if not parts:
        return 0
    old = dict(study.user_attrs.get(PARTIALS, {}))
    n = 0
    for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        have = old.get(str(t.number), {})
        need = [k for k in range(1, len(parts) + 1)
                if k not in t.intermediate_values and str(k) not in have]
        if not need:
            continue
        have = dict(have)
        for k in need:
            ev = evaluate(space, parts[k - 1], dict(t.params), store=store, pool=pool,
                          chunk=chunk, progress=False, command=command)
            have[str(k)] = ev.score
        old[str(t.number)] = have
        n += 1
    if n:
        study.set_user_attr(PARTIALS, old)
    return n


@contextlib.contextmanager
def _locked(path: Path):
    lock = path.with_name(path.name + ".lock")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(lock, "a+")
    except OSError as exc:
        raise StudyError(f"--study: cannot write next to {path}: "
                         f"{exc.strerror or exc}") from None
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            who = fh.read().strip() or "another process"
            raise StudyError(f"--study: {path} is in use by a running centipede calibrate "
                             f"({who})") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()}")
        fh.flush()
        yield
    finally:
        fh.close()
        with contextlib.suppress(OSError):
            lock.unlink()


@contextlib.contextmanager
def _quiet_optuna():
    import optuna
    level = optuna.logging.get_verbosity()
    optuna.logging.set_verbosity(optuna.logging.ERROR)    # no per-trial chatter
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        warnings.filterwarnings("ignore", category=FutureWarning, module="optuna")
        try:
            yield
        finally:
            optuna.logging.set_verbosity(level)


def storage(path: Path):
    """The study file's Optuna RDB storage (SQLite), with heartbeat and retries."""
    import optuna
    from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback
    return RDBStorage(f"sqlite:///{path.resolve()}",
                      engine_kwargs={"connect_args": {"timeout": 60}},
                      heartbeat_interval=HEARTBEAT_S, grace_period=GRACE_S,
                      heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(
                          max_retry=MAX_RETRY))


def _recover(study) -> int:
    """Fail trials left RUNNING by a dead driver (we hold the lock, so no driver is
    alive) and requeue failed trials not yet retried. Returns how many were requeued."""
    import optuna
    from optuna.storages import RetryHeartbeatStaleTrialCallback
    from optuna.trial import TrialState
    st = study._storage
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        with contextlib.suppress(optuna.exceptions.UpdateFinishedTrialError):
            st.set_trial_state_values(t._trial_id, state=TrialState.FAIL)
    trials = study.get_trials(deepcopy=True)
    retried = {n for t in trials for n in t.system_attrs.get("retry_history", [])}
    retry = RetryHeartbeatStaleTrialCallback(max_retry=MAX_RETRY)
    queued = 0
    for t in trials:
        if t.state == TrialState.FAIL and t.number not in retried:
            before = len(study.get_trials(deepcopy=False))
            retry(study, t)
            queued += len(study.get_trials(deepcopy=False)) - before
    return queued


def _complete(study) -> list:
    from optuna.trial import TrialState
    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))


def _finished(study) -> list:
    """Complete and pruned trials: what ``trials`` counts."""
    from optuna.trial import TrialState
    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED))


def _pruned(study) -> list:
    from optuna.trial import TrialState
    return study.get_trials(deepcopy=False, states=(TrialState.PRUNED,))


def _open_study(path: Path, space: Space, targets: Targets, sampler: str, seed: int):
    import optuna
    from ..sweep.store import Store, StoreError
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        Store(path).close()                 # the run cache's tables, WAL mode, first
    except StoreError as exc:
        raise StudyError(f"--study: {exc}") from None
    stor = storage(path)
    ident = {"space": space.fingerprint(), "targets": targets.fingerprint(),
             "sampler": sampler, "seed": seed}
    if STUDY_NAME in optuna.get_all_study_names(stor):
        study = optuna.load_study(study_name=STUDY_NAME, storage=stor)
        have = study.user_attrs.get("identity")
        if have is None:
            raise StudyError(f"--study: {path} holds a study not made by centipede "
                             f"calibrate")
        for what in ("space", "targets", "sampler", "seed"):
            if have.get(what) != ident[what]:
                was = have.get(what) if what in ("sampler", "seed") else "another one"
                raise StudyError(f"--{what}: {path} was created with {what} {was}; resume "
                                 f"it with the same {what}, or use a new --study")
        return study, stor
    study = optuna.create_study(study_name=STUDY_NAME, storage=stor, direction="maximize",
                                sampler=make_sampler(sampler, seed))
    study.set_user_attr("identity", ident)
    study.set_user_attr("space", space.to_dict())
    study.set_user_attr("targets", targets.to_dict())
    study.set_user_attr("space_path", space.path)
    study.set_user_attr("targets_path", targets.path)
    study.set_user_attr("sessions", [])
    return study, stor


def _enqueue_next(study, space: Space) -> None:
    """Queue the next of the space's enqueued settings, once nothing else waits: a
    requeued (cut-off) trial runs before it, so the order of settings is that of an
    uninterrupted study. An enqueued trial is known by Optuna's ``fixed_params``."""
    from optuna.trial import TrialState
    trials = study.get_trials(deepcopy=False)
    if any(t.state == TrialState.WAITING for t in trials):
        return
    key = lambda d: json.dumps(d, sort_keys=True, default=str)          # noqa: E731
    have = {key(t.system_attrs["fixed_params"]) for t in trials
            if t.state in (TrialState.COMPLETE, TrialState.PRUNED, TrialState.RUNNING)
            and "fixed_params" in t.system_attrs}
    for values in space.enqueue:
        if key(dict(values)) not in have:
            study.enqueue_trial(dict(values))
            return


def _suggest(trial, space: Space) -> dict[str, Any]:
    out = {}
    for p in space.params:
        if p.choices is not None:
            out[p.name] = trial.suggest_categorical(p.name, list(p.choices))
        elif p.integer:
            out[p.name] = trial.suggest_int(p.name, int(p.low), int(p.high), log=p.log)
        else:
            out[p.name] = trial.suggest_float(p.name, p.low, p.high, log=p.log)
    return out


def _bar(total: int, initial: int, progress: bool):
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, unit="trial", file=sys.stderr,
                desc="calibrate", disable=not progress, dynamic_ncols=True, position=0,
                smoothing=0.3)


def calibrate(*, space: Space, targets: Targets, trials: int, study: str | Path,
              out: str | Path | None = None, workers: int | None = None, dask: Any = None,
              sampler: str = "tpe", seed: int = 0, chunk: int | None = None,
              progress: bool = True, command: str | None = None,
              prune: str = "none") -> Result:
    """Run (or resume) a calibration study until it has ``trials`` finished (complete or
    pruned) trials, then write the outputs into ``out`` (if given). See the module
    docstring and docs/calibration-tool.md."""
    import optuna
    from ..sweep import engine
    from . import outputs

    clash = conflicts(space, targets)
    if clash:
        k, who = clash[0]
        raise ConfigError(f"{space.path or 'space'}: {k}", f"is set by target {who}; a "
                          f"target's own parameters cannot be searched or fixed")
    make_sampler(sampler, seed)
    make_pruner(prune)
    parts = stages(targets) if prune != "none" else []
    path = Path(study)
    t0 = time.time()
    computed = 0
    with _locked(path), _quiet_optuna():
        study_obj, stor = _open_study(path, space, targets, sampler, seed)
        _recover(study_obj)
        sessions = list(study_obj.user_attrs.get("sessions", []))
        me = len(sessions)
        done = len(_finished(study_obj))
        work = done < trials       # else only the outputs are rewritten: not a session
        bar = _bar(trials, min(done, trials), progress)
        best = _best(study_obj)
        if best is not None:
            bar.set_postfix(best=f"{best:.3f}", refresh=False)

        def note(trials_run: int) -> None:
            info = {"command": command, "started": t0, "wall_s": time.time() - t0,
                    "trials": trials_run, "sampler": sampler, "seed": seed,
                    "workers": workers, "dask": bool(dask), "prune": prune}
            all_s = sessions[:me] + [info]
            study_obj.set_user_attr("sessions", all_s)

        run_here = 0
        with engine.SharedPool(workers=workers, dask=dask) as pool:
            def objective(trial) -> float:
                values = _suggest(trial, space)
                for k, part in enumerate(parts, 1):
                    ev = evaluate(space, part, values, store=path, pool=pool, chunk=chunk,
                                  progress=progress, command=command)
                    trial.report(ev.score, k)
                    if trial.should_prune():
                        trial.set_user_attr("result", {**ev.to_dict(), "pruned_after": k})
                        raise optuna.TrialPruned()
                ev: Evaluation = evaluate(space, targets, values, store=path, pool=pool,
                                          chunk=chunk, progress=progress, command=command)
                trial.set_user_attr("result", ev.to_dict())
                return ev.score

            try:
                if done < trials:
                    _backfill(study_obj, space, parts, store=path, pool=pool, chunk=chunk,
                              command=command)
                stuck = 0
                while done < trials:
                    _enqueue_next(study_obj, space)
                    s = optuna.load_study(study_name=STUDY_NAME, storage=stor,
                                          sampler=make_sampler(sampler, seed + done),
                                          pruner=make_pruner(prune))
                    s.optimize(objective, n_trials=1, gc_after_trial=False)
                    run_here += 1
                    now = len(_finished(study_obj))
                    stuck = 0 if now > done else stuck + 1
                    if stuck >= 3:
                        raise StudyError(f"--study: {stuck} trials in a row did not finish "
                                         f"(see {path}); is the objective failing?")
                    bar.update(max(0, min(now, trials) - min(done, trials)))
                    done = now
                    best = _best(study_obj)
                    if best is not None:
                        bar.set_postfix(best=f"{best:.3f}", refresh=True)
                    note(run_here)
            finally:
                bar.close()
                if work:
                    with contextlib.suppress(Exception):  # wall time of a cut-off trial too
                        note(run_here)
        with contextlib.suppress(Exception):
            computed = _runs_computed(path, t0)
        res_out = None
        if out is not None:
            res_out = Path(out)
            outputs.write(study_obj, res_out, study_path=path)
        b = _best_trial(study_obj)
        return Result(path, res_out, len(_complete(study_obj)), computed,
                      time.time() - t0, b.number if b else None, b.value if b else None,
                      dict(b.params) if b else {}, len(_pruned(study_obj)))


def _best_trial(study):
    done = _complete(study)
    if not done:
        return None
    return max(done, key=lambda t: (t.value, -t.number))


def _best(study) -> float | None:
    b = _best_trial(study)
    return None if b is None else b.value


def _runs_computed(path: Path, since: float) -> int:
    import sqlite3
    db = sqlite3.connect(path)
    try:
        row = db.execute("SELECT COALESCE(SUM(computed), 0) FROM sessions WHERE "
                         "experiment='calibrate' AND started >= ?", (since,)).fetchone()
        return int(row[0])
    finally:
        db.close()


def load(path: str | Path):
    """An existing study file's Optuna study (read-only use: outputs, analysis)."""
    import optuna
    p = Path(path)
    if not p.is_file():
        raise StudyError(f"--study: no study at {p}")
    with _quiet_optuna():
        stor = storage(p)
        if STUDY_NAME not in optuna.get_all_study_names(stor):
            raise StudyError(f"--study: {p} holds no centipede calibrate study")
        return optuna.load_study(study_name=STUDY_NAME, storage=stor)


def summary_json(res: Result) -> str:
    return json.dumps({"study": str(res.study), "out": str(res.out) if res.out else None,
                       "complete": res.complete, "pruned": res.pruned,
                       "computed_runs": res.computed,
                       "wall_s": round(res.wall_s, 1), "best_trial": res.best_number,
                       "best_score": res.best_score, "best_params": res.best_params})
