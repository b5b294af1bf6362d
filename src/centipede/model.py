"""Compose one run's MuJoCo model with ``mujoco.MjSpec``: options, a world, the creature.

- the worlds (where the pole is built, where the floor is): :mod:`centipede.worlds`
  (``plane.py``, ``pole.py``);
- the creature (its point set and connection table -> bodies, joints, actuators,
  sensors): :mod:`centipede.creature` (``table.py`` the connections as data, ``trunk.py``
  the segments and muscles, ``legs.py`` a knee's and a foot's springs, ``sensors.py``).

How each connection maps onto MJCF elements, per body model, is in docs/body-models.md.
Everything is named through :mod:`centipede.names`; :class:`Layout` turns names into
index arrays once, so nothing downstream indexes raw MuJoCo arrays by position.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from . import creature, names, worlds
from .creature import points
from .config import RunConfig
from .worlds.pole import pole_length  # noqa: F401  (public: the pole's length of a run)


def build_spec(cfg: RunConfig) -> mujoco.MjSpec:
    """The full MjSpec of one run: options, the world, the creature, the camera."""
    spec = mujoco.MjSpec()
    spec.modelname = "centipede"
    spec.compiler.degree = False
    _options(spec, cfg.physics)
    spec.worldbody.add_light(name="sun", pos=(0, 0, 30), dir=(0.2, 0.3, -1),
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=False)
    place = worlds.build(spec, cfg)
    root = creature.build(spec, cfg, place)
    spec.worldbody.add_camera(name="follow", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                              pos=root.pos + place.camera, xyaxes=_look_at(place.camera),
                              fovy=50)
    creature.finish(spec, cfg)
    return spec


def _options(spec: mujoco.MjSpec, phys) -> None:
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


def _look_at(offset: np.ndarray) -> tuple[float, ...]:
    """Camera x/y axes looking from ``offset`` towards the origin, world z up."""
    fwd = -offset / np.linalg.norm(offset)
    x = np.cross(fwd, (0, 0, 1.0))
    if np.linalg.norm(x) < 1e-6:
        x = np.array([1.0, 0, 0])
    x /= np.linalg.norm(x)
    y = np.cross(x, fwd)
    return (*x, *y)


@dataclass(frozen=True)
class Layout:
    """Index arrays into a compiled model's data, built once from element names.

    N segments; the last axis is the side (left, right) where it applies.
    foot_force (N, 2, 3): sensordata indices of each foot's net contact force (with
    body.foot_sensor "pressure": its normal force, then -1 twice: components read as 0);
    muscle_length (N-1, 2): sensordata index of each muscle's length;
    front, back (N, 3): sensordata indices of each segment's front/back point sites;
    slide_ctrl, yaw_ctrl (N-1,): ctrl indices of each connection's two muscle drives
    (rigid, segments: the pair's axial slide and yaw; mass_points: the left and the
    right link's axial slide);
    drive_mix (2, 4): how each of the two drives' targets follows from the two sides'
    target lengths l_L, l_R: sign * (m0 l_L + m1 l_R + m2 pitch) / width^m3;
    muscle_sign (N-1,): +1 where the connection's joints sit in the front segment, -1
    where they sit in the rear one (the tree is rooted at the middle segment);
    hip_ctrl, knee_ctrl (N, 2): ctrl indices of the leg servos;
    foot_geom (N, 2): geom ids of the feet;
    segment_body (N,): a body that stands for each segment's pose (the segment's body;
    mass_points: its top point).
    """

    segments: int
    foot_force: np.ndarray
    muscle_length: np.ndarray
    front: np.ndarray
    back: np.ndarray
    slide_ctrl: np.ndarray
    yaw_ctrl: np.ndarray
    drive_mix: np.ndarray
    muscle_sign: np.ndarray
    hip_ctrl: np.ndarray
    knee_ctrl: np.ndarray
    foot_geom: np.ndarray
    segment_body: np.ndarray

    def foot_forces(self, sensordata: np.ndarray) -> np.ndarray:
        """Each foot's force vector (..., N, 2, 3) from sensordata (..., nsensordata):
        the components foot_force names, 0 where it has none (a pressure sensor's)."""
        ix = self.foot_force
        return np.where(ix >= 0, sensordata[..., ix], 0.0)

    @classmethod
    def of(cls, model: mujoco.MjModel, segments: int) -> "Layout":
        n, sides = segments, names.SIDES

        def sens(name):
            s = model.sensor(name)
            return np.arange(s.adr[0], s.adr[0] + s.dim[0])

        def force3(name):  # (3,): a pressure sensor's one value, then -1: no component
            ix = sens(name)
            return np.concatenate([ix, np.full(3 - len(ix), -1, dtype=ix.dtype)])

        def act(name):
            return model.actuator(name).id

        # mass_points: one drive per side on the active link's axial slide
        per_side = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR,
                                     names.muscle_drive(0, "left")) >= 0
        kinds = names.SIDES if per_side else ("slide", "yaw")
        if per_side:
            mix = np.array([[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, -1.0, 0.0]])
            seg_body = [model.body(points.body_name(i, "top")).id for i in range(n)]
        else:
            mix = np.array([[0.5, 0.5, -1.0, 0.0], [-1.0, 1.0, 0.0, 1.0]])
            seg_body = [model.body(names.segment(i)).id for i in range(n)]

        def front_child(k):  # is the connection's (first drive's) joint in segment k+1?
            jnt = int(model.actuator(names.muscle_drive(k, kinds[0])).trnid[0])
            child = model.body(int(model.jnt_bodyid[jnt])).name
            if per_side:
                return child == points.body_name(k + 1, "left")
            return child == names.segment(k + 1)

        return cls(
            segments=n,
            foot_force=np.array([[force3(names.foot(i, s)) for s in sides]
                                 for i in range(n)]),
            muscle_length=np.array([[sens(names.muscle(k, s))[0] for s in sides]
                                    for k in range(n - 1)]),
            front=np.array([sens(names.point_sensor(i, "front")) for i in range(n)]),
            back=np.array([sens(names.point_sensor(i, "back")) for i in range(n)]),
            slide_ctrl=np.array([act(names.muscle_drive(k, kinds[0])) for k in range(n - 1)]),
            yaw_ctrl=np.array([act(names.muscle_drive(k, kinds[1])) for k in range(n - 1)]),
            drive_mix=mix,
            muscle_sign=np.array([1.0 if front_child(k) else -1.0 for k in range(n - 1)]),
            hip_ctrl=np.array([[act(names.hip(i, s)) for s in sides] for i in range(n)]),
            knee_ctrl=np.array([[act(names.knee(i, s)) for s in sides] for i in range(n)]),
            foot_geom=np.array([[model.geom(names.foot(i, s)).id for s in sides]
                                for i in range(n)]),
            segment_body=np.array(seg_body),
        )


def build(cfg: RunConfig) -> tuple[mujoco.MjModel, Layout]:
    """Compile the run's model and its name-derived layout."""
    model = build_spec(cfg).compile()
    return model, Layout.of(model, cfg.body.segments)
