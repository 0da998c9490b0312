"""The paper's method against ours, side by side in one run; where dt's time goes; mesh convergence.

    python scripts/benchmark.py [--gaits A,B] [--nodes 20] [--speed 1.0] [--json PATH]
        [--methods paper,spline,dt,dt-compiled,dt-cold] [--paper-max-iter 2000] [--paper-budget 1800]
        [--no-paper] [--compile] [--mesh] [--continuation K]

For each gait, from the same first guess (inverse kinematics of the double support), to a verified
optimum (gaitopt.verify, Pinocchio on a 4x finer grid), one row per method:

    paper        the paper's splines in their raw parameters, SLSQP with finite differences
                 (gaitopt/baseline/paper_way.py), on the spline grid of the dt pipeline;
    spline       the same splines, lifted samples, Ipopt with exact derivatives (solve_gait method="spline");
    dt           the dt pipeline: spline stage, then dt warm-started from it (solve_gait, the default);
    dt-compiled  the same with compiled per-point derivatives (the gcc cache, default ~/.cache/gaitopt);
    dt-cold      dt from the first guess with Ipopt's default start options (no spline stage).

Columns: build s, solve s and iterations (SLSQP or Ipopt) summed over the method's stages (the dt
pipeline: spline + dt; each stage is in the JSON rows' "stages"); the pipeline's wall time from the
first guess to the verified optimum, every stage included, and its CPU time (this process and gcc:
steadier than wall time on a shared machine); function evaluations (SLSQP: model evaluations, each the
cost and all constraints, finite differences included; Ipopt: objective evaluations, when the NLP
result carries Ipopt's counters); cost (N^2.m.s, recomputed by the verification); verified. Then, per
gait, Ipopt's timing statistics of one warm-started dt solve per iteration (interpreted and compiled).

With --compile, dt warm-started at 2N, three times each with interpreted and compiled derivatives,
alternating, in a fresh cache (gait A). With --mesh, the dt optimum at N refined to 2N and 4N (gait A).
Ratios hold on a noisy machine; absolute times do not.
"""

import argparse
import os
import sys
import tempfile
import time
from types import SimpleNamespace

from gaitopt.errors import InputError
from gaitopt.io import atomic_write_json, check_writable
from gaitopt.problem import GAITS
from gaitopt.provenance import provenance
from gaitopt.solve.pipeline import SPLINE_WARM_NODES, solve_gait
from gaitopt.solve.reuse import NLPCache
from gaitopt.transcription.guess import impact_guess, swing_trajectory

#: Ipopt's own defaults, overriding the pipeline's warm-start options for the cold row
COLD_START = {"ipopt.mu_init": 0.1, "ipopt.bound_push": 0.01, "ipopt.bound_frac": 0.01}
METHODS = ("paper", "spline", "dt", "dt-compiled", "dt-cold")
TIMERS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")


def _cpu() -> float:
    """CPU seconds of this process and its waited-for children (gcc), user + system: on a shared machine
    more stable than wall time."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def _row(gait, method, build, solve, iters, evals, cost, verified, pipeline, **extra) -> dict:
    return dict(gait=gait, method=method, build_s=build, solve_s=solve, pipeline_s=pipeline, iterations=iters,
                evaluations=evals, cost=cost, verified=bool(verified), **extra)


def _ipopt_evals(stages):
    counts = [st.result.ipopt_stats.get("n_call_nlp_f") for st in stages]
    return None if any(c is None for c in counts) else int(sum(counts))


def _warm(trajectory, values):
    """A guess for solve_gait: a trajectory and the values it carries (V+, impulse)."""
    return SimpleNamespace(trajectory=trajectory, values=values)


def _timed_solve(gait, label, prob, **kw) -> tuple[dict, object]:
    t0, c0 = time.perf_counter(), _cpu()
    out = solve_gait(prob, **kw)
    wall, cpu = time.perf_counter() - t0, _cpu() - c0
    fin = out.final
    row = _row(gait, label, sum(st.build_time for st in out.stages), sum(st.result.wall_time for st in out.stages),
               sum(st.result.iterations for st in out.stages), _ipopt_evals(out.stages), out.report.cost,
               out.status == "optimal", wall,
               cost_nlp=fin.result.cost, status=out.status, pipeline_cpu_s=cpu, final_solve_s=fin.result.wall_time,
               final_iterations=fin.result.iterations, stages=[st.stats() for st in out.stages])
    return row, out


def _paper(gait, prob, nodes, max_iter, budget) -> tuple[dict, object]:
    from gaitopt.baseline import paper_way

    def progress(it, wall, cost, viol):
        print(f"  [paper, gait {gait}] iteration {it:5d}  {wall:8.1f} s  cost {cost:12.3f}  "
              f"max violation {viol:.2e}", flush=True)

    c0 = _cpu()
    out = paper_way.run(prob, nodes, max_iter=max_iter, time_budget=budget, record_every=100, progress=progress)
    cpu = _cpu() - c0
    r = out.result
    row = _row(gait, "paper", out.nlp.build_time, r.wall_time, r.iterations, r.evaluations, out.report.cost,
               out.status == "optimal", out.pipeline_time, cost_nlp=r.cost, status=out.status,
               slsqp_status=r.status, max_violation=r.max_scaled_violation, unknowns=out.nlp.params.size,
               pipeline_cpu_s=cpu, model_s=getattr(r, "model_time", None), history=r.history)
    return row, out


def side_by_side(gait, prob, nodes, spline_nodes, methods, max_iter, budget, cold_max_iter=1000) -> tuple[list[dict], object]:
    rows, dts = [], {}  # dts: method -> Outcome of the dt rows
    if "paper" in methods:
        rows.append(_paper(gait, prob, spline_nodes, max_iter, budget)[0])
    if "spline" in methods:
        rows.append(_timed_solve(gait, "spline", prob, method="spline", nodes=spline_nodes)[0])
    if "dt" in methods:
        row, dts["dt"] = _timed_solve(gait, "dt", prob, method="dt", nodes=nodes, spline_nodes=spline_nodes)
        rows.append(row)
    if "dt-compiled" in methods:
        row, dts["dt-compiled"] = _timed_solve(gait, "dt-compiled", prob, method="dt", nodes=nodes,
                                               spline_nodes=spline_nodes, compile=True)
        rows.append(row)
    if "dt-cold" not in methods:
        return rows, dts

    t0, c0 = time.perf_counter(), _cpu()  # dt-cold: the pipeline's dt stage from the first guess, Ipopt's default start
    first = swing_trajectory(prob)
    cold = solve_gait(prob, method="dt", nodes=nodes, guess=_warm(first, impact_guess(prob, first)),
                      ipopt_options={**COLD_START, "ipopt.max_iter": cold_max_iter})
    fin = cold.final
    rows.append(_row(gait, "dt-cold", fin.build_time, fin.result.wall_time, fin.result.iterations,
                     _ipopt_evals(cold.stages), cold.report.cost, cold.status == "optimal",
                     time.perf_counter() - t0, cost_nlp=fin.result.cost, status=cold.status,
                     pipeline_cpu_s=_cpu() - c0, final_solve_s=fin.result.wall_time,
                     final_iterations=fin.result.iterations))
    dts["dt-cold"] = cold
    return rows, dts


def print_table(rows) -> None:
    print(f"\n{'gait':<5}{'method':<13}{'build s':>9}{'solve s':>10}{'pipeline s':>11}{'cpu s':>9}{'iter':>7}"
          f"{'f evals':>9}{'cost':>11}  verified")
    for r in rows:
        ev = "-" if r["evaluations"] is None else f"{r['evaluations']:d}"
        print(f"{r['gait']:<5}{r['method']:<13}{r['build_s']:9.2f}{r['solve_s']:10.2f}{r['pipeline_s']:11.2f}"
              f"{r['pipeline_cpu_s']:9.2f}{r['iterations']:7d}{ev:>9}{r['cost']:11.3f}  {'yes' if r['verified'] else 'no'}"
              f"  ({r.get('status', '')})")
    for gait in dict.fromkeys(r["gait"] for r in rows):
        by = {r["method"]: r for r in rows if r["gait"] == gait}
        if "paper" in by:
            for m in [m for m in ("dt", "dt-compiled") if m in by]:
                p, o = by["paper"], by[m]
                print(f"gait {gait}: pipeline time, paper / {m} = {p['pipeline_s'] / o['pipeline_s']:.1f}x wall, "
                      f"{p['pipeline_cpu_s'] / o['pipeline_cpu_s']:.1f}x cpu; cost {m} / paper = {o['cost'] / p['cost']:.3f}")


def breakdown(gait, outcomes: dict, nodes) -> list[dict]:
    """Ipopt's timing statistics of the final dt stage of each dt row (``outcomes``: method -> Outcome),
    per iteration: function, gradient, Jacobian and Hessian evaluations, and the rest (MUMPS and
    Ipopt), as wall time and as CPU time (``t_proc_*``: steadier on a shared machine)."""
    out = []
    print(f"\ngait {gait}: the final dt stage (warm, N = {nodes}) per Ipopt iteration, ms (Ipopt's timing statistics)")
    print(f"{'':<22}{'iter':>6}{'total':>9}" + "".join(f"{t[4:]:>10}" for t in TIMERS) + f"{'rest':>9}"
          + "  calls f/g/grad_f/jac_g/hess_l")
    for method, dt_out in outcomes.items():
        st = dt_out.final
        s = st.result.ipopt_stats
        n = max(st.result.iterations, 1)
        row = dict(gait=gait, method=method, compiled=st.compiled, iterations=n,
                   **{f"n_call_{t}": s.get(f"n_call_{t}", 0) for t in TIMERS})
        for clock in ("wall", "proc"):
            total = s[f"t_{clock}_total"]
            parts = {t: s.get(f"t_{clock}_{t}", 0.0) for t in TIMERS}
            rest = total - sum(parts.values())
            label = f"{method} {clock}"
            print(f"{label:<22}{n:6d}{1e3 * total / n:9.1f}" + "".join(f"{1e3 * parts[t] / n:10.2f}" for t in TIMERS)
                  + f"{1e3 * rest / n:9.1f}  " + "/".join(str(s.get(f"n_call_{t}", 0)) for t in TIMERS))
            row.update({f"t_{clock}_total": total, f"t_{clock}_rest": rest, **{f"t_{clock}_{t}": parts[t] for t in TIMERS}})
        out.append(row)
    return out


def compare_compiled(prob, traj, values, nodes: int, repeats: int = 3) -> None:
    """dt warm-started from the spline optimum at ``nodes`` intervals, interpreted and compiled per-point
    derivatives alternately (the first compiled build runs gcc in a fresh cache)."""
    print(f"\ndt (warm) at N = {nodes}: interpreted vs compiled per-point derivatives, alternating")
    print(f"{'':<14} {'build s':>8} {'solve s':>8} {'iter':>6} {'hess s':>8} {'jac_g s':>8} {'cost':>12}")
    with tempfile.TemporaryDirectory() as cache:
        old = os.environ.get("GAITOPT_CACHE")
        os.environ["GAITOPT_CACHE"] = cache
        try:
            for _ in range(repeats):
                for compiled in (False, True):
                    st = solve_gait(prob, "dt", nodes, guess=_warm(traj, values), compile=compiled).final
                    t = st.result.ipopt_stats
                    print(f"{'compiled' if compiled else 'interpreted':<14} {st.build_time:8.2f} "
                          f"{st.result.wall_time:8.2f} {st.result.iterations:6d} {t['t_wall_nlp_hess_l']:8.2f} "
                          f"{t['t_wall_nlp_jac_g']:8.2f} {st.result.cost:12.3f}")
        finally:
            if old is None:
                os.environ.pop("GAITOPT_CACHE", None)
            else:
                os.environ["GAITOPT_CACHE"] = old


def continuation(gait, dt_out, k: int, step: float = 0.1) -> list[dict]:
    """K sweep points after ``dt_out``'s speed, each from the previous one's optimum, twice: the NLP
    rebuilt at each speed, and reused from an :class:`NLPCache` (speed = the NLP's parameter p; the
    cache's first point builds it, as a sweep worker's first point does). Prints per point: build,
    Ipopt and total wall time (the total includes the verification)."""
    prob0 = dt_out.problem
    factory = GAITS[prob0.name]
    print(f"\ngait {gait}: sweep points warm-started from the previous speed, N = {dt_out.nodes}")
    print(f"{'speed':>6} {'NLP':<8} {'build s':>8} {'solve s':>8} {'iter':>5} {'total s':>8} {'cost':>10}  status")
    rows = []
    for mode in ("rebuilt", "reused"):
        cache = NLPCache() if mode == "reused" else None
        prev = dt_out
        for i in range(1, k + 1):
            v = round(prob0.speed + i * step, 6)
            prob = factory(v, biped=prob0.biped, dyn=prob0.dyn, **prob0.options)
            t0 = time.perf_counter()
            out = solve_gait(prob, "dt", dt_out.nodes, guess=prev, cache=cache)
            total = time.perf_counter() - t0
            st = out.final
            print(f"{v:6.2f} {mode:<8} {st.build_time:8.2f} {st.result.wall_time:8.2f} {st.result.iterations:5d} "
                  f"{total:8.2f} {out.report.cost:10.2f}  {out.status}")
            rows.append(dict(gait=gait, speed=v, nlp=mode, build_s=st.build_time, solve_s=st.result.wall_time,
                             iterations=st.result.iterations, total_s=total, cost=out.report.cost, status=out.status))
            prev = out
    return rows


def mesh_convergence(prob, dt_out, nodes: int) -> None:
    print("\nmesh convergence (dt, each level warm-started from the previous optimum)")
    print(f"{'N':>4} {'cost (NLP)':>12} {'cost (Pinocchio)':>17} {'max violation':>14} {'T s':>8} {'iter':>6}"
          "  worst constraint")
    out = dt_out
    for N in (nodes, 2 * nodes, 4 * nodes):
        if N != nodes:
            out = solve_gait(prob, "dt", N, guess=out)
        st, rep, traj = out.final, out.report, out.trajectory
        worst = max(rep.violations.values(), key=lambda v: v.value)
        print(f"{N:4d} {st.result.cost:12.4f} {rep.cost:17.4f} {rep.max_violation:14.2e} {traj.T:8.4f} "
              f"{st.result.iterations:6d}  {worst.name} ({worst.where})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="gaitopt: the paper's method against ours, side by side")
    ap.add_argument("--gaits", default=",".join(GAITS), help="comma-separated gaits (default: all)")
    ap.add_argument("--nodes", type=int, default=20, help="dt mesh intervals (default 20, gaitopt solve's)")
    ap.add_argument("--spline-nodes", type=int, default=SPLINE_WARM_NODES,
                    help=f"grid intervals of the paper and spline rows (default {SPLINE_WARM_NODES}, the dt pipeline's)")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--paper-max-iter", type=int, default=2000, help="SLSQP iteration budget")
    ap.add_argument("--paper-budget", type=float, default=1800.0, help="SLSQP wall-time budget, s")
    ap.add_argument("--no-paper", action="store_true", help="skip the paper's way (SLSQP)")
    ap.add_argument("--cold-max-iter", type=int, default=1000, help="Ipopt iteration budget of the dt-cold row")
    ap.add_argument("--methods", default=",".join(METHODS),
                    help=f"comma-separated rows to run (default all: {','.join(METHODS)}); the per-iteration "
                         "breakdown needs dt")
    ap.add_argument("--json", metavar="PATH", help="write the side-by-side rows as JSON")
    ap.add_argument("--compile", action="store_true", help="also compare interpreted and compiled dt at 2N (gait A)")
    ap.add_argument("--mesh", action="store_true", help="also refine the dt optimum to 2N and 4N (gait A)")
    ap.add_argument("--continuation", type=int, default=0, metavar="K",
                    help="also time K sweep points of each gait, each warm-started from the previous speed "
                         "(+0.1 m/s), with the NLP rebuilt and with it reused (speed as the NLP's parameter)")
    args = ap.parse_args(argv)
    try:
        gaits = [g.strip().upper() for g in args.gaits.split(",") if g.strip()]
        bad = [g for g in gaits if g not in GAITS]
        if bad or not gaits:
            raise InputError(f"unknown gait {bad[0] if bad else args.gaits!r} (expected {', '.join(GAITS)})")
        methods = [m.strip() for m in args.methods.split(",") if m.strip()]
        unknown = [m for m in methods if m not in METHODS]
        if unknown or not methods:
            raise InputError(f"unknown method {unknown[0] if unknown else args.methods!r} (expected {', '.join(METHODS)})")
        if args.no_paper:
            methods = [m for m in methods if m != "paper"]
        if min(args.nodes, args.spline_nodes) < 4:
            raise InputError(f"--nodes and --spline-nodes must be >= 4, got {args.nodes} and {args.spline_nodes}")
        if args.json:
            check_writable(args.json)
    except InputError as e:
        print(f"benchmark: error: {e}", file=sys.stderr)
        return 2
    prov = provenance()  # at the start: the code that runs is the code of this commit
    rows, outcomes = [], {}
    for gait in gaits:
        prob = GAITS[gait](args.speed)
        print(f"gait {gait} at {args.speed} m/s: dt N = {args.nodes}, spline grid {args.spline_nodes}", flush=True)
        r, dts = side_by_side(gait, prob, args.nodes, args.spline_nodes, methods, args.paper_max_iter,
                              args.paper_budget, args.cold_max_iter)
        rows += r
        outcomes[gait] = (prob, dts)
        print_table(r)
    print("\nside by side")
    print_table(rows)
    per_iteration = []
    for gait, (prob, dts) in outcomes.items():
        if dts:
            per_iteration += breakdown(gait, dts, args.nodes)
    if args.continuation:
        for gait, (prob, dts) in outcomes.items():
            if "dt" in dts:
                continuation(gait, dts["dt"], args.continuation)
    for p in per_iteration:  # each dt row carries its final stage's per-iteration statistics
        for r in rows:
            if (r["gait"], r["method"]) == (p["gait"], p["method"]):
                r["per_iteration"] = p
    if args.json:
        atomic_write_json(args.json, [dict(r, speed=args.speed, nodes=args.nodes, spline_nodes=args.spline_nodes,
                                           git_commit=prov["git_commit"], created=prov["created"]) for r in rows]
)
        print(f"\nwrote {args.json}")
    if (args.compile or args.mesh) and "dt" in outcomes.get("A", (None, {}))[1]:
        prob, dt_out = outcomes["A"][0], outcomes["A"][1]["dt"]
        if args.compile:
            sp = dt_out.stages[0]
            compare_compiled(prob, _spline_trajectory(prob, sp), sp.result.values, 2 * args.nodes)
        if args.mesh:
            mesh_convergence(prob, dt_out, args.nodes)
    return 0


if __name__ == "__main__":
    t0 = time.perf_counter()
    code = main()
    print(f"\ntotal {time.perf_counter() - t0:.1f} s")
    sys.exit(code)
