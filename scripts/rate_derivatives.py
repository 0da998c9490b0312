"""Time the NLP's derivatives with the torque-rate penalty on the points and through the quarter points.

    python scripts/rate_derivatives.py [--gait B] [--nodes 20] [--repeat 5]

For each variant (no rate; the rate on the knots and midpoints; the rate through the quarter points too,
assembled by :mod:`gaitopt.transcription.between`), the
milliseconds of one evaluation of the Lagrangian's Hessian and of the constraint Jacobian, interpreted
(no compiled derivatives), side by side in one run, at the first guess of the default robot's problem.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from gaitopt.problem import gait_a, gait_b
from gaitopt.transcription.hermite_simpson import HermiteSimpson
from gaitopt.transcription.nlp import transcribe


def _ms(fn, args, repeat: int) -> float:
    fn(*args)
    t = time.perf_counter()
    for _ in range(repeat):
        fn(*args)
    return (time.perf_counter() - t) / repeat * 1e3


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gait", choices=("A", "B"), default="B")
    ap.add_argument("--nodes", type=int, default=20, help="intervals per phase")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    if not 2 <= args.nodes <= 200 or not 1 <= args.repeat <= 1000:
        print(f"rate_derivatives: error: --nodes must be 2 to 200 and --repeat 1 to 1000, got {args.nodes} and "
              f"{args.repeat}", file=sys.stderr)
        return 2
    gait = gait_a if args.gait == "A" else gait_b
    variants = [("no rate", {}), ("rate on the points", {"torque_rate": 0.01}),
                ("rate through the quarter points", {"torque_rate": 0.01, "torque_rate_between": True})]
    print(f"gait {args.gait}, {args.nodes} intervals per phase, interpreted, mean of {args.repeat}")
    print("| variant | Hessian ms | Jacobian ms | build s |\n| --- | --- | --- | --- |")
    for label, opts in variants:
        t0 = time.perf_counter()
        tp = transcribe(gait(1.0, **opts), HermiteSimpson(args.nodes), compile=False)
        build = time.perf_counter() - t0
        x0 = np.clip(tp.layout.initial(), *tp.layout.bounds())
        lam = np.ones(len(tp.lbg))
        h = _ms(tp.solver.get_function("nlp_hess_l"), (x0, 1.0, 1.0, lam), args.repeat)
        j = _ms(tp.solver.get_function("nlp_jac_g"), (x0, 1.0), args.repeat)
        print(f"| {label} | {h:.1f} | {j:.1f} | {build:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
