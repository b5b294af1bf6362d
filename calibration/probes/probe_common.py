"""What several probes share: ``--set`` overrides and running the simulator on a compiled
model a probe has changed (without changing the runner)."""

from __future__ import annotations

import contextlib
from pathlib import Path

from centipede import config, sim
from centipede.calibrate.space import nest


def overrides(pairs) -> dict:
    """``["physics.link_yaw_scale=0.35", "controller.hold_force=true"]`` -> nested tables
    (values: true/false, numbers or words)."""
    def value(text: str):
        low = text.lower()
        if low in ("true", "false"):
            return low == "true"
        try:
            return float(text)
        except ValueError:
            return text           # a choice, e.g. body.foot_sensor=pressure
    return nest({k: value(v) for k, v in (p.split("=", 1) for p in pairs)})


def base(config_path, pairs) -> dict:
    """A config TOML's tables (none: {}) with ``--set`` overrides merged in, nested
    tables field by field (``body.body_active.linear_k=750`` keeps the group's other
    values)."""
    tables = config.load_toml(Path(config_path)) if config_path else {}
    return config._merge(tables, overrides(pairs))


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
