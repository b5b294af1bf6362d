"""The body models: the connection table, every connection's stiffness measured on the
compiled model, element counts, stability at the sweeps' extremes, climbing contacts,
determinism and store keys."""

import mujoco
import numpy as np
import pytest

from centipede import config, model, names, resolve, sim
from centipede.creature import points, table

SEGMENTS = {"body": {"model": "segments"}}       # with its calibrated physics (the default)
POINTS = {"body": {"model": "mass_points"}}
RIGID = {"body": {"model": "rigid"}}
# the segments body with the table's physics (every scale 1 but the leg servos'), for the
# stiffness measurements against the table
TABLE = {"body": {"model": "segments"}, "physics": dict(config.TABLE_PHYSICS)}
COMPLIANT = {"segments": SEGMENTS, "mass_points": POINTS}
# the mass_points body costs ~5x the segments body per step: shorter behaviour runs
SECONDS = {"segments": 5.0, "mass_points": 3.0}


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

def _static(m, d, pairs, steps=600, until=0.0):
    """Relax to rest under xfrc_applied pairs [(body, force(3), torque(3), point(3))]
    (force applied at ``point``, world frame): ``steps`` steps, or fewer once every
    speed is below ``until``."""
    d.xfrc_applied[:] = 0
    mujoco.mj_forward(m, d)
    for _ in range(steps):
        if until and np.abs(d.qvel).max() < until and d.time > 0:
            break
        d.xfrc_applied[:] = 0
        for body, f, t, at in pairs:
            d.xfrc_applied[body, :3] += f
            d.xfrc_applied[body, 3:] += t + np.cross(at - d.xipos[body], f)
        mujoco.mj_step(m, d)
    # (an isolated link of the mass-point network: its unsprung neighbours creep, slowly)
    assert np.abs(d.qvel).max() < (1e-7 if not until else 1e-5)


def _measure(m, parent, child, anchor_local, direction, rotational, size, steps=600,
             until=0.0):
    """Stiffness of the parent-child connection along one world direction: an equal and
    opposite force (torque) pair at the anchor, the static relative deflection."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    pos0, rot0 = points.relative_pose(d, parent, child)
    rc = d.xmat[child].reshape(3, 3)
    at = d.xpos[child] + rc @ anchor_local
    e = np.asarray(direction, float)
    f, t = (np.zeros(3), size * e) if rotational else (size * e, np.zeros(3))
    _static(m, d, [(child, f, t, at), (parent, -f, -t, at)], steps, until)
    pos, rot = points.relative_pose(d, parent, child)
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
    cfg = _cfg(TABLE, segments=3).replace(physics={"hip_scale": 1.0, "knee_scale": 1.0})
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
    m, _ = model.build(resolve(RIGID))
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


@pytest.mark.parametrize("name", list(COMPLIANT))
def test_rest_pose_like_rigid(name):
    """Same points, same feet, same muscle lengths at rest as the rigid body."""
    out = []
    for base in (None, COMPLIANT[name]):
        m, lay = model.build(resolve(base))
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        out.append((d.geom_xpos[lay.foot_geom.ravel()].copy(),
                    d.sensordata[lay.muscle_length].copy()))
    np.testing.assert_allclose(out[0][0], out[1][0], atol=1e-12)
    np.testing.assert_allclose(out[1][1], 1.0)


# ---- mass_points: every connection by measurement -------------------------------------

def _isolated(m, joints=(), weld=None, actuators=()):
    """Copy of the compiled model in which only the named joints' springs, the named weld
    and actuators act (damping kept, so it comes to rest), without gravity or contacts:
    one link of the mass-point network on its own."""
    m = m.__copy__()
    keep = {m.joint(j).id for j in joints}
    for j in range(m.njnt):
        if j not in keep:
            m.jnt_stiffness[j] = 0.0
    m.eq_active0[:] = 0
    if weld is not None:
        m.eq_active0[m.eq(weld).id] = 1
    acts = {m.actuator(a).id for a in actuators}
    for a in range(m.nu):
        if a not in acts:
            m.actuator_gainprm[a, 0] = 0.0
            m.actuator_biasprm[a, 1] = 0.0
    m.opt.gravity[:] = 0.0
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return m


def _six(m, parent, child, size=1.0):
    """Static stiffness of the parent-child link along x, y, z and about x, y, z."""
    # the isolated network's other points float free: relax longer
    return np.array([_measure(m, parent, child, np.zeros(3), ax, rot, size, 4000, 1e-9)
                     for rot in (False, True) for ax in np.eye(3)])


def _tree_links(cfg):
    """One tree link of each kind (group, active): child -> Edge."""
    _, tree = points.tree(cfg.body)
    out = {}
    for child, e in sorted(tree.items()):
        out.setdefault((e.group, e.active), (child, e))
    return out


@pytest.mark.parametrize("reading", table.CATEGORY4)
def test_mass_points_tree_links_stiffness_by_measurement(reading):
    """Every kind of tree link (its child's three slides and ball joint, the muscle's
    axial slide a position actuator of kp = linear_k) holds the table's six values."""
    cfg = _cfg({"body": {"model": "mass_points", "category4": reading}}, segments=3)
    m, _ = _free_model(cfg)
    kinds = _tree_links(cfg)
    assert {g for g, _ in kinds} == {"body_internal", "body_active"} | \
        ({"body_passive"} if reading == "code" else set())
    for (group, active), (child, e) in kinds.items():
        acts = [names.muscle_drive(e.k, e.side)] if active else []
        mi = _isolated(m, [points.link_joint(child, k) for k in ("sx", "sy", "sz", "ball")],
                       actuators=acts)
        g = getattr(cfg.body, group)
        got = _six(mi, mi.body(e.a).id, mi.body(child).id)
        want = np.r_[[g.linear_k] * 3, [g.rot_k] * 3]
        np.testing.assert_allclose(got, want, rtol=0.05, err_msg=f"{group} {e.a}->{child}")


@pytest.mark.parametrize("part", list(LEGS))
def test_mass_points_leg_links_stiffness_by_measurement(part):
    """Knees and feet are the segments model's six-way children, here of the left/right
    point's body: the table's values in all six directions."""
    cfg = _cfg(POINTS, segments=3).replace(physics={"hip_scale": 1.0, "knee_scale": 1.0})
    m, _ = _free_model(cfg)
    child = m.body((names.hip if part == "hip" else names.knee)(1, "left")).id
    parent = int(m.body_parentid[child])
    leg = [j for j in range(m.njnt) if int(m.jnt_bodyid[j]) == child]
    mi = _isolated(m, [m.joint(j).name for j in leg],
                   actuators=[names.hip(1, "left") if part == "hip" else names.knee(1, "left")])
    lin, rot = LEGS[part]
    got = np.array([_measure(mi, parent, child, np.zeros(3), ax, r, 0.5 if not r else 2.0,
                             4000, 1e-9) for r in (False, True) for ax in np.eye(3)])
    np.testing.assert_allclose(got, np.r_[[lin] * 3, [rot] * 3], rtol=0.05)


def test_mass_points_weld_law_by_measurement():
    """A loop weld on its own: its static stiffness in all six directions is what
    points.weld_stiffness reads from MuJoCo's soft-constraint rows (s / ((1 - d) A*),
    rotations times torquescale^2 / 4), within 5 %: the law the calibration uses."""
    cfg = _cfg(POINTS, segments=3)
    m, _ = _free_model(cfg)
    seen = set()
    for e in points.loops(cfg.body):
        kind = (e.group, e.a.split("_")[1] if "_" in e.a else "shared",
                e.b.split("_")[1] if "_" in e.b else "shared")
        if kind in seen:
            continue
        seen.add(kind)
        mi = _isolated(m, weld=points.weld_name(e))
        d = mujoco.MjData(mi)
        mujoco.mj_forward(mi, d)
        law = points.weld_stiffness(mi, d)[mi.eq(points.weld_name(e)).id]
        got = _six(mi, mi.body(e.a).id, mi.body(e.b).id)
        np.testing.assert_allclose(got, law, rtol=0.05, err_msg=str(kind))
    assert len(seen) >= 5


def test_mass_points_welds_at_rest_hold_the_table_on_average():
    """In the full body at rest every loop weld's stiffness (by the law verified above)
    averages the table's value over the three axes (one solref per weld cannot set them
    separately), within 5 %, for forces and torques alike; per axis it deviates by less
    than 2x (the spread MuJoCo's effective metric gives the rows, see
    docs/body-models.md)."""
    cfg = _cfg(POINTS)
    m, _ = model.build(cfg)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    ks = points.weld_stiffness(m, d)
    loops = points.loops(cfg.body)
    assert len(ks) == len(loops) == 128
    for e in loops:
        g = getattr(cfg.body, e.group)
        r = ks[m.eq(points.weld_name(e)).id] / np.r_[[g.linear_k] * 3, [g.rot_k] * 3]
        assert r[:3].mean() == pytest.approx(1.0, rel=0.05), e
        assert r[3:].mean() == pytest.approx(1.0, rel=0.05), e
        assert (r > 0.5).all() and (r < 2.0).all(), (e, r)


@pytest.mark.parametrize("n", [3, 12, 20])
def test_mass_points_element_counts(n):
    """Every mass point a body (the front/back points shared), every tree link six DoF
    (three slides, a ball), every other link a weld."""
    m, lay = model.build(_cfg(POINTS, segments=n))
    points_n = 4 * n + (n + 1)
    assert m.nbody == 1 + points_n + 4 * n
    assert m.njnt == 1 + 4 * (points_n - 1) + 2 * n * 12
    assert m.nv == 6 + 6 * (points_n - 1) + 2 * n * 12
    assert m.neq == (12 * n + 4 * (n - 1)) - (points_n - 1)
    assert (m.eq_type == mujoco.mjtEq.mjEQ_WELD).all()
    assert m.nu == 2 * (n - 1) + 4 * n and m.ntendon == 2 * (n - 1)
    assert m.nsensor == 2 * n + 2 * (n - 1) + 2 * n
    assert np.allclose(m.geom_size[m.geom_type == mujoco.mjtGeom.mjGEOM_SPHERE, 0], 0.15)
    assert lay.foot_force.shape == (n, 2, 3)
    if n == 12:
        assert (m.nbody, m.nv, m.neq) == (110, 654, 128)    # the feasibility probe's body


def test_mass_points_masses_scale_with_the_trunk():
    for trunk in (0.06, 0.3, 3.78):
        m, _ = model.build(_cfg(POINTS, trunk_mass=trunk))
        pt = m.body(points.body_name(5, "top")).id
        shared = m.body(points.body_name(5, "back")).id
        end = m.body(points.body_name(0, "back")).id
        knee = m.body(names.hip(5, "left")).id
        assert m.body_mass[pt] == pytest.approx(trunk / 6)
        assert m.body_mass[shared] == pytest.approx(2 * trunk / 6)
        assert m.body_mass[end] == pytest.approx(trunk / 6)
        assert m.body_mass[knee] == pytest.approx(0.05)
        legs = 12 * 2 * 0.1
        assert m.body_mass[1:].sum() == pytest.approx(12 * trunk + legs)


def test_mass_points_muscle_drive_moves_the_links_target():
    """The one actuate path drives the per-side links: a left target length of 0.9
    shortens the left link (right one at rest length stays longer)."""
    cfg = _cfg(POINTS, segments=4)
    m, lay = _free_model(cfg)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    ix = sim.pack_indices(lay)
    geo = sim.geometry([cfg], lay)
    muscle = np.ones((1, 3, 2))
    muscle[0, :, 0] = 0.9
    ctrl = np.zeros((1, m.nu))
    sim.actuate(ctrl, muscle, np.zeros((1, 4, 2)), np.zeros((1, 4, 2)), geo, ix)
    d.ctrl[:] = ctrl[0]
    for _ in range(200):
        mujoco.mj_step(m, d)
    length = d.sensordata[lay.muscle_length]
    # the whole network resists (back/belly links, the octahedra): ~1 % of the 10 %
    assert (length[:, 0] < 0.995).all() and (length[:, 0] < length[:, 1] - 0.002).all()
    # the drive alone, with the link's own springs only, reaches the target length
    k = 1
    e = points.tree(cfg.body)[1][points.body_name(k + 1, "left") if k >= 2 else
                                 points.body_name(k, "left")]
    mi = _isolated(m, [points.link_joint(e.b, j) for j in ("sx", "sy", "sz", "ball")],
                   actuators=[names.muscle_drive(k, "left")])
    di = mujoco.MjData(mi)
    di.ctrl[:] = ctrl[0]
    for _ in range(400):
        mujoco.mj_step(mi, di)
    assert di.sensordata[lay.muscle_length[k, 0]] == pytest.approx(0.9, abs=1e-6)


# ---- behaviour -------------------------------------------------------------------------

EXTREMES = [dict(beta=0.0), dict(beta=3.1), dict(leg_length=1.0), dict(leg_length=8.75),
            dict(trunk_mass=0.06), dict(trunk_mass=3.78),
            dict(scenario="climb", incline=0.0, leg_length=1.5),
            dict(scenario="climb", incline=93.0, leg_length=1.5)]


@pytest.mark.parametrize("name", list(COMPLIANT))
@pytest.mark.parametrize("flat", EXTREMES, ids=lambda f: "-".join(f"{k}{v}" for k, v in
                                                                   f.items()))
def test_stable_at_sweep_extremes(flat, name):
    cfgs = [_cfg(COMPLIANT[name], variant=v, duration=SECONDS[name], **flat)
            for v in ("A", "C", "A+C")]
    for r in sim.run_batch(cfgs, nthread=2, record="tail"):
        assert r.summary["status"] != "unstable", r.summary.get("reason")
        assert np.isfinite(r.summary["distance"])


@pytest.mark.parametrize("name", list(COMPLIANT))
@pytest.mark.parametrize("scenario", ["walk", "climb"])
def test_deterministic(scenario, name):
    kw = dict(scenario=scenario, leg_length=1.5) if scenario == "climb" else {}
    cfg = _cfg(COMPLIANT[name], duration=2.0, seed=3, **kw)
    a, b = sim.run(cfg), sim.run(cfg)
    for key in a.timeseries:
        np.testing.assert_array_equal(a.timeseries[key], b.timeseries[key])
    assert a.summary["distance"] == b.summary["distance"]


@pytest.mark.parametrize("name", list(COMPLIANT))
def test_climbing_contacts(pole_contacts, name):
    """On the pole the compliant bodies' feet grip with friction 5 and the pole's solref;
    their trunk touches the pole frictionless."""
    cfg = _cfg(COMPLIANT[name], scenario="climb", incline=0.0, leg_length=1.5, duration=1.0)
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


@pytest.mark.parametrize("body_model", ["segments", "rigid"])
def test_foot_pressure_sensor_reads_the_normal_force_alone(body_model):
    """body.foot_sensor "pressure": each foot's N is the sum of its contacts' normal
    forces (mj_contactForce's first component), against the net force's magnitude of
    "contact"; the store keys differ (the default keeps its key: ADDED_LATER's test).""" 
    cfg = resolve({"body": {"model": body_model, "foot_sensor": "pressure"}})
    m, lay = model.build(cfg)
    d = mujoco.MjData(m)
    d.ctrl[lay.hip_ctrl.ravel()] = 0.3          # press and drag the feet a little
    for _ in range(40):
        mujoco.mj_step(m, d)
    feet = {int(g): (i, s) for (i, s), g in np.ndenumerate(lay.foot_geom)}
    normal, total = np.zeros(lay.foot_geom.shape), np.zeros(lay.foot_geom.shape + (3,))
    f = np.zeros(6)
    for c in range(d.ncon):
        con = d.contact[c]
        for g in (con.geom1, con.geom2):
            if g in feet:
                mujoco.mj_contactForce(m, d, c, f)
                normal[feet[g]] += f[0]
                total[feet[g]] += con.frame.reshape(3, 3).T @ f[:3]
    read = np.linalg.norm(lay.foot_forces(d.sensordata), axis=-1)
    assert (normal > 0).sum() >= 4
    np.testing.assert_allclose(read, normal, rtol=1e-6, atol=1e-9)
    # friction makes the net force larger than the normal force where a foot drags
    assert (np.linalg.norm(total, axis=-1) > 1.01 * normal).any()
    assert cfg.key() != resolve({"body": {"model": body_model}}).key()


def test_a_batch_does_not_mix_body_models():
    with pytest.raises(ValueError, match="body model"):
        sim.run_batch([resolve(RIGID, duration=0.1), _cfg(duration=0.1)])


# ---- store keys ------------------------------------------------------------------------

def test_store_keys_differ_between_models_and_defaults_keep_old_keys():
    rigid = resolve(RIGID)
    keys = {_cfg(TABLE).key(), rigid.key(), _cfg().key(),
            _cfg({"body": {"model": "segments", "category4": "code"}}).key(),
            rigid.replace(controller={"hold_force": True}).key(),
            rigid.replace(body={"category4": "code"}).key(), _cfg(POINTS).key(),
            _cfg({"body": {"model": "mass_points", "category4": "code"}}).key()}
    assert len(keys) == 8
    # fields at the value runs had before they existed stay out of the key: a store
    # written before them resumes (its keys were computed without them), and its stored
    # configs, which lack them, load as what they were (a config without body.model is
    # a rigid run)
    d = rigid.to_dict()
    for sec, fields in config.ADDED_LATER.items():
        for f in fields:
            del d[sec][f]
    assert config.from_stored(d).key() == rigid.key()
    assert config.from_stored(d).body.model == "rigid"


def test_each_body_model_brings_its_calibrated_physics():
    seg, rigid = resolve(), resolve(RIGID)
    assert seg.body.model == "segments" and rigid.body.model == "rigid"
    for name, value in config.MODEL_PHYSICS["segments"].items():
        assert getattr(seg.physics, name) == value
        assert getattr(rigid.physics, name) == config.TABLE_PHYSICS[name]
    # the saved config is the resolved one: it loads back to the same run
    assert config.from_dict(seg.to_dict()).key() == seg.key()
    # a new model takes its own defaults; a physics value the config set stays
    assert seg.replace(body={"model": "rigid"}).key() == rigid.key()
    assert rigid.replace(body={"model": "segments"}).key() == seg.key()
    given = resolve({"body": {"model": "rigid"}, "physics": {"hip_scale": 2.0}})
    assert given.replace(body={"model": "segments"}).physics.hip_scale == 2.0
    assert given.replace(body={"model": "segments"}).physics.knee_scale == \
        config.MODEL_PHYSICS["segments"]["knee_scale"]


@pytest.mark.parametrize("name", list(COMPLIANT))
def test_key_carries_the_model_version(monkeypatch, name):
    cfg = _cfg(COMPLIANT[name])
    before = cfg.key()
    monkeypatch.setitem(config.MODEL_VERSIONS, name, config.MODEL_VERSIONS[name] + 1)
    assert cfg.key() != before
    assert resolve().key() == resolve().key()


def test_unknown_body_model_is_a_config_error():
    with pytest.raises(config.ConfigError, match="body.model"):
        resolve({"body": {"model": "springs"}})


def test_link_yaw_scale_scales_only_the_inter_segment_yaw_spring():
    base = _cfg(TABLE)
    soft = base.replace(physics={"link_yaw_scale": 0.35})
    (m0, _), (m1, _) = model.build(base), model.build(soft)
    for kind in ("slide", "sway", "heave", "roll", "pitch", "yaw"):
        j = names.trunk_joint(3, kind)
        k0, k1 = m0.jnt_stiffness[m0.joint(j).id], m1.jnt_stiffness[m1.joint(j).id]
        assert k1 == pytest.approx(k0 * (0.35 if kind == "yaw" else 1.0)), kind
    assert base.key() != soft.key()


def test_link_slide_scale_scales_only_the_passive_axial_spring():
    """physics.link_slide_scale: the passive links' axial spring and damper between
    segments follow it; the other five directions and the muscles' drives do not, and a
    config at the default keeps the key its runs had before the field existed."""
    base = _cfg(TABLE)
    soft = base.replace(physics={"link_slide_scale": 0.4})
    (m0, _), (m1, _) = model.build(base), model.build(soft)
    for kind in ("slide", "sway", "heave", "roll", "pitch", "yaw"):
        j0, j1 = m0.joint(names.trunk_joint(3, kind)), m1.joint(names.trunk_joint(3, kind))
        f = 0.4 if kind == "slide" else 1.0
        assert m1.jnt_stiffness[j1.id] == pytest.approx(m0.jnt_stiffness[j0.id] * f), kind
        assert m1.dof_damping[j1.dofadr[0]] == pytest.approx(
            m0.dof_damping[j0.dofadr[0]] * f), kind
    for kind in ("slide", "yaw"):
        a = names.muscle_drive(3, kind)
        assert m1.actuator(a).gainprm[0] == m0.actuator(a).gainprm[0]
    assert base.key() != soft.key()
    d = base.to_dict()
    del d["physics"]["link_slide_scale"]
    assert config.from_dict(d).key() == base.key()
    with pytest.raises(config.ConfigError, match="physics.link_slide_scale"):
        base.replace(physics={"link_slide_scale": 0})


@pytest.mark.parametrize("part", list(LEGS))
def test_leg_rot_scale_scales_the_passive_leg_rotations_by_measurement(part):
    """physics.leg_rot_scale: the knee's and foot's two passive rotations follow it, the
    servoed one (hip yaw about z, knee roll about x) and the slides do not."""
    cfg = _cfg(segments=3).replace(physics={"hip_scale": 1.0, "knee_scale": 1.0,
                                            "leg_rot_scale": 0.4})
    m, _ = _free_model(cfg)
    child = m.body((names.hip if part == "hip" else names.knee)(1, "left")).id
    parent = int(m.body_parentid[child])
    lin, rot = LEGS[part]
    servo_axis = 2 if part == "hip" else 0
    for i, axis in enumerate(np.eye(3)):
        assert _measure(m, parent, child, np.zeros(3), axis, False, 0.5) == \
            pytest.approx(lin, rel=0.05)
        want = rot if i == servo_axis else 0.4 * rot
        assert _measure(m, parent, child, np.zeros(3), axis, True, 2.0) == \
            pytest.approx(want, rel=0.05), i
    assert cfg.key() != _cfg(segments=3).replace(
        physics={"hip_scale": 1.0, "knee_scale": 1.0}).key()
