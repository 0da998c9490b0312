"""The steps a solve is composed of: each turns (problem, previous) into an outcome.

A step is a small frozen value with one method, ``run(problem, previous, ctx) -> Outcome``; ``previous``
is the predecessor's outcome or warm start (None for a pipeline's first step), ``ctx`` the run's
:class:`~gaitopt.solve.stage.SolveContext`. Every outcome carries its history, so a composed schedule
reports every NLP it solved, in order. The steps:

* :class:`Solve` -- one NLP by a method (:class:`~gaitopt.transcription.methods.MethodSpec`), started
  from the first guess or from ``previous``;
* :class:`Sequence` -- steps one after the other, each from the last one's outcome;
* :class:`MultiStart` -- several branches from the same ``previous``, the best kept (:func:`select_best`);
* :class:`FirstUsable` -- the first branch whose outcome is usable as a warm start (a fallback chain);
* :class:`RefineOnFailure` -- if the optimum converged but failed its verification between the points,
  re-solve on a mesh refined where it failed (:mod:`gaitopt.solve.refine`), up to K times;
* :class:`FromGait` -- solve a related problem first (gait A for gait B, the gait with an impact for
  the impactless one), turn its optimum into this problem's guess, then run ``then`` from it;
* :class:`Retime` -- turn ``previous`` into a guess for this problem (e.g. a saved gait A for gait B).

A user's schedule is a composition of these (``scripts/example_pipeline.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Protocol

import numpy as np

from gaitopt.errors import InputError
from gaitopt.solve.outcome import Outcome, StartKind, Status, select_best
from gaitopt.solve.stage import SolveContext, solve_stage
from gaitopt.solve.warm import WarmStart
from gaitopt.transcription.methods import MethodSpec

if TYPE_CHECKING:
    pass

class Step(Protocol):
    """A pipeline step: ``run(problem, previous, ctx)`` -> an Outcome (or a WarmStart, for :class:`Retime`;
    None for a skipped branch). ``previous``: the predecessor's Outcome or WarmStart, or None."""

    def run(self, problem, previous, ctx: SolveContext): ...


#: largest scaled constraint violation of a stage that stopped early (e.g. at an iteration cap) for its
#: iterate to serve as the next stage's warm start
WARM_VIOLATION = 1e-4


def converged(outcome) -> bool:
    """An outcome whose last NLP converged (Ipopt's success), verified or not."""
    return bool(outcome.final.result.success)


def usable(outcome) -> bool:
    """An outcome to warm-start from: converged, or stopped with every constraint nearly satisfied."""
    r = outcome.final.result
    return bool(r.success or (np.isfinite(r.max_scaled_violation) and r.max_scaled_violation <= WARM_VIOLATION))


@dataclass(frozen=True)
class FirstGuess:
    """The inverse-kinematics first guess (:func:`~gaitopt.transcription.guess.swing_trajectory`), its
    nominal step length scaled by ``step_factor``."""

    step_factor: float = 1.0

    def guess(self, problem) -> WarmStart:
        from gaitopt.transcription.guess import (
            impact_guess,
            nominal_step,
            swing_trajectory,
        )

        d = self.step_factor * nominal_step(problem.speed)[0]
        if self.step_factor == 1.0:
            traj = swing_trajectory(problem)  # the nominal step, or the longest double support if shorter
        else:
            traj = swing_trajectory(problem, step_length=d, duration=d / problem.speed)
        reached = traj.T * problem.speed
        clipped = f", clipped to {reached:.3f} m: the longest double support" if reached < d - 1e-9 else ""
        return WarmStart(traj, impact_guess(problem, traj), label=problem.label, speed=problem.speed,
                         source=f"first guess (step x{self.step_factor:g}{clipped})")


@dataclass(frozen=True)
class Solve:
    """One NLP of ``method`` started from the first guess (``start`` FIRST_GUESS) or from ``previous``
    (PREVIOUS; GUESS or OTHER_GAIT only label where ``previous`` came from). ``ipopt``: this stage's
    Ipopt options, e.g. an iteration cap; ``warm_options``: Ipopt's warm-start barrier settings (None:
    for any start but the first guess)."""

    method: MethodSpec
    start: StartKind = StartKind.PREVIOUS
    first_guess: FirstGuess = FirstGuess()
    ipopt: tuple[tuple[str, object], ...] = ()
    warm_options: bool | None = None

    def run(self, problem, previous, ctx: SolveContext) -> Outcome:
        if self.start is StartKind.FIRST_GUESS:
            guess = self.first_guess.guess(problem)
            guess.stages = list(previous.stages) if previous is not None else []
        else:
            if previous is None:
                raise InputError(f"step Solve({self.method.describe()}) starts from a previous optimum, "
                                 "but none was given")
            guess = previous
        return solve_stage(problem, self.method, guess, self.start, ctx, dict(self.ipopt), self.warm_options)


@dataclass(frozen=True)
class Sequence:
    """``steps`` in order, each from the previous one's outcome."""

    steps: tuple

    def run(self, problem, previous, ctx: SolveContext) -> Outcome:
        out = previous
        for step in self.steps:
            out = step.run(problem, out, ctx)
        return out


def _branch_stages(out, previous) -> list:
    n = len(previous.stages) if previous is not None else 0
    return list(out.stages[n:])


@dataclass(frozen=True)
class MultiStart:
    """Every branch from the same ``previous``; the best outcome (``select``, default :func:`select_best`)
    is kept, the other branches' stages in its history before its own (the kept one last)."""

    branches: tuple
    select: Callable = select_best
    #: run the branches in the context's worker processes when it has several and the problem travels
    parallel: bool = True

    def run(self, problem, previous, ctx: SolveContext) -> Outcome:
        from gaitopt.solve.parallel import can_travel, portable

        if self.parallel and ctx.workers > 1 and len(self.branches) > 1 and portable(problem) and can_travel(previous):
            outs = ctx.pool().map_branches(problem, self.branches, previous, ctx)
        else:
            outs = [b.run(problem, previous, ctx) for b in self.branches]
        outs = [o for o in outs if o is not None]
        if not outs:
            raise InputError("MultiStart: no branch ran")
        best = self.select(outs)
        others = [s for o in outs if o is not best for s in _branch_stages(o, previous)]
        best.stages = list(previous.stages if previous is not None else []) + others + _branch_stages(best, previous)
        return best


@dataclass(frozen=True)
class FirstUsable:
    """The branches in order until one gives an outcome that ``accept`` takes (default :func:`usable`: usable
    as a warm start); the tried branches' stages come first in its history. If none is taken, the last
    one's outcome."""

    branches: tuple
    accept: Callable = usable

    def run(self, problem, previous, ctx: SolveContext) -> Outcome:
        tried: list = []
        out = None
        for b in self.branches:
            out = b.run(problem, previous, ctx)
            if self.accept(out):
                break
            tried += _branch_stages(out, previous)
        out.stages = list(previous.stages if previous is not None else []) + tried + _branch_stages(out, previous)
        return out


@dataclass(frozen=True)
class WhenUsable:
    """``step`` from ``previous`` if ``previous`` is usable as a warm start, else the ``otherwise`` step
    (from the same ``previous``), or no outcome (None, skipped by :class:`MultiStart`) if ``otherwise``
    is None."""

    step: "Step"
    otherwise: "Step | None" = None

    def run(self, problem, previous, ctx: SolveContext):
        ok = previous is not None and (not hasattr(previous, "final") or usable(previous))  # a WarmStart is usable
        if ok:
            return self.step.run(problem, previous, ctx)
        return None if self.otherwise is None else self.otherwise.run(problem, previous, ctx)


@dataclass(frozen=True)
class RefineOnFailure:
    """After ``step``: while its optimum converged but failed the fine-grid verification, re-solve warm on
    a refined mesh, at most ``times`` times. ``strategy``: "local" splits only the intervals where a
    constraint fails (:func:`gaitopt.solve.refine.refined_mesh`), "double" doubles every phase's
    intervals. The spline method's grid is not refined (its parameters do not grow with it). ``ipopt``:
    the refined stages' own Ipopt options, as (name, value) pairs (over the warm start's)."""

    step: "Step"
    times: int = 1
    strategy: str = "local"
    ipopt: tuple = ()

    def run(self, problem, previous, ctx: SolveContext) -> Outcome:
        from gaitopt.solve.refine import refined_spec

        out = self.step.run(problem, previous, ctx)
        for _ in range(self.times):
            if out.status is not Status.VERIFICATION_FAILED or out.method.name != "dt":
                break
            spec = refined_spec(out, self.strategy)
            if spec is None:
                break
            out = solve_stage(problem, spec, out, StartKind.PREVIOUS, ctx, ipopt=dict(self.ipopt))
        return out


@dataclass(frozen=True)
class Retime:
    """Turn ``previous`` into a guess for this problem with ``transform(problem, previous) -> WarmStart``
    (no NLP is solved); the guess keeps ``previous``'s history."""

    transform: Callable

    def run(self, problem, previous, ctx: SolveContext):
        if previous is None:
            raise InputError("step Retime needs a previous optimum")
        return self.transform(problem, previous)


@dataclass(frozen=True)
class FromGait:
    """Solve ``related(problem)`` by ``pipeline`` (from ``previous``), turn its optimum into this
    problem's guess with ``transform`` (:class:`Retime`'s), then run ``then`` from it."""

    related: Callable
    pipeline: "Step"
    transform: Callable
    then: "Step | None" = field(default=None)

    def run(self, problem, previous, ctx: SolveContext) -> Outcome:
        other = self.pipeline.run(self.related(problem), previous, ctx)
        guess = self.transform(problem, other)
        return self.then.run(problem, guess, ctx)


__all__ = ["Solve", "Sequence", "MultiStart", "FirstUsable", "WhenUsable", "RefineOnFailure", "Retime", "FromGait",
           "FirstGuess", "usable", "converged", "WARM_VIOLATION"]
