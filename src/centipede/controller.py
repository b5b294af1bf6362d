"""SPEC §4's decentralised controller as pure array maths, compiled with numba.

Arrays are vectorised over a batch of B simulations and N segments; the last axis of
per-leg arrays is the side, (left, right). Connection k joins segments k and k+1 (the
paper's k+1/2), so per-connection arrays have N-1 entries. The decentralisation is
visible in the loops: a leg reads only the two connections beside its segment, a muscle
only the foot of the segment in front of it.

Controller constants travel as one (B, NPARAM) array whose columns are the ``P_*``
indices, so a batch may mix betas, variants and bodies. The functions are jitted
(``numba.njit``) because the controller runs 5000 times per evaluation next to a ~70 us
physics step: in numpy its ~40 small-array calls would cost more than a quarter of the
physics; compiled they cost ~1 us. ``fn.py_func`` is the same maths uncompiled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numba import njit

from .config import RunConfig

TWO_PI = 2.0 * math.pi
LEFT, RIGHT = 0, 1

(P_BETA, P_GAMMA, P_REST, P_OMEGA, P_SIGMA_A, P_SIGMA_T, P_C, P_ALPHA_LEG, P_ALPHA_FOOT,
 P_FOLD, P_DT, P_HOLD) = range(12)
NPARAM = 12


def params(cfgs: Sequence[RunConfig]) -> np.ndarray:
    """(B, NPARAM) controller constants, rates per second, angles in radians."""
    out = np.zeros((len(cfgs), NPARAM))
    for b, cfg in enumerate(cfgs):
        ctl = cfg.controller
        sa, st = ctl.gains
        out[b] = (ctl.beta, ctl.gamma, ctl.rest_length, ctl.omega, sa, st, ctl.c,
                  math.radians(ctl.alpha_leg), math.radians(ctl.alpha_foot),
                  math.radians(cfg.scenario.fold) if cfg.scenario.climbing else 0.0,
                  cfg.sim.control_dt, 1.0 if ctl.hold_force else 0.0)
    return out


@njit(cache=True)
def detectors(length: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angle and contraction detectors of every segment, (B, N) each.

    length: (B, N-1, 2) measured muscle lengths; a missing neighbour counts as l_n.
    A_i = (l^R_{i-1/2} + l^R_{i+1/2}) - (l^L_{i-1/2} + l^L_{i+1/2});
    C_i = (l^L_{i-1/2} + l^R_{i-1/2}) - (l^L_{i+1/2} + l^R_{i+1/2})  (behind - front).
    """
    nb, nc = length.shape[0], length.shape[1]
    a = np.empty((nb, nc + 1))
    c = np.empty((nb, nc + 1))
    for b in range(nb):
        rest = p[b, P_REST]
        for i in range(nc + 1):
            bl = length[b, i - 1, LEFT] if i > 0 else rest
            br = length[b, i - 1, RIGHT] if i > 0 else rest
            fl = length[b, i, LEFT] if i < nc else rest
            fr = length[b, i, RIGHT] if i < nc else rest
            a[b, i] = (br + fr) - (bl + fl)
            c[b, i] = (bl + br) - (fl + fr)
    return a, c


@njit(cache=True)
def phase_rate(theta: np.ndarray, a: np.ndarray, c: np.ndarray,
               p: np.ndarray) -> np.ndarray:
    """d(theta)/dt of every leg, (B, N, 2):
    right: omega + sigma_a A_i cos(theta) - sigma_t C_i cos(theta + c pi);
    left:  omega - sigma_a A_i cos(theta) - sigma_t C_i cos(theta + c pi)."""
    out = np.empty_like(theta)
    for b in range(theta.shape[0]):
        w, sa, st, shift = p[b, P_OMEGA], p[b, P_SIGMA_A], p[b, P_SIGMA_T], p[b, P_C] * math.pi
        for i in range(theta.shape[1]):
            for s in range(2):
                th = theta[b, i, s]
                sign = 1.0 if s == RIGHT else -1.0
                out[b, i, s] = (w + sign * sa * a[b, i] * math.cos(th)
                                - st * c[b, i] * math.cos(th + shift))
    return out


@njit(cache=True)
def body_drive(force: np.ndarray, p: np.ndarray) -> np.ndarray:
    """beta * tanh(gamma * N) of every muscle, (B, N-1, 2), from foot-force magnitudes
    (B, N, 2): the muscle of connection k reads the foot of segment k+1, same side."""
    nb, n = force.shape[0], force.shape[1]
    out = np.empty((nb, n - 1, 2))
    for b in range(nb):
        for k in range(n - 1):
            for s in range(2):
                out[b, k, s] = p[b, P_BETA] * math.tanh(p[b, P_GAMMA] * force[b, k + 1, s])
    return out


@njit(cache=True)
def leg_targets(theta: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hip-yaw and knee-roll targets (rad), (B, N, 2) each: LEG = alpha_leg cos(theta),
    positive towards the tail; F = alpha_foot sin(theta) - fold, negative = foot down."""
    hip = np.empty_like(theta)
    knee = np.empty_like(theta)
    for b in range(theta.shape[0]):
        for i in range(theta.shape[1]):
            for s in range(2):
                hip[b, i, s] = p[b, P_ALPHA_LEG] * math.cos(theta[b, i, s])
                knee[b, i, s] = p[b, P_ALPHA_FOOT] * math.sin(theta[b, i, s]) - p[b, P_FOLD]
    return hip, knee


@njit(cache=True)
def held_force(force: np.ndarray, held: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The foot force N the controller sees, (B, N, 2): the contact force itself, or with
    hold_force (P_HOLD) the last nonzero one while the foot is off the ground. ``held``
    (B, N, 2) keeps each foot's last nonzero force and is updated in place."""
    out = force.copy()
    for b in range(force.shape[0]):
        for i in range(force.shape[1]):
            for s in range(2):
                if force[b, i, s] > 0.0:
                    held[b, i, s] = force[b, i, s]
                elif p[b, P_HOLD] > 0.0:
                    out[b, i, s] = held[b, i, s]
    return out


@njit(cache=True)
def step(theta: np.ndarray, history: np.ndarray, total: np.ndarray, held: np.ndarray,
         k: int, force: np.ndarray, length: np.ndarray, p: np.ndarray):
    """One control step k: returns (new theta, muscle target lengths (B, N-1, 2), hip and
    knee targets (B, N, 2)). ``held``: see held_force.

    history (W, B, N-1, 2) holds the last W body drives and total their sum; both are
    updated in place (the moving average of SPEC §4, zero before the first W steps).
    Commands use the current phases; the phases then take one Euler step of dt and wrap
    to [0, 2pi)."""
    drive = body_drive(held_force(force, held, p), p)
    window = history.shape[0]
    slot = k % window
    muscle = np.empty_like(drive)
    for b in range(drive.shape[0]):
        for j in range(drive.shape[1]):
            for s in range(2):
                total[b, j, s] += drive[b, j, s] - history[slot, b, j, s]
                history[slot, b, j, s] = drive[b, j, s]
                muscle[b, j, s] = p[b, P_REST] - total[b, j, s] / window
    hip, knee = leg_targets(theta, p)
    a, c = detectors(length, p)
    rate = phase_rate(theta, a, c, p)
    new = np.empty_like(theta)
    for b in range(theta.shape[0]):
        dt = p[b, P_DT]
        for i in range(theta.shape[1]):
            for s in range(2):
                new[b, i, s] = (theta[b, i, s] + dt * rate[b, i, s]) % TWO_PI
    return new, muscle, hip, knee


@dataclass
class State:
    """theta: (B, N, 2) leg phases in [0, 2pi); history: (W, B, N-1, 2) the last W body
    drives; total: (B, N-1, 2) their sum; held: (B, N, 2) each foot's last nonzero
    contact force. The step index is the caller's loop counter."""

    theta: np.ndarray
    history: np.ndarray
    total: np.ndarray
    held: np.ndarray


def initial_state(seeds: Sequence[int], segments: int, window: int) -> State:
    """Phases drawn uniformly from [0, 2pi) with ``numpy.random.default_rng(seed)``,
    one generator per simulation so a run never depends on its batch."""
    theta = np.stack([np.random.default_rng(s).uniform(0.0, TWO_PI, (segments, 2))
                      for s in seeds])
    b = len(seeds)
    return State(theta=theta, history=np.zeros((window, b, segments - 1, 2)),
                 total=np.zeros((b, segments - 1, 2)), held=np.zeros((b, segments, 2)))
