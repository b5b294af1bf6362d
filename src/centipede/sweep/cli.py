"""The sweep subcommands: sweep, sweep-status, export, figure, reproduce.

``register(subparsers)`` adds them to ``centipede``'s parser; bad input is one line naming
the flag and the allowed values, exit status 2 (argparse errors, ConfigError, UsageError).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

from ..config import VARIANTS
from ..errors import UsageError
from .experiments import EXPERIMENTS, GRIDS, MAX_TRIALS

FORMATS = ("csv", "parquet", "netcdf")
SUFFIX = {"csv": ".csv", "parquet": ".parquet", "netcdf": ".nc"}


def _usage(message: str) -> Exception:
    return UsageError(message)


def _need(*modules: str) -> None:
    """Import the sweep extra's packages a command uses; one line saying what to install
    when one is missing (the core install has none of them)."""
    import importlib
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:
            raise _usage(f"needs the sweep extra (no module {name!r}): pip install "
                         "'centipede[sweep]'") from None


def _variants(text: str) -> tuple[str, ...]:
    parts = tuple(p.strip() for p in text.split(",") if p.strip())
    if not parts or any(p not in VARIANTS for p in parts) or len(set(parts)) != len(parts):
        raise argparse.ArgumentTypeError(
            f"must be a comma-separated list of distinct {', '.join(VARIANTS)}; got {text!r}")
    return parts


def _int(lo: int, hi: int | None = None):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            v = None
        if v is None or v < lo or (hi is not None and v > hi):
            rng = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
            raise argparse.ArgumentTypeError(f"must be an integer {rng}, got {text!r}")
        return v
    return parse


def _duration(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not (0.02 <= v <= 1e4):
        raise argparse.ArgumentTypeError(f"must be a number of simulated seconds in "
                                         f"[0.02, 10000], got {text!r}")
    return v


def _command() -> str:
    return "centipede " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def _base(args) -> dict | None:
    if not getattr(args, "config", None):
        return None
    from ..config import load_toml, resolve
    base = load_toml(args.config)
    cfg = resolve(base)                       # validate now: one line naming the field
    if getattr(args, "backend", "cpu") == "warp":
        from .. import warp_backend
        warp_backend.check_config(cfg)
    return base


def _store_path(text: str, *, must_exist: bool) -> Path:
    p = Path(text)
    if must_exist and not p.is_file():
        raise _usage(f"--store: no store at {p}")
    return p


def _run_flags(p: argparse.ArgumentParser, *, variants: bool = True) -> None:
    g = p.add_argument_group("grid and backend")
    g.add_argument("--grid", choices=GRIDS, default=None,
                   help="conditions to run: quick (4 x 4 x 1 trial, for CI), medium "
                        "(≈ 8 x 8 x 3 trials), full (the paper: 32 x 32 x 10 trials); "
                        "default quick for sweep, medium for reproduce")
    if variants:
        g.add_argument("--variants", type=_variants, metavar="V[,V...]",
                       help="controller variants, comma-separated from A, C, A+C "
                            "(default: the experiment's; Exp. 4 runs A+C)")
    g.add_argument("--trials", type=_int(1, MAX_TRIALS), metavar="N",
                   help=f"trials per condition, seeds 0..N-1, 1-{MAX_TRIALS} "
                        "(default: the grid's)")
    g.add_argument("--duration", type=_duration, metavar="S",
                   help="simulated seconds per run, 0.02-10000 (default 100, the paper's)")
    backend_flags(g)
    warp_flags(g)
    g.add_argument("--quiet", action="store_true", help="no progress bar on stderr")


def warp_flags(g) -> None:
    """--backend, --device and --worlds: step the runs on MuJoCo Warp (checked by
    _check_backend)."""
    g.add_argument("--backend", choices=("cpu", "warp"), default="cpu",
                   help="physics engine: cpu (MuJoCo, the default, bit-identical runs) or "
                        "warp (MuJoCo Warp: thousands of worlds per batch on a GPU; needs "
                        "centipede[gpu]; see docs/gpu.md)")
    g.add_argument("--device", metavar="DEV",
                   help="with --backend warp: cuda, cuda:N or cpu (Warp's CPU device, "
                        "slow: for checks) (default cuda:0)")
    g.add_argument("--worlds", type=_int(1, 65536), metavar="N",
                   help="with --backend warp: worlds per batch, 1-65536 (default 8192 on "
                        "a GPU, 32 on the CPU device)")


def backend_flags(g) -> None:
    """--workers and --dask: where the sweep engine runs its chunks (checked by
    _check_backend); shared by every command that computes runs through it."""
    g.add_argument("--workers", type=_int(1, 4096), metavar="N",
                   help="local worker processes (default: all cores); not with --dask "
                        "(the cluster's workers run the chunks)")
    g.add_argument("--dask", metavar="ADDRESS",
                   help="run on a dask.distributed cluster: scheduler address "
                        "(tcp://host:8786) or scheduler file (*.json); see docs/sweeps.md for SLURM")


def _check_backend(args) -> None:
    if args.dask and args.workers is not None:
        raise _usage("--workers: has no meaning with --dask (the cluster's workers run the "
                     "chunks); leave one of them out")
    backend = getattr(args, "backend", "cpu")
    if backend != "warp":
        for flag in ("device", "worlds"):
            if getattr(args, flag, None) is not None:
                raise _usage(f"--{flag}: only with --backend warp")
        return
    for flag, why in (("workers", "one process steps all worlds"),
                      ("dask", "the worlds run on one device"),
                      ("chunk", "use --worlds for the batch size")):
        if getattr(args, flag, None) is not None:
            raise _usage(f"--{flag}: has no meaning with --backend warp ({why}); leave it "
                         "out")
    from .. import warp_backend
    args.device = warp_backend.check_device(args.device or "cuda:0")


def _stop_on_sigterm() -> None:
    """SLURM and friends stop jobs with SIGTERM: unwind like Ctrl-C, so that the workers
    are shut down and the session is closed (finished chunks are committed anyway)."""
    import signal

    def stop(signum, frame):
        raise SystemExit(128 + signum)
    signal.signal(signal.SIGTERM, stop)


def cmd_sweep(args) -> int:
    _check_backend(args)
    _need("tqdm", *(("distributed",) if args.dask else ()))
    from . import engine
    _stop_on_sigterm()
    base = _base(args)
    store = Path(args.store) if args.store else Path("sweeps") / f"{args.experiment}.db"
    grid = args.grid or "quick"
    try:
        res = engine.run(args.experiment, store=store, grid=grid, variants=args.variants,
                         trials=args.trials, duration=args.duration, base=base,
                         workers=args.workers, dask=args.dask, chunk=args.chunk,
                         retry_failed=args.retry_failed, progress=not args.quiet,
                         command=_command(), backend=args.backend, device=args.device,
                         worlds=args.worlds)
    except OSError as exc:
        if args.dask:
            raise _usage(f"--dask: cannot reach the scheduler at {args.dask}: {exc}") from None
        raise
    from .store import Store
    with Store(store, create=False) as st:
        cnt = st.counts(args.experiment)
    did = (f"computed {res.computed} in {res.wall_s:.1f} s ({res.runs_per_s:.2f} runs/s) "
           f"on {res.workers} {res.backend} worker(s)" if res.computed or res.failed
           else "computed 0 (all stored)")
    print(f"{args.experiment} ({grid}): {cnt['total']} runs, {cnt['done']} finished "
          f"({cnt['unstable']} unstable, {cnt['fell']} fell), {cnt['failed']} failed, "
          f"{cnt['pending']} pending; {did} -> {store}")
    return 0 if cnt["pending"] == 0 else 1


def cmd_status(args) -> int:
    from .store import Store, StoreError
    try:
        with Store(_store_path(args.store, must_exist=True), create=False) as st:
            names = [args.experiment] if args.experiment else st.experiments()
            if not names:
                raise _usage(f"--store: {args.store} holds no sweep")
            per = {n: (st.spec(n), st.counts(n) | {"stale": st.stale(n)}) for n in names}
    except StoreError as exc:
        raise _usage(f"--store: {exc}") from None
    keys = ("total", "done", "failed", "unstable", "stale")
    total = {k: sum(c[k] for _, c in per.values()) for k in keys}
    if args.json:
        print(json.dumps(total))
        return 0
    for n, (spec, c) in per.items():
        print(f"{n} ({spec.grid}, {spec.duration:g} s): {c['done']}/{c['total']} finished "
              f"({c['unstable']} unstable, {c['fell']} fell), {c['failed']} failed, "
              f"{c['pending']} pending")
        if c["stale"]:
            print(f"  stale: {c['stale']} of these runs were computed by another version of "
                  f"the body model or physics code; `centipede sweep` recomputes them")
    return 0


def cmd_export(args) -> int:
    _need("pandas", "xarray", *{"parquet": ("pyarrow",), "netcdf": ("netCDF4",)}.get(
        args.format, ()))
    from . import data
    from .store import Store, StoreError
    src = _store_path(args.store, must_exist=True)
    out = Path(args.out) if args.out else src.with_suffix(SUFFIX[args.format])
    try:
        with Store(src, create=False) as st:
            names = [args.experiment] if args.experiment else st.experiments()
            if not names:
                raise _usage(f"--store: {src} holds no sweep")
            if args.format == "netcdf":
                if out.exists():
                    out.unlink()
                for i, n in enumerate(names):
                    ds = data.load_dataset(st, n)
                    ds.to_netcdf(out, mode="w" if i == 0 else "a", group=n,
                                 engine="netcdf4")
                    if EXPERIMENTS[n].timeseries and st.series(n):
                        data.load_series(st, n).to_netcdf(out, mode="a",
                                                          group=f"{n}-series",
                                                          engine="netcdf4")
            else:
                df = data.load_frame(st, args.experiment)
                if args.format == "csv":
                    df.to_csv(out, index=False)
                else:
                    df.to_parquet(out, index=False)
    except StoreError as exc:
        raise _usage(f"--store: {exc}") from None
    except OSError as exc:
        raise _usage(f"--out: cannot write {out}: {exc.strerror or exc}") from None
    print(f"wrote {out} ({args.format}: {', '.join(names)})")
    return 0


def cmd_figure(args) -> int:
    _need("pandas", "xarray")
    from . import figures
    from .store import StoreError
    src = _store_path(args.store, must_exist=True)
    out = Path(args.out) if args.out else Path(f"{args.experiment}.png")
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise _usage(f"--out: must end in .png, .pdf or .svg, got {out.name!r}")
    try:
        figures.figure(src, args.experiment, out)
    except StoreError as exc:
        raise _usage(f"--store: {exc}") from None
    print(f"wrote {out}")
    return 0


def cmd_reproduce(args) -> int:
    _check_backend(args)
    _need("tqdm", "pandas", "xarray", *(("distributed",) if args.dask else ()))
    from . import report
    _stop_on_sigterm()
    base = _base(args)
    t0 = time.perf_counter()
    try:
        path = report.reproduce(out=args.out, grid=args.grid or "medium", store=args.store,
                                workers=args.workers, dask=args.dask,
                                backend=args.backend, device=args.device,
                                worlds=args.worlds, duration=args.duration, trials=args.trials, base=base,
                                progress=not args.quiet, command=_command())
    except OSError as exc:
        if args.dask:
            raise _usage(f"--dask: cannot reach the scheduler at {args.dask}: {exc}") from None
        raise
    findings = report.evaluate(Path(args.store) if args.store else Path(args.out) / "store.db")
    held = sum(f.holds is True for f in findings)
    print(f"wrote {path}: {held} of {len(findings)} findings hold "
          f"({time.perf_counter() - t0:.0f} s)")
    return 0


def register(sub) -> None:
    """Add sweep, sweep-status, export, figure and reproduce to ``sub`` (subparsers)."""
    exps = tuple(EXPERIMENTS)
    help_exp = ("experiment: " + "; ".join(f"{e.name} = Exp. {e.number}, {e.title}"
                                           for e in EXPERIMENTS.values()))

    s = sub.add_parser("sweep", help="run (or resume) one of the paper's experiments",
                       description="Run the grid of one of the paper's four experiments into a "
                       "SQLite store, resuming whatever is already there: finished runs are "
                       "never recomputed; a run whose worker dies is recorded failed and "
                       "retried once. Exit status 1 if runs are left pending.")
    s.add_argument("experiment", choices=exps, help=help_exp)
    _run_flags(s)
    s.add_argument("--store", metavar="FILE",
                   help="SQLite store (created if missing; default sweeps/<experiment>.db)")
    s.add_argument("--config", metavar="FILE.toml",
                   help="base config for every run (e.g. a [physics] table); the "
                        "experiment's own parameters override it")
    s.add_argument("--chunk", type=_int(1, 1024), metavar="K",
                   help="runs per mujoco.batch on one worker (default: up to 16)")
    s.add_argument("--retry-failed", action="store_true",
                   help="also rerun runs that already failed twice")
    s.set_defaults(func=cmd_sweep)

    st = sub.add_parser("sweep-status", help="how far a store's grid is",
                        description="Count the runs of the grid(s) recorded in a store: "
                        "done = finished (ok, unstable or fell), failed = gave up after a "
                        "retry, unstable = finished unstable (a subset of done).")
    st.add_argument("--store", required=True, metavar="FILE", help="SQLite store to read")
    st.add_argument("--experiment", choices=exps,
                    help="only this experiment's grid (default: all in the store)")
    st.add_argument("--json", action="store_true",
                    help='print one JSON object {"total", "done", "failed", "unstable"}')
    st.set_defaults(func=cmd_status)

    e = sub.add_parser("export", help="write a store's results as csv, parquet or netcdf",
                       description="Export the grid(s) of a store: csv and parquet as one row "
                       "per run; netcdf as one xarray group per experiment (dimensions "
                       "variant, beta, the swept axis, trial), Exp. 4's time series in "
                       "group mixed-series.")
    e.add_argument("--store", required=True, metavar="FILE", help="SQLite store to read")
    e.add_argument("--format", required=True, choices=FORMATS, help="output format")
    e.add_argument("--out", metavar="FILE",
                   help="output file (default: the store's name with .csv/.parquet/.nc)")
    e.add_argument("--experiment", choices=exps,
                   help="only this experiment (default: all in the store)")
    e.set_defaults(func=cmd_export)

    f = sub.add_parser("figure", help="draw the paper's figure of an experiment",
                       description="Exp. 1-3: distance (top) and most frequent pattern "
                       "(bottom) heatmaps, one column per variant, beta vertical. Exp. 4: "
                       "IPD/CPD time series of the front and back halves, and of each half "
                       "alone.")
    f.add_argument("experiment", choices=exps, help=help_exp)
    f.add_argument("--store", required=True, metavar="FILE", help="SQLite store to read")
    f.add_argument("--out", metavar="FIG.png",
                   help="image to write, .png/.pdf/.svg (default <experiment>.png)")
    f.set_defaults(func=cmd_figure)

    r = sub.add_parser("reproduce", help="run all four experiments and write REPORT.md",
                       description="Run Exp. 1-4 into one store (resuming), draw their "
                       "figures and write REPORT.md with the paper's findings evaluated from "
                       "the results.")
    _run_flags(r, variants=False)
    r.add_argument("--out", default="reproduction", metavar="DIR",
                   help="folder for REPORT.md, the figures and (default) the store "
                        "(default: reproduction)")
    r.add_argument("--store", metavar="FILE", help="SQLite store (default DIR/store.db)")
    r.add_argument("--config", metavar="FILE.toml",
                   help="base config for every run of the four experiments (e.g. [body] "
                        "model = \"segments\", or a [physics] table); each experiment's "
                        "own parameters override it")
    r.set_defaults(func=cmd_reproduce)
