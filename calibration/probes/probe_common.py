"""What several probes share: ``--set`` overrides and running the simulator on a compiled
model a probe has changed (without changing the runner)."""

from __future__ import annotations

import contextlib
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
