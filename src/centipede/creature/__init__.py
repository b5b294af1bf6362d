"""The creature: its point set and connection table (:mod:`.table`) turned into MJCF
bodies, joints, actuators and sensors, placed in a world (:mod:`centipede.worlds`).

- :mod:`.trunk`: the segments (bodies, point spheres), the connections between them and
  the muscles;
- :mod:`.legs`: each leg's knee and foot and their springs and servos;
- :mod:`.sensors`: what the controller and the recorder read.

``body.model`` picks how the table becomes MJCF ("rigid" or "segments"; see
docs/body-models.md). Every model has the same named elements the runner's Layout reads,
so the controller, sensors, measures, sweeps, video and bench are one code path.
"""

from __future__ import annotations

import mujoco

from . import sensors, trunk

def build(spec: mujoco.MjSpec, cfg, place) -> mujoco.MjsBody:
    """Add the creature to ``spec`` at ``place`` (a worlds.Placement); returns the root
    segment's body."""
    seg_bodies = trunk.build(spec, cfg, place)
    trunk.muscles(spec, cfg)
    sensors.build(spec, cfg)
    return seg_bodies[cfg.body.segments // 2]
