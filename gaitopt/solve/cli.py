"""``gaitopt solve``: solve one gait at one speed, verify it, write its JSON result.

Exit codes: 0 a converged and verified optimum (result written), 1 the solve did not converge or the
verification failed (nothing written; the message names the failed constraints), 2 bad input (checked
before the solve, the output path by creating a file beside it), 130 / 143 interrupted by SIGINT /
SIGTERM (nothing written).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path


#: largest --nodes: 10x the default mesh. Building the dt NLP of gait A took 3.5 s and 250 MB of
#: memory at N = 20, 5.2 s and 330 MB at N = 200 (about 0.4 MB per interval: 100,000 would need tens
#: of GB); and N = 40 already changes the cost by only 1.4 % from N = 20 (README, mesh convergence).
MAX_NODES = 200
#: largest --refine (mesh doublings after a failed verification): 3 takes N = 20 to 160, below MAX_NODES
MAX_REFINE = 3
#: bounds of a walking speed (m/s), for `gaitopt solve --speed` and `gaitopt sweep --speeds`. Walking (a
#: foot always on the ground) is bounded by the Froude number v^2 / (g l) < 1 of the stance leg, a
#: pendulum of length l that gravity must hold on the ground: 2.4 m/s for the Hydroid's 0.6 m leg (the
#: paper's fastest point), 3 m/s for an adult's 0.9 m; race walkers reach 4.4 m/s. 5 m/s is above all
#: of them. (Unbounded, 1e20 m/s asked the first guess for a 3.9e9 m step, 581 GiB.) Below 1 cm/s a step
#: within the phases' duration bounds (at most 2.5 s) is shorter than 2.5 cm: standing, not walking.
MIN_SPEED, MAX_SPEED = 0.01, 5.0


def speed_value(text, option: str = "--speed") -> float:
    """The speed ``text`` (m/s) of command-line option ``option``, within [MIN_SPEED, MAX_SPEED];
    InputError with a one-line message otherwise."""
    from gaitopt.errors import InputError

    try:
        speed = float(text)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{option} must be a number (m/s), got {_clip(text)!r}") from None
    if not (math.isfinite(speed) and MIN_SPEED <= speed <= MAX_SPEED):
        raise InputError(f"{option} must be {MIN_SPEED} to {MAX_SPEED} m/s (walking speeds), got {_clip(text)}")
    return speed


def _clip(text) -> str:
    text = str(text)
    return text if len(text) <= 40 else text[:37] + "..."


def default_out(gait: str, speed: float, method: str) -> Path:
    from gaitopt.provenance import repo_root

    suffix = "" if method == "dt" else f"_{method}"
    return repo_root() / "results" / f"gait_{gait}_{speed:.2f}{suffix}.json"


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("solve", help="solve one gait at one speed, verify it, save it",
                              description="Compute the torque-optimal cyclic gait at a speed, re-check it "
                                          "with Pinocchio on a finer grid and write a JSON result.")
    p.add_argument("--gait", default="A", help="gait: A (flat foot, impact) or B (flat foot, then toe rotation, impact)")
    p.add_argument("--impactless", action="store_true",
                   help="the swing foot lands at rest: no impulse (the paper's impactless variant)")
    p.add_argument("--toe-angle-range", type=str, default="5:45", metavar="LO:HI",
                   help="gait B: bounds of the final toe angle, deg (default 5:45, the paper's)")
    p.add_argument("--robot", type=str, default=None, metavar="PATH",
                   help="robot parameter file (default problems/hydroid/hydroid.toml)")
    p.add_argument("--speed", type=str, required=True, help=f"average walking speed, m/s ({MIN_SPEED} to {MAX_SPEED})")
    p.add_argument("--method", default="dt", help="dt (Hermite-Simpson, default) or spline (the paper's)")
    p.add_argument("--nodes", type=str, default="20",
                   help=f"mesh intervals (dt) or grid intervals (spline), 4 to {MAX_NODES} (default 20)")
    p.add_argument("--starts", type=str, default="2",
                   help="dt starts of the flat-foot stage: 2 (default) from the paper's splines and from the first "
                        "guess, the better verified optimum kept (gait B starts from it); 1: the splines only")
    p.add_argument("--refine", type=str, default="1",
                   help="mesh doublings if Ipopt converged but the fine-grid verification failed (default 1)")
    p.add_argument("--grade", type=str, default="0",
                   help="grade the dt mesh at each phase's ends: intervals 2^-G, ..., 1/2 of the others "
                        "(default 0: uniform)")
    p.add_argument("--clearance", type=float, default=0.02, help="swing-foot clearance at mid-step, m")
    p.add_argument("--trunk-roll-zero", action="store_true",
                   help="trunk frontal inclination zero at the double support (the paper's choice)")
    p.add_argument("--max-step-width", type=float, default=None, metavar="W",
                   help="bound the step width (lateral distance between the toes at landing), m")
    p.add_argument("--guess", type=str, default=None, metavar="RESULT",
                   help="warm-start from this result file (any speed, mesh or robot) of the same gait, or of gait "
                        "A for gait B (retimed with the heel rising, as from gait A's own solve): dt stages from "
                        "it, no splines and no first guess")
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
    speed = speed_value(args.speed)
    try:
        nodes = int(args.nodes)
    except ValueError:
        raise InputError(f"--nodes must be an integer, got {args.nodes!r}") from None
    if not 4 <= nodes <= MAX_NODES:
        raise InputError(f"--nodes must be between 4 and {MAX_NODES}, got {nodes}")
    if args.method not in METHODS:
        raise InputError(f"unknown method {args.method!r} (expected one of {', '.join(METHODS)})")
    if not math.isfinite(args.clearance) or args.clearance < 0:
        raise InputError(f"--clearance must be >= 0 m, got {args.clearance!r}")
    w = args.max_step_width
    if w is not None and (not math.isfinite(w) or w <= 0):
        raise InputError(f"--max-step-width must be > 0 m, got {w!r}")
    parse_toe_range(args.toe_angle_range)  # parsed whatever the gait: an option that does not apply may be wrong
    return gait, speed, nodes


def parse_toe_range(text: str) -> tuple[float, float]:
    """``"LO:HI"`` in degrees -> (lo, hi); InputError unless 0 <= lo <= hi < 90."""
    from gaitopt.errors import InputError

    try:
        lo, hi = (float(x) for x in str(text).split(":"))
    except ValueError:
        raise InputError(f"--toe-angle-range must be LO:HI in degrees, got {text!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo <= hi < 90.0):
        raise InputError(f"--toe-angle-range must satisfy 0 <= LO <= HI < 90 deg, got {text!r}")
    return lo, hi


def build_problem(args, gait: str, speed: float):
    """The gait problem of the command line (robot, options)."""
    from gaitopt.problem.gait import GAITS
    from gaitopt.robot.model import default_params_path, load_biped

    biped = load_biped(args.robot if args.robot else default_params_path())
    options = dict(clearance=args.clearance, trunk_roll_zero=args.trunk_roll_zero,
                   max_step_width=args.max_step_width, impactless=args.impactless)
    if gait == "B":
        options["toe_angle_range"] = parse_toe_range(args.toe_angle_range)
    return GAITS[gait](speed, biped=biped, **options)


def load_guess(path: str, problem):
    """The warm start of ``--guess``: a result file whose phases are the problem's, or a flat-foot result
    for a gait with a toe phase (InputError if neither)."""
    from gaitopt.errors import InputError
    from gaitopt.solve.pipeline import is_flat_foot_guess_of_toe_gait
    from gaitopt.solve.warm import load_result

    guess = load_result(path)
    phases, want = list(guess.trajectory.durations), [ph.name for ph in problem.phases]
    if phases != want and not is_flat_foot_guess_of_toe_gait(problem, guess):
        raise InputError(f"--guess {path}: its phases {phases} are neither gait {problem.name}'s {want} nor its "
                         f"flat-foot subphase's")
    return guess


def print_stage(stage) -> None:
    """One line as each NLP stage finishes (a solve otherwise prints nothing for tens of seconds)."""
    r = stage.result
    print(f"  stage {stage.gait} {stage.method} (N = {stage.nodes}, {'warm' if stage.warm else 'cold'}): {r.status}, "
          f"{r.iterations} iterations, {r.wall_time:.1f} s (build {stage.build_time:.1f} s), cost {r.cost:.1f}",
          flush=True)


def run(args: argparse.Namespace) -> int:
    from gaitopt import interrupt
    from gaitopt.errors import SolveError
    from gaitopt.io import atomic_write_json, prove_writable
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.solve.result import outcome_to_dict, summary

    gait, speed, nodes = parse_inputs(args)
    from gaitopt.errors import int_option
    from gaitopt.transcription.hermite_simpson import MAX_GRADE

    starts, refine = int_option(args.starts, "--starts", 1, 2), int_option(args.refine, "--refine", 0, MAX_REFINE)
    grade = int_option(args.grade, "--grade", 0, MAX_GRADE)
    if args.guess is not None:
        from gaitopt.inputs import check_regular

        check_regular(args.guess, "--guess file", missing_ok=True)  # before the solve, and before it is opened
    label = f"{gait}-impactless" if args.impactless else gait
    # an explicit --out "" is bad input, not the default; the file is created (and removed) to prove it
    out = prove_writable(args.out if args.out is not None else default_out(label, speed, args.method))
    if args.compile:
        from gaitopt.transcription.compiled import check_cache_dir

        check_cache_dir()
    problem = build_problem(args, gait, speed)
    guess = load_guess(args.guess, problem) if args.guess is not None else None
    opts = {"ipopt.print_level": 5} if args.verbose else None
    # CasADi swallows an interrupt during Ipopt's iterations: re-raise it after each stage (and here)
    outcome = solve_gait(problem, method=args.method, nodes=nodes, ipopt_options=opts, compile=args.compile,
                         progress=lambda stage: (print_stage(stage), interrupt.check()), refine=refine,
                         starts=starts, grade=grade, guess=guess)
    interrupt.check()
    result = outcome_to_dict(outcome)
    print(summary(result))
    if result["status"] != "optimal":
        why = ", ".join(result["failed"]) or result["solver"]["return_status"]
        raise SolveError(f"gait {gait} at {speed} m/s: {result['status']} ({why}); no result written",
                         problem=problem, report=result)
    atomic_write_json(out, result)
    print(f"wrote {out}")
    return 0
