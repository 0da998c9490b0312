"""The measurements behind the default schedule (README "The default schedule"), side by side in one run.

    python scripts/schedule_experiments.py warm-options [--workers 2]
    python scripts/schedule_experiments.py toe-finish [--speed 1.0] [--workers 2]
    python scripts/schedule_experiments.py newton-steps [--speed 1.0] [--workers 2]
    python scripts/schedule_experiments.py cold-scaling [--workers 2]
    python scripts/schedule_experiments.py toe-routes [--speed 1.0] [--workers 2]
    python scripts/schedule_experiments.py impactless-start [--speed 1.0] [--workers 2]
    python scripts/schedule_experiments.py fine-options [--speeds 0.4,0.8] [--workers 2]
    python scripts/schedule_experiments.py continuation [--variants NAME,...] [--workers 2]

``warm-options``: gait A's fine stage (dt at N = 20 from the N = 10 optimum of each cold start) with
Ipopt's dual step tied to the primal one and with ``alpha_for_y`` "min-dual-infeas" (the cold stage
with and without it too), on the calibrated robot at 0.6, 1.0, 1.4 m/s and the anthropometric one at
1.0 m/s. ``toe-finish``: gait B's coarse optimum (flat 10, toe 10, from gait A) finished four ways: the
uniform (20, 20) mesh, (20, 10) or (20, 6) then local refinements, or local refinements of the coarse
mesh. ``newton-steps`` (issue 16, lever 3): gait A's cold stage (N = 10) and its fine stage (N = 20 from
it), and gait B's short-rotation toe stage (graded (10, 10) from the committed gait A), each with Ipopt's
own defaults and with the variants of :data:`NEWTON_VARIANTS`; besides the iterations, from Ipopt's own
log: the iterations whose Hessian needed regularisation (``lg(rg)`` set: an inertia correction, each
another factorisation), those whose primal step was cut below 0.1, the line-search trials and the
restoration iterations. ``cold-scaling``: gait A's cold stage (N = 10) on the problems of
``warm-options`` from both mu_init, with Ipopt's gradient-based scaling at its default limit (100) and
at 10 (the default of dt's cold stages now: ``DT_COLD_START_OPTIONS``), then the fine stage from each.
``toe-routes``: gait B's toe stage (graded (10, 10), then up to TOE_REFINES local refinements) from each
of gait A's two coarse cold optima (mu_init 1e-2 and 1e-1), by each start of TOE_RISES, with the
warm start's mu_init (1e-4) and with 1e-2; each row also the legs' least ankle gap and shank distance
(gaitopt.analysis.legs). ``impactless-start``: impactless gait B from the first guess by the default
pipeline (its gait B solved without the toe branches' local refinements: that B only warm-starts the
impactless stage) and by the default before 2026-12-24 (gait B refined locally first); the two pipelines
one after the other, each with two worker processes. ``fine-options``: gait A's fine stage (N = 20) from
the cold N = 10 optimum of each start (the default cold stage), on the problems of ``warm-options``, with
the warm start's settings (``WARM_START_OPTIONS``) and the variants of :data:`FINE_VARIANTS`
(``--speeds``: the calibrated robot at these speeds instead). ``continuation`` (issue 16, lever 6): 12
continuation steps of the committed sweep (``results/sweep``: A, B, impactless B from 0.4, 0.8, 1.2, 1.6
m/s to 0.2 m/s faster), each from the source point re-solved on its own mesh, by each of
:data:`CONTINUATION_VARIANTS` (the mesh, the source's multipliers, the barrier), then up to 6 local
refinements (``--variants``: some of them, by name).
Each row: iterations, wall time, cost, verification. Every job is composed of the library's steps
(gaitopt.solve.steps); jobs run in ``--workers`` processes.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from gaitopt.provenance import problems_dir

ROBOTS = {"calibrated": problems_dir() / "hydroid" / "hydroid.toml",
          "anthropometric": problems_dir() / "hydroid-anthropometric" / "hydroid-anthropometric.toml"}
TIED = (("ipopt.alpha_for_y", "primal"),)
MIN_DUAL = (("ipopt.alpha_for_y", "min-dual-infeas"),)
CAP = (("ipopt.max_iter", 600),)


def _row(tag, outcome, t0) -> dict:
    r = outcome.final.result
    return {"run": tag, "status": r.status, "iterations": r.iterations, "wall_s": round(time.perf_counter() - t0, 1),
            "cost": round(outcome.cost, 2) if outcome.cost == outcome.cost else None,
            "verified": outcome.status.value}


def warm_case(job) -> dict:
    """Cold dt at N = 10 (Ipopt's default dual step, and min-dual-infeas), then N = 20 from it both ways."""
    from gaitopt.problem import gait_a
    from gaitopt.robot.model import load_biped
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.solve.steps import Solve
    from gaitopt.transcription.methods import MethodSpec

    robot, speed, mu = job
    problem = gait_a(speed, biped=load_biped(ROBOTS[robot]))
    rows = []
    for cold_name, cold_opts in (("cold", ()), ("cold min-dual", MIN_DUAL)):
        t0 = time.perf_counter()
        coarse = solve_gait(problem, Solve(MethodSpec("dt", 10), StartKind.FIRST_GUESS,
                                           ipopt=(("ipopt.mu_init", mu),) + cold_opts))
        rows.append(_row(cold_name, coarse, t0))
        if not coarse.final.result.success:
            continue
        for fine_name, fine_opts in ((("tied", TIED), ("min-dual", MIN_DUAL)) if not cold_opts else (("min-dual", MIN_DUAL),)):
            t0 = time.perf_counter()
            fine = solve_gait(problem, Solve(MethodSpec("dt", 20), ipopt=fine_opts + CAP), guess=coarse)
            rows.append(_row(f"{cold_name} > fine {fine_name}", fine, t0))
    return {"case": f"A {robot} {speed} m/s, mu_init {mu:g}", "rows": rows}


#: the fine stage's settings compared by ``fine-options``, each over WARM_START_OPTIONS (a variant's own wins)
FINE_VARIANTS = {"warm (mu_init 1e-4)": (), "mu_init 1e-5": (("ipopt.mu_init", 1e-5),),
                 "no scaling": (("ipopt.nlp_scaling_method", "none"),)}


def fine_options_case(job) -> dict:
    """The default cold dt stage at N = 10, then N = 20 from it under each of FINE_VARIANTS (600 at most)."""
    from gaitopt.problem import gait_a
    from gaitopt.robot.model import load_biped
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.solve.steps import Solve
    from gaitopt.transcription.methods import MethodSpec

    robot, speed, mu = job
    problem = gait_a(speed, biped=load_biped(ROBOTS[robot]))
    t0 = time.perf_counter()
    coarse = solve_gait(problem, Solve(MethodSpec("dt", 10), StartKind.FIRST_GUESS, ipopt=(("ipopt.mu_init", mu),)))
    rows = [_row("cold", coarse, t0)]
    if coarse.final.result.success:
        for name, opts in FINE_VARIANTS.items():
            t0 = time.perf_counter()
            fine = solve_gait(problem, Solve(MethodSpec("dt", 20), ipopt=opts + CAP), guess=coarse)
            rows.append(_row(f"fine {name}", fine, t0))
    return {"case": f"A {robot} {speed} m/s, mu_init {mu:g}", "rows": rows}


TOE_FINISHES = ("uniform (20, 20)", "(20, 10) + 2 local", "(20, 6) + 2 local", "coarse + 3 local")


def toe_case(job) -> dict:
    """Gait B's coarse optimum from the default pipeline (one start), then one finish of TOE_FINISHES."""
    from gaitopt.problem import gait_b
    from gaitopt.solve.pipeline import Schedule, solve_gait
    from gaitopt.solve.steps import RefineOnFailure, Solve
    from gaitopt.transcription.methods import MethodSpec

    speed, finish = job
    problem = gait_b(speed)
    coarse = solve_gait(problem, Schedule(nodes=10, starts=1, refine=0))
    step = {"uniform (20, 20)": Solve(MethodSpec("dt", 20), ipopt=CAP),
            "(20, 10) + 2 local": RefineOnFailure(Solve(MethodSpec("dt", {"flat": 20, "toe": 10}), ipopt=CAP), 2, "local"),
            "(20, 6) + 2 local": RefineOnFailure(Solve(MethodSpec("dt", {"flat": 20, "toe": 6}), ipopt=CAP), 2, "local"),
            "coarse + 3 local": RefineOnFailure(Solve(MethodSpec("dt", 10)), 3, "local")}[finish]
    t0 = time.perf_counter()
    out = solve_gait(problem, step, guess=coarse)
    stages = [f"{s.method.describe()}: {s.result.iterations} it {s.result.wall_time:.0f} s"
              for s in out.stages[len(coarse.stages):]]
    return {"case": f"B {speed} m/s, coarse {coarse.status.value} J {coarse.cost:.1f}, finish {finish}",
            "rows": [dict(_row(finish, out, t0), stages=stages)]}


def toe_route_case(job) -> dict:
    """Gait A's coarse cold stage from one mu_init, then the toe stage by every TOE_RISES start, each
    with the warm start's barrier and with mu_init 1e-2 (:data:`TOE_ROUTE_OPTIONS`)."""
    from gaitopt.analysis.legs import leg_clearance
    from gaitopt.problem import gait_b
    from gaitopt.problem.gait import flat_foot_sibling
    from gaitopt.result import ResultFile
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import TOE_GRADE, TOE_GRADED_MAX_ITER, TOE_REFINES, TOE_RISES
    from gaitopt.solve.steps import RefineOnFailure, Retime, Sequence, Solve
    from gaitopt.transcription.methods import MethodSpec

    speed, mu = job
    problem = gait_b(speed)
    a = Solve(MethodSpec("dt", 10), StartKind.FIRST_GUESS, ipopt=(("ipopt.mu_init", mu),)).run(
        flat_foot_sibling(problem), None, _context())
    rows = []
    for rise in TOE_RISES:
        for name, opts in TOE_ROUTE_OPTIONS.items():
            graded = Solve(MethodSpec("dt", 10, TOE_GRADE), StartKind.OTHER_GAIT,
                           ipopt=(("ipopt.max_iter", TOE_GRADED_MAX_ITER),) + opts)
            t0 = time.perf_counter()
            out = Sequence((Retime(rise), RefineOnFailure(Sequence((graded,)), TOE_REFINES, "local"))).run(
                problem, a, _context())
            row = dict(_row(f"{rise.flat_share:.2f} flat, {rise.angle:.2f} rad; {name}", out, t0),
                       stages=[s.result.iterations for s in out.stages[len(a.stages):]])
            if out.final.result.success:
                c = leg_clearance(ResultFile.from_outcome(out))
                row.update(ankle_gap=round(c.ankle_gap, 3), shank_distance=round(c.shank_distance, 3))
            rows.append(row)
    return {"case": f"B {speed} m/s from gait A's coarse optimum (mu_init {mu:g}: {a.final.result.iterations} it, "
                    f"J {a.cost:.1f})", "rows": rows}


def impactless_start_case(job) -> dict:
    """Impactless gait B by the default pipeline and by :func:`impactless_with_b_refinements`."""
    from gaitopt.problem import gait_b
    from gaitopt.solve.pipeline import Schedule, default_pipeline, solve_gait
    from gaitopt.solve.stage import SolveContext

    speed, workers = job
    problem = gait_b(speed, impactless=True)
    rows = []
    for name, pipe in (("default", default_pipeline(problem, Schedule())),
                       ("gait B refined", impactless_with_b_refinements(problem))):
        ctx = SolveContext(workers=workers)
        t0 = time.perf_counter()
        try:
            out = solve_gait(problem, pipe, context=ctx)
        finally:
            ctx.close()
        rows.append(dict(_row(name, out, t0), stages=[f"{s.gait} {s.method.describe()}: {s.result.iterations} it"
                                                       for s in out.stages]))
    return {"case": f"B-impactless {speed} m/s from the first guess", "rows": rows}


def impactless_with_b_refinements(problem):
    """The default pipeline of an impactless toe gait before 2026-12-24
    (:func:`gaitopt.solve.pipeline.default_pipeline`), its gait B's toe branches refined locally
    (``toe_branches(..., refine=True)``) before that B warm-starts the impactless stage."""
    from dataclasses import replace

    from gaitopt.problem.gait import flat_foot_sibling, with_impact
    from gaitopt.solve import pipeline as pl
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.steps import FromGait, RefineOnFailure

    schedule = pl.Schedule()
    sub = replace(schedule, nodes=pl.coarse_nodes(schedule.nodes), refine=0)
    b_problem = with_impact(problem)
    b = FromGait(flat_foot_sibling, pl.default_pipeline(flat_foot_sibling(b_problem), sub), pl.as_is,
                 pl.toe_branches(sub, StartKind.OTHER_GAIT, refine=True))
    body = FromGait(with_impact, b, pl.same_motion, pl.coarse_then_fine(schedule, StartKind.OTHER_GAIT, toe=True))
    return RefineOnFailure(body, schedule.refine, schedule.refine_strategy)


#: the toe stage's Ipopt settings compared by ``toe-routes`` (over the warm start's, WARM_START_OPTIONS)
TOE_ROUTE_OPTIONS = {"warm mu_init 1e-4": (), "mu_init 1e-2": (("ipopt.mu_init", 1e-2),)}


def _context():
    from gaitopt.solve.stage import SolveContext

    return SolveContext()


#: Ipopt's own defaults (gradient-based scaling of rows whose gradient exceeds 100, monotone barrier),
#: stated so that they also hold in dt's cold stages, which now scale to 10 (``DT_COLD_START_OPTIONS``)
IPOPT_DEFAULTS = (("ipopt.nlp_scaling_max_gradient", 100.0),)
#: the settings measured by ``newton-steps``, each over IPOPT_DEFAULTS (a variant's own option wins)
NEWTON_VARIANTS = {"default": IPOPT_DEFAULTS,
                   "no scaling": IPOPT_DEFAULTS + (("ipopt.nlp_scaling_method", "none"),),
                   "scaling max gradient 10": (("ipopt.nlp_scaling_max_gradient", 10.0),),
                   "mu adaptive": IPOPT_DEFAULTS + (("ipopt.mu_strategy", "adaptive"),)}
NEWTON_STAGES = ("A cold N = 10", "A fine N = 20", "B toe (10, 10) graded")
_ITER = re.compile(r"^\s*(\d+)(r?)\s+\S+\s+\S+\s+\S+\s+\S+\s+\S+\s+(\S+)\s+\S+\s+([0-9.eE+-]+)[a-zA-Z]?\s+(\d+)")


def newton_counts(log: str) -> dict:
    """From an Ipopt log (print level 5): iterations, regularised ones (lg(rg) not "-"), primal steps
    below 0.1, line-search trials, restoration iterations."""
    its = [m.groups() for m in map(_ITER.match, log.splitlines()) if m and m.group(1) != "0"]
    return {"logged": len(its), "lg(rg) set": sum(rg != "-" for _, _, rg, _, _ in its),
            "alpha_pr < 0.1": sum(float(a) < 0.1 for _, _, _, a, _ in its),
            "ls trials": sum(int(ls) for *_, ls in its), "restoration": sum(r == "r" for _, r, *_ in its)}


def newton_case(job) -> dict:
    """One stage of NEWTON_STAGES under one variant of NEWTON_VARIANTS, its rows with Ipopt's counts."""
    import tempfile
    from pathlib import Path

    from gaitopt.problem import gait_a, gait_b
    from gaitopt.result import ResultFile
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import TOE_GRADE, TOE_RISES, solve_gait
    from gaitopt.solve.steps import Retime, Sequence, Solve
    from gaitopt.transcription.methods import MethodSpec

    speed, stage, variant = job
    opts = NEWTON_VARIANTS[variant]
    with tempfile.TemporaryDirectory() as d:
        log = Path(d) / "ipopt.log"
        logged = opts + (("ipopt.output_file", str(log)), ("ipopt.file_print_level", 5))
        if stage.startswith("A"):
            problem = gait_a(speed)
            cold_opts = (("ipopt.mu_init", 1e-2),)
            cold = Solve(MethodSpec("dt", 10), StartKind.FIRST_GUESS, ipopt=cold_opts + (logged if "cold" in stage else opts))
            guess, step = None, cold
            if "fine" in stage:
                guess = solve_gait(problem, cold)
                step = Solve(MethodSpec("dt", 20), ipopt=logged + CAP)
        else:
            problem = gait_b(speed)
            flat = ResultFile.load(Path(__file__).resolve().parents[1] / "results" / f"gait_A_{speed:.2f}.json")
            guess = flat.warm_start(problem.dyn)
            step = Sequence((Retime(TOE_RISES[0]), Solve(MethodSpec("dt", 10, TOE_GRADE), StartKind.OTHER_GAIT,
                                                         ipopt=logged + CAP)))
        t0 = time.perf_counter()
        out = solve_gait(problem, step, guess=guess)
        row = dict(_row(variant, out, t0), **newton_counts(log.read_text()))
    return {"case": f"{stage}, {speed} m/s", "rows": [row]}


def cold_scaling_case(job) -> dict:
    """Gait A's cold stage at scaling limit 100 (Ipopt's default) and 10, then the fine stage from each."""
    from gaitopt.problem import gait_a
    from gaitopt.robot.model import load_biped
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.solve.steps import Solve
    from gaitopt.transcription.methods import MethodSpec

    robot, speed, mu = job
    problem = gait_a(speed, biped=load_biped(ROBOTS[robot]))
    rows = []
    for limit in (100.0, 10.0):  # the stage's own option overrides DT_COLD_START_OPTIONS
        t0 = time.perf_counter()
        cold = solve_gait(problem, Solve(MethodSpec("dt", 10), StartKind.FIRST_GUESS,
                                         ipopt=(("ipopt.mu_init", mu), ("ipopt.nlp_scaling_max_gradient", limit))))
        rows.append(_row(f"cold, scaling limit {limit:g}", cold, t0))
        if cold.final.result.success:
            t0 = time.perf_counter()
            fine = solve_gait(problem, Solve(MethodSpec("dt", 20), ipopt=CAP), guess=cold)
            rows.append(_row("  fine from it", fine, t0))
    return {"case": f"A {robot} {speed} m/s, mu_init {mu:g}", "rows": rows}


#: continuation's variants compared by ``continuation``: (the mesh, whether the stage starts from the source's
#: multipliers, the first stage's own Ipopt options[, the refinements' own Ipopt options, by default the
#: pipeline's REFINE_STAGE_OPTIONS])
CONTINUATION_VARIANTS = {
    "base mesh (the sweep's)": ("base", False, ()),
    "base mesh + mu_init 1e-5": ("base", False, (("ipopt.mu_init", 1e-5),)),
    "base mesh + mu_init 1e-6": ("base", False, (("ipopt.mu_init", 1e-6),)),
    "source's mesh": ("source", False, ()),
    "source's mesh + duals": ("source", True, ()),
    "source's mesh + duals + pushes 1e-6": ("source", True, (("ipopt.warm_start_bound_push", 1e-6),
                                                             ("ipopt.warm_start_mult_bound_push", 1e-6),
                                                             ("ipopt.mu_init", 1e-6))),
    "refinements at mu_init 1e-4 (before 2026-12-25)": ("base", False, (), (("ipopt.mu_init", 1e-4),)),
    "refinements at mu_init 1e-5": ("base", False, (), (("ipopt.mu_init", 1e-5),)),
}


def continuation_case(job) -> dict:
    """One continuation step of the committed sweep: the point at ``target`` m/s from the sweep's optimum at
    ``source`` m/s (re-solved on its own mesh first, which gives its multipliers), by each of
    CONTINUATION_VARIANTS, each followed by up to 6 local refinements (the sweep's --refine 6)."""
    from dataclasses import replace

    from gaitopt.provenance import repo_root
    from gaitopt.result import ResultFile
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import REFINE_STAGE_OPTIONS, Schedule, default_pipeline, solve_gait
    from gaitopt.solve.reuse import NLPCache
    from gaitopt.solve.stage import SolveContext
    from gaitopt.solve.steps import RefineOnFailure, Solve
    from gaitopt.solve.warm import from_outcome
    from gaitopt.transcription.compiled import AUTO

    gait, source, target, names = job
    rf = ResultFile.load(repo_root() / "results" / "sweep" / "points" / f"{gait}_{source:.4f}.json")
    src = rf.problem()
    tgt = replace(rf.spec, speed=target).problem(src.biped, src.dyn)
    ctx = SolveContext(cache=NLPCache(8), compile=AUTO)
    t0 = time.perf_counter()
    again = solve_gait(src, Solve(rf.method, StartKind.GUESS), guess=rf.warm_start(src.dyn), context=ctx)
    rows = [_row(f"source {source} m/s re-solved", again, t0)]
    seed = from_outcome(again)
    seed.stages = []
    base = default_pipeline(tgt, Schedule(nodes=10, grade=2, refine=6), seed)
    for name in names:
        mesh, duals, opts, *refine_opts = CONTINUATION_VARIANTS[name]
        ctx.dual_warm = duals
        spec = base.step.method if mesh == "base" else again.method
        pipeline = RefineOnFailure(Solve(spec, StartKind.GUESS, ipopt=opts), 6,
                                   ipopt=refine_opts[0] if refine_opts else REFINE_STAGE_OPTIONS)
        assert mesh != "base" or opts or refine_opts or pipeline == base  # the sweep's own continuation
        t0 = time.perf_counter()
        out = solve_gait(tgt, pipeline, guess=seed, context=ctx)
        row = _row(name, out, t0)
        row.update(stages=len(out.stages), total_iterations=sum(st.result.iterations for st in out.stages),
                   first=out.stages[0].result.iterations, duals=out.stages[0].duals,
                   refinement_iterations=sum(st.result.iterations for st in out.stages[1:]),
                   refinement_wall=sum(st.result.wall_time for st in out.stages[1:]))
        rows.append(row)
    ctx.close()
    return {"case": f"{gait} {source} -> {target} m/s", "rows": rows}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("experiment", choices=("warm-options", "toe-finish", "newton-steps", "cold-scaling",
                                                   "toe-routes", "impactless-start", "fine-options",
                                                   "continuation"))
    ap.add_argument("--speed", type=float, default=1.0, help="toe-finish, newton-steps: the speed, m/s")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--speeds", type=str, default=None, help="fine-options: the calibrated robot at these speeds, m/s")
    ap.add_argument("--variants", type=str, default=None,
                    help="continuation: the variants to run, by name, separated by commas (default: all)")
    a = ap.parse_args(argv)
    if a.workers < 1:
        print("schedule_experiments: error: --workers must be >= 1", file=sys.stderr)
        return 2
    problems = [(r, s, mu) for r, s in (("calibrated", 0.6), ("calibrated", 1.0), ("calibrated", 1.4),
                                        ("anthropometric", 1.0)) for mu in (1e-2, 1e-1)]
    if a.experiment == "warm-options":
        fn, jobs = warm_case, problems
    elif a.experiment == "fine-options":
        try:
            speeds = [float(v) for v in a.speeds.split(",")] if a.speeds else None
        except ValueError:
            print(f"schedule_experiments: error: --speeds must be numbers separated by commas, got {a.speeds!r}",
                  file=sys.stderr)
            return 2
        fn = fine_options_case
        jobs = [("calibrated", v, mu) for v in speeds for mu in (1e-2, 1e-1)] if speeds else problems
    elif a.experiment == "continuation":
        fn = continuation_case
        names = a.variants.split(",") if a.variants else list(CONTINUATION_VARIANTS)
        if not set(names) <= set(CONTINUATION_VARIANTS):
            print(f"schedule_experiments: error: --variants must name variants of {list(CONTINUATION_VARIANTS)}",
                  file=sys.stderr)
            return 2
        jobs = [(g, v, round(v + 0.2, 4), names) for g in ("A", "B", "B-impactless") for v in (0.4, 0.8, 1.2, 1.6)]
    elif a.experiment == "cold-scaling":
        fn, jobs = cold_scaling_case, problems
    elif a.experiment == "impactless-start":
        fn, jobs = impactless_start_case, [(a.speed, a.workers)]
    elif a.experiment == "toe-routes":
        fn, jobs = toe_route_case, [(a.speed, mu) for mu in (1e-2, 1e-1)]
    elif a.experiment == "toe-finish":
        fn, jobs = toe_case, [(a.speed, f) for f in TOE_FINISHES]
    else:
        fn, jobs = newton_case, [(a.speed, st, v) for st in NEWTON_STAGES for v in NEWTON_VARIANTS]
    with ProcessPoolExecutor(a.workers) as ex:
        for res in ex.map(fn, jobs):
            print(res["case"])
            for r in res["rows"]:
                print("   ", json.dumps(r))
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
