"""The features of a solved gait and the paper's gait A targets (issue 7), with a distance to them.

Features of an :class:`~gaitopt.solve.pipeline.Outcome` (from its Pinocchio verification):
J (N^2.m.s, verified cost), T (s, step duration), step length and width (m, swing toe at landing in the
stance toe frame), twist (deg, swing foot yaw at landing), the vertical impulse share I_z / (m g T) (-),
and the robot's hip spacing (m).

Gait A targets at 1 m/s (paper, Section IV; issue 7): T_f 0.39 s and step 0.39 m, each within 15 %;
twist 6.5 deg within 3 deg; impulse share <= 2 %; a narrow step, width <= hip spacing + 0.1 m; J within
a factor 1.5 of 7090. Gait B targets at 1 m/s (Section V-B): T_f 0.18 s and T_r 0.24 s, each within 20 %;
step 0.42 m within 15 %; final toe angle 36.9 deg within 5 deg; J_B / J_A 0.47 within 0.1; J within a
factor 1.5 of 3356.6.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

PAPER_A = {"T": 0.39, "step": 0.39, "twist_deg": 6.5, "J": 7090.0}
PAPER_B = {"T_f": 0.18, "T_r": 0.24, "step": 0.42, "toe_deg": 36.9, "ratio": 0.47, "J": 3356.6}


@dataclass(frozen=True)
class GaitFeatures:
    status: str
    J: float
    T: float
    step: float
    width: float
    twist_deg: float
    impulse_share: float
    hip_spacing: float

    @staticmethod
    def of(outcome) -> "GaitFeatures":
        """The features of a solve's Outcome (through its result file: one computation of each)."""
        from gaitopt.result import ResultFile

        return GaitFeatures.of_result(ResultFile.from_outcome(outcome), outcome.problem.biped.hip_spacing)

    @staticmethod
    def of_result(result, hip_spacing: float) -> "GaitFeatures":
        """The features recorded in a :class:`~gaitopt.result.file.ResultFile`."""
        return GaitFeatures(result.status.value, float(result.cost), float(result.T), float(result.step_length),
                            float(abs(result.step_width)), float(result.twist_deg), float(result.vertical_impulse_share),
                            float(hip_spacing))

    def row(self) -> dict:
        return asdict(self)

    def line(self) -> str:
        return (f"{self.status:>19s} J {self.J:8.1f}  T {self.T:.3f} s  step {self.step:.3f} m  width "
                f"{self.width:.3f} m  twist {self.twist_deg:+6.1f} deg  impulse {100 * self.impulse_share:5.1f} %")


def gait_a_checks(f: GaitFeatures) -> dict[str, bool]:
    """Each gait A target at 1 m/s: met or not."""
    return {
        "T": abs(f.T / PAPER_A["T"] - 1) <= 0.15,
        "step": abs(f.step / PAPER_A["step"] - 1) <= 0.15,
        "twist": abs(f.twist_deg - PAPER_A["twist_deg"]) <= 3.0,
        "impulse": f.impulse_share <= 0.02,
        "narrow": f.width <= f.hip_spacing + 0.1,
        "J": 1 / 1.5 <= f.J / PAPER_A["J"] <= 1.5,
    }


def gait_a_distance(f: GaitFeatures, weights: dict | None = None) -> float:
    """A scalar distance to the gait A targets, 0 when every target is met: the sum of squared excesses
    beyond each band, each normalised by its band (T, step: 15 %; twist: 3 deg; impulse: 2 %; width:
    0.1 m; J: log(1.5)). A failed solve is infinitely far."""
    if f.status != "optimal":
        return math.inf
    w = {"T": 1.0, "step": 1.0, "twist": 1.0, "impulse": 1.0, "narrow": 1.0, "J": 1.0, **(weights or {})}

    def over(x, band):
        return max(abs(x) - band, 0.0) / band

    terms = {
        "T": over(f.T / PAPER_A["T"] - 1, 0.15),
        "step": over(f.step / PAPER_A["step"] - 1, 0.15),
        "twist": over(f.twist_deg - PAPER_A["twist_deg"], 3.0),
        "impulse": max(f.impulse_share - 0.02, 0.0) / 0.02,
        "narrow": max(f.width - f.hip_spacing - 0.1, 0.0) / 0.1,
        "J": over(math.log(max(f.J, 1e-9) / PAPER_A["J"]), math.log(1.5)),
    }
    return float(sum(w[k] * v ** 2 for k, v in terms.items()))


def gait_b_checks(result_b, cost_a: float) -> dict[str, bool]:
    """Each gait B target at 1 m/s, met or not, for a gait B :class:`~gaitopt.result.file.ResultFile` and
    the cost J_A of gait A at the same speed on the same robot."""
    d, ratio = result_b.durations, float(result_b.cost) / cost_a
    return {
        "T_f": abs(d["flat"] / PAPER_B["T_f"] - 1) <= 0.20,
        "T_r": abs(d["toe"] / PAPER_B["T_r"] - 1) <= 0.20,
        "step": abs(result_b.step_length / PAPER_B["step"] - 1) <= 0.15,
        "toe": abs(result_b.toe_angle_deg - PAPER_B["toe_deg"]) <= 5.0,
        "ratio": abs(ratio - PAPER_B["ratio"]) <= 0.1,
        "J": 1 / 1.5 <= float(result_b.cost) / PAPER_B["J"] <= 1.5,
    }
