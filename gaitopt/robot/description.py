"""Biped description: a flat-footed humanoid URDF (rooted at the pelvis) plus a small TOML file.

The TOML file says what the URDF does not: which joints form each leg and their roles, which joints
are locked and at what angle, the sole of each foot, the passive toe joint's range, gravity and mu::

    [biped]                                 # (a parameter file of the Hydroid's kind has [robot])
    name = "g1"
    urdf = { package = "example-robot-data", path = "robots/g1_description/urdf/g1_29dof_rev_1_0.urdf" }
    gravity = { value = 9.81, unit = "m/s^2", source = "..." }
    friction = { value = 0.75, unit = "-", source = "..." }
    [toe]                                   # the passive toe joint q0 (gait B), about the toe line
    lower = {...}  upper = {...}  velocity = {...}
    [legs.left]                             # and [legs.right]: joints from the hip to the ankle
    joints = { hip_pitch = "left_hip_pitch_joint", ..., ankle_roll = "left_ankle_roll_joint" }
    foot = "left_ankle_roll_link"           # the URDF link whose frame the sole is given in
    sole = { x = [-0.05, 0.12], y = [-0.025, 0.025], z = -0.035, unit = "m", source = "..." }
    [locked]                                # every other movable joint, welded at an angle
    "*" = { value = 0.0, unit = "rad", source = "..." }   # the default; name a joint to override
    [limits.left_knee_joint]                # optional: a limit the URDF lacks (or overrides)
    effort = { value = 139.0, unit = "N.m", source = "..." }
    [mirror]                                # optional: wider tolerances of the legs' inertial mirror
    com = { value = 5e-4, unit = "m", source = "..." }   # check (mass kg, com m, inertia kg.m^2)

``urdf`` is a path relative to the TOML file or a package resource, located through
``importlib.metadata`` (the distribution's file whose path ends with ``path``). Omitting ``sole``
takes it from the foot link's ``<collision><box>`` (axis-aligned in the link frame): x and y are the
box's extent, z its bottom face. The sole is a rectangle in the foot frame (m): x in [x_back, x_front]
(x forward), y in [y_right, y_left], in the plane z; its front edge is the toe line. Angles are in rad.

A leg's joints are consecutive movable joints of the URDF (each hangs from the previous one, the
first from the root link, the pelvis; fixed joints between them are merged) and its foot link hangs
from the last. Every other movable joint must be locked, within its URDF limits. urdfdom requires
the effort and velocity attributes of a revolute joint's ``<limit>``, so a URDF says "unknown" with
0: a leg joint's velocity or effort of 0 counts as missing.

Every number keeps its provenance as a :class:`Param` ``{value, unit, source}``; a number read from
the URDF says so (file, element). Bad input raises :class:`~gaitopt.errors.InputError` with one line
naming the key: a joint the URDF lacks, a leg that is not a chain from the pelvis to its foot, a sole
that does not enclose the foot frame's origin, a locked joint outside its URDF limits, a moving body
with no inertia, a missing effort or velocity limit that the description does not supply.
"""

from __future__ import annotations

import math
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from gaitopt.errors import InputError
from gaitopt.robot.params import Param, read_param
from gaitopt.robot.urdf_model import locked_configuration, resolve_urdf, welded_to

#: the roles a leg joint may have (each at most once per leg); both legs list the same roles
ROLES = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll", "ankle_twist")
SIDES = ("left", "right")
WILDCARD = "*"  #: key of [locked] giving the angle of every movable joint that is not in a leg
LIMIT_KEYS = ("lower", "upper", "velocity", "effort")
LIMIT_UNITS = {"lower": "rad", "upper": "rad", "velocity": "rad/s", "effort": "N.m"}
#: [mirror]: the tolerances of the legs' inertial mirror check a description may widen (with a source)
MIRROR_UNITS = {"mass": "kg", "com": "m", "inertia": "kg.m^2"}


@dataclass(frozen=True)
class Sole:
    """A foot's sole: the rectangle x in [x_back, x_front], y in [y_right, y_left] of the plane z of
    the foot frame (m). Its front edge (x = x_front) is the toe line."""

    x_back: float
    x_front: float
    y_right: float
    y_left: float
    z: float
    source: str

    @property
    def length(self) -> float:
        return self.x_front - self.x_back

    @property
    def width(self) -> float:
        return self.y_left - self.y_right

    def points(self) -> dict[str, np.ndarray]:
        """The Hydroid's sole points in the foot frame (m): toe (front-edge centre), heel (back-edge
        centre), sole (centre) and the corners fl, fr, bl, br (front/back, left = +y / right)."""
        yc, xc = (self.y_left + self.y_right) / 2, (self.x_front + self.x_back) / 2
        p = {"toe": (self.x_front, yc), "heel": (self.x_back, yc), "sole": (xc, yc),
             "sole_fl": (self.x_front, self.y_left), "sole_fr": (self.x_front, self.y_right),
             "sole_bl": (self.x_back, self.y_left), "sole_br": (self.x_back, self.y_right)}
        return {k: np.array([x, y, self.z]) for k, (x, y) in p.items()}


@dataclass(frozen=True)
class Leg:
    """One leg: its URDF joints from the hip to the ankle with their roles, its foot link and sole,
    and each joint's limits (lower, upper, velocity, effort) with provenance."""

    side: str
    roles: tuple[str, ...]
    joints: tuple[str, ...]
    foot: str
    sole: Sole
    limits: dict[str, dict[str, Param]]


@dataclass(frozen=True, eq=False)
class BipedDescription:
    """A validated description and the URDF model it was validated against.

    ``model`` is the URDF's Pinocchio model with a free-flyer at its root link (the pelvis);
    ``locked`` holds every movable joint that is not in a leg, with its angle."""

    name: str
    path: Path
    urdf: Path
    urdf_source: str
    gravity: Param
    friction: Param
    toe: dict[str, Param]
    legs: dict[str, Leg]
    locked: dict[str, Param]
    model: pin.Model
    mirror: dict[str, Param]

    def locked_configuration(self) -> np.ndarray:
        """The URDF configuration (free-flyer at the identity) with the legs at 0 and every locked
        joint at its angle."""
        return locked_configuration(self.model, self.locked)

    def all_params(self):
        """Yield ``(dotted_name, Param)`` for every number of the description (printing provenance)."""
        yield "biped.gravity", self.gravity
        yield "biped.friction", self.friction
        for k, p in self.toe.items():
            yield f"toe.{k}", p
        for side, leg in self.legs.items():
            s = leg.sole
            for k in ("x_back", "x_front", "y_right", "y_left", "z"):
                yield f"legs.{side}.sole.{k}", Param(getattr(s, k), "m", s.source)
            for j in leg.joints:
                for k, p in leg.limits[j].items():
                    yield f"limits.{j}.{k}", p
        for j, p in self.locked.items():
            yield f"locked.{j}", p
        for k, p in self.mirror.items():
            yield f"mirror.{k}", p


def _number(x) -> bool:
    return not isinstance(x, bool) and isinstance(x, (int, float)) and math.isfinite(x)


def _table(raw, where: str, allowed) -> dict:
    if not isinstance(raw, dict):
        raise InputError(f"{where}: expected a table")
    unknown = sorted(set(raw) - set(allowed))
    if unknown:
        raise InputError(f"{where}.{unknown[0]}: unknown field")
    return raw


def _sole(raw, where: str, foot: str, xml_links: dict, urdf_name: str) -> Sole:
    if raw is None:  # from the foot's collision box
        link = xml_links.get(foot)
        boxes = [] if link is None else [c for c in link.findall("collision") if c.find("geometry/box") is not None]
        if len(boxes) != 1:
            raise InputError(f"{where}: missing (link {foot} has {len(boxes)} collision boxes, not 1: give the sole)")
        box = boxes[0]
        size = [float(s) for s in box.find("geometry/box").get("size").split()]
        origin = box.find("origin")
        xyz = [float(s) for s in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
        rpy = [float(s) for s in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
        if any(abs(a) > 1e-12 for a in rpy):
            raise InputError(f"{where}: the collision box of link {foot} is rotated (rpy {rpy}): give the sole")
        src = f"URDF {urdf_name}: <collision><box size=\"{' '.join(f'{s:g}' for s in size)}\"> of link {foot} at xyz {xyz}"
        s = Sole(xyz[0] - size[0] / 2, xyz[0] + size[0] / 2, xyz[1] - size[1] / 2, xyz[1] + size[1] / 2,
                 xyz[2] - size[2] / 2, src)
    else:
        _table(raw, where, ("x", "y", "z", "unit", "source"))
        for k in ("x", "y"):
            r = raw.get(k)
            if not (isinstance(r, list) and len(r) == 2 and all(map(_number, r)) and r[0] < r[1]):
                raise InputError(f"{where}.{k}: expected [min, max] in m with min < max, got {r!r}")
        if not _number(raw.get("z")):
            raise InputError(f"{where}.z: expected a finite number (m), got {raw.get('z')!r}")
        z = read_param({"value": raw["z"], **{k: raw[k] for k in ("unit", "source") if k in raw}}, where, "m")
        s = Sole(float(raw["x"][0]), float(raw["x"][1]), float(raw["y"][0]), float(raw["y"][1]), z.value, z.source)
    if not (s.x_back <= 0.0 <= s.x_front and s.y_right <= 0.0 <= s.y_left):
        raise InputError(f"{where}: the rectangle x [{s.x_back:g}, {s.x_front:g}] x y [{s.y_right:g}, {s.y_left:g}] m "
                         f"does not enclose the origin of the foot frame {foot}")
    return s


def _limits(model, j: int, name: str, xml_joint, extra: dict, urdf_name: str) -> dict[str, Param]:
    """lower, upper, velocity, effort of leg joint ``name``: the description's ``[limits.<name>]``,
    else the URDF's (a missing or non-positive velocity or effort is an error)."""
    given = _table(extra.get(name, {}), f"limits.{name}", LIMIT_KEYS)
    lim = xml_joint.find("limit")
    out = {}
    for k in LIMIT_KEYS:
        where = f"limits.{name}.{k}"
        if k in given:
            out[k] = read_param(given[k], where, LIMIT_UNITS[k], positive=k in ("velocity", "effort"))
            continue
        text = None if lim is None else lim.get(k)
        try:
            value = None if text is None else float(text)
        except ValueError:
            raise InputError(f"{where}: URDF joint {name} has <limit {k}=\"{text}\">, not a number") from None
        if value is None or not math.isfinite(value) or (k in ("velocity", "effort") and not value > 0):
            raise InputError(f"{where}: missing (URDF joint {name} has no {k} limit: give it with its source)")
        out[k] = Param(value, LIMIT_UNITS[k], f"URDF {urdf_name}: <limit {k}> of joint {name}")
    if not out["lower"].value < out["upper"].value:
        raise InputError(f"limits.{name}: lower {out['lower'].value} must be below upper {out['upper'].value}")
    return out


def _joint_or_root(model, j: int) -> str:
    """Joint j's name, or for the root joint 1 the root link's ("the root link pelvis")."""
    if j != 1:
        return model.names[j]
    return "the root link " + next(f.name for f in model.frames if f.parentJoint == 1 and f.type == pin.FrameType.BODY)


def _leg(raw, side: str, model, xml_links, xml_joints, extra, urdf_name) -> Leg:
    where = f"legs.{side}"
    _table(raw, where, ("joints", "foot", "sole"))
    joints = raw.get("joints")
    if not isinstance(joints, dict) or not joints:
        raise InputError(f"{where}.joints: expected a table {{role = \"URDF joint\"}} from the hip to the ankle")
    prev = 1
    for role, name in joints.items():
        key = f"{where}.joints.{role}"
        if role not in ROLES:
            raise InputError(f"{key}: unknown role (expected one of {', '.join(ROLES)})")
        if not isinstance(name, str) or not model.existJointName(name):
            raise InputError(f"{key}: the URDF has no joint {name!r}")
        j = model.getJointId(name)
        if model.joints[j].shortname() not in ("JointModelRX", "JointModelRY", "JointModelRZ",
                                              "JointModelRevoluteUnaligned"):
            raise InputError(f"{key}: URDF joint {name} is not a revolute joint with limits "
                             f"({model.joints[j].shortname()})")
        if model.parents[j] != prev:
            parent, want = (_joint_or_root(model, i) for i in (model.parents[j], prev))
            raise InputError(f"{key}: URDF joint {name} hangs from {parent}, not {want} "
                             f"(a leg is a chain from the pelvis to its foot, listed from the hip)")
        prev = j
    foot = raw.get("foot")
    if not isinstance(foot, str) or not model.existFrame(foot, pin.FrameType.BODY):
        raise InputError(f"{where}.foot: the URDF has no link {foot!r}")
    if model.frames[model.getFrameId(foot, pin.FrameType.BODY)].parentJoint != prev:
        raise InputError(f"{where}.foot: link {foot} is not carried by the leg's last joint {model.names[prev]}")
    sole = _sole(raw.get("sole"), f"{where}.sole", foot, xml_links, urdf_name)
    limits = {n: _limits(model, model.getJointId(n), n, xml_joints[n], extra, urdf_name) for n in joints.values()}
    return Leg(side, tuple(joints), tuple(joints.values()), foot, sole, limits)


def is_description(path: str | Path) -> bool:
    """Whether ``path`` is a biped description (a TOML file with a ``[biped]`` table), not a parameter
    file of the Hydroid's kind (``[robot]``): for ``--robot`` to tell them apart."""
    from gaitopt.inputs import read_text

    try:
        return isinstance(tomllib.loads(read_text(path, "robot file")).get("biped"), dict)
    except (InputError, OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False


def load_description(path: str | Path) -> BipedDescription:
    """Read a biped description and validate it against its URDF (see the module docstring)."""
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise InputError(f"cannot read biped description {path}: {e.strerror or e}") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise InputError(f"{path}: invalid TOML: {e}") from None
    unknown = sorted(set(doc) - {"biped", "toe", "legs", "locked", "limits", "mirror"})
    if unknown:
        raise InputError(f"{unknown[0]}: unknown section in {path.name}")
    robot = _table(doc.get("biped"), "biped", ("name", "urdf", "gravity", "friction"))
    name = robot.get("name", path.stem)
    if not isinstance(name, str) or not name.strip() or not name.isprintable():
        raise InputError(f"biped.name: expected a printable name, got {name!r}")
    urdf, urdf_source = resolve_urdf(robot.get("urdf"), path.parent)
    try:
        model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        tree = ET.parse(urdf).getroot()
    except Exception as e:  # pinocchio raises ValueError / RuntimeError, ElementTree ParseError
        raise InputError(f"biped.urdf: cannot build a model from {urdf}: {e}") from None
    xml_links = {e.get("name"): e for e in tree.findall("link")}
    xml_joints = {e.get("name"): e for e in tree.findall("joint")}
    gravity = read_param(robot.get("gravity"), "biped.gravity", "m/s^2", positive=True)
    friction = read_param(robot.get("friction"), "biped.friction", "-", positive=True)
    raw_toe = _table(doc.get("toe"), "toe", ("lower", "upper", "velocity"))
    toe = {"lower": read_param(raw_toe.get("lower"), "toe.lower", "rad"),
           "upper": read_param(raw_toe.get("upper"), "toe.upper", "rad"),
           "velocity": read_param(raw_toe.get("velocity"), "toe.velocity", "rad/s", positive=True)}
    if not toe["lower"].value < toe["upper"].value:
        raise InputError(f"toe: lower {toe['lower'].value} must be below upper {toe['upper'].value}")
    extra = doc.get("limits", {})
    if not isinstance(extra, dict):
        raise InputError("limits: expected a table {URDF joint = {lower, upper, velocity, effort}}")
    for n in extra:
        if not model.existJointName(n):
            raise InputError(f"limits.{n}: the URDF has no joint {n!r}")
    raw_legs = _table(doc.get("legs"), "legs", SIDES)
    legs = {}
    for side in SIDES:
        if side not in raw_legs:
            raise InputError(f"legs.{side}: missing")
        legs[side] = _leg(raw_legs[side], side, model, xml_links, xml_joints, extra, urdf.name)
    if legs["right"].roles != legs["left"].roles:
        raise InputError(f"legs.right.joints: roles {', '.join(legs['right'].roles)} differ from the left "
                         f"leg's {', '.join(legs['left'].roles)}")
    leg_names = {n: f"legs.{s}.joints.{r}" for s, leg in legs.items() for r, n in zip(leg.roles, leg.joints)}
    if len(leg_names) != 2 * len(legs["left"].joints):
        raise InputError("legs.right.joints: a URDF joint is in both legs")
    for n in extra:
        if n not in leg_names:
            raise InputError(f"limits.{n}: URDF joint {n} is not a leg joint")
    locked = _locked(doc.get("locked", {}), model, leg_names)
    raw_mirror = _table(doc.get("mirror", {}), "mirror", MIRROR_UNITS)
    mirror = {k: read_param(v, f"mirror.{k}", MIRROR_UNITS[k], positive=True) for k, v in raw_mirror.items()}
    desc = BipedDescription(name, path, urdf, urdf_source, gravity, friction, toe, legs, locked, model, mirror)
    _check_inertia(desc, leg_names)
    return desc


def _locked(raw, model, leg_names) -> dict[str, Param]:
    if not isinstance(raw, dict):
        raise InputError("locked: expected a table {URDF joint = {value, unit, source}}")
    for name in raw:
        if name != WILDCARD and not model.existJointName(name):
            raise InputError(f"locked.{name}: the URDF has no joint {name!r}")
    default = read_param(raw[WILDCARD], f"locked.{WILDCARD}") if WILDCARD in raw else None
    out = {}
    for j in range(2, model.njoints):
        name = model.names[j]
        if name in leg_names:
            if name in raw:
                raise InputError(f"locked.{name}: URDF joint {name} is a leg joint ({leg_names[name]})")
            continue
        key = f"locked.{name}" if name in raw else f"locked.{WILDCARD}"
        if name not in raw and default is None:
            raise InputError(f"locked.{name}: missing (URDF joint {name} is in no leg: lock it, or give locked.\"*\")")
        p = read_param(raw[name], key) if name in raw else default
        jm = model.joints[j]
        if jm.nv != 1:
            raise InputError(f"{key}: URDF joint {name} has {jm.nv} degrees of freedom: only 1-DoF joints can be locked")
        unit = "m" if jm.shortname().startswith(("JointModelP", "JointModelPrismatic")) else "rad"
        if p.unit != unit:
            raise InputError(f"{key}.unit: expected {unit!r} for URDF joint {name}, got {p.unit!r}")
        if jm.nq == 1:
            lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
            if not lo <= p.value <= hi:
                raise InputError(f"{key}: {p.value:g} {p.unit} is outside the URDF limits [{lo:g}, {hi:g}] of joint {name}")
        out[name] = p
    return out


def _check_inertia(desc: BipedDescription, leg_names: dict[str, str]) -> None:
    """Every moving body of the chain (a leg link with what is welded to it, the trunk) has a mass."""
    m = desc.model
    ids = {m.getJointId(n): key for n, key in leg_names.items()}
    carrier = welded_to(m, set(ids))
    mass = {j: 0.0 for j in [1, *ids]}
    for i, c in carrier.items():
        mass[c] += m.inertias[i].mass
    for j, mj in mass.items():
        if not mj > 0.0:
            key = ids.get(j, "biped.urdf")
            link = next((f.name for f in m.frames if f.parentJoint == j and f.type == pin.FrameType.BODY), "?")
            raise InputError(f"{key}: the body moved by URDF joint {m.names[j]} (link {link}) has no inertia "
                             f"(mass {mj:g} kg)")


__all__ = ["BipedDescription", "Leg", "Sole", "Param", "ROLES", "SIDES", "WILDCARD", "load_description", "is_description"]
