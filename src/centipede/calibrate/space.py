"""A search space as data: which parameters of the resolved config a calibration varies.

A space file (TOML) has::

    [parameters]                      # dotted names of RunConfig fields
    "physics.hip_scale" = { low = 0.3, high = 1.2 }             # linear
    "physics.contact_timeconst" = { low = 0.01, high = 0.1, log = true }
    "physics.iterations" = { low = 10, high = 50, int = true }
    "physics.cone" = { choices = ["elliptic", "pyramidal"] }

    [fixed]                           # overrides every run shares (dotted or nested)
    "physics.pitch_scale" = 1.0

    enqueue_defaults = true           # trial 0 = the current defaults (before any table)
    [[enqueue]]                       # further settings to evaluate first
    "physics.hip_scale" = 0.6

Every error is a :class:`~centipede.config.ConfigError` naming the file and the key, so
the CLI prints one line.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ..config import (ADDED_LATER, CONNECTIONS, Body, ConfigError, _SECTIONS, from_dict,
                      load_toml)

SPACE_KEYS = ("parameters", "fixed", "enqueue_defaults", "enqueue")
PARAM_KEYS = ("low", "high", "log", "int", "choices")


@dataclass(frozen=True)
class Param:
    """One searched parameter: a float or int range (linear or log), or choices."""

    name: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False
    choices: tuple | None = None

    def distribution(self):
        """The Optuna distribution of this parameter."""
        import optuna
        if self.choices is not None:
            return optuna.distributions.CategoricalDistribution(list(self.choices))
        if self.integer:
            return optuna.distributions.IntDistribution(int(self.low), int(self.high),
                                                        log=self.log)
        return optuna.distributions.FloatDistribution(self.low, self.high, log=self.log)

    def describe(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(map(str, self.choices))
        kind = "integer" if self.integer else ("log" if self.log else "linear")
        return f"{self.low:g} … {self.high:g} ({kind})"

    def to_dict(self) -> dict:
        return {k: v for k, v in dataclasses.asdict(self).items() if v not in (None, False)}


@dataclass(frozen=True)
class Space:
    """A parsed space: parameters (in file order), fixed overrides (dotted -> value),
    settings to enqueue first (dotted -> value, every parameter set), source path."""

    params: tuple[Param, ...]
    fixed: Mapping[str, Any]
    enqueue: tuple[Mapping[str, Any], ...] = ()
    path: str = ""

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    def setting(self, values: Mapping[str, Any]) -> dict:
        """The nested config mapping of one setting: fixed overrides + parameter values."""
        return nest({**self.fixed, **values})

    def to_dict(self) -> dict:
        """Canonical form (what a study records to recognise its space)."""
        return {"parameters": [p.to_dict() for p in self.params],
                "fixed": dict(sorted(self.fixed.items())),
                "enqueue": [dict(sorted(e.items())) for e in self.enqueue]}

    def fingerprint(self) -> str:
        """What a study records to recognise its space: its canonical form with the body
        model made explicit (the default where the space does not fix one), except the
        model every study made before body.model existed had without saying so
        (config.ADDED_LATER; those studies resume with it fixed), as in RunConfig.key."""
        d = self.to_dict()
        model = self.fixed.get("body.model", Body().model)
        if model == ADDED_LATER["body"]["model"]:
            d["fixed"].pop("body.model", None)
        else:
            d["fixed"]["body.model"] = model
        return json.dumps(d, sort_keys=True, default=str)


def check_keys(prefix: str, table: Mapping, allowed: tuple[str, ...]) -> None:
    """One line naming the first key of ``table`` not in ``allowed`` (field ``prefix`` +
    key: prefix is "file: " at the top level, "label." below it)."""
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise ConfigError(f"{prefix}{unknown[0]}", f"unknown key; allowed: "
                          f"{', '.join(allowed)}")


# --- dotted names ---------------------------------------------------------------------


def field_default(name: str, where: str = "", base: Mapping | None = None) -> Any:
    """The default value of a dotted RunConfig field on top of the nested config ``base``
    (the physics defaults depend on body.model); ConfigError if there is none."""
    parts = name.split(".")
    label = f"{where}{name}"
    sections = ", ".join(_SECTIONS)
    if len(parts) < 2 or parts[0] not in _SECTIONS:
        raise ConfigError(label, f"unknown parameter; a dotted name section.field with "
                          f"section one of {sections}")
    obj = from_dict(base or {})
    sec = getattr(obj, parts[0])
    names = [f.name for f in dataclasses.fields(sec)]
    if parts[1] not in names:
        raise ConfigError(label, f"unknown parameter; {parts[0]} has {', '.join(names)}")
    value = getattr(sec, parts[1])
    if parts[0] == "body" and parts[1] in CONNECTIONS:
        sub = [f.name for f in dataclasses.fields(value)]
        if len(parts) != 3 or parts[2] not in sub:
            raise ConfigError(label, f"unknown parameter; {parts[0]}.{parts[1]} has "
                              f"{', '.join(sub)}")
        return getattr(value, parts[2])
    if len(parts) != 2:
        raise ConfigError(label, "unknown parameter; only body.<connection> has sub-fields")
    return value


def nest(flat: Mapping[str, Any]) -> dict:
    """{"physics.hip_scale": 1} -> {"physics": {"hip_scale": 1}}."""
    out: dict = {}
    for name, value in flat.items():
        node = out
        *head, last = name.split(".")
        for h in head:
            node = node.setdefault(h, {})
        node[last] = list(value) if isinstance(value, tuple) else value
    return out


def flatten(nested: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Inverse of :func:`nest`; dotted keys pass through."""
    out = {}
    for k, v in nested.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping) and not (name.count(".") == 1 and name.startswith("body.")
                                            and name.split(".")[1] not in CONNECTIONS):
            out.update(flatten(v, name + "."))
        else:
            out[name] = v
    return out


def _check_values(flat: Mapping[str, Any], where: str) -> None:
    """Every dotted name known and the values valid (validated by RunConfig itself)."""
    for name in flat:
        field_default(name, where)
    try:
        from_dict(nest(flat))
    except ConfigError as exc:
        raise ConfigError(f"{where}{exc.field}", str(exc).split(": ", 1)[1]) from None


# --- parsing --------------------------------------------------------------------------

def _num(where: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(where, f"must be a finite number, got {v!r}")
    return float(v)


def _param(name: str, spec: Any, where: str) -> Param:
    label = f"{where}parameters.{name}"
    if not isinstance(spec, Mapping):
        raise ConfigError(label, "must be a table like { low = 0.1, high = 1 } or "
                          "{ choices = [...] }")
    check_keys(f"{label}.", spec, PARAM_KEYS)
    default = field_default(name, f"{where}parameters.")
    for flag in ("log", "int"):
        if flag in spec and not isinstance(spec[flag], bool):
            raise ConfigError(f"{label}.{flag}", f"must be true or false, got {spec[flag]!r}")
    if "choices" in spec:
        if set(spec) - {"choices"}:
            raise ConfigError(label, "choices cannot be combined with low/high/log/int")
        ch = spec["choices"]
        if not isinstance(ch, list) or not ch or len(set(map(repr, ch))) != len(ch) or \
                any(isinstance(c, (list, dict)) for c in ch):
            raise ConfigError(f"{label}.choices", f"must be a non-empty list of distinct "
                              f"numbers, strings or booleans, got {ch!r}")
        for c in ch:
            _check_values({name: c}, f"{label}.choices: ")
        return Param(name, choices=tuple(ch))
    if "low" not in spec or "high" not in spec:
        raise ConfigError(label, "needs low and high (or choices)")
    if isinstance(default, bool) or not isinstance(default, (int, float)):
        raise ConfigError(label, f"is not numeric (default {default!r}); use choices = [...]")
    lo, hi = _num(f"{label}.low", spec["low"]), _num(f"{label}.high", spec["high"])
    integer = bool(spec.get("int", False))
    log = bool(spec.get("log", False))
    if integer and not (lo.is_integer() and hi.is_integer()):
        raise ConfigError(label, f"int = true needs whole low and high, got {lo:g}, {hi:g}")
    if not lo < hi:
        raise ConfigError(label, f"needs low < high, got low {lo:g}, high {hi:g}")
    if log and lo <= 0:
        raise ConfigError(f"{label}.low", f"log = true needs low > 0, got {lo:g}")
    for end, v in (("low", lo), ("high", hi)):
        _check_values({name: int(v) if integer else v}, f"{label}.{end}: ")
    return Param(name, low=lo, high=hi, log=log, integer=integer)


def parse_space(data: Mapping[str, Any], *, path: str = "") -> Space:
    """A :class:`Space` from a TOML mapping; ``path`` names the file in errors."""
    where = f"{path}: " if path else ""
    check_keys(where, data, SPACE_KEYS)
    params_in = data.get("parameters")
    if not isinstance(params_in, Mapping) or not params_in:
        raise ConfigError(f"{where}parameters", "needs at least one parameter "
                          "([parameters] \"physics.hip_scale\" = { low = ..., high = ... })")
    params = tuple(_param(n, s, where) for n, s in params_in.items())
    fixed_in = data.get("fixed", {})
    if not isinstance(fixed_in, Mapping):
        raise ConfigError(f"{where}fixed", f"must be a table, got {fixed_in!r}")
    fixed = flatten(fixed_in)
    _check_values(fixed, f"{where}fixed.")
    both = sorted(set(fixed) & {p.name for p in params})
    if both:
        raise ConfigError(f"{where}fixed.{both[0]}", "is also a searched parameter")
    enqueue = []
    ed = data.get("enqueue_defaults", False)
    if not isinstance(ed, bool):
        raise ConfigError(f"{where}enqueue_defaults", f"must be true or false, got {ed!r}")
    under = nest(fixed)                      # defaults depend on the fixed body model
    if ed:
        enqueue.append({p.name: field_default(p.name, base=under) for p in params})
    extra = data.get("enqueue", [])
    if not isinstance(extra, list) or not all(isinstance(e, Mapping) for e in extra):
        raise ConfigError(f"{where}enqueue", "must be an array of tables ([[enqueue]])")
    for i, e in enumerate(extra):
        e = flatten(e)
        bad = sorted(set(e) - {p.name for p in params})
        if bad:
            raise ConfigError(f"{where}enqueue[{i}].{bad[0]}", "is not a searched parameter")
        enqueue.append({p.name: e.get(p.name, field_default(p.name, base=under))
                        for p in params})
    for i, e in enumerate(enqueue):
        label = f"{where}enqueue_defaults" if ed and i == 0 else \
            f"{where}enqueue[{i - int(ed)}]"
        for p in params:
            v = e[p.name]
            inside = (v in p.choices) if p.choices is not None else \
                (not isinstance(v, bool) and isinstance(v, (int, float))
                 and p.low <= v <= p.high)
            if not inside:
                raise ConfigError(f"{label}.{p.name}", f"{v!r} is outside the parameter's "
                                  f"range ({p.describe()})")
        _check_values({**fixed, **e}, f"{label}: ")
    return Space(params, fixed, tuple(enqueue), path)


def read_toml(path: str | Path, flag: str) -> dict:
    """A space or targets file's tables; an unreadable file is an error of ``flag``."""
    try:
        return load_toml(path)
    except ConfigError as exc:
        raise ConfigError(flag, str(exc).split(": ", 1)[1]) from None


def load_space(path: str | Path) -> Space:
    """Read and validate a space file."""
    return parse_space(read_toml(path, "--space"), path=str(path))
