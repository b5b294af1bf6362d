"""Element names of the centipede model: one helper per element kind, used everywhere.

Segments are numbered tail (0) to head (N-1); connection k joins segments k and k+1
(the paper's k+1/2). Sides are "left" (+y when heading +x) and "right".
"""

SIDES = ("left", "right")
POINTS = ("front", "back", "left", "right", "top", "bottom")
TRUNK_JOINTS = ("slide", "yaw", "pitch", "roll")

ROOT_JOINT = "root"
FLOOR = "floor"
POLE = "pole"


def segment(i: int) -> str:
    """Body of trunk segment i."""
    return f"seg{i:02d}"


def point(i: int, where: str) -> str:
    """Site (and sphere geom) at one of the octahedron's points of segment i."""
    return f"seg{i:02d}_{where}"


def trunk_joint(k: int, kind: str) -> str:
    """Joint of connection k (between segments k and k+1): slide, yaw, pitch or roll."""
    return f"conn{k:02d}_{kind}"


def muscle(k: int, side: str) -> str:
    """Spatial tendon (the muscle's line) and its length sensor: connection k, one side."""
    return f"conn{k:02d}_{side}"


def muscle_drive(k: int, kind: str) -> str:
    """Actuator of connection k's muscle pair on its slide or yaw joint."""
    return f"conn{k:02d}_{kind}_drive"


def hip(i: int, side: str) -> str:
    """Upper-leg body, its yaw joint and servo, of segment i's leg on one side."""
    return f"seg{i:02d}_{side}_hip"


def knee(i: int, side: str) -> str:
    """Lower-leg body, its roll joint and servo."""
    return f"seg{i:02d}_{side}_knee"


def foot(i: int, side: str) -> str:
    """Foot sphere geom and its contact-force (or pressure) sensor."""
    return f"seg{i:02d}_{side}_foot"


def foot_zone(i: int, side: str) -> str:
    """The site around a foot whose contacts its pressure (touch) sensor sums."""
    return f"seg{i:02d}_{side}_foot_zone"


def point_sensor(i: int, where: str) -> str:
    """Position sensor of a segment point site."""
    return f"seg{i:02d}_{where}_pos"


SHEAR_JOINTS = ("sway", "heave")
"""The segments model's extra inter-segment slides: lateral (y) and vertical (z)."""

LEG_DOFS = ("sx", "sy", "sz", "rx", "ry", "rz")
"""Six-way leg connections (segments model): slides and rotations about the segment
frame's x, y, z. The hip's rz is its yaw joint hip(); the knee's rx is its roll knee()."""


def leg_dof(part: str, kind: str) -> str:
    """A passive direction of a six-way leg connection: part is hip(i, side) or
    knee(i, side), kind one of LEG_DOFS."""
    return f"{part}_{kind}"
