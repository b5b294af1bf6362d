"""The ``calibrate`` subcommand. ``register(subparsers)`` adds it to ``centipede``'s
parser; Optuna (the ``[calibrate]`` extra) is imported only when it runs."""

from __future__ import annotations

from pathlib import Path

from .study import PRUNERS, SAMPLERS


def _usage(message: str) -> Exception:
    from ..cli import UsageError
    return UsageError(message)


def _need_extra() -> None:
    missing = []
    for mod in ("optuna", "tqdm", "pandas", "xarray"):
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if missing:
        raise _usage(f"needs {', '.join(missing)}: pip install 'centipede[calibrate]'")


def cmd_calibrate(args) -> int:
    from ..sweep.cli import _check_backend, _command, _stop_on_sigterm
    from .space import load_space
    from .targets import load_targets
    _check_backend(args)
    _need_extra()
    space = load_space(args.space)
    targets = load_targets(args.targets)
    out = Path(args.out) if args.out else Path("calibrations") / Path(args.space).stem
    study_path = Path(args.study) if args.study else out / "study.db"
    from . import study
    _stop_on_sigterm()
    try:
        res = study.calibrate(space=space, targets=targets, trials=args.trials,
                              study=study_path, out=out, workers=args.workers,
                              dask=args.dask, sampler=args.sampler, seed=args.seed,
                              chunk=args.chunk, progress=not args.quiet,
                              command=_command(), prune=args.prune)
    except study.StudyError as exc:
        raise _usage(str(exc)) from None
    except OSError as exc:
        if args.dask:
            raise _usage(f"--dask: cannot reach the scheduler at {args.dask}: {exc}") from None
        raise
    if args.json:
        print(study.summary_json(res))
    else:
        best = (f"best trial {res.best_number}, score {res.best_score:.4f}"
                if res.best_number is not None else "no finished trial")
        pruned = f" (and {res.pruned} pruned)" if res.pruned else ""
        print(f"{res.complete} complete trials{pruned} in {study_path}; {best}; computed "
              f"{res.computed} runs in {res.wall_s:.0f} s -> {out}/")
    return 0


def register(sub) -> None:
    """Add ``calibrate`` to ``sub`` (subparsers)."""
    from ..sweep.cli import _int, backend_flags
    c = sub.add_parser(
        "calibrate", help="search physics settings that reproduce the targets (Optuna)",
        description="Run (or resume) a calibration study: an Optuna sampler proposes "
        "settings of the parameters in --space; each is scored on the targets in "
        "--targets over their seeds, on the nominal physics and perturbed (solver "
        "iterations x2 and tolerance /10; timestep halved), by runs through the sweep "
        "engine. The study and its runs live in one SQLite file; the same command "
        "resumes after any interruption (kill -9 included) and, once --trials trials "
        "have finished, computes nothing and rewrites the outputs: DIR/best.toml, "
        "DIR/trials.csv, DIR/best_so_far.png, DIR/importances.png, DIR/CALIBRATION.md.")
    c.add_argument("--space", required=True, metavar="FILE.toml",
                   help="search space: [parameters] with dotted names and ranges, "
                        "[fixed] overrides (see docs/calibration-tool.md)")
    c.add_argument("--targets", required=True, metavar="FILE.toml",
                   help="targets: phenomenon conditions and report findings with weights")
    c.add_argument("--trials", type=_int(1, 100000), default=100, metavar="N",
                   help="finished (complete or pruned) trials the study must have in "
                        "total, 1-100000 (default 100); only the missing ones run")
    c.add_argument("--study", metavar="FILE",
                   help="SQLite file of the study and its runs (default DIR/study.db)")
    c.add_argument("--out", metavar="DIR",
                   help="output folder (default calibrations/<space file name>)")
    c.add_argument("--sampler", choices=SAMPLERS, default="tpe",
                   help="Optuna sampler: tpe (default), cmaes or random")
    c.add_argument("--prune", choices=PRUNERS, default="none",
                   help="median: score each trial on the findings grid's first trial(s) "
                        "first and stop it there when it scores below the median of the "
                        "complete trials (needs a [grid] of >= 2 trials); none (default)")
    c.add_argument("--seed", type=_int(0, 2**31 - 1), default=0, metavar="K",
                   help="sampler seed (default 0); trial k uses K + k")
    backend_flags(c)
    c.add_argument("--chunk", type=_int(1, 1024), metavar="K",
                   help="runs per mujoco.batch on one worker (default: up to 16)")
    c.add_argument("--json", action="store_true",
                   help="print only a JSON summary (study, trials, best score and setting)")
    c.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    c.set_defaults(func=cmd_calibrate)
