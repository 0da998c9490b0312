"""The robot as the figures need it, from the URDF named in a result file (no re-solve).

Mass, joint limits (angles, torques) and the stance-foot sole come from the Pinocchio model of the
URDF; gravity, friction and the trunk length from the parameter file beside it (``<urdf stem>.toml``)
when there is one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from gaitopt.errors import InputError
from gaitopt.provenance import repo_root
from gaitopt.robot.urdf import JOINT_NAMES

#: Joint frames drawn in the stick diagram (Pinocchio names a joint's frame after the joint).
JOINT_POINTS = ("st_ankle_pitch", "st_knee", "st_hip_pitch", "sw_hip_pitch", "sw_knee", "sw_ankle_pitch")
#: Operational frames of the URDF used by the figures.
FRAME_POINTS = ("st_toe", "st_heel", "sw_toe", "sw_heel", "trunk_center",
                "st_sole_fl", "st_sole_fr", "st_sole_bl", "st_sole_br")


def resolve_urdf(urdf: str) -> Path:
    """The URDF path of a result file: absolute, or relative to the repository root."""
    p = Path(urdf)
    return p if p.is_absolute() else repo_root() / p


@dataclass
class PlotModel:
    """Kinematics and limits of the chain for drawing."""

    urdf: Path
    model: pin.Model
    mass: float  #: kg
    gravity: float  #: m/s^2
    friction: float | None  #: Coulomb coefficient used by the optimisation, if known
    trunk_length: float | None  #: m, hips to shoulders (None: draw the trunk up to its centre of mass)
    lower: np.ndarray  #: (15,) rad
    upper: np.ndarray  #: (15,) rad
    torque: np.ndarray  #: (15,) N.m
    foot_x: tuple[float, float]  #: stance sole extent along x (m, relative to the toe, q = 0)
    foot_y: tuple[float, float]  #: stance sole extent along y

    def __post_init__(self):
        self.data = self.model.createData()
        self._jid = {n: self.model.getJointId(n) for n in JOINT_POINTS}
        self._fid = {n: self.model.getFrameId(n) for n in FRAME_POINTS}
        self._trunk_joint = self.model.getJointId("st_hip_yaw")  # the trunk hangs from it
        com = self.model.inertias[self._trunk_joint].lever  # trunk CoM in the trunk frame
        centre = self.model.frames[self._fid["trunk_center"]].placement.translation
        self._trunk_top = centre + np.array([0.0, 0.0, self.trunk_length if self.trunk_length
                                             else com[2] - centre[2]])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.model.names[1:])

    def points(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World positions (3,) of the drawn points at configuration q, plus ``trunk_top`` and ``com``."""
        q = np.asarray(q, dtype=float)
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        out = {n: self.data.oMi[j].translation.copy() for n, j in self._jid.items()}
        out.update({n: self.data.oMf[f].translation.copy() for n, f in self._fid.items()})
        out["trunk_top"] = self.data.oMi[self._trunk_joint].act(self._trunk_top)
        out["com"] = pin.centerOfMass(self.model, self.data, q).copy()
        return out


def load_plot_model(urdf: str) -> PlotModel:
    """Build the model of the URDF named in a result file. Raises InputError when it cannot be used."""
    path = resolve_urdf(urdf)
    if not path.is_file():
        raise InputError(f"model URDF not found: {path} (model.urdf = {urdf!r})")
    try:
        model = pin.buildModelFromUrdf(str(path))
    except Exception as e:  # pinocchio raises ValueError / RuntimeError on a bad file
        raise InputError(f"cannot build a model from {path}: {' '.join(str(e).split())}") from None
    names = tuple(model.names[1:])
    if names != JOINT_NAMES:
        raise InputError(f"{path}: joints are not the biped chain {JOINT_NAMES}")
    for n in FRAME_POINTS:
        if not model.existFrame(n):
            raise InputError(f"{path}: frame {n!r} missing")

    gravity, friction, trunk_length = float(np.linalg.norm(model.gravity.linear)), None, None
    toml = path.with_suffix(".toml")
    if toml.is_file():
        from gaitopt.robot.params import load_params

        params = load_params(toml)
        gravity, friction = params.gravity, params.friction
        trunk_length = params.segments["trunk_length"].value

    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    corners = np.array([data.oMf[model.getFrameId(f"st_sole_{c}")].translation for c in ("fl", "fr", "bl", "br")])
    return PlotModel(
        urdf=path, model=model, mass=float(pin.computeTotalMass(model)), gravity=gravity,
        friction=friction, trunk_length=trunk_length,
        lower=np.array(model.lowerPositionLimit), upper=np.array(model.upperPositionLimit),
        torque=np.array(model.effortLimit),
        foot_x=(float(corners[:, 0].min()), float(corners[:, 0].max())),
        foot_y=(float(corners[:, 1].min()), float(corners[:, 1].max())),
    )
