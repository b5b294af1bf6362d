"""The square pole (scenario "climb"): inclined ``scenario.incline`` degrees above the
horizontal, the creature lying belly down on its top face, head up-slope."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from .. import names
from . import WORLD_GEOM, Placement


def quat_y(deg: float) -> np.ndarray:
    """Quaternion of a rotation by -deg about world y: +x tilts up by deg."""
    h = math.radians(-deg) / 2
    return np.array([math.cos(h), 0.0, math.sin(h), 0.0])


def pole_length(cfg) -> float:
    """Pole length: the configured one, or body length + 1 unit per simulated second."""
    if cfg.scenario.pole_length > 0:
        return cfg.scenario.pole_length
    return cfg.body.segments * cfg.body.pitch + 10.0 + cfg.sim.duration


def build(spec: mujoco.MjSpec, cfg) -> Placement:
    phys, scen, p = cfg.physics, cfg.scenario, cfg.body.pitch
    half = scen.pole_width / 2
    length = pole_length(cfg)
    start = 3.0 * p                       # pole below the tail
    quat = quat_y(scen.incline)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    rot = rot.reshape(3, 3)
    # G: frame on the pole's top face, x up-slope; world = rot @ G
    lift = np.array([0.0, 0.0, start * math.sin(math.radians(scen.incline)) + 2.0])
    centre = lift + rot @ np.array([length / 2 - start, 0.0, -half])
    pole_solref = (phys.pole_timeconst, phys.pole_dampratio)
    spec.worldbody.add_geom(name=names.POLE, type=mujoco.mjtGeom.mjGEOM_BOX,
                            size=(length / 2, half, half), pos=centre, quat=quat,
                            friction=(0.0, 0.005, 0.0001), rgba=(0.55, 0.6, 0.65, 1),
                            solref=pole_solref,
                            solimp=(phys.contact_dmin, 0.95, 0.001, 0.5, 2.0), **WORLD_GEOM)
    return Placement(
        origin=lift, quat=quat, rot=rot,
        # trunk <-> pole frictionless [impl]: a contact takes the condim and friction of
        # its higher-priority geom (else the larger of each), so the trunk's win
        body_contact=dict(condim=1, priority=1),
        # foot <-> pole: the feet carry the pole's solref too, so that MuJoCo's mix of
        # the pair is exactly the configured one
        foot_contact=dict(solref=pole_solref),
        camera=rot @ np.array([-6.0, 7.0, 5.0]))
