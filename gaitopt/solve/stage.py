"""One stage of a solve: transcribe (or reuse) one NLP, start it from a guess, run Ipopt, verify.

:func:`solve_stage` is the single place where a pipeline step meets the transcription, Ipopt and the
verification; every step of :mod:`gaitopt.solve.steps` calls it. The :class:`SolveContext` holds what
every stage of one run shares: Ipopt options, the verification's grid factor, compilation, the cache of
transcribed NLPs, and a progress callback.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

from gaitopt import interrupt
from gaitopt.solve.outcome import Outcome, Stage, StartKind
from gaitopt.transcription.ipopt import solve
from gaitopt.transcription.nlp import transcribe

if TYPE_CHECKING:
    from gaitopt.problem.gait import GaitProblem
    from gaitopt.solve.parallel import WorkerPool
    from gaitopt.solve.reuse import NLPCache
    from gaitopt.transcription.methods import MethodSpec

#: Ipopt's settings for a stage started from an optimum (a warm start): a small initial barrier parameter
#: and bound push, so that the first iterations do not move the start away from its bounds, and the dual
#: step chosen to minimise the dual infeasibility (the multipliers of a warm stage start from Ipopt's own
#: initialisation, not from the previous optimum; with the dual step tied to the primal one they lagged).
#: Measured on the fine stage (N = 20 from the N = 10 optimum) of gait A: 8 problems (the calibrated robot
#: at 0.6, 1.0 and 1.4 m/s, the anthropometric one at 1.0, each from the two cold starts): 1017 iterations
#: in all and one failure (600-iteration cap, from a coarse optimum the other start reached in 114) with
#: the dual step tied, 418 iterations and none with "min-dual-infeas", the same optima (README "Speed").
#: Not in the cold stages: over the same 8 cold solves it gave 1635 iterations against 1654.
WARM_START_OPTIONS = {"ipopt.mu_init": 1e-4, "ipopt.bound_push": 1e-6, "ipopt.bound_frac": 1e-6,
                      "ipopt.alpha_for_y": "min-dual-infeas"}
#: Ipopt's barrier settings for a stage started from the first guess: mu_init 0.01 instead of Ipopt's 0.1.
#: Measured on cold gait A solves at N = 8 (5 speeds and robots, README "Speed"): with the elastic rear
#: takeoff, 685 iterations in all against 1063 with Ipopt's default
COLD_START_OPTIONS = {"ipopt.mu_init": 1e-2}
#: ... and for a dt stage from the first guess, Ipopt's gradient-based scaling of every row (and the cost)
#: whose gradient at the start exceeds 10, not 100. Measured on gait A's cold stage (N = 10, the 8
#: problems above, each at mu_init 0.01 and 0.1; then the fine stage from it): 1219 iterations in all
#: against 1383, fewer on 6 of the 8, the same optima, the fine stages unchanged (calibrated robot,
#: 1 m/s: 74 and 103 iterations against 118 and 220). Not in a warm stage: the fine stage of gait A at
#: 1 m/s took 428 iterations with it against 73 (``scripts/schedule_experiments.py cold-scaling`` and
#: ``newton-steps``; README "Speed"). The spline method's cold stage was not measured and keeps the default.
DT_COLD_START_OPTIONS = {"ipopt.nlp_scaling_max_gradient": 10.0}
#: Ipopt's settings for a stage whose guess carries the multipliers of the same NLP (a
#: :class:`~gaitopt.solve.warm.WarmStart` with :class:`~gaitopt.solve.warm.Duals` that fit: another speed
#: of the same problem on the same mesh), over WARM_START_OPTIONS: Ipopt starts from those multipliers
#: (``warm_start_init_point``) instead of its own least-squares estimate. Off by default
#: (``SolveContext.dual_warm``): issue 16's lever 6, measured on 12 continuation steps of the committed
#: sweep (A, B, impactless B from 0.4, 0.8, 1.2, 1.6 m/s to 0.2 m/s faster, each on the source's mesh with
#: up to 6 refinements; ``scripts/schedule_experiments.py continuation``): 1941 iterations in all against
#: 1731 without the multipliers (1933 with pushes and mu_init at 1e-6), 231 s of wall against 275: fewer
#: on 6 of the 12 (B and impactless B at 0.4-1.2 m/s) and up to 3.3x more on others (B 1.6 -> 1.8 m/s: 510
#: against 154), the same optima. Why: from an optimum itself
#: (gait A, N = 8) with the barrier at 1e-6 and the pushes at 1e-8 they stop Ipopt in 1 iteration against
#: 22 without, but 0.1 m/s away, where the active set changes, they took 84 against 39 (107 against 60
#: with 1e-9): an interior point's warm start does not survive an active-set change
DUAL_WARM_OPTIONS = {"ipopt.warm_start_init_point": "yes"}
#: an elastic term's slack above this (scaled units) after a converged solve means the penalty was too
#: weak there: the stage is re-solved from its optimum with the weights ELASTIC_RAISE times larger, at
#: most ELASTIC_RAISES times (the same NLP: the weight scale is its parameter p[1])
ELASTIC_SLACK_TOL, ELASTIC_RAISE, ELASTIC_RAISES = 1e-6, 10.0, 2
#: elastic terms (the rear takeoff) are elastic in the stages from the first guess only: from an
#: infeasible start the hard constraint's multipliers grew to 1e11 (README "Speed"); from an optimum
#: (every warm stage) the hard constraint is well behaved, while an elastic one let the N = 20 stage of
#: gait A drift to a minimum of the penalty with the rear foot pushing into the ground (617 iterations,
#: J 2062 against 2448, then two weight raises)
ELASTIC_COLD_ONLY = True


@dataclass
class SolveContext:
    """Settings every stage of one run shares. ``ipopt_options`` apply to every stage (after a step's
    own); ``verify_factor``: the verification's fine grid splits each mesh interval into this many parts;
    ``compile``: per-point derivatives as compiled C (True, False, or AUTO: a cached library, else built in
    the background, :mod:`gaitopt.transcription.compiled`); ``cache``: an NLPCache (None: build every NLP);
    ``progress``: called with each Stage as it finishes; ``live``: called with (stage label, iteration,
    scaled cost, constraint violation) at every Ipopt iteration (None: no callback); ``workers``: worker
    processes for the branches of a multi-start (:mod:`gaitopt.solve.parallel`; 1 runs them here);
    ``dual_warm``: a stage starts from its guess's multipliers when they are the same NLP's
    (:data:`DUAL_WARM_OPTIONS`; off: measured not to pay)."""

    ipopt_options: dict = field(default_factory=dict)
    verify_factor: int = 4
    compile: bool | str = False
    cache: "NLPCache | None" = None
    progress: Callable[[Stage], None] | None = None
    live: Callable[[str, int, float, float], None] | None = None
    #: worker processes for a multi-start's branches (1: serial, in this process)
    workers: int = 1
    #: start a stage from its guess's multipliers when they are the same NLP's (DUAL_WARM_OPTIONS; measured
    #: not to pay, hence off)
    dual_warm: bool = False
    _pool: "WorkerPool | None" = field(default=None, repr=False)

    def notify(self, stage: Stage) -> None:
        if self.progress is not None:
            self.progress(stage)

    def pool(self):
        """The run's :class:`~gaitopt.solve.parallel.WorkerPool` (created when first needed)."""
        if self._pool is None:
            from gaitopt.solve.parallel import WorkerPool

            self._pool = WorkerPool(self.workers)
        return self._pool

    def close(self) -> None:
        """Stop the worker processes, if any."""
        if self._pool is not None:
            self._pool.close()
            self._pool = None


def solve_stage(problem: "GaitProblem", spec: "MethodSpec", guess, start: StartKind, ctx: SolveContext,
                ipopt: dict | None = None, warm_options: bool | None = None) -> Outcome:
    """Solve ``problem`` by the method of ``spec`` from ``guess`` (anything with ``trajectory``, ``values``
    and ``stages``: a WarmStart, an Outcome, or a first guess) and verify the optimum; the outcome's
    history is the guess's followed by this stage. ``ipopt``: this stage's own options (the context's
    are applied after them); ``warm_options``: Ipopt's warm-start barrier settings (default: for any
    start but the first guess)."""
    from gaitopt.verify import verify

    warm = start.warm if warm_options is None else bool(warm_options)
    opts = dict(WARM_START_OPTIONS if warm else COLD_START_OPTIONS)
    if not warm and spec.name == "dt":
        opts.update(DT_COLD_START_OPTIONS)
    method = spec.build()
    elastic = start is StartKind.FIRST_GUESS  # elastic mode is a device of cold starts (ELASTIC_COLD_ONLY)
    duals = getattr(guess, "duals", None)
    if not (warm and ctx.dual_warm and duals is not None and duals.fits(problem, method.exact_spec(problem), elastic)):
        duals = None
    if duals is not None:
        opts.update(DUAL_WARM_OPTIONS)
    opts.update(ipopt or {})
    opts.update(ctx.ipopt_options)
    if ctx.cache is not None:
        tp, reused = ctx.cache.get(problem, method, opts, ctx.compile, elastic)
    else:
        tp, reused = transcribe(problem, method, opts, compile=ctx.compile, elastic=elastic), False
    tp.start_from(guess.trajectory, guess.values)
    lam = {}
    if duals is not None:
        if duals.lam_x.shape != (tp.layout.size,) or duals.lam_g.shape != tp.lbg.shape:
            raise ValueError(f"multipliers of sizes {duals.lam_x.size}, {duals.lam_g.size} for the NLP of "
                             f"{problem.label} with {tp.layout.size} variables and {tp.lbg.size} rows")
        lam = {"lam_g0": duals.lam_g, "lam_x0": duals.lam_x}
    label = problem.label
    live = None if ctx.live is None else (lambda it, f, viol: ctx.live(f"{label} {method.name}", it, f, viol))
    stages = list(getattr(guess, "stages", []))
    res = solve(tp, live=live, **lam)
    interrupt.check()  # CasADi swallows a Ctrl-C during Ipopt's iterations: re-raise it (issue 10)
    stages.append(Stage(label, method.exact_spec(problem), start, res, 0.0 if reused else tp.build_time, reused,
                        tp.compiled, warm, elastic=elastic, duals=duals is not None))
    ctx.notify(stages[-1])
    for _ in range(ELASTIC_RAISES):  # an elastic row still violated: a local minimum of the penalty, not an optimum
        if not (res.success and res.elastic_slack > ELASTIC_SLACK_TOL):
            break
        tp.elastic_scale *= ELASTIC_RAISE
        res = solve(tp, res.x, live=live)
        interrupt.check()
        stages.append(Stage(label, stages[-1].method, StartKind.PREVIOUS, res, 0.0, True, tp.compiled, True,
                            elastic_scale=tp.elastic_scale, elastic=elastic))
        ctx.notify(stages[-1])
    tp.elastic_scale = 1.0
    traj = method.trajectory(problem, res.values)
    report = verify(problem, traj, res.V_plus, res.impulse, factor=ctx.verify_factor)
    return Outcome(problem, stages[-1].method, stages, traj, report, res.values)


__all__ = ["SolveContext", "solve_stage", "WARM_START_OPTIONS", "DUAL_WARM_OPTIONS", "COLD_START_OPTIONS",
           "DT_COLD_START_OPTIONS"]
