"""Validated, frozen run configuration: body, controller, scenario, simulation, physics.

Every parameter of SPEC §2-4 lives here with its default and unit. Lengths and masses are
in the paper's (Unity) units, angles in degrees, times in seconds. Each dataclass validates
on construction and raises :class:`ConfigError` naming the dotted field and its allowed
range, so that the CLI can print one line and exit 2.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

from .errors import ConfigError
from .names import TRUNK_JOINTS

VARIANTS = ("A", "C", "A+C")
SCENARIOS = ("walk", "climb")
START_POSES = ("auto", "folded", "unfolded")
INTEGRATORS = ("discrete", "implicitfast", "implicit", "euler")
SOLVERS = ("Newton", "CG", "PGS")
CONES = ("elliptic", "pyramidal")
BODY_MODELS = ("rigid", "segments", "mass_points")
FOOT_SENSORS = ("contact", "pressure")
# version of the physics code that builds and steps each body model: part of a run's key
# (RunConfig.key) for every model but "rigid" (whose stored runs predate it), so runs of
# different bodies or code never mix in one store; bump it when a model's physics changes
MODEL_VERSIONS = {"segments": 1, "mass_points": 1}
# the physics each body model is calibrated with: the defaults of these Physics fields
# (None there) per body model. rigid and mass_points keep the table's calibration
# (TABLE_PHYSICS, docs/calibration.md: every model's defaults until the segments body had
# its own); segments has its own (docs/body-models.md, "Calibrating the segments body":
# trial 15 of calibration/studies/segments-legs)
TABLE_PHYSICS = {"hip_scale": 0.6, "knee_scale": 0.3, "contact_timeconst": 0.04,
                 "contact_dampratio": 1.0, "damping_time": 0.05, "link_yaw_scale": 1.0,
                 "leg_rot_scale": 1.0}
MODEL_FIELDS = tuple(TABLE_PHYSICS)          # the Physics fields whose default is the model's
MODEL_PHYSICS = {
    "rigid": TABLE_PHYSICS,
    "mass_points": TABLE_PHYSICS,
    "segments": {"hip_scale": 1.4276, "knee_scale": 0.1728, "contact_timeconst": 0.06293,
                 "contact_dampratio": 2.311, "damping_time": 0.06245,
                 "link_yaw_scale": 0.9665, "leg_rot_scale": 0.1193},
}


def _num(name: str, value: Any, lo: float | None = None, hi: float | None = None, *,
         lo_open: bool = False, integer: bool = False) -> float | int:
    """Check that ``value`` is a finite number in the range; return it as float or int."""
    want = _describe(lo, hi, lo_open, integer)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(name, f"must be {want}, got {value!r}")
    if not math.isfinite(value) or (integer and not float(value).is_integer()):
        raise ConfigError(name, f"must be {want}, got {value!r}")
    if (lo is not None and (value < lo or (lo_open and value == lo))) or \
            (hi is not None and value > hi):
        raise ConfigError(name, f"must be {want}, got {value!r}")
    return int(value) if integer else float(value)


def _describe(lo, hi, lo_open, integer) -> str:
    kind = "an integer" if integer else "a number"
    if lo is not None and hi is not None:
        return f"{kind} in {'(' if lo_open else '['}{lo:g}, {hi:g}]"
    if lo is not None:
        return f"{kind} {'>' if lo_open else '>='} {lo:g}"
    return kind


def _choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ConfigError(name, f"must be one of {', '.join(allowed)}; got {value!r}")
    return value


def _set(obj, name, value):
    object.__setattr__(obj, name, value)


@dataclass(frozen=True, kw_only=True)
class Connection:
    """One of SPEC §2's five spring-damper categories (PhysX drive values).

    linear_k: force per unit length; linear_d: force per unit speed;
    rot_k: torque per radian; rot_d: torque per rad/s. How each category maps onto MJCF
    elements, per body model, is documented in docs/body-models.md.
    """

    linear_k: float
    linear_d: float
    rot_k: float
    rot_d: float

    def validate(self, prefix: str) -> None:
        for f in fields(self):
            _set(self, f.name, _num(f"{prefix}.{f.name}", getattr(self, f.name), 0, 1e7))


@dataclass(frozen=True, kw_only=True)
class Body:
    """The centipede's morphology (defaults: the paper's Experiment 1 body with leg 3).

    segments: number of trunk segments N, tail (0) to head (N-1); 3-64.
    leg_length: hip-to-foot length L, one number or one per segment tail to head; the
        hip-knee part is 0.3 L and the knee-foot part 0.7 L. Range 0.5-12.
    trunk_mass: mass of one trunk segment (six points of trunk_mass/6). Range 0.01-10.
    leg_mass: mass of one leg (knee and foot points, half each). Range 0.01-5.
    width, height, pitch: trunk octahedron width (left-right points), height (top-bottom)
        and segment pitch (back-front points); 0.2-5 each.
    point_radius: radius of every mass-point sphere; 0.02-1.
    foot_knee ... body_active: SPEC §2's five connection categories.
    foot_friction: Coulomb friction foot <-> ground/pole; trunk_friction: trunk <-> ground.
    model: how the connections become MJCF (docs/body-models.md): "segments" (default:
        rigid octahedra joined in all six directions, every knee and foot a six-way
        compliant child), "rigid" (one rigid body per segment on an axial slide and
        hinges, legs two servoed hinges) or "mass_points" (every mass point its own body,
        every connection a six-way spring: the original's structure). The model picks
        the defaults of the physics it was calibrated with (config.MODEL_PHYSICS).
    category4: reading of the original's back/belly links between segments: "paper"
        (the paper's table: body_passive) or "code" (its code: the active group's
        values, without a moving target; the ring inside a segment is body_passive).
    link_rotation: segments model: how an inter-segment link's rotational spring reaches
        the rigid octahedra: "series" (through its points' in-segment rotational springs,
        in series) or "direct" (as if its points turned with their segments).
    foot_sensor: what a foot's N is: "contact" (SPEC §4: the magnitude of the net
        contact force, normal and friction) or "pressure" (the normal force alone, a
        touch sensor: the paper's "pressure sensor"; PhysX's contact reports carry the
        normal impulses only).
    """

    segments: int = 12
    leg_length: float | tuple[float, ...] = 3.0
    trunk_mass: float = 0.3
    leg_mass: float = 0.1
    width: float = 1.0
    height: float = 1.0
    pitch: float = 1.0
    point_radius: float = 0.15
    foot_knee: Connection = field(default_factory=lambda: Connection(
        linear_k=4500, linear_d=5, rot_k=7000, rot_d=40))
    knee_trunk: Connection = field(default_factory=lambda: Connection(
        linear_k=1750, linear_d=20, rot_k=8500, rot_d=0))
    body_internal: Connection = field(default_factory=lambda: Connection(
        linear_k=5000, linear_d=300, rot_k=600, rot_d=0))
    body_passive: Connection = field(default_factory=lambda: Connection(
        linear_k=5500, linear_d=10, rot_k=5000, rot_d=20))
    body_active: Connection = field(default_factory=lambda: Connection(
        linear_k=1500, linear_d=20, rot_k=6000, rot_d=30))
    foot_friction: float = 5.0
    trunk_friction: float = 0.7
    model: str = "segments"
    category4: str = "paper"
    link_rotation: str = "series"
    foot_sensor: str = "contact"

    def __post_init__(self):
        n = _num("body.segments", self.segments, 3, 64, integer=True)
        _set(self, "segments", n)
        legs = self.leg_length
        if isinstance(legs, (list, tuple)):
            if len(legs) != n:
                raise ConfigError("body.leg_length", f"a list needs one value per segment "
                                  f"({n}), got {len(legs)} values")
            legs = tuple(_num("body.leg_length", v, 0.5, 12) for v in legs)
        else:
            legs = _num("body.leg_length", legs, 0.5, 12)
        _set(self, "leg_length", legs)
        _set(self, "trunk_mass", _num("body.trunk_mass", self.trunk_mass, 0.01, 10))
        _set(self, "leg_mass", _num("body.leg_mass", self.leg_mass, 0.01, 5))
        for name in ("width", "height", "pitch"):
            _set(self, name, _num(f"body.{name}", getattr(self, name), 0.2, 5))
        _set(self, "point_radius", _num("body.point_radius", self.point_radius, 0.02, 1))
        for name in CONNECTIONS:
            getattr(self, name).validate(f"body.{name}")
        _set(self, "foot_friction", _num("body.foot_friction", self.foot_friction, 0, 100))
        _set(self, "trunk_friction", _num("body.trunk_friction", self.trunk_friction, 0, 100))
        _choice("body.model", self.model, BODY_MODELS)
        _choice("body.category4", self.category4, ("paper", "code"))
        _choice("body.link_rotation", self.link_rotation, ("series", "direct"))
        _choice("body.foot_sensor", self.foot_sensor, FOOT_SENSORS)

    @property
    def leg_lengths(self) -> tuple[float, ...]:
        """Leg length of every segment, tail to head."""
        if isinstance(self.leg_length, tuple):
            return self.leg_length
        return (self.leg_length,) * self.segments


CONNECTIONS = ("foot_knee", "knee_trunk", "body_internal", "body_passive", "body_active")


@dataclass(frozen=True, kw_only=True)
class Controller:
    """SPEC §4's decentralised controller; rates per second (the paper's per-step / 0.02).

    variant: "A" (angle detector), "C" (contraction detector) or "A+C".
    beta: brain speed signal, contraction amplitude; 0-10 (paper sweeps 0-3.1).
    gamma: sensitivity to foot force N (1/force). rest_length: l_n.
    window: control steps in the moving average of beta*tanh(gamma*N).
    omega: intrinsic leg frequency (rad/s). sigma_a, sigma_t: angle / contraction
        detector gains (1/s); the variant zeroes the one it does not use.
    c: phase offset of the contraction term (in units of pi).
    alpha_leg, alpha_foot: leg-yaw and foot-roll amplitudes (degrees).
    hold_force: false (the paper's text): a foot's N is its contact force, 0 once it
        lifts off; true (the original's code): the controller keeps each foot's last
        nonzero N until its next contact (the recorded foot force stays the true one).
    """

    variant: str = "A+C"
    beta: float = 2.0
    gamma: float = 0.005
    rest_length: float = 1.0
    window: int = 20
    omega: float = math.pi
    sigma_a: float = 4.5
    sigma_t: float = 3.8
    c: float = 0.5
    alpha_leg: float = 20.0
    alpha_foot: float = 20.0
    hold_force: bool = False

    def __post_init__(self):
        if not isinstance(self.hold_force, bool):
            raise ConfigError("controller.hold_force", f"must be true or false, got "
                              f"{self.hold_force!r}")
        _choice("controller.variant", self.variant, VARIANTS)
        _set(self, "beta", _num("controller.beta", self.beta, 0, 10))
        _set(self, "gamma", _num("controller.gamma", self.gamma, 0, 10))
        _set(self, "rest_length", _num("controller.rest_length", self.rest_length, 0.1, 10))
        _set(self, "window", _num("controller.window", self.window, 1, 1000, integer=True))
        _set(self, "omega", _num("controller.omega", self.omega, 0, 100))
        _set(self, "sigma_a", _num("controller.sigma_a", self.sigma_a, 0, 1000))
        _set(self, "sigma_t", _num("controller.sigma_t", self.sigma_t, 0, 1000))
        _set(self, "c", _num("controller.c", self.c, -2, 2))
        _set(self, "alpha_leg", _num("controller.alpha_leg", self.alpha_leg, 0, 90))
        _set(self, "alpha_foot", _num("controller.alpha_foot", self.alpha_foot, 0, 90))

    @property
    def gains(self) -> tuple[float, float]:
        """(sigma_a, sigma_t) as used by the variant."""
        sa = self.sigma_a if self.variant in ("A", "A+C") else 0.0
        st = self.sigma_t if self.variant in ("C", "A+C") else 0.0
        return sa, st


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """Environment. name: "walk" (flat plane) or "climb" (square pole).

    incline: pole angle above the horizontal in degrees, 0-93 (90 vertical).
    fold: neutral foot angle folded towards the belly when climbing (degrees, 0-180).
    start: the climbing start pose. "folded": each knee starts bent towards the belly as far
        as the foot clears the pole (at most ``fold``); "unfolded": the legs start straight
        across the pole's face, as the original placed the creature, and the fold target
        curls the feet around the pole's edges from the first step; "auto" (default):
        folded for the rigid body (it was calibrated so), unfolded for the compliant ones.
    pole_width: side of the square pole; pole_length: its length (0: long enough for the
        run, derived from the duration).
    """

    name: str = "walk"
    incline: float = 90.0
    fold: float = 115.0
    start: str = "auto"
    pole_width: float = 1.12
    pole_length: float = 0.0

    def __post_init__(self):
        _choice("scenario.name", self.name, SCENARIOS)
        _set(self, "incline", _num("scenario.incline", self.incline, 0, 93))
        _set(self, "fold", _num("scenario.fold", self.fold, 0, 180))
        _choice("scenario.start", self.start, START_POSES)
        _set(self, "pole_width", _num("scenario.pole_width", self.pole_width, 0.2, 10))
        _set(self, "pole_length", _num("scenario.pole_length", self.pole_length, 0, 1e4))

    @property
    def climbing(self) -> bool:
        return self.name == "climb"

    def start_pose(self, body_model: str) -> str:
        """The resolved start pose ("folded" or "unfolded") for a body model."""
        if self.start != "auto":
            return self.start
        return "folded" if body_model == "rigid" else "unfolded"


@dataclass(frozen=True, kw_only=True)
class Sim:
    """Run length and seed. duration: simulated seconds (0.02-10000); seed: initial leg
    phases are drawn uniformly from [0, 2pi) with numpy's default_rng(seed);
    control_dt: the controller period (s), SPEC's 0.02."""

    duration: float = 100.0
    seed: int = 0
    control_dt: float = 0.02

    def __post_init__(self):
        _set(self, "control_dt", _num("sim.control_dt", self.control_dt, 1e-4, 1))
        _set(self, "duration", _num("sim.duration", self.duration, self.control_dt, 1e4))
        _set(self, "seed", _num("sim.seed", self.seed, 0, 2**63 - 1, integer=True))

    @property
    def steps(self) -> int:
        """Number of control steps."""
        return int(round(self.duration / self.control_dt))


@dataclass(frozen=True, kw_only=True)
class Physics:
    """MuJoCo settings and the calibration of SPEC §2's gains onto MJCF (docs/calibration.md).

    Seven fields default to None, "the body model's": hip_scale, knee_scale,
    contact_timeconst, contact_dampratio, damping_time, link_yaw_scale and leg_rot_scale
    take MODEL_PHYSICS[body.model] when a RunConfig is made (each body model has its own
    calibration; docs/body-models.md), unless given.

    timestep: physics step (s); must divide sim.control_dt. gravity: downward acceleration.
    integrator, solver, iterations, ls_iterations, tolerance, cone, impratio,
        noslip_iterations: mjOption (noslip removes the slow creep of soft friction).
    contact_timeconst, contact_dampratio: solref of the floor, the pole's trunk/knee
        contacts and the trunk's and knees' geoms (a foot's floor contact mixes it with
        the foot's MuJoCo default 0.02); contact_dmin: solimp[0].
    pole_timeconst, pole_dampratio: solref of the feet's contacts with the pole (climbing
        only; the trunk's and knees' frictionless pole contacts keep contact_*). An
        environment setting: walking never reads it. The default 0.03 is what these
        contacts always had: MuJoCo's mix of the pole's 0.04 and the feet's default 0.02.
    leg_armature, trunk_armature: reflected inertia on leg / inter-segment joints.
    hip_scale, knee_scale: multiply the leg-servo gains of categories 2 and 1 (MuJoCo's
        soft contacts scale with effective mass, so PhysX-sized torques on 0.05 feet
        penetrate; the gains are re-derived, not copied).
    slide_scale, pitch_scale: multiply the axial (contraction) and pitch stiffness of
        category 4.
    muscle_force: the most one muscle pulls or pushes (0: unlimited); the pair's slide
        drive is limited to 2x, its yaw drive to width x this.
    foot_force_max: the most a foot presses (0: unlimited), as a torque limit of
        foot_force_max * 0.7 L on the knee servo.
    trunk_joints: the inter-segment joints modelled (slide and yaw always).
    trunk_rot_scale: share of categories 4-5's rotational springs put on the roll and yaw
        hinges (the original's rotational drives act on mass-point orientations, which
        shape the trunk only indirectly; the trunk's bending stiffness comes from the
        linear springs' lever arms).
    link_yaw_scale: segments model: multiplies the inter-segment yaw spring and damper
        (the rotational drives' share of the bending stiffness between neighbouring
        segments; the active links' lever arm, in the muscles, is not scaled).
    link_slide_scale: segments model: multiplies the inter-segment axial (slide) spring
        and damper of the passive links (the back/belly links of category 4; the muscles'
        own axial spring is not scaled), so it sets the muscles' share of the axial
        stiffness, which a rigid octahedron has no intra-segment compliance to soften.
    leg_rot_scale: segments and mass_points models: multiplies the stiffness and damping
        of the knees' and feet's passive rotations (the table's 8500 and 7000/40; the
        servoed hip yaw and knee roll keep hip_scale / knee_scale).
    damping_time: every spring and servo gets damping >= stiffness * damping_time (s).
        Stiffness is integrated explicitly; damping implicitly, so at step h a spring of
        any stiffness on a light link is stable when damping > stiffness * h / 2.
    """

    timestep: float = 0.02
    gravity: float = 24.525
    integrator: str = "discrete"
    solver: str = "Newton"
    iterations: int = 20
    ls_iterations: int = 10
    tolerance: float = 1e-6
    cone: str = "elliptic"
    impratio: float = 1.0
    noslip_iterations: int = 0
    contact_timeconst: float | None = None        # the body model's (MODEL_PHYSICS)
    contact_dampratio: float | None = None        # the body model's (MODEL_PHYSICS)
    contact_dmin: float = 0.9
    pole_timeconst: float = 0.03
    pole_dampratio: float = 1.0
    leg_armature: float = 0.0
    trunk_armature: float = 0.0
    hip_scale: float | None = None        # the body model's (MODEL_PHYSICS)
    knee_scale: float | None = None        # the body model's (MODEL_PHYSICS)
    slide_scale: float = 0.6
    pitch_scale: float = 1.0
    muscle_force: float = 0.0
    foot_force_max: float = 0.0
    damping_time: float | None = None        # the body model's (MODEL_PHYSICS)
    trunk_joints: tuple[str, ...] = ("slide", "yaw", "pitch")
    trunk_rot_scale: float = 0.3
    link_yaw_scale: float | None = None        # the body model's (MODEL_PHYSICS)
    leg_rot_scale: float | None = None        # the body model's (MODEL_PHYSICS)
    link_slide_scale: float = 1.0

    def __post_init__(self):
        _set(self, "timestep", _num("physics.timestep", self.timestep, 1e-5, 0.1, lo_open=True))
        _set(self, "gravity", _num("physics.gravity", self.gravity, 0, 1000))
        _choice("physics.integrator", self.integrator, INTEGRATORS)
        _choice("physics.solver", self.solver, SOLVERS)
        _choice("physics.cone", self.cone, CONES)
        _set(self, "iterations", _num("physics.iterations", self.iterations, 1, 1000, integer=True))
        _set(self, "ls_iterations", _num("physics.ls_iterations", self.ls_iterations, 1, 1000,
                                         integer=True))
        _set(self, "tolerance", _num("physics.tolerance", self.tolerance, 0, 1))
        _set(self, "noslip_iterations", _num("physics.noslip_iterations",
                                             self.noslip_iterations, 0, 100, integer=True))
        _set(self, "impratio", _num("physics.impratio", self.impratio, 0.01, 1000))
        self._opt("contact_timeconst", 0, 1, lo_open=True)
        self._opt("contact_dampratio", 0, 100, lo_open=True)
        _set(self, "contact_dmin", _num("physics.contact_dmin", self.contact_dmin, 0, 0.9999))
        _set(self, "pole_timeconst", _num("physics.pole_timeconst", self.pole_timeconst,
                                          0, 1, lo_open=True))
        _set(self, "pole_dampratio", _num("physics.pole_dampratio", self.pole_dampratio,
                                          0, 100, lo_open=True))
        _set(self, "leg_armature", _num("physics.leg_armature", self.leg_armature, 0, 100))
        _set(self, "trunk_armature", _num("physics.trunk_armature", self.trunk_armature, 0, 100))
        for name in ("hip_scale", "knee_scale", "slide_scale", "pitch_scale",
                     "link_slide_scale"):
            self._opt(name, 0, 100, lo_open=True)
        self._opt("damping_time", 0, 1)
        _set(self, "trunk_rot_scale", _num("physics.trunk_rot_scale", self.trunk_rot_scale,
                                           0, 100))
        self._opt("link_yaw_scale", 0, 100)
        self._opt("leg_rot_scale", 0, 100)
        _set(self, "muscle_force", _num("physics.muscle_force", self.muscle_force, 0, 1e7))
        _set(self, "foot_force_max", _num("physics.foot_force_max", self.foot_force_max, 0,
                                          1e7))
        joints = tuple(self.trunk_joints)
        if not {"slide", "yaw"} <= set(joints) or not set(joints) <= set(TRUNK_JOINTS):
            raise ConfigError("physics.trunk_joints", "must hold slide and yaw, optionally "
                              f"pitch and roll; got {list(joints)}")
        _set(self, "trunk_joints", tuple(j for j in TRUNK_JOINTS if j in joints))

    def _opt(self, name: str, lo: float, hi: float, lo_open: bool = False) -> None:
        """Validate a number that may be None (the body model's default, MODEL_PHYSICS)."""
        value = getattr(self, name)
        if value is not None or name not in MODEL_FIELDS:
            _set(self, name, _num(f"physics.{name}", value, lo, hi, lo_open=lo_open))

    def for_model(self, body_model: str) -> "Physics":
        """This physics with every field left at None set to the body model's default."""
        unset = {k: v for k, v in MODEL_PHYSICS[body_model].items()
                 if getattr(self, k) is None}
        return dataclasses.replace(self, **unset) if unset else self


@dataclass(frozen=True, kw_only=True)
class RunConfig:
    """Everything one evaluation needs; saved next to every result as ``config.toml``."""

    body: Body = field(default_factory=Body)
    controller: Controller = field(default_factory=Controller)
    scenario: Scenario = field(default_factory=Scenario)
    sim: Sim = field(default_factory=Sim)
    physics: Physics = field(default_factory=Physics)

    def __post_init__(self):
        _set(self, "physics", self.physics.for_model(self.body.model))
        ratio = self.sim.control_dt / self.physics.timestep
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ConfigError("physics.timestep", f"must divide sim.control_dt "
                              f"({self.sim.control_dt:g}) into whole substeps, got "
                              f"{self.physics.timestep:g}")

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(round(self.sim.control_dt / self.physics.timestep))

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        legs = d["body"]["leg_length"]
        if isinstance(legs, tuple):
            d["body"]["leg_length"] = list(legs)
        d["physics"]["trunk_joints"] = list(d["physics"]["trunk_joints"])
        return d

    def key(self) -> str:
        """Content hash of the resolved config (seed included): a run's identity. Fields
        in ADDED_LATER are left out while at the value every run had before they existed,
        so that such a run keeps its key (it is the same run); so is a folded climbing
        start."""
        d = self.to_dict()
        for sec, fields_ in ADDED_LATER.items():
            for name, before in fields_.items():
                if d[sec][name] == before:
                    del d[sec][name]
        # the start pose as simulated: absent where it is the folded one every run stored
        # before the field existed had ("auto" and its resolved pose are the same run)
        pose = self.scenario.start_pose(self.body.model) if self.scenario.climbing else None
        if pose in (None, "folded"):
            del d["scenario"]["start"]
        else:
            d["scenario"]["start"] = pose
        if self.body.model in MODEL_VERSIONS:
            d["model_version"] = MODEL_VERSIONS[self.body.model]
        blob = json.dumps(d, sort_keys=True, separators=(",", ":"))
        import hashlib                       # here: `centipede --help` never hashes
        return hashlib.sha256(blob.encode()).hexdigest()[:32]

    def replace(self, **sections: Mapping[str, Any]) -> "RunConfig":
        """A copy with some fields changed: ``cfg.replace(controller={"beta": 3})``. A new
        body model takes its own physics defaults where this config had its model's
        (physics given in ``sections`` wins)."""
        d = self.to_dict()
        model = (sections.get("body") or {}).get("model", self.body.model)
        if model != self.body.model:
            given = sections.get("physics") or {}
            for name, value in MODEL_PHYSICS[self.body.model].items():
                if d["physics"][name] == value and name not in given:
                    d["physics"][name] = None
        return from_dict(_merge(d, sections))


_SECTIONS = {"body": Body, "controller": Controller, "scenario": Scenario, "sim": Sim,
             "physics": Physics}
# fields added after stores of results were written, by section, with the value every
# run stored before them had (see RunConfig.key): a field added later goes here with the
# value that keeps the old behaviour. body.model was "rigid" before the segments body
# became the default, so a rigid run keeps its key and a segments run names its model
ADDED_LATER = {"physics": {"pole_timeconst": 0.03, "pole_dampratio": 1.0,
                           "link_yaw_scale": 1.0, "leg_rot_scale": 1.0,
                           "link_slide_scale": 1.0},
               "body": {"model": "rigid", "category4": "paper", "link_rotation": "series",
                        "foot_sensor": "contact"},
               "controller": {"hold_force": False}}


def _merge(base: dict, over: Mapping) -> dict:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def _build(cls, data: Mapping, prefix: str):
    if not isinstance(data, Mapping):
        raise ConfigError(prefix, f"must be a table, got {data!r}")
    names = {f.name: f for f in fields(cls)}
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise ConfigError(f"{prefix}.{unknown[0]}", f"unknown key; allowed: {', '.join(names)}")
    kwargs = {}
    for k, v in data.items():
        if cls is Body and k in CONNECTIONS:
            base = dataclasses.asdict(getattr(Body(), k))
            v = _build(Connection, _merge(base, v) if isinstance(v, Mapping) else v,
                       f"{prefix}.{k}")
        elif (cls is Body and k == "leg_length") or (cls is Physics and k == "trunk_joints"):
            v = tuple(v) if isinstance(v, list) else v
        kwargs[k] = v
    return cls(**kwargs)


def from_dict(data: Mapping) -> RunConfig:
    """Build a validated RunConfig from nested mappings (TOML layout); missing = default."""
    unknown = sorted(set(data) - set(_SECTIONS))
    if unknown:
        raise ConfigError(unknown[0], f"unknown section; allowed: {', '.join(_SECTIONS)}")
    return RunConfig(**{k: _build(_SECTIONS[k], v, k) for k, v in data.items()})


def from_stored(data: Mapping) -> RunConfig:
    """A RunConfig from a full config stored by any earlier version (a store's runs, a
    run folder's config.toml): a field in ADDED_LATER that it lacks takes the value every
    run had before the field existed (a config without body.model is a rigid run)."""
    data = {k: dict(v) if isinstance(v, Mapping) else v for k, v in data.items()}
    for sec, fields_ in ADDED_LATER.items():
        if isinstance(data.get(sec), dict):
            for name, before in fields_.items():
                data[sec].setdefault(name, before)
    return from_dict(data)


def load_toml(path: str | Path) -> dict:
    """Read a TOML config file into nested dicts; errors name the file."""
    import tomllib                           # here: `centipede --help` never reads TOML
    p = Path(path)
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError("--config", f"file not found: {p}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("--config", f"malformed TOML in {p}: {exc}") from None
    except OSError as exc:
        raise ConfigError("--config", f"cannot read {p}: {exc.strerror}") from None


def to_toml(cfg: RunConfig) -> str:
    import tomli_w
    return tomli_w.dumps(cfg.to_dict())


# flat names (CLI flags and simulate() keywords) -> (section, field)
FLAT = {
    "scenario": ("scenario", "name"),
    "incline": ("scenario", "incline"),
    "fold": ("scenario", "fold"),
    "variant": ("controller", "variant"),
    "beta": ("controller", "beta"),
    "leg_length": ("body", "leg_length"),
    "segments": ("body", "segments"),
    "trunk_mass": ("body", "trunk_mass"),
    "body_model": ("body", "model"),
    "duration": ("sim", "duration"),
    "seed": ("sim", "seed"),
}


# flat names that mean something only in some scenarios (given for another: an error)
ONLY_FOR = {"incline": ("climb",), "fold": ("climb",)}


def resolve(base: Mapping | None = None, **flat: Any) -> RunConfig:
    """A validated RunConfig from nested ``base`` (e.g. a TOML file's tables) overridden
    by flat keywords (``beta=3, leg_length=[...]``); None values are ignored. A flat
    keyword that has no meaning in the resolved scenario (``incline`` or ``fold`` when
    walking) is a ConfigError, not silently ignored."""
    over: dict = {}
    for key, value in flat.items():
        if value is None:
            continue
        if key not in FLAT:
            raise ConfigError(key, f"unknown parameter; allowed: {', '.join(FLAT)}")
        sec, name = FLAT[key]
        over.setdefault(sec, {})[name] = list(value) if isinstance(value, tuple) else value
    cfg = from_dict(_merge(dict(base or {}), over))
    for key, scenarios in ONLY_FOR.items():
        if flat.get(key) is not None and cfg.scenario.name not in scenarios:
            sec, name = FLAT[key]
            raise ConfigError(f"{sec}.{name}", f"has no meaning for scenario "
                              f"{cfg.scenario.name} (only for {' or '.join(scenarios)}); "
                              f"give scenario {scenarios[0]} or leave it out")
    return cfg
