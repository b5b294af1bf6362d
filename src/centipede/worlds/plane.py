"""The flat floor (scenario "walk"): a checkered plane; the creature stands at the origin."""

from __future__ import annotations

import mujoco
import numpy as np

from .. import names
from . import WORLD_GEOM, Placement


def build(spec: mujoco.MjSpec, cfg) -> Placement:
    phys = cfg.physics
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256, height=256,
                     rgb1=(0.82, 0.84, 0.80), rgb2=(0.72, 0.75, 0.70))
    spec.add_material(name="grid", textures=["", "grid"], texrepeat=(1, 1),
                      texuniform=True)
    spec.worldbody.add_geom(name=names.FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE,
                            size=(0, 0, 1), material="grid", friction=(0.7, 0.005, 0.0001),
                            solref=(phys.contact_timeconst, phys.contact_dampratio),
                            solimp=(phys.contact_dmin, 0.95, 0.001, 0.5, 2.0), **WORLD_GEOM)
    return Placement(origin=np.zeros(3), quat=np.array([1.0, 0, 0, 0]), rot=np.eye(3),
                     body_contact=dict(condim=3, priority=0),
                     foot_contact={})          # the feet keep MuJoCo's default solref
