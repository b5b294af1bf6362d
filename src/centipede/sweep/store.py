"""The results store: one SQLite file (WAL, synchronous commits), one row per run.

Tables:
  runs     key (cfg.key(): hash of the resolved config incl. seed) -> status, pattern,
           distance, summary JSON, config JSON, series (npz bytes, Exp. 4), attempts,
           error, created / finished time, session that finished it.
  members  which runs make up each experiment's grid: (experiment, variant, beta, value,
           trial) -> key. Two experiments that share a config share its run.
  sweeps   the grid last swept for each experiment (its Spec as JSON).
  sessions one row per ``sweep`` invocation (backend, workers, wall time, runs computed).

Only the process driving a sweep writes, one transaction per finished chunk, so a sweep
killed at any moment leaves every run either finished and complete or not finished.
Nothing here executes stored code: JSON, and ``np.load(allow_pickle=False)``.
"""

from __future__ import annotations

import io
import json
import sqlite3
import time
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from .experiments import Run, Spec

SCHEMA_VERSION = 1
FINISHED = ("ok", "unstable", "fell")      # a result is stored; never recomputed
STATUSES = ("pending", "failed") + FINISHED
MAX_ATTEMPTS = 2                           # a failed run is retried once

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    status TEXT NOT NULL DEFAULT 'pending',
    pattern TEXT,
    distance REAL,
    summary TEXT,
    config TEXT NOT NULL,
    series BLOB,
    attempts INTEGER NOT NULL DEFAULT 0,
    error TEXT,
    created REAL NOT NULL,
    finished REAL,
    session INTEGER
);
CREATE TABLE IF NOT EXISTS members (
    experiment TEXT NOT NULL,
    variant TEXT NOT NULL,
    beta REAL NOT NULL,
    value NOT NULL,
    trial INTEGER NOT NULL,
    key TEXT NOT NULL REFERENCES runs(key),
    PRIMARY KEY (experiment, variant, beta, value, trial)
);
CREATE INDEX IF NOT EXISTS members_key ON members(key);
CREATE TABLE IF NOT EXISTS sweeps (
    experiment TEXT PRIMARY KEY,
    grid TEXT NOT NULL,
    spec TEXT NOT NULL,
    updated REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS sessions (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    experiment TEXT NOT NULL,
    grid TEXT NOT NULL,
    backend TEXT NOT NULL,
    workers INTEGER,
    command TEXT,
    started REAL NOT NULL,
    ended REAL,
    computed INTEGER NOT NULL DEFAULT 0,
    failed INTEGER NOT NULL DEFAULT 0
);
CREATE VIEW IF NOT EXISTS grid_runs AS
    SELECT m.experiment, m.variant, m.beta, m.value, m.trial, r.*
    FROM members m JOIN runs r ON r.key = m.key;
"""


class StoreError(Exception):
    """The store file is missing, not a store, or lacks what was asked for."""


class Store:
    """An open store. ``Store(path)`` creates it; ``Store(path, create=False)`` requires it.

    Use as a context manager, or call ``close()``."""

    def __init__(self, path: str | Path, *, create: bool = True):
        self.path = Path(path)
        if not create and not self.path.is_file():
            raise StoreError(f"no store at {self.path}")
        if create:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self.db = sqlite3.connect(self.path, timeout=60, isolation_level=None)
            self.db.execute("PRAGMA trusted_schema=OFF")
            self.db.execute("PRAGMA busy_timeout=60000")
            if create:
                self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=FULL")
            self.db.execute("PRAGMA foreign_keys=ON")
            if create:
                self.db.executescript(_SCHEMA)
                self.db.execute("INSERT OR IGNORE INTO meta VALUES ('schema', ?)",
                                (str(SCHEMA_VERSION),))
            row = self.db.execute("SELECT value FROM meta WHERE name='schema'").fetchone()
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"{self.path} is not a centipede store ({exc})") from None
        if row is None or int(row[0]) != SCHEMA_VERSION:
            raise StoreError(f"{self.path}: unsupported store schema {row and row[0]!r}")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self) -> None:
        self.db.close()

    # --- transactions -----------------------------------------------------------------

    def _tx(self):
        return _Tx(self.db)

    # --- grids --------------------------------------------------------------------------

    def register(self, spec: Spec, runs: Sequence[Run]) -> None:
        """Make ``spec`` the experiment's grid: add its runs (pending unless already
        stored) and its membership, replacing the experiment's previous membership."""
        now = time.time()
        with self._tx() as db:
            db.executemany(
                "INSERT OR IGNORE INTO runs (key, config, created) VALUES (?, ?, ?)",
                ((r.key, json.dumps(r.config.to_dict()), now) for r in runs))
            db.execute("DELETE FROM members WHERE experiment=?", (spec.experiment,))
            db.executemany(
                "INSERT INTO members VALUES (?, ?, ?, ?, ?, ?)",
                ((spec.experiment, r.variant, r.beta, r.value, r.trial, r.key) for r in runs))
            db.execute("INSERT OR REPLACE INTO sweeps VALUES (?, ?, ?, ?)",
                       (spec.experiment, spec.grid, json.dumps(spec.to_dict()), now))

    def add_runs(self, items: Iterable[tuple[str, Mapping]]) -> None:
        """Add runs ((key, config dict)) that belong to no grid, pending unless stored."""
        now = time.time()
        with self._tx() as db:
            db.executemany(
                "INSERT OR IGNORE INTO runs (key, config, created) VALUES (?, ?, ?)",
                ((k, json.dumps(c), now) for k, c in items))

    def todo_keys(self, keys: Sequence[str], *, retry_failed: bool = False
                  ) -> list[tuple[str, int]]:
        """(key, attempts) of those runs still to compute (as ``todo``, for any keys)."""
        out = []
        states = self._states(keys)
        for k in dict.fromkeys(keys):
            if k not in states:
                continue
            status, attempts = states[k]
            if status == "pending" or (status == "failed" and
                                       (attempts < MAX_ATTEMPTS or retry_failed)):
                out.append((k, attempts))
        return out

    def summaries(self, keys: Sequence[str]) -> dict[str, dict | None]:
        """key -> the run's summary (status included) if finished, else None."""
        out: dict[str, dict | None] = {k: None for k in keys}
        for part in _parts(list(keys)):
            q = ",".join("?" * len(part))
            for k, status, summary in self.db.execute(
                    f"SELECT key, status, summary FROM runs WHERE key IN ({q})", part):
                if status in FINISHED and summary:
                    out[k] = json.loads(summary)
        return out

    def _states(self, keys: Sequence[str]) -> dict[str, tuple[str, int]]:
        out = {}
        for part in _parts(list(keys)):
            q = ",".join("?" * len(part))
            for k, status, attempts in self.db.execute(
                    f"SELECT key, status, attempts FROM runs WHERE key IN ({q})", part):
                out[k] = (status, attempts)
        return out

    def experiments(self) -> list[str]:
        return [r[0] for r in self.db.execute("SELECT experiment FROM sweeps ORDER BY rowid")]

    def spec(self, experiment: str) -> Spec:
        row = self.db.execute("SELECT spec FROM sweeps WHERE experiment=?",
                              (experiment,)).fetchone()
        if row is None:
            held = ", ".join(self.experiments()) or "none"
            raise StoreError(f"{self.path} holds no {experiment} sweep (it holds: {held})")
        return Spec.from_dict(json.loads(row[0]))

    def todo(self, experiment: str, *, retry_failed: bool = False) -> list[tuple[str, int]]:
        """(key, attempts) of the grid's runs still to compute: pending ones, and failed
        ones with an attempt left (all failed ones with ``retry_failed``)."""
        rows = self.db.execute(
            "SELECT r.key, r.status, r.attempts FROM members m JOIN runs r "
            "ON r.key = m.key WHERE m.experiment=? AND r.status IN ('pending', 'failed') "
            "ORDER BY m.trial, m.rowid", (experiment,)).fetchall()
        seen: dict[str, int] = {}
        for k, s, a in rows:
            if s == "pending" or a < MAX_ATTEMPTS or retry_failed:
                seen.setdefault(k, a)
        return list(seen.items())

    def counts(self, experiment: str | None = None) -> dict[str, int]:
        """{"total", "done", "failed", "unstable", "fell", "pending"} over the grid(s);
        done counts every finished run (ok, unstable, fell)."""
        where, args = ("WHERE m.experiment=?", (experiment,)) if experiment else ("", ())
        rows = self.db.execute(
            f"SELECT r.status, COUNT(*) FROM members m JOIN runs r ON r.key = m.key "
            f"{where} GROUP BY r.status", args).fetchall()
        by = dict(rows)
        return {"total": sum(by.values()),
                "done": sum(by.get(s, 0) for s in FINISHED),
                "failed": by.get("failed", 0), "unstable": by.get("unstable", 0),
                "fell": by.get("fell", 0), "pending": by.get("pending", 0)}

    # --- results ------------------------------------------------------------------------

    def finish(self, results: Iterable[Mapping], *, session: int | None) -> int:
        """Store finished runs ({key, summary, series}) in one transaction; a run already
        finished is left as it was. Returns how many rows were written."""
        now = time.time()
        n = 0
        with self._tx() as db:
            for r in results:
                s = r["summary"]
                series = r.get("series")
                cur = db.execute(
                    "UPDATE runs SET status=?, pattern=?, distance=?, summary=?, series=?, "
                    "attempts=attempts+1, finished=?, session=? "
                    "WHERE key=? AND status NOT IN ('ok', 'unstable', 'fell')",
                    (s["status"], s.get("pattern"), s.get("distance"), json.dumps(s),
                     series, now, session, r["key"]))
                n += cur.rowcount
        return n

    def fail(self, keys: Iterable[str], error: str, *, session: int | None) -> dict[str, int]:
        """Record a failed attempt of each run; returns key -> attempts so far."""
        keys = list(keys)
        now = time.time()
        with self._tx() as db:
            db.executemany(
                "UPDATE runs SET status='failed', attempts=attempts+1, error=?, finished=?, "
                "session=? WHERE key=? AND status NOT IN ('ok', 'unstable', 'fell')",
                ((error, now, session, k) for k in keys))
            q = ",".join("?" * len(keys))
            rows = db.execute(f"SELECT key, attempts FROM runs WHERE key IN ({q})",
                              keys).fetchall()
        return dict(rows)

    def configs(self, keys: Sequence[str]) -> dict[str, dict]:
        out = {}
        for i in range(0, len(keys), 500):
            part = list(keys[i:i + 500])
            q = ",".join("?" * len(part))
            for k, c in self.db.execute(f"SELECT key, config FROM runs WHERE key IN ({q})",
                                        part):
                out[k] = json.loads(c)
        return out

    def stale(self, experiment: str) -> int:
        """How many of the grid's runs were computed by other code: their stored key is
        not the key their stored config has now (a body model's physics version changed,
        or the config no longer loads)."""
        from ..config import ConfigError, from_stored
        n = 0
        for key, blob in self.db.execute(
                "SELECT r.key, r.config FROM members m JOIN runs r ON r.key = m.key "
                "WHERE m.experiment=?", (experiment,)):
            try:
                n += from_stored(json.loads(blob)).key() != key
            except (ConfigError, TypeError, ValueError):
                n += 1
        return n

    def rows(self, experiment: str | None = None) -> list[dict]:
        """Every member run of the grid(s) as a dict (summary parsed, series left out)."""
        where, args = ("WHERE m.experiment=?", (experiment,)) if experiment else ("", ())
        cur = self.db.execute(
            "SELECT m.experiment, m.variant, m.beta, m.value, m.trial, r.key, r.status, "
            "r.pattern, r.distance, r.summary, r.attempts, r.error, r.finished, r.session "
            f"FROM members m JOIN runs r ON r.key = m.key {where} ORDER BY m.rowid", args)
        names = [d[0] for d in cur.description]
        out = []
        for row in cur:
            d = dict(zip(names, row))
            d["summary"] = json.loads(d["summary"]) if d["summary"] else None
            out.append(d)
        return out

    def series(self, experiment: str) -> list[tuple[dict, dict[str, np.ndarray]]]:
        """(member row, arrays) of every run of the grid that kept time series."""
        cur = self.db.execute(
            "SELECT m.variant, m.beta, m.value, m.trial, r.key, r.series FROM members m "
            "JOIN runs r ON r.key = m.key WHERE m.experiment=? AND r.series IS NOT NULL "
            "ORDER BY m.rowid", (experiment,))
        out = []
        for variant, beta, value, trial, key, blob in cur:
            out.append(({"variant": variant, "beta": beta, "value": value, "trial": trial,
                         "key": key}, unpack_arrays(blob)))
        return out

    # --- sessions -----------------------------------------------------------------------

    def open_session(self, experiment: str, grid: str, *, backend: str,
                     workers: int | None, command: str | None) -> int:
        with self._tx() as db:
            cur = db.execute(
                "INSERT INTO sessions (experiment, grid, backend, workers, command, started) "
                "VALUES (?, ?, ?, ?, ?, ?)",
                (experiment, grid, backend, workers, command, time.time()))
            return int(cur.lastrowid)

    def close_session(self, session: int, *, computed: int, failed: int) -> None:
        with self._tx() as db:
            db.execute("UPDATE sessions SET ended=?, computed=?, failed=? WHERE id=?",
                       (time.time(), computed, failed, session))

    def sessions(self, experiment: str | None = None) -> list[dict]:
        where, args = ("WHERE experiment=?", (experiment,)) if experiment else ("", ())
        cur = self.db.execute(f"SELECT * FROM sessions {where} ORDER BY id", args)
        names = [d[0] for d in cur.description]
        return [dict(zip(names, r)) for r in cur]


def _parts(keys: list, size: int = 500):
    return (keys[i:i + size] for i in range(0, len(keys), size))


class _Tx:
    """BEGIN IMMEDIATE ... COMMIT (ROLLBACK on error) on an autocommit connection."""

    def __init__(self, db: sqlite3.Connection):
        self.db = db

    def __enter__(self) -> sqlite3.Connection:
        self.db.execute("BEGIN IMMEDIATE")
        return self.db

    def __exit__(self, kind, exc, tb):
        self.db.execute("COMMIT" if kind is None else "ROLLBACK")
        return False


def pack_arrays(arrays: Mapping[str, np.ndarray]) -> bytes:
    """Arrays as npz bytes (plain numeric arrays only, so loading needs no pickle)."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: np.ascontiguousarray(v) for k, v in arrays.items()})
    return buf.getvalue()


def unpack_arrays(blob: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(blob), allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}
