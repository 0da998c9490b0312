"""How smooth a step's torques are: total variation over range, the measure of issue 17's goal 5.

The paper chose cubic splines to avoid "oscillatory movements unintended and disruptive" (Section III).
A direct transcription can chatter instead: where the cost hardly sees a control (the roll moment on
the toe line, the stance ankle's roll torque), its optimum may alternate between bounds from one point
to the next. For each motorised joint j, over the samples tau_j(t_0..t_n) of a result (its
verification grid: the Pinocchio torques of the stored trajectory),

    TV_j = sum_k |tau_j(t_k+1) - tau_j(t_k)|,    range_j = max_k tau_j - min_k tau_j,     ratio_j = TV_j / range_j.

A torque that rises and falls once has ratio 2; a jump (at heel-off, between the two phases' samples at
the same instant) counts once. The goal: ratio <= 4 for every actuated torque. The option that smooths
them is ``GaitSpec.torque_rate`` (``--torque-rate``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: issue 17's bound on every actuated torque's total variation over its range
MAX_RATIO = 4.0


@dataclass(frozen=True)
class TorqueVariation:
    """Per motorised joint (names in the result's order, the passive toe left out)."""

    joints: tuple[str, ...]
    total_variation: np.ndarray  #: (na,) N.m
    range: np.ndarray  #: (na,) N.m
    ratio: np.ndarray  #: (na,) TV / range (0 for a constant torque)

    def worst(self, k: int = 1) -> list[tuple[str, float]]:
        """The k joints of largest ratio, largest first."""
        order = np.argsort(-self.ratio, kind="stable")[:k]
        return [(self.joints[i], float(self.ratio[i])) for i in order]

    @property
    def max_ratio(self) -> float:
        return float(self.ratio.max(initial=0.0))


def torque_variation(tau: np.ndarray, joints) -> TorqueVariation:
    """TV / range of each column of tau (n, nq) but the first (the passive toe's, zero), in time order."""
    tau = np.asarray(tau, dtype=float)
    if tau.ndim != 2 or tau.shape[0] < 2 or tau.shape[1] != len(joints):
        raise ValueError(f"torques of shape {tau.shape} for {len(joints)} joints")
    x = tau[:, 1:]
    tv = np.abs(np.diff(x, axis=0)).sum(axis=0)
    rng = x.max(axis=0) - x.min(axis=0)
    ratio = np.divide(tv, rng, out=np.zeros_like(tv), where=rng > 1e-9)
    return TorqueVariation(tuple(joints[1:]), tv, rng, ratio)


def result_torque_variation(result) -> TorqueVariation:
    """The torque variation of a :class:`~gaitopt.result.file.ResultFile`'s stored step."""
    if result.trajectory is None:
        raise ValueError(f"{result.path or 'result'} has no trajectory")
    return torque_variation(result.trajectory.tau, result.model.joint_names)


__all__ = ["MAX_RATIO", "TorqueVariation", "torque_variation", "result_torque_variation"]
