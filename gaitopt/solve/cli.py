"""``gaitopt solve``: solve one gait at one speed, verify it, write its JSON result.

Exit codes: 0 a converged and verified optimum (result written), 1 the solve did not converge or the
verification failed (nothing written; the message names the failed constraints), 2 bad input.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def default_out(gait: str, speed: float, method: str) -> Path:
    from gaitopt.provenance import repo_root

    suffix = "" if method == "dt" else f"_{method}"
    return repo_root() / "results" / f"gait_{gait}_{speed:.2f}{suffix}.json"


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("solve", help="solve one gait at one speed, verify it, save it",
                              description="Compute the torque-optimal cyclic gait at a speed, re-check it "
                                          "with Pinocchio on a finer grid and write a JSON result.")
    p.add_argument("--gait", default="A", help="gait: A (flat foot, impact)")
    p.add_argument("--speed", type=str, required=True, help="average walking speed, m/s (> 0)")
    p.add_argument("--method", default="dt", help="dt (Hermite-Simpson, default) or spline (the paper's)")
    p.add_argument("--nodes", type=str, default="20", help="mesh intervals (dt) or grid intervals (spline), >= 4")
    p.add_argument("--clearance", type=float, default=0.02, help="swing-foot clearance at mid-step, m")
    p.add_argument("--trunk-roll-zero", action="store_true",
                   help="trunk frontal inclination zero at the double support (the paper's choice)")
    p.add_argument("--max-step-width", type=float, default=None, metavar="W",
                   help="bound the step width (lateral distance between the toes at landing), m")
    p.add_argument("--out", type=str, default=None, help="result file (default results/gait_<G>_<v>.json)")
    p.add_argument("--compile", action="store_true",
                   help="compile the per-point derivatives to C with gcc (about 30 s once, then cached)")
    p.add_argument("--verbose", action="store_true", help="print Ipopt's iterations")
    p.set_defaults(handler=run)


def parse_inputs(args):
    """Validate the command line before any work; raise InputError with a one-line message."""
    from gaitopt.errors import InputError
    from gaitopt.problem.gait import GAITS
    from gaitopt.solve.pipeline import METHODS

    gait = str(args.gait).upper()
    if gait not in GAITS:
        raise InputError(f"unknown gait {args.gait!r} (available: {', '.join(GAITS)})")
    try:
        speed = float(args.speed)
    except ValueError:
        raise InputError(f"--speed must be a number, got {args.speed!r}") from None
    if not math.isfinite(speed) or speed <= 0:
        raise InputError(f"--speed must be a finite number > 0 m/s, got {args.speed!r}")
    try:
        nodes = int(args.nodes)
    except ValueError:
        raise InputError(f"--nodes must be an integer, got {args.nodes!r}") from None
    if nodes < 4:
        raise InputError(f"--nodes must be >= 4, got {nodes}")
    if args.method not in METHODS:
        raise InputError(f"unknown method {args.method!r} (expected one of {', '.join(METHODS)})")
    if not math.isfinite(args.clearance) or args.clearance < 0:
        raise InputError(f"--clearance must be >= 0 m, got {args.clearance!r}")
    w = args.max_step_width
    if w is not None and (not math.isfinite(w) or w <= 0):
        raise InputError(f"--max-step-width must be > 0 m, got {w!r}")
    return gait, speed, nodes


def run(args: argparse.Namespace) -> int:
    from gaitopt.errors import SolveError
    from gaitopt.io import atomic_write_json, check_writable
    from gaitopt.problem.gait import GAITS
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.solve.result import outcome_to_dict, summary

    gait, speed, nodes = parse_inputs(args)
    out = check_writable(Path(args.out) if args.out else default_out(gait, speed, args.method))
    problem = GAITS[gait](speed, clearance=args.clearance, trunk_roll_zero=args.trunk_roll_zero,
                          max_step_width=args.max_step_width)
    opts = {"ipopt.print_level": 5} if args.verbose else None
    outcome = solve_gait(problem, method=args.method, nodes=nodes, ipopt_options=opts, compile=args.compile)
    result = outcome_to_dict(outcome)
    print(summary(result))
    if result["status"] != "optimal":
        why = ", ".join(result["failed"]) or result["solver"]["return_status"]
        raise SolveError(f"gait {gait} at {speed} m/s: {result['status']} ({why}); no result written",
                         problem=problem, report=result)
    atomic_write_json(out, result)
    print(f"wrote {out}")
    return 0
