"""What several probes share: ``--set`` overrides, running the simulator on a compiled
model a probe has changed (without changing the runner), and the ``run`` / ``table``
command line of the probes that keep their runs as JSON lines."""

from __future__ import annotations

import argparse
import contextlib
import itertools
import json
import sys
from collections import defaultdict
from pathlib import Path

from centipede import config, sim
from centipede.calibrate.space import flatten, nest


def _dotted(pairs) -> dict:
    """``["physics.link_yaw_scale=0.35", "controller.hold_force=true"]`` -> dotted names
    and values (true/false, numbers or words)."""
    def value(text: str):
        low = text.lower()
        if low in ("true", "false"):
            return low == "true"
        try:
            return float(text)
        except ValueError:
            return text           # a choice, e.g. body.foot_sensor=pressure
    return {k: value(v) for k, v in (p.split("=", 1) for p in pairs)}


def overrides(pairs) -> dict:
    """``--set`` pairs as nested tables."""
    return nest(_dotted(pairs))


def base(config_path, pairs) -> dict:
    """A config TOML's tables (none: {}) with ``--set`` overrides laid over them name by
    name, as ``centipede calibrate`` lays a setting over its fixed tables
    (``body.body_active.linear_k=750`` keeps the group's other values)."""
    tables = config.load_toml(Path(config_path)) if config_path else {}
    return nest({**flatten(tables), **_dotted(pairs)})


def seed_range(text: str) -> list[int]:
    """``"0-9"`` -> seeds 0..9; ``"3"`` -> [3]."""
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def compiled(cfg):
    """(model, layout) the runner compiles for ``cfg``."""
    return sim._models([cfg])[0]


@contextlib.contextmanager
def runs_on(model, layout):
    """Within the block, ``sim.run_batch`` steps this (model, layout) instead of the one
    it would compile: every config of a batch must be the model's."""
    original = sim._compiled
    sim._compiled = lambda *args: (model, layout)
    try:
        yield
    finally:
        sim._compiled = original


def run_missing(results: Path, label: str, config_path, pairs, conditions, seeds,
                duration: float = 100.0, nthread: int = 2, *, record: str = "tail",
                extra=None) -> int:
    """Simulate the (condition, seed) runs of one setting that ``results`` (JSON lines)
    lacks and append one line per run: label, overrides, condition, seed, status,
    pattern, distance, IPD mean/std, undulation, segment-length std and the run's key.
    ``conditions``: (name, variant, beta, leg length[, dict of more resolve() keywords,
    e.g. ``{"scenario": "climb", "incline": 90.0}``]). A stored (label, condition, seed,
    key) is not run again. ``record``: what ``sim.run_batch`` keeps ("full" for every
    step); ``extra(result)``: more fields for a run that ended ok, from its timeseries.
    Returns the number of runs simulated."""
    tables = base(config_path, pairs)
    done = set()
    if results.exists():
        for line in results.read_text().splitlines():
            r = json.loads(line)
            done.add((r["label"], r["condition"], r["seed"], r["key"]))
    todo = []
    for name, variant, beta, leg, *more in conditions:
        for seed in seeds:
            cfg = config.resolve(tables, variant=variant, beta=beta, leg_length=leg,
                                 seed=seed, duration=duration, **(more[0] if more else {}))
            if (label, name, seed, cfg.key()) not in done:
                todo.append((name, seed, cfg))
    if not todo:
        return 0
    # one batch per scenario (a batch's simulations share it)
    todo.sort(key=lambda t: t[2].scenario.name)
    res = [r for _, group in itertools.groupby(todo, key=lambda t: t[2].scenario.name)
           for r in sim.run_batch([c for _, _, c in group], nthread=nthread, record=record)]
    with results.open("a") as fh:
        for (name, seed, cfg), r in zip(todo, res):
            s = r.summary
            row = {"label": label, "set": list(pairs), "config": config_path,
                   "condition": name, "seed": seed, "status": s["status"],
                   "pattern": s["pattern"], "distance": s["distance"],
                   "ipd_mean": s.get("ipd_mean"), "ipd_std": s.get("ipd_std"),
                   "undulation_mean": s.get("undulation_mean"),
                   "segment_length_std": s.get("segment_length_std"), "key": cfg.key()}
            if extra is not None and s["status"] == "ok":
                row.update(extra(r))
            fh.write(json.dumps(row) + "\n")
    return len(todo)


def run_chosen(results: Path, conditions, args) -> int:
    """``run_missing`` for the ``run`` command's arguments, on the conditions it names
    (``--conditions``; all of them when not given or not offered)."""
    chosen = getattr(args, "conditions", None)
    conditions = [c for c in conditions if not chosen or c[0] in chosen]
    return run_missing(results, args.label, args.config, args.set, conditions,
                       seed_range(args.seeds), args.duration, args.nthread)


SHORT_PATTERNS = {"not_converged": "nc", "in_phase": "inph", "peristaltic": "peri",
                  "direct_low": "dirL", "direct_high": "dirH", "retrograde_low": "retL",
                  "retrograde_high": "retH"}


def short_pattern(p: str) -> str:
    """A pattern's short name for a table cell (a status such as "unstable" passes)."""
    return SHORT_PATTERNS.get(p, p)


def stores_main(doc: str, render, argv=None) -> int:
    """The command line of a probe that reads reproduction stores: ``STORE...``, each
    checked to exist (one error line, exit 2), then ``render(stores)`` printed."""
    p = argparse.ArgumentParser(description=doc.splitlines()[0])
    p.add_argument("stores", nargs="+", type=Path, help="reproduction store.db files")
    a = p.parse_args(argv)
    for s in a.stores:
        if not s.exists():
            print(f"error: store: {s} does not exist", file=sys.stderr)
            return 2
    print(render(a.stores))
    return 0


def rows_by_label(results: Path) -> tuple[list[str], dict[str, list[dict]]]:
    """A probe's JSON lines grouped by setting: (labels in first-run order, label -> rows)."""
    rows = [json.loads(x) for x in results.read_text().splitlines()] if results.exists() else []
    by: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        by[r["label"]].append(r)
    return list(by), by


def cli(doc: str, cmd_run, cmd_table, *, seeds: str, conditions: bool = False, argv=None) -> int:
    """The ``run`` / ``table`` command line of a probe that stores its runs with
    ``run_missing``: ``run --label L [--config C] [--set k=v ...] [--seeds a-b]
    [--conditions ...] [--duration s] [--nthread n]`` and ``table``."""
    p = argparse.ArgumentParser(description=doc.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="simulate the missing runs of one setting")
    r.add_argument("--label", required=True, help="the setting's name in the table")
    r.add_argument("--config", help="a config TOML under the overrides")
    r.add_argument("--set", nargs="*", default=[], help="table.field=value overrides")
    r.add_argument("--seeds", default=seeds, help="first-last")
    if conditions:
        r.add_argument("--conditions", nargs="*", help="a subset of the conditions")
    r.add_argument("--duration", type=float, default=100.0)
    r.add_argument("--nthread", type=int, default=2)
    sub.add_parser("table", help="print the table (markdown)")
    args = p.parse_args(argv)
    (cmd_run if args.cmd == "run" else cmd_table)(args)
    return 0
