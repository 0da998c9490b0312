"""How far the passive toe drifts when the robot is not the model: the plan's drift against the drift
that a small error in the robot's parameters causes.

The verification's drift (:func:`gaitopt.verify.underactuated.toe_drift`) simulates the toe's zero
dynamics with the actuated joints following the plan, on the model the plan was optimised for. A real
robot is that model only within its parameters' accuracy: a segment's mass m_i or centre of mass c_i
that is off changes the gravity and inertia terms of the zero dynamics, and the toe drifts from the plan
even when the plan is exact. :func:`drift_sensitivity` simulates the same plan on perturbed copies of the
model: each segment's mass (and rotational inertia) scaled by 1 + ``mass_rel``, and its centre of mass
moved by ``com_shift`` (m) along each axis of its body frame (the worst of +-x, +-y, +-z kept). The
drift a tolerance may accept is one the model cannot promise to be better than
(:data:`gaitopt.verify.check.DRIFT_TOLERANCE_M`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gaitopt.verify.underactuated import ToeDrift, toe_drift


@dataclass(frozen=True)
class DriftSensitivity:
    """plan: the plan's own drift; per segment (joint name of the body), the drift with its mass scaled
    (``mass``) and with its centre of mass moved (``com``, the worst direction)."""

    plan: ToeDrift
    mass: dict[str, ToeDrift]
    com: dict[str, ToeDrift]


class _Chain:
    """The one attribute :func:`toe_drift` reads of a biped."""

    def __init__(self, chain: pin.Model):
        self.chain = chain


def _perturbed(model: pin.Model, j: int, mass_scale: float = 1.0, shift=(0.0, 0.0, 0.0)) -> _Chain:
    m = model.copy()
    inertia = m.inertias[j]
    m.inertias[j] = pin.Inertia(inertia.mass * mass_scale, inertia.lever + np.asarray(shift, dtype=float),
                                inertia.inertia * mass_scale)
    return _Chain(m)


def drift_sensitivity(biped, trajectory, phase: str = "toe", mass_rel: float = 0.01,
                      com_shift: float = 0.01) -> DriftSensitivity | None:
    """The toe's drift over ``phase`` of ``trajectory`` on ``biped`` and on its perturbed copies (module
    docstring); None if the trajectory has no such phase. Bodies of zero mass are skipped."""
    plan = toe_drift(biped, trajectory, phase)
    if plan is None:
        return None
    model = biped.chain
    shifts = [s * com_shift * e for e in np.eye(3) for s in (1.0, -1.0)]
    mass, com = {}, {}
    for j in range(1, model.njoints):
        if model.inertias[j].mass <= 0:
            continue
        name = model.names[j]
        mass[name] = toe_drift(_perturbed(model, j, 1.0 + mass_rel), trajectory, phase)
        com[name] = max((toe_drift(_perturbed(model, j, shift=d), trajectory, phase) for d in shifts),
                        key=lambda d: d.max_displacement)
    return DriftSensitivity(plan, mass, com)


__all__ = ["DriftSensitivity", "drift_sensitivity"]
