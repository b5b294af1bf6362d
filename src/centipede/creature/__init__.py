"""The creature: its point set and connection table (:mod:`.table`) turned into MJCF
bodies, joints, actuators and sensors, placed in a world (:mod:`centipede.worlds`).

- :mod:`.trunk`: the segments (bodies, point spheres), the connections between them and
  the muscles;
- :mod:`.legs`: each leg's knee and foot and their springs and servos;
- :mod:`.sensors`: what the controller and the recorder read.

- :mod:`.points`: the ``mass_points`` body (every point a body, loops closed by welds).

``body.model`` picks how the table becomes MJCF ("rigid", "segments" or "mass_points"; see
docs/body-models.md). Every model has the same named elements the runner's Layout reads,
so the controller, sensors, measures, sweeps, video and bench are one code path.
"""

from __future__ import annotations

import mujoco

from . import points, sensors, trunk


def build(spec: mujoco.MjSpec, cfg, place) -> mujoco.MjsBody:
    """Add the creature to ``spec`` at ``place`` (a worlds.Placement); returns the root
    segment's body."""
    if cfg.body.model == "mass_points":
        root = points.build(spec, cfg, place)
        points.muscle_tendons(spec, cfg)
        sensors.build(spec, cfg)
        return root
    seg_bodies = trunk.build(spec, cfg, place)
    trunk.muscles(spec, cfg)
    sensors.build(spec, cfg)
    return seg_bodies[cfg.body.segments // 2]


def finish(spec: mujoco.MjSpec, cfg) -> None:
    """What needs the compiled model: the mass_points model's loop welds are calibrated
    from its inverse inertias (points.calibrate_welds)."""
    if cfg.body.model == "mass_points":
        points.calibrate_welds(spec, spec.compile(), cfg)
