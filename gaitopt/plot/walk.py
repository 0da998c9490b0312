"""Several steps of a periodic gait in one world frame, for the animation (no matplotlib here).

A result holds one step, in the frame of its stance toe, with the right leg in stance. Step k + 1 is the
mirror image of step k (the legs swap roles, relabeling E): seen from the toe of the foot that landed,
mirrored in the sagittal plane S = diag(1, -1, 1), the robot of configuration q' = relabel(q) is the
robot of q (tests/test_robot_relabel.py). Hence, with M_k the (affine, for odd k improper) map from the
model frame of step k to the world,

    M_0 = I,    M_{k+1} = M_k T S,

T = (R, p) the placement of the landing (swing) toe at the end of the step (Pinocchio
``framesForwardKinematics``): the world frame is carried forward by composing the landing foot's
placement at each impact. A model point x of step k is at M_k x in the world. Lengths in m, times in s.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from gaitopt.errors import InputError
from gaitopt.plot.kinematics import trunk_height
from gaitopt.plot.result import Result
from gaitopt.robot.model import Biped

MIRROR = np.diag([1.0, -1.0, 1.0, 1.0])  #: S, homogeneous

#: frames drawn by the animation (the joint frames carry the joints' names)
FOOT = ("toe", "sole_fl", "sole_fr", "heel", "sole_bl", "sole_br", "sole", "ankle_pitch")
POINTS = tuple(f"{s}_{n}" for s in ("st", "sw") for n in (*FOOT, "knee", "hip_pitch")) + ("trunk_center",)


def load_model(res: Result) -> Biped:
    """The biped of the result: its robot file ``model.params``, validated inside ``problems/``, its joint
    names checked (:meth:`gaitopt.plot.result.Result.biped`; ``model.urdf`` is never opened)."""
    return res.biped()


@dataclass
class Walk:
    """``steps`` chained copies of one step of ``res`` on the robot ``biped``."""

    res: Result
    biped: Biped
    steps: int
    maps: list[np.ndarray] = field(init=False)  #: M_k (4, 4), k = 0..steps (the last one: after the walk)

    def __post_init__(self):
        m = self.biped.chain
        self._data = m.createData()
        missing = [n for n in POINTS if not m.existFrame(n)]
        if missing:
            raise InputError(f"robot {self.biped.name} ({self.biped.source}): frame {missing[0]!r} missing "
                             "(the animation draws it)")
        self._fid = {n: m.getFrameId(n) for n in POINTS}
        self.trunk_length = trunk_height(m, self.biped.trunk_length)  #: m, drawn above the trunk centre
        landing = self.model_points(self.res.q[-1], placements=True)["sw_toe"]
        self.maps = [np.eye(4)]
        for _ in range(self.steps):
            self.maps.append(self.maps[-1] @ landing @ MIRROR)

    @property
    def step_duration(self) -> float:
        return float(self.res.t[-1] - self.res.t[0])

    @property
    def duration(self) -> float:
        return self.steps * self.step_duration

    def model_points(self, q: np.ndarray, placements: bool = False) -> dict[str, np.ndarray]:
        """Positions (3,) of :data:`POINTS` and ``trunk_top`` in the step's model frame at q (nq,); with
        ``placements``, the homogeneous placements (4, 4) of :data:`POINTS` instead."""
        m, d = self.biped.chain, self._data
        pin.framesForwardKinematics(m, d, np.asarray(q, dtype=float))
        if placements:
            return {n: d.oMf[f].homogeneous.copy() for n, f in self._fid.items()}
        out = {n: d.oMf[f].translation.copy() for n, f in self._fid.items()}
        out["trunk_top"] = d.oMf[self._fid["trunk_center"]].act(np.array([0.0, 0.0, self.trunk_length]))
        return out

    def world_points(self, k: int, q: np.ndarray) -> dict[str, np.ndarray]:
        """:meth:`model_points` of step k (0-based) at q, in the world frame."""
        M = self.maps[k]
        return {n: M[:3, :3] @ x + M[:3, 3] for n, x in self.model_points(q).items()}

    def world_com(self, k: int, q: np.ndarray) -> np.ndarray:
        """The centre of mass (3,) of step k at q, in the world frame."""
        M = self.maps[k]
        return M[:3, :3] @ pin.centerOfMass(self.biped.chain, self._data, np.asarray(q, dtype=float)) + M[:3, 3]

    def q_at(self, t: float) -> np.ndarray:
        """The step's configuration at its time t (s from its start), linear between samples."""
        ts, q = self.res.t - self.res.t[0], self.res.q
        t = min(max(float(t), 0.0), float(ts[-1]))
        i = int(np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 2))
        h = ts[i + 1] - ts[i]
        w = 0.0 if h <= 0 else (t - ts[i]) / h
        return (1.0 - w) * q[i] + w * q[i + 1]

    def phase_at(self, t: float) -> str:
        ts = self.res.t - self.res.t[0]
        i = int(np.clip(np.searchsorted(ts, float(t), side="right") - 1, 0, len(ts) - 1))
        return str(self.res.phase[i])

    def locate(self, time: float) -> tuple[int, float]:
        """(step k, time within it) of a time of the walk in [0, duration]; the end of a step is shown
        as the start of the next (the same posture, relabeled), the end of the walk as the last step's end."""
        T = self.step_duration
        k = int(np.floor(time / T + 1e-9)) if T > 0 else 0
        if k >= self.steps:
            return self.steps - 1, T
        return k, max(0.0, time - k * T)

    def footprints(self) -> list[np.ndarray]:
        """Sole outlines (5, 3) in the world of each step's stance foot at its start (flat), and of the
        foot that lands at the end of the walk."""
        corners = ("sole_fl", "sole_fr", "sole_br", "sole_bl", "sole_fl")
        start = self.model_points(self.res.q[0])
        end = self.model_points(self.res.q[-1])
        out = [np.array([self.maps[k][:3, :3] @ start[f"st_{c}"] + self.maps[k][:3, 3] for c in corners])
               for k in range(self.steps)]
        M = self.maps[self.steps - 1]  # the landing foot: its corners mirrored (fl of the next step = fr)
        twin = {"sole_fl": "sole_fr", "sole_fr": "sole_fl", "sole_bl": "sole_br", "sole_br": "sole_bl"}
        out.append(np.array([M[:3, :3] @ end[f"sw_{twin[c]}"] + M[:3, 3] for c in corners]))
        return out
