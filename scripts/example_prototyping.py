"""Symbolic prototyping: add a constraint and a cost term to gait A by name, solve, read them back.

    python scripts/example_prototyping.py [--nodes 10]

The constraint keeps the trunk pitch within +-5 deg (the (0, 2) entry of the trunk's rotation matrix
is sin(pitch) for an upright trunk); it becomes active, so the NLP imposes it with a small margin that
keeps it satisfied between the collocation points too, where the verification checks it; the cost term penalises the swing sole's height, in N^2.m.s once
divided by the step length like the torque cost. Both use the model's CasADi Functions through the
point context `c` (c.q, c.v, c.a, c.tau, c.wrench, c.position(frame), c.rotation(frame), ...).
"""

import argparse
import math
import sys

from gaitopt.problem import gait_a
from gaitopt.solve.pipeline import solve_gait


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=10)
    args = ap.parse_args(argv)

    prob = gait_a(speed=1.0)
    s5 = math.sin(math.radians(5))
    prob.add_path_constraint("trunk_pitch", lambda c: c.rotation("trunk_center")[0, 2], lb=-s5, ub=s5,
                             margin=1e-3)  # tightened in the NLP so that it also holds between the points
    prob.add_cost("swing_height", lambda c: c.position("sw_sole")[2] ** 2, weight=1e4)

    out = solve_gait(prob, nodes=args.nodes)
    rep = out.report
    print(f"status {out.status}; cost terms {out.final.result.cost_terms}")
    print(f"trunk_pitch: max violation {rep.violations['trunk_pitch'].value:.2e} ({rep.violations['trunk_pitch'].where})")
    return 0 if out.status == "optimal" else 1


if __name__ == "__main__":
    sys.exit(main())
