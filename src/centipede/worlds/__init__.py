"""The worlds the creature is placed in: one small module per terrain.

Each module has ``build(spec, cfg) -> Placement``: it adds its geoms to the spec's
worldbody and says where the creature goes and how the creature's geoms meet it. A new
terrain is a new module and an entry in :data:`WORLDS` (keyed by ``scenario.name``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

WORLD_GEOM = dict(contype=0, conaffinity=1)  # the world collides with the creature only


@dataclass(frozen=True)
class Placement:
    """Where the creature's root segment frame sits and how its geoms contact the world.

    origin (3,), quat (4,): the frame in which the creature is built (its x axis is the
    body axis, z its up); rot (3, 3) the same rotation as a matrix.
    body_contact: geom attributes of the trunk's and knees' spheres (condim, priority).
    foot_contact: extra geom attributes of the feet (e.g. solref).
    camera: offset of the follow camera from the root segment, world frame.
    """

    origin: np.ndarray
    quat: np.ndarray
    rot: np.ndarray
    body_contact: dict = field(default_factory=dict)
    foot_contact: dict = field(default_factory=dict)
    camera: np.ndarray = field(default_factory=lambda: np.array([-4.0, -9.0, 7.0]))


def build(spec, cfg) -> Placement:
    """Add the scenario's world to ``spec`` (see :data:`WORLDS`)."""
    from . import plane, pole
    worlds = {"walk": plane.build, "climb": pole.build}
    return worlds[cfg.scenario.name](spec, cfg)
