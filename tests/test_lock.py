"""requirements.lock: one exact version per package, covering every declared dependency."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _name(req: str) -> str:
    return re.split(r"[\[<>=!~; ]", req, maxsplit=1)[0].lower().replace("_", "-")


def _lock() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "requirements.lock").read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        assert re.fullmatch(r"[A-Za-z0-9_.\-]+==[A-Za-z0-9_.+\-]+", line), line
        name, version = line.split("==")
        assert _name(name) not in pins, f"{name} pinned twice"
        pins[_name(name)] = version
    return pins


def test_lock_pins_every_declared_dependency():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = list(project["dependencies"])
    for reqs in project["optional-dependencies"].values():
        declared += reqs
    pins = _lock()
    missing = {_name(r) for r in declared} - set(pins) - {"centipede"}
    assert not missing, f"not in requirements.lock: {sorted(missing)}"


def test_lock_keeps_the_deliberate_pins():
    pins = _lock()
    for line in (ROOT / "tools" / "lock-pins.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, version = line.split("==")
            assert pins[_name(name)] == version, (name, pins.get(_name(name)), version)
