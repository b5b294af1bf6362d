"""Warp kernels of the MuJoCo Warp backend (``centipede.warp_backend``): the control step
(``sim._tick``: foot forces, SPEC §4's controller, the actuator targets, the recorder
row) and the health check (``sim.health``) of one world per thread. Imported only by the
backend, so that ``warp`` is needed only where it is used. No ``from __future__ import
annotations`` here: Warp reads the kernels' annotations as types.
"""

import math

import warp as wp

from . import controller, sim


TWO_PI = wp.constant(wp.float64(controller.TWO_PI))
PI = wp.constant(wp.float64(math.pi))
# the packed index columns and recorder columns of sim, the parameter columns of controller
IX_FOOT, IX_LEN, IX_FRONT, IX_BACK = (wp.constant(sim.IX_FOOT), wp.constant(sim.IX_LEN),
                                      wp.constant(sim.IX_FRONT), wp.constant(sim.IX_BACK))
IX_SLIDE, IX_YAW, IX_SIGN = (wp.constant(sim.IX_SLIDE), wp.constant(sim.IX_YAW),
                             wp.constant(sim.IX_SIGN))
IX_HIP, IX_KNEE = wp.constant(sim.IX_HIP), wp.constant(sim.IX_KNEE)
GEO_MIX = wp.constant(sim.GEO_MIX)
REC_THETA, REC_FRONT, REC_BACK = (wp.constant(sim.REC_THETA), wp.constant(sim.REC_FRONT),
                                  wp.constant(sim.REC_BACK))
REC_FORCE, REC_LENGTH = wp.constant(sim.REC_FORCE), wp.constant(sim.REC_LENGTH)
P_BETA, P_GAMMA, P_REST, P_OMEGA = (wp.constant(controller.P_BETA),
                                    wp.constant(controller.P_GAMMA),
                                    wp.constant(controller.P_REST),
                                    wp.constant(controller.P_OMEGA))
P_SIGMA_A, P_SIGMA_T, P_C = (wp.constant(controller.P_SIGMA_A),
                             wp.constant(controller.P_SIGMA_T), wp.constant(controller.P_C))
P_ALPHA_LEG, P_ALPHA_FOOT, P_FOLD = (wp.constant(controller.P_ALPHA_LEG),
                                     wp.constant(controller.P_ALPHA_FOOT),
                                     wp.constant(controller.P_FOLD))
P_DT, P_HOLD = wp.constant(controller.P_DT), wp.constant(controller.P_HOLD)
FELL = wp.constant(5)
f64 = wp.float64


@wp.func
def sd(s: wp.array2d(dtype=wp.float32), w: int, i: int) -> wp.float64:
    if i < 0:  # a foot pressure sensor's missing components (sim.sensed)
        return wp.float64(0.0)
    return wp.float64(s[w, i])


@wp.kernel
def control(kbuf: wp.array(dtype=wp.int32), rec_size: int,
            sens: wp.array2d(dtype=wp.float32), ctrl: wp.array2d(dtype=wp.float32),
            theta: wp.array3d(dtype=wp.float64), history: wp.array4d(dtype=wp.float64),
            total: wp.array3d(dtype=wp.float64), held: wp.array3d(dtype=wp.float64),
            p: wp.array2d(dtype=wp.float64), geo: wp.array2d(dtype=wp.float64),
            ix: wp.array2d(dtype=wp.int32), status: wp.array(dtype=wp.int32),
            rec: wp.array4d(dtype=wp.float32)):
    """sim._tick for world w: sensors -> controller.step -> actuate -> record."""
    w = wp.tid()
    if status[w] != 0:
        return                       # halted: its ctrl stays zero, its ring intact
    k = kbuf[0]
    n = theta.shape[1]
    window = history.shape[0]
    slot = k % window
    row = k % rec_size
    rest = p[w, P_REST]
    pitch = geo[w, 0]
    width = geo[w, 1]
    muscle_l = f64(0.0)
    for i in range(n):
        for s in range(2):
            col = IX_FOOT + 3 * s
            fx = sd(sens, w, ix[i, col])
            fy = sd(sens, w, ix[i, col + 1])
            fz = sd(sens, w, ix[i, col + 2])
            raw = wp.sqrt(fx * fx + fy * fy + fz * fz)
            seen = raw
            if raw > f64(0.0):
                held[w, i, s] = raw
            elif p[w, P_HOLD] > f64(0.0):
                seen = held[w, i, s]
            rec[row, w, i, REC_FORCE + s] = wp.float32(raw)
            rec[row, w, i, REC_THETA + s] = wp.float32(theta[w, i, s])
            if i > 0:
                j = i - 1            # the muscle of connection j reads segment j+1's foot
                drive = p[w, P_BETA] * wp.tanh(p[w, P_GAMMA] * seen)
                total[w, j, s] = total[w, j, s] + drive - history[slot, w, j, s]
                history[slot, w, j, s] = drive
                m = rest - total[w, j, s] / f64(window)
                if s == 0:
                    muscle_l = m
                else:
                    # sim.actuate: the two drives mixed as the layout's drive_mix says
                    sign = f64(ix[j, IX_SIGN])
                    for d in range(2):
                        g = GEO_MIX + 4 * d
                        v = sign * (geo[w, g] * muscle_l + geo[w, g + 1] * m
                                    + geo[w, g + 2] * pitch)
                        if geo[w, g + 3] != f64(0.0):
                            v = v / width
                        ctrl[w, ix[j, IX_SLIDE + d]] = wp.float32(v)
        for d in range(3):
            rec[row, w, i, REC_FRONT + d] = sens[w, ix[i, IX_FRONT + d]]
            rec[row, w, i, REC_BACK + d] = sens[w, ix[i, IX_BACK + d]]
    shift = p[w, P_C] * PI
    dt = p[w, P_DT]
    for i in range(n):
        # detectors: a missing neighbour counts as the rest length
        bl = rest
        br = rest
        fl = rest
        fr = rest
        if i > 0:
            bl = sd(sens, w, ix[i - 1, IX_LEN])
            br = sd(sens, w, ix[i - 1, IX_LEN + 1])
        if i < n - 1:
            fl = sd(sens, w, ix[i, IX_LEN])
            fr = sd(sens, w, ix[i, IX_LEN + 1])
            rec[row, w, i, REC_LENGTH] = wp.float32(fl)
            rec[row, w, i, REC_LENGTH + 1] = wp.float32(fr)
        a = (br + fr) - (bl + fl)
        c = (bl + br) - (fl + fr)
        for s in range(2):
            th = theta[w, i, s]
            ctrl[w, ix[i, IX_HIP + s]] = wp.float32(p[w, P_ALPHA_LEG] * wp.cos(th))
            ctrl[w, ix[i, IX_KNEE + s]] = wp.float32(
                p[w, P_ALPHA_FOOT] * wp.sin(th) - p[w, P_FOLD])
            side = f64(-1.0)
            if s == 1:
                side = f64(1.0)
            rate = (p[w, P_OMEGA] + side * p[w, P_SIGMA_A] * a * wp.cos(th)
                    - p[w, P_SIGMA_T] * c * wp.cos(th + shift))
            x = th + dt * rate
            theta[w, i, s] = x - TWO_PI * wp.floor(x / TWO_PI)


@wp.kernel
def health(kbuf: wp.array(dtype=wp.int32), sens: wp.array2d(dtype=wp.float32),
           qvel: wp.array2d(dtype=wp.float32), overflow: wp.array(dtype=int), full: int,
           ix: wp.array2d(dtype=wp.int32), pole: wp.array2d(dtype=wp.float64),
           max_speed: float, status: wp.array(dtype=wp.int32),
           stop: wp.array(dtype=wp.int32), head: wp.array2d(dtype=wp.float64),
           reset: wp.array(dtype=wp.int32)):
    """sim.health for world w after step k: stop it (status, stop step, head point)
    and mark it for a reset, so that a blown-up world costs the others nothing."""
    w = wp.tid()
    reset[w] = 0
    if status[w] != 0:
        return
    n = ix.shape[0]
    why = int(0)
    if (overflow[w] & full) != 0:
        why = 1
    if why == 0:
        for j in range(sens.shape[1]):
            if not wp.isfinite(sens[w, j]):
                why = 2
        for j in range(qvel.shape[1]):
            if not wp.isfinite(qvel[w, j]):
                why = 2
    if why == 0:
        for j in range(qvel.shape[1]):
            if wp.abs(qvel[w, j]) > max_speed:
                why = 3
    if why == 0:
        for j in range(n - 1):
            for s in range(2):
                length = sens[w, ix[j, IX_LEN + s]]
                if length < 0.05 or length > 5.0:
                    why = 4
    if why == 0 and pole[w, 0] > f64(0.0):
        # sim._Pole.fallen: the trunk's centre against the pole's axis and ends
        cx = f64(0.0)
        cy = f64(0.0)
        cz = f64(0.0)
        for i in range(n):
            cx += sd(sens, w, ix[i, IX_FRONT])
            cy += sd(sens, w, ix[i, IX_FRONT + 1])
            cz += sd(sens, w, ix[i, IX_FRONT + 2])
        rx = cx / f64(n) - pole[w, 1]
        ry = cy / f64(n) - pole[w, 2]
        rz = cz / f64(n) - pole[w, 3]
        along = rx * pole[w, 4] + ry * pole[w, 5] + rz * pole[w, 6]
        ox = rx - along * pole[w, 4]
        oy = ry - along * pole[w, 5]
        oz = rz - along * pole[w, 6]
        if wp.sqrt(ox * ox + oy * oy + oz * oz) > pole[w, 8] or wp.abs(along) > pole[w, 7]:
            why = FELL
    if why != 0:
        status[w] = why
        stop[w] = kbuf[0] + 1
        hf = ix[n - 1, IX_FRONT]
        for d in range(3):
            head[w, d] = sd(sens, w, hf + d)
        reset[w] = 1


@wp.kernel
def advance(kbuf: wp.array(dtype=wp.int32)):
    kbuf[0] = kbuf[0] + 1

