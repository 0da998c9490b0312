"""The figures' view of a result file (read and validated by :class:`gaitopt.result.file.ResultFile`).

Every problem raises :class:`gaitopt.errors.InputError` with a one-line message naming the file and
the key. The robot of a result is its ``model.params`` (the robot file: a Hydroid parameter file or a
biped description), validated to lie inside the repository's ``problems/``
(:meth:`gaitopt.result.file.ResultFile.robot_path`); ``model.urdf`` is informational only and is
never opened (a result file is untrusted input).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitopt.errors import InputError

PHASES = ("flat", "toe")


@dataclass(frozen=True)
class Result:
    """What the figures need from a result file. Arrays have one row per sample (N >= 2) and one column
    per chain coordinate (nq: the passive toe, then the stance leg ankle to hip, the swing leg hip to
    ankle; 15 for the Hydroid, 13 for the G1)."""

    path: Path
    gait: str
    speed: float
    urdf: str  #: ``model.urdf`` as stored in the JSON: informational, never opened
    t: np.ndarray  #: (N,) s
    phase: np.ndarray  #: (N,) "flat" | "toe"
    q: np.ndarray  #: (N, nq) rad
    tau: np.ndarray  #: (N, nq) N.m
    wrench: np.ndarray  #: (N, 6) fx, fy, fz (N), mx, my, mz (N.m) at the stance toe
    zmp: np.ndarray  #: (N, 2) m, relative to the stance toe
    joint_names: tuple[str, ...] | None = None
    durations: dict[str, float] = field(default_factory=dict)
    step_length: float | None = None
    step_width: float | None = None
    cost: float | None = None
    status: str | None = None
    method: str | None = None
    impactless: bool = False  #: ``options.impactless`` (the swing foot lands at rest: no impulse)
    toe_angle_deg: float | None = None  #: final toe angle q0 (deg), gait B
    params: str | None = None  #: ``model.params`` as stored: the robot file (relative to the repo root)
    robot: Path | None = None  #: the robot file, resolved and validated inside ``problems/``
    file: object = field(default=None, repr=False, compare=False)  #: the :class:`~gaitopt.result.file.ResultFile`

    def biped(self):
        """The robot of the result (:class:`~gaitopt.robot.model.Biped`), loaded from its validated robot
        file, never from ``model.urdf``; InputError (one line) if it cannot be loaded or its joints are not
        the result's ``model.joint_names`` (:meth:`gaitopt.result.file.ResultFile.biped`)."""
        if self.file is None:
            raise InputError(f"{self.path}: no result file to take the robot from")
        return self.file.biped()

    @property
    def n(self) -> int:
        return len(self.t)

    @property
    def stem(self) -> str:
        return self.path.stem

    def phase_boundaries(self) -> list[float]:
        """Times (s) where the phase changes (flat -> toe).

        ``t[0] + durations["flat"]`` when it falls between the two samples around the change (the
        solver's exact switching time), else the mid-point of those samples.
        """
        out = []
        flat = self.durations.get("flat")
        for i in np.flatnonzero(self.phase[1:] != self.phase[:-1]) + 1:
            a, b = float(self.t[i - 1]), float(self.t[i])
            tb = None if flat is None else float(self.t[0]) + flat
            out.append(tb if tb is not None and a - 1e-9 <= tb <= b + 1e-9 else 0.5 * (a + b))
        return out

    def toe_spans(self) -> list[tuple[float, float]]:
        """(start, end) times (s) of each run of "toe" samples; a run starts at its phase boundary
        (:meth:`phase_boundaries`) when it follows a flat run, at its first sample otherwise."""
        toe = self.phase == "toe"
        if not np.any(toe):
            return []
        change = np.flatnonzero(self.phase[1:] != self.phase[:-1]) + 1
        bounds = dict(zip(change.tolist(), self.phase_boundaries()))
        spans, i = [], 0
        while i < self.n:
            if not toe[i]:
                i += 1
                continue
            j = i
            while j + 1 < self.n and toe[j + 1]:
                j += 1
            end = bounds.get(j + 1, float(self.t[j])) if j + 1 < self.n else float(self.t[j])
            spans.append((bounds.get(i, float(self.t[i])), end))
            i = j + 1
        return spans

    def normalised_time(self) -> np.ndarray:
        """(t - t_0) / T in [0, 1], T the step duration (Figs. 7 and 8 of several gaits)."""
        span = float(self.t[-1] - self.t[0])
        return (self.t - self.t[0]) / span if span > 0 else np.zeros_like(self.t)

    def label(self) -> str:
        """Short legend entry naming the gait, the variant and the speed: "gait B impactless, 1.00 m/s"."""
        return f"gait {self.gait}{' impactless' if self.impactless else ''}, {self.speed:.2f} m/s"

    def title(self) -> str:
        """A one-line description for figure titles."""
        parts = [f"gait {self.gait}" + (" impactless" if self.impactless else ""), f"{self.speed:.2f} m/s"]
        if self.step_length is not None:
            parts.append(f"step {self.step_length:.3f} m")
        if self.cost is not None:
            parts.append(f"cost {self.cost:.4g}")
        return ", ".join(parts)


def load_result(path: str | Path) -> Result:
    """Read and validate the result file at ``path`` (:meth:`gaitopt.result.file.ResultFile.load`: every
    key, shape and value, one line naming the key otherwise) and take the figures' view of it. Its robot
    file (``model.params``) must exist inside the repository's ``problems/``; ``model.urdf`` is not
    looked at (the figures draw the robot of the robot file: :meth:`Result.biped`)."""
    from gaitopt.result import ResultFile

    rf = ResultFile.load(path)
    p = Path(path)
    tr = rf.trajectory
    if tr is None:
        raise InputError(f"{p}: no trajectory to draw (status {rf.status.value})")
    if not rf.model.params:
        raise InputError(f"{p}: missing key 'model.params' (the robot file the result was solved for)")
    robot = rf.robot_path()  # InputError unless inside problems/ and a file
    return Result(
        path=p, gait=rf.gait, speed=rf.speed, urdf=rf.model.urdf, t=tr.t, phase=np.array(tr.phase, dtype=str),
        q=tr.q, tau=tr.tau, wrench=tr.ground_wrench, zmp=tr.zmp, joint_names=tuple(rf.model.joint_names),
        durations=dict(rf.durations), step_length=_opt(rf.step_length), step_width=_opt(rf.step_width),
        cost=_opt(rf.cost), status=rf.status.value, method=rf.method.name, impactless=rf.impactless,
        params=rf.model.params, robot=robot, file=rf, toe_angle_deg=_opt(rf.toe_angle_deg))


def _opt(x):
    return None if x is None or not math.isfinite(x) else float(x)
