"""What the creature's builders share: geom classes, colours, the damping floor."""

from __future__ import annotations

CREATURE_GEOM = dict(contype=1, conaffinity=0)  # collides with the world, never itself
VISUAL_GEOM = dict(contype=0, conaffinity=0, group=2)

TRUNK_RGBA = (0.80, 0.45, 0.20, 1.0)
LEG_RGBA = (0.35, 0.22, 0.12, 1.0)
FOOT_RGBA = (0.15, 0.15, 0.15, 1.0)
MUSCLE_RGBA = (0.85, 0.25, 0.45, 1.0)

MODELS = ("rigid", "segments", "mass_points")


def damp(k: float, d: float, phys) -> float:
    """Damping raised to the stability floor k * damping_time (see Physics)."""
    return max(d, k * phys.damping_time)
