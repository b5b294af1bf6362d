"""The body models: the connection table, every connection's stiffness measured on the
compiled model, element counts, stability at the sweeps' extremes, climbing contacts,
determinism and store keys."""

import mujoco
import numpy as np
import pytest

from centipede import config, model, names, resolve, sim
from centipede.creature import table

SEGMENTS = {"body": {"model": "segments"}}


def _cfg(base=SEGMENTS, **flat):
    return resolve(base, **flat)


# ---- the connection table ----------------------------------------------------------

@pytest.mark.parametrize("reading", table.CATEGORY4)
def test_table_has_the_originals_links(reading):
    links = table.links(reading)
    groups = [lk.group for lk in links]
    assert groups.count("foot_knee") == 2 and groups.count("knee_trunk") == 2
    inside = [lk for lk in links if lk.span == 0 and lk.a not in ("left_foot", "right_foot",
                                                                   "left_knee", "right_knee")]
    assert len(inside) == 12                     # 8 stiff + 4 ring; no top-bottom, left-right
    between = {(lk.a, lk.group, lk.active) for lk in links if lk.span == 1}
    back = "body_passive" if reading == "paper" else "body_active"
    assert between == {("top", back, False), ("bottom", back, False),
                       ("left", "body_active", True), ("right", "body_active", True)}


# ---- stiffness by measurement --------------------------------------------------------

def _static(m, d, pairs, steps=600):
    """Relax to rest under xfrc_applied pairs [(body, force(3), torque(3), point(3))]
    (force applied at ``point``, world frame)."""
    d.xfrc_applied[:] = 0
    mujoco.mj_forward(m, d)
    for _ in range(steps):
        d.xfrc_applied[:] = 0
        for body, f, t, at in pairs:
            d.xfrc_applied[body, :3] += f
            d.xfrc_applied[body, 3:] += t + np.cross(at - d.xipos[body], f)
        mujoco.mj_step(m, d)
    assert np.abs(d.qvel).max() < 1e-7


def _relative(m, d, parent, child):
    """Child's pose in the parent's frame: (position (3), rotation vector (3))."""
    rp = d.xmat[parent].reshape(3, 3)
    pos = rp.T @ (d.xpos[child] - d.xpos[parent])
    q, qp = np.zeros(4), np.zeros(4)
    mujoco.mju_mat2Quat(qp, d.xmat[parent])
    mujoco.mju_negQuat(qp, qp)
    mujoco.mju_mulQuat(q, qp, d.xquat[child])
    rv = np.zeros(3)
    mujoco.mju_quat2Vel(rv, q, 1.0)
    return pos, rv


def _measure(m, parent, child, anchor_local, direction, rotational, size):
    """Stiffness of the parent-child connection along one world direction: an equal and
    opposite force (torque) pair at the anchor, the static relative deflection."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    pos0, rot0 = _relative(m, d, parent, child)
    rc = d.xmat[child].reshape(3, 3)
    at = d.xpos[child] + rc @ anchor_local
    e = np.asarray(direction, float)
    f, t = (np.zeros(3), size * e) if rotational else (size * e, np.zeros(3))
    _static(m, d, [(child, f, t, at), (parent, -f, -t, at)])
    pos, rot = _relative(m, d, parent, child)
    rp = d.xmat[parent].reshape(3, 3)
    e_local = rp.T @ e
    if rotational:
        defl = float(np.dot(rot - rot0, e_local))
    else:
        # the anchor's displacement: the child's translation plus its rotation's lever
        defl = float(np.dot(pos - pos0 + np.cross(rot - rot0, anchor_local), e_local))
    return size / defl


def _free_model(cfg):
    """The compiled model without gravity and contacts (only the springs act)."""
    m, lay = model.build(cfg.replace(physics={"gravity": 0.0}))
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return m, lay


# Every connection of the default body by hand from SPEC §2's table, the paper's reading
# of category 4: back/belly links 5500 / 5000, left/right (active) links 1500 / 6000,
# offsets w/2 = h/2 = 0.5. A link's rotational spring reaches the octahedra through its
# points' in-segment rotational springs (4 x 600 per point, in series); with
# link_rotation "direct" it counts in full. The leg servos at scale 1 so the table's
# values apply as such.
LINK_K = 2 * 5500 + 2 * 1500
LINK_ROT = {"series": 2 / (2 / 2400 + 1 / 5000) + 2 / (2 / 2400 + 1 / 6000),
            "direct": 2 * 5000 + 2 * 6000}
ARM = {"roll": 2 * 1500 * 0.25 + 2 * 5500 * 0.25, "pitch": 2 * 5500 * 0.25,
       "yaw": 2 * 1500 * 0.25}
TRUNK = [("slide", (1, 0, 0)), ("sway", (0, 1, 0)), ("heave", (0, 0, 1)),
         ("roll", (1, 0, 0)), ("pitch", (0, 1, 0)), ("yaw", (0, 0, 1))]


def _trunk_k(kind, rotation):
    return LINK_ROT[rotation] + ARM[kind] if kind in ARM else LINK_K


@pytest.mark.parametrize("rotation", ["series", "direct"])
@pytest.mark.parametrize("kind,axis", TRUNK)
def test_inter_segment_stiffness_by_measurement(kind, axis, rotation):
    cfg = _cfg({"body": {"model": "segments", "link_rotation": rotation}}, segments=4)
    m, _ = _free_model(cfg)
    rotational = kind in ("roll", "pitch", "yaw")
    for k in range(3):              # joints in the front (k >= 2) or the rear segment
        jnt = m.joint(names.trunk_joint(k, kind))
        child = int(jnt.bodyid[0])
        parent = int(m.body_parentid[child])
        got = _measure(m, parent, child, m.jnt_pos[jnt.id], axis, rotational,
                       5.0 if rotational else 1.0)
        assert got == pytest.approx(_trunk_k(kind, rotation), rel=0.05), (k, got)


def test_category4_code_reading_stiffness():
    cfg = _cfg({"body": {"model": "segments", "category4": "code",
                         "link_rotation": "direct"}}, segments=3)
    m, _ = _free_model(cfg)
    jnt = m.joint(names.trunk_joint(0, "pitch"))
    child = int(jnt.bodyid[0])
    got = _measure(m, int(m.body_parentid[child]), child, m.jnt_pos[jnt.id], (0, 1, 0),
                   True, 5.0)
    assert got == pytest.approx(4 * 6000 + 2 * 1500 * 0.25, rel=0.05)


LEGS = {"hip": (1750, 8500), "knee": (4500, 7000)}


@pytest.mark.parametrize("part", list(LEGS))
@pytest.mark.parametrize("side", names.SIDES)
def test_leg_connection_stiffness_by_measurement(part, side):
    cfg = _cfg(segments=3).replace(physics={"hip_scale": 1.0, "knee_scale": 1.0})
    m, _ = _free_model(cfg)
    body = (names.hip if part == "hip" else names.knee)(1, side)
    child = m.body(body).id
    parent = int(m.body_parentid[child])
    lin, rot = LEGS[part]
    for axis in np.eye(3):
        assert _measure(m, parent, child, np.zeros(3), axis, False, 0.5) == \
            pytest.approx(lin, rel=0.05)
        assert _measure(m, parent, child, np.zeros(3), axis, True, 2.0) == \
            pytest.approx(rot, rel=0.05)


def test_rigid_model_keeps_its_hinge_legs():
    m, _ = model.build(resolve())
    assert m.nv == 6 + 11 * 3 + 48
    with pytest.raises(KeyError):
        m.joint(names.leg_dof(names.hip(0, "left"), "sx"))


# ---- element counts ------------------------------------------------------------------

@pytest.mark.parametrize("n", [3, 12, 20])
def test_segments_element_counts(n):
    m, lay = model.build(_cfg(segments=n))
    assert m.nbody == 1 + n + 4 * n
    assert m.njnt == 1 + 6 * (n - 1) + 2 * n * 12
    assert m.nv == 6 + 6 * (n - 1) + 2 * n * 12
    assert m.nu == 2 * (n - 1) + 4 * n and m.ntendon == 2 * (n - 1)
    assert m.nsensor == 2 * n + 2 * (n - 1) + 2 * n
    assert lay.foot_force.shape == (n, 2, 3)
    if n == 12:
        assert m.nv == 360                 # the original's reduced body (ORIGINAL.md)


def test_segments_rest_pose_like_rigid():
    """Same points, same feet, same muscle lengths at rest as the rigid body."""
    out = []
    for base in (None, SEGMENTS):
        m, lay = model.build(resolve(base))
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        out.append((d.geom_xpos[lay.foot_geom.ravel()].copy(),
                    d.sensordata[lay.muscle_length].copy()))
    np.testing.assert_allclose(out[0][0], out[1][0], atol=1e-12)
    np.testing.assert_allclose(out[1][1], 1.0)


# ---- behaviour -------------------------------------------------------------------------

EXTREMES = [dict(beta=0.0), dict(beta=3.1), dict(leg_length=1.0), dict(leg_length=8.75),
            dict(trunk_mass=0.06), dict(trunk_mass=3.78),
            dict(scenario="climb", incline=0.0, leg_length=1.5),
            dict(scenario="climb", incline=93.0, leg_length=1.5)]


@pytest.mark.parametrize("flat", EXTREMES, ids=lambda f: "-".join(f"{k}{v}" for k, v in
                                                                   f.items()))
def test_segments_stable_at_sweep_extremes(flat):
    cfgs = [_cfg(variant=v, duration=5.0, **flat) for v in ("A", "C", "A+C")]
    for r in sim.run_batch(cfgs, nthread=2, record="tail"):
        assert r.summary["status"] != "unstable", r.summary.get("reason")
        assert np.isfinite(r.summary["distance"])


@pytest.mark.parametrize("scenario", ["walk", "climb"])
def test_segments_deterministic(scenario):
    kw = dict(scenario=scenario, leg_length=1.5) if scenario == "climb" else {}
    cfg = _cfg(duration=2.0, seed=3, **kw)
    a, b = sim.run(cfg), sim.run(cfg)
    for key in a.timeseries:
        np.testing.assert_array_equal(a.timeseries[key], b.timeseries[key])
    assert a.summary["distance"] == b.summary["distance"]


def test_segments_climbing_contacts(pole_contacts):
    """On the pole the segments body's feet grip with friction 5 and the pole's solref;
    its trunk touches the pole frictionless."""
    cfg = _cfg(scenario="climb", incline=0.0, leg_length=1.5, duration=1.0)
    kinds = set()
    for c, foot, _ in pole_contacts(cfg)[1]:
        if foot:
            assert c.dim == 3 and c.friction[0] == 5.0
            assert tuple(c.solref) == (cfg.physics.pole_timeconst, cfg.physics.pole_dampratio)
            kinds.add("foot")
        else:
            assert c.dim == 1
            kinds.add("trunk")
    assert "foot" in kinds


def test_hold_force_changes_the_run_but_not_the_recorded_force_sign():
    cfg = resolve(duration=3.0)
    a = sim.run(cfg)
    b = sim.run(cfg.replace(controller={"hold_force": True}))
    assert a.summary["distance"] != b.summary["distance"]
    # the recorded foot force is the true one: zero whenever the foot is off the ground
    assert (b.timeseries["foot_force_left"] == 0).any()


def test_a_batch_does_not_mix_body_models():
    with pytest.raises(ValueError, match="body model"):
        sim.run_batch([resolve(duration=0.1), _cfg(duration=0.1)])


# ---- store keys ------------------------------------------------------------------------

def test_store_keys_differ_between_models_and_defaults_keep_old_keys():
    rigid = resolve()
    keys = {rigid.key(), _cfg().key(),
            _cfg({"body": {"model": "segments", "category4": "code"}}).key(),
            rigid.replace(controller={"hold_force": True}).key(),
            rigid.replace(body={"category4": "code"}).key()}
    assert len(keys) == 5
    # fields at their default stay out of the key: a store written before they existed
    # resumes (its keys were computed without them)
    d = rigid.to_dict()
    for sec, fields in config.ADDED_LATER.items():
        for f in fields:
            del d[sec][f]
    assert config.from_dict(d).key() == rigid.key()


def test_segments_key_carries_the_model_version(monkeypatch):
    cfg = _cfg()
    before = cfg.key()
    monkeypatch.setitem(config.MODEL_VERSIONS, "segments", config.MODEL_VERSIONS["segments"] + 1)
    assert cfg.key() != before
    assert resolve().key() == resolve().key()


def test_unknown_body_model_is_a_config_error():
    with pytest.raises(config.ConfigError, match="body.model"):
        resolve({"body": {"model": "mass_points"}})


def test_link_yaw_scale_scales_only_the_inter_segment_yaw_spring():
    base, soft = _cfg(), _cfg({"body": {"model": "segments"},
                               "physics": {"link_yaw_scale": 0.35}})
    (m0, _), (m1, _) = model.build(base), model.build(soft)
    for kind in ("slide", "sway", "heave", "roll", "pitch", "yaw"):
        j = names.trunk_joint(3, kind)
        k0, k1 = m0.jnt_stiffness[m0.joint(j).id], m1.jnt_stiffness[m1.joint(j).id]
        assert k1 == pytest.approx(k0 * (0.35 if kind == "yaw" else 1.0)), kind
    assert base.key() != soft.key()
