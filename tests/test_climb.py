"""The climbing scenario: pole geometry, inclines, falling off."""

import math

import mujoco
import numpy as np
import pytest

from centipede import config, model, names, resolve, sim


@pytest.mark.parametrize("incline", [0.0, 45.0, 90.0, 93.0])
def test_pole_geometry_matches_config(incline):
    cfg = resolve(scenario="climb", incline=incline, duration=50.0)
    m, _ = model.build(cfg)
    g = m.geom(names.POLE)
    assert g.size[1] == pytest.approx(0.56) and g.size[2] == pytest.approx(0.56)
    assert 2 * g.size[0] == pytest.approx(model.pole_length(cfg))
    assert 2 * g.size[0] >= cfg.body.segments + cfg.sim.duration * 0.5
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    axis = d.geom_xmat[g.id].reshape(3, 3)[:, 0]
    a = math.radians(incline)
    np.testing.assert_allclose(axis, [math.cos(a), 0.0, math.sin(a)], atol=1e-9)
    # the creature starts on the pole, head up-slope, belly on the top face
    head = d.xpos[m.body(names.segment(cfg.body.segments - 1)).id]
    tail = d.xpos[m.body(names.segment(0)).id]
    assert np.dot(head - tail, axis) == pytest.approx(cfg.body.segments - 1)
    assert "floor" not in [m.geom(i).name for i in range(m.ngeom)]


def test_climb_frictions_and_initial_fold():
    cfg = resolve({"body": {"model": "rigid"}}, scenario="climb", leg_length=1.5)
    m, lay = model.build(cfg)     # the rigid body: its start is folded
    assert m.geom_friction[m.geom(names.POLE).id][0] == 0.0
    foot = m.geom(names.foot(3, "left")).id
    assert m.geom_friction[foot][0] == 5.0 and m.geom_condim[foot] == 3
    assert m.geom_condim[m.geom(names.point(3, "bottom")).id] == 1   # frictionless trunk
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    knee = d.qpos[m.joint(names.knee(3, "left")).qposadr[0]]
    assert -math.radians(115) <= knee < -math.radians(60)             # legs wrap the pole
    assert d.ncon == 0 or d.contact.dist.min() > -1e-3                 # no start overlap


@pytest.mark.parametrize("pole", [None, (0.06, 3.0)])
def test_climb_contacts_as_the_spec_says(pole, pole_contacts):
    """The contacts MuJoCo makes (not just the geoms): feet grip with friction 5 and the
    pole's solref, the trunk slides without friction (its geoms outrank the pole's
    condim 3) and keeps the general contact solref."""
    cfg = resolve(scenario="climb", incline=0.0, leg_length=1.5, duration=1.0)
    if pole:
        cfg = cfg.replace(physics={"pole_timeconst": pole[0], "pole_dampratio": pole[1]})
    phys = cfg.physics
    m, contacts = pole_contacts(cfg)
    kinds = set()
    for c, foot, mine in contacts:
        if foot:
            assert c.dim == 3 and c.friction[0] == 5.0
            assert tuple(c.solref) == (phys.pole_timeconst, phys.pole_dampratio)
            kinds.add("foot")
        else:
            assert c.dim == 1, m.geom(mine).name
            assert tuple(c.solref) == (phys.contact_timeconst, phys.contact_dampratio)
            kinds.add("trunk")
    assert kinds == {"foot", "trunk"}


def test_pole_contact_is_climbing_only():
    """physics.pole_* is an environment setting: the walking model does not change."""
    walk = resolve()
    other = walk.replace(physics={"pole_timeconst": 0.06, "pole_dampratio": 3.0})
    assert model.build_spec(walk).to_xml() == model.build_spec(other).to_xml()


@pytest.mark.parametrize("incline", [0.0, 30.0, 60.0, 90.0, 93.0])
def test_every_incline_is_stable(incline):
    cfgs = [resolve(scenario="climb", incline=incline, leg_length=1.5, variant=v, beta=2.5,
                    duration=20.0) for v in ("A", "C", "A+C")]
    for r in sim.run_batch(cfgs, nthread=2, record="tail"):
        assert r.summary["status"] in ("ok", "fell"), r.summary.get("reason")


def test_losing_the_pole_is_reported_fell():
    """Without the fold the legs do not wrap the pole: the creature slides off."""
    cfg = resolve(scenario="climb", incline=90.0, fold=0.0, duration=20.0)
    r = sim.run(cfg)
    s = r.summary
    assert s["status"] == "fell" and "lost the pole at t=" in s["reason"]
    assert s["pattern"] is None and s["distance"] < 0 and s["height_gain"] < 0
    assert s["simulated"] < 20.0


@pytest.mark.parametrize("model_name,start,folded", [
    ("rigid", "auto", True), ("segments", "auto", False),
    ("rigid", "unfolded", False), ("segments", "folded", True)])
def test_climbing_start_pose(model_name, start, folded):
    """scenario.start: the knee starts bent (folded) or straight across the pole's face
    (unfolded, the original's start); auto folds only the rigid body."""
    cfg = resolve({"body": {"model": model_name}, "scenario": {"start": start}},
                  scenario="climb", leg_length=1.5)
    m, _ = model.build(cfg)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    knee = d.qpos[m.joint(names.knee(3, "left")).qposadr[0]]
    assert (knee < -math.radians(60)) == folded, knee
    assert d.ncon == 0 or d.contact.dist.min() > -1e-3                 # no start overlap


def test_climbing_start_pose_keys():
    """A run's key names the start pose it simulated: auto and its resolved pose are the
    same run; the folded start (every stored run's before the field) stays out of the key;
    walking runs do not depend on it."""
    def key(model_name, start, **kw):
        return resolve({"body": {"model": model_name}, "scenario": {"start": start}},
                       **kw).key()
    pole = dict(scenario="climb", leg_length=1.5)
    assert key("segments", "auto", **pole) == key("segments", "unfolded", **pole)
    assert key("segments", "auto", **pole) != key("segments", "folded", **pole)
    assert key("rigid", "auto", **pole) == key("rigid", "folded", **pole)
    assert key("rigid", "auto", **pole) != key("rigid", "unfolded", **pole)
    assert key("segments", "folded") == key("segments", "unfolded") == key("segments", "auto")


def test_bad_start_pose_is_a_config_error():
    with pytest.raises(config.ConfigError, match="scenario.start"):
        resolve({"scenario": {"start": "curled"}})
