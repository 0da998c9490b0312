"""Speed of the two transcriptions on gait A at 1 m/s, side by side in one run, and mesh convergence.

    python scripts/benchmark.py [--nodes 10] [--speed 1.0] [--compile] [--mesh]

Prints, for the paper's splines (from the inverse-kinematics first guess), the direct transcription
warm-started from the spline optimum, and the direct transcription from the first guess (cold): build
time, solve time, Ipopt iterations and cost. With --compile, dt warm-started at 2N intervals, three
times each with interpreted and compiled per-point derivatives, alternating (the first compiled build
runs gcc in a fresh cache; the others load the cached library). With --mesh, the dt optimum at N is refined to 2N and 4N
(each warm-started from the previous optimum, so the three belong to the same local minimum) and the
costs are printed with their verification. Ratios hold on a noisy machine; absolute times do not.
"""

import argparse
import os
import sys
import tempfile
import time

from gaitopt.problem import gait_a
from gaitopt.solve.pipeline import _stage, warm_values
from gaitopt.transcription.guess import impact_guess, swing_trajectory
from gaitopt.transcription.hermite_simpson import HermiteSimpson
from gaitopt.transcription.spline import PaperSpline
from gaitopt.verify import verify


def row(label, st):
    r = st.result
    return (f"{label:<28} {st.build_time:8.2f} {r.wall_time:8.2f} {r.iterations:6d} {r.cost:12.3f}  "
            f"{r.status}")


def compare_compiled(prob, sp, st_sp, nodes: int, repeats: int = 3) -> None:
    """dt warm-started from the spline optimum at ``nodes`` intervals, interpreted and compiled per-point
    derivatives alternately (the first compiled build runs gcc in a fresh cache)."""
    traj = sp.trajectory(prob, st_sp.result.values)
    print(f"\ndt (warm) at N = {nodes}: interpreted vs compiled per-point derivatives, alternating")
    print(f"{'':<14} {'build s':>8} {'solve s':>8} {'iter':>6} {'hess s':>8} {'jac_g s':>8} {'cost':>12}")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["GAITOPT_CACHE"] = cache
        for _ in range(repeats):
            for compiled in (False, True):
                st, tp = _stage(prob, HermiteSimpson(nodes), traj, warm_values(st_sp.result.values), warm=True,
                                compile=compiled)
                t = tp.solver.stats()
                print(f"{'compiled' if compiled else 'interpreted':<14} {st.build_time:8.2f} {st.result.wall_time:8.2f} "
                      f"{st.result.iterations:6d} {t['t_wall_nlp_hess_l']:8.2f} {t['t_wall_nlp_jac_g']:8.2f} "
                      f"{st.result.cost:12.3f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="gaitopt speed benchmark")
    ap.add_argument("--nodes", type=int, default=10)
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--compile", action="store_true", help="also time the stages with compiled derivatives")
    ap.add_argument("--mesh", action="store_true", help="also refine the dt optimum to 2N and 4N")
    args = ap.parse_args(argv)
    prob = gait_a(args.speed)
    first = swing_trajectory(prob)
    sp = PaperSpline(args.nodes)
    st_sp, _ = _stage(prob, sp, first, impact_guess(prob, first), warm=False)
    traj = sp.trajectory(prob, st_sp.result.values)
    st_dt, _ = _stage(prob, HermiteSimpson(args.nodes), traj, warm_values(st_sp.result.values), warm=True)
    st_cold, _ = _stage(prob, HermiteSimpson(args.nodes), first, impact_guess(prob, first), warm=False)
    print(f"gait A at {args.speed} m/s, N = {args.nodes}")
    print(f"{'':<28} {'build s':>8} {'solve s':>8} {'iter':>6} {'cost':>12}")
    print(row("spline (first guess)", st_sp))
    print(row("dt (warm, from spline)", st_dt))
    print(row("dt (cold, first guess)", st_cold))
    if args.compile:
        compare_compiled(prob, sp, st_sp, 2 * args.nodes)
    if args.mesh:
        print("\nmesh convergence (dt, each level warm-started from the previous optimum)")
        print(f"{'N':>4} {'cost (NLP)':>12} {'cost (Pinocchio)':>17} {'max violation':>14} {'T s':>8} {'iter':>6}"
              "  worst constraint")
        prev, st = HermiteSimpson(args.nodes).trajectory(prob, st_dt.result.values), st_dt
        for N in (args.nodes, 2 * args.nodes, 4 * args.nodes):
            m = HermiteSimpson(N)
            if N != args.nodes:
                st, _ = _stage(prob, m, prev, warm_values(st.result.values), warm=True)
            traj = m.trajectory(prob, st.result.values)
            rep = verify(prob, traj, st.result.values["impact.V_plus"].ravel(), st.result.values["impact.impulse"].ravel())
            worst = max(rep.violations.values(), key=lambda v: v.value)
            print(f"{N:4d} {st.result.cost:12.4f} {rep.cost:17.4f} {rep.max_violation:14.2e} {traj.T:8.4f} "
                  f"{st.result.iterations:6d}  {worst.name} ({worst.where})")
            prev = traj
    return 0


if __name__ == "__main__":
    t0 = time.perf_counter()
    code = main()
    print(f"\ntotal {time.perf_counter() - t0:.1f} s")
    sys.exit(code)
