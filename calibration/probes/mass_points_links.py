"""Measure every connection of the ``mass_points`` body on the compiled model.

For each link (a tree joint set or a loop weld) all *other* springs are switched off in
the compiled model (joint stiffness 0, other welds inactive, muscle and leg servos
without gain; damping kept so the body comes to rest), gravity and contacts off; an
equal and opposite force (torque) pair is applied at the link's child point, and the
static relative deflection gives the link's stiffness along each axis. Tree links are
compared with the table; loop welds with MuJoCo's soft-constraint law as
``points.weld_stiffness`` reads it from the (isolated) model, which verifies that law;
then the law gives every weld's stiffness in the full 12-segment body at rest, compared
with the table per direction (one solref per weld sets the mean over the three axes).

    python calibration/probes/mass_points_links.py [--segments 4] [--category4 paper] \
        [--json calibration/probes/mass_points_links.json]

Output of the default run: mass_points_links.txt / .json next to this file.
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
    m = m.__copy__()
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


def stiffness(m, parent, child, axis, rotational, size, steps=3000, tol=1e-9):
    """size / static deflection of child relative to parent under a force (torque) pair
    at the child's origin along world ``axis``."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    pos0, rot0 = points.relative_pose(d, parent, child)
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
    pos, rot = points.relative_pose(d, parent, child)
    e_local = d.xmat[parent].reshape(3, 3).T @ e
    defl = np.dot(rot - rot0, e_local) if rotational else np.dot(pos - pos0, e_local)
    return size / defl, float(np.abs(d.qvel).max())


def measure_link(m, cfg, parent_name, child_name, weld=None):
    """Measured (linear k x/y/z, rotational k x/y/z) of one link, isolated, and for a
    weld what MuJoCo's soft-constraint law (points.weld_stiffness) predicts for the
    isolated model."""
    _, tree = points.tree(cfg.body)
    if weld is None:
        joints = [points.link_joint(child_name, k) for k in ("sx", "sy", "sz", "ball")]
        e = tree[child_name]
        acts = [f"conn{e.k:02d}_{e.side}_drive"] if e.active else []
        mi = isolate(m, keep_joints=joints, keep_actuators=acts)
    else:
        mi = isolate(m, keep_weld=weld)
    a, b = mi.body(parent_name).id, mi.body(child_name).id
    got = np.array([stiffness(mi, a, b, ax, False, 1.0)[0] for ax in np.eye(3)] +
                   [stiffness(mi, a, b, ax, True, 1.0)[0] for ax in np.eye(3)])
    law = None
    if weld is not None:
        d = mujoco.MjData(mi)
        mujoco.mj_forward(mi, d)
        law = points.weld_stiffness(mi, d)[mi.eq(weld).id]
    return got, law


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--segments", type=int, default=4,
                    help="body measured link by link (default 4)")
    ap.add_argument("--category4", default="paper")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    body = {"model": "mass_points", "category4": args.category4}
    cfg = resolve({"body": body}, segments=args.segments)
    m, _ = model.build(cfg)
    out = {"segments": args.segments, "category4": args.category4, "tree": [], "welds": []}
    _, tree = points.tree(cfg.body)
    for child, e in sorted(tree.items()):
        g = getattr(cfg.body, e.group)
        table = np.r_[[g.linear_k] * 3, [g.rot_k] * 3]
        got, _ = measure_link(m, cfg, e.a, child)
        out["tree"].append(dict(a=e.a, b=child, group=e.group, active=e.active,
                                measured_over_table=(got / table).tolist()))
    for e in points.loops(cfg.body):
        got, law = measure_link(m, cfg, e.a, e.b, weld=points.weld_name(e))
        out["welds"].append(dict(a=e.a, b=e.b, group=e.group,
                                 measured_over_law=(got / law).tolist()))
    # the full 12-segment body at rest: each weld's stiffness by the verified law
    full = resolve({"body": body})
    mf, _ = model.build(full)
    d = mujoco.MjData(mf)
    mujoco.mj_forward(mf, d)
    ks = points.weld_stiffness(mf, d)
    ratios = []
    for e in points.loops(full.body):
        g = getattr(full.body, e.group)
        ratios.append(ks[mf.eq(points.weld_name(e)).id] /
                      np.r_[[g.linear_k] * 3, [g.rot_k] * 3])
    ratios = np.array(ratios)
    out["full_body_welds_over_table"] = dict(
        n=len(ratios), min=ratios.min(axis=0).tolist(), max=ratios.max(axis=0).tolist(),
        mean_lin_axes=np.mean(ratios[:, :3], axis=1).tolist(),
        mean_rot_axes=np.mean(ratios[:, 3:], axis=1).tolist())

    t = np.array([r["measured_over_table"] for r in out["tree"]])
    w = np.array([r["measured_over_law"] for r in out["welds"]])
    print(f"{args.segments} segments, category4 {args.category4}")
    print(f"tree links ({len(t)}): measured / table, min {t.min():.4f} max {t.max():.4f}")
    print(f"loop welds ({len(w)}): measured / MuJoCo's law, min {w.min():.4f} "
          f"max {w.max():.4f}")
    fb = out["full_body_welds_over_table"]
    print(f"12-segment body, {fb['n']} welds at rest, law / table per direction "
          f"(x y z rx ry rz):")
    print("  min " + " ".join(f"{v:.3f}" for v in fb["min"]))
    print("  max " + " ".join(f"{v:.3f}" for v in fb["max"]))
    print(f"  mean over x/y/z: {min(fb['mean_lin_axes']):.4f}-{max(fb['mean_lin_axes']):.4f};"
          f" over rx/ry/rz: {min(fb['mean_rot_axes']):.4f}-{max(fb['mean_rot_axes']):.4f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
