"""One start of one sweep point, as a picklable task that a local worker process or a Dask worker runs.

A sweep point is a (gait, speed); a *start* is one way into its NLP:

* ``cold``: the full pipeline from the inverse-kinematics first guess (the paper's splines, then dt
  warm-started from them), :func:`gaitopt.solve.pipeline.solve_gait`;
* ``cold-step:F``: dt directly from a first guess whose nominal step length is F times
  :func:`gaitopt.transcription.guess.nominal_step`'s (Ipopt's default, cold, barrier settings);
* ``continuation:V``: dt from the same gait's optimum at speed V (a result dict, see
  :mod:`gaitopt.solve.warm`);
* ``cross:G``: dt from gait G's optimum at the same speed, its phases relabelled if they differ;
* ``seed:FILE``: dt from a given result file (``--seed GAIT=FILE``), for a gait's first point.

:func:`run_start` returns the start's result dict (the same JSON as ``gaitopt solve`` writes, status
included, also when the point is infeasible) or, if the start raised, its error message; it never
raises for a failed solve, so that an infeasible point is recorded, not dropped.
"""

from __future__ import annotations

import json
import math
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

#: sweep gait name -> (key of :data:`gaitopt.problem.gait.GAITS`, impactless)
GAIT_VARIANTS: dict[str, tuple[str, bool]] = {"A": ("A", False), "B": ("B", False), "B-impactless": ("B", True)}

#: Ipopt's own (cold) barrier settings, overriding the pipeline's warm-start ones for ``cold-step``
COLD_OPTIONS = {"ipopt.mu_init": 0.1, "ipopt.bound_push": 0.01, "ipopt.bound_frac": 0.01}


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
    warm start, the source optimum's result dict."""

    gait: str  #: a key of GAIT_VARIANTS
    speed: float  #: m/s
    start: Start
    nodes: int
    robot: str | None = None  #: parameter file (None: the default robot)
    options: dict = field(default_factory=dict)  #: problem options (clearance, trunk_roll_zero, ...)
    max_iter: int = 1000
    guess: dict | None = field(default=None, repr=False)
    compile: bool = False  #: per-point derivatives as compiled C (gaitopt.transcription.compiled)
    refine: int = 0  #: mesh doublings when the NLP converged but the verification failed (solve_gait)
    grade: int = 0  #: dt meshes graded at each phase's ends (solve_gait)


_MODELS: dict = {}  # per worker process: robot path -> (biped, dyn), built once
_NLPS = None  # per worker process: the transcribed NLPs, reused across speeds (gaitopt.solve.reuse)


def _cache():
    global _NLPS
    if _NLPS is None:
        from gaitopt.solve.reuse import NLPCache

        _NLPS = NLPCache(size=12)
    return _NLPS


def _model(robot):
    from gaitopt.dynamics.symbolic import BipedDynamics
    from gaitopt.robot.model import default_params_path, load_biped

    key = str(robot or default_params_path())
    if key not in _MODELS:
        biped = load_biped(key)
        _MODELS[key] = (biped, BipedDynamics(biped))
    return _MODELS[key]


def build_problem(gait: str, speed: float, robot=None, options: dict | None = None):
    """The gait problem of a sweep gait name at ``speed`` (InputError for an unknown name)."""
    from gaitopt.errors import InputError
    from gaitopt.problem.gait import GAITS

    if gait not in GAIT_VARIANTS:
        raise InputError(f"unknown sweep gait {gait!r} (available: {', '.join(GAIT_VARIANTS)})")
    key, impactless = GAIT_VARIANTS[gait]
    if key not in GAITS:
        raise InputError(f"gait {key} is not implemented yet (needed by sweep gait {gait})")
    biped, dyn = _model(robot)
    opts = dict(options or {})
    if impactless:
        opts["impactless"] = True
    return GAITS[key](speed, biped=biped, dyn=dyn, **opts)


def _guess_for(problem, task: StartTask):
    from gaitopt.solve.warm import load_result, retimed
    from gaitopt.transcription.guess import FLAT_SHARE

    g = load_result(task.guess, dyn=problem.dyn)
    want = problem.phase_names()
    if tuple(g.trajectory.durations) != want:
        shares = {"flat": 1.0} if want == ("flat",) else dict(zip(want, (FLAT_SHARE, 1 - FLAT_SHARE)))
        g = retimed(g, shares)
    return g


def _solve(problem, task: StartTask):
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.transcription.guess import impact_guess, nominal_step, swing_trajectory

    opts = {"ipopt.max_iter": int(task.max_iter)}
    common = dict(compile=task.compile, cache=_cache(), refine=task.refine, grade=task.grade)
    k = task.start.kind
    if k == "cold":
        return solve_gait(problem, "dt", task.nodes, ipopt_options=opts, **common)
    if k == "cold-step":
        d0, T0 = nominal_step(problem.speed)
        d = task.start.step_factor * d0
        first = swing_trajectory(problem, step_length=d, duration=d / problem.speed)
        guess = _Guess(first, impact_guess(problem, first))
        return solve_gait(problem, "dt", task.nodes, ipopt_options={**COLD_OPTIONS, **opts}, guess=guess,
                          **common)
    if k in ("continuation", "cross", "seed"):
        return solve_gait(problem, "dt", task.nodes, ipopt_options=opts, guess=_guess_for(problem, task),
                          **common)
    raise ValueError(f"unknown start kind {k!r}")


@dataclass
class _Guess:
    trajectory: object
    values: dict


def normalised(d: dict) -> dict:
    """``d`` as it reads back from its JSON file (numpy -> lists, exact floats): a point's warm start is
    then the same whether its source was just solved or read from disk after a restart."""
    from gaitopt.io import to_jsonable

    return json.loads(json.dumps(to_jsonable(d)))


def _check_interrupt() -> None:
    try:
        from gaitopt import interrupt
    except ImportError:  # pragma: no cover -- older trees without gaitopt.interrupt
        return
    interrupt.check()


def run_start(task: StartTask) -> dict:
    """Run one start; return ``{"start", "wall_time_s", "result" (dict or None), "error" (str or None)}``.
    ``wall_time_s``: the whole start (model, build, Ipopt, verification), s."""
    from gaitopt.solve.result import outcome_to_dict

    t0 = time.perf_counter()
    out = {"start": task.start.label, "result": None, "error": None}
    try:
        problem = build_problem(task.gait, task.speed, task.robot, task.options)
        outcome = _solve(problem, task)
        _check_interrupt()  # CasADi swallows a Ctrl-C during Ipopt: never record such a solve
        res = outcome_to_dict(outcome)
        res["sweep_gait"] = task.gait
        out["result"] = normalised(res)
    except Exception as exc:  # recorded in the CSV (status "error"), never dropped
        msg = " ".join(str(exc).split()) or type(exc).__name__
        out["error"] = f"{type(exc).__name__}: {msg}"
        out["traceback"] = traceback.format_exc(limit=8)
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def best(outcomes: list[dict]) -> dict:
    """The start to keep: the verified optimum of least cost (ties: the earlier start); if none is
    optimal, the attempt with the smallest max_violation; if none produced a result, the first."""
    ok = [o for o in outcomes if o["result"] and o["result"].get("status") == "optimal"]
    if ok:
        return min(ok, key=lambda o: o["result"]["cost"])
    tried = [o for o in outcomes if o["result"]]
    if tried:
        def viol(o):
            v = o["result"].get("max_violation")
            return v if isinstance(v, (int, float)) and math.isfinite(v) else math.inf
        return min(tried, key=viol)
    return outcomes[0]


__all__ = ["GAIT_VARIANTS", "Start", "StartTask", "run_start", "best", "build_problem", "normalised"]
