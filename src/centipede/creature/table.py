"""The creature's point set and connection table: which two points each spring joins,
its group (one of ``Body``'s five connection fields, SPEC §2's categories) and whether its
target moves (active). The builders in :mod:`centipede.creature` turn this table into MJCF;
nothing about the springs' values is written anywhere else.

Points are named per segment: the octahedron's six trunk points (``names.POINTS``) and,
per side, ``<side>_knee`` and ``<side>_foot``. A link's ``span`` is 0 when both points are
in the same segment and 1 when ``b`` is in the next segment (towards the head).

``body.category4`` chooses between the two readings of the original (see
docs/body-models.md): "paper" gives the back/belly links between segments (top-top,
bottom-bottom) the paper's category-4 values (``body_passive``) and counts the ring inside
a segment (top/bottom - left/right) as internal; "code" gives the back/belly links the
active group's values (without a moving target) and the ring ``body_passive``, as the
original's committed code does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import names

CATEGORY4 = ("paper", "code")


@dataclass(frozen=True)
class Link:
    """One six-way spring: points ``a`` (this segment) and ``b`` (segment + span)."""

    a: str
    b: str
    span: int
    group: str
    active: bool = False


def links(category4: str = "paper") -> tuple[Link, ...]:
    """The connection table of one segment (and its links to the next), tail to head."""
    if category4 not in CATEGORY4:
        raise ValueError(f"category4 must be one of {CATEGORY4}")
    ring = "body_internal" if category4 == "paper" else "body_passive"
    back_belly = "body_passive" if category4 == "paper" else "body_active"
    out = []
    for side in names.SIDES:
        out.append(Link(f"{side}_foot", f"{side}_knee", 0, "foot_knee", True))
        out.append(Link(f"{side}_knee", side, 0, "knee_trunk", True))
    for end in ("front", "back"):
        for p in ("top", "bottom", "left", "right"):
            out.append(Link(end, p, 0, "body_internal"))
    for v in ("top", "bottom"):
        for s in names.SIDES:
            out.append(Link(v, s, 0, ring))
    for v in ("top", "bottom"):
        out.append(Link(v, v, 1, back_belly))
    for s in names.SIDES:
        out.append(Link(s, s, 1, "body_active", True))
    return tuple(out)


def group_of(category4: str, a: str, b: str, span: int) -> str:
    """The group of the link between points a and b (span as in :class:`Link`)."""
    for link in links(category4):
        if (link.a, link.b, link.span) in ((a, b, span), (b, a, span)):
            return link.group
    raise KeyError(f"no link {a}-{b} (span {span})")


def trunk_offsets(body) -> dict[str, np.ndarray]:
    """Each trunk point's position in its segment's frame."""
    w, h, p = body.width, body.height, body.pitch
    return {"front": np.array([p / 2, 0, 0]), "back": np.array([-p / 2, 0, 0]),
            "left": np.array([0, w / 2, 0]), "right": np.array([0, -w / 2, 0]),
            "top": np.array([0, 0, h / 2]), "bottom": np.array([0, 0, -h / 2])}


@dataclass(frozen=True)
class Springs:
    """What the links between segments i and i+1 add up to at their common anchor (the
    point the two segments share, the links' midpoint), in the joint frame (x along the
    body axis). ``joint_k``, ``joint_d`` (6,): the passive springs of the slides x, y, z
    and the rotations about x (roll), y (pitch), z (yaw); ``muscle_k``, ``muscle_d`` (2,):
    the active links' axial slide and yaw, where their moving target acts."""

    joint_k: np.ndarray
    joint_d: np.ndarray
    muscle_k: np.ndarray
    muscle_d: np.ndarray


def point_hold(body, point: str) -> tuple[float, float]:
    """How firmly a trunk point's orientation is held to its octahedron: the summed
    rotational k and d of the point's links inside its segment."""
    k = d = 0.0
    for link in links(body.category4):
        if link.span == 0 and point in (link.a, link.b) and \
                {link.a, link.b} <= set(names.POINTS):
            g = getattr(body, link.group)
            k, d = k + g.rot_k, d + g.rot_d
    return k, d


def _series(*values: float) -> float:
    return 0.0 if min(values) <= 0 else 1.0 / sum(1.0 / v for v in values)


def link_rotation(body, link: Link) -> tuple[float, float]:
    """Rotational k, d an inter-segment link adds to each rotation of the connection.

    A link's rotational spring turns its two points' orientations towards each other;
    with ``body.link_rotation`` "series" each point's orientation is itself held to its
    octahedron only by its in-segment links' rotational springs (point_hold), so the
    three act in series; "direct" counts the link's spring as if its points turned with
    their segments."""
    g = getattr(body, link.group)
    if body.link_rotation == "direct":
        return g.rot_k, g.rot_d
    ka, da = point_hold(body, link.a)
    kb, db = point_hold(body, link.b)
    return _series(ka, g.rot_k, kb), _series(da, g.rot_d, db)


def inter_segment(body) -> Springs:
    """Sum the links between neighbouring segments onto the anchor's six directions.

    Each link is a spring of its group's linear k on all three axes and a rotational
    spring (link_rotation) on all three rotations. A link at lateral offset y and
    vertical offset z adds k_lin to each slide, k_lin (y^2 + z^2) to the roll (its y/z
    springs' lever), k_lin z^2 to the pitch and k_lin y^2 to the yaw (its x spring's
    lever). The links run along the body axis through the anchor's plane, so to first
    order the directions decouple. An active link's x spring (and so its yaw lever) is
    the muscle: its target length moves.
    """
    off = trunk_offsets(body)
    jk, jd, mk, md = np.zeros(6), np.zeros(6), np.zeros(2), np.zeros(2)
    for link in links(body.category4):
        if link.span != 1:
            continue
        g = getattr(body, link.group)
        rk, rd = link_rotation(body, link)
        _, y, z = off[link.a]
        for j, m, lin, rot in ((jk, mk, g.linear_k, rk), (jd, md, g.linear_d, rd)):
            axial = np.array([lin, lin * y * y])          # x slide, yaw lever
            j[1:3] += lin
            j[3:5] += rot + lin * np.array([y * y + z * z, z * z])
            j[5] += rot
            if link.active:
                m += axial
            else:
                j[[0, 5]] += axial
    return Springs(jk, jd, mk, md)
