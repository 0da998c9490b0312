"""Symbolic prototyping: add constraints and a cost term to gait A by name, solve, read them back.

    python scripts/example_prototyping.py [--nodes 10]

The constraints keep the trunk pitch within +-5 deg (the (0, 2) entry of the trunk's rotation matrix
is sin(pitch) for an upright trunk) and the swing sole below 4 cm. Path constraints hold at the
collocation points; the verification checks them between the points too, so each is imposed with a
small ``margin`` inside its bounds. The cost term penalises the joint accelerations (rad^2/s^4, times
the weight, integrated and divided by the step length like the torque cost). All use the model's
CasADi Functions through the point context `c` (c.q, c.v, c.a, c.tau, c.wrench, c.position(frame),
c.rotation(frame), ...).

A degenerate cost is a trap: penalising the swing sole's height pins the foot on the clearance
profile at every point, and Ipopt then crawls (hundreds of iterations).
"""

import argparse
import math
import sys

from gaitopt.problem import gait_a
from gaitopt.solve.pipeline import Schedule, solve_gait


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=10)
    args = ap.parse_args(argv)

    prob = gait_a(speed=1.0)
    s5 = math.sin(math.radians(5))
    prob.add_path_constraint("trunk_pitch", lambda c: c.rotation("trunk_center")[0, 2], lb=-s5, ub=s5,
                             margin=1e-3)
    prob.add_path_constraint("swing_height", lambda c: c.position("sw_sole")[2], lb=-math.inf, ub=0.04,
                             margin=1e-3)
    prob.add_cost("smooth", lambda c: c.a[1:].T @ c.a[1:], weight=1e-3)

    out = solve_gait(prob, Schedule(nodes=args.nodes))
    rep = out.report
    print(f"status {out.status.value}; cost terms {out.final.result.cost_terms}")
    for name in ("trunk_pitch", "swing_height"):
        print(f"{name}: max violation {rep.violations[name].value:.2e} ({rep.violations[name].where})")
    return 0 if out.status == "optimal" else 1


if __name__ == "__main__":
    sys.exit(main())
