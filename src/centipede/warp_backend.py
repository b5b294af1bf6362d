"""The MuJoCo Warp backend: thousands of worlds of one model stepped on a GPU (or on Warp's
CPU device), with the whole control step on the device.

``run_batch(cfgs, device=...)`` returns the same :class:`centipede.sim.Result` summaries as
``sim.run_batch``: the runs are packed into batches of one MuJoCo Warp model each
(:func:`groups`), and for each batch every control step is

    control kernel (foot forces -> SPEC §4 controller -> ctrl targets -> recorder row)
    -> ``mujoco_warp.step`` x substeps -> (every CHECK_EVERY steps) health kernel,

with no host round trip; on CUDA the step is captured once as a CUDA graph and replayed.
The host only uploads the initial state and parameters and reads the recorder ring and the
per-world status at the end, where ``sim._summary`` turns them into the usual summaries.

Worlds of one batch may differ in their controller (beta, variant, seed, gains) and in any
body parameter whose compiled model differs from its batch-mates' only in model fields
MuJoCo Warp batches per world (its ``Model`` fields whose shape starts with ``*``: masses,
inertias, body and geom positions, geom sizes, ...). :func:`groups` finds that out by
comparing the device models, so a new body model needs nothing here: what ``model.Layout``
names is all the kernels read. Runs whose models differ in anything else (segments, the
scenario, the pole's incline) form separate batches.

The arithmetic is MuJoCo Warp's (float32, its own solver), so results agree with the CPU
engine statistically, not bit for bit (see docs/gpu.md for the measured agreement); one
world's result does not depend on its batch-mates. The extra ``centipede[gpu]`` installs
``mujoco-warp`` and ``warp-lang``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import importlib.util
import os
import sys
import time
from typing import Sequence

import mujoco
import numpy as np

from . import controller, sim
from .config import SOLVERS, RunConfig
from .errors import ConfigError, UsageError

Result = sim.Result
INSTALL = "pip install 'centipede[gpu]'"
DEVICES_HELP = "cpu, cuda or cuda:N"
# unbatched MuJoCo Warp fields that only sleeping reads (the exported models never enable
# it), so worlds may differ in them
_SLEEP_ONLY = ("dof_length",)
# device memory for the recorder ring of one batch; record="full" batches split to fit
RECORD_BYTES = 2 << 30
# status codes of the health kernel (0: running)
_REASONS = {1: "contact or constraint buffer full (MuJoCo Warp overflow)",
            2: "NaN/Inf in the state",
            3: f"a joint moved faster than {sim.MAX_SPEED:g} per second",
            4: "trunk flew apart (a muscle length left [0.05, 5])"}
_FELL = 5


def missing() -> str | None:
    """Why the backend cannot run here (the extra is not installed), or None."""
    for mod in ("warp", "mujoco_warp"):
        if importlib.util.find_spec(mod) is None:
            return f"--backend warp needs the gpu extra (no module {mod!r}): {INSTALL}"
    return None


def require() -> None:
    """Raise UsageError (one line, naming the install) where the extra is missing."""
    why = missing()
    if why:
        raise UsageError(why)


def _init():
    """Import warp quietly (its banner and per-module load lines would break --json)."""
    require()
    import warp as wp
    if wp.config.log_level < wp.LOG_WARNING:
        wp.config.log_level = wp.LOG_WARNING
    import mujoco_warp  # noqa: F401
    from warp._src import context
    if context.runtime is None:
        with _native_stderr_muted():
            wp.init()               # its "no CUDA driver" line: check_device says so instead
    return wp


@contextlib.contextmanager
def _native_stderr_muted():
    """Silence file descriptor 2 (native libraries' prints) for the block."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


@functools.cache
def _solvers() -> tuple[str, ...]:
    """The config's solvers that MuJoCo Warp has (mujoco_warp.SolverType: no PGS)."""
    _init()
    import mujoco_warp as mjw
    have = {int(s) for s in mjw.SolverType}
    return tuple(s for s in SOLVERS
                 if int(getattr(mujoco.mjtSolver, f"mjSOL_{s.upper()}")) in have)


def check_config(cfg: RunConfig) -> None:
    """ConfigError naming the field where ``cfg`` asks for what MuJoCo Warp cannot do."""
    solvers = _solvers()
    if cfg.physics.solver not in solvers:
        raise ConfigError("physics.solver", f"must be one of {', '.join(solvers)} with the "
                          f"warp backend (MuJoCo Warp has no {cfg.physics.solver}), got "
                          f"{cfg.physics.solver!r}")


def check_device(device: str) -> str:
    """The Warp device name for ``device`` (cpu, cuda, cuda:N); UsageError naming the
    devices this machine has otherwise."""
    wp = _init()
    have = [d.alias for d in wp.get_devices()]
    name = "cuda:0" if device == "cuda" else device
    if name not in have:
        raise UsageError(f"--device: must be one of {DEVICES_HELP} present here "
                         f"({', '.join(have)}), got {device!r}")
    return name


# --- kernels (in _warp_kernels, imported on first use) ---------------------------------

def _kernels():
    from . import _warp_kernels
    return {"control": _warp_kernels.control, "health": _warp_kernels.health,
            "advance": _warp_kernels.advance}


# --- batching by model ----------------------------------------------------------------

def _model_key(cfg: RunConfig) -> tuple:
    return (cfg.body, cfg.scenario, cfg.physics, cfg.sim.duration, cfg.sim.control_dt)


def _shape(cfg: RunConfig) -> tuple:
    """What the worlds of one batch must share besides the model: the loop's timing."""
    return (cfg.sim.steps, cfg.substeps, cfg.controller.window, cfg.body.segments)


def _fields(obj, prefix=""):
    """(name, value) of every field of a MuJoCo Warp dataclass, nested ones flattened."""
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name, None)
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            yield from _fields(v, prefix + f.name + ".")
        else:
            yield prefix + f.name, v, f.type


def _batched_fields() -> frozenset:
    import mujoco_warp._src.types as mjw_types
    from mujoco_warp._src import warp_util
    return frozenset(f.name for f in dataclasses.fields(mjw_types.Model)
                     if warp_util.is_array_spec(f.type)
                     and tuple(getattr(f.type, "shape", ()))[:1] == ("*",))


def _same(x, y) -> bool:
    """Equal values: warp and numpy arrays by content, tuples elementwise; anything
    that cannot be compared counts as different (never batched together)."""
    import warp as wp
    if isinstance(x, wp.array) or isinstance(y, wp.array):
        if not (isinstance(x, wp.array) and isinstance(y, wp.array)):
            return False
        x, y = x.numpy(), y.numpy()
    if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
        return (isinstance(x, np.ndarray) and isinstance(y, np.ndarray)
                and x.shape == y.shape and np.array_equal(x, y, equal_nan=True))
    if isinstance(x, (tuple, list)) or isinstance(y, (tuple, list)):
        return (type(x) is type(y) and len(x) == len(y)
                and all(_same(a, b) for a, b in zip(x, y)))
    try:
        return bool(x == y)
    except Exception:  # noqa: BLE001 - uncomparable
        return False


def _differences(a, b) -> set[str]:
    """Names of the fields in which two MuJoCo Warp models differ."""
    return {name for (name, x, _), (_, y, _) in zip(_fields(a), _fields(b))
            if not _same(x, y)}


def _put_model(mjm, **kw):
    """mujoco_warp.put_model, without its warning about the frictionless pole and floor
    of the climbing world (condim 3 at zero friction: intended there, see SPEC)."""
    import warnings

    import mujoco_warp as mjw
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r".*friction\[0\].*MJ_MINMU")
        return mjw.put_model(mjm, **kw)


class _Group:
    """Runs that share one MuJoCo Warp model: ``cfgs``, their compiled MjModels, the device
    model of the first and the fields that vary per world."""

    def __init__(self, cfg, mjm, dev_model):
        self.cfgs, self.models, self.ref, self.varying = [cfg], [mjm], dev_model, set()
        self.shape = _shape(cfg)


def groups(cfgs: Sequence[RunConfig], *, device: str = "cpu") -> list[list[int]]:
    """Indices of ``cfgs`` packed into batches that one MuJoCo Warp model can step: runs of
    one compiled model always share a batch; runs of different models share one when
    their device models differ only in fields MuJoCo Warp batches per world (and the
    loop's timing agrees). Order within a batch follows ``cfgs``."""
    return [g for g, _ in _groups(cfgs, device)]


def _groups(cfgs, device):
    wp = _init()
    import mujoco_warp as mjw
    batched = _batched_fields()
    by_model: dict = {}
    for i, c in enumerate(cfgs):
        by_model.setdefault(_model_key(c), []).append(i)
    found: list[tuple[list[int], _Group]] = []
    with wp.ScopedDevice(device):
        for key, idx in by_model.items():
            cfg = cfgs[idx[0]]
            mjm, _ = sim._compiled(*key)
            dev = _put_model(mjm)
            placed = False
            for members, g in found:
                if g.shape != _shape(cfg):
                    continue
                diff = _differences(g.ref, dev)
                sleep = bool(mjm.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP)
                rest = {d for d in diff if d not in batched
                        and not (d in _SLEEP_ONLY and not sleep)}
                if rest:
                    continue
                members += idx
                g.varying |= {d for d in diff if d in batched}
                g.models.append(mjm)
                g.cfgs.append(cfg)
                placed = True
                break
            if not placed:
                found.append((list(idx), _Group(cfg, mjm, dev)))
    for members, _ in found:
        members.sort()
    return found


# --- the runner -----------------------------------------------------------------------

def run_batch(cfgs: Sequence[RunConfig], *, device: str = "cpu", record: str = "tail",
              worlds: int | None = None, graph: bool = True,
              timings: list | None = None) -> list[Result]:
    """Simulate ``cfgs`` on MuJoCo Warp ``device`` (cpu, cuda, cuda:N); results in the order
    of ``cfgs``, with the summaries of ``sim.run_batch`` (``wall_s``: the batch's wall time
    per run). worlds: at most this many worlds per batch (default: all of a group at
    once, fewer where record="full" would not fit RECORD_BYTES). graph: on CUDA, capture
    the control step as a CUDA graph. Each world stops on its own when it goes unstable
    or falls; the others run on. timings: if a list, one dict per batch is appended
    (worlds, steps, setup_s, step_s: the stepping loop alone, readout_s, graph)."""
    if record not in sim.RECORD_CHOICES:
        raise ValueError(f"record must be one of {sim.RECORD_CHOICES}")
    if worlds is not None and worlds < 1:
        raise ValueError("worlds must be >= 1")
    cfgs = list(cfgs)
    for c in cfgs:
        check_config(c)
    device = "cuda:0" if device == "cuda" else device
    out: list = [None] * len(cfgs)
    for members, g in _groups(cfgs, device):
        steps, n = g.shape[0], g.shape[3]
        size = steps if record == "full" else min(steps, sim.measures.SUMMARY_WINDOW)
        cap = max(1, RECORD_BYTES // (size * n * sim.REC_COLS * 4))
        cap = min(cap, worlds or len(members))
        for s in range(0, len(members), cap):
            part = members[s:s + cap]
            for i, res in zip(part, _run([cfgs[i] for i in part], g, device, record,
                                         graph, timings)):
                out[i] = res
    return out


def _initial_qpos(cfgs, g) -> np.ndarray:
    by_key = {_model_key(c): m for c, m in zip(g.cfgs, g.models)}
    return np.stack([by_key[_model_key(c)].qpos0 for c in cfgs]).astype(np.float32)


def _static_frames(cfgs, g) -> tuple[np.ndarray, np.ndarray]:
    """Each world's geom_xpos (B, ngeom, 3) and geom_xmat (B, ngeom, 3, 3) from its own
    model's kinematics. MuJoCo Warp computes the frames of the world's static geoms (the
    floor, the pole) only in make_data/put_data, from the one MjData it is given, and
    never again; worlds whose static geoms differ (the pole's incline) need their own."""
    frames = {}
    for c, m in zip(g.cfgs, g.models):
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        frames[_model_key(c)] = (d.geom_xpos.copy(), d.geom_xmat.reshape(-1, 3, 3).copy())
    keys = [_model_key(c) for c in cfgs]
    return (np.stack([frames[k][0] for k in keys]).astype(np.float32),
            np.stack([frames[k][1] for k in keys]).astype(np.float32))


def _set_initial(cfgs, g, dd) -> None:
    """Every world at its own model's initial pose (qpos0, static geom frames)."""
    dd.qpos.assign(_initial_qpos(cfgs, g))
    xpos, xmat = _static_frames(cfgs, g)
    dd.geom_xpos.assign(xpos)
    dd.geom_xmat.assign(xmat)


def _device_model(cfgs, g, device):
    """The group's device model for these worlds, its varying fields set per world."""
    import mujoco_warp as mjw
    import warp as wp
    by_key = {_model_key(c): m for c, m in zip(g.cfgs, g.models)}
    varying = sorted(g.varying)
    keys = [_model_key(c) for c in cfgs]
    if len(set(keys)) == 1:
        varying = []
    mm = _put_model(by_key[keys[0]], batch_sizes={f: len(cfgs) for f in varying})
    if varying:
        per = {k: _put_model(by_key[k]) for k in dict.fromkeys(keys)}
        for f in varying:
            vals = np.stack([getattr(per[k], f).numpy()[0] for k in keys])
            getattr(mm, f).assign(wp.array(vals, dtype=getattr(mm, f).dtype, device=device))
    mm.opt.warn_overflow = 0          # reported per world by the health kernel instead
    import mujoco_warp as mjw
    mm.opt.deterministic = int(mjw.DeterminismType.ALL)
    return mm


def _pole_params(cfgs, models) -> np.ndarray:
    out = np.zeros((len(cfgs), 9))
    for w, (c, m) in enumerate(zip(cfgs, models)):
        if c.scenario.climbing:
            pole = sim._Pole(c, m)
            out[w] = (1.0, *pole.origin, *pole.axis, pole.half, pole.limit)
    return out


def _buffers_full() -> int:
    """MuJoCo Warp's overflow bits that mean a buffer was full (contacts or constraints
    dropped: the CPU engine's CONTACTFULL/CNSTRFULL). Not the solver's ITERATIONS and
    LS_ITERATIONS bits, which it sets when a step used all its iterations: the CPU engine
    carries on there too."""
    import mujoco_warp as mjw
    return int(sum(int(b) for b in mjw.OverflowType
                   if b.name not in ("ITERATIONS", "LS_ITERATIONS")))


def _sizes(mjm: mujoco.MjModel) -> tuple[int, int]:
    """Per-world contact and constraint capacity: every collidable geom touching every
    static collidable geom at once (box/capsule contacts counted in full), each contact
    with its cone's rows, plus every limited joint and tendon and equality."""
    col = (mjm.geom_contype != 0) | (mjm.geom_conaffinity != 0)
    static = col & (mjm.body_weldid[mjm.geom_bodyid] == 0)
    per = {int(mujoco.mjtGeom.mjGEOM_SPHERE): 1, int(mujoco.mjtGeom.mjGEOM_CAPSULE): 2}
    moving = sum(per.get(int(t), 4) for t in mjm.geom_type[col & ~static])
    ncon = max(1, moving * max(1, int(static.sum())))
    cdim = int(mjm.geom_condim[col].max()) if col.any() else 3
    rows = cdim if mjm.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC else 2 * (cdim - 1)
    nefc = ncon * max(1, rows) + int(mjm.jnt_limited.sum()) + int(mjm.tendon_limited.sum()) \
        + 6 * mjm.neq + mjm.nv
    return ncon, nefc


def _run(cfgs, g, device, record, graph, timings) -> list[Result]:
    import mujoco_warp as mjw
    import warp as wp
    k = _kernels()
    wall0 = time.perf_counter()
    b = len(cfgs)
    by_key = {_model_key(c): m for c, m in zip(g.cfgs, g.models)}
    models = [by_key[_model_key(c)] for c in cfgs]
    ref = cfgs[0]
    steps, nsub, _, n = g.shape
    lay = sim._compiled(*_model_key(ref))[1]
    ncon, nefc = _sizes(models[0])
    with wp.ScopedDevice(device):
        mm = _device_model(cfgs, g, device)
        d0 = mujoco.MjData(models[0])
        dd = mjw.put_data(models[0], d0, nworld=b, nconmax=ncon, njmax=nefc)
        _set_initial(cfgs, g, dd)
        mjw.forward(mm, dd)               # sensors of the initial state, per world's model

        state = controller.initial_state([c.sim.seed for c in cfgs], n, ref.controller.window)
        size = steps if record == "full" else min(steps, sim.measures.SUMMARY_WINDOW)
        arr = {
            "theta": wp.array(state.theta, dtype=wp.float64),
            "history": wp.array(state.history, dtype=wp.float64),
            "total": wp.array(state.total, dtype=wp.float64),
            "held": wp.array(state.held, dtype=wp.float64),
            "p": wp.array(controller.params(cfgs), dtype=wp.float64),
            "geo": wp.array(sim.geometry(cfgs, lay), dtype=wp.float64),
            "ix": wp.array(sim.pack_indices(lay).astype(np.int32), dtype=wp.int32),
            "pole": wp.array(_pole_params(cfgs, models), dtype=wp.float64),
            "status": wp.zeros(b, dtype=wp.int32),
            "stop": wp.full(b, steps, dtype=wp.int32),
            "head": wp.zeros((b, 3), dtype=wp.float64),
            "reset": wp.zeros(b, dtype=wp.int32),
            "k": wp.zeros(1, dtype=wp.int32),
            "rec": wp.zeros((size, b, n, sim.REC_COLS), dtype=wp.float32),
        }
        head = lay.front[n - 1]
        head0 = dd.sensordata.numpy()[:, head].astype(np.float64)

        def step(check: bool):
            wp.launch(k["control"], dim=b, inputs=[
                arr["k"], size, dd.sensordata, dd.ctrl, arr["theta"], arr["history"],
                arr["total"], arr["held"], arr["p"], arr["geo"], arr["ix"], arr["status"],
                arr["rec"]])
            for _ in range(nsub):
                mjw.step(mm, dd)
            if check:
                wp.launch(k["health"], dim=b, inputs=[
                    arr["k"], dd.sensordata, dd.qvel, dd.overflow, _buffers_full(), arr["ix"],
                    arr["pole"],
                    float(sim.MAX_SPEED), arr["status"], arr["stop"], arr["head"],
                    arr["reset"]])
                mjw.reset_data(mm, dd, reset=arr["reset"])
            wp.launch(k["advance"], dim=1, inputs=[arr["k"]])

        def checks(i):
            return (i + 1) % sim.CHECK_EVERY == 0 or i + 1 == steps

        captured = graph and wp.get_device(device).is_cuda
        if captured:
            # CUDA only: one graph per kind of step (with and without the health check),
            # captured after an eager step has loaded every kernel; that step advanced
            # the worlds, so they start over afterwards
            step(checks(0))
            graphs = {}
            for c in (False, True):
                with wp.ScopedCapture() as cap:
                    step(c)
                graphs[c] = cap.graph
            _restart(cfgs, g, arr, dd, mm, state)
        wp.synchronize_device(device)
        t_step = time.perf_counter()
        for i in range(steps):
            if captured:
                wp.capture_launch(graphs[checks(i)])
            else:
                step(checks(i))
        wp.synchronize_device(device)
        t_read = time.perf_counter()
        out = _results(cfgs, models, arr, dd, head0, head, steps, size, wall0)
        if timings is not None:
            timings.append({"worlds": b, "steps": steps, "setup_s": t_step - wall0,
                            "step_s": t_read - t_step,
                            "readout_s": time.perf_counter() - t_read, "graph": captured})
        return out


def _restart(cfgs, g, arr, dd, mm, state):
    """Back to the initial state in place (the graphs hold these arrays' addresses)."""
    import mujoco_warp as mjw
    import warp as wp
    mjw.reset_data(mm, dd)
    _set_initial(cfgs, g, dd)
    mjw.forward(mm, dd)
    for name in ("theta", "history", "total", "held"):
        arr[name].assign(wp.array(getattr(state, name), dtype=wp.float64,
                                  device=arr[name].device))
    for name in ("status", "reset", "k", "head", "rec"):
        arr[name].zero_()
    arr["stop"].fill_(g.shape[0])


def _results(cfgs, models, arr, dd, head0, head, steps, size, wall0) -> list[Result]:
    status = arr["status"].numpy()
    stop = arr["stop"].numpy()
    head1 = arr["head"].numpy()
    final = dd.sensordata.numpy()[:, head].astype(np.float64)
    rec = sim._Recorder.of(arr["rec"].numpy().astype(np.float64))
    wall = (time.perf_counter() - wall0) / len(cfgs)
    out = []
    for w, cfg in enumerate(cfgs):
        code = int(status[w])
        if code == 0:
            what, why, end = "ok", None, final[w]
        elif code == _FELL:
            what, end = "fell", head1[w]
            why = f"lost the pole at t={int(stop[w]) * cfg.sim.control_dt:.2f} s"
        else:
            what, why, end = "unstable", _REASONS[code], head1[w]
        ts = rec.timeseries(w, int(stop[w]), cfg.sim.control_dt)
        summary = sim._summary(cfg, ts, head0[w], end, what, why, int(stop[w]), wall)
        out.append(Result(config=cfg, summary=summary, timeseries=ts))
    return out
