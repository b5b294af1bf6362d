"""The ``centipede`` command: parse, build the config, call the library.

Every error a user can cause prints one line naming the field and its allowed range and
exits with status 2; nothing else is printed to stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .config import BODY_MODELS, VARIANTS, load_toml, resolve
from .errors import ConfigError, UsageError

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _leg_length(text: str):
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ConfigError("body.leg_length", "must be a number or comma-separated numbers "
                          f"(one per segment, tail to head), each in [0.5, 12]; got {text!r}")
    return values[0] if len(values) == 1 else values


def _number(field: str, cast):
    def parse(text: str):
        try:
            return cast(text)
        except ValueError:
            kind = "an integer" if cast is int else "a number"
            raise ConfigError(field, f"must be {kind}, got {text!r}") from None
    return parse


def add_config_flags(p: argparse.ArgumentParser, *, run_flags: bool = True) -> None:
    """The flags that build a RunConfig (shared by run, view and export-mjcf)."""
    g = p.add_argument_group("model and run (override --config)")
    g.add_argument("--config", metavar="FILE.toml",
                   help="TOML file setting any model, controller or run parameter "
                        "(tables body, controller, scenario, sim, physics; a run's "
                        "config.toml is one); flags override it")
    g.add_argument("--scenario", choices=("walk", "climb"),
                   help="environment: flat plane (walk, default) or square pole (climb; "
                        "the default body holds on with short legs, as Exp. 3's 1.5, and "
                        "falls off with legs of 2.5 or more, the default 3 included: see "
                        "docs/climbing.md)")
    g.add_argument("--incline", type=str, metavar="DEG",
                   help="climb only: pole angle above the horizontal, 0-93 (default 90); "
                        "an error with walk")
    g.add_argument("--leg-length", type=str, metavar="L[,L...]",
                   help="leg length (hip to foot), one number or one per segment tail to "
                        "head, each 0.5-12 (default 3)")
    g.add_argument("--segments", type=str, metavar="N", help="trunk segments, 3-64 (default 12)")
    g.add_argument("--trunk-mass", type=str, metavar="M",
                   help="mass of one trunk segment, 0.01-10 (default 0.3)")
    g.add_argument("--body-model", type=str, metavar="{" + ",".join(BODY_MODELS) + "}",
                   help="how the body's connections become MuJoCo elements: segments "
                        "(default: six-way compliant trunk links, knees and feet), rigid "
                        "(one rigid body per segment, legs two servoed hinges) or "
                        "mass_points (every mass point a body, every connection a six-way "
                        "spring); each model brings the physics it was calibrated with; "
                        "see docs/body-models.md")
    if run_flags:
        g.add_argument("--variant", type=str, metavar="{A,C,A+C}",
                       help="leg-phase feedback: angle detector (A), contraction detector "
                            "(C) or both (A+C, default)")
        g.add_argument("--beta", type=str, metavar="B",
                       help="brain speed signal (contraction amplitude), 0-10 (default 2)")
        g.add_argument("--duration", type=str, metavar="S",
                       help="simulated seconds, 0.02-10000 (default 100)")
        g.add_argument("--seed", type=str, metavar="K",
                       help="seed of the initial leg phases, integer >= 0 (default 0)")


def config_from_args(args: argparse.Namespace):
    base = load_toml(args.config) if getattr(args, "config", None) else {}
    flat = {
        "scenario": args.scenario,
        "incline": _number("scenario.incline", float)(args.incline) if args.incline else None,
        "leg_length": _leg_length(args.leg_length) if args.leg_length else None,
        "segments": _number("body.segments", int)(args.segments) if args.segments else None,
        "trunk_mass": (_number("body.trunk_mass", float)(args.trunk_mass)
                       if args.trunk_mass else None),
        "body_model": args.body_model,
    }
    if hasattr(args, "variant"):
        if args.variant is not None and args.variant not in VARIANTS:
            raise ConfigError("controller.variant", f"must be one of {', '.join(VARIANTS)}; "
                              f"got {args.variant!r}")
        flat.update(
            variant=args.variant,
            beta=_number("controller.beta", float)(args.beta) if args.beta else None,
            duration=_number("sim.duration", float)(args.duration) if args.duration else None,
            seed=_number("sim.seed", int)(args.seed) if args.seed else None,
        )
    return resolve(base, **flat)


def _default_out(cfg) -> Path:
    from .results import default_name
    return Path("runs") / default_name(cfg)


def _mujoco() -> None:
    """Import mujoco the package's way before any module that needs it (see video.py)."""
    from .video import import_mujoco
    import_mujoco()


def _print_summary(s: dict, cfg, wrote: list[Path]) -> None:
    from .classify import DESCRIPTIONS
    legs = cfg.body.leg_length
    leg_txt = f"{legs:g}" if isinstance(legs, float) else ",".join(f"{x:g}" for x in legs)
    head = (f"{cfg.scenario.name}"
            + (f" (incline {cfg.scenario.incline:g} deg)" if cfg.scenario.climbing else "")
            + f", variant {cfg.controller.variant}, beta {cfg.controller.beta:g}, "
              f"{cfg.body.segments} segments, leg {leg_txt}, {cfg.sim.duration:g} s, "
              f"seed {cfg.sim.seed}")
    print(head)

    def f(x, fmt):
        return "-" if x is None else format(x, fmt)

    rows = [("status", s["status"] + (f" ({s['reason']})" if s.get("reason") else ""))]
    if s["pattern"]:
        rows.append(("pattern", f"{s['pattern']}  ({DESCRIPTIONS[s['pattern']]})"))
    rows += [
        ("distance", f"{f(s['distance'], '.2f')} units"
         + (f"  ({s['speed']:.3f} units/s)" if s.get("speed") is not None else "")),
        ("height gain", f"{f(s['height_gain'], '.2f')} units"),
    ]
    if s.get("ipd_circ_mean") is not None:
        rows += [
            ("IPD", f"{s['ipd_circ_mean']:+.2f} rad  (circular mean, R = "
                    f"{s['ipd_circ_r']:.2f}; < 0: wave head to tail)"),
            ("CPD", f"{s['cpd_circ_mean']:+.2f} rad  (circular mean, R = "
                    f"{s['cpd_circ_r']:.2f}; 0: left and right in phase, ±3.14: anti-phase)"),
            ("feet in contact", f"{100 * s['feet_in_contact']:.0f} %  (mean share of feet "
                                "touching)"),
            ("undulation", f"{f(s['undulation_mean'], '.2f')} deg"),
            ("segment length std", f(s["segment_length_std"], ".4f")),
            ("classifier input", f"IPD {s['ipd_mean']:+.3f} ± {s['ipd_std']:.3f}, CPD "
                                 f"{s['cpd_mean']:+.3f} ± {s['cpd_std']:.3f} rad (linear mean "
                                 "± std of wrapped angles, as the study defines them)"),
        ]
    elif s["status"] == "fell":
        rows.append(("gait", f"fell at t = {s['simulated']:.2f} s: no gait measured"))
    elif s["status"] == "unstable":
        rows.append(("gait", f"unstable at t = {s['simulated']:.2f} s: no gait measured"))
    rows += [
        ("physics dt", f"{s['physics_dt']:g} s; wall {s['wall_s']:.2f} s "
                       f"({s['simulated'] / max(s['wall_s'], 1e-9):.0f}x real time)"),
    ]
    for k, v in rows:
        print(f"  {k:<19s} {v}")
    if wrote:
        print(f"  wrote {wrote[0].parent}/: " + " ".join(p.name for p in wrote))


def cmd_run(args) -> int:
    from . import results
    cfg = config_from_args(args)
    out = Path(args.out) if args.out else (None if args.json else _default_out(cfg))
    size = _video_size(args, out)          # checked before simulating
    state = "new"
    if out is not None:                    # so is the folder: never replace another run
        try:
            state = results.prepare_out(out, cfg, force=args.force)
        except results.OutputExists as exc:
            raise UsageError(f"--out: {exc}") from None
    _mujoco()
    from . import plots
    from .sim import run
    res = run(cfg, frame_rate=None if size is None else _video_fps())
    wrote: list[Path] = []
    if out is not None:
        wrote = results.save_run(out, cfg, res.summary, res.timeseries)
        if res.summary["simulated"] > 0:
            wrote += plots.run_figures(res.timeseries, out, title=_title(cfg, res.summary))
        if size is not None and len(res.frames["t"]):
            wrote.append(_video("write_video", cfg, res.frames, out / "run.mp4", size))
    if args.json:
        print(json.dumps(res.summary))
    else:
        _print_summary(res.summary, cfg, wrote)
        if state == "same":
            print("  (the folder held this same run, same config: rewritten, identical "
                  "results)")
        elif state == "replaced":
            print("  (--force: replaced the different run that was in the folder)")
    return 0


def _title(cfg, s) -> str:
    return (f"{cfg.scenario.name}, {cfg.controller.variant}, beta {cfg.controller.beta:g}, "
            f"seed {cfg.sim.seed}: {s['pattern'] or s['status']}")


def cmd_export_mjcf(args) -> int:
    cfg = config_from_args(args)
    _mujoco()
    from .model import build_spec
    spec = build_spec(cfg)
    path = Path(args.file)
    try:
        path.write_text(spec.to_xml())
    except OSError as exc:
        raise UsageError(f"FILE: cannot write {path}: {exc.strerror}") from None
    print(f"wrote {path} (timestep {cfg.physics.timestep:g} s; no controller: in "
          f"python -m mujoco.viewer --mjcf={path} it stands still; centipede view walks it)")
    return 0


def _worlds_list(text: str) -> tuple[int, ...]:
    try:
        out = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        out = ()
    if not out or any(not 1 <= w <= 65536 for w in out):
        raise argparse.ArgumentTypeError(
            f"must be comma-separated world counts in [1, 65536], got {text!r}")
    return out


def _bench_warp(args) -> int:
    for flag in ("scaling", "gym"):
        if getattr(args, flag):
            raise UsageError(f"--{flag}: cannot be combined with --backend warp")
    if args.repeat is not None:
        raise UsageError("--repeat: has no meaning with --backend warp (each world count "
                         "is timed once); leave it out")
    duration = 10.0 if args.duration is None else args.duration
    if not (0.2 <= duration <= 10000):
        raise ConfigError("--duration", f"must be a number in [0.2, 10000], got {duration}")
    from . import bench, warp_backend
    device = warp_backend.check_device(args.device or "cuda:0")
    result = bench.warp_bench(worlds=args.worlds or bench.WARP_WORLDS, device=device,
                              duration=duration)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"MuJoCo Warp on {result['device']} ({result['device_name']}), "
          f"{duration:g} s per world:")
    for r in result["worlds"].values():
        print(f"  {r['worlds']:6d} worlds: {r['world_steps_per_s']:12.0f} world-steps/s "
              f"({r['world_steps_per_s_loop']:.0f} stepping alone), "
              f"{r['evals_100s_per_s']:8.2f} 100-s evaluations/s, {r['ok']} ok")
    print(f"  full Exp. 1 grid ({result['exp1_full_grid_runs']} runs): "
          f"≈ {result['exp1_full_grid_s'] / 60:.1f} min")
    return 0


def cmd_bench(args) -> int:
    if args.config is not None and (args.scaling or args.gym or args.backend == "warp"):
        raise UsageError("--config: has no meaning with --scaling, --gym or --backend warp; "
                         "leave it out")
    if args.backend == "warp":
        return _bench_warp(args)
    for flag in ("device", "worlds"):
        if getattr(args, flag) is not None:
            raise UsageError(f"--{flag}: only with --backend warp")
    if args.scaling and args.gym:
        raise UsageError("--gym: cannot be combined with --scaling; choose one")
    if args.body_model is not None and (args.scaling or args.gym):
        raise UsageError("--body-model: has no meaning with --scaling or --gym (they time "
                         "the default body); leave it out")
    if args.scaling and args.repeat is not None:
        raise UsageError("--repeat: has no meaning with --scaling (each body is timed "
                         "once); leave it out")
    args.repeat = 3 if args.repeat is None else args.repeat
    if args.repeat < 1:
        raise ConfigError("--repeat", f"must be an integer >= 1, got {args.repeat}")
    if args.duration is not None and not (0.2 <= args.duration <= 10000):
        raise ConfigError("--duration", f"must be a number in [0.2, 10000], got {args.duration}")
    _mujoco()
    from . import bench
    if args.scaling:
        rows = bench.scaling(**({} if args.duration is None else {"duration": args.duration}))
        if args.json:
            print(json.dumps(rows))
        else:
            for r in rows:
                print(f"segments {r['segments']:3d}  leg {r['leg_length']:5.2f}  nv {r['nv']:4d}  "
                      f"{r['us_per_control_step']:7.1f} us/step  {r['realtime_factor']:7.1f}x")
        return 0
    duration = 100.0 if args.duration is None else args.duration
    if args.gym:
        try:
            result = bench.gym_bench(repeat=args.repeat, duration=duration)
        except ImportError as exc:
            raise UsageError(f"--gym: {exc}") from None
        if args.json:
            print(json.dumps(result))
        else:
            for name in bench.SCENARIOS:
                r = result[name]
                print(f"{name:<6s} {r['batch_size']} worlds: run_batch "
                      f"{r['run_batch_evals_per_s']:.2f} evals/s, vector env "
                      f"{r['vector_env_evals_per_s']:.2f} evals/s, ratio "
                      f"{r['vector_env_ratio']:.3f} (CPU time {r['vector_env_ratio_cpu']:.3f}),"
                      f" distances equal: {r['distances_equal']}")
        return 0
    base = None
    if args.config:
        base = load_toml(args.config)
        if args.body_model is not None:
            raise UsageError("--body-model: not with --config (the config names its body "
                             "model); leave one out")
        models = (resolve(base).body.model,)
    else:
        models = BODY_MODELS if args.body_model is None else (args.body_model,)
    result = bench.bench(repeat=args.repeat, duration=duration, models=models, base=base)
    if args.config:
        result["config"] = str(args.config)
    print(json.dumps(result, indent=None if args.json else 2) if args.json
          else bench.format_table(result))
    return 0


def _video(name: str, *a):
    """centipede.video.<name>(*a), its errors turned into one-line usage errors."""
    from . import video
    try:
        return getattr(video, name)(*a)
    except video.VideoError as exc:
        raise UsageError(str(exc)) from None


def _video_fps() -> int:
    from .video import FPS
    return FPS


def _video_size(args, out):
    """(W, H) when the run asked for a video (backend and writer checked), else None."""
    if not (getattr(args, "video", False) or getattr(args, "video_size", None)):
        return None
    if out is None:
        raise UsageError("--video: needs --out DIR (with --json and no --out nothing is "
                         "written)")
    return _video("check", args.video_size)


def cmd_view(args) -> int:
    cfg = config_from_args(args)
    _mujoco()
    t = _video("view", cfg)
    print(f"viewer closed after {t:.2f} simulated s")
    return 0


def cmd_plot(args) -> int:
    from . import plots, results
    folder = Path(args.dir)
    missing = [f for f in (results.SUMMARY, results.TIMESERIES, results.CONFIG)
               if not (folder / f).is_file()]
    if missing:
        raise UsageError(f"DIR: {folder} is not a saved run (no {', '.join(missing)})")
    try:
        cfg, summary, ts = results.load_run(folder)
        need = ("t", "phase_left", "phase_right")
        if any(k not in ts for k in need) or not len(ts["t"]):
            raise ValueError(f"{results.TIMESERIES} lacks {', '.join(need)} or is empty")
    except (OSError, ValueError, KeyError) as exc:
        raise UsageError(f"DIR: cannot read the run in {folder}: "
                         f"{' '.join(str(exc).split())}") from None
    wrote = plots.run_figures(ts, folder, title=_title(cfg, summary))
    print(f"wrote {folder}/: " + " ".join(p.name for p in wrote))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="centipede", description="Decentralised centipede locomotion on MuJoCo "
                "(Norstein et al.): run, look at and sweep the walking and climbing "
                "creature.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    r = sub.add_parser("run", help="simulate one evaluation and summarise it",
                       description="Simulate one evaluation (default: walk, 12 segments, leg "
                       "3, A+C, beta 2, 100 s, seed 0), print its summary and write "
                       "summary.json, timeseries.npz, config.toml and figures.")
    add_config_flags(r)
    r.add_argument("--out", metavar="DIR", help="output folder (default: runs/<scenario>_"
                   "<variant>_beta<beta>_leg<L>_seed<seed>_<hash of the config>; none "
                   "with --json unless given). A folder holding a different run is "
                   "refused; the same run again is rewritten (identical results)")
    r.add_argument("--force", action="store_true",
                   help="replace the run files of a different run in --out")
    r.add_argument("--json", action="store_true",
                   help="print only the summary as one JSON object on stdout")
    r.add_argument("--video", action="store_true",
                   help="also write DIR/run.mp4: 30 frames per simulated second, a camera "
                        "following the creature, feet in contact green, the simulated time "
                        "in a corner (offscreen; needs EGL or OSMesa)")
    r.add_argument("--video-size", metavar="WxH",
                   help="video frame size in pixels, even numbers (default 640x480); "
                        "implies --video")
    r.set_defaults(func=cmd_run)

    e = sub.add_parser("export-mjcf", help="write the model as MJCF XML (no controller)",
                       description="Write the compiled model (creature and environment, "
                       "physics options included) as MJCF. The file carries no "
                       "controller: in python -m mujoco.viewer nothing drives the legs and the "
                       "creature stands still; to watch it walk, use "
                       "centipede view with the same flags.")
    e.add_argument("file", metavar="FILE.xml", help="path of the XML file to write")
    add_config_flags(e, run_flags=False)
    e.set_defaults(func=cmd_export_mjcf)

    v = sub.add_parser("view", help="watch the creature live in MuJoCo's viewer",
                       description="Open MuJoCo's interactive viewer with the controller "
                       "running live in real time (same flags as run; it runs for "
                       "--duration simulated seconds, then holds). Needs a display.")
    add_config_flags(v)
    v.set_defaults(func=cmd_view)

    pl = sub.add_parser("plot", help="re-draw a saved run's figures",
                        description="Re-draw footfall.png and phase_differences.png of a "
                        "saved run folder from its timeseries.npz, without simulating.")
    pl.add_argument("dir", metavar="DIR", help="a run folder written by centipede run --out")
    pl.set_defaults(func=cmd_plot)

    b = sub.add_parser("bench", help="time an evaluation against bare MuJoCo",
                       description="Time a 100-s evaluation through our runner and a bare "
                       "mj_step loop replaying its controls on the same model, for the "
                       "default walker and climber; batch throughput with 1 and 2 workers.")
    b.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    b.add_argument("--repeat", type=int, default=None,
                   help="timed repetitions, the median is reported (default 3; not with "
                        "--scaling)")
    b.add_argument("--duration", type=float, default=None,
                   help="simulated seconds per evaluation (default 100, the paper's; "
                        "with --scaling 20)")
    b.add_argument("--body-model", default=None, choices=BODY_MODELS, metavar="MODEL",
                   help="time only this body model (default: every one: "
                        f"{', '.join(BODY_MODELS)}; not with --scaling or --gym)")
    b.add_argument("--config", metavar="FILE.toml", default=None,
                   help="time this config's body and physics (e.g. "
                        "configs/segments-calibrated.toml) instead of every body model's "
                        "defaults; not with --body-model, --scaling or --gym")
    b.add_argument("--scaling", action="store_true",
                   help="instead: real-time factor against segments (6-48) and leg length")
    b.add_argument("--gym", action="store_true",
                   help="instead: the Gymnasium vector env of 8 worlds driven by the paper's "
                        "controller against run_batch for the same 8 runs: throughput ratio, "
                        "the median of --repeat alternated pairs (needs centipede[gym])")
    b.add_argument("--backend", choices=("cpu", "warp"), default="cpu",
                   help="warp: instead time the MuJoCo Warp backend (world-steps/s and 100-s "
                        "evaluations/s per world count; needs centipede[gpu]; default "
                        "--duration 10)")
    b.add_argument("--worlds", type=_worlds_list, metavar="N[,N...]",
                   help="with --backend warp: world counts to time (default 1024,4096,8192)")
    b.add_argument("--device", metavar="DEV",
                   help="with --backend warp: cuda, cuda:N or cpu (default cuda:0)")
    b.set_defaults(func=cmd_bench)

    from .sweep.cli import register as register_sweeps   # sweep, sweep-status, export, ...
    register_sweeps(sub)
    from .calibrate.cli import register as register_calibrate
    register_calibrate(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"centipede {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except UsageError as exc:
        print(f"centipede {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"centipede {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
