"""Robot parameter file: loading, validation and provenance.

A parameter file (TOML) is the single source of truth for a biped of the paper's structure: 7 rigid
bodies (2 feet, 2 shanks, 2 thighs, 1 trunk), per leg a 3-DoF ankle (twist z, roll x, pitch y), a knee
(y) and a 3-DoF hip (pitch y, roll x, yaw z), plus a passive toe joint (y) at the stance foot's tip.
Every numeric entry is a table ``{value, unit, source}`` so that each number can be traced.

Bad files raise :class:`gaitopt.errors.InputError` with a one-line message naming the field.

What physics requires is checked on load (:func:`load_params`): every number finite, every mass
positive, every body's inertia about its centre of mass physically realisable (principal moments
positive, each at most the sum of the other two: :func:`check_inertias`), and every magnitude within the
bounds below. The bounds are not design limits: they refuse only numbers that no walking biped of this
structure can have (a shank of 1e300 m, a trunk of 1e308 kg), so that every product the model and the
NLP form (m g, m L^2, torques of order m g L, their squares in the cost) stays finite and far from the
ends of double precision.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from gaitopt.errors import InputError
from gaitopt.inputs import read_text

#: the largest parameter file read (bytes): the Hydroid's, comments and sources included, is 12 kB
MAX_FILE_BYTES = 2**20

#: The joints of one leg, in chain order from the foot to the trunk, and the passive toe.
LEG_JOINTS = ("ankle_twist", "ankle_roll", "ankle_pitch", "knee", "hip_pitch", "hip_roll", "hip_yaw")
JOINT_KINDS = ("toe",) + LEG_JOINTS
BODY_KINDS = ("foot", "shank", "thigh", "trunk")
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class Param:
    """One number with its unit and provenance."""

    value: float
    unit: str
    source: str


@dataclass(frozen=True)
class BodyParams:
    """Mass (kg), centre of mass along the segment (fraction of its length from the proximal joint) and
    radii of gyration about the centre of mass (fractions of the segment length)."""

    mass: Param
    gyration_transverse: Param
    gyration_longitudinal: Param
    com_fraction: Param | None = None


@dataclass(frozen=True)
class JointParams:
    """A revolute joint: axis name (x, y, z), angle limits (rad, stance-leg convention), velocity
    limit (rad/s), torque limit (N.m), and whether it is motorised."""

    axis: str
    lower: Param
    upper: Param
    velocity: Param
    torque: Param
    actuated: bool = True


@dataclass(frozen=True)
class RobotParams:
    """Everything the URDF generator and the gait problems need, with provenance."""

    name: str
    path: Path
    robot: dict[str, Param]
    foot: dict[str, Param]
    pelvis: dict[str, Param]
    segments: dict[str, Param]
    bodies: dict[str, BodyParams]
    joints: dict[str, JointParams]
    sections: tuple[str, ...] = field(default=("robot", "foot", "pelvis", "segments"))

    @property
    def total_mass(self) -> float:
        """Sum of the 7 body masses (kg)."""
        b = self.bodies
        return 2 * (b["foot"].mass.value + b["shank"].mass.value + b["thigh"].mass.value) + b["trunk"].mass.value

    @property
    def gravity(self) -> float:
        return self.robot["gravity"].value

    @property
    def friction(self) -> float:
        return self.robot["friction"].value

    @property
    def foot_length(self) -> float:
        return self.foot["length"].value

    @property
    def foot_width(self) -> float:
        return self.foot["width"].value

    def body_length(self, kind: str) -> float:
        """The length (m) of the segment of body ``kind`` that its radii of gyration are fractions of."""
        section, key = _BODY_LENGTH[kind]
        return getattr(self, section)[key].value

    def principal_moments(self, kind: str) -> tuple[float, float, float]:
        """(I_xx, I_yy, I_zz) of body ``kind`` about its centre of mass, body axes (kg.m^2; the products
        are zero): m r^2 with r the transverse radius of gyration about the two transverse axes and the
        longitudinal one about the long axis (x for the foot, z for the other segments)."""
        b, length = self.bodies[kind], self.body_length(kind)
        m = b.mass.value
        it, il = m * (b.gyration_transverse.value * length) ** 2, m * (b.gyration_longitudinal.value * length) ** 2
        return (il, it, it) if kind == "foot" else (it, it, il)

    def all_params(self):
        """Yield ``(dotted_name, Param)`` for every number in the file (for printing provenance)."""
        for sec in self.sections:
            for k, p in getattr(self, sec).items():
                yield f"{sec}.{k}", p
        for bname, b in self.bodies.items():
            for k in ("mass", "com_fraction", "gyration_transverse", "gyration_longitudinal"):
                p = getattr(b, k)
                if p is not None:
                    yield f"bodies.{bname}.{k}", p
        for jname, j in self.joints.items():
            for k in ("lower", "upper", "velocity", "torque"):
                yield f"joints.{jname}.{k}", getattr(j, k)


_REQUIRED = {
    "robot": ("height", "total_mass", "gravity", "friction"),
    "foot": ("length", "width", "ankle_height", "ankle_to_heel"),
    "pelvis": ("hip_spacing",),
    "segments": ("shank_length", "thigh_length", "trunk_length"),
}
#: closed physical ranges [lo, hi] of fractions (of a segment's length)
_FRACTION = (0.0, 1.0)
#: joint angle limits (rad): a revolute joint of this biped turns less than half a turn either way
_ANGLE = (-math.pi, math.pi)
#: every length (m: robot height, foot, hip spacing, segments): from 1 mm (the smallest walking toy
#: bipeds are a few cm tall) to 10 m (over twice the tallest biped robot ever built, about 4 m)
LENGTH = (1e-3, 10.0)
#: every body mass and the total mass (kg): from 1 g to 10 t (heavier than any walking biped built;
#: the largest piloted walking machines weigh a few tonnes). m g is then at most 1e6 N
MASS = (1e-3, 1e4)
#: gravity (m/s^2): from 0.1 (a small moon) to 100 (ten times the Earth's; Jupiter's is 24.8)
GRAVITY = (0.1, 100.0)
#: Coulomb friction coefficient of the sole: from 0.001 (ice is about 0.02) to 10 (rubber on dry
#: concrete is about 1; no sole grips ten times its load)
FRICTION = (1e-3, 10.0)
#: radii of gyration (fractions of the segment's length): at least 1/1000 (a body has extent: every
#: principal moment is then at least 1e-6 m L^2, positive in floating point), at most 1 (the body lies
#: within its segment's length of its centre of mass)
GYRATION = (1e-3, 1.0)
#: joint speed limits (rad/s): (0, 1000]: ~10,000 rpm, a motor shaft's speed before its gearbox; a
#: human joint stays below 30 rad/s
VELOCITY = (1e-3, 1e3)
#: joint torque limits (N.m): [0, 1e6]: the heaviest, longest biped of these bounds holding its weight
#: at arm's length (m g L = 1e4 kg x 9.81 m/s^2 x 10 m = 1e6 N.m)
TORQUE = (0.0, 1e6)
#: the bound of each number of the sections robot, foot, pelvis, segments
_SECTION_BOUNDS = {"robot.height": LENGTH, "robot.total_mass": MASS, "robot.gravity": GRAVITY,
                   "robot.friction": FRICTION, "foot.length": LENGTH, "foot.width": LENGTH,
                   "foot.ankle_height": LENGTH, "foot.ankle_to_heel": LENGTH, "pelvis.hip_spacing": LENGTH,
                   "segments.shank_length": LENGTH, "segments.thigh_length": LENGTH,
                   "segments.trunk_length": LENGTH}
#: the segment length each body's radii of gyration are fractions of
_BODY_LENGTH = {"foot": ("foot", "length"), "shank": ("segments", "shank_length"),
                "thigh": ("segments", "thigh_length"), "trunk": ("segments", "trunk_length")}
#: relative tolerance of the triangle inequality (the URDF holds the moments to 12 digits)
_TRIANGLE_RTOL = 1e-9


def _key(k) -> str:
    """A key as it may appear in a one-line message: itself if printable, else its repr."""
    return k if isinstance(k, str) and k.isprintable() and k.strip() == k and k else repr(k)


def read_param(raw, where: str, unit: str | None = None, positive: bool = False,
               within: tuple[float, float] | None = None) -> Param:
    """One ``{value, unit, source}`` table, checked: ``unit`` the unit it must have (any if None),
    ``within`` the closed range [lo, hi] the value must lie in. Raises InputError naming ``where``."""
    if raw is None:
        raise InputError(f"{where}: missing")
    if not isinstance(raw, dict) or "value" not in raw:
        raise InputError(f"{where}: expected a table {{value, unit, source}}")
    unknown = set(raw) - {"value", "unit", "source"}
    if unknown:
        raise InputError(f"{where}: unknown key(s) {', '.join(_key(k) for k in sorted(unknown))}")
    v = raw["value"]
    try:
        finite = not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)
    except OverflowError:  # an integer beyond the float range
        finite = False
    if not finite:
        shown = repr(v) if len(repr(v)) <= 40 else repr(v)[:37] + "..."
        raise InputError(f"{where}.value: expected a finite number, got {shown}")
    if (positive or (within is not None and within[0] > 0)) and v <= 0:
        raise InputError(f"{where}.value: must be > 0, got {v!r}")
    if within is not None and not within[0] <= v <= within[1]:
        raise InputError(f"{where}.value: must be in [{within[0]:.6g}, {within[1]:.6g}], got {v!r}")
    if not isinstance(raw.get("source"), str) or not raw["source"].strip():
        raise InputError(f"{where}.source: missing provenance (a non-empty string)")
    if "unit" not in raw or not isinstance(raw["unit"], str):
        raise InputError(f"{where}.unit: missing unit")
    if unit is not None and raw["unit"] != unit:
        raise InputError(f"{where}.unit: expected {unit!r}, got {raw['unit']!r}")
    return Param(float(v), raw["unit"], raw["source"])


def _section(doc: dict, name: str) -> dict[str, Param]:
    raw = doc.get(name)
    if not isinstance(raw, dict):
        raise InputError(f"{name}: missing section")
    unknown = set(raw) - set(_REQUIRED[name]) - ({"name"} if name == "robot" else set())
    if unknown:
        raise InputError(f"{name}.{_key(sorted(unknown)[0])}: unknown field")
    return {k: read_param(raw.get(k), f"{name}.{k}", within=_SECTION_BOUNDS[f"{name}.{k}"]) for k in _REQUIRED[name]}


def _body(raw, name: str) -> BodyParams:
    where = f"bodies.{name}"
    if not isinstance(raw, dict):
        raise InputError(f"{where}: missing body")
    allowed = {"mass", "com_fraction", "gyration_transverse", "gyration_longitudinal"}
    unknown = set(raw) - allowed
    if unknown:
        raise InputError(f"{where}.{_key(sorted(unknown)[0])}: unknown field")
    com = None
    if name != "foot":  # the centre of mass lies on the segment, between its joints
        com = read_param(raw.get("com_fraction"), f"{where}.com_fraction", within=_FRACTION)
    return BodyParams(
        mass=read_param(raw.get("mass"), f"{where}.mass", positive=True, within=MASS),
        gyration_transverse=read_param(raw.get("gyration_transverse"), f"{where}.gyration_transverse",
                                   within=GYRATION),
        gyration_longitudinal=read_param(raw.get("gyration_longitudinal"), f"{where}.gyration_longitudinal",
                                     within=GYRATION),
        com_fraction=com,
    )


def _joint(raw, name: str) -> JointParams:
    where = f"joints.{name}"
    if not isinstance(raw, dict):
        raise InputError(f"{where}: missing joint")
    unknown = set(raw) - {"axis", "actuated", "lower", "upper", "velocity", "torque"}
    if unknown:
        raise InputError(f"{where}.{_key(sorted(unknown)[0])}: unknown field")
    axis = raw.get("axis")
    if not isinstance(axis, str) or axis not in AXES:
        raise InputError(f"{where}.axis: expected one of x, y, z, got {axis!r}")
    j = JointParams(
        axis=axis,
        lower=read_param(raw.get("lower"), f"{where}.lower", within=_ANGLE),
        upper=read_param(raw.get("upper"), f"{where}.upper", within=_ANGLE),
        velocity=read_param(raw.get("velocity"), f"{where}.velocity", within=VELOCITY),
        torque=read_param(raw.get("torque"), f"{where}.torque", within=TORQUE),
        actuated=raw.get("actuated", True),
    )
    if not isinstance(j.actuated, bool):
        raise InputError(f"{where}.actuated: expected true or false, got {j.actuated!r}")
    if j.lower.value >= j.upper.value:
        raise InputError(f"{where}: lower limit {j.lower.value} must be below upper limit {j.upper.value}")
    return j


def check_inertias(params: RobotParams) -> None:
    """Each body's inertia about its centre of mass must be that of a real body: principal moments
    positive and finite, and each at most the sum of the other two (I_a + I_b >= I_c for every
    permutation: the moments are integrals of y^2 + z^2, x^2 + z^2, x^2 + y^2 over the mass). With equal
    transverse moments this asks the longitudinal radius of gyration to be at most sqrt(2) times the
    transverse one. InputError (one line, naming the body's key) otherwise."""
    axes = ("xx", "yy", "zz")
    for kind in BODY_KINDS:
        moments = params.principal_moments(kind)
        where = f"bodies.{kind}"
        for ax, i in zip(axes, moments):
            if not (math.isfinite(i) and i > 0):
                raise InputError(f"{where}: principal moment I_{ax} = {i:.6g} kg.m^2 must be finite and > 0")
        for c in range(3):
            a, b = (k for k in range(3) if k != c)
            if moments[a] + moments[b] < moments[c] * (1 - _TRIANGLE_RTOL):
                long_axis = "x" if kind == "foot" else "z"
                key = "gyration_longitudinal" if axes[c][0] == long_axis else "gyration_transverse"
                raise InputError(
                    f"{where}.{key}: inertia not physically realisable: I_{axes[c]} = {moments[c]:.6g} kg.m^2 "
                    f"exceeds I_{axes[a]} + I_{axes[b]} = {moments[a] + moments[b]:.6g} kg.m^2 (triangle "
                    f"inequality; gyration_longitudinal must be at most sqrt(2) x gyration_transverse)")


def load_params(path: str | Path) -> RobotParams:
    """Read and validate a robot parameter file.

    Raises InputError (one line, naming the field) for a missing file or one that is not a regular file
    (a FIFO would hang the read), bad TOML, a missing or non-finite number or one outside its bound (the
    module's constants), an unknown body or joint, an inertia that no body can have
    (:func:`check_inertias`), or body masses that do not add up to ``robot.total_mass`` (within 1 g).
    """
    path = Path(path)
    text = read_text(path, "robot parameter file", MAX_FILE_BYTES)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path}: invalid TOML: {e}") from None
    unknown = set(doc) - {"robot", "foot", "pelvis", "segments", "bodies", "joints"}
    if unknown:
        raise InputError(f"{_key(sorted(unknown)[0])}: unknown section in {path.name}")
    sections = {name: _section(doc, name) for name in _REQUIRED}
    name = doc["robot"].get("name", path.stem)
    if not isinstance(name, str) or not name.strip() or not name.isprintable() or set(name) & set("<>&\"'"):
        raise InputError(f"robot.name: expected a printable name without < > & \" ' "
                         f"(it names the URDF's robot), got {name!r}")
    for sec in ("bodies", "joints"):
        if not isinstance(doc.get(sec, {}), dict):
            raise InputError(f"{sec}: expected a table of {sec}")
    raw_bodies = doc.get("bodies", {})
    for b in raw_bodies:
        if b not in BODY_KINDS:
            raise InputError(f"bodies.{_key(b)}: unknown body (expected {', '.join(BODY_KINDS)})")
    bodies = {b: _body(raw_bodies.get(b), b) for b in BODY_KINDS}
    raw_joints = doc.get("joints", {})
    for j in raw_joints:
        if j not in JOINT_KINDS:
            raise InputError(f"joints.{_key(j)}: unknown joint (expected {', '.join(JOINT_KINDS)})")
    joints = {j: _joint(raw_joints.get(j), j) for j in JOINT_KINDS}
    foot = sections["foot"]
    if foot["ankle_to_heel"].value >= foot["length"].value:
        raise InputError(f"foot.ankle_to_heel: {foot['ankle_to_heel'].value} m must be below foot.length "
                         f"{foot['length'].value} m (the ankle is above the sole)")
    params = RobotParams(name=name, path=path, bodies=bodies,
                         joints=joints, **sections)
    declared = params.robot["total_mass"].value
    if abs(params.total_mass - declared) > 1e-3:
        raise InputError(f"bodies: masses sum to {params.total_mass:.4f} kg, robot.total_mass is {declared} kg")
    check_inertias(params)
    return params
