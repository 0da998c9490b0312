"""The robot as the figures need it, from a :class:`~gaitopt.robot.model.Biped` (no re-solve).

Any robot kind (a Hydroid parameter file or a biped description): the chain rooted at the stance toe,
its joint limits (rad, N.m), mass (kg), gravity (m/s^2), friction, the drawn trunk length (m) and the
stance sole's extent (m, from the ``st_sole_*`` frames at q = 0). The figures draw the joints by their
role: the ankle, knee and hip are the ``ankle_pitch``, ``knee`` and ``hip_pitch`` joint frames, which
every robot kind has (Pinocchio names a joint's frame after the joint). The robot comes from the
result's validated robot file (:meth:`gaitopt.plot.result.Result.biped`), never from ``model.urdf``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from gaitopt.errors import InputError

LEGS = ("st", "sw")  #: stance, swing
#: the joint roles drawn in the stick diagram, from the foot up
DRAWN_ROLES = ("ankle_pitch", "knee", "hip_pitch")
#: Joint frames drawn in the stick diagram (the joints of :data:`DRAWN_ROLES`).
JOINT_POINTS = ("st_ankle_pitch", "st_knee", "st_hip_pitch", "sw_hip_pitch", "sw_knee", "sw_ankle_pitch")
#: Operational frames of the chain used by the figures.
FRAME_POINTS = ("st_toe", "st_heel", "sw_toe", "sw_heel", "trunk_center",
                "st_sole_fl", "st_sole_fr", "st_sole_bl", "st_sole_br")
SOLE_CORNERS = ("fl", "fr", "bl", "br")


def leg_roles(joint_names) -> tuple[str, ...]:
    """The roles of the stance leg's joints (``st_<role>``), in chain order from the ankle: the rows of
    the joint figures (the Hydroid: ankle_twist, ankle_roll, ankle_pitch, knee, hip_pitch, hip_roll,
    hip_yaw; the G1: ankle_roll, ankle_pitch, knee, hip_yaw, hip_roll, hip_pitch)."""
    return tuple(n[3:] for n in joint_names if n.startswith("st_"))


def _check_frames(model: pin.Model, who: str) -> None:
    """InputError (one line) unless ``model`` has every frame the figures draw."""
    for n in (*JOINT_POINTS, *FRAME_POINTS):
        if not model.existFrame(n):
            raise InputError(f"{who}: frame {n!r} missing (the figures draw it)")


def trunk_height(model: pin.Model, trunk_length: float | None) -> float:
    """Height (m) of the drawn trunk's top above the ``trunk_center`` frame, along its z axis: the robot's
    ``trunk_length``, or when it has none (None or 0) the height of the trunk's centre of mass (that of
    the body carrying ``trunk_center``) in that frame."""
    if trunk_length:
        return float(trunk_length)
    centre = model.frames[model.getFrameId("trunk_center")]
    return float(centre.placement.actInv(model.inertias[centre.parentJoint].lever)[2])


@dataclass
class PlotModel:
    """Kinematics and limits of a robot's chain for drawing. Arrays are in chain order (nq,)."""

    name: str  #: the robot's name
    source: Path  #: the robot file (two models of the same file share their limits)
    model: pin.Model  #: the chain rooted at the stance toe
    mass: float  #: kg
    gravity: float  #: m/s^2
    friction: float | None  #: Coulomb coefficient used by the optimisation, if known
    trunk_length: float | None  #: m, drawn above the trunk centre (None: up to the trunk's centre of mass)
    lower: np.ndarray  #: (nq,) rad
    upper: np.ndarray  #: (nq,) rad
    torque: np.ndarray  #: (nq,) N.m
    foot_x: tuple[float, float]  #: stance sole extent along x (m, relative to the toe, q = 0)
    foot_y: tuple[float, float]  #: stance sole extent along y

    def __post_init__(self):
        _check_frames(self.model, f"robot {self.name} ({self.source})")
        self.data = self.model.createData()
        self._fid = {n: self.model.getFrameId(n) for n in (*JOINT_POINTS, *FRAME_POINTS)}
        self._trunk_top = np.array([0.0, 0.0, trunk_height(self.model, self.trunk_length)])  # trunk_center frame

    @classmethod
    def of(cls, biped) -> "PlotModel":
        """The drawing model of a :class:`~gaitopt.robot.model.Biped` (either robot kind)."""
        m = biped.chain
        _check_frames(m, f"robot {biped.name} ({biped.source})")
        data = m.createData()
        pin.framesForwardKinematics(m, data, np.zeros(m.nq))
        corners = np.array([data.oMf[m.getFrameId(f"st_sole_{c}")].translation for c in SOLE_CORNERS])
        L = biped.limits
        return cls(
            name=biped.name, source=Path(biped.source), model=m, mass=float(biped.mass),
            gravity=float(biped.gravity), friction=biped.friction, trunk_length=biped.trunk_length,
            lower=np.array(L.lower, dtype=float), upper=np.array(L.upper, dtype=float),
            torque=np.array(L.torque, dtype=float),
            foot_x=(float(corners[:, 0].min()), float(corners[:, 0].max())),
            foot_y=(float(corners[:, 1].min()), float(corners[:, 1].max())),
        )

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.model.names[1:])

    @property
    def roles(self) -> tuple[str, ...]:
        """The leg roles of the robot (:func:`leg_roles`): one row each in the joint figures."""
        return leg_roles(self.joint_names)

    def index(self, leg: str, role: str) -> int | None:
        """Index in q of joint ``<leg>_<role>`` (leg "st" or "sw"), or None if the robot has none."""
        name = f"{leg}_{role}"
        return self.joint_names.index(name) if name in self.joint_names else None

    def points(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World positions (3,) (m) of the drawn points at configuration q (nq,) rad, plus ``trunk_top``
        and ``com``."""
        q = np.asarray(q, dtype=float)
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        out = {n: self.data.oMf[f].translation.copy() for n, f in self._fid.items()}
        out["trunk_top"] = self.data.oMf[self._fid["trunk_center"]].act(self._trunk_top)
        out["com"] = pin.centerOfMass(self.model, self.data, q).copy()
        return out


def load_plot_model(res) -> PlotModel:
    """The drawing model of a :class:`~gaitopt.plot.result.Result`'s robot (:meth:`Result.biped`: its
    validated robot file, joint names checked). InputError (one line) when it cannot be used."""
    return PlotModel.of(res.biped())


__all__ = ["PlotModel", "load_plot_model", "leg_roles", "trunk_height", "JOINT_POINTS", "FRAME_POINTS",
           "DRAWN_ROLES", "LEGS"]
