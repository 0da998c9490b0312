"""Re-rooting: the chain gaitopt's problems need, built from a pelvis-rooted URDF and its description.

``chain`` is a fixed-base Pinocchio model rooted at the stance toe, assembled joint by joint::

    world -(toe)-> stance foot -(st_<ankle role> ... st_<hip role>)-> trunk
          -(sw_<hip role> ... sw_<ankle role>)-> swing foot

Stance leg = the URDF's **right** leg, swing leg = the left, as for the Hydroid (its swing foot is at
y = +hip spacing, which the problems assume: ``step_width_max`` bounds the swing toe's y from above,
the first guess puts the swing toe at +hip spacing). The relabeling makes the choice immaterial.

World frame: the stance toe frame T, at the centre of the stance sole's front edge (the toe line),
with the stance foot frame's axes (x forward, y left, z the sole's normal, up); gravity is -g z.
Joint ``toe`` (passive) turns about the world y axis through the origin, q0 > 0 lifts the heel.
At q = 0 the robot stands as in the URDF's zero configuration (locked joints at their angles).

Reversing a joint. A URDF joint k with axis a (in its frame J_k) turns its distal body by R(a, q)
relative to the frame J_k^- fixed to its proximal body, J_k = J_k^- R(a, q_urdf). In the chain the
distal body is the parent; the chain joint keeps the frame J_k at q = 0 and the same axis line, and
carries the proximal body: its frame is J_k R(a, q_chain), fixed to the proximal body, hence equal to
J_k^- when R(a, q_chain) = R(a, -q_urdf): **q_chain = -q_urdf** on the stance leg (and so
torque_chain = -torque_urdf, power being invariant); q_chain = +q_urdf on the swing leg.

Bodies. The body of a chain joint is the union of the URDF bodies welded to it (a leg link with every
locked subtree hanging from it; the trunk: the pelvis with the waist, arms, head...). Its spatial
inertia is the sum of those bodies' inertias placed by the URDF model at the locked configuration,
expressed in the chain joint's frame. Every URDF frame is copied into the chain under its own name
(joint frames of leg joints as OP_FRAME, of locked joints as FIXED_JOINT), with the Hydroid's frames
``st_toe, st_heel, st_sole, st_sole_{fl,fr,bl,br}`` (and ``sw_*``) on the feet and ``trunk_center``
(the pelvis frame).

``floating``: the same robot with a free-flyer ``root_joint`` at the stance toe instead of the toe
joint (the toe angle becomes part of the base orientation), then the same actuated joints in the same
order, as ``Biped.floating``. Units: m, kg, rad, s, N, N.m.

Proven in tests/test_robot_reroot.py at random states (1e-9): every URDF frame's placement and
velocity, the mass and CoM, and RNEA against the URDF's own floating-base model driven so that its
stance foot moves as the chain's, with the chain's ground wrench applied to it (base residual ~0,
torques with the sign relation); the floating model against the chain; the relabeling (1e-12). The
convention is immaterial to the proofs: they also pass with STANCE, SWING = "left", "right".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from gaitopt.errors import InputError
from gaitopt.robot.description import BipedDescription, Param, load_description
from gaitopt.robot.urdf_model import joint_axis, welded_to
from gaitopt.robot.mirror import MIRROR_TOL, asymmetry, relabel_signs
from gaitopt.robot.model import Limits

STANCE, SWING = "right", "left"  #: the URDF legs in the stance and swing roles
FOOT_POINTS = ("toe", "heel", "sole", "sole_fl", "sole_fr", "sole_bl", "sole_br")
_UNIT = {(1, 0, 0): pin.JointModelRX, (0, 1, 0): pin.JointModelRY, (0, 0, 1): pin.JointModelRZ}


@dataclass(frozen=True)
class JointSource:
    """A chain joint and the URDF joint it stands for: q_chain = sign q_urdf (toe: urdf None)."""

    chain: str
    urdf: str | None
    sign: float
    role: str


@dataclass(frozen=True, eq=False)
class RerootedBiped:
    """The re-rooted biped: its two Pinocchio models and the facts a gait problem needs.

    Arrays are in chain order (``joint_names``: toe first). ``relabel_matrix`` E (na x na) maps the
    actuated coordinates at the end of a step to the next step's start: q'_{1:} = E q_{1:}.
    ``provenance`` maps every number's dotted name to its :class:`Param`."""

    description: BipedDescription
    chain: pin.Model
    floating: pin.Model
    joint_names: tuple[str, ...]
    actuated_names: tuple[str, ...]
    limits: Limits
    relabel_matrix: np.ndarray
    foot_length: float
    foot_width: float
    friction: float
    gravity: float
    mass: float
    joint_sources: tuple[JointSource, ...]
    bodies: dict[str, tuple[str, ...]]
    asymmetry: dict[str, float]
    provenance: dict[str, Param] = field(repr=False)

    @property
    def nq(self) -> int:
        return len(self.joint_names)

    @property
    def na(self) -> int:
        return len(self.actuated_names)

    @cached_property
    def hip_spacing(self) -> float:
        """Lateral distance (m) of the swing toe from the stance toe at q = 0 (the Hydroid's hip
        spacing: where the first guess puts the swing foot)."""
        d = self.chain.createData()
        pin.framesForwardKinematics(self.chain, d, self.neutral())
        return float(d.oMf[self.chain.getFrameId("sw_toe")].translation[1])

    def neutral(self) -> np.ndarray:
        return np.zeros(self.nq)

    def random_q(self, rng: np.random.Generator) -> np.ndarray:
        """A configuration drawn uniformly within the joint limits."""
        return rng.uniform(self.limits.lower, self.limits.upper)

    def relabel(self, q: np.ndarray, v: np.ndarray | None = None):
        """(q, v) at the end of a step -> the next step's start, q0 = 0, v0 = 0 (see ``Biped.relabel``)."""
        E = self.relabel_matrix
        qn = np.concatenate([[0.0], E @ np.asarray(q)[1:]])
        return qn if v is None else (qn, np.concatenate([[0.0], E @ np.asarray(v)[1:]]))

    def floating_q(self, q: np.ndarray) -> np.ndarray:
        """Floating-base configuration of the chain configuration q: base at the toe, rotated by q0 about y."""
        quat = pin.Quaternion(pin.utils.rotate("y", float(q[0])))
        return np.concatenate([[0.0, 0.0, 0.0], quat.coeffs(), q[1:]])

    def floating_v(self, v: np.ndarray) -> np.ndarray:
        """Floating-base velocity of the chain velocity v: base twist (local) = rotation q0dot about y."""
        return np.concatenate([[0.0, 0.0, 0.0, 0.0, float(v[0]), 0.0], v[1:]])

    def urdf_q(self, q: np.ndarray) -> np.ndarray:
        """The URDF model's configuration (``description.model``: free-flyer at the pelvis) of the chain
        configuration q: leg joints q_urdf = sign q_chain, locked joints at their angles, and the
        pelvis where the chain puts ``trunk_center``."""
        m = self.description.model
        out = self.description.locked_configuration()
        for s in self.joint_sources[1:]:
            out[m.idx_qs[m.getJointId(s.urdf)]] = s.sign * q[self.joint_names.index(s.chain)]
        d = self.chain.createData()
        pin.framesForwardKinematics(self.chain, d, q)
        out[:7] = pin.SE3ToXYZQUAT(d.oMf[self.chain.getFrameId("trunk_center")])
        return out


def _joint_model(axis: np.ndarray):
    key = tuple(int(round(c)) for c in axis)
    if key in _UNIT and np.allclose(axis, key, atol=0.0, rtol=0.0):
        return _UNIT[key]()
    return pin.JointModelRevoluteUnaligned(axis)


@dataclass
class _Chain:
    """The chain under construction: the URDF model at its locked configuration and the new model.

    ``W`` maps a chain joint id to its frame at q = 0 in the pelvis coordinates, ``owner`` a URDF joint
    (whose body a chain joint carries) to that chain joint, ``T`` is the stance toe frame.
    """

    desc: BipedDescription
    floating: bool
    m: pin.Model = field(default_factory=pin.Model)
    W: dict = field(default_factory=dict)
    owner: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        desc = self.desc
        self.m0 = desc.model
        self.d0 = self.m0.createData()
        pin.forwardKinematics(self.m0, self.d0, desc.locked_configuration())
        pin.updateFramePlacements(self.m0, self.d0)
        self.st, self.sw = desc.legs[STANCE], desc.legs[SWING]
        self.st_ids = [self.m0.getJointId(n) for n in self.st.joints]
        self.sw_ids = [self.m0.getJointId(n) for n in self.sw.joints]
        self.carrier = welded_to(self.m0, set(self.st_ids) | set(self.sw_ids))
        self.foot = {s: self.d0.oMf[self.m0.getFrameId(desc.legs[s].foot, pin.FrameType.BODY)]
                     for s in (STANCE, SWING)}
        self.T = self.foot[STANCE] * pin.SE3(np.eye(3), self.st.sole.points()["toe"])
        self.m.name = desc.name
        self.m.gravity.linear = np.array([0.0, 0.0, -desc.gravity.value])

    def add(self, parent: int, jmodel, frame: pin.SE3, name: str, lim) -> int:
        """Append a joint whose frame at q = 0 is ``frame`` (pelvis coordinates); limits (effort,
        velocity, lower, upper) or None."""
        placement = (self.W[parent] if parent else self.T).actInv(frame)
        if lim is None:
            j = self.m.addJoint(parent, jmodel, placement, name)
        else:
            j = self.m.addJoint(parent, jmodel, placement, name, *(np.array([x]) for x in lim))
        self.W[j] = frame
        self.m.addJointFrame(j)
        return j

    def joints(self) -> None:
        """The toe (or free flyer), the stance leg reversed (q_chain = -q_urdf), the swing leg."""
        st, sw, d0 = self.st, self.sw, self.d0
        toe = self.desc.toe
        if self.floating:
            j = self.add(0, pin.JointModelFreeFlyer(), self.T, "root_joint", None)
        else:
            j = self.add(0, pin.JointModelRY(), self.T, "toe",
                         (0.0, toe["velocity"].value, toe["lower"].value, toe["upper"].value))
        self.owner[self.st_ids[-1]] = j
        for k in reversed(range(len(self.st_ids))):  # ankle -> hip; chain joint k carries URDF body k - 1
            ju = self.st_ids[k]
            lim = st.limits[st.joints[k]]
            j = self.add(j, _joint_model(joint_axis(d0, ju)), d0.oMi[ju], f"st_{st.roles[k]}",
                         (lim["effort"].value, lim["velocity"].value, 0.0 - lim["upper"].value, 0.0 - lim["lower"].value))
            self.owner[self.st_ids[k - 1] if k > 0 else 1] = j
        for k, ju in enumerate(self.sw_ids):  # hip -> ankle
            lim = sw.limits[sw.joints[k]]
            j = self.add(j, _joint_model(joint_axis(d0, ju)), d0.oMi[ju], f"sw_{sw.roles[k]}",
                         (lim["effort"].value, lim["velocity"].value, lim["lower"].value, lim["upper"].value))
            self.owner[ju] = j

    def bodies(self) -> None:
        """Each chain body: the URDF bodies welded to it, in the chain joint's frame."""
        for c in range(1, self.m.njoints):
            Y = pin.Inertia.Zero()
            for i, ci in self.carrier.items():
                if self.owner[ci] == c:
                    Y += self.d0.oMi[i].act(self.m0.inertias[i])
            self.m.appendBodyToJoint(c, self.W[c].actInv(Y), pin.SE3.Identity())

    def frame(self, name: str, c: int, placement: pin.SE3, ftype) -> None:
        self.m.addFrame(pin.Frame(name, c, self.W[c].actInv(placement), ftype), False)

    def frames(self) -> None:
        """Every URDF frame under its own name, then the feet's points and ``trunk_center``."""
        m0, d0 = self.m0, self.d0
        legs = set(self.st_ids) | set(self.sw_ids)
        own = [f"{p}_{n}" for p in ("st", "sw") for n in FOOT_POINTS] + ["trunk_center", "toe"] + list(self.m.names)
        for fid, f in enumerate(m0.frames):
            if fid == 0 or f.name == "root_joint":
                continue
            if f.name in own:
                raise InputError(f"biped.urdf: the URDF has a frame {f.name!r}, a name the chain reserves")
            ftype = f.type
            if ftype == pin.FrameType.JOINT:
                ftype = pin.FrameType.OP_FRAME if f.parentJoint in legs else pin.FrameType.FIXED_JOINT
            self.frame(f.name, self.owner[self.carrier[f.parentJoint]], d0.oMf[fid], ftype)
        for s, prefix in ((STANCE, "st"), (SWING, "sw")):
            c = self.owner[self.st_ids[-1]] if s == STANCE else self.owner[self.sw_ids[-1]]
            for name, p in self.desc.legs[s].sole.points().items():
                self.frame(f"{prefix}_{name}", c, self.foot[s] * pin.SE3(np.eye(3), p), pin.FrameType.OP_FRAME)
        self.frame("trunk_center", self.owner[1], pin.SE3.Identity(), pin.FrameType.OP_FRAME)
        if self.floating:
            self.frame("toe", 1, self.T, pin.FrameType.FIXED_JOINT)


def build(desc: BipedDescription, floating: bool = False) -> pin.Model:
    """The chain (``floating`` False) or the floating model of a description (module docstring)."""
    chain = _Chain(desc, floating)
    chain.joints()
    chain.bodies()
    chain.frames()
    return chain.m


def body_links(model: pin.Model) -> dict[str, tuple[str, ...]]:
    """Chain joint name -> the URDF links (BODY frames) its body welds together."""
    return {model.names[c]: tuple(f.name for f in model.frames if f.parentJoint == c and f.type == pin.FrameType.BODY)
            for c in range(1, model.njoints)}


def reroot(desc: BipedDescription) -> RerootedBiped:
    """Re-root a validated description (raises InputError if its legs are not mirror images)."""
    signs = relabel_signs(desc)  # refuses a robot whose legs are not mirror images
    chain, floating = build(desc), build(desc, floating=True)
    names = tuple(chain.names[1:])
    st, sw = desc.legs[STANCE], desc.legs[SWING]
    sources = [JointSource("toe", None, 1.0, "toe")]
    sources += [JointSource(f"st_{r}", n, -1.0, r) for r, n in reversed(list(zip(st.roles, st.joints)))]
    sources += [JointSource(f"sw_{r}", n, 1.0, r) for r, n in zip(sw.roles, sw.joints)]
    assert tuple(s.chain for s in sources) == names
    na = len(names) - 1
    E = np.zeros((na, na))
    for k, s in enumerate(sources[1:]):
        E[k, na - 1 - k] = signs[s.role]
    arrays = [chain.lowerPositionLimit.copy(), chain.upperPositionLimit.copy(), chain.velocityLimit.copy(),
              chain.effortLimit.copy(), E]
    for a in arrays:
        a.setflags(write=False)
    sole = desc.legs[STANCE].sole
    mass = float(sum(Y.mass for Y in chain.inertias))
    prov = dict(desc.all_params())
    prov["toe.torque"] = Param(0.0, "N.m", "paper text: passive toe, no torque (eq. (6))")
    prov["chain.mass"] = Param(mass, "kg", f"URDF {desc.urdf.name}: sum of the <inertial> masses")
    prov["chain.foot_length"] = Param(sole.length, "m", "the stance sole: x_front - x_back")
    prov["chain.foot_width"] = Param(sole.width, "m", "the stance sole: y_left - y_right")
    return RerootedBiped(desc, chain, floating, names, names[1:], Limits(*arrays[:4]), E, sole.length, sole.width,
                         desc.friction.value, desc.gravity.value, mass, tuple(sources), body_links(chain),
                         asymmetry(desc), prov)


def load_rerooted(path: str | Path) -> RerootedBiped:
    """Load a biped description (TOML) and re-root its URDF."""
    return reroot(load_description(path))


__all__ = ["RerootedBiped", "JointSource", "build", "reroot", "load_rerooted", "body_links",
           "STANCE", "SWING", "FOOT_POINTS", "MIRROR_TOL"]
