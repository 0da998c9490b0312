"""How close the legs come to each other over a step, measured on a result's grid with Pinocchio.

The paper's constraints keep the swing foot above the ground but say nothing of the other leg, and an
optimiser that may yaw and roll the hips swings the swing leg across the stance one when that is
cheaper: the committed impactless gait B at 1 m/s of 31874af swung its ankle 8 cm past the stance ankle,
the two shanks' axes 9 mm apart as they passed (README, Findings). The NLP now keeps the legs apart
(:func:`gaitopt.problem.library.leg_gap`); :func:`leg_clearance` measures, independently of it:

* ankle gap, knee gap: the least lateral distance e_y' (p_sw - p_st) (m) of the swing ankle (knee) from
  the stance one over the step, e_y the trunk's lateral axis (to the left, the swing leg's side): the
  quantity ``leg_gap`` bounds; negative means the legs crossed;
* shank distance: the least 3-D distance (m) between the two shanks' axes (the segments from the ankle
  pitch joint to the knee), whatever their orientation: two shanks of radius r touch below 2 r.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitopt.problem.library import LEG_GAP_FRAMES
from gaitopt.verify.path import LEG_GAP_POINTS, leg_gaps
from gaitopt.verify.sampling import Kinematics


@dataclass(frozen=True)
class LegClearance:
    """Least values over the step's samples, m."""

    ankle_gap: float
    knee_gap: float
    shank_distance: float

    def line(self) -> str:
        return (f"ankle gap {self.ankle_gap:.3f} m, knee gap {self.knee_gap:.3f} m, "
                f"shank axes {self.shank_distance:.3f} m apart at the closest")


def segment_distance(a, b, c, d) -> float:
    """The least distance between the segments [a, b] and [c, d] (3,) (m): the closest points' parameters
    s, t in [0, 1] minimise |a + s (b - a) - c - t (d - c)|, a convex quadratic; its minimum over the
    square lies at the unconstrained one or on an edge, each edge a clamped 1-D minimisation."""
    a, b, c, d = (np.asarray(x, dtype=float) for x in (a, b, c, d))
    u, w = b - a, d - c

    def point_segment(p, o, e):  # distance of p from the segment o + t e, t in [0, 1]
        t = 0.0 if not e @ e else float(np.clip((p - o) @ e / (e @ e), 0.0, 1.0))
        return float(np.linalg.norm(o + t * e - p))

    best = min(point_segment(a, c, w), point_segment(b, c, w), point_segment(c, a, u), point_segment(d, a, u))
    A = np.array([[u @ u, -(u @ w)], [-(u @ w), w @ w]])
    if abs(np.linalg.det(A)) > 1e-12 * (u @ u) * (w @ w):
        s, t = np.linalg.solve(A, np.array([-(u @ (a - c)), w @ (a - c)]))
        if 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0:
            best = min(best, float(np.linalg.norm(a + s * u - c - t * w)))
    return best


def leg_clearance(result, biped=None) -> LegClearance:
    """The legs' clearance of a :class:`~gaitopt.result.file.ResultFile`'s step on its stored grid (its
    own robot unless ``biped`` is given)."""
    kin = Kinematics(biped or result.biped())
    gaps, shank = [], np.inf
    for q in np.asarray(result.trajectory.q, dtype=float):
        P = kin.placements(LEG_GAP_POINTS, q)
        gaps.append(leg_gaps(P))
        shank = min(shank, segment_distance(*(P[f][0] for f in ("st_ankle_pitch", "st_knee", "sw_ankle_pitch", "sw_knee"))))
    least = dict(zip(LEG_GAP_FRAMES, np.min(gaps, axis=0)))
    return LegClearance(float(least["ankle_pitch"]), float(least["knee"]), float(shank))


__all__ = ["LegClearance", "leg_clearance", "segment_distance"]
