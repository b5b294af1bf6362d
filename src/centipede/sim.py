"""The simulation loop: models, controller and recorder stepped with ``mujoco.batch``.

A single run is a batch of one. All simulations of a batch share the segment count, the
scenario kind and the timing (so that their MjData layouts agree); their bodies,
environments and controller parameters may differ (each gets its own compiled model).
"""

from __future__ import annotations

import contextlib
import functools
import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import mujoco
import mujoco.batch
import numpy as np
from numba import njit

from . import classify, controller, measures, model, names
from .config import RunConfig, Sim

# mjtWarning entries that mean the state can no longer be trusted
_BAD_WARNINGS = {
    int(mujoco.mjtWarning.mjWARN_BADQPOS): "bad qpos (NaN/Inf or huge)",
    int(mujoco.mjtWarning.mjWARN_BADQVEL): "bad qvel (NaN/Inf or huge)",
    int(mujoco.mjtWarning.mjWARN_BADQACC): "bad qacc (NaN/Inf or huge)",
    int(mujoco.mjtWarning.mjWARN_CONTACTFULL): "contact buffer full",
    int(mujoco.mjtWarning.mjWARN_CNSTRFULL): "constraint buffer full",
}
CHECK_EVERY = 50          # control steps between health checks (1 s)
MAX_SPEED = 500.0         # a joint faster than this (units or rad per s) has blown up
RECORD_CHOICES = ("full", "tail")

TIMESERIES_KEYS = ("t", "phase_left", "phase_right", "segment_front", "segment_back",
                   "foot_force_left", "foot_force_right", "actuator_length_left",
                   "actuator_length_right")


@dataclass
class Result:
    """One evaluation: ``summary`` (JSON-able dict, SPEC keys) and ``timeseries``
    (arrays of TIMESERIES_KEYS, one row per recorded control step; with record="tail"
    only the last measures.SUMMARY_WINDOW steps)."""

    config: RunConfig
    summary: dict
    timeseries: dict[str, np.ndarray] = field(default_factory=dict)
    frames: dict[str, np.ndarray] | None = None
    """With ``frame_rate``: ``t`` [F], ``qpos`` [F, nq] and ``foot_force`` [F, N, 2] at
    every frame time, to render the run afterwards (see ``centipede.video``)."""
    controls: np.ndarray | None = None
    """With ``record_controls``: the ctrl vector applied at every control step, [T, nu]."""


class _Recorder:
    """Preallocated per-step buffer for all simulations at once, (T, B, N, REC_COLS)
    (columns from REC_*; the muscle lengths leave the last segment's unused); with
    record="tail" a ring of the last SUMMARY_WINDOW steps. One array, so that the
    per-step kernel takes one argument."""

    def __init__(self, steps: int, b: int, n: int, record: str):
        self.size = steps if record == "full" else min(steps, measures.SUMMARY_WINDOW)
        self.buf = np.zeros((self.size, b, n, REC_COLS))

    @classmethod
    def of(cls, buf: np.ndarray) -> "_Recorder":
        """A recorder around a filled buffer (T, B, N, REC_COLS), e.g. from the Warp
        backend's device ring."""
        rec = cls.__new__(cls)
        rec.size, rec.buf = buf.shape[0], buf
        return rec

    def timeseries(self, sim: int, last: int, control_dt: float) -> dict[str, np.ndarray]:
        """Steps [0, last) of simulation ``sim`` that were kept, as SPEC arrays."""
        start = max(0, last - self.size)
        rows = slice(0, last) if last <= self.size else np.arange(start, last) % self.size
        return self.arrays(self.buf[rows, sim], np.arange(start, last) * control_dt)

    @staticmethod
    def arrays(r: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
        """Recorder rows (T, N, REC_COLS) at times t (T,) as SPEC arrays."""
        front, back = _segment_points(r[..., REC_FRONT:REC_FRONT + 3],
                                      r[..., REC_BACK:REC_BACK + 3])
        return {
            "t": t,
            "phase_left": r[..., REC_THETA],
            "phase_right": r[..., REC_THETA + 1],
            "segment_front": front,
            "segment_back": back,
            "foot_force_left": r[..., REC_FORCE],
            "foot_force_right": r[..., REC_FORCE + 1],
            "actuator_length_left": r[:, :-1, REC_LENGTH],
            "actuator_length_right": r[:, :-1, REC_LENGTH + 1],
        }


def _segment_points(front_site: np.ndarray, back_site: np.ndarray):
    """Segment front/back points (T, N, 3) from the point sites: the point of each
    inter-segment connection is the midpoint of its two facing sites, so that the axial
    slide (contraction) shows in the segment lengths."""
    front, back = front_site.copy(), back_site.copy()
    mid = 0.5 * (front_site[:, :-1] + back_site[:, 1:])
    front[:, :-1] = mid
    back[:, 1:] = mid
    return front, back


# per-segment columns of the packed index array (see pack_indices) ...
IX_FOOT, IX_LEN, IX_FRONT, IX_BACK = 0, 6, 8, 11      # foot force: side * 3 + axis
IX_SLIDE, IX_YAW, IX_SIGN, IX_HIP, IX_KNEE, IX_COLS = 14, 15, 16, 17, 19, 21
# columns of geo (see geometry): segment pitch, trunk width, the two drives' mix
GEO_PITCH, GEO_WIDTH, GEO_MIX, GEO_COLS = 0, 1, 2, 10
# ... and first columns of the recorder's (theta and force: side; points: axis)
REC_THETA, REC_FRONT, REC_BACK, REC_FORCE, REC_LENGTH, REC_COLS = 0, 2, 5, 8, 10, 12


def pack_indices(lay: model.Layout) -> np.ndarray:
    """The layout's index arrays as one (N, IX_COLS) int array, row i = segment i (the
    connection columns of the last row are unused), so that the kernel takes one
    argument instead of nine: numba unboxes each array argument on every call."""
    n = lay.segments
    ix = np.zeros((n, IX_COLS), dtype=np.int64)
    ix[:, IX_FOOT:IX_FOOT + 6] = lay.foot_force.reshape(n, 6)
    ix[:, IX_FRONT:IX_FRONT + 3] = lay.front
    ix[:, IX_BACK:IX_BACK + 3] = lay.back
    ix[:, IX_HIP:IX_HIP + 2] = lay.hip_ctrl
    ix[:, IX_KNEE:IX_KNEE + 2] = lay.knee_ctrl
    ix[:-1, IX_LEN:IX_LEN + 2] = lay.muscle_length
    ix[:-1, IX_SLIDE] = lay.slide_ctrl
    ix[:-1, IX_YAW] = lay.yaw_ctrl
    ix[:-1, IX_SIGN] = lay.muscle_sign.astype(np.int64)
    return ix


def geometry(cfgs, lay: model.Layout) -> np.ndarray:
    """(B, GEO_COLS) per simulation: segment pitch, trunk width and the layout's
    drive_mix (2 x 4), what :func:`actuate` reads besides the indices."""
    mix = np.asarray(lay.drive_mix, dtype=float).ravel()
    return np.array([[c.body.pitch, c.body.width, *mix] for c in cfgs])


@njit(cache=True)
def norm3(fx, fy, fz):
    """|f| of a contact force, as the controller reads it (the one formula for it)."""
    return math.sqrt(fx * fx + fy * fy + fz * fz)


@njit(cache=True)
def sensed(sd, b, j):
    """sensordata[b, j], 0 where j < 0 (a foot pressure sensor's missing components)."""
    return sd[b, j] if j >= 0 else 0.0


@njit(cache=True)
def _sense(sd, ix, force, length):
    """Foot-force magnitudes (B, N, 2) and muscle lengths (B, N-1, 2) from sensordata,
    written into ``force`` and ``length``: what the controller reads."""
    for b in range(sd.shape[0]):
        for i in range(force.shape[1]):
            for s in range(2):
                c = IX_FOOT + 3 * s
                force[b, i, s] = norm3(sensed(sd, b, ix[i, c]), sensed(sd, b, ix[i, c + 1]),
                                       sensed(sd, b, ix[i, c + 2]))
        for j in range(length.shape[1]):
            for s in range(2):
                length[b, j, s] = sd[b, ix[j, IX_LEN + s]]


@njit(cache=True)
def actuate(ctrl, muscle, hip, knee, geo, ix):
    """Write the targets into ctrl, (B, nu): muscle target lengths (B, N-1, 2) become
    each connection's two muscle drives' targets (mixed as the layout's ``drive_mix``
    says: the rigid and segments models' pair slide and yaw, the mass_points model's
    left and right links), hip and knee targets (B, N, 2, rad) the leg servos'. geo:
    (B, GEO_COLS) from :func:`geometry`. Shared by the runner, the Gymnasium environment
    and the viewer, so all apply the same targets identically."""
    n = hip.shape[1]
    for b in range(ctrl.shape[0]):
        pitch, width = geo[b, 0], geo[b, 1]
        for j in range(n - 1):
            ml, mr = muscle[b, j, 0], muscle[b, j, 1]
            sign = ix[j, IX_SIGN]
            for d in range(2):
                c = GEO_MIX + 4 * d
                v = sign * (geo[b, c] * ml + geo[b, c + 1] * mr + geo[b, c + 2] * pitch)
                if geo[b, c + 3] != 0.0:
                    v = v / width
                ctrl[b, ix[j, IX_SLIDE + d]] = v
        for i in range(n):
            for s in range(2):
                ctrl[b, ix[i, IX_HIP + s]] = hip[b, i, s]
                ctrl[b, ix[i, IX_KNEE + s]] = knee[b, i, s]


@njit(cache=True)
def record(row, sd, theta, force, length, ix, rec):
    """Recorder row ``row`` of every simulation (rows: sim, per-sim arrays)."""
    for b in range(sd.shape[0]):
        r = row[b]
        for i in range(theta.shape[1]):
            for s in range(2):
                rec[r, b, i, REC_THETA + s] = theta[b, i, s]
                rec[r, b, i, REC_FORCE + s] = force[b, i, s]
            for d in range(3):
                rec[r, b, i, REC_FRONT + d] = sd[b, ix[i, IX_FRONT + d]]
                rec[r, b, i, REC_BACK + d] = sd[b, ix[i, IX_BACK + d]]
        for j in range(length.shape[1]):
            for s in range(2):
                rec[r, b, j, REC_LENGTH + s] = length[b, j, s]


@njit(cache=True)
def _tick(k, row, sd, ctrl, theta, history, total, held, p, geo, ix, rec):
    """Sensors -> controller -> actuators for every simulation, and the recorder row
    (skipped when row < 0). geo: (B, GEO_COLS), see geometry; ix: the packed
    indices (pack_indices); rec: the recorder's buffer."""
    nb, n = theta.shape[0], theta.shape[1]
    force = np.empty((nb, n, 2))
    length = np.empty((nb, n - 1, 2))
    _sense(sd, ix, force, length)
    new, muscle, hip, knee = controller.step(theta, history, total, held, k, force, length,
                                             p)
    actuate(ctrl, muscle, hip, knee, geo, ix)
    if row >= 0:
        record(np.full(nb, row), sd, theta, force, length, ix, rec)
    theta[:] = new


def _check_batchable(cfgs: Sequence[RunConfig]) -> None:
    ref = cfgs[0]

    def shape(c):
        return (c.body.segments, c.body.model, c.scenario.name, c.physics.timestep,
                c.sim.control_dt, c.sim.steps, c.controller.window, c.physics.trunk_joints)

    for c in cfgs[1:]:
        if shape(c) != shape(ref):
            raise ValueError("simulations of one batch must share segments, body model, "
                             "scenario, timestep, control_dt, duration, window and "
                             "trunk_joints")


@functools.lru_cache(maxsize=64)
def _compiled(body, scenario, physics, duration, control_dt) -> tuple[mujoco.MjModel,
                                                                      model.Layout]:
    """The compiled model of a body in an environment. Models are only read while
    stepping (the batch copies what it changes), so one serves every run that shares
    the model-relevant config (body, scenario, physics and the duration, which sizes the
    pole): trials, betas, variants, repeated evaluations."""
    return model.build(RunConfig(body=body, scenario=scenario, physics=physics,
                                 sim=Sim(duration=duration, control_dt=control_dt)))


def _models(cfgs: Sequence[RunConfig]):
    return [_compiled(c.body, c.scenario, c.physics, c.sim.duration, c.sim.control_dt)
            for c in cfgs]


@contextlib.contextmanager
def _quiet_mujoco():
    """MuJoCo's default log handler prints warnings to stdout (breaking --json) and appends
    them to MUJOCO_LOG.TXT; the runner reads the warning counters itself, so silence it
    while it runs and restore the caller's settings afterwards."""
    saved = mujoco.MjLogConfig.get()
    quiet = mujoco.MjLogConfig.get()
    quiet.logto_console = False
    quiet.logto_file = False
    mujoco.MjLogConfig.set(quiet)
    try:
        yield
    finally:
        mujoco.MjLogConfig.set(saved)


def run(cfg: RunConfig, *, record: str = "full", frame_rate: float | None = None) -> Result:
    """Simulate one evaluation; returns its summary and time series."""
    return run_batch([cfg], record=record, frame_rate=frame_rate)[0]


def run_batch(cfgs: Sequence[RunConfig], *, nthread: int = 1, record: str = "full",
              frame_rate: float | None = None, record_controls: bool = False,
              backend: str = "cpu", device: str = "cuda:0",
              worlds: int | None = None) -> list[Result]:
    """Simulate many evaluations together on ``nthread`` native threads.

    backend "warp": on MuJoCo Warp ``device`` instead (cuda, cuda:N or cpu; at most
    ``worlds`` worlds per batch), see ``centipede.warp_backend.run_batch``; it takes
    neither frame_rate nor record_controls, and nthread has no meaning there.

    record: "full" keeps every control step, "tail" only the last 200 (enough for the
    summary). frame_rate: if given, also keep the state at that many frames per
    simulated second (Result.frames), for videos. record_controls: keep the applied
    ctrl of every step (Result.controls), to replay a run open-loop (``bench``).
    Each simulation stops early when it goes unstable (status "unstable" with a reason)
    or, climbing, when it falls off the pole (status "fell" with the time); the others
    run on. On the CPU engine a simulation's result does not depend on its batch or the
    thread count (on warp it does at float32 rounding: docs/gpu.md).
    """
    if record not in RECORD_CHOICES:
        raise ValueError(f"record must be one of {RECORD_CHOICES}")
    if backend == "warp":
        if frame_rate or record_controls:
            raise ValueError("the warp backend keeps neither frames nor controls")
        from . import warp_backend
        return warp_backend.run_batch(cfgs, device=device, record=record, worlds=worlds)
    if backend != "cpu":
        raise ValueError(f"backend must be cpu or warp, got {backend!r}")
    with _quiet_mujoco():
        return _run_batch(list(cfgs), nthread, record, frame_rate, record_controls)


def open_batch(cfgs: Sequence[RunConfig], nthread: int = 1):
    """(batch, models, layout): a ``mujoco.batch.Batch`` of the runs' compiled models,
    not yet reset (bind its outputs first, so that the reset's forward pass fills
    them). Shared by the runner and the Gymnasium environment."""
    _check_batchable(cfgs)
    built = _models(cfgs)
    models = [m for m, _ in built]
    batch = mujoco.batch.Batch(models[0], nsim=len(cfgs), nthread=nthread)
    if any(m is not models[0] for m in models):
        batch.set_models(models)
    return batch, models, built[0][1]


def physics_step(batch, ids, nsub: int) -> list[tuple[int, str]]:
    """Advance simulations ``ids`` (None: all) by one control step of ``nsub`` physics
    steps; the (simulation, reason) of those MuJoCo raised an error in."""
    try:
        batch.step(ids=ids, nstep=nsub)
    except mujoco.batch.SimulationError as exc:
        return [(int(i), f"MuJoCo error: {batch.error(int(i))}") for i in exc.ids]
    return []


def health(batch, i: int, sd: np.ndarray, qvel: np.ndarray, lay: model.Layout,
           pole: "_Pole | None", t: float) -> tuple[str, str] | None:
    """(status, reason) if simulation ``i`` must stop at time t: "unstable" (see
    _unhealthy) or, climbing, "fell"; None while it may run on."""
    why = _unhealthy(batch.warning[i], sd, qvel, lay)
    if why:
        return "unstable", why
    if pole is not None and pole.fallen(sd, lay):
        return "fell", f"lost the pole at t={t:.2f} s"
    return None


def _run_batch(cfgs, nthread, record, frame_rate, record_controls) -> list[Result]:
    wall0 = time.perf_counter()
    batch, models, lay = open_batch(cfgs, nthread)
    ref = cfgs[0]
    b, n, steps, nsub = len(cfgs), ref.body.segments, ref.sim.steps, ref.substeps

    # outputs bound before the reset, so that its forward pass fills them
    sensordata = batch.bind("sensordata")
    qvel = batch.bind("qvel")
    ctrl = batch.bind("ctrl")
    qpos = batch.bind("qpos")
    batch.reset()

    p = controller.params(cfgs)
    geo = geometry(cfgs, lay)
    state = controller.initial_state([c.sim.seed for c in cfgs], n, ref.controller.window)
    rec = _Recorder(steps, b, n, record)
    status = ["ok"] * b
    reason: list[str | None] = [None] * b
    stop = np.full(b, steps)
    head = lay.front[n - 1]
    head0 = sensordata[:, head].copy()
    head1 = head0.copy()
    poles = [_Pole(c, m) if c.scenario.climbing else None for c, m in zip(cfgs, models)]
    ix = pack_indices(lay)
    ids = None
    live = list(range(b))

    frame_steps = _frame_steps(steps, ref.sim.control_dt, frame_rate)
    controls = np.zeros((steps, b, models[0].nu)) if record_controls else None
    frames = {"k": [], "qpos": [], "foot_force": []}

    stopped = []                      # simulations halted since the last update of ids

    def halt(i, k, what, why):
        status[i], reason[i], stop[i] = what, why, k
        head1[i] = sensordata[i, head]
        stopped.append(i)

    extras = frame_steps is not None or controls is not None
    for k in range(steps):
        if extras:
            if frame_steps is not None and frame_steps.get(k):
                frames["k"].append(k)
                frames["qpos"].append(qpos.copy())
                frames["foot_force"].append(
                    np.linalg.norm(lay.foot_forces(sensordata), axis=-1))
        row = k % rec.size               # a ring: the last rows before any stop are kept
        _tick(k, row, sensordata, ctrl, state.theta, state.history, state.total, state.held,
              p, geo, ix, rec.buf)
        if extras and controls is not None:
            controls[k] = ctrl
        for i, why in physics_step(batch, ids, nsub):
            halt(i, k + 1, "unstable", why)
        if (k + 1) % CHECK_EVERY == 0 or k + 1 == steps:
            for i in live:
                if status[i] != "ok":
                    continue
                bad = health(batch, i, sensordata[i], qvel[i], lay, poles[i],
                             (k + 1) * ref.sim.control_dt)
                if bad:
                    halt(i, k + 1, *bad)
        if stopped:
            stopped.clear()
            live = [i for i in live if status[i] == "ok"]
            if not live:
                break
            ids = np.array(live)
    for i in live:
        head1[i] = sensordata[i, head]

    wall = (time.perf_counter() - wall0) / b
    out = []
    for i, cfg in enumerate(cfgs):
        ts = rec.timeseries(i, int(stop[i]), ref.sim.control_dt)
        res = Result(config=cfg, summary=_summary(cfg, ts, head0[i], head1[i], status[i],
                                                  reason[i], int(stop[i]), wall),
                     timeseries=ts)
        if controls is not None:
            res.controls = controls[:stop[i], i].copy()
        if frame_steps is not None:
            keep = [j for j, k in enumerate(frames["k"]) if k < stop[i]]
            res.frames = {
                "t": np.array([frames["k"][j] for j in keep]) * ref.sim.control_dt,
                "qpos": np.array([frames["qpos"][j][i] for j in keep]),
                "foot_force": np.array([frames["foot_force"][j][i] for j in keep]),
            }
        out.append(res)
    return out


def _frame_steps(steps: int, control_dt: float, rate: float | None) -> dict[int, bool] | None:
    """Control steps nearest to each frame time j / rate (the state before that step)."""
    if not rate:
        return None
    n = int(steps * control_dt * rate + 1e-9)
    return {min(steps - 1, int(round(j / rate / control_dt))): True for j in range(n)}


class _Pole:
    """Fell off: the trunk's centre is farther from the pole axis than any grip allows,
    or beyond either end of the pole."""

    def __init__(self, cfg: RunConfig, m: mujoco.MjModel):
        self.axis = measures.up_slope(cfg.scenario.incline)
        self.origin = m.geom(names.POLE).pos.copy()
        self.half = float(m.geom(names.POLE).size[0])
        self.limit = (cfg.scenario.pole_width / 2 * math.sqrt(2) + cfg.body.height
                      + max(cfg.body.leg_lengths) + 2 * cfg.body.point_radius)

    def fallen(self, sd: np.ndarray, lay: model.Layout) -> bool:
        rel = sd[lay.front].mean(axis=0) - self.origin
        along = float(np.dot(rel, self.axis))
        off = rel - along * self.axis
        return float(np.linalg.norm(off)) > self.limit or abs(along) > self.half


def _unhealthy(warn: np.ndarray, sd: np.ndarray, qvel: np.ndarray,
               lay: model.Layout) -> str | None:
    for w, why in _BAD_WARNINGS.items():
        if warn[w, 0] > 0:
            return why
    if not (np.all(np.isfinite(sd)) and np.all(np.isfinite(qvel))):
        return "NaN/Inf in the state"
    if float(np.max(np.abs(qvel))) > MAX_SPEED:
        return f"a joint moved faster than {MAX_SPEED:g} per second"
    length = sd[lay.muscle_length]
    if float(length.min()) < 0.05 or float(length.max()) > 5.0:
        return "trunk flew apart (a muscle length left [0.05, 5])"
    return None


def _summary(cfg, ts, head0, head1, status, reason, stop, wall) -> dict:
    ok = status == "ok"
    stable = status != "unstable"
    distance, height = measures.displacement(head0, head1, climbing=cfg.scenario.climbing,
                                             incline_deg=cfg.scenario.incline)
    m = measures.summarize(ts) if ok else {}
    out = {"status": status}
    if reason:
        out["reason"] = reason
    out.update({
        "pattern": classify.classify(m) if ok else None,
        "distance": distance if stable else None,
        "height_gain": height if stable else None,
        "speed": distance / cfg.sim.duration if ok else None,
    })
    for key in ("ipd_mean", "ipd_std", "cpd_mean", "cpd_std", "undulation_mean",
                "segment_length_std", "ipd_circ_mean", "ipd_circ_r", "cpd_circ_mean",
                "cpd_circ_r", "feet_in_contact"):
        out[key] = m.get(key)
    out.update({"simulated": stop * cfg.sim.control_dt, "seed": cfg.sim.seed,
                "duration": cfg.sim.duration, "physics_dt": cfg.physics.timestep,
                "wall_s": wall, "config": cfg.to_dict()})
    return out
