"""Gymnasium environments of the centipede: drive it with any controller.

    import gymnasium as gym
    import centipede.gym                        # registers the environments

    env = gym.make("centipede/Walk-v0", leg_length=6.0, duration=20.0)
    policy = centipede.gym.PaperController(env, variant="A+C", beta=2.0)
    obs, info = env.reset(seed=0)
    policy.reset(seed=0)
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            break
    info["distance"]   # == centipede.simulate(leg_length=6, duration=20).summary["distance"]

``centipede/Walk-v0`` and ``centipede/Climb-v0`` are built from the same resolved config as
``centipede run`` (a TOML path, mapping or RunConfig, plus the flat keywords of
``centipede.simulate``); the controller's settings belong to the policy. One control step
(``sim.control_dt``, 0.02 s) per ``step``. The observation, action, reward and termination
are documented in docs/gym.md and on :class:`CentipedeEnv`.

The simulation is the runner's (``centipede.sim``): the same compiled model, the same
``mujoco.batch`` stepping, the same kernel that turns targets into controls
(``sim.actuate``), the same health checks and distance measure. A single environment is a
batch of one; :class:`CentipedeVectorEnv` steps N worlds in one ``mujoco.batch`` (next-step
autoreset), ``gym.make_vec("centipede/Walk-v0", num_envs=8)``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode, VectorEnv
    from gymnasium.vector.utils import batch_space
except ImportError:
    raise ImportError("centipede.gym needs Gymnasium: pip install 'centipede[gym]'") from None

import numpy as np
from numba import njit

from . import controller, measures, model, names, sim
from .config import ConfigError, Controller, RunConfig, load_toml, resolve

ENV_IDS = {"centipede/Walk-v0": "walk", "centipede/Climb-v0": "climb"}

# Action scaling, physical target = neutral + scale * action (the env's action_scale):
#   hip    rad     leg-yaw target = hip * a (positive: towards the tail)
#   foot   rad     foot-roll target = foot * a - fold (negative: foot down)
#   muscle length  muscle target = pitch + muscle * a
# Powers of two, so that action -> target is exact in floating point and a policy that
# computes physical targets (PaperController) hands them over without a rounding. The
# muscle scale 2 keeps random actions mostly stable; the paper's controller stays inside
# it for beta <= 2, and {"muscle": 4} holds it over the paper's whole beta range
# (bench/gym_action_scale.py measures both).
ACTION_SCALE = {"hip": 1.0, "foot": 1.0, "muscle": 2.0}

REWARDS = {
    "progress": "walk: the head's displacement along its heading (the head segment's "
                "back-to-front axis, horizontal) this step; climb: up-slope displacement",
    "distance": "this step's change of SPEC's distance measure (walk: the head's "
                "Euclidean displacement from the start; climb: up-slope), so the return "
                "of an episode is its distance (to rounding)",
}
_CONTROLLER_KEYS = ("variant", "beta")          # flat keywords that belong to the policy


def _config(config, scenario: str | None, flat: Mapping[str, Any]) -> RunConfig:
    """The run's config as centipede.simulate resolves it, scenario set by the env id."""
    for key in _CONTROLLER_KEYS:
        if flat.get(key) is not None:
            raise ConfigError(key, "a controller setting belongs to the policy, not the "
                              f"environment: PaperController(env, {key}=...)")
    if scenario is not None:
        flat = dict(flat, scenario=scenario)
    if isinstance(config, RunConfig):
        return resolve(config.to_dict(), **flat)
    if isinstance(config, (str, Path)):
        return resolve(load_toml(config), **flat)
    return resolve(config, **flat)


def action_size(segments: int) -> int:
    """Length of the action vector: leg yaw and foot roll of 2N legs, 2(N-1) muscles."""
    return 4 * segments + 2 * (segments - 1)


def split_action(action: np.ndarray, segments: int) -> dict[str, np.ndarray]:
    """Views of an action (..., 6N-2) by part: "hip" and "foot" (..., N, 2) and "muscle"
    (..., N-1, 2); the last axis is the side (left, right)."""
    a = np.asarray(action)
    n, lead = segments, a.shape[:-1]
    return {"hip": a[..., :2 * n].reshape(*lead, n, 2),
            "foot": a[..., 2 * n:4 * n].reshape(*lead, n, 2),
            "muscle": a[..., 4 * n:].reshape(*lead, n - 1, 2)}


OBSERVATION = ("muscle_length", "foot_force", "leg_angle", "leg_velocity",
               "trunk_position", "trunk_orientation", "time")


@njit(cache=True)
def _observe(sd, alen, avel, xpos, xquat, length_ix, force_ix, legs, segs, t):
    """The OBSERVATION arrays of every world, gathered by the layout's indices (one
    compiled pass instead of seven numpy gathers per step)."""
    nb, n = sd.shape[0], segs.shape[0]
    ml = np.empty((nb, n - 1, 2))
    ff = np.empty((nb, n, 2, 3))
    la = np.empty((nb, n, 2, 2))
    lv = np.empty((nb, n, 2, 2))
    tp = np.empty((nb, n, 3))
    to = np.empty((nb, n, 4))
    tt = np.empty((nb, 1))
    for b in range(nb):
        for i in range(n):
            for s in range(2):
                if i < n - 1:
                    ml[b, i, s] = sd[b, length_ix[i, s]]
                for d in range(3):
                    ff[b, i, s, d] = sim.sensed(sd, b, force_ix[i, s, d])
                for j in range(2):
                    la[b, i, s, j] = alen[b, legs[i, s, j]]
                    lv[b, i, s, j] = avel[b, legs[i, s, j]]
            for d in range(3):
                tp[b, i, d] = xpos[b, segs[i], d]
            for d in range(4):
                to[b, i, d] = min(1.0, max(-1.0, xquat[b, segs[i], d]))
        tt[b, 0] = t[b]
    return ml, ff, la, lv, tp, to, tt


def observation_space(cfg: RunConfig) -> spaces.Dict:
    """One world's observation space (float64 throughout: a float32 cast would change
    what a policy reads, and the paper's controller would no longer reproduce a run)."""
    n = cfg.body.segments
    inf = np.inf

    def box(lo, hi, *shape):
        return spaces.Box(lo, hi, shape=shape, dtype=np.float64)

    return spaces.Dict({
        "muscle_length": box(0.0, inf, n - 1, 2),
        "foot_force": box(-inf, inf, n, 2, 3),
        "leg_angle": box(-inf, inf, n, 2, 2),
        "leg_velocity": box(-inf, inf, n, 2, 2),
        "trunk_position": box(-inf, inf, n, 3),
        "trunk_orientation": box(-1.0, 1.0, n, 4),
        "time": box(0.0, cfg.sim.steps * cfg.sim.control_dt, 1),
    })


def action_space(cfg: RunConfig) -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=(action_size(cfg.body.segments),), dtype=np.float64)


MEASURES = ("ipd_mean", "ipd_std", "cpd_mean", "cpd_std", "undulation_mean",
            "undulation_std", "segment_length_mean", "segment_length_std")
INFO = ("time", "distance", "height_gain") + MEASURES    # per-step info, rows of _Worlds.step


@njit(cache=True)
def _targets(a, fold, pitch, n, scale):
    """(hip, foot, muscle, phase) of actions a (B, 6N-2): the documented scaling (the
    one place it is computed), and each leg's commanded phase atan2(foot, hip) in
    [0, 2pi) before the fold (the paper's controller's own phase when its alpha_leg
    and alpha_foot are equal)."""
    nb = a.shape[0]
    hip = np.empty((nb, n, 2))
    foot = np.empty((nb, n, 2))
    phase = np.empty((nb, n, 2))
    muscle = np.empty((nb, n - 1, 2))
    for b in range(nb):
        for i in range(n):
            for s in range(2):
                h = scale[0] * a[b, 2 * i + s]
                f = scale[1] * a[b, 2 * n + 2 * i + s]
                hip[b, i, s] = h
                foot[b, i, s] = f - fold
                phase[b, i, s] = math.atan2(f, h) % controller.TWO_PI
        for j in range(n - 1):
            for s in range(2):
                muscle[b, j, s] = pitch + scale[2] * a[b, 4 * n + 2 * j + s]
    return hip, foot, muscle, phase


@njit(cache=True)
def _command(a, fold, pitch, scale, sd, ix, rows, rec, force, length, ctrl, geo):
    """One control step's command: the runner's sensing and recorder row (the state the
    command was made in), then the actions' targets into ctrl (sim.actuate)."""
    n = force.shape[1]
    hip, foot, muscle, phase = _targets(a, fold, pitch, n, scale)
    sim._sense(sd, ix, force, length)
    sim.record(rows, sd, phase, force, length, ix, rec)
    sim.actuate(ctrl, muscle, hip, foot, geo, ix)


@njit(cache=True)
def _wrap(x):
    """measures.wrap without its three trig calls: x to [-pi, pi) (atan2(sin, cos)'s
    (-pi, pi] but at pi itself; equal to rounding elsewhere)."""
    return x - controller.TWO_PI * math.floor((x + math.pi) / controller.TWO_PI)


@njit(cache=True)
def _phase_stats(d):
    """measures.phase_stats of one step's wrapped differences d (flat)."""
    mean = 0.0
    for x in d:
        mean += x
    mean /= d.size
    var = 0.0
    for x in d:
        w = _wrap(x - mean)
        var += w * w
    return mean, math.sqrt(var / d.size)


@njit(cache=True)
def _mean_std(x):
    mean = 0.0
    for v in x:
        mean += v
    mean /= x.size
    var = 0.0
    for v in x:
        var += (v - mean) * (v - mean)
    return mean, math.sqrt(var / x.size)


@njit(cache=True)
def _live_measures(rec, rows, out):
    """SPEC §5's per-step measures of world b's recorder row rows[b] into out[3:, b] (the
    MEASURES rows of INFO): measures.per_step for one step of B worlds, compiled, because the
    numpy version's ~60 small calls would cost a third of a physics step; a test checks
    that both agree (to summation order)."""
    n = rec.shape[2]
    ipd = np.empty(2 * (n - 1))
    cpd = np.empty(n)
    und = np.empty(n - 1)
    seg = np.empty(n)
    axis = np.empty((n, 3))
    for b in range(rows.shape[0]):
        r = rec[rows[b], b]
        for j in range(n - 1):
            for s in range(2):
                ipd[2 * j + s] = _wrap(r[j, sim.REC_THETA + s] - r[j + 1, sim.REC_THETA + s])
        for i in range(n):
            cpd[i] = _wrap(r[i, sim.REC_THETA] - r[i, sim.REC_THETA + 1])
            for d in range(3):   # segment points as sim._segment_points makes them
                f = r[i, sim.REC_FRONT + d]
                if i < n - 1:
                    f = 0.5 * (f + r[i + 1, sim.REC_BACK + d])
                k = r[i, sim.REC_BACK + d]
                if i > 0:
                    k = 0.5 * (r[i - 1, sim.REC_FRONT + d] + k)
                axis[i, d] = f - k
            seg[i] = math.sqrt(axis[i, 0] ** 2 + axis[i, 1] ** 2 + axis[i, 2] ** 2)
        for i in range(n - 1):
            p, q = axis[i], axis[i + 1]
            cx = p[1] * q[2] - p[2] * q[1]
            cy = p[2] * q[0] - p[0] * q[2]
            cz = p[0] * q[1] - p[1] * q[0]
            dot = p[0] * q[0] + p[1] * q[1] + p[2] * q[2]
            und[i] = math.degrees(abs(math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), dot)))
        out[3, b], out[4, b] = _phase_stats(ipd)
        out[5, b], out[6, b] = _phase_stats(cpd)
        out[7, b], out[8, b] = _mean_std(und)
        out[9, b], out[10, b] = _mean_std(seg)


@njit(cache=True)
def _advance(k, live, steps, check_every, due, truncated):
    """Count the control step of the worlds that took it (live); which are due a health
    check (every check_every steps and at the last) and which reached the duration.
    Returns how many are due."""
    n = 0
    for b in range(k.shape[0]):
        due[b] = truncated[b] = False
        if live[b]:
            k[b] += 1
            due[b] = k[b] % check_every == 0 or k[b] == steps
            truncated[b] = k[b] >= steps
            n += due[b]
    return n


@njit(cache=True)
def _after(sd, head, before, head0, up, climbing, by_distance, ctrl_cost, action, live,
           stopped, unstable, dist, rec, rows, t, reward, terminated, truncated, info):
    """After a step, for the worlds that took it (live): the distance so far (SPEC's
    measure; the runner's own formula replaces it at an episode's end), the reward
    (by_distance: the distance's change; else the step's progress: climbing, the head's
    up-slope displacement, walking, its displacement along the heading, the head
    segment's back-to-front axis at the step's start, horizontal; minus ctrl_cost
    |a|^2; 0 once unstable), terminated, and the INFO rows of every world (time,
    distance, height gain: NaN once unstable, as centipede run reports None; the
    measures). before (B, 2, 3): the head's front and back points before the step.
    Returns how many worlds ended their episode (terminated or truncated)."""
    ended = 0
    for b in range(sd.shape[0]):
        reward[b] = 0.0
        terminated[b] = live[b] and stopped[b]
        now0, now1, now2 = sd[b, head[0]], sd[b, head[1]], sd[b, head[2]]
        d0, d1, d2 = now0 - head0[b, 0], now1 - head0[b, 1], now2 - head0[b, 2]
        if live[b]:
            prev = dist[b]
            m0, m1, m2 = now0 - before[b, 0, 0], now1 - before[b, 0, 1], now2 - before[b, 0, 2]
            if climbing:
                dist[b] = d0 * up[0] + d2 * up[2]
                progress = m0 * up[0] + m1 * up[1] + m2 * up[2]
            else:
                dist[b] = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                h0, h1 = before[b, 0, 0] - before[b, 1, 0], before[b, 0, 1] - before[b, 1, 1]
                progress = (m0 * h0 + m1 * h1) / max(math.sqrt(h0 * h0 + h1 * h1), 1e-12)
            r = dist[b] - prev if by_distance else progress
            if ctrl_cost > 0.0:
                for j in range(action.shape[1]):
                    r -= ctrl_cost * action[b, j] * action[b, j]
            reward[b] = 0.0 if unstable[b] else r
        info[0, b] = t[b]
        info[1, b] = math.nan if unstable[b] else dist[b]
        info[2, b] = math.nan if unstable[b] else d2
        ended += terminated[b] or truncated[b]
    _live_measures(rec, rows, info)
    return ended


def _action_scale(given: Mapping[str, float] | None) -> dict[str, float]:
    out = dict(ACTION_SCALE)
    for key, value in (given or {}).items():
        if key not in ACTION_SCALE:
            raise ConfigError(f"action_scale.{key}", f"unknown part; allowed: "
                              f"{', '.join(ACTION_SCALE)}")
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0 \
            and math.isfinite(value) and math.frexp(value)[0] == 0.5
        if not ok or not 1 / 16 <= value <= 16:
            raise ConfigError(f"action_scale.{key}", "must be a power of two in [1/16, 16] "
                              f"(so that actions map to targets exactly), got {value!r}")
        out[key] = float(value)
    return out


class _Worlds:
    """B simulations of one config in one ``mujoco.batch``, stepped one control step at
    a time by actions: the engine under both environments (a single env is B = 1).

    Per world: its control step k, status ("ok", "fell", "unstable") and reason, the
    head's start point, and a recorder ring of the last SUMMARY_WINDOW steps (the
    runner's) from which the per-step measures and the episode summary are computed.
    """

    def __init__(self, cfg: RunConfig, b: int, *, nthread: int, reward: str,
                 ctrl_cost_weight: float, check_every: int,
                 action_scale: Mapping[str, float] | None):
        if reward not in REWARDS:
            raise ConfigError("reward", f"must be one of {', '.join(REWARDS)}; got {reward!r}")
        if isinstance(check_every, bool) or not isinstance(check_every, int) \
                or check_every < 1:
            raise ConfigError("check_every", f"must be an integer >= 1, got {check_every!r}")
        if not (isinstance(ctrl_cost_weight, (int, float)) and ctrl_cost_weight >= 0
                and math.isfinite(ctrl_cost_weight)):
            raise ConfigError("ctrl_cost_weight", f"must be a number >= 0, got "
                              f"{ctrl_cost_weight!r}")
        self.action_scale = _action_scale(action_scale)
        self.scale = np.array([self.action_scale[k] for k in ACTION_SCALE])
        self.cfg, self.b, self.n = cfg, b, cfg.body.segments
        self.reward_kind, self.ctrl_cost_weight = reward, float(ctrl_cost_weight)
        self.check_every = check_every
        self.steps, self.nsub, self.dt = cfg.sim.steps, cfg.substeps, cfg.sim.control_dt
        with sim._quiet_mujoco():
            self.batch, models, self.lay = sim.open_batch([cfg] * b, nthread)
        self.model = models[0]
        bt, lay, n = self.batch, self.lay, self.n
        # outputs bound before the first reset, so that its forward pass fills them
        self.sd = bt.bind("sensordata")
        self.qvel = bt.bind("qvel")
        self.ctrl = bt.bind("ctrl")
        self.qpos = bt.bind("qpos")
        self.xpos = bt.bind("xpos")
        self.xquat = bt.bind("xquat")
        self.alen = bt.bind("actuator_length")
        self.avel = bt.bind("actuator_velocity")
        self.ix = sim.pack_indices(lay)
        self.geo = sim.geometry([cfg] * b, lay)
        self.segs = lay.segment_body
        self.legs = np.stack([lay.hip_ctrl, lay.knee_ctrl], axis=-1)    # (N, 2, 2)
        self.head = lay.front[n - 1]
        self.head_pair = np.stack([lay.front[n - 1], lay.back[n - 1]])
        self.climbing = cfg.scenario.climbing
        self.fold = math.radians(cfg.scenario.fold) if self.climbing else 0.0
        self.up = measures.up_slope(cfg.scenario.incline)
        self.pole = sim._Pole(cfg, self.model) if self.climbing else None
        self.k = np.zeros(b, dtype=np.int64)
        self.status = ["ok"] * b
        self.reason: list[str | None] = [None] * b
        self.stopped = np.zeros(b, dtype=bool)
        self.unstable = np.zeros(b, dtype=bool)
        self.head0 = np.zeros((b, 3))
        self.dist = np.zeros(b)
        self.rec = sim._Recorder(self.steps, b, n, "tail")
        self.force = np.zeros((b, n, 2))
        self.length = np.zeros((b, n - 1, 2))
        self.all = np.arange(b)

    # ---- reset and observe --------------------------------------------------------
    def reset(self, ids: np.ndarray | None = None) -> None:
        sel = self.all if ids is None else np.asarray(ids)
        with sim._quiet_mujoco():
            self.batch.reset(ids=None if ids is None else sel)
        self.k[sel] = 0
        for i in sel:
            self.status[i], self.reason[i] = "ok", None
        self.stopped[sel] = self.unstable[sel] = False
        self.head0[sel] = self.sd[sel][:, self.head]
        self.dist[sel] = 0.0

    def observe(self) -> dict[str, np.ndarray]:
        """Every world's observation, (B, ...) arrays (fresh copies)."""
        lay = self.lay
        return dict(zip(OBSERVATION, _observe(
            self.sd, self.alen, self.avel, self.xpos, self.xquat, lay.muscle_length,
            lay.foot_force, self.legs, self.segs, self.k * self.dt)))

    def targets(self, action: np.ndarray) -> dict[str, np.ndarray]:
        """Physical targets of actions (B, 6N-2): "hip", "foot" (rad) and "muscle"
        (length), the documented scaling."""
        a = np.ascontiguousarray(action, dtype=np.float64).reshape(-1, action_size(self.n))
        hip, foot, muscle, _ = _targets(a, self.fold, self.cfg.body.pitch, self.n,
                                        self.scale)
        return {"hip": hip, "foot": foot, "muscle": muscle}

    # ---- one control step -----------------------------------------------------------
    def step(self, action: np.ndarray, ids: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                 np.ndarray, dict]:
        """Apply actions (B, 6N-2) to worlds ``ids`` (indices or a boolean mask; the others
        are left as they are) and advance them one control step. Returns (reward,
        terminated, truncated) for every world (zeros/False outside ids) and the per-step
        info, (len(INFO), B)."""
        b = self.b
        action = np.ascontiguousarray(action, dtype=np.float64).reshape(b, -1)
        if action.shape[1] != action_size(self.n):
            raise ValueError(f"action: expected {action_size(self.n)} values per world "
                             f"(leg yaw and foot roll of {2 * self.n} legs, "
                             f"{2 * (self.n - 1)} muscles), got {action.shape[1]}")
        sd, rows = self.sd, self.k % self.rec.size
        before = sd[:, self.head_pair]                   # head front and back, (B, 2, 3)
        _command(action, self.fold, self.cfg.body.pitch, self.scale, sd, self.ix, rows,
                 self.rec.buf, self.force, self.length, self.ctrl, self.geo)
        live = np.zeros(b, dtype=bool)
        live[ids] = True                      # ids: an index array or a boolean mask
        if live.any():
            with sim._quiet_mujoco():
                failed = sim.physics_step(self.batch, live, self.nsub)   # all: None
            for i, why in failed:
                self._stop(i, "unstable", why)
        due, truncated = np.empty(b, dtype=bool), np.empty(b, dtype=bool)
        if _advance(self.k, live, self.steps, self.check_every, due, truncated):
            for i in np.flatnonzero(due & ~self.stopped):
                bad = sim.health(self.batch, int(i), sd[i], self.qvel[i], self.lay,
                                 self.pole, int(self.k[i]) * self.dt)
                if bad:
                    self._stop(i, *bad)
        reward, terminated = np.empty(b), np.empty(b, dtype=bool)
        info = np.empty((len(INFO), b))
        ended = _after(sd, self.head, before, self.head0, self.up, self.climbing,
                       self.reward_kind == "distance", self.ctrl_cost_weight, action, live,
                       self.stopped, self.unstable, self.dist, self.rec.buf, rows,
                       self.k * self.dt, reward, terminated, truncated, info)
        for i in np.flatnonzero(terminated | truncated) if ended else ():
            # at an episode's end, SPEC's distance exactly as the runner computes it
            self.dist[i], _ = measures.displacement(self.head0[i], sd[i, self.head],
                                                    climbing=self.climbing,
                                                    incline_deg=self.cfg.scenario.incline)
            if not self.unstable[i]:
                info[1, i] = self.dist[i]
        return reward, terminated, truncated, info

    def _stop(self, i: int, status: str, reason: str) -> None:
        self.status[i], self.reason[i] = status, reason
        self.stopped[i] = True
        self.unstable[i] = status == "unstable"

    def summary(self, i: int) -> dict:
        """World i's episode summary, as ``centipede run`` reports it (SPEC keys; the
        leg phases are those of the commands, see docs/gym.md)."""
        k = int(self.k[i])
        ts = self.rec.timeseries(i, k, self.dt)
        s = sim._summary(self.cfg, ts, self.head0[i], self.sd[i, self.head], self.status[i],
                         self.reason[i], k, 0.0)
        for key in ("wall_s", "config"):
            s.pop(key)
        return s

    def foot_force(self, i: int) -> np.ndarray:
        return np.linalg.norm(self.lay.foot_forces(self.sd[i]), axis=-1)


def _one(arrays: Mapping[str, np.ndarray], i: int) -> dict:
    return {k: v[i].copy() for k, v in arrays.items()}


class CentipedeEnv(gymnasium.Env):
    """One centipede in its world, stepped one control step (0.02 s) per ``step``.

    config: a RunConfig, a mapping in the TOML layout or a TOML path; flat: the flat
    keywords of ``centipede.simulate`` except the controller's (variant, beta: they go
    to the policy). The env id fixes the scenario (constructed directly, ``scenario``
    None keeps the config's). A [controller] table of the config is
    kept (``env.unwrapped.config``) as :class:`PaperController`'s defaults, never read by
    the environment.

    Observation (Dict, float64; N segments, last axis of legs (left, right)):
      muscle_length (N-1, 2) measured length of each muscle (tendon) between segments;
      foot_force (N, 2, 3) net contact force on each foot, world frame (with
      body.foot_sensor "pressure": its normal force in [..., 0], zeros after it);
      leg_angle, leg_velocity (N, 2, 2) leg-yaw and foot-roll joint angle (rad) and
      velocity (rad/s), [..., 0] yaw, [..., 1] roll; trunk_position (N, 3) and
      trunk_orientation (N, 4, unit quaternion w x y z) of each segment body;
      time (1,) simulated seconds at this control step.
      Everything is read from MuJoCo's sensor/forward stage of the last physics step,
      which is what the built-in controller reads.
    Action (Box [-1, 1], 6N-2; see split_action): leg-yaw targets hip * a (2N, rad),
      foot-roll targets foot * a - fold (2N, rad; fold only when climbing), muscle target
      lengths pitch + muscle * a (2(N-1)), with the scales of ``action_scale`` (powers of
      two; default ACTION_SCALE: 1 rad, 1 rad, 2); actions are applied unclipped.
    Reward (``reward``, REWARDS): "progress" or "distance", minus ctrl_cost_weight * |a|^2;
      0 on the step that goes unstable.
    terminated: fell off the pole or went unstable (``info["status"]``, ``info["reason"]``),
      checked every ``check_every`` control steps (the runner's 50 by default, so that an
      episode stops where ``centipede run`` does; MuJoCo errors stop at once);
      truncated: at the configured duration. ``info``: "time", "distance", "height_gain"
      and SPEC §5's per-step measures (ipd/cpd/undulation/segment_length mean and std;
      phases from the commanded leg targets); at the episode's end "summary", the
      ``centipede run`` summary of the episode.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 50}

    def __init__(self, config: RunConfig | Mapping | str | Path | None = None, *,
                 scenario: str | None = None, render_mode: str | None = None,
                 render_size: tuple[int, int] = (640, 480), reward: str = "progress",
                 ctrl_cost_weight: float = 0.0, check_every: int = sim.CHECK_EVERY,
                 action_scale: Mapping[str, float] | None = None, **flat: Any):
        self.config = _config(config, scenario, flat)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError("render_mode", "must be one of rgb_array, human; got "
                              f"{render_mode!r}")
        self.render_mode, self.render_size = render_mode, tuple(render_size)
        self.metadata = dict(self.metadata, render_fps=1.0 / self.config.sim.control_dt)
        self._w = _Worlds(self.config, 1, nthread=1, reward=reward,
                          ctrl_cost_weight=ctrl_cost_weight, check_every=check_every,
                          action_scale=action_scale)
        self.action_scale = self._w.action_scale
        self.observation_space = observation_space(self.config)
        self.action_space = action_space(self.config)
        self._done = True
        self._renderer = self._viewer = None
        self._seeded = False

    @property
    def segments(self) -> int:
        return self.config.body.segments

    def targets(self, action: np.ndarray) -> dict[str, np.ndarray]:
        """The physical targets an action sets: hip and foot (N, 2) rad, muscle (N-1, 2)."""
        return {k: v[0] for k, v in self._w.targets(np.asarray(action)[None]).items()}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is None and not self._seeded:
            seed = self.config.sim.seed
        super().reset(seed=seed)
        self._seeded = True
        self._w.reset()
        self._done = False
        return _one(self._w.observe(), 0), self._info(None, ended=False)

    def step(self, action):
        if self._done:
            raise RuntimeError("the episode is over (terminated or truncated): call reset()")
        reward, term, trunc, m = self._w.step(np.asarray(action)[None], self._w.all)
        self._done = bool(term[0] or trunc[0])
        obs = _one(self._w.observe(), 0)
        if self.render_mode == "human":
            self.render()
        return obs, float(reward[0]), bool(term[0]), bool(trunc[0]), \
            self._info(m, ended=self._done)

    def _info(self, m: dict | None, *, ended: bool) -> dict:
        w = self._w
        if m is None:
            info = {"time": 0.0, "distance": 0.0, "height_gain": 0.0}
        else:
            info = dict(zip(INFO, m[:, 0].tolist()))
        info["status"] = w.status[0]
        if w.reason[0]:
            info["reason"] = w.reason[0]
        if ended:
            info["summary"] = w.summary(0)
        return info

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode: make the env with "
                                  "render_mode='rgb_array' or 'human'")
            return None
        w = self._w
        t = float(w.k[0] * w.dt)
        if self.render_mode == "rgb_array":
            if self._renderer is None:
                from .video import FrameRenderer
                self._renderer = FrameRenderer(self.config, self.render_size)
            return self._renderer.frame(w.qpos[0], w.foot_force(0), t)
        if self._viewer is None:
            self._viewer = _Viewer(self.config)
        self._viewer.show(w.qpos[0], w.foot_force(0))
        return None

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None


class _Viewer:
    """render_mode="human": MuJoCo's passive viewer on the dressed model, showing the
    environment's state at every step (needs a display; one-line error otherwise)."""

    def __init__(self, cfg: RunConfig):
        import mujoco

        from . import video
        why = video._display_problem()
        if why:
            raise video.VideoError(why)
        import mujoco.viewer
        self.model = video.render_model(cfg)
        self.data = mujoco.MjData(self.model)
        lay = model.Layout.of(self.model, cfg.body.segments)
        self.feet, self.base = lay.foot_geom, self.model.geom_rgba[lay.foot_geom].copy()
        self.handle = mujoco.viewer.launch_passive(self.model, self.data,
                                                   show_left_ui=False, show_right_ui=False)
        with self.handle.lock():
            self.handle.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            self.handle.cam.trackbodyid = int(lay.segment_body[cfg.body.segments // 2])
            (self.handle.cam.distance, self.handle.cam.azimuth,
             self.handle.cam.elevation) = video.camera_view(cfg, self.model.vis.global_.fovy)

    def show(self, qpos: np.ndarray, foot_force: np.ndarray) -> None:
        import mujoco

        from .video import CONTACT_RGBA
        with self.handle.lock():
            self.data.qpos[:] = qpos
            mujoco.mj_fwdPosition(self.model, self.data)
            rgba = self.base.copy()
            rgba[foot_force > 0] = CONTACT_RGBA
            self.model.geom_rgba[self.feet] = rgba
        self.handle.sync()

    def close(self) -> None:
        self.handle.close()


class CentipedeVectorEnv(VectorEnv):
    """``num_envs`` copies of one environment stepped together in one ``mujoco.batch``
    on ``nthread`` native threads; the Gymnasium VectorEnv API with next-step autoreset
    (the step after a world's episode ends resets it and ignores its action). Same
    arguments, observation, action, reward and info as :class:`CentipedeEnv` (infos as
    (num_envs,) arrays with "_key" masks; "reason" and "summary" where an episode ended).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"],
                "render_fps": 50}

    def __init__(self, num_envs: int, config: RunConfig | Mapping | str | Path | None = None,
                 *, scenario: str | None = None, nthread: int = 1,
                 render_mode: str | None = None, render_size: tuple[int, int] = (640, 480),
                 reward: str = "progress", ctrl_cost_weight: float = 0.0,
                 check_every: int = sim.CHECK_EVERY,
                 action_scale: Mapping[str, float] | None = None, **flat: Any):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ConfigError("num_envs", f"must be an integer >= 1, got {num_envs!r}")
        if render_mode not in (None, "rgb_array"):
            raise ConfigError("render_mode", f"must be rgb_array or None; got {render_mode!r}")
        self.config = _config(config, scenario, flat)
        self.num_envs = num_envs
        self.render_mode, self.render_size = render_mode, tuple(render_size)
        self.metadata = dict(self.metadata, render_fps=1.0 / self.config.sim.control_dt)
        self._w = _Worlds(self.config, num_envs, nthread=nthread, reward=reward,
                          ctrl_cost_weight=ctrl_cost_weight, check_every=check_every,
                          action_scale=action_scale)
        self.action_scale = self._w.action_scale
        self.single_observation_space = observation_space(self.config)
        self.single_action_space = action_space(self.config)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._done = np.zeros(num_envs, dtype=bool)
        self._any_done = False
        self._renderers: dict[int, Any] = {}
        self._seeded = False

    @property
    def segments(self) -> int:
        return self.config.body.segments

    def reset(self, *, seed: int | Sequence[int] | None = None, options: dict | None = None):
        if seed is None and not self._seeded:
            seed = self.config.sim.seed
        first = seed[0] if isinstance(seed, (list, tuple)) else seed
        super().reset(seed=first)
        self._seeded = True
        self._w.reset()
        self._done[:] = False
        self._any_done = False
        b = self.num_envs
        infos = {"time": np.zeros(b), "distance": np.zeros(b), "height_gain": np.zeros(b),
                 "status": np.array(self._w.status, dtype=object)}
        return self._w.observe(), _masked(infos, b)

    def step(self, actions):
        w, b = self._w, self.num_envs
        again = np.flatnonzero(self._done) if self._any_done else ()
        reward, term, trunc, m = w.step(actions, ~self._done)
        if len(again):
            w.reset(again)
            m[:, again] = np.nan
            m[:3, again] = 0.0                          # a fresh episode's time 0
        infos = dict(zip(INFO, m))
        infos["status"] = np.array(w.status, dtype=object)
        infos = _masked(infos, b)
        ended = term | trunc
        self._done = ended
        self._any_done = bool(ended.any())
        if self._any_done:
            reason = np.full(b, None, dtype=object)
            summ = np.full(b, None, dtype=object)
            for i in np.flatnonzero(ended):
                reason[i] = w.reason[i]
                summ[i] = w.summary(int(i))
            infos["reason"], infos["_reason"] = reason, ended & (reason != None)  # noqa: E711
            infos["summary"], infos["_summary"] = summ, ended.copy()
        return w.observe(), reward, term, trunc, infos

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .video import FrameRenderer
        w, frames = self._w, []
        for i in range(self.num_envs):
            if i not in self._renderers:
                self._renderers[i] = FrameRenderer(self.config, self.render_size)
            frames.append(self._renderers[i].frame(w.qpos[i], w.foot_force(i),
                                                   float(w.k[i] * w.dt)))
        return tuple(frames)

    def close_extras(self, **kwargs):
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()


def _masked(infos: dict, b: int) -> dict:
    """Gymnasium's vector info layout: every key with its "_key" mask (all worlds)."""
    masks = np.ones((len(infos), b), dtype=bool)
    out = dict(infos)
    out.update(zip(["_" + k for k in infos], masks))
    return out


@njit(cache=True)
def _paper(theta, history, total, held, k, foot_force, length, p, pitch, exact, scale):
    """One step of the paper's controller (controller.step) from observations, its
    targets as actions (B, 6N-2). foot_force (B, N, 2, 3): the magnitudes are the
    runner's (sim.norm3); exact: rest_length == pitch, so that the muscle actions hand
    the controller's targets over without a rounding (pitch + R * (-(q / R)) is
    pitch - q, the controller's rest - q)."""
    nb, n = foot_force.shape[0], foot_force.shape[1]
    force = np.empty((nb, n, 2))
    for b in range(nb):
        for i in range(n):
            for s in range(2):
                force[b, i, s] = sim.norm3(foot_force[b, i, s, 0], foot_force[b, i, s, 1],
                                           foot_force[b, i, s, 2])
    new, muscle, hip, knee = controller.step(theta, history, total, held, k, force, length,
                                             p)
    theta[:] = new
    window = history.shape[0]
    action = np.empty((nb, 4 * n + 2 * (n - 1)))
    for b in range(nb):
        for i in range(n):
            for s in range(2):
                action[b, 2 * i + s] = hip[b, i, s] / scale[0]
                action[b, 2 * n + 2 * i + s] = knee[b, i, s] / scale[1]
        for j in range(n - 1):
            for s in range(2):
                if exact:
                    action[b, 4 * n + 2 * j + s] = -(total[b, j, s] / window) / scale[2]
                else:
                    action[b, 4 * n + 2 * j + s] = (muscle[b, j, s] - pitch) / scale[2]
    return action


class PaperController:
    """SPEC §4's decentralised controller as a policy: ``action = policy(observation)``.

    env: a CentipedeEnv or CentipedeVectorEnv (wrapped or not); settings: fields of
    :class:`centipede.Controller` (variant, beta, gamma, rest_length, window, omega,
    sigma_a, sigma_t, c, alpha_leg, alpha_foot) overriding the env config's [controller]
    table. It reads only muscle lengths and foot forces, runs the runner's compiled
    controller (``controller.step``) and returns its targets as actions. After
    ``env.reset(seed=s)`` and ``policy.reset(seed=s)``, stepping ``env.step(policy(obs))``
    reproduces ``centipede run`` with the same config and seed to the bit (exactly
    while rest_length equals the body's pitch, as by default; otherwise to rounding).
    Its actions stay in [-1, 1] for alpha_leg, alpha_foot up to the env's hip and foot
    scales (57.3 degrees by default; larger is an error) and beta up to the muscle scale
    (2 by default: its contraction, a moving average of beta * tanh(gamma * N), stays
    below beta); beyond, they may leave it (to 1.55 at beta 3.1 with long legs), are
    applied as given and the run is still reproduced; action_scale={"muscle": 4} holds
    the paper's whole beta range.

    Each world's state (leg phases, the moving average) restarts by itself when its
    observation's time is 0 again (a reset or an autoreset), with new phases from that
    world's generator.
    """

    def __init__(self, env, **settings: Any):
        u = env.unwrapped
        if not isinstance(u, (CentipedeEnv, CentipedeVectorEnv)):
            raise TypeError("PaperController needs a centipede environment "
                            "(gym.make('centipede/Walk-v0') or make_vec)")
        base = dataclasses.asdict(u.config.controller)
        unknown = sorted(set(settings) - set(base))
        if unknown:
            raise ConfigError(f"controller.{unknown[0]}", f"unknown setting; allowed: "
                              f"{', '.join(base)}")
        ctl = Controller(**{**base, **settings})
        self._scale = u._w.scale
        for name, part in (("alpha_leg", "hip"), ("alpha_foot", "foot")):
            limit = math.degrees(u.action_scale[part])
            if getattr(ctl, name) > limit:
                raise ConfigError(f"controller.{name}", f"must be in [0, {limit:.4g}] "
                                  "degrees for its targets to fit the action space")
        self.config = u.config.replace(controller=dataclasses.asdict(ctl))
        self.vector = isinstance(u, CentipedeVectorEnv)
        self.b = u.num_envs if self.vector else 1
        self.n = u.config.body.segments
        p = controller.params([self.config] * self.b)
        p[:, controller.P_FOLD] = 0.0        # the environment adds the fold
        self._p = p
        self._window = ctl.window
        self._pitch = u.config.body.pitch
        self._exact = ctl.rest_length == self._pitch
        self._rngs: list[np.random.Generator] | None = None

    @property
    def phases(self) -> np.ndarray:
        """Leg phases in [0, 2pi), (B, N, 2) (B = 1 for a single environment)."""
        return self._state.theta

    def reset(self, seed: int | Sequence[int] | None = None) -> None:
        """New phases for every world: world i from ``numpy.random.default_rng(seed + i)``
        (or seed[i]), as ``centipede run --seed``; None: the config's seed the first
        time, later the next phases of each world's generator."""
        if seed is None and self._rngs is None:
            seed = self.config.sim.seed
        if seed is not None:
            seeds = list(seed) if isinstance(seed, (list, tuple, np.ndarray)) else \
                [int(seed) + i for i in range(self.b)]
            if len(seeds) != self.b:
                raise ValueError(f"seed: expected {self.b} seeds, got {len(seeds)}")
            self._rngs = [np.random.default_rng(s) for s in seeds]
        self._state = controller.initial_state([0] * self.b, self.n, self._window)
        for i in range(self.b):
            self._restart(i)
        self._k = 0
        self._fresh = np.ones(self.b, dtype=bool)

    def _restart(self, i: int) -> None:
        s = self._state
        s.theta[i] = self._rngs[i].uniform(0.0, controller.TWO_PI, (self.n, 2))
        s.history[:, i] = 0.0
        s.total[i] = 0.0
        s.held[i] = 0.0

    def __call__(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        if self._rngs is None:
            self.reset()
        b = self.b
        t = np.asarray(obs["time"], dtype=np.float64).reshape(b)
        for i in np.flatnonzero((t == 0.0) & ~self._fresh):
            self._restart(int(i))
        self._fresh[:] = False
        s = self._state
        force = np.asarray(obs["foot_force"], dtype=np.float64).reshape(b, self.n, 2, 3)
        length = np.asarray(obs["muscle_length"], dtype=np.float64).reshape(b, self.n - 1, 2)
        action = _paper(s.theta, s.history, s.total, s.held, self._k, force, length,
                        self._p, self._pitch, self._exact, self._scale)
        self._k += 1
        return action if self.vector else action[0]


def _by_id(scenario: str, make, kwargs: dict):
    given = kwargs.pop("scenario", None)
    if given not in (None, scenario):
        raise ConfigError("scenario", f"is fixed to {scenario!r} by this environment id "
                          f"(centipede/{'Walk' if scenario == 'walk' else 'Climb'}-v0)")
    kwargs.pop("max_episode_steps", None)        # the config's duration truncates
    return make(scenario=scenario, **kwargs)


# entry points of the registered ids (gym.make and gym.make_vec)
def _walk(**kwargs) -> CentipedeEnv:
    return _by_id("walk", CentipedeEnv, kwargs)


def _climb(**kwargs) -> CentipedeEnv:
    return _by_id("climb", CentipedeEnv, kwargs)


def _walk_vec(num_envs: int = 1, **kwargs) -> CentipedeVectorEnv:
    return _by_id("walk", lambda **kw: CentipedeVectorEnv(num_envs, **kw), kwargs)


def _climb_vec(num_envs: int = 1, **kwargs) -> CentipedeVectorEnv:
    return _by_id("climb", lambda **kw: CentipedeVectorEnv(num_envs, **kw), kwargs)


def register() -> None:
    """Register centipede/Walk-v0 and centipede/Climb-v0 (done on import)."""
    makers = {"walk": (_walk, _walk_vec), "climb": (_climb, _climb_vec)}
    for env_id, scenario in ENV_IDS.items():
        single, vector = makers[scenario]
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=single, vector_entry_point=vector)


register()

__all__ = ["CentipedeEnv", "CentipedeVectorEnv", "PaperController", "ENV_IDS", "REWARDS",
           "ACTION_SCALE", "action_size", "split_action",
           "observation_space", "action_space", "register"]
