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
