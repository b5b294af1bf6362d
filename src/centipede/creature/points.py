"""The ``mass_points`` body: every mass point its own body, every connection of the table
(:mod:`.table`) a six-way spring-damper, as the original built it.

Bodies. Per segment i the trunk points top, bottom, left and right; the front/back
points are shared (segment i's back is segment i-1's front, as the original's rigid weld
makes them): one body ``joint{i}`` (i = 0..N) of twice a trunk point's mass (the two
ends once). A trunk point weighs ``trunk_mass / 6``, so the trunk's mass scales like the
other models'; knee and foot ``leg_mass / 2`` each. Every point is a sphere of
``point_radius`` with a sphere's inertia.

Connections. The points and links form a graph with loops (236 links on 109 points for
12 segments). A spanning tree of it becomes MuJoCo's kinematic tree: each tree link is
its child's six degrees of freedom relative to its parent, three slides and a ball joint
at the child point, whose stiffness and damping are the link's linear and rotational
k/d. The remaining links close the loops as soft welds whose direct, mass-normalised
solref reproduces the link's static stiffness (:func:`calibrate_welds`). The tree holds
every active link, so that its moving target is a position actuator:

- the muscles (left-left and right-right between segments): the chain of left (right)
  points, rooted at the middle segment's left point; the link's axial slide carries no
  spring but a position actuator of kp = linear_k whose target is the link's length
  1 - c (``conn{k}_{side}_drive``);
- the legs (:mod:`.legs`, unchanged): each knee a child of its left/right point, each
  foot of its knee, with the hip-yaw and knee-roll servos.

The rest of the tree is shallow: each segment's top point and back (shared) point hang
from its left point, the bottom point from its right point; the middle segment's right
point hangs from its top point, which joins the two chains.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .. import names
from . import legs, table
from .common import CREATURE_GEOM, TRUNK_RGBA, damp

# a weld's impedance (solimp d, constant): its static stiffness is s / ((1 - d) A)
WELD_IMPEDANCE = 0.1
_SLIDES = (("x", (1, 0, 0)), ("y", (0, 1, 0)), ("z", (0, 0, 1)))


def body_name(i: int, where: str) -> str:
    """Body of one trunk point: segment i's top/bottom/left/right, or the shared
    front/back point (``where`` "back": segment i's back = segment i-1's front)."""
    if where == "front":
        i, where = i + 1, "back"
    return f"joint{i:02d}" if where == "back" else f"seg{i:02d}_{where}_pt"


@dataclass(frozen=True)
class Edge:
    """One link between two point bodies (names), its group and whether it is active."""

    a: str
    b: str
    group: str
    active: bool
    k: int                 # segment of point a
    side: str | None       # the muscle's side for the active trunk links


def trunk_edges(body) -> list[Edge]:
    """Every trunk link of the table (knees and feet excluded) between point bodies."""
    n = body.segments
    out = []
    for i in range(n):
        for link in table.links(body.category4):
            if "knee" in link.a or "foot" in link.a:
                continue
            j = i + link.span
            if j >= n:
                continue
            side = link.a if link.active else None
            out.append(Edge(body_name(i, link.a), body_name(j, link.b), link.group,
                            link.active, i, side))
    return out


def tree(body) -> tuple[str, dict[str, Edge]]:
    """The spanning tree: root body name and child -> the link to its parent (``a`` the
    parent)."""
    n, r = body.segments, body.segments // 2
    edges = trunk_edges(body)
    by = {frozenset((e.a, e.b)): e for e in edges}

    def link(parent, child):
        e = by[frozenset((parent, child))]
        return Edge(parent, child, e.group, e.active, e.k, e.side)

    root = body_name(r, "left")
    parent: dict[str, Edge] = {}
    for side in names.SIDES:                        # the muscle chains, from the middle
        for i in list(range(r + 1, n)) + list(range(r - 1, -1, -1)):
            toward = i - 1 if i > r else i + 1
            parent[body_name(i, side)] = link(body_name(toward, side), body_name(i, side))
    parent[body_name(r, "top")] = link(root, body_name(r, "top"))
    parent[body_name(r, "right")] = link(body_name(r, "top"), body_name(r, "right"))
    for i in range(n):
        if i != r:
            parent[body_name(i, "top")] = link(body_name(i, "left"), body_name(i, "top"))
        parent[body_name(i, "bottom")] = link(body_name(i, "right"), body_name(i, "bottom"))
        parent[body_name(i, "back")] = link(body_name(i, "left"), body_name(i, "back"))
    parent[body_name(n - 1, "front")] = link(body_name(n - 1, "left"),
                                             body_name(n - 1, "front"))
    return root, parent


def loops(body) -> list[Edge]:
    """The links not in the tree: each closes a loop as a soft weld."""
    _, parent = tree(body)
    in_tree = {frozenset((e.a, e.b)) for e in parent.values()}
    return [e for e in trunk_edges(body) if frozenset((e.a, e.b)) not in in_tree]


def positions(body) -> dict[str, np.ndarray]:
    """Every trunk point body's rest position in the creature frame."""
    off = table.trunk_offsets(body)
    z0 = body.height / 2 + body.point_radius
    out = {}
    for i in range(body.segments):
        c = np.array([i * body.pitch, 0.0, z0])
        for where in names.POINTS:
            out[body_name(i, where)] = c + off[where]
    return out


def build(spec: mujoco.MjSpec, cfg, place) -> mujoco.MjsBody:
    """Point bodies, tree joints, loop welds, legs and muscle drives; returns the root."""
    body, phys = cfg.body, cfg.physics
    n, rad = body.segments, body.point_radius
    pos = positions(body)
    root, parent = tree(body)
    solref = (phys.contact_timeconst, phys.contact_dampratio)
    solimp = (phys.contact_dmin, 0.95, 0.001, 0.5, 2.0)
    body_contact = dict(place.body_contact)
    body_contact.update(friction=(body.trunk_friction, 0.005, 0.0001), **CREATURE_GEOM)
    point_m = body.trunk_mass / 6

    children: dict[str, list[str]] = {}
    for child, e in parent.items():
        children.setdefault(e.a, []).append(child)

    # body name -> (segment, point): the shared points as their rear segment's "back"
    # (the head's front point as segment n)
    point_of = {body_name(i, w): (i, w) for i in range(n) for w in names.POINTS
                if w != "front"}
    point_of[body_name(n - 1, "front")] = (n, "back")

    def add(name: str, b: mujoco.MjsBody) -> None:
        i, where = point_of[name]
        shared = where == "back"
        mass = point_m * (2 if shared and 0 < i < n else 1)
        b.mass, b.explicitinertial = mass, True
        b.inertia = (0.4 * mass * rad * rad,) * 3
        if shared:
            # the shared point: segment i's back and segment i-1's front
            gname = names.point(i, "back") if i < n else names.point(n - 1, "front")
            if i < n:
                b.add_site(name=names.point(i, "back"), size=(0.05, 0, 0))
            if i > 0:
                b.add_site(name=names.point(i - 1, "front"), size=(0.05, 0, 0))
        else:
            gname = names.point(i, where)
            b.add_site(name=gname, size=(0.05, 0, 0))
        b.add_geom(name=gname, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(rad, 0, 0),
                   rgba=TRUNK_RGBA, solref=solref, solimp=solimp, **body_contact)
        if not shared and where in names.SIDES:
            sign = 1.0 if where == "left" else -1.0
            legs.build(spec, b, i, where, sign, body.leg_lengths[i], cfg, body_contact,
                       place.foot_contact, at=(0, 0, -body.height / 2))
        for c in sorted(children.get(name, ())):
            e = parent[c]
            cb = b.add_body(name=c, pos=tuple(pos[c] - pos[name]))
            _tree_joints(spec, cb, e, body, phys)
            add(c, cb)

    rb = spec.worldbody.add_body(name=root, pos=place.origin + place.rot @ pos[root],
                                 quat=place.quat)
    rb.add_freejoint(name=names.ROOT_JOINT)
    add(root, rb)
    for e in loops(body):
        rel = pos[e.b] - pos[e.a]
        eq = spec.add_equality(name=weld_name(e), type=mujoco.mjtEq.mjEQ_WELD,
                               objtype=mujoco.mjtObj.mjOBJ_BODY, name1=e.a, name2=e.b)
        eq.data = np.array([0, 0, 0, *rel, 1, 0, 0, 0, 1.0] + [0.0] * (eq.data.size - 11))
        eq.solimp = (WELD_IMPEDANCE, WELD_IMPEDANCE, 0.001, 0.5, 2.0)
        g = getattr(body, e.group)
        eq.solref = (-g.linear_k, -damp(g.linear_k, g.linear_d, phys))  # calibrated later
    return rb


def weld_name(e: Edge) -> str:
    return f"{e.a}__{e.b}"


def link_joint(child: str, kind: str) -> str:
    """A tree link's joint: its child's slide x/y/z or its ball."""
    return f"{child}_{kind}"


def _tree_joints(spec, cb, e: Edge, body, phys) -> None:
    g = getattr(body, e.group)
    for axis_name, axis in _SLIDES:
        muscle = e.active and axis_name == "x"
        k_ = 0.0 if muscle else g.linear_k
        cb.add_joint(name=link_joint(e.b, "s" + axis_name), type=mujoco.mjtJoint.mjJNT_SLIDE,
                     axis=axis, stiffness=k_,
                     damping=0.0 if muscle else damp(g.linear_k, g.linear_d, phys))
    cb.add_joint(name=link_joint(e.b, "ball"), type=mujoco.mjtJoint.mjJNT_BALL,
                 stiffness=g.rot_k, damping=damp(g.rot_k, g.rot_d, phys))
    if e.active:
        # the muscle: the link's axial spring, its target moved to length 1 - c
        a = spec.add_actuator(name=names.muscle_drive(e.k, e.side),
                              target=link_joint(e.b, "sx"), trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=g.linear_k, kv=damp(g.linear_k, g.linear_d, phys))
        a.ctrllimited = False
        if phys.muscle_force > 0:
            a.forcelimited = True
            a.forcerange = (-phys.muscle_force, phys.muscle_force)


def muscle_tendons(spec, cfg) -> None:
    """A spatial tendon per side between neighbouring left (right) points: the length
    the contraction detector reads."""
    from .common import MUSCLE_RGBA
    for k in range(cfg.body.segments - 1):
        for side in names.SIDES:
            t = spec.add_tendon(name=names.muscle(k, side), width=0.03, rgba=MUSCLE_RGBA)
            t.wrap_site(names.point(k, side))
            t.wrap_site(names.point(k + 1, side))


def relative_pose(data: mujoco.MjData, parent: int, child: int) -> tuple[np.ndarray, np.ndarray]:
    """Body ``child``'s pose in body ``parent``'s frame: (position (3), rotation vector
    (3)); what a connection's static deflection is measured in (tests, probes)."""
    rp = data.xmat[parent].reshape(3, 3)
    pos = rp.T @ (data.xpos[child] - data.xpos[parent])
    q, qp = np.zeros(4), np.zeros(4)
    mujoco.mju_mat2Quat(qp, data.xmat[parent])
    mujoco.mju_negQuat(qp, qp)
    mujoco.mju_mulQuat(q, qp, data.xquat[child])
    rv = np.zeros(3)
    mujoco.mju_quat2Vel(rv, q, 1.0)
    return pos, rv


def weld_rows(model: mujoco.MjModel, data: mujoco.MjData) -> dict[int, np.ndarray]:
    """Equality id -> its six constraint rows in ``data`` (after a forward pass)."""
    rows: dict[int, list[int]] = {}
    for r in range(data.nefc):
        if data.efc_type[r] == mujoco.mjtConstraint.mjCNSTR_EQUALITY:
            rows.setdefault(int(data.efc_id[r]), []).append(r)
    return {q: np.array(v) for q, v in rows.items()}


def weld_inverse_inertia(model: mujoco.MjModel, data: mujoco.MjData) -> dict[int, np.ndarray]:
    """Equality id -> the six rows' inverse inertia A* as MuJoCo's soft-constraint
    regulariser uses it (from ``efc_diagA`` after a forward pass): a weld row's static
    stiffness is s / ((1 - d) A*). Under the ``discrete`` integrator MuJoCo computes the
    diagonal in the effective metric M + hD + h^2 K and folds the row's own solref into
    it, diagA = d A* / (d + h b + h^2 s); A* itself does not depend on the solref."""
    h = model.opt.timestep
    discrete = model.opt.integrator == mujoco.mjtIntegrator.mjINT_DISCRETE
    out = {}
    for q, rows in weld_rows(model, data).items():
        s, b = -model.eq_solref[q]
        d = model.eq_solimp[q, 0]
        fold = (d + h * b + h * h * s) / d if discrete else 1.0
        out[q] = data.efc_diagA[rows] * fold
    return out


def weld_stiffness(model: mujoco.MjModel, data: mujoco.MjData) -> dict[int, np.ndarray]:
    """Equality id -> the static stiffness of its six directions (three forces, three
    torques about the body axes) at ``data``'s state, by MuJoCo's soft-constraint law:
    rows k = s / ((1 - d) A*); a rotation row is torquescale * (half the rotation angle),
    so its torque stiffness is torquescale^2 / 4 times the row's."""
    out = {}
    for q, a in weld_inverse_inertia(model, data).items():
        s = -model.eq_solref[q, 0]
        d = model.eq_solimp[q, 0]
        k = s / ((1 - d) * a)
        ts = model.eq_data[q, 10]
        k[3:] *= ts * ts / 4
        out[q] = k
    return out


def calibrate_welds(spec: mujoco.MjSpec, model: mujoco.MjModel, cfg) -> None:
    """Set each loop weld's solref and torquescale from the compiled model so that its
    static stiffness at rest is the link's (on average over the three axes; one solref
    cannot set them separately): s = K (1 - d) / mean(1 / A*), A* the rows' inverse
    inertia (weld_inverse_inertia) at the rest pose, damping b likewise from the
    link's damping; torquescale^2 / 4 = K_rot / (mean stiffness per unit of s of the
    rotation rows). The rotational damping follows the linear one's ratio."""
    body, phys = cfg.body, cfg.physics
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    inv = weld_inverse_inertia(model, data)
    one_minus_d = 1.0 - WELD_IMPEDANCE
    for e in loops(body):
        g = getattr(body, e.group)
        q = model.eq(weld_name(e)).id
        a = inv[q]
        lin = float(np.mean(1.0 / a[:3]))           # stiffness per unit s, times (1 - d)
        rot = float(np.mean(1.0 / a[3:]))
        eq = spec.equality(weld_name(e))
        kl, dl = g.linear_k, damp(g.linear_k, g.linear_d, phys)
        s = kl * one_minus_d / lin
        eq.solref = (-s, -dl * one_minus_d / lin)
        ts = np.sqrt(4 * g.rot_k * one_minus_d / (s * rot)) if g.rot_k > 0 else 0.0
        data_ = np.array(eq.data)
        data_[10] = ts
        eq.data = data_
