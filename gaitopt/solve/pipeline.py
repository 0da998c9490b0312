"""Solve a gait: first guess, the paper's splines, direct transcription warm-started from them,
then independent verification.

    problem = gait_a(1.0)
    outcome = solve_gait(problem, method="dt", nodes=20)
    outcome.status            # "optimal" only if Ipopt converged *and* the verification passed

Stages (each timed; the symbolic build is reported apart from the solve):
1. a first guess by inverse kinematics of the double support (:mod:`gaitopt.transcription.guess`);
2. the paper's parameterisation (``spline``) solved from it;
3. for ``method="dt"``: Hermite-Simpson direct transcription, initialised by sampling the spline
   solution on the mesh (its optimum can only be lower: the spline trajectories are feasible for it);
   the spline stage is capped at SPLINE_WARM_MAX_ITER iterations and its last iterate is used if it is
   nearly feasible (:func:`usable_warm_start`); otherwise dt starts from the first guess instead (a
   cold start, slower);
4. :func:`gaitopt.verify.verify` re-checks the optimum with Pinocchio on a 4x finer grid.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from gaitopt import interrupt
from gaitopt.errors import InputError
from gaitopt.transcription.guess import impact_guess, swing_trajectory
from gaitopt.transcription.hermite_simpson import MAX_GRADE, HermiteSimpson
from gaitopt.transcription.nlp import NLPResult, solve, transcribe
from gaitopt.transcription.spline import PaperSpline

METHODS = {"dt": HermiteSimpson, "spline": PaperSpline}
SPLINE_WARM_NODES = 8  #: grid intervals of the spline solve that warm-starts dt
#: the spline stage as dt's warm start: at most this many iterations, and its last iterate is used if
#: its largest scaled constraint violation is below WARM_VIOLATION even when Ipopt has not converged
#: (gait B's spline reaches cost 927.6 at a violation of 6e-8 by 600 iterations and then stalls there
#: for thousands more; dt from that iterate converges in 71)
SPLINE_WARM_MAX_ITER, WARM_VIOLATION = 500, 1e-4
#: mesh intervals at which gait B is started from gait A's optimum (then refined to the mesh asked for)
TOE_FROM_FLAT_NODES = 10
#: mesh intervals at which an impactless gait is started from the same gait with an impact (then refined)
IMPACTLESS_FROM_NODES = 10
#: mesh intervals of dt from the first guess when a finer mesh is asked for (then refined from its
#: optimum): on the calibrated robot dt from the first guess at N = 20 had not converged after 17
#: minutes, at N = 8 it took 365 iterations and the refinement to N = 20 121 (about 2 minutes in all)
COLD_DT_NODES = 8
WARM_START_OPTIONS = {"ipopt.mu_init": 1e-4, "ipopt.bound_push": 1e-6, "ipopt.bound_frac": 1e-6}


@dataclass
class Stage:
    """One NLP solve: its method, build and solve times (s), Ipopt's statistics and cost (N^2.m.s)."""

    method: str
    nodes: int
    build_time: float
    result: NLPResult
    warm: bool = False  #: started from an earlier stage's optimum (else from the first guess)
    compiled: bool = False  #: per-point derivatives compiled to C
    gait: str = ""  #: the problem this stage solved: "A", "B", "B-impactless" (a gait's warm start may be another's)
    reused: bool = False  #: its NLP came from a cache (built for another speed): no build time

    def stats(self) -> dict:
        r = self.result
        return {"gait": self.gait, "method": self.method, "nodes": self.nodes, "warm_start": self.warm, "compiled": self.compiled,
                "reused_nlp": self.reused, "timing_s": dict(r.timing),
                "status": r.status, "success": r.success, "iterations": r.iterations, "wall_time_s": r.wall_time,
                "build_time_s": self.build_time,
                "cost": r.cost, "max_scaled_violation": r.max_scaled_violation}


@dataclass
class Outcome:
    problem: object
    method: str
    nodes: int
    stages: list[Stage]
    trajectory: object
    report: object  # gaitopt.verify.VerificationReport
    values: dict = field(repr=False, default_factory=dict)

    @property
    def final(self) -> Stage:
        return self.stages[-1]

    @property
    def status(self) -> str:
        if not self.final.result.success:
            return "not_converged"
        if not self.report.passed:
            return "verification_failed"
        return "optimal"


def warm_values(values: dict) -> dict:
    """What an optimum hands to the next stage besides its trajectory: the impact's V+ and impulse and
    the cost integrals."""
    return {k: v for k, v in values.items() if k.startswith("impact.") or k.endswith(".integral")}


@dataclass
class _Run:
    """The settings every stage of one :func:`solve_gait` call shares."""

    ipopt_options: dict | None = None
    verify_factor: int = 4
    compile: bool = False
    progress: object = None
    cache: object = None  #: an :class:`~gaitopt.solve.reuse.NLPCache`, or None (build every NLP)
    spline_nodes: int | None = None
    starts: int = 1  #: dt starts of a flat-foot gait (2: also from the first guess, the best kept)
    grade: int = 0  #: dt meshes graded at each phase start (HermiteSimpson's ``grade``)

    def method(self, name: str, nodes: int):
        """The transcription ``name`` ("dt" or "spline") at ``nodes`` intervals."""
        return HermiteSimpson(nodes, self.grade) if name == "dt" else METHODS[name](nodes)

    def notify(self, stage) -> None:
        if self.progress is not None:
            self.progress(stage)


def _stage(problem, method, guess_traj, guess_values, warm: bool, run: _Run,
           ipopt_options: dict | None = None) -> Stage:
    """Transcribe (or reuse from ``run.cache``) and solve one NLP from a guess."""
    opts = dict(WARM_START_OPTIONS if warm else {})
    opts.update(run.ipopt_options if ipopt_options is None else ipopt_options)
    if run.cache is not None:
        tp, reused = run.cache.get(problem, method, opts, run.compile)
    else:
        tp, reused = transcribe(problem, method, opts, compile=run.compile), False
    method.guess_from(problem, tp.layout, guess_traj, guess_values)
    for name, value in guess_values.items():
        if name in tp.layout:
            tp.layout.set_initial(name, value)
    tp.initialise_integrals()
    res = solve(tp)
    interrupt.check()  # CasADi swallows a Ctrl-C during Ipopt's iterations: re-raise it (issue 10)
    nodes = getattr(method, "N", getattr(method, "M", 0))
    label = problem.name + ("-impactless" if problem.options.get("impactless") else "")
    st = Stage(method.name, nodes, 0.0 if reused else tp.build_time, res, warm, run.compile, label, reused)
    run.notify(st)
    return st


def solve_gait(problem, method: str = "dt", nodes: int = 20, spline_nodes: int | None = None,
               ipopt_options: dict | None = None, verify_factor: int = 4, compile: bool = False,
               guess=None, progress=None, cache=None, refine: int = 0, starts: int = 1, grade: int = 0) -> Outcome:
    """Solve ``problem`` with ``method`` ("dt" or "spline"); see the module docstring. ``compile``:
    evaluate the per-point derivatives as compiled C (:mod:`gaitopt.transcription.compiled`).

    ``guess``: an earlier optimum to warm-start from (an :class:`Outcome`, or any object with a
    ``trajectory`` and a ``values`` dict): the first guess and the spline stage are skipped and
    ``method`` starts from it directly (the trajectory is resampled on the new mesh, so the guess may
    come from another speed or mesh). ``progress``: called with each :class:`Stage` as it finishes.
    ``cache``: an :class:`~gaitopt.solve.reuse.NLPCache`; an NLP it holds for a problem of the same
    structure at another speed is reused, not rebuilt (its stage says ``reused``, build time 0).
    ``refine``: up to this many mesh doublings (dt) when Ipopt converged but the fine-grid verification
    failed (a constraint broken between the points, e.g. the passive toe torque just after heel-off):
    the problem is re-solved at 2N from that optimum, its stages appended; ``outcome.nodes`` is the
    final mesh.
    ``starts``: 2 also starts the flat-foot dt stage from the first guess (Ipopt's cold start options;
    on COLD_DT_NODES intervals, then refined to ``nodes`` from that optimum) besides the spline
    optimum, and keeps the better verified optimum (both stages are in the outcome, the kept one last); gait B and the impactless variants inherit it through their gait A stage. At
    1 m/s, N = 20, gait A from the first guess reached J 577.0 against 605.8 from the spline (both
    verified): the landscape has several minima. ``grade``: the dt meshes' first intervals of each
    phase shortened (:class:`~gaitopt.transcription.hermite_simpson.HermiteSimpson`), 0 = uniform.

    An impactless problem without a guess is warm-started from the same gait with an impact (its
    stages come first in the outcome), at a coarse mesh and then refined (:func:`_solve_from_impact`):
    the impactless landing from the first guess converged poorly (gait A: not in 17 minutes)."""
    if method not in METHODS:
        raise InputError(f"unknown method {method!r} (expected one of {', '.join(METHODS)})")
    if not isinstance(nodes, int) or nodes < 4:
        raise InputError(f"nodes must be an integer >= 4, got {nodes!r}")
    if not isinstance(grade, int) or not 0 <= grade <= MAX_GRADE:
        raise InputError(f"grade must be an integer 0 to {MAX_GRADE}, got {grade!r}")
    run = _Run(dict(ipopt_options or {}), verify_factor, compile, progress, cache, spline_nodes, starts, grade)
    if guess is None:
        out = _solve_cold(problem, method, nodes, run)
    elif is_flat_foot_guess_of_toe_gait(problem, guess):  # gait B from a saved gait A, as from a cold A
        out = _toe_gait_from(problem, method, nodes, guess, [], run)
    else:
        out = _solve_from(problem, method, nodes, guess, run)
    for _ in range(refine if method == "dt" else 0):
        if out.report.passed or not out.final.result.success:
            break
        finer = _solve_from(problem, method, 2 * out.nodes, out, run)
        finer.stages = out.stages + finer.stages
        out = finer
    return out


def _solve_cold(problem, method, nodes, run: _Run) -> Outcome:
    if problem.options.get("impactless"):  # from the same gait with an impact: an easier start
        return _solve_from_impact(problem, method, nodes, run)
    if any(p.toe_free for p in problem.phases):  # gait B from gait A's optimum, by the same method
        return _solve_from_flat_foot(problem, nodes, run, method)
    first = swing_trajectory(problem)
    # as a warm start the spline needs no fine grid: its 37 parameters do not grow with it
    spline = PaperSpline(run.spline_nodes or (nodes if method == "spline" else min(nodes, SPLINE_WARM_NODES)))
    sp_opts = dict(run.ipopt_options)
    if method == "dt":
        sp_opts.setdefault("ipopt.max_iter", SPLINE_WARM_MAX_ITER)
    st_sp = _stage(problem, spline, first, impact_guess(problem, first), False, run, sp_opts)
    traj, values = spline.trajectory(problem, st_sp.result.values), st_sp.result.values
    if method != "dt":
        return _finish(problem, method, nodes, [st_sp], traj, values, run.verify_factor)
    dt = run.method("dt", nodes)
    starts = []  # (trajectory, values, warm): from the spline optimum, and/or from the first guess
    if usable_warm_start(st_sp.result):
        starts.append((traj, warm_values(values), True))
    if not starts or run.starts >= 2:
        starts.append((first, impact_guess(problem, first), False))
    outs = []
    for trj, vals, warm in starts:
        m = dt if warm or nodes <= COLD_DT_NODES else run.method("dt", COLD_DT_NODES)
        st = _stage(problem, m, trj, vals, warm, run)
        out = _finish(problem, method, m.N, [st], m.trajectory(problem, st.result.values), st.result.values,
                      run.verify_factor)
        if m is not dt:  # the first guess's optimum on the coarse mesh, refined to the mesh asked for
            fine = _solve_from(problem, method, nodes, out, run)
            fine.stages = [st] + fine.stages
            out = fine
        outs.append(out)
    best = best_outcome(outs)
    best.stages = [st_sp] + [s for o in outs if o is not best for s in o.stages] + best.stages  # the kept one last
    return best


def best_outcome(outcomes: list[Outcome]) -> Outcome:
    """The verified optimum of least cost (ties: the earlier); if none verified, the first."""
    ok = [o for o in outcomes if o.status == "optimal"]
    return min(ok, key=lambda o: o.report.cost) if ok else outcomes[0]


def _solve_from_flat_foot(problem, nodes, run: _Run, method: str = "dt") -> Outcome:
    """A gait with a toe phase, warm-started from the optimum of its flat-foot sibling (gait A for
    gait B): that motion retimed over the subphases (FLAT_SHARE_FROM_FLAT of it flat), the heel rising
    to TOE_ANGLE_FROM_FLAT in the toe phase (:func:`~gaitopt.transcription.guess.with_toe_rise`).

    The change of gait is made at TOE_FROM_FLAT_NODES intervals, then refined to ``nodes`` from that
    optimum. Why not the spline stage: at 1 m/s gait B's spline had not converged after 500 iterations
    (a violation of 1e-3 left), and dt from the first guess had not after 130 (its duals grew to 1e13).
    From gait A's optimum dt converged in 105 iterations at N = 10 to a verified optimum 22 % cheaper
    than gait A's; at N = 20 directly it crept down by small regularised steps (cost 0.85 -> 0.75 of
    J_REF in iterations 120-160), while N = 20 from the N = 10 optimum converged in about 150.

    ``method="spline"``: the same start for the paper's parameterisation, from gait A's *spline*
    optimum, and one spline stage of gait B on ``nodes`` grid intervals (its parameters do not grow with
    the grid, so no coarse stage)."""
    from gaitopt.problem.gait import flat_foot_sibling

    prior = _solve_cold(flat_foot_sibling(problem), method, nodes, run)
    return _toe_gait_from(problem, method, nodes, prior, prior.stages, run)


def is_flat_foot_guess_of_toe_gait(problem, guess) -> bool:
    """A guess with the flat subphase only, for a gait with a toe phase (e.g. a saved gait A for B)."""
    has_toe = any(p.toe_free for p in problem.phases)
    return has_toe and list(guess.trajectory.durations) == [p.name for p in problem.phases if not p.toe_free]


def _toe_gait_from(problem, method, nodes, prior, earlier, run: _Run) -> Outcome:
    """A gait with a toe phase from a flat-foot optimum ``prior`` (an Outcome or a WarmStart): its
    motion retimed over the subphases, the heel rising (see :func:`_solve_from_flat_foot`), solved at
    TOE_FROM_FLAT_NODES, then refined to ``nodes``; ``earlier`` stages come first in the outcome."""
    from gaitopt.solve.warm import WarmStart, retimed
    from gaitopt.transcription.guess import FLAT_SHARE_FROM_FLAT, with_toe_rise

    shares = {ph.name: (FLAT_SHARE_FROM_FLAT if not ph.toe_free else 1 - FLAT_SHARE_FROM_FLAT)
              for ph in problem.phases}
    base = retimed(WarmStart(prior.trajectory, warm_values(prior.values)), shares)
    traj = with_toe_rise(problem, base.trajectory)
    coarse = nodes if method == "spline" else min(nodes, TOE_FROM_FLAT_NODES)  # the spline's parameters do not grow
    return _coarse_then_fine(problem, method, coarse, nodes, WarmStart(traj, impact_guess(problem, traj)),
                             earlier, run)


def _solve_from_impact(problem, method, nodes, run: _Run) -> Outcome:
    """An impactless problem, warm-started from the optimum of the same gait with an impact
    (:func:`~gaitopt.problem.gait.with_impact`), both at IMPACTLESS_FROM_NODES intervals (dt), then the
    impactless optimum refined to ``nodes``.

    Why the coarse mesh: at 1 m/s, impactless gait B at N = 10 from gait B's N = 10 optimum converged in
    128 iterations; at N = 20 from gait B's N = 20 optimum it had not converged after 5 minutes (the
    change of landing is a large move, made cheaply where the NLP is small)."""
    from gaitopt.problem.gait import with_impact

    coarse = min(nodes, IMPACTLESS_FROM_NODES) if method == "dt" else nodes
    prior = _solve_cold(with_impact(problem), method, coarse, run)
    return _coarse_then_fine(problem, method, coarse, nodes, prior, prior.stages, run)


def _coarse_then_fine(problem, method, coarse, nodes, guess, earlier, run: _Run) -> Outcome:
    """Mesh continuation: ``problem`` at ``coarse`` intervals from ``guess``, then at ``nodes`` from that
    optimum if finer; the outcome's stages are ``earlier`` followed by these."""
    out = _solve_from(problem, method, coarse, guess, run)
    stages = list(earlier) + out.stages
    if coarse < nodes:
        out = _solve_from(problem, method, nodes, out, run)
        stages += out.stages
    out.stages = stages
    return out


def usable_warm_start(result) -> bool:
    """An NLP result to warm-start from: converged, or stopped with every constraint nearly satisfied."""
    return bool(result.success or (np.isfinite(result.max_scaled_violation)
                                   and result.max_scaled_violation <= WARM_VIOLATION))


def _solve_from(problem, method, nodes, guess, run: _Run) -> Outcome:
    """One warm stage of ``method`` from an earlier optimum ``guess``, then the verification."""
    m = run.method(method, nodes)
    st = _stage(problem, m, guess.trajectory, warm_values(guess.values), True, run)
    return _finish(problem, method, nodes, [st], m.trajectory(problem, st.result.values), st.result.values,
                   run.verify_factor)


def _finish(problem, method, nodes, stages, traj, values, verify_factor) -> Outcome:
    from gaitopt.verify import verify

    report = verify(problem, traj, values["impact.V_plus"].ravel(), values["impact.impulse"].ravel(),
                    factor=verify_factor)
    return Outcome(problem, method, nodes, stages, traj, report, values)
