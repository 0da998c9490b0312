"""What a solve produces: its stages (one NLP solve each), the verified trajectory, and the choice
between several outcomes.

An :class:`Outcome` is a problem's optimum with its history: every :class:`Stage` that led to it (the
other gaits' stages of a warm start included, in order), the trajectory of the final stage's method,
and the independent verification's report. Its :attr:`Outcome.status` is ``optimal`` only if Ipopt
converged *and* the verification passed. :func:`select_best` is the one rule by which the pipeline's
multi-starts, the sweep and the calibration keep one of several candidates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Iterable

if TYPE_CHECKING:
    from gaitopt.problem.gait import GaitProblem
    from gaitopt.transcription.base import Trajectory
    from gaitopt.transcription.methods import MethodSpec
    from gaitopt.transcription.nlp import NLPResult
    from gaitopt.verify.report import VerificationReport


class StartKind(str, Enum):
    """Where a stage's initial guess came from."""

    FIRST_GUESS = "first_guess"  #: the inverse-kinematics first guess (a cold start)
    PREVIOUS = "previous"  #: the previous stage's optimum, same problem (warm)
    GUESS = "guess"  #: a warm start given from outside (a result file, an outcome)
    OTHER_GAIT = "other_gait"  #: another gait's optimum, transformed (gait B from A, impactless from B)

    @property
    def warm(self) -> bool:
        return self is not StartKind.FIRST_GUESS


class Status(str, Enum):
    """A solve's verdict; only OPTIMAL is written as a result by ``gaitopt solve``."""

    OPTIMAL = "optimal"  #: Ipopt converged and the fine-grid verification passed
    VERIFICATION_FAILED = "verification_failed"  #: converged, but a constraint fails between the points
    NOT_CONVERGED = "not_converged"  #: Ipopt stopped without converging (iterations, infeasibility, ...)
    ERROR = "error"  #: the start raised (no trajectory)

    @property
    def rank(self) -> int:
        """Preference order of :func:`select_best` (lower is better)."""
        return list(Status).index(self)


@dataclass
class Stage:
    """One NLP solve: the problem's label ("A", "B", "B-impactless"), the method as its exact spec, the
    start, Ipopt's result, the build time (s; 0 if the NLP came from a cache), whether the per-point
    derivatives were compiled, and whether Ipopt's warm-start barrier options were used."""

    gait: str
    method: "MethodSpec"
    start: StartKind
    result: "NLPResult"
    build_time: float = 0.0
    reused: bool = False
    compiled: bool = False
    warm_options: bool = False
    #: the elastic terms' weight scale of this solve (raised when a slack stayed positive)
    elastic_scale: float = 1.0
    #: whether the NLP had the elastic terms (their slacks are variables of x)
    elastic: bool = False
    #: whether Ipopt started from the guess's multipliers (the same NLP's, :class:`~gaitopt.solve.warm.Duals`)
    duals: bool = False

    @property
    def warm(self) -> bool:
        return self.start.warm

    @property
    def nodes(self) -> int:
        """The fewest intervals of any phase of the stage's mesh (its grid intervals for the spline)."""
        return self.method.coarsest()

    def stats(self) -> dict:
        """The stage as the result file's ``solver.stages`` entry."""
        r = self.result
        return {"gait": self.gait, "method": self.method.name, "nodes": self.nodes, "mesh": self.method.to_dict(),
                "start": self.start.value, "warm_start": self.warm, "compiled": self.compiled,
                "reused_nlp": self.reused, "timing_s": dict(r.timing), "status": r.status, "success": r.success,
                "iterations": r.iterations, "wall_time_s": r.wall_time, "build_time_s": self.build_time,
                "cost": r.cost, "max_scaled_violation": r.max_scaled_violation, "elastic_slack": r.elastic_slack,
                "elastic_scale": self.elastic_scale, "elastic": self.elastic, "dual_warm_start": self.duals}


@dataclass
class Outcome:
    """A problem's optimum (or the best attempt), with its history and verification (see the module
    docstring). ``values``: the final NLP's blocks by name (physical units)."""

    problem: "GaitProblem"
    method: "MethodSpec"
    stages: list[Stage]
    trajectory: "Trajectory"
    report: "VerificationReport"
    values: dict = field(repr=False, default_factory=dict)

    @property
    def final(self) -> Stage:
        return self.stages[-1]

    @property
    def status(self) -> Status:
        if not self.final.result.success:
            return Status.NOT_CONVERGED
        if not self.report.passed:
            return Status.VERIFICATION_FAILED
        return Status.OPTIMAL

    @property
    def cost(self) -> float:
        """The verified cost (N^2.m.s): (1/d) int Gamma'Gamma dt by Pinocchio on the fine grid."""
        return float(self.report.cost)

    @property
    def max_violation(self) -> float:
        return float(self.report.max_violation)

    @property
    def iterations(self) -> int:
        """Ipopt iterations of every stage in the history."""
        return sum(s.result.iterations for s in self.stages)

    @property
    def wall_time(self) -> float:
        """Build and solve times of every stage (s)."""
        return sum(s.result.wall_time + s.build_time for s in self.stages)

    def with_history(self, earlier: Iterable[Stage]) -> "Outcome":
        """This outcome with ``earlier`` stages before its own (returns self)."""
        self.stages = list(earlier) + self.stages
        return self


def select_best(candidates: Iterable):
    """The candidate to keep of several (outcomes, result files: anything with ``status``, ``cost`` and
    ``max_violation``): a verified optimum of least cost; if none verified, the converged one of least
    violation; then the one of least violation that did not converge; an error last. Ties keep the
    earlier. Raises ValueError for no candidates."""
    items = list(candidates)
    if not items:
        raise ValueError("select_best: no candidates")

    def key(item):
        status = Status(getattr(item, "status", Status.ERROR))
        if status is Status.OPTIMAL:
            return (status.rank, _finite(getattr(item, "cost", math.nan)))
        return (status.rank, _finite(getattr(item, "max_violation", math.inf)))

    return min(items, key=key)


def _finite(x) -> float:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return math.inf
    return x if math.isfinite(x) else math.inf


__all__ = ["Outcome", "Stage", "StartKind", "Status", "select_best"]
