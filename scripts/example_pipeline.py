"""Your own schedule: gait B by continuation in the final toe angle's bound, composed of the library's
pipeline steps, then verified like any solve.

    python scripts/example_pipeline.py [--nodes 8] [--speed 1.0] [--starts 2] [--toe 15]

The default pipeline lands gait B in the short toe rotation's minimum (about 5 deg); this schedule
starts it from gait A and then raises the lower bound of the final toe angle step by step, each
problem warm-started from the last optimum, towards the paper's long rotation. Every step is a frozen
value (gaitopt.solve.steps), so the schedule is data: print it, compare it, run it.
"""

import argparse
import sys

from gaitopt.errors import InputError
from gaitopt.problem import gait_b
from gaitopt.problem.gait import flat_foot_sibling
from gaitopt.solve.outcome import StartKind
from gaitopt.solve.pipeline import Schedule, default_pipeline, solve_gait, toe_gait_from_flat
from gaitopt.solve.steps import FromGait, Solve
from gaitopt.transcription.methods import MethodSpec


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=8)
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--starts", type=int, default=2, help="cold starts of gait A (1 or 2)")
    ap.add_argument("--toe", type=float, default=15.0, help="the last lower bound of the final toe angle, deg")
    a = ap.parse_args(argv)
    try:
        return run(a)
    except InputError as e:
        print(f"example_pipeline: error: {e}", file=sys.stderr)
        return 2


def run(a) -> int:
    dt = MethodSpec("dt", a.nodes)
    start = gait_b(a.speed)
    # 1. gait B from gait A's default optimum, retimed with the heel rising (the library's own route)
    first = FromGait(flat_foot_sibling, default_pipeline(flat_foot_sibling(start), Schedule(nodes=a.nodes, starts=a.starts, refine=0)),
                     toe_gait_from_flat, Solve(dt, StartKind.OTHER_GAIT))
    out = solve_gait(start, first)
    print(f"toe >= 5 deg: {out.status.value}, J {out.cost:.1f}, toe angle {out.report.toe_angle_deg:.1f} deg")
    # 2. continuation: the same gait with a higher floor on the final toe angle, from the last optimum
    lows = [x for x in (10.0, 15.0, 20.0, 30.0) if x <= a.toe]
    for lo in lows:
        problem = gait_b(a.speed, biped=start.biped, dyn=start.dyn, toe_angle_range=(lo, 45.0))
        nxt = solve_gait(problem, Solve(dt), guess=out)
        print(f"toe >= {lo:g} deg: {nxt.status.value}, J {nxt.cost:.1f}, toe angle {nxt.report.toe_angle_deg:.1f} deg")
        if nxt.status.value != "optimal":
            break
        out = nxt
    print(f"kept: {out.problem.spec.toe_angle_range} deg, {len(out.stages)} stages, status {out.status.value}")
    return 0 if out.status.value == "optimal" else 1


if __name__ == "__main__":
    sys.exit(main())
