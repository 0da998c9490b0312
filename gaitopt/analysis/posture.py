"""The trunk's posture over a step: how far a gait leans the trunk, which the paper's constraints leave free.

The trunk carries about 70 % of the robot's mass, and no constraint of the paper bounds its orientation
(only its frontal inclination at the double support, as one of the spline method's parameters). Leaning
it is one of the optimiser's cheapest levers: this robot's cheapest gaits B lean it 45-58 deg forward
(README, Findings). :func:`trunk_posture` measures it on a result's verification grid, with Pinocchio:

* pitch: the trunk axis' forward lean in the sagittal plane, atan2(z_x, z_z), deg (forward > 0);
* roll: its lean to the left in the frontal plane, atan2(z_y, z_z), deg;
* tilt: its angle from the vertical, acos(z_z), deg: the quantity ``GaitSpec.max_trunk_tilt`` bounds;

with z = R_trunk e_z the trunk's long axis (the ``trunk_center`` frame's z) in world axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitopt.verify.sampling import Kinematics


@dataclass(frozen=True)
class TrunkPosture:
    """Ranges over the step's samples, deg."""

    pitch: tuple[float, float]  #: (min, max) forward lean
    roll: tuple[float, float]  #: (min, max) lean to the left
    max_tilt: float  #: the largest angle from the vertical

    def line(self) -> str:
        return (f"trunk pitch {self.pitch[0]:.1f} to {self.pitch[1]:.1f} deg, roll {self.roll[0]:.1f} to "
                f"{self.roll[1]:.1f} deg, tilt at most {self.max_tilt:.1f} deg")


def trunk_axes(biped, Q: np.ndarray) -> np.ndarray:
    """The trunk's long axis in world axes at each configuration of Q (n, nq) -> (n, 3)."""
    kin = Kinematics(biped)
    return np.array([kin.placement("trunk_center", q)[1][:, 2] for q in np.asarray(Q, dtype=float)]).reshape(-1, 3)


def trunk_posture(result, biped=None) -> TrunkPosture:
    """The posture of a :class:`~gaitopt.result.file.ResultFile`'s step on its verification grid (its own
    robot unless ``biped`` is given)."""
    z = trunk_axes(biped or result.biped(), result.trajectory.q)
    pitch = np.degrees(np.arctan2(z[:, 0], z[:, 2]))
    roll = np.degrees(np.arctan2(z[:, 1], z[:, 2]))
    tilt = math.degrees(math.acos(float(np.clip(z[:, 2].min(), -1.0, 1.0))))
    return TrunkPosture((float(pitch.min()), float(pitch.max())), (float(roll.min()), float(roll.max())), tilt)


__all__ = ["TrunkPosture", "trunk_axes", "trunk_posture"]
