"""Build the centipede (and its environment) as a MuJoCo model with ``mujoco.MjSpec``.

One rigid body per trunk segment (the octahedron of SPEC §2, its six points as spheres)
joined to its neighbours by an axial slide and yaw/pitch/roll hinges; a spatial tendon on
each side between neighbouring left (right) points carries the linear "muscle" actuator
whose length the controller measures; every leg is a hip-yaw hinge (hip -> knee, 0.3 L)
and a knee-roll hinge (knee -> foot, 0.7 L), each driven by a position servo. The kinematic
tree is rooted at the middle segment so that its depth, and the cost of factorising the
mass matrix, is halved.

How SPEC §2's five connection categories map onto MJCF:

1. foot <-> knee   -> knee-roll ``position`` actuator, kp = rot_k * knee_scale,
                       kv = rot_d * knee_scale (the link itself is rigid).
2. knee <-> trunk  -> hip-yaw ``position`` actuator, kp = rot_k * hip_scale, ...
3. body internal   -> rigid: the octahedron is one body (its springs are 3x stiffer and
                       30x more damped than the inter-segment ones, so it barely deforms).
4. body passive    -> joint springs between segments: slide stiffness/damping
                       = 2 * linear (back and belly springs in parallel); pitch and roll
                       hinges = rot_k, rot_d.
5. body active     -> left/right spatial tendons with ``position`` actuators
                       kp = linear_k, kv = linear_d (the target length is the body
                       controller's output); the yaw hinge carries rot_k, rot_d.

Everything is named through :mod:`centipede.names`; :class:`Layout` turns names into
index arrays once, so nothing downstream indexes raw MuJoCo arrays by position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from . import names
from .config import Body, RunConfig

_CREATURE = dict(contype=1, conaffinity=0)  # collides with the world, never with itself
_WORLD = dict(contype=0, conaffinity=1)
_VISUAL = dict(contype=0, conaffinity=0, group=2)

TRUNK_RGBA = (0.80, 0.45, 0.20, 1.0)
LEG_RGBA = (0.35, 0.22, 0.12, 1.0)
FOOT_RGBA = (0.15, 0.15, 0.15, 1.0)
MUSCLE_RGBA = (0.85, 0.25, 0.45, 1.0)


def _quat_y(deg: float) -> np.ndarray:
    """Quaternion of a rotation by -deg about world y: +x tilts up by deg."""
    h = math.radians(-deg) / 2
    return np.array([math.cos(h), 0.0, math.sin(h), 0.0])


def pole_length(cfg: RunConfig) -> float:
    """Pole length: the configured one, or body length + 1 unit per simulated second."""
    if cfg.scenario.pole_length > 0:
        return cfg.scenario.pole_length
    return cfg.body.segments * cfg.body.pitch + 10.0 + cfg.sim.duration


def _fold_start(body: Body, leg: float, pole_half: float, fold_deg: float) -> float:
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


def build_spec(cfg: RunConfig) -> mujoco.MjSpec:
    """The full MjSpec of one run: creature, environment, sensors, actuators, options."""
    body, phys, scen = cfg.body, cfg.physics, cfg.scenario
    n, legs = body.segments, body.leg_lengths
    w, h, p, r = body.width, body.height, body.pitch, body.point_radius
    spec = mujoco.MjSpec()
    spec.modelname = "centipede"
    spec.compiler.degree = False

    opt = spec.option
    opt.timestep = phys.timestep
    opt.gravity = (0.0, 0.0, -phys.gravity)
    opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{phys.integrator.upper()}")
    opt.solver = getattr(mujoco.mjtSolver, f"mjSOL_{phys.solver.upper()}")
    opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{phys.cone.upper()}")
    opt.iterations = phys.iterations
    opt.ls_iterations = phys.ls_iterations
    opt.tolerance = phys.tolerance
    opt.impratio = phys.impratio
    opt.noslip_iterations = phys.noslip_iterations
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960

    solref = (phys.contact_timeconst, phys.contact_dampratio)
    solimp = (phys.contact_dmin, 0.95, 0.001, 0.5, 2.0)
    world = spec.worldbody
    world.add_light(name="sun", pos=(0, 0, 30), dir=(0.2, 0.3, -1),
                    type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                    castshadow=False)

    # ---- environment -------------------------------------------------------------
    climb = scen.climbing
    if climb:
        half = scen.pole_width / 2
        length = pole_length(cfg)
        start = 3.0 * p                       # pole below the tail
        quat = _quat_y(scen.incline)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, quat)
        rot = rot.reshape(3, 3)
        # G: frame on the pole's top face, x up-slope; world = rot @ G
        lift = np.array([0.0, 0.0, start * math.sin(math.radians(scen.incline)) + 2.0])
        centre = lift + rot @ np.array([length / 2 - start, 0.0, -half])
        pole_solref = (phys.pole_timeconst, phys.pole_dampratio)
        world.add_geom(name=names.POLE, type=mujoco.mjtGeom.mjGEOM_BOX,
                       size=(length / 2, half, half), pos=centre, quat=quat,
                       friction=(0.0, 0.005, 0.0001), rgba=(0.55, 0.6, 0.65, 1),
                       solref=pole_solref, solimp=solimp, **_WORLD)
        # foot <-> pole: the feet carry the pole's solref too, so that MuJoCo's mix of
        # the pair is exactly the configured one
        foot_contact = dict(solref=pole_solref)
        origin, root_quat = lift, quat
        # trunk <-> pole frictionless [impl]: a contact takes the condim and friction of
        # its higher-priority geom (else the larger of each), so the trunk's win
        body_contact = dict(condim=1, priority=1)
    else:
        spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256, height=256,
                         rgb1=(0.82, 0.84, 0.80), rgb2=(0.72, 0.75, 0.70))
        spec.add_material(name="grid", textures=["", "grid"], texrepeat=(1, 1),
                          texuniform=True)
        world.add_geom(name=names.FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE,
                       size=(0, 0, 1), material="grid", friction=(0.7, 0.005, 0.0001),
                       solref=solref, solimp=solimp, **_WORLD)
        origin, root_quat = np.zeros(3), np.array([1.0, 0, 0, 0])
        rot = np.eye(3)
        body_contact = dict(condim=3, priority=0)
        foot_contact = {}                     # the feet keep MuJoCo's default solref
    fold = math.radians(scen.fold) if climb else 0.0

    # ---- trunk ---------------------------------------------------------------------
    z0 = h / 2 + r
    root = n // 2
    seg_bodies: dict[int, mujoco.MjsBody] = {}
    # the trunk's and knees' contact with the world (the feet's differ)
    body_contact.update(friction=(body.trunk_friction, 0.005, 0.0001), **_CREATURE)
    trunk_geom = dict(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(r, 0, 0), rgba=TRUNK_RGBA,
                      solref=solref, solimp=solimp, **body_contact)
    pts = {"front": (p / 2, 0, 0), "back": (-p / 2, 0, 0), "left": (0, w / 2, 0),
           "right": (0, -w / 2, 0), "top": (0, 0, h / 2), "bottom": (0, 0, -h / 2)}
    order = [root] + list(range(root + 1, n)) + list(range(root - 1, -1, -1))
    for i in order:
        if i == root:
            pos = origin + rot @ np.array([i * p, 0.0, z0])
            b = world.add_body(name=names.segment(i), pos=pos, quat=root_quat)
            b.add_freejoint(name=names.ROOT_JOINT)
        else:
            ahead = i > root                   # parent is the segment behind
            parent = seg_bodies[i - 1 if ahead else i + 1]
            b = parent.add_body(name=names.segment(i), pos=(p if ahead else -p, 0, 0))
            k = i - 1 if ahead else i
            anchor = (-p / 2 if ahead else p / 2, 0, 0)
            _trunk_joints(b, k, anchor, body, phys)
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
                       size=(0.04, 0, 0), rgba=TRUNK_RGBA, **_VISUAL)
        for side, sign in zip(names.SIDES, (1.0, -1.0)):
            _leg(spec, b, i, side, sign, legs[i], body, phys, fold, climb, scen,
                 body_contact, foot_contact)

    # ---- muscles: measured by spatial tendons, actuated in the connection's joints ----
    active = body.body_active
    for k in range(n - 1):
        for side in names.SIDES:
            t = spec.add_tendon(name=names.muscle(k, side), width=0.03, rgba=MUSCLE_RGBA)
            t.wrap_site(names.point(k, side))
            t.wrap_site(names.point(k + 1, side))
        # the muscle pair (kp, kv on each side) seen from the slide and yaw joints:
        # l_L,R = pitch + sign*s -/+ sign*(w/2)*yaw to first order, so the pair's
        # stiffness is diagonal there: 2 kp on the slide, kp w^2/2 on the yaw
        for kind, gain in (("slide", 2.0), ("yaw", w * w / 2)):
            a = spec.add_actuator(name=names.muscle_drive(k, kind),
                                  target=names.trunk_joint(k, kind),
                                  trntype=mujoco.mjtTrn.mjTRN_JOINT)
            kp = gain * active.linear_k
            a.set_to_position(kp=kp, kv=_damp(kp, gain * active.linear_d, phys))
            a.ctrllimited = False
            if phys.muscle_force > 0:
                limit = phys.muscle_force * (2.0 if kind == "slide" else w)
                a.forcelimited = True
                a.forcerange = (-limit, limit)

    # ---- sensors (read by the controller and the recorder) ---------------------------
    for i in range(n):
        for side in names.SIDES:
            spec.add_sensor(name=names.foot(i, side), type=mujoco.mjtSensor.mjSENS_CONTACT,
                            objtype=mujoco.mjtObj.mjOBJ_GEOM, objname=names.foot(i, side),
                            intprm=(2, 3, 1))  # data=force, reduce=netforce, num=1
    for k in range(n - 1):
        for side in names.SIDES:
            spec.add_sensor(name=names.muscle(k, side), type=mujoco.mjtSensor.mjSENS_TENDONPOS,
                            objtype=mujoco.mjtObj.mjOBJ_TENDON, objname=names.muscle(k, side))
    for i in range(n):
        for where in ("front", "back"):
            spec.add_sensor(name=names.point_sensor(i, where),
                            type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                            objtype=mujoco.mjtObj.mjOBJ_SITE, objname=names.point(i, where))

    # ---- cameras ---------------------------------------------------------------------
    if climb:
        cam_pos = rot @ np.array([-6.0, 7.0, 5.0])
    else:
        cam_pos = np.array([-4.0, -9.0, 7.0])
    world.add_camera(name="follow", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                     pos=seg_bodies[root].pos + cam_pos, xyaxes=_look_at(cam_pos),
                     fovy=50)
    return spec


def _look_at(offset: np.ndarray) -> tuple[float, ...]:
    """Camera x/y axes looking from ``offset`` towards the origin, world z up."""
    fwd = -offset / np.linalg.norm(offset)
    x = np.cross(fwd, (0, 0, 1.0))
    if np.linalg.norm(x) < 1e-6:
        x = np.array([1.0, 0, 0])
    x /= np.linalg.norm(x)
    y = np.cross(x, fwd)
    return (*x, *y)


def _damp(k: float, d: float, phys) -> float:
    """Damping raised to the stability floor k * damping_time (see Physics)."""
    return max(d, k * phys.damping_time)


def _trunk_joints(b, k: int, anchor, body: Body, phys) -> None:
    passive, active = body.body_passive, body.body_active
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
    # neighbouring mass points may not pass through each other (the creature does not
    # self-collide): the slide and yaw stop where facing side spheres would touch
    gap = body.pitch - 2 * body.point_radius
    limits = {"slide": (-gap, gap), "yaw": (-gap / body.width, gap / body.width)}
    for kind in phys.trunk_joints:
        jtype, axis, k_, d_ = kinds[kind]
        j = b.add_joint(name=names.trunk_joint(k, kind), type=jtype, axis=axis, pos=anchor,
                        stiffness=k_, damping=_damp(k_, d_, phys),
                        armature=phys.trunk_armature)
        if kind in limits:
            j.limited = True
            j.range = limits[kind]


def _leg(spec: mujoco.MjSpec, seg, i: int, side: str, sign: float, leg: float, body: Body, phys, fold: float,
         climb: bool, scen, knee_contact: dict, foot_contact: dict) -> None:
    w, h, r = body.width, body.height, body.point_radius
    m = body.leg_mass / 2
    upper, lower = 0.3 * leg, 0.7 * leg
    sphere_inertia = (0.4 * m * r * r,) * 3
    hip_b = seg.add_body(name=names.hip(i, side), pos=(0, sign * w / 2, -h / 2),
                         mass=m, ipos=(0, sign * upper, 0), inertia=sphere_inertia,
                         explicitinertial=True)
    hip_kp, hip_kv = _servo_gains(body.knee_trunk, phys.hip_scale, phys)
    knee_kp, knee_kv = _servo_gains(body.foot_knee, phys.knee_scale, phys)
    # servo damping sits on the joint, so it stays implicit when a force limit saturates
    hip_b.add_joint(name=names.hip(i, side), type=mujoco.mjtJoint.mjJNT_HINGE,
                    axis=(0, 0, sign), armature=phys.leg_armature, damping=hip_kv)
    hip_b.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=(0, 0, 0, 0, sign * upper, 0),
                   size=(0.05, 0, 0), rgba=LEG_RGBA, **_VISUAL)
    hip_b.add_geom(name=f"{names.hip(i, side)}_point", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                   pos=(0, sign * upper, 0), size=(r, 0, 0), rgba=LEG_RGBA, **knee_contact)
    # the knee starts folded (climbing) through the joint's reference angle
    phi = _fold_start(body, leg, scen.pole_width / 2, math.degrees(fold)) if climb else 0.0
    c, s = math.cos(-phi / 2), math.sin(-phi / 2)
    knee_b = hip_b.add_body(name=names.knee(i, side), pos=(0, sign * upper, 0),
                            quat=(c, sign * s, 0, 0), mass=m, ipos=(0, sign * lower, 0),
                            inertia=sphere_inertia, explicitinertial=True)
    knee_b.add_joint(name=names.knee(i, side), type=mujoco.mjtJoint.mjJNT_HINGE,
                     axis=(sign, 0, 0), ref=-phi, armature=phys.leg_armature, damping=knee_kv)
    knee_b.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=(0, 0, 0, 0, sign * lower, 0),
                    size=(0.04, 0, 0), rgba=LEG_RGBA, **_VISUAL)
    knee_b.add_geom(name=names.foot(i, side), type=mujoco.mjtGeom.mjGEOM_SPHERE,
                    pos=(0, sign * lower, 0), size=(r, 0, 0), rgba=FOOT_RGBA,
                    friction=(body.foot_friction, 0.005, 0.0001), **foot_contact,
                    **_CREATURE)
    _servo(spec, names.hip(i, side), hip_kp, 0.0)
    # the foot presses with at most foot_force_max: a torque limit at the knee
    _servo(spec, names.knee(i, side), knee_kp, phys.foot_force_max * lower)


def _servo_gains(conn, scale: float, phys) -> tuple[float, float]:
    kp = conn.rot_k * scale
    return kp, _damp(kp, conn.rot_d * scale, phys)


def _servo(spec: mujoco.MjSpec, joint: str, kp: float, torque_max: float) -> None:
    a = spec.add_actuator(name=joint, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    a.set_to_position(kp=kp)
    a.ctrllimited = False
    if torque_max > 0:
        a.forcelimited = True
        a.forcerange = (-torque_max, torque_max)


@dataclass(frozen=True)
class Layout:
    """Index arrays into a compiled model's data, built once from element names.

    N segments; the last axis is the side (left, right) where it applies.
    foot_force (N, 2, 3): sensordata indices of each foot's net contact force;
    muscle_length (N-1, 2): sensordata index of each muscle's length;
    front, back (N, 3): sensordata indices of each segment's front/back point sites;
    slide_ctrl, yaw_ctrl (N-1,): ctrl indices of each connection's muscle-pair drives;
    muscle_sign (N-1,): +1 where the connection's joints sit in the front segment, -1
    where they sit in the rear one (the tree is rooted at the middle segment);
    hip_ctrl, knee_ctrl (N, 2): ctrl indices of the leg servos;
    foot_geom (N, 2): geom ids of the feet.
    """

    segments: int
    foot_force: np.ndarray
    muscle_length: np.ndarray
    front: np.ndarray
    back: np.ndarray
    slide_ctrl: np.ndarray
    yaw_ctrl: np.ndarray
    muscle_sign: np.ndarray
    hip_ctrl: np.ndarray
    knee_ctrl: np.ndarray
    foot_geom: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel, segments: int) -> "Layout":
        n, sides = segments, names.SIDES

        def sens(name):
            s = model.sensor(name)
            return np.arange(s.adr[0], s.adr[0] + s.dim[0])

        def act(name):
            return model.actuator(name).id

        def front_child(k):  # is the connection's joint in segment k+1?
            jnt = model.joint(names.trunk_joint(k, "slide"))
            return model.body(int(jnt.bodyid[0])).name == names.segment(k + 1)

        return cls(
            segments=n,
            foot_force=np.array([[sens(names.foot(i, s)) for s in sides] for i in range(n)]),
            muscle_length=np.array([[sens(names.muscle(k, s))[0] for s in sides]
                                    for k in range(n - 1)]),
            front=np.array([sens(names.point_sensor(i, "front")) for i in range(n)]),
            back=np.array([sens(names.point_sensor(i, "back")) for i in range(n)]),
            slide_ctrl=np.array([act(names.muscle_drive(k, "slide")) for k in range(n - 1)]),
            yaw_ctrl=np.array([act(names.muscle_drive(k, "yaw")) for k in range(n - 1)]),
            muscle_sign=np.array([1.0 if front_child(k) else -1.0 for k in range(n - 1)]),
            hip_ctrl=np.array([[act(names.hip(i, s)) for s in sides] for i in range(n)]),
            knee_ctrl=np.array([[act(names.knee(i, s)) for s in sides] for i in range(n)]),
            foot_geom=np.array([[model.geom(names.foot(i, s)).id for s in sides]
                                for i in range(n)]),
        )


def build(cfg: RunConfig) -> tuple[mujoco.MjModel, Layout]:
    """Compile the run's model and its name-derived layout."""
    model = build_spec(cfg).compile()
    return model, Layout.of(model, cfg.body.segments)
