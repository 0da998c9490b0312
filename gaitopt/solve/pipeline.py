"""Solve a gait: a pipeline of steps (:mod:`gaitopt.solve.steps`), the default one stated as data.

    problem = gait_a(1.0)
    outcome = solve_gait(problem)                              # the default schedule, Schedule()
    outcome = solve_gait(problem, Schedule(nodes=10, starts=1))
    outcome = solve_gait(problem, my_pipeline)                 # any composition of steps
    outcome.status            # "optimal" only if Ipopt converged *and* the verification passed

:func:`default_pipeline` states the schedule for a problem from a :class:`Schedule` (method, mesh,
number of starts, refinements), and for a warm start from outside (``guess``) how it is used. Every
stage is verified (:func:`gaitopt.verify.verify`, Pinocchio on a finer grid); the outcome carries the
history of every NLP solved, other gaits' stages included.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from gaitopt.errors import InputError
from gaitopt.solve.outcome import Outcome, StartKind
from gaitopt.solve.stage import SolveContext
from gaitopt.solve.steps import (
    FirstUsable,
    FromGait,
    MultiStart,
    RefineOnFailure,
    Retime,
    Sequence,
    Solve,
    converged,
)
from gaitopt.solve.refine import MAX_REFINES
from gaitopt.solve.warm import WarmStart, retimed
from gaitopt.transcription.mesh import MAX_GRADE, MAX_INTERVALS
from gaitopt.transcription.methods import METHOD_NAMES, MethodSpec

if TYPE_CHECKING:
    from gaitopt.problem.gait import GaitProblem



@dataclass(frozen=True)
class Schedule:
    """The knobs of :func:`default_pipeline`: ``method`` "dt" or "spline"; ``nodes``: the final mesh's
    intervals per phase (dt) or the spline's grid intervals; ``starts``: the cold starts of the flat-foot
    stage (:data:`COLD_MU_INITS`, run in parallel when the context has workers), the better verified
    optimum kept (gait B and the impactless variants inherit it through their gait A stage); ``refine``: re-solves on a
    refined mesh if the optimum converged but failed its verification (``refine_strategy``: "local"
    splits the failing intervals, "double" doubles the mesh); ``grade``: the dt meshes' end intervals
    shortened (0 uniform); ``spline_nodes``: the spline method's grid (default ``nodes``)."""

    method: str = "dt"
    nodes: int = 20
    starts: int = 2
    refine: int = 1
    grade: int = 0
    spline_nodes: int | None = None
    refine_strategy: str = "local"

    def __post_init__(self):
        if self.method not in METHOD_NAMES:
            raise InputError(f"unknown method {self.method!r} (expected one of {', '.join(METHOD_NAMES)})")
        for name, lo, hi in (("nodes", 4, MAX_INTERVALS), ("starts", 1, 2), ("refine", 0, MAX_REFINES), ("grade", 0, MAX_GRADE)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise InputError(f"{name} must be an integer {lo} to {hi}, got {v!r}")

    def dt(self, nodes: int) -> MethodSpec:
        return MethodSpec("dt", nodes, self.grade)

    def final(self) -> MethodSpec:
        return MethodSpec(self.method, self.nodes, self.grade if self.method == "dt" else 0)


@dataclass(frozen=True)
class ToeRise:
    """Gait B's guess from a flat-foot optimum (an Outcome or WarmStart of gait A): its motion retimed over
    the subphases (``flat_share`` of it flat) with the stance heel rising to ``angle`` (rad) in the toe
    phase and the stance ankle turning back by as much (:func:`~gaitopt.transcription.guess.with_toe_rise`).
    A frozen value, so that a branch holding it travels to a worker process.

    Why not the splines or the first guess: at 1 m/s gait B's spline had not converged after 500
    iterations, and dt from the first guess had not after 130 (its duals grew to 1e13); from gait A's
    optimum dt converged in 105 iterations at N = 10."""

    flat_share: float = 0.6
    angle: float = 0.105

    def __call__(self, problem, flat) -> WarmStart:
        from gaitopt.transcription.guess import impact_guess, with_toe_rise

        shares = {ph.name: (self.flat_share if not ph.toe_free else 1 - self.flat_share) for ph in problem.phases}
        base = retimed(flat, shares)
        traj = with_toe_rise(problem, base.trajectory, self.angle)
        return WarmStart(traj, impact_guess(problem, traj), list(base.stages), problem.label, problem.speed,
                         source=f"{base.label or 'A'} retimed, heel rising to {self.angle:.2f} rad")


#: gait B's two starts from gait A's optimum: the short toe rotation (60 % flat, the heel rising to 6 deg)
#: and the paper's long one (45 % flat, to 30 deg: its gait B at 1 m/s is 0.18 s flat + 0.24 s on the
#: toe, 36.9 deg); the better verified optimum is kept
TOE_RISES = (ToeRise(0.6, 0.105), ToeRise(0.45, 0.52))
toe_gait_from_flat = TOE_RISES[0]


def as_is(problem, other):
    """Another problem's optimum handed over unchanged (its branches retime it themselves)."""
    return other


def same_motion(problem, other) -> WarmStart:
    """Another problem's optimum as this problem's guess, unchanged (the impactless gait from the gait
    with an impact)."""
    from gaitopt.solve.warm import from_outcome

    return from_outcome(other) if isinstance(other, Outcome) else other


def is_flat_foot_guess_of_toe_gait(problem, guess) -> bool:
    """A guess with the flat subphase only, for a gait with a toe phase (e.g. a saved gait A for B)."""
    flat = [p.name for p in problem.phases if not p.toe_free]
    return problem.has_toe_phase and list(guess.trajectory.durations) == flat


def coarse_nodes(nodes: int) -> int:
    """The mesh of a schedule's first stage: half the final one when that leaves at least 8 intervals
    (20 -> 10), else the final mesh itself. Halving nests the meshes: the coarse optimum, a C2 cubic
    spline on its knots, is exactly representable on the fine mesh (every coarse interval split in
    two), so the fine stage starts nearly feasible (gait A at 1 m/s: constraint violation 1.8e-2 from
    N = 10 at N = 20, against 68 from N = 8)."""
    return nodes // 2 if nodes % 2 == 0 and nodes // 2 >= 8 else nodes


#: at most this many iterations in a fine stage of a multi-start branch: from two optima that differ by
#: 5e-5 rad gait A's N = 20 stage took 114 and 2445 iterations (the landscape is that rugged); a
#: branch stuck there is cut and the other one kept
FINE_MAX_ITER = 600
#: the fine stage's own Ipopt settings (over the warm start's, WARM_START_OPTIONS): its start, the coarse
#: optimum on the nested mesh, is nearly optimal, so the barrier starts at 1e-5 instead of the warm
#: start's 1e-4. Measured on gait A's fine stage from both cold starts' coarse optima, 18 problems
#: (the calibrated robot at 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 2.0 m/s, the anthropometric at 1.0;
#: ``scripts/schedule_experiments.py fine-options``): 1030 iterations in all and no failure, against
#: 2582 and three 600-iteration caps (1.0 m/s from one start, 1.2 m/s from both: `gaitopt solve --gait
#: A --speed 1.2` had no optimum to keep) with 1e-4; the same optima (to 0.01 %, with 1.2 m/s at J 2904.2
#: where the capped stages stood at 2906.0)
FINE_STAGE_OPTIONS = (("ipopt.mu_init", 1e-5),)


#: a local refinement's own Ipopt settings (over the warm start's): its start, the previous optimum on the
#: mesh with its failing intervals split, is nearly optimal, so the barrier starts at 1e-6 instead of
#: 1e-4. Measured on 12 continuation steps of the committed sweep, each followed by up to 6 refinements
#: (A, B and impactless B from 0.4, 0.8, 1.2, 1.6 m/s to 0.2 m/s faster; ``scripts/schedule_experiments.py
#: continuation``): the refinements took 850 iterations and 69 s of solve against 1168 and 133 s (1e-5:
#: 1046 and 104 s), all 12 verified, the same optima but A at 1.4 m/s (0.18 % cheaper) and impactless B at
#: 1.8 m/s (0.07 % dearer)
REFINE_STAGE_OPTIONS = (("ipopt.mu_init", 1e-6),)


def fine_stage(schedule: Schedule, cap: bool) -> Solve:
    """dt at the schedule's mesh from the previous (coarse) optimum, with FINE_STAGE_OPTIONS; ``cap``: at
    most FINE_MAX_ITER iterations (a multi-start branch)."""
    return Solve(schedule.dt(schedule.nodes),
                 ipopt=FINE_STAGE_OPTIONS + ((("ipopt.max_iter", FINE_MAX_ITER),) if cap else ()))


#: a toe gait's coarse optimum is finished by at most this many local refinements (the intervals where
#: the verification fails split, :class:`~gaitopt.solve.steps.RefineOnFailure`), not by the uniform fine
#: mesh: gait B at 1 m/s on the calibrated robot, after the coarse (flat 10, toe 10) stage that failed on
#: the passive toe between the points: two local refinements (toe 12, then 14 intervals) verified in
#: 114 s (J 1819.0); (flat 20, toe 20) stopped at its 600-iteration cap after 327 s, not converged;
#: (flat 20, toe 10) and two refinements verified in 401 s (J 1785.0); (flat 20, toe 6) and two did not
#: verify in 104 s (README "Speed")
TOE_REFINES = 3

#: a toe gait's coarse mesh is graded first (each phase's end intervals 1/2 and 1/4 of the others, at
#: least this grade): heel-off and the impact are where its motion changes fastest. Gait B at 1 m/s on
#: the calibrated robot, from the committed gait A: uniform (flat 10, toe 10), 82 s, J 1782.3 (the 5.2 deg
#: rotation kept; the 45 deg branch verified at J 1799.5); graded, 63 s, J 1747.4 (the 45 deg rotation,
#: verified after two local refinements; the short branch verified at once at J 1773.2)
TOE_GRADE = 2
#: ... at most this many iterations; if it has not converged, the uniform coarse mesh instead. The graded
#: stages converged in 92-305 iterations (gait B and impactless B, both Hydroids, 1 m/s); on the G1 at
#: 0.5 m/s both branches were still crawling at 500 (the barrier at 1e-6, primal infeasibility 1e-3),
#: where the uniform mesh verifies
TOE_GRADED_MAX_ITER = 400


def coarse_then_fine(schedule: Schedule, start: StartKind, coarse: int | None = None, cap: bool = False,
                     toe: bool = False, refine: bool = True):
    """dt at the coarse mesh from the previous optimum, then at the schedule's mesh if finer (mesh
    continuation: a large change of the motion is made where the NLP is small); ``cap``: the fine stage
    at most FINE_MAX_ITER iterations. ``toe`` (a gait with a toe phase): the coarse optimum refined
    locally where it fails its verification (:data:`TOE_REFINES`) in place of the fine mesh, on a graded
    coarse mesh (:data:`TOE_GRADE`), or on the uniform one if that did not converge
    (:data:`TOE_GRADED_MAX_ITER`); ``refine`` False: the toe gait's coarse optimum not refined."""
    if schedule.method == "spline":
        return Sequence((Solve(schedule.final(), start),))
    coarse = coarse_nodes(schedule.nodes) if coarse is None else min(coarse, schedule.nodes)
    if toe:
        graded = Solve(MethodSpec("dt", coarse, max(schedule.grade, TOE_GRADE)), start,
                       ipopt=(("ipopt.max_iter", TOE_GRADED_MAX_ITER),))
        uniform = Solve(schedule.dt(coarse), start)
        return FirstUsable(tuple(RefineOnFailure(Sequence((st,)), TOE_REFINES if refine else 0, "local",
                                                 REFINE_STAGE_OPTIONS) for st in (graded, uniform)),
                           accept=converged)
    steps = [Solve(schedule.dt(coarse), start)]
    if coarse < schedule.nodes:
        steps.append(fine_stage(schedule, cap))
    return Sequence(tuple(steps))


#: the cold starts of a flat-foot gait: dt from the first guess with Ipopt's initial barrier parameter at
#: each of these values, in parallel on two cores (both starts cost one's wall time). Measured on 9 cold
#: gait A problems (N = 8; two robots, 0.4-1.4 m/s; README "Speed"): mu_init 0.01 took 1615 iterations
#: in all, 0.1 took 1618, and they reach different local minima on some problems (the anthropometric
#: robot at 1 m/s: J 1052.7 from 0.01, 609.5 from 0.1), so the two starts are kept, the better verified
COLD_MU_INITS = (1e-2, 1e-1)


def _flat_foot_pipeline(schedule: Schedule):
    """Gait A (a flat-foot gait) from the first guess.

    dt: ``starts`` branches, each a cold dt stage at the coarse mesh (:func:`coarse_nodes`; Ipopt's
    initial barrier parameter from :data:`COLD_MU_INITS`), then dt at the schedule's mesh from it (at
    most FINE_MAX_ITER iterations); the better verified optimum is kept
    (:func:`~gaitopt.solve.outcome.select_best`); in parallel when the context has workers. Why not
    the paper's splines as dt's warm start, as before: with the elastic rear takeoff they converge (9
    problems of the measurement above: 2902 iterations, 357 s), but they cost 2-3 times a cold dt stage
    and their optimum is a worse minimum to start from (J 3252 against 2448 at 1 m/s).

    spline: the paper's parameterisation alone, from the first guess (``--method spline``)."""
    if schedule.method == "spline":
        return Solve(MethodSpec("spline", schedule.spline_nodes or schedule.nodes), StartKind.FIRST_GUESS)
    coarse = coarse_nodes(schedule.nodes)
    branches = []
    for mu in COLD_MU_INITS[:schedule.starts]:
        cold = Solve(schedule.dt(coarse), StartKind.FIRST_GUESS, ipopt=(("ipopt.mu_init", mu),))
        fine = fine_stage(schedule, cap=schedule.starts > 1)
        branches.append(Sequence((cold, fine)) if coarse < schedule.nodes else cold)
    return branches[0] if len(branches) == 1 else MultiStart(tuple(branches))


def toe_branches(schedule: Schedule, start: StartKind, refine: bool = True):
    """Gait B from a flat-foot optimum: one branch per start of :data:`TOE_RISES` (retimed with the heel
    rising, then dt on the coarse mesh, refined locally where it fails its verification; ``refine``
    False: not refined), the better verified optimum kept."""
    rises = TOE_RISES[:schedule.starts]
    branches = tuple(Sequence((Retime(r), coarse_then_fine(schedule, start, toe=True, refine=refine))) for r in rises)
    return branches[0] if len(branches) == 1 else MultiStart(branches)


def _warm_start_schedule(schedule: Schedule) -> Schedule:
    """``schedule`` for a gait solved only to warm-start another: dt on the coarse mesh
    (:func:`coarse_nodes`; the spline keeps its N), no refinements."""
    return replace(schedule, nodes=coarse_nodes(schedule.nodes) if schedule.method == "dt" else schedule.nodes,
                   refine=0)


def _toe_gait_from_flat(problem: "GaitProblem", schedule: Schedule, refine: bool = True):
    """A toe gait from the first guess: its flat-foot sibling's default pipeline on the coarse mesh (gait A
    there is enough to start from), then :func:`toe_branches` from its optimum (``refine`` False: the toe
    branches' coarse optima not refined locally)."""
    from gaitopt.problem.gait import flat_foot_sibling

    sub = _warm_start_schedule(schedule)
    return FromGait(flat_foot_sibling, default_pipeline(flat_foot_sibling(problem), sub), as_is,
                    toe_branches(schedule, StartKind.OTHER_GAIT, refine=refine))


def default_pipeline(problem: "GaitProblem", schedule: Schedule = Schedule(), guess=None):
    """The schedule for ``problem`` (see :class:`Schedule`), as a composition of steps:

    * with a ``guess`` of the same phases: dt (or the spline) from it;
    * with a flat-foot ``guess`` for a toe gait (a saved gait A for gait B): :func:`toe_branches`;
    * an impactless gait: the same gait with an impact first (its own default pipeline on the coarse mesh,
      :func:`coarse_nodes`; a toe gait's toe branches not refined locally, since that optimum only
      warm-starts the next stage), then the impactless gait from its optimum on the coarse mesh, then the
      fine one (a flat-foot gait) or local refinements (a toe gait, :data:`TOE_REFINES`): at 1 m/s,
      impactless gait B at N = 10 from gait B's N = 10 optimum converged in 128 iterations; at N = 20
      directly it had not converged after 5 minutes. Gait B's refinements left out: 44.7 s against
      61.7 s from the first guess, the same optimum (J 2527.4; ``scripts/schedule_experiments.py
      impactless-start``, README "Speed");
    * a toe gait (B): gait A's default pipeline on the coarse mesh first, then B from it by the short and
      the long toe rotation (:func:`toe_branches`), each on the coarse mesh, refined locally;
    * a flat-foot gait (A): :func:`_flat_foot_pipeline` (cold starts on a coarse mesh, then the mesh).

    Every schedule ends with ``schedule.refine`` refinements if the final optimum fails its
    verification between the points (:class:`~gaitopt.solve.steps.RefineOnFailure`)."""
    from gaitopt.problem.gait import with_impact

    refine = schedule.refine if schedule.method == "dt" else 0
    if guess is not None:
        if is_flat_foot_guess_of_toe_gait(problem, guess):
            body = toe_branches(schedule, StartKind.OTHER_GAIT)
        else:
            body = Solve(schedule.final(), StartKind.GUESS)
    elif problem.impactless:
        sub = _warm_start_schedule(schedule)
        base = with_impact(problem)
        first = _toe_gait_from_flat(base, sub, refine=False) if base.has_toe_phase else default_pipeline(base, sub)
        body = FromGait(with_impact, first, same_motion,
                        coarse_then_fine(schedule, StartKind.OTHER_GAIT, toe=problem.has_toe_phase))
    elif problem.has_toe_phase:
        body = _toe_gait_from_flat(problem, schedule)
    else:
        body = _flat_foot_pipeline(schedule)
    return RefineOnFailure(body, refine, schedule.refine_strategy, REFINE_STAGE_OPTIONS) if refine else body


def solve_gait(problem: "GaitProblem", pipeline=None, guess=None, context: SolveContext | None = None) -> Outcome:
    """Solve ``problem`` by ``pipeline`` (a step, or a :class:`Schedule` for :func:`default_pipeline`;
    default ``Schedule()``) from ``guess`` (a WarmStart, an Outcome, or None) in ``context``."""
    if pipeline is None or isinstance(pipeline, Schedule):
        pipeline = default_pipeline(problem, pipeline or Schedule(), guess)
    ctx = context or SolveContext()
    try:
        return pipeline.run(problem, guess, ctx)
    finally:
        if context is None:
            ctx.close()


__all__ = ["Schedule", "default_pipeline", "solve_gait", "ToeRise", "TOE_RISES", "toe_gait_from_flat", "same_motion",
           "as_is", "is_flat_foot_guess_of_toe_gait", "coarse_nodes", "COLD_MU_INITS", "FINE_MAX_ITER",
           "FINE_STAGE_OPTIONS", "TOE_REFINES", "TOE_GRADE", "TOE_GRADED_MAX_ITER", "toe_branches", "coarse_then_fine"]
