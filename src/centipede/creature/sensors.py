"""Sensors read by the controller and the recorder: each foot's contact force, each
muscle's length, each segment's front and back point."""

from __future__ import annotations

import mujoco

from .. import names


def _pressure(spec: mujoco.MjSpec, i: int, side: str) -> None:
    """A touch sensor on a zone round the foot sphere: it sums the normal forces of the
    contacts inside the zone, the foot's (its contact points lie within its radius)."""
    foot = spec.geom(names.foot(i, side))
    foot.parent.add_site(name=names.foot_zone(i, side), type=mujoco.mjtGeom.mjGEOM_SPHERE,
                         pos=foot.pos, size=(1.25 * foot.size[0], 0, 0), group=5,
                         rgba=(0, 0, 0, 0))
    spec.add_sensor(name=names.foot(i, side), type=mujoco.mjtSensor.mjSENS_TOUCH,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=names.foot_zone(i, side))


def build(spec: mujoco.MjSpec, cfg) -> None:
    n = cfg.body.segments
    for i in range(n):
        for side in names.SIDES:
            if cfg.body.foot_sensor == "pressure":
                _pressure(spec, i, side)
                continue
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
