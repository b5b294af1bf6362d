"""The sweep engine: runs a grid's missing runs in chunks on worker processes or on a
``dask.distributed`` cluster, and commits each finished chunk to the store.

A chunk is up to ``chunk`` runs that can share one ``mujoco.batch`` (same segments,
scenario, timing); a worker runs it with one thread, so parallelism comes from processes.
Resuming is the normal path: ``run()`` only ever computes what the store lacks. A chunk
whose worker dies (or raises) records a failed attempt of each of its runs, and each is
retried once on its own, so one bad run cannot take its chunk-mates down; the sweep goes on.

Test hook (honoured only when set): ``CENTIPEDE_TEST_CRASH_KEYS`` = comma-separated run
keys; a worker handed a chunk holding one of them kills itself with SIGKILL. With
``CENTIPEDE_TEST_CRASH_ONCE`` = a file path, only the first such chunk dies (the file is
created then), so the retry succeeds.
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
import multiprocessing.connection
import os
import signal
import sys
import threading
import time
import uuid
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

from . import experiments
from .store import MAX_ATTEMPTS, Store

MAX_CHUNK = 16
CRASH_KEYS = "CENTIPEDE_TEST_CRASH_KEYS"
CRASH_ONCE = "CENTIPEDE_TEST_CRASH_ONCE"
HALF_SERIES = ("ipd_mean", "ipd_std", "cpd_mean", "cpd_std")


# --- the worker side ------------------------------------------------------------------

def run_chunk(tasks: Sequence[Mapping[str, Any]], *,
              warp: Mapping[str, Any] | None = None) -> list[dict]:
    """Run tasks ({key, config, record, halves}) in one batch; returns one
    {key, summary, series} per task (summary without its config; series: npz bytes of
    the halves' per-step IPD/CPD for tasks with halves, else None). warp: run them on
    the MuJoCo Warp backend instead, with these ``warp_backend.run_batch`` keywords
    (device, worlds)."""
    _crash_hook([t["key"] for t in tasks])
    from ..config import from_dict
    from ..sim import run_batch
    from .store import pack_arrays

    cfgs = [from_dict(t["config"]) for t in tasks]
    for cfg, t in zip(cfgs, tasks):
        if cfg.key() != t["key"]:
            raise RuntimeError(f"run {t['key']}: its stored config resolves to another key "
                               f"({cfg.key()}); was the store written by another version?")
    record = "full" if any(t.get("record") == "full" for t in tasks) else "tail"
    if warp is None:
        results = run_batch(cfgs, nthread=1, record=record)
    else:
        from .. import warp_backend
        results = warp_backend.run_batch(cfgs, record=record, **warp)
    out = []
    for t, res in zip(tasks, results):
        summary = {k: v for k, v in res.summary.items() if k != "config"}
        series = None
        if t.get("halves") and summary["status"] == "ok":
            arrays, summary["halves"] = halves(res.timeseries, t["halves"])
            series = pack_arrays(arrays)
        out.append({"key": t["key"], "summary": summary, "series": series})
    return out


def halves(ts: Mapping, parts: Mapping[str, Sequence[int]]):
    """Per-step IPD/CPD mean and std of each part (segments [a, b)), and each part's
    200-step summary and pattern, as if it were a body of its own."""
    from .. import classify, measures
    arrays = {"t": ts["t"]}
    summaries = {}
    for name, (a, b) in parts.items():
        part = {k: ts[k][:, a:b] for k in ("phase_left", "phase_right", "segment_front",
                                           "segment_back")}
        steps = measures.per_step(part)
        for q in HALF_SERIES:
            arrays[f"{name}_{q}"] = steps[q]
        m = measures.summarize(part)
        summaries[name] = {**m, "pattern": classify.classify(m)}
    return arrays, summaries


def _crash_hook(keys: Sequence[str]) -> None:
    crash = os.environ.get(CRASH_KEYS)
    if not crash or not set(crash.split(",")) & set(keys):
        return
    once = os.environ.get(CRASH_ONCE)
    if once:
        try:
            os.close(os.open(once, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:
            return
    os.kill(os.getpid(), signal.SIGKILL)


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(1.0)
        if os.getppid() != parent:
            os._exit(0)


def _worker_main(conn, parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # the driver decides when to stop
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        cid, tasks = msg
        try:
            out = ("ok", run_chunk(tasks))
        except Exception as exc:  # noqa: BLE001 - reported to the driver as a failure
            out = ("error", f"{type(exc).__name__}: {exc}")
        try:
            conn.send((cid, out))
        except (BrokenPipeError, OSError):
            return


class _Child:
    """A persistent child process that runs chunks for a dask worker thread, so that a
    run which crashes kills only the child, never the dask worker (and with it the other
    tasks the worker holds). JSON lines over a private pipe pair; no pickle."""

    def __init__(self):
        import subprocess
        to_r, self._to_w = os.pipe()
        self._from_r, from_w = os.pipe()
        code = "from centipede.sweep.engine import _child_main; _child_main()"
        self.proc = subprocess.Popen([sys.executable, "-c", code, str(to_r), str(from_w)],
                                     pass_fds=(to_r, from_w), stdin=subprocess.DEVNULL)
        os.close(to_r)
        os.close(from_w)
        self.send = os.fdopen(self._to_w, "wb")
        self.recv = os.fdopen(self._from_r, "rb")

    def run(self, tasks) -> dict:
        try:
            self.send.write(json.dumps(tasks).encode() + b"\n")
            self.send.flush()
            line = self.recv.readline()
        except (BrokenPipeError, OSError):
            line = b""
        if not line:
            self.proc.wait(timeout=30)
            code = self.proc.returncode
            how = (f"killed by {signal.Signals(-code).name}" if code is not None and code < 0
                   else f"exit status {code}")
            self.close()
            return {"ok": False, "died": True, "error": f"worker process died ({how})"}
        return json.loads(line)

    @property
    def alive(self) -> bool:
        return self.proc.poll() is None

    def close(self) -> None:
        for f in (self.send, self.recv):
            try:
                f.close()
            except OSError:
                pass
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(timeout=10)


def _child_main() -> None:
    import base64
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    inp = os.fdopen(int(sys.argv[1]), "rb")
    out = os.fdopen(int(sys.argv[2]), "wb")
    for line in inp:
        try:
            res = run_chunk(json.loads(line))
            for r in res:
                r["series"] = base64.b64encode(r["series"]).decode() if r["series"] else None
            msg = {"ok": True, "results": res}
        except Exception as exc:  # noqa: BLE001 - reported as a failed attempt
            msg = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
        out.write(json.dumps(msg).encode() + b"\n")
        out.flush()


_children = threading.local()


def run_chunk_isolated(tasks: Sequence[Mapping[str, Any]]) -> dict:
    """``run_chunk`` in this thread's child process (started on first use, restarted
    after a death): {"ok": True, "results": [...]} or {"ok": False, "error": ...}."""
    import base64
    child = getattr(_children, "child", None)
    if child is None or not child.alive:
        child = _children.child = _Child()
    msg = child.run(list(tasks))
    if msg.get("ok"):
        for r in msg["results"]:
            r["series"] = base64.b64decode(r["series"]) if r["series"] else None
    return msg


# --- backends -------------------------------------------------------------------------

@dataclass
class Outcome:
    ok: bool
    results: list | None = None
    error: str | None = None


class LocalPool:
    """``workers`` spawned processes, one chunk each at a time; a dead worker is replaced
    and only its own chunk is affected."""

    name = "local"

    def __init__(self, workers: int):
        self.ctx = mp.get_context("spawn")
        self.workers = max(1, int(workers))
        self.slots = [self._start() for _ in range(self.workers)]

    def _start(self) -> list:
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=_worker_main, args=(child, os.getpid()), daemon=True,
                                name="centipede-sweep-worker")
        proc.start()
        child.close()
        return [proc, parent, None]           # process, connection, chunk id in hand

    def capacity(self) -> int:
        return self.workers

    def submit(self, cid: int, tasks: list) -> None:
        slot = next(s for s in self.slots if s[2] is None)
        slot[2] = cid
        try:
            slot[1].send((cid, tasks))
        except (BrokenPipeError, OSError):
            pass                              # its death shows up in wait()

    def wait(self, timeout: float) -> list[tuple[int, Outcome]]:
        busy = [s for s in self.slots if s[2] is not None]
        if not busy:
            return []
        waitables = {}
        for s in busy:
            waitables[s[1]] = s
            waitables[s[0].sentinel] = s
        ready = mp.connection.wait(list(waitables), timeout)
        done = []
        for s in {id(waitables[r]): waitables[r] for r in ready}.values():
            proc, conn, cid = s
            outcome = None
            if conn.poll():
                try:
                    got, (kind, payload) = conn.recv()
                    outcome = Outcome(True, results=payload) if kind == "ok" else \
                        Outcome(False, error=payload)
                except (EOFError, OSError):
                    outcome = None
            if outcome is None:
                proc.join(timeout=5)
                outcome = Outcome(False, error=f"worker process died ({_exit_text(proc)})")
            if not proc.is_alive():
                conn.close()
                s[:] = self._start()
            s[2] = None
            done.append((cid, outcome))
        return done

    def close(self) -> None:
        for proc, conn, _ in self.slots:
            try:
                conn.send(None)
            except (BrokenPipeError, OSError):
                pass
        deadline = time.time() + 5
        for proc, conn, _ in self.slots:
            proc.join(timeout=max(0.1, deadline - time.time()))
            if proc.is_alive():
                proc.terminate()
                proc.join(timeout=2)
            conn.close()


def _exit_text(proc) -> str:
    code = proc.exitcode
    if code is None:
        return "no exit status"
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit status {code}"


class DaskPool:
    """Chunks as tasks on a dask.distributed cluster. ``address``: a scheduler address
    (tcp://host:8786), a scheduler file (*.json), a ``Client`` or a ``Cluster`` (e.g.
    dask-jobqueue's SLURMCluster). Workers must have ``centipede`` installed. Each task
    runs its chunk in a child process of the dask worker (``run_chunk_isolated``), so a
    crashing run is reported like on the local backend and never takes the dask worker,
    or the other tasks it holds, down with it."""

    name = "dask"

    def __init__(self, address: Any):
        from distributed import Client
        self._own = True
        if isinstance(address, Client):
            self.client, self._own = address, False
        elif hasattr(address, "scheduler_address"):
            self.client = Client(address)
        elif str(address).endswith(".json"):
            self.client = Client(scheduler_file=str(address), timeout="20s")
        else:
            self.client = Client(str(address), timeout="20s")
        self.futures: dict = {}
        self._cap, self._cap_at = 2, 0.0

    @property
    def workers(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def capacity(self) -> int:
        # two chunks per worker thread so that none idles; rechecked as clusters scale
        if time.time() - self._cap_at > 5:
            self._cap, self._cap_at = 2 * self.workers, time.time()
        return self._cap

    def submit(self, cid: int, tasks: list) -> None:
        fut = self.client.submit(run_chunk_isolated, tasks, pure=False,
                                 key=f"centipede-chunk-{uuid.uuid4().hex}")
        self.futures[fut] = cid

    def wait(self, timeout: float) -> list[tuple[int, Outcome]]:
        from distributed import wait as dask_wait
        from distributed.scheduler import KilledWorker
        if not self.futures:
            return []
        try:
            res = dask_wait(list(self.futures), timeout=timeout, return_when="FIRST_COMPLETED")
        except TimeoutError:
            return []
        done = []
        for fut in res.done:
            cid = self.futures.pop(fut)
            if fut.status == "finished":
                msg = fut.result()
                done.append((cid, Outcome(True, results=msg["results"]) if msg["ok"]
                             else Outcome(False, error=msg["error"])))
            elif fut.status == "error":
                exc = fut.exception()
                what = (f"worker process died ({exc})" if isinstance(exc, KilledWorker)
                        else f"{type(exc).__name__}: {exc}")
                done.append((cid, Outcome(False, error=what)))
            else:       # cancelled or lost: the cluster went away, not the run's fault
                raise RuntimeError(f"dask task {fut.key} was {fut.status}; is the cluster up?")
            fut.release()
        return done

    def close(self) -> None:
        for fut in self.futures:
            fut.cancel()
        self.futures.clear()
        if self._own:
            self.client.close()


class WarpPool:
    """Chunks stepped one at a time in this process on a MuJoCo Warp device (see
    ``centipede.warp_backend``): each chunk is one batch of up to ``worlds`` worlds that
    share one device model (``chunks`` packs them so), so a GPU steps thousands of runs
    together. A chunk that raises is reported like a dead worker's (its runs are retried
    alone); one world going unstable never fails its chunk."""

    name = "warp"
    DEFAULT_WORLDS = {"cuda": 8192, "cpu": 32}

    def __init__(self, device: str = "cuda:0", worlds: int | None = None):
        from .. import warp_backend
        self.device = warp_backend.check_device(device)
        self.worlds = worlds or self.DEFAULT_WORLDS["cpu" if self.device == "cpu" else "cuda"]
        self.workers = 1
        self._queue: deque = deque()

    def capacity(self) -> int:
        return 1

    def chunks(self, tasks: list[dict]) -> list[list[dict]]:
        """Tasks packed into batches of one device model and one record mode, each of at
        most ``worlds`` runs."""
        from .. import warp_backend
        from ..config import from_dict
        by_record: dict[str, list[dict]] = {}
        for t in tasks:
            by_record.setdefault(t["record"], []).append(t)
        out = []
        for group in by_record.values():
            cfgs = [from_dict(t["config"]) for t in group]
            for idx in warp_backend.groups(cfgs, device=self.device):
                out += [[group[i] for i in idx[j:j + self.worlds]]
                        for j in range(0, len(idx), self.worlds)]
        return out

    def submit(self, cid: int, tasks: list) -> None:
        self._queue.append((cid, tasks))

    def wait(self, timeout: float) -> list[tuple[int, Outcome]]:
        if not self._queue:
            return []
        cid, tasks = self._queue.popleft()
        try:
            res = run_chunk(tasks, warp={"device": self.device, "worlds": self.worlds})
        except Exception as exc:  # noqa: BLE001 - reported as a failed attempt
            return [(cid, Outcome(False, error=f"{type(exc).__name__}: {exc}"))]
        return [(cid, Outcome(True, results=res))]

    def close(self) -> None:
        self._queue.clear()


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def open_pool(*, workers: int | None = None, dask: Any = None, backend: str = "cpu",
              device: str | None = None, worlds: int | None = None):
    """A backend for ``run(pool=...)``: with backend "warp" the MuJoCo Warp backend on
    ``device`` (default cuda:0) with up to ``worlds`` worlds per batch; else dask when
    ``dask`` is given, else local processes."""
    if backend == "warp":
        return WarpPool(device or "cuda:0", worlds)
    if backend != "cpu":
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    return DaskPool(dask) if dask is not None else LocalPool(workers or default_workers())


BACKENDS = ("cpu", "warp")


class SharedPool:
    """A backend opened on first use and shared by several ``run(pool=...)`` calls."""

    def __init__(self, *, workers: int | None = None, dask: Any = None, backend: str = "cpu",
                 device: str | None = None, worlds: int | None = None):
        self.kw = {"workers": workers, "dask": dask, "backend": backend, "device": device,
                   "worlds": worlds}
        self.pool = None

    def get(self):
        if self.pool is None:
            self.pool = open_pool(**self.kw)
        return self.pool

    def close(self) -> None:
        if self.pool is not None:
            self.pool.close()
            self.pool = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# --- the driver -----------------------------------------------------------------------

@dataclass
class SweepResult:
    """What one ``run()`` did: grid size, runs already stored when it started, runs it
    computed (finished), runs that failed for good, wall time and rate."""

    experiment: str
    grid: str
    store: Path
    total: int
    stored_before: int
    computed: int
    failed: int
    wall_s: float
    backend: str
    workers: int

    @property
    def runs_per_s(self) -> float:
        return self.computed / self.wall_s if self.wall_s > 0 else 0.0


def _batch_shape(cfg: Mapping) -> tuple:
    """What must agree across one mujoco.batch (see sim.run_batch)."""
    # configs stored before body.model existed are rigid
    return (cfg["body"]["segments"], cfg["body"].get("model", "rigid"),
            cfg["scenario"]["name"], cfg["physics"]["timestep"],
            cfg["sim"]["control_dt"], cfg["sim"]["duration"], cfg["controller"]["window"],
            tuple(cfg["physics"]["trunk_joints"]))


def _chunks(tasks: list[dict], size: int) -> list[list[dict]]:
    groups: dict[tuple, list[dict]] = {}
    for t in tasks:
        groups.setdefault(_batch_shape(t["config"]) + (t["record"],), []).append(t)
    out = []
    for group in groups.values():
        out += [group[i:i + size] for i in range(0, len(group), size)]
    return out


def run(experiment: str, *, store: str | Path, grid: str = "quick",
        variants: Sequence[str] | None = None, trials: int | None = None,
        duration: float | None = None, base: Mapping | None = None,
        workers: int | None = None, dask: Any = None, chunk: int | None = None,
        retry_failed: bool = False, progress: bool = True, command: str | None = None,
        pool=None, backend: str = "cpu", device: str | None = None,
        worlds: int | None = None) -> SweepResult:
    """Run (or resume) an experiment's grid into ``store``; returns what it did.

    grid: quick, medium or full; variants, trials, duration, base (a nested config
    mapping, e.g. physics) override the grid. workers: local processes (default: all
    cores); dask: run on that cluster instead (see DaskPool). chunk: runs per batch
    (default: up to 16, fewer so that every worker gets work). retry_failed: also rerun
    runs that already failed twice. pool: an open backend (``open_pool``) or a
    ``SharedPool`` to reuse across calls. backend "warp": step the runs on MuJoCo Warp
    ``device`` instead (default cuda:0; see WarpPool), up to ``worlds`` per batch.
    """
    exp = experiments.get(experiment)
    spec = exp.spec(grid, variants=variants, trials=trials, duration=duration, base=base)
    runs = spec.runs()
    t0 = time.perf_counter()
    with Store(store) as st:
        st.register(spec, runs)
        todo = st.todo(exp.name, retry_failed=retry_failed)
        counts = st.counts(exp.name)
        before = counts["done"] + counts["failed"] - sum(1 for _, a in todo if a)
        if not todo:
            return SweepResult(exp.name, grid, Path(store), spec.size, before, 0, 0,
                               time.perf_counter() - t0, "none", 0)
        by_key = {r.key: r for r in runs}
        tasks = {k: {"key": k, "config": by_key[k].config.to_dict(),
                     "record": by_key[k].record, "halves": by_key[k].halves}
                 for k, _ in todo}
        bar = _bar(spec.size, before, f"{spec.experiment} ({spec.grid})", progress)
        made = pool is None and backend != "cpu"
        if made:
            pool = SharedPool(backend=backend, device=device, worlds=worlds)
        try:
            computed, failed, name, used = _compute(
                st, todo, tasks, experiment=spec.experiment, grid=spec.grid, pool=pool,
                workers=workers, dask=dask, chunk=chunk, bar=bar, command=command)
        finally:
            if made:
                pool.close()
        return SweepResult(exp.name, grid, Path(store), spec.size, before, computed, failed,
                           time.perf_counter() - t0, name, used)


def run_configs(cfgs: Sequence, *, store: str | Path, workers: int | None = None,
                dask: Any = None, chunk: int | None = None, pool=None,
                progress: bool = False, desc: str = "runs", label: str = "configs",
                command: str | None = None, bar_position: int | None = None
                ) -> dict[str, dict | None]:
    """Compute the RunConfigs ``cfgs`` that ``store`` lacks, like a sweep (same workers,
    chunks, retries, store), and return {key: summary} for every one of them (None for a
    run that failed for good). The store doubles as a cache: a run stored by any sweep or
    earlier call is not recomputed. label names the session (the sessions table's
    experiment column)."""
    items = {c.key(): c for c in cfgs}
    with Store(store) as st:
        st.add_runs((k, c.to_dict()) for k, c in items.items())
        todo = st.todo_keys(list(items))
        if todo:
            tasks = {k: {"key": k, "config": items[k].to_dict(), "record": "tail",
                         "halves": None} for k, _ in todo}
            bar = _bar(len(items), len(items) - len(todo), desc, progress,
                       position=bar_position, leave=bar_position is None)
            _compute(st, todo, tasks, experiment=label, grid="-", pool=pool,
                     workers=workers, dask=dask, chunk=chunk, bar=bar, command=command)
        return st.summaries(list(items))


def _compute(st: Store, todo: list[tuple[str, int]], tasks: Mapping[str, dict], *,
             experiment: str, grid: str, pool, workers, dask, chunk, bar, command):
    """Run the tasks of ``todo`` ((key, attempts so far)) on a pool, committing each
    finished chunk to ``st``; a failed chunk records a failed attempt of each of its runs
    and retries each alone while it has attempts left. Returns (computed, failed for
    good, backend name, workers)."""
    left = {k: (MAX_ATTEMPTS - a if a < MAX_ATTEMPTS else 1) for k, a in todo}
    fresh = [tasks[k] for k, a in todo if a == 0]
    again = [[tasks[k]] for k, a in todo if a > 0]      # failed before: alone
    own = pool is None
    if isinstance(pool, SharedPool):
        pool = pool.get()
    elif own and dask is not None:
        pool = DaskPool(dask)
    want = pool.workers if pool is not None else (workers or default_workers())
    size = chunk or max(1, min(MAX_CHUNK, math.ceil(len(fresh) / (4 * want))))
    queue = deque(again + (pool.chunks(fresh) if isinstance(pool, WarpPool)
                           else _chunks(fresh, size)))
    if pool is None:
        pool = LocalPool(min(want, len(queue)))
    session = st.open_session(experiment, grid, backend=pool.name, workers=pool.workers,
                              command=command)
    inflight: dict[int, list[dict]] = {}
    computed = failed = 0
    cid = 0
    try:
        while queue or inflight:
            while queue and len(inflight) < pool.capacity():
                cid += 1
                inflight[cid] = queue.popleft()
                pool.submit(cid, inflight[cid])
            for got, outcome in pool.wait(1.0):
                chunk_tasks = inflight.pop(got)
                keys = [t["key"] for t in chunk_tasks]
                if outcome.ok:
                    st.finish(outcome.results, session=session)
                    computed += len(keys)
                    bar.update(len(keys))
                    continue
                st.fail(keys, outcome.error, session=session)
                for t in chunk_tasks:
                    left[t["key"]] -= 1
                    if left[t["key"]] > 0:
                        queue.appendleft([t])
                    else:
                        failed += 1
                        bar.update(1)
                bar.set_postfix(failed=failed, refresh=False)
    finally:
        bar.close()
        workers_used = pool.workers
        if own:
            pool.close()
        st.close_session(session, computed=computed, failed=failed)
    return computed, failed, pool.name, workers_used


def _bar(total: int, initial: int, desc: str, progress: bool, **kw):
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, unit="run", file=sys.stderr, desc=desc,
                disable=not progress, dynamic_ncols=True, smoothing=0.05, **kw)
