"""One start of one sweep point, as a picklable task that a local worker process or a Dask worker runs.

A sweep point is a (gait, speed); a *start* is one way into its NLP, each a pipeline of the library's
steps (:mod:`gaitopt.solve.steps`), the same as ``gaitopt solve [--method M]`` would run:

* ``cold``: :func:`~gaitopt.solve.pipeline.default_pipeline` from the inverse-kinematics first guess;
* ``cold-step:F``: dt from a first guess whose nominal step length is F times
  :func:`~gaitopt.transcription.guess.nominal_step`'s (coarse, then the point's mesh; with
  ``--method spline`` the splines from that guess);
* ``continuation:V``: the default pipeline warm from the same gait's optimum at speed V;
* ``cross:G``: the default pipeline warm from gait G's optimum at the same speed (gait B from gait A's
  optimum is retimed with the heel rising, as ``gaitopt solve --guess`` does);
* ``seed:FILE``: the default pipeline warm from a given result file (``--seed GAIT=FILE``).

:func:`run_start` returns a :class:`StartResult`: the start's :class:`~gaitopt.result.file.ResultFile`
(status included, also when the point is infeasible) or, if the start raised, its error message; it
never raises for a failed solve, so that an infeasible point is recorded, not dropped.
"""

from __future__ import annotations

import math
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from gaitopt.result.file import ResultFile

#: sweep gait name -> (gait, impactless)
GAIT_VARIANTS: dict[str, tuple[str, bool]] = {"A": ("A", False), "B": ("B", False), "B-impactless": ("B", True)}


@dataclass(frozen=True)
class Start:
    """How a start enters the NLP: kind "cold" | "cold-step" | "continuation" | "cross" | "seed";
    ``step_factor`` (cold-step), ``source_speed`` (continuation, m/s), ``source_gait`` (cross),
    ``source_file`` (seed)."""

    kind: str
    step_factor: float = 1.0
    source_speed: float | None = None
    source_gait: str | None = None
    source_file: str | None = None

    @property
    def label(self) -> str:
        if self.kind == "cold-step":
            return f"cold-step:{self.step_factor:g}"
        if self.kind == "continuation":
            return f"continuation:{self.source_speed:g}"
        if self.kind == "cross":
            return f"cross:{self.source_gait}"
        if self.kind == "seed":
            return f"seed:{Path(self.source_file).name}"
        return self.kind


@dataclass
class StartTask:
    """Everything a worker needs (no shared state): the point, the start, the solve settings and, for a
    warm start, the source optimum's result."""

    gait: str  #: a key of GAIT_VARIANTS
    speed: float  #: m/s
    start: Start
    nodes: int
    robot: str | None = None  #: parameter file (None: the default robot)
    options: dict = field(default_factory=dict)  #: GaitSpec options (clearance, trunk_roll_zero, ...)
    max_iter: int = 1000
    guess: "ResultFile | None" = field(default=None, repr=False)  #: the optimum to start from
    compile: bool | str = False  #: per-point derivatives as compiled C: True, False or AUTO (transcription.compiled)
    refine: int = 0  #: mesh refinements when the NLP converged but the verification failed
    grade: int = 0  #: dt meshes graded at each phase's ends
    method: str = "dt"  #: "dt" or "spline" (the paper's splines on a grid of ``nodes`` intervals; no refinement)


@dataclass
class StartResult:
    """What a start gives back: its label, wall time (s: model, build, Ipopt, verification), the result
    (None if it raised) and the error. ``status``, ``cost`` and ``max_violation`` are the result's (an
    error ranks last in :func:`~gaitopt.solve.outcome.select_best`)."""

    start: str
    wall_time_s: float = 0.0
    result: "ResultFile | None" = None
    error: str | None = None
    traceback: str | None = field(default=None, repr=False)

    @property
    def status(self) -> str:
        return self.result.status.value if self.result is not None else "error"

    @property
    def cost(self) -> float:
        return self.result.cost if self.result is not None else math.nan

    @property
    def max_violation(self) -> float:
        return self.result.max_violation if self.result is not None else math.inf


_MODELS: dict = {}  # per worker process: robot path -> (biped, dyn), built once
_CONTEXT = None  # per worker process: the solve context (its NLP cache reused across speeds)


def _context():
    global _CONTEXT
    if _CONTEXT is None:
        from gaitopt.solve.reuse import NLPCache
        from gaitopt.solve.stage import SolveContext

        _CONTEXT = SolveContext(cache=NLPCache(size=12))
    return _CONTEXT


def _model(robot):
    from gaitopt.dynamics.symbolic import BipedDynamics
    from gaitopt.robot.model import default_params_path, load_biped

    key = str(robot or default_params_path())
    if key not in _MODELS:
        biped = load_biped(key)
        _MODELS[key] = (biped, BipedDynamics(biped))
    return _MODELS[key]


def spec_of(gait: str, speed: float, options: dict | None = None):
    """The :class:`~gaitopt.problem.spec.GaitSpec` of a sweep gait name at ``speed``."""
    from gaitopt.errors import InputError
    from gaitopt.problem.spec import GaitSpec

    if gait not in GAIT_VARIANTS:
        raise InputError(f"unknown sweep gait {gait!r} (available: {', '.join(GAIT_VARIANTS)})")
    key, impactless = GAIT_VARIANTS[gait]
    return GaitSpec(key, speed, impactless=impactless, **(options or {}))


def build_problem(gait: str, speed: float, robot=None, options: dict | None = None):
    """The gait problem of a sweep gait name at ``speed`` (InputError for an unknown name)."""
    biped, dyn = _model(robot)
    return spec_of(gait, speed, options).problem(biped, dyn)


def pipeline_of(problem, task: StartTask):
    """(the start's pipeline, its guess): see the module docstring."""
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import Schedule, coarse_nodes, default_pipeline
    from gaitopt.solve.steps import FirstGuess, RefineOnFailure, Sequence, Solve

    schedule = Schedule(method=task.method, nodes=task.nodes, refine=task.refine, grade=task.grade)
    k = task.start.kind
    if k == "cold":
        return default_pipeline(problem, schedule), None
    if k == "cold-step" and task.method == "spline":
        return Solve(schedule.final(), StartKind.FIRST_GUESS, FirstGuess(task.start.step_factor)), None
    if k == "cold-step":
        coarse = coarse_nodes(task.nodes)
        steps = [Solve(schedule.dt(coarse), StartKind.FIRST_GUESS, FirstGuess(task.start.step_factor))]
        if coarse < task.nodes:
            steps.append(Solve(schedule.dt(task.nodes)))
        body = Sequence(tuple(steps))
        return (RefineOnFailure(body, task.refine) if task.refine else body), None
    if k in ("continuation", "cross", "seed"):
        guess = task.guess.warm_start(problem.dyn)
        return default_pipeline(problem, schedule, guess), guess
    raise ValueError(f"unknown start kind {k!r}")


def run_start(task: StartTask) -> StartResult:
    """Run one start (see the module docstring); never raises for a failed solve."""
    from gaitopt import interrupt
    from gaitopt.result import ResultFile
    from gaitopt.solve.pipeline import solve_gait

    t0 = time.perf_counter()
    out = StartResult(task.start.label)
    try:
        problem = build_problem(task.gait, task.speed, task.robot, task.options)
        pipeline, guess = pipeline_of(problem, task)
        ctx = _context()
        ctx.ipopt_options = {"ipopt.max_iter": int(task.max_iter)}
        ctx.compile = task.compile
        outcome = solve_gait(problem, pipeline, guess=guess, context=ctx)
        interrupt.check()  # CasADi swallows a Ctrl-C during Ipopt: never record such a solve
        out.result = ResultFile.from_outcome(outcome)
    except Exception as exc:  # recorded in the CSV (status "error"), never dropped
        msg = " ".join(str(exc).split()) or type(exc).__name__
        out.error = f"{type(exc).__name__}: {msg}"
        out.traceback = traceback.format_exc(limit=8)
    out.wall_time_s = time.perf_counter() - t0
    return out


__all__ = ["GAIT_VARIANTS", "Start", "StartTask", "StartResult", "run_start", "build_problem", "spec_of",
           "pipeline_of"]
