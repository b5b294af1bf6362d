"""Measure every connection of the ``mass_points`` body on the compiled model.

For each link (a tree joint set or a loop weld) all *other* springs are switched off in
the compiled model (joint stiffness 0, other welds inactive, muscle and leg servos
without gain; damping kept so the body comes to rest), gravity and contacts off; an
equal and opposite force (torque) pair is applied at the link's child point, and the
static relative deflection gives the link's stiffness along each axis. Printed per link
kind: the table's k and the measured k (linear x/y/z, rotational x/y/z).

    python calibration/probes/mass_points_links.py [--segments 4] [--category4 paper]
        [--json calibration/probes/mass_points_links.json]

Used to choose the loop closure (soft welds with direct solref s = K (1 - d) A and
torquescale for the rotational part, A = the two bodies' body_invweight0).
"""

from __future__ import annotations

import argparse
import json
import sys

import mujoco
import numpy as np

from centipede import model, resolve
from centipede.creature import points


def isolate(m: mujoco.MjModel, keep_joints=(), keep_weld=None, keep_actuators=()):
    """Copy of m with only the named joints' springs, weld and actuators acting."""
    m = mujoco.MjModel.from_xml_string("<mujoco/>") if False else m.__copy__()
    keep_j = {m.joint(j).id for j in keep_joints}
    for j in range(m.njnt):
        if j not in keep_j:
            m.jnt_stiffness[j] = 0.0
    for e in range(m.neq):
        m.eq_active0[e] = 1 if (keep_weld is not None and m.eq(keep_weld).id == e) else 0
    keep_a = {m.actuator(a).id for a in keep_actuators}
    for a in range(m.nu):
        if a not in keep_a:
            m.actuator_gainprm[a, 0] = 0.0
            m.actuator_biasprm[a, 1] = 0.0
    m.opt.gravity[:] = 0.0
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return m


def relative(d, parent, child):
    rp = d.xmat[parent].reshape(3, 3)
    pos = rp.T @ (d.xpos[child] - d.xpos[parent])
    q, qp = np.zeros(4), np.zeros(4)
    mujoco.mju_mat2Quat(qp, d.xmat[parent])
    mujoco.mju_negQuat(qp, qp)
    mujoco.mju_mulQuat(q, qp, d.xquat[child])
    rv = np.zeros(3)
    mujoco.mju_quat2Vel(rv, q, 1.0)
    return pos, rv


def stiffness(m, parent, child, axis, rotational, size, steps=3000, tol=1e-9):
    """size / static deflection of child relative to parent under a force (torque) pair
    at the child's origin along world ``axis``."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    pos0, rot0 = relative(d, parent, child)
    e = np.asarray(axis, float)
    for _ in range(steps):
        d.xfrc_applied[:] = 0
        at = d.xpos[child].copy()
        f, t = (np.zeros(3), size * e) if rotational else (size * e, np.zeros(3))
        d.xfrc_applied[child, :3] += f
        d.xfrc_applied[child, 3:] += t + np.cross(at - d.xipos[child], f)
        d.xfrc_applied[parent, :3] -= f
        d.xfrc_applied[parent, 3:] -= t + np.cross(at - d.xipos[parent], f)
        mujoco.mj_step(m, d)
        if np.abs(d.qvel).max() < tol:
            break
    pos, rot = relative(d, parent, child)
    e_local = d.xmat[parent].reshape(3, 3).T @ e
    defl = np.dot(rot - rot0, e_local) if rotational else np.dot(pos - pos0, e_local)
    return size / defl, float(np.abs(d.qvel).max())


def measure_link(m, cfg, parent_name, child_name, weld=None):
    """Measured (linear k x/y/z, rotational k x/y/z) of one link."""
    _, tree = points.tree(cfg.body)
    if weld is None:
        kinds = ("sx", "sy", "sz", "ball")
        joints = [points.link_joint(child_name, k) for k in kinds]
        acts = []
        e = tree[child_name]
        if e.active:
            acts = [f"conn{e.k:02d}_{e.side}_drive"]
        mi = isolate(m, keep_joints=joints, keep_actuators=acts)
    else:
        mi = isolate(m, keep_weld=weld)
    a, b = mi.body(parent_name).id, mi.body(child_name).id
    lin = [stiffness(mi, a, b, ax, False, 1.0)[0] for ax in np.eye(3)]
    rot = [stiffness(mi, a, b, ax, True, 1.0)[0] for ax in np.eye(3)]
    return lin, rot


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--segments", type=int, default=4)
    ap.add_argument("--category4", default="paper")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    cfg = resolve({"body": {"model": "mass_points", "category4": args.category4}},
                  segments=args.segments)
    m, _ = model.build(cfg)
    rows = []
    _, tree = points.tree(cfg.body)
    seen = set()
    for child, e in sorted(tree.items()):
        key = ("tree", e.group, e.active)
        if key in seen:
            continue
        seen.add(key)
        lin, rot = measure_link(m, cfg, e.a, child)
        rows.append(dict(kind="tree", group=e.group, active=e.active, a=e.a, b=child,
                         lin=lin, rot=rot))
    for e in points.loops(cfg.body):
        key = ("weld", e.group, e.a.split("_")[-2:][0] if "_" in e.a else "j",
               e.b.split("_")[-2:][0] if "_" in e.b else "j")
        if key in seen:
            continue
        seen.add(key)
        lin, rot = measure_link(m, cfg, e.a, e.b, weld=points.weld_name(e))
        rows.append(dict(kind="weld", group=e.group, active=e.active, a=e.a, b=e.b,
                         lin=lin, rot=rot))
    for r in rows:
        g = getattr(cfg.body, r["group"])
        r["table"] = [g.linear_k, g.rot_k]
        r["lin_ratio"] = [x / g.linear_k for x in r["lin"]]
        r["rot_ratio"] = [x / g.rot_k if g.rot_k else float("nan") for x in r["rot"]]
        print(f"{r['kind']:5s} {r['group']:14s} {r['a']:>16s} -> {r['b']:16s} "
              f"lin/table {np.round(r['lin_ratio'], 4)}  rot/table "
              f"{np.round(r['rot_ratio'], 4)}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(segments=args.segments, category4=args.category4, links=rows),
                      fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
