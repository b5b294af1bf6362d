"""A leg: the knee (hip -> knee, 0.3 L) and the foot (knee -> foot, 0.7 L), SPEC §2's
categories 2 (legs: knee <-> its left/right point) and 1 (feet: foot <-> knee).

The knee's connection sits under the left/right point at belly level, the foot's at the
knee. Its active direction is a hinge driven by a position servo: the hip yaw (target
rotation theta) and the knee roll (target rotation psi), with the rigid model's servo
calibration (``physics.hip_scale``, ``knee_scale``). In the ``segments`` and
``mass_points`` models the other five directions of each connection are compliant too: three slides with the group's
linear k/d and two hinges with its rotational k/d (the original's six-way drive).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from .. import names
from .common import CREATURE_GEOM, FOOT_RGBA, LEG_RGBA, VISUAL_GEOM, damp

_AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}


def fold_start(body, leg: float, pole_half: float, fold_deg: float) -> float:
    """Largest knee fold (rad, <= fold) at which the foot sphere clears the pole.

    The leg lies across the top face; folding swings the foot down past the pole's side
    face, which long legs clear (they wrap under it) and short legs hit.
    """
    r = body.point_radius
    yk = body.width / 2 + 0.3 * leg            # knee, lateral from the pole axis
    zk = r                                     # knee height above the top face
    a = 0.7 * leg
    best = 0.0
    for phi in np.radians(np.arange(0.0, fold_deg + 1e-9, 0.5)):
        y, z = yk + a * math.cos(phi), zk - a * math.sin(phi)
        # distance from the foot centre to the pole's square cross-section
        dy, dz = max(abs(y) - pole_half, 0.0), max(-z - 2 * pole_half, z, 0.0)
        if math.hypot(dy, dz) <= r + 0.01:
            break
        best = phi
    return best


def build(spec: mujoco.MjSpec, seg, i: int, side: str, sign: float, leg: float, cfg,
          knee_contact: dict, foot_contact: dict, at=None) -> None:
    """Add segment i's leg on one side to ``seg`` (the segment's body, or in the
    ``mass_points`` model the left/right point's body); ``at`` is the knee connection's
    anchor in ``seg``'s frame (default: under the left/right point at belly level)."""
    body, phys, scen = cfg.body, cfg.physics, cfg.scenario
    climb = scen.climbing
    fold = math.radians(scen.fold) if climb else 0.0
    w, h, r = body.width, body.height, body.point_radius
    m = body.leg_mass / 2
    six_way = body.model != "rigid"
    upper, lower = 0.3 * leg, 0.7 * leg
    sphere_inertia = (0.4 * m * r * r,) * 3
    at = (0, sign * w / 2, -h / 2) if at is None else at
    hip_b = seg.add_body(name=names.hip(i, side), pos=at,
                         mass=m, ipos=(0, sign * upper, 0), inertia=sphere_inertia,
                         explicitinertial=True)
    hip_kp, hip_kv = _servo_gains(body.knee_trunk, phys.hip_scale, phys)
    knee_kp, knee_kv = _servo_gains(body.foot_knee, phys.knee_scale, phys)
    hip = names.hip(i, side)
    if six_way:
        _passive(hip_b, hip, ("sx", "sy", "sz"), body.knee_trunk, sign, phys)
    # servo damping sits on the joint, so it stays implicit when a force limit saturates
    hip_b.add_joint(name=hip, type=mujoco.mjtJoint.mjJNT_HINGE,
                    axis=(0, 0, sign), armature=phys.leg_armature, damping=hip_kv)
    if six_way:
        _passive(hip_b, hip, ("rx", "ry"), body.knee_trunk, sign, phys)
    hip_b.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=(0, 0, 0, 0, sign * upper, 0),
                   size=(0.05, 0, 0), rgba=LEG_RGBA, **VISUAL_GEOM)
    hip_b.add_geom(name=f"{hip}_point", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                   pos=(0, sign * upper, 0), size=(r, 0, 0), rgba=LEG_RGBA, **knee_contact)
    # the knee starts folded (climbing, start "folded") through the joint's reference angle
    folded = climb and scen.start_pose(body.model) == "folded"
    phi = fold_start(body, leg, scen.pole_width / 2, math.degrees(fold)) if folded else 0.0
    c, s = math.cos(-phi / 2), math.sin(-phi / 2)
    knee = names.knee(i, side)
    knee_b = hip_b.add_body(name=knee, pos=(0, sign * upper, 0),
                            quat=(c, sign * s, 0, 0), mass=m, ipos=(0, sign * lower, 0),
                            inertia=sphere_inertia, explicitinertial=True)
    if six_way:
        _passive(knee_b, knee, ("sx", "sy", "sz"), body.foot_knee, sign, phys)
    knee_b.add_joint(name=knee, type=mujoco.mjtJoint.mjJNT_HINGE,
                     axis=(sign, 0, 0), ref=-phi, armature=phys.leg_armature, damping=knee_kv)
    if six_way:
        _passive(knee_b, knee, ("ry", "rz"), body.foot_knee, sign, phys)
    knee_b.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=(0, 0, 0, 0, sign * lower, 0),
                    size=(0.04, 0, 0), rgba=LEG_RGBA, **VISUAL_GEOM)
    knee_b.add_geom(name=names.foot(i, side), type=mujoco.mjtGeom.mjGEOM_SPHERE,
                    pos=(0, sign * lower, 0), size=(r, 0, 0), rgba=FOOT_RGBA,
                    friction=(body.foot_friction, 0.005, 0.0001), **foot_contact,
                    **CREATURE_GEOM)
    _servo(spec, hip, hip_kp, 0.0)
    # the foot presses with at most foot_force_max: a torque limit at the knee
    _servo(spec, knee, knee_kp, phys.foot_force_max * lower)


def _passive(b, part: str, kinds, conn, sign: float, phys) -> None:
    """Passive six-way directions of a leg connection: slides with the group's linear
    k/d, hinges with its rotational k/d (axes mirrored left/right like the servos')."""
    for kind in kinds:
        slide = kind[0] == "s"
        if slide:
            k_, d_ = conn.linear_k, conn.linear_d
        else:
            k_, d_ = conn.rot_k * phys.leg_rot_scale, conn.rot_d * phys.leg_rot_scale
        axis = tuple(sign * a for a in _AXES[kind[1]])
        b.add_joint(name=names.leg_dof(part, kind),
                    type=mujoco.mjtJoint.mjJNT_SLIDE if slide else mujoco.mjtJoint.mjJNT_HINGE,
                    axis=axis, stiffness=k_, damping=damp(k_, d_, phys),
                    armature=phys.leg_armature)


def _servo_gains(conn, scale: float, phys) -> tuple[float, float]:
    kp = conn.rot_k * scale
    return kp, damp(kp, conn.rot_d * scale, phys)


def _servo(spec: mujoco.MjSpec, joint: str, kp: float, torque_max: float) -> None:
    a = spec.add_actuator(name=joint, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    a.set_to_position(kp=kp)
    a.ctrllimited = False
    if torque_max > 0:
        a.forcelimited = True
        a.forcerange = (-torque_max, torque_max)
