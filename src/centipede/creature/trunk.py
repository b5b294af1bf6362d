"""The trunk: one rigid body per segment (the octahedron of SPEC §2, its six points as
spheres), the connections between neighbouring segments and the muscles.

The kinematic tree is rooted at the middle segment so that its depth, and the cost of
factorising the mass matrix, is halved. A connection's joints sit at the point the two
segments share (the back point of the front segment, the front point of the rear one).

- ``rigid``: an axial slide and yaw/pitch(/roll) hinges (``physics.trunk_joints``) with
  the rigid model's calibrated springs (see docs/body-models.md);
- ``segments``: all six directions (slides x, y, z; roll, pitch, yaw hinges), each with
  the summed stiffness of the four links between the segments (``table.inter_segment``).

The muscles: a spatial tendon on each side between neighbouring left (right) points,
whose length the controller measures, and position actuators on the connection's axial
slide and yaw joints that move the active links' target length to 1 - c.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .. import names
from . import legs, table
from .common import CREATURE_GEOM, MUSCLE_RGBA, TRUNK_RGBA, VISUAL_GEOM, damp

# the six directions of a segments-model connection: joint kind, type, axis, table index
SIX_WAY = (("slide", mujoco.mjtJoint.mjJNT_SLIDE, (1, 0, 0), 0),
           ("sway", mujoco.mjtJoint.mjJNT_SLIDE, (0, 1, 0), 1),
           ("heave", mujoco.mjtJoint.mjJNT_SLIDE, (0, 0, 1), 2),
           ("yaw", mujoco.mjtJoint.mjJNT_HINGE, (0, 0, 1), 5),
           ("pitch", mujoco.mjtJoint.mjJNT_HINGE, (0, 1, 0), 4),
           ("roll", mujoco.mjtJoint.mjJNT_HINGE, (1, 0, 0), 3))


def build(spec: mujoco.MjSpec, cfg, place) -> dict[int, mujoco.MjsBody]:
    """Segments, their point spheres, connections and legs; segment index -> body."""
    body, phys, scen = cfg.body, cfg.physics, cfg.scenario
    n, leg_lengths = body.segments, body.leg_lengths
    w, h, p, r = body.width, body.height, body.pitch, body.point_radius
    solref = (phys.contact_timeconst, phys.contact_dampratio)
    solimp = (phys.contact_dmin, 0.95, 0.001, 0.5, 2.0)
    z0 = h / 2 + r
    root = n // 2
    seg_bodies: dict[int, mujoco.MjsBody] = {}
    # the trunk's and knees' contact with the world (the feet's differ)
    body_contact = dict(place.body_contact)
    body_contact.update(friction=(body.trunk_friction, 0.005, 0.0001), **CREATURE_GEOM)
    trunk_geom = dict(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(r, 0, 0), rgba=TRUNK_RGBA,
                      solref=solref, solimp=solimp, **body_contact)
    pts = {k: tuple(v) for k, v in table.trunk_offsets(body).items()}
    pts = {k: pts[k] for k in ("front", "back", "left", "right", "top", "bottom")}
    order = [root] + list(range(root + 1, n)) + list(range(root - 1, -1, -1))
    for i in order:
        if i == root:
            pos = place.origin + place.rot @ np.array([i * p, 0.0, z0])
            b = spec.worldbody.add_body(name=names.segment(i), pos=pos, quat=place.quat)
            b.add_freejoint(name=names.ROOT_JOINT)
        else:
            ahead = i > root                   # parent is the segment behind
            parent = seg_bodies[i - 1 if ahead else i + 1]
            b = parent.add_body(name=names.segment(i), pos=(p if ahead else -p, 0, 0))
            k = i - 1 if ahead else i
            anchor = (-p / 2 if ahead else p / 2, 0, 0)
            if body.model == "segments":
                _six_way_joints(b, k, anchor, body, phys)
            else:
                _rigid_joints(b, k, anchor, body, phys)
        seg_bodies[i] = b
        b.mass = body.trunk_mass
        b.inertia = (body.trunk_mass / 6 * (w * w + h * h) / 4,
                     body.trunk_mass / 6 * (p * p + h * h) / 4,
                     body.trunk_mass / 6 * (p * p + w * w) / 4)
        b.explicitinertial = True
        for where, xyz in pts.items():
            b.add_site(name=names.point(i, where), pos=xyz, size=(0.05, 0, 0))
            # the front point is shared with the next segment's back point
            if where != "front" or i == n - 1:
                b.add_geom(name=names.point(i, where), pos=xyz, **trunk_geom)
        for a, c in (("front", "left"), ("left", "back"), ("back", "right"),
                     ("right", "front"), ("top", "left"), ("top", "right"),
                     ("bottom", "left"), ("bottom", "right"), ("top", "front"),
                     ("top", "back")):
            b.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=(*pts[a], *pts[c]),
                       size=(0.04, 0, 0), rgba=TRUNK_RGBA, **VISUAL_GEOM)
        for side, sign in zip(names.SIDES, (1.0, -1.0)):
            legs.build(spec, b, i, side, sign, leg_lengths[i], cfg, body_contact,
                       place.foot_contact)
    return seg_bodies


def _limits(body) -> dict[str, tuple[float, float]]:
    # neighbouring mass points may not pass through each other (the creature does not
    # self-collide): the slide and yaw stop where facing side spheres would touch
    gap = body.pitch - 2 * body.point_radius
    return {"slide": (-gap, gap), "yaw": (-gap / body.width, gap / body.width)}


def _rigid_joints(b, k: int, anchor, body, phys) -> None:
    # the back/belly links' group (category 4, or the active group's values under the
    # original code's reading), and the active (left/right) links' group
    passive = getattr(body, table.group_of(body.category4, "top", "top", 1))
    active = body.body_active
    arm = (body.height / 2) ** 2          # back/belly springs sit h/2 above/below the axis
    rot = phys.trunk_rot_scale
    kinds = {
        "slide": (mujoco.mjtJoint.mjJNT_SLIDE, (1, 0, 0),
                  2 * passive.linear_k * phys.slide_scale, 2 * passive.linear_d),
        "yaw": (mujoco.mjtJoint.mjJNT_HINGE, (0, 0, 1), rot * active.rot_k,
                rot * active.rot_d),
        "pitch": (mujoco.mjtJoint.mjJNT_HINGE, (0, 1, 0),
                  2 * passive.linear_k * arm * phys.pitch_scale, 2 * passive.linear_d * arm),
        "roll": (mujoco.mjtJoint.mjJNT_HINGE, (1, 0, 0), rot * passive.rot_k,
                 rot * passive.rot_d),
    }
    limits = _limits(body)
    for kind in phys.trunk_joints:
        _joint(b, k, kind, *kinds[kind], anchor, phys, limits)


def _six_way_joints(b, k: int, anchor, body, phys) -> None:
    springs = table.inter_segment(body)
    limits = _limits(body)
    for kind, jtype, axis, col in SIX_WAY:
        scale = {"yaw": phys.link_yaw_scale, "slide": phys.link_slide_scale}.get(kind, 1.0)
        _joint(b, k, kind, jtype, axis, scale * float(springs.joint_k[col]),
               scale * float(springs.joint_d[col]), anchor, phys, limits)


def _joint(b, k: int, kind: str, jtype, axis, k_: float, d_: float, anchor, phys,
           limits) -> None:
    """One inter-segment joint of connection k: a spring k_ (damping d_), limited where
    ``limits`` names its kind."""
    j = b.add_joint(name=names.trunk_joint(k, kind), type=jtype, axis=axis, pos=anchor,
                    stiffness=k_, damping=damp(k_, d_, phys), armature=phys.trunk_armature)
    if kind in limits:
        j.limited = True
        j.range = limits[kind]


def muscles(spec: mujoco.MjSpec, cfg) -> None:
    """Tendons that measure each muscle and the drives that move its target length."""
    body, phys = cfg.body, cfg.physics
    n, w = body.segments, body.width
    active = body.body_active
    if body.model == "segments":
        springs = table.inter_segment(body)
        gains = {"slide": tuple(float(v[0]) for v in (springs.muscle_k, springs.muscle_d)),
                 "yaw": tuple(float(v[1]) for v in (springs.muscle_k, springs.muscle_d))}
    else:
        # the muscle pair (kp, kv on each side) seen from the slide and yaw joints:
        # l_L,R = pitch + sign*s -/+ sign*(w/2)*yaw to first order, so the pair's
        # stiffness is diagonal there: 2 kp on the slide, kp w^2/2 on the yaw
        gains = {kind: (g * active.linear_k, g * active.linear_d)
                 for kind, g in (("slide", 2.0), ("yaw", w * w / 2))}
    for k in range(n - 1):
        for side in names.SIDES:
            t = spec.add_tendon(name=names.muscle(k, side), width=0.03, rgba=MUSCLE_RGBA)
            t.wrap_site(names.point(k, side))
            t.wrap_site(names.point(k + 1, side))
        for kind in ("slide", "yaw"):
            a = spec.add_actuator(name=names.muscle_drive(k, kind),
                                  target=names.trunk_joint(k, kind),
                                  trntype=mujoco.mjtTrn.mjTRN_JOINT)
            kp, kv = gains[kind]
            a.set_to_position(kp=kp, kv=damp(kp, kv, phys))
            a.ctrllimited = False
            if phys.muscle_force > 0:
                limit = phys.muscle_force * (2.0 if kind == "slide" else w)
                a.forcelimited = True
                a.forcerange = (-limit, limit)
