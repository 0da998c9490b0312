"""The biped: its parameters, its Pinocchio models and the facts a gait problem needs.

Two Pinocchio models of the same URDF:

* ``chain``: fixed base, 15 revolute joints ``q = (q0, q1..q14)`` rooted at the stance toe (joint 1 is
  the passive toe, hanging from the world at the origin). Used for single support (flat foot: q0 = 0;
  toe rotation: q0 free).
* ``floating``: a free-flyer at the stance toe plus the 14 motorised joints (the toe joint is locked:
  keeping both would give the same axis twice and a singular mass matrix; the toe angle becomes part of
  the base orientation). Used for the impact (paper eq. (12), X = (X0, alpha0, q) in R^20).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from gaitopt.errors import InputError
from gaitopt.inputs import check_regular, read_bytes
from gaitopt.robot.params import RobotParams, load_params
from gaitopt.robot.urdf import AXIS_SIGN, JOINT_NAMES, generate_urdf, joint_limits

NQ = 15  #: the Hydroid's chain coordinates (toe + 14 motorised); other modules use :class:`Dims`
NA = 14  #: the Hydroid's motorised joints


@dataclass(frozen=True)
class Dims:
    """Sizes that follow from a biped's chain: ``nq`` chain coordinates (the passive toe q0 first, then
    the ``na = nq - 1`` motorised joints), ``nv_float = nq + 5`` floating-base velocity components (a
    6-D base twist and the motorised joints; the toe joint is locked in the floating model), and the
    per-point state z = (q, v, a) of ``nz = 3 nq`` values. The Hydroid: nq = 15, na = 14, nv_float = 20.
    Every module outside :mod:`gaitopt.robot` takes its sizes from here, never from a literal."""

    nq: int

    @property
    def na(self) -> int:
        return self.nq - 1

    @property
    def nv_float(self) -> int:
        return self.nq + 5

    @property
    def nz(self) -> int:
        return 3 * self.nq


@dataclass(frozen=True)
class Limits:
    """Per-joint bounds of the chain, arrays of shape (15,): angles (rad), speeds (rad/s), torques (N.m)."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    torque: np.ndarray


class Biped:
    """A biped's chain rooted at the stance toe and the facts a gait problem needs.

    Two kinds of robot file: a Hydroid parameter file (7 bodies, 15 joints; its URDF generated beside
    it: :func:`load_biped`), or a biped description of any flat-footed URDF robot
    (:mod:`gaitopt.robot.description`, re-rooted by :mod:`gaitopt.robot.reroot`: :meth:`from_description`).
    Either way: ``chain`` (fixed base, joints ``toe`` then the stance leg ankle to hip, then the swing leg
    hip to ankle), ``floating`` (a free-flyer at the stance toe and the actuated joints), the joint
    names, limits (rad, rad/s, N.m) and the relabeling E; the frames ``st_toe``, ``st_sole``,
    ``st_sole_{fl,fr,bl,br}``, ``sw_*`` and ``trunk_center``. ``source`` is the robot file; ``params``
    the Hydroid parameters (None for a description)."""

    def __init__(self, params: RobotParams, urdf_path: Path):
        self.params, self.description = params, None
        self.urdf_path = Path(urdf_path)
        try:
            self.chain = pin.buildModelFromUrdf(str(self.urdf_path))
        except Exception as e:  # pinocchio raises ValueError / RuntimeError on a bad file
            raise InputError(f"cannot build a model from {self.urdf_path}: {e}") from None
        names = tuple(self.chain.names[1:])
        if names != JOINT_NAMES:
            raise InputError(f"{self.urdf_path}: joints {names} are not the biped chain {JOINT_NAMES}")
        full = pin.buildModelFromUrdf(str(self.urdf_path), pin.JointModelFreeFlyer())
        self.floating = pin.buildReducedModel(full, [full.getJointId("toe")], pin.neutral(full))
        for m in (self.chain, self.floating):
            m.gravity.linear = np.array([0.0, 0.0, -params.gravity])
        p = params
        lo, hi = zip(*(joint_limits(p, n) for n in JOINT_NAMES))
        kinds = ["toe"] + [n[3:] for n in JOINT_NAMES[1:]]
        limits = Limits(np.array(lo), np.array(hi), np.array([p.joints[k].velocity.value for k in kinds]),
                        np.array([p.joints[k].torque.value for k in kinds]))
        na = len(JOINT_NAMES) - 1
        E = np.zeros((na, na))  # see relabel_matrix
        for k in range(na):
            E[k, na - 1 - k] = AXIS_SIGN[p.joints[JOINT_NAMES[1 + k][3:]].axis]
        seg = p.segments
        self._set(p.name, p.path, JOINT_NAMES, limits, E, p.gravity, p.friction, p.foot_length, p.foot_width,
                  p.pelvis["hip_spacing"].value, seg["shank_length"].value + seg["thigh_length"].value,
                  p.foot["ankle_height"].value, seg["trunk_length"].value)

    @classmethod
    def from_description(cls, path) -> "Biped":
        """The biped of a description file (any flat-footed URDF robot, re-rooted at the stance toe)."""
        from gaitopt.robot.reroot import load_rerooted

        rb = load_rerooted(path)
        self = cls.__new__(cls)
        self.params, self.description = None, rb.description
        self.urdf_path = Path(rb.description.urdf)
        self.chain, self.floating = rb.chain, rb.floating
        d = self.chain.createData()
        pin.forwardKinematics(self.chain, d, np.zeros(len(rb.joint_names)))
        j_hip = 1 + len(rb.actuated_names) // 2  # the last stance joint: it carries the trunk
        ankle, hip = d.oMi[2].translation, d.oMi[j_hip].translation
        pin.updateFramePlacements(self.chain, d)
        com = d.oMi[j_hip].act(self.chain.inertias[j_hip].lever)  # the trunk's centre of mass, q = 0
        centre = d.oMf[self.chain.getFrameId("trunk_center")].translation
        self._set(rb.description.name, Path(rb.description.path), tuple(rb.joint_names), rb.limits,
                  np.asarray(rb.relabel_matrix), rb.gravity, rb.friction, rb.foot_length, rb.foot_width,
                  rb.hip_spacing, float(np.linalg.norm(hip - ankle)), float(ankle[2]),
                  max(2.0 * float(com[2] - centre[2]), 0.05))  # drawn: twice the trunk's CoM above the pelvis
        return self

    def _set(self, name, source, joint_names, limits, E, gravity, friction, foot_length, foot_width, hip_spacing,
             leg_length, ankle_height, trunk_length) -> None:
        self.name, self.source = str(name), Path(source)
        self.joint_names, self.actuated_names = tuple(joint_names), tuple(joint_names[1:])
        self.limits, self._relabel = limits, E
        self.gravity, self.friction = float(gravity), float(friction)
        self.foot_length, self.foot_width, self.hip_spacing = float(foot_length), float(foot_width), float(hip_spacing)
        self.leg_length, self.ankle_height = float(leg_length), float(ankle_height)
        #: hips to shoulders (m), or None (the figures draw the trunk up to its centre of mass)
        self.trunk_length = None if trunk_length is None else float(trunk_length)

    # --- names and sizes ---------------------------------------------------------------------------
    @property
    def dims(self) -> Dims:
        """The chain's sizes (:class:`Dims`)."""
        return Dims(len(self.joint_names))

    def joint_index(self, leg: str, role: str) -> int:
        """Index in q of the joint ``role`` (e.g. "knee", "hip_pitch", "ankle_pitch") of ``leg`` ("st" the
        stance leg, "sw" the swing leg); InputError if the robot has no such joint."""
        name = f"{leg}_{role}"
        if name not in self.joint_names:
            raise InputError(f"robot {self.name} has no joint {name!r}")
        return self.joint_names.index(name)

    @cached_property
    def mass(self) -> float:
        """Total mass (kg), from the Pinocchio model."""
        return float(sum(I.mass for I in self.chain.inertias))

    def frame_id(self, name: str, model: pin.Model | None = None) -> int:
        model = self.chain if model is None else model
        if not model.existFrame(name):
            raise InputError(f"unknown frame {name!r}")
        return model.getFrameId(name)

    # --- relabeling (paper eqs. (15)-(17)) -------------------------------------------------------------
    @property
    def relabel_matrix(self) -> np.ndarray:
        """E (na x na): new motorised coordinates from the old ones after the legs swap roles.

        For the Hydroid: reversing the chain maps joint k to joint nq - k (k = 1..na) and negates its angle;
        mirroring in the sagittal plane negates the angle of x and z (roll, yaw) axes again. Hence
        ``q'_k = s_k q_{nq-k}`` with s = -1 for pitch (y) joints and +1 for roll and yaw joints. E is an
        involution (E E = I). Proven geometrically in tests/test_robot_relabel.py; for a description's
        robot derived from its legs (:mod:`gaitopt.robot.mirror`) and proven in tests/test_robot_reroot.py.
        """
        return self._relabel

    def relabel(self, q: np.ndarray, v: np.ndarray | None = None):
        """(q, v) of the chain (nq,) at the end of a step -> the next step's start, with q0 = 0, v0 = 0.

        ``v`` must be the post-impact chain velocity relative to the landing foot (which is at rest)."""
        E = self.relabel_matrix
        qn = np.concatenate([[0.0], E @ np.asarray(q)[1:]])
        if v is None:
            return qn
        return qn, np.concatenate([[0.0], E @ np.asarray(v)[1:]])

    # --- pinocchio helpers -------------------------------------------------------------------------------
    def floating_q(self, q: np.ndarray) -> np.ndarray:
        """Floating-base configuration (nq + 6,) of the chain configuration q (nq,): base at the toe, rotated
        by q0 about y."""
        quat = pin.Quaternion(pin.utils.rotate("y", float(q[0])))
        return np.concatenate([[0.0, 0.0, 0.0], quat.coeffs(), q[1:]])

    def floating_v(self, v: np.ndarray) -> np.ndarray:
        """Floating-base velocity (nq + 5,) of the chain velocity v (nq,): base twist = rotation about the
        toe line at q0dot (local frame of the base, whose origin is on the toe line)."""
        return np.concatenate([[0.0, 0.0, 0.0, 0.0, float(v[0]), 0.0], v[1:]])

    def neutral(self) -> np.ndarray:
        return np.zeros(self.dims.nq)

    def random_q(self, rng: np.random.Generator) -> np.ndarray:
        """A configuration drawn uniformly within the joint limits."""
        return rng.uniform(self.limits.lower, self.limits.upper)


def urdf_path_for(params_path: Path) -> Path:
    """The generated URDF lives beside its parameter file, with the same stem."""
    return Path(params_path).with_suffix(".urdf")


def check_urdf_current(params: RobotParams, urdf: Path) -> None:
    """Prove that ``urdf`` is the generation of ``params``: its text equals ``generate_urdf(params)``.

    The parameter file is the single source of truth and the URDF beside it is derived from it. An edited
    parameter file with the old URDF would load silently with the old masses and lengths (the model reads
    the URDF). Comparing texts costs about 1.5 ms (generation is string formatting), so the check runs on
    every load; generating into a cache instead would leave the committed URDF, which other tools read,
    free to go stale. Raises InputError (one line naming both files and the fix) if the URDF is missing,
    unreadable or stale.
    """
    fix = f"run `python scripts/generate_urdf.py {params.path}`"
    expected = generate_urdf(params).encode()
    if not os.path.exists(urdf):
        raise InputError(f"{urdf} missing: {fix}")
    check_regular(urdf, "URDF")  # before it is opened: a FIFO would hang the read
    stale = os.stat(urdf).st_size != len(expected) or read_bytes(urdf, "URDF", len(expected)) != expected
    if stale:
        raise InputError(f"{urdf} is not the generation of {params.path} (stale URDF): {fix}")


def load_biped(params_path: str | Path) -> Biped:
    """Load a robot file: a biped description (:meth:`Biped.from_description`), or a Hydroid parameter
    file and its URDF, after proving the URDF is the file's generation.

    Raises InputError for a bad file, or a missing or stale URDF (see check_urdf_current)."""
    from gaitopt.robot.description import is_description

    if is_description(params_path):
        return Biped.from_description(params_path)
    params = load_params(params_path)
    urdf = urdf_path_for(params.path)
    check_urdf_current(params, urdf)
    return Biped(params, urdf)


#: environment variable naming the default robot's parameter file (unset: the calibrated Hydroid)
ROBOT_ENV = "GAITOPT_ROBOT"


def default_params_path() -> Path:
    """The robot of every command and problem that is given none: ``$GAITOPT_ROBOT`` if set (a path to a
    parameter file), else ``problems/hydroid/hydroid.toml`` (the calibrated Hydroid)."""
    from gaitopt.provenance import problems_dir

    env = os.environ.get(ROBOT_ENV)
    return Path(env) if env else problems_dir() / "hydroid" / "hydroid.toml"


__all__ = ["Biped", "Dims", "Limits", "load_biped", "check_urdf_current", "urdf_path_for", "generate_urdf", "NQ", "NA", "default_params_path"]
