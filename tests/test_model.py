"""The rigid body's compiled model matches its config; names, signs and the golden MJCF.
(The compliant bodies', the default segments body's included: tests/test_body_models.py.)"""

import os
from pathlib import Path

import mujoco
import numpy as np
import pytest

from centipede import model, names
from centipede import resolve as _resolve

GOLDEN = Path(__file__).parent / "golden"


def resolve(**flat):
    """The rigid body (body.model = "rigid") with these flat overrides."""
    return _resolve({"body": {"model": "rigid"}}, **flat)


@pytest.mark.parametrize("n,legs", [(3, 1.0), (12, 3.0), (22, [3.0] * 11 + [1.0] * 11)])
def test_element_counts_match_config(n, legs):
    if isinstance(legs, list):
        legs = legs[:n] if len(legs) >= n else legs
    cfg = resolve(segments=n, leg_length=legs)
    m, lay = model.build(cfg)
    nj = len(cfg.physics.trunk_joints)
    assert m.nbody == 1 + n + 4 * n
    assert m.njnt == 1 + (n - 1) * nj + 4 * n
    assert m.nv == 6 + (n - 1) * nj + 4 * n
    assert m.nu == 2 * (n - 1) + 4 * n
    assert m.ntendon == 2 * (n - 1)
    assert m.nsensor == 2 * n + 2 * (n - 1) + 2 * n
    assert lay.foot_force.shape == (n, 2, 3) and lay.muscle_length.shape == (n - 1, 2)


def test_masses_and_leg_geometry():
    legs = [1.0 + 0.5 * i for i in range(6)]
    cfg = resolve(segments=6, leg_length=legs, trunk_mass=0.5)
    m, _ = model.build(cfg)
    assert m.body_subtreemass[0] == pytest.approx(6 * (0.5 + 2 * 0.1))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    for i, leg in enumerate(legs):
        for side in names.SIDES:
            hip = d.xpos[m.body(names.hip(i, side)).id]
            foot = d.geom_xpos[m.geom(names.foot(i, side)).id]
            knee = d.xpos[m.body(names.knee(i, side)).id]
            assert np.linalg.norm(foot - hip) == pytest.approx(leg)
            assert np.linalg.norm(knee - hip) == pytest.approx(0.3 * leg)
            assert foot[2] == pytest.approx(hip[2])        # legs straight out, level


def test_rest_pose_touches_ground_and_muscles_at_rest_length():
    m, lay = model.build(resolve())
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    foot = d.geom_xpos[lay.foot_geom.ravel()]
    assert np.allclose(foot[:, 2], 0.15)
    assert np.allclose(d.sensordata[lay.muscle_length], 1.0)


def test_leg_joint_signs_mirror_left_and_right():
    """Positive hip angle swings a leg towards the tail; positive knee angle lifts it."""
    m, lay = model.build(resolve(segments=3))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    foot0 = d.geom_xpos[lay.foot_geom[1]].copy()
    for side in (0, 1):
        d.qpos[:] = m.qpos0
        d.qpos[m.joint(names.hip(1, names.SIDES[side])).qposadr[0]] = 0.2
        d.qpos[m.joint(names.knee(1, names.SIDES[side])).qposadr[0]] = 0.2
        mujoco.mj_kinematics(m, d)
        foot = d.geom_xpos[lay.foot_geom[1, side]]
        assert foot[0] < foot0[side, 0] - 0.1             # towards the tail (-x)
        assert foot[2] > foot0[side, 2] + 0.1             # up


def test_muscle_drives_match_tendon_jacobian():
    """The slide/yaw drives are the muscle pair's first-order joint-space equivalent."""
    cfg = resolve(segments=7)
    m, lay = model.build(cfg)
    d = mujoco.MjData(m)
    w, eps = cfg.body.width, 1e-6

    def dlength(joint):                      # d(tendon lengths)/d(joint), central difference
        adr = m.joint(joint).qposadr[0]
        out = []
        for h in (eps, -eps):
            d.qpos[:] = m.qpos0
            d.qpos[adr] += h
            mujoco.mj_forward(m, d)
            out.append(d.ten_length.copy())
        return (out[0] - out[1]) / (2 * eps)

    for k in range(cfg.body.segments - 1):
        js = dlength(names.trunk_joint(k, "slide"))
        jy = dlength(names.trunk_joint(k, "yaw"))
        sign = lay.muscle_sign[k]
        for s, side in enumerate(names.SIDES):
            t = m.tendon(names.muscle(k, side)).id
            assert js[t] == pytest.approx(sign, abs=1e-6)
            assert jy[t] == pytest.approx((-1 if s == 0 else 1) * sign * w / 2, abs=1e-6)


def test_self_collision_off_world_collision_on():
    m, _ = model.build(resolve())
    creature = [g for g in range(m.ngeom) if m.geom_contype[g]]
    assert all(m.geom_conaffinity[g] == 0 for g in creature)
    floor = m.geom(names.FLOOR).id
    assert m.geom_conaffinity[floor] == 1 and m.geom_contype[floor] == 0
    foot = m.geom(names.foot(0, "left")).id
    assert m.geom_friction[foot][0] == 5.0


def test_golden_mjcf():
    """The exported MJCF of a small walker is stable (UPDATE_GOLDEN=1 rewrites it)."""
    xml = model.build_spec(resolve(segments=3, leg_length=2.0)).to_xml()
    path = GOLDEN / "walk_3seg.xml"
    if os.environ.get("UPDATE_GOLDEN"):
        path.write_text(xml)
    assert xml == path.read_text()


def test_exported_mjcf_runs_bare():
    xml = model.build_spec(resolve()).to_xml()
    m = mujoco.MjModel.from_xml_string(xml)
    assert m.opt.timestep == pytest.approx(0.02)
    d = mujoco.MjData(m)
    for _ in range(100):
        mujoco.mj_step(m, d)
    assert np.all(np.isfinite(d.qpos)) and not d.warning.number.any()
