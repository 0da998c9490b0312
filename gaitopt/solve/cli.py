"""``gaitopt solve``: solve one gait at one speed, verify it, write its JSON result.

Exit codes: 0 a converged and verified optimum (result written), 1 the solve did not converge or the
verification failed (nothing written; the message names the failed constraints), 2 bad input (checked
before the solve, the output path by creating a file beside it), 130 / 143 interrupted by SIGINT /
SIGTERM (nothing written).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from gaitopt.problem.spec import MAX_SPEED as _MAX_SPEED
from gaitopt.problem.spec import MIN_SPEED as _MIN_SPEED
from gaitopt.solve.refine import MAX_REFINES as MAX_REFINE  # largest --refine
from gaitopt.transcription.compiled import add_compile_arguments, compile_mode
from gaitopt.transcription.mesh import MAX_INTERVALS

#: largest --nodes (the mesh's limit, :data:`gaitopt.transcription.mesh.MAX_INTERVALS`): building the dt
#: NLP of gait A took 3.5 s and 250 MB at N = 20, 5.2 s and 330 MB at N = 200 (about 0.4 MB per
#: interval: 100,000 would need tens of GB)
MAX_NODES = MAX_INTERVALS
#: bounds of a walking speed (m/s): :data:`gaitopt.problem.spec.MIN_SPEED` and ``MAX_SPEED``
MIN_SPEED, MAX_SPEED = _MIN_SPEED, _MAX_SPEED


def speed_value(text, option: str = "--speed") -> float:
    """The speed ``text`` (m/s) of command-line option ``option``, within [MIN_SPEED, MAX_SPEED];
    InputError with a one-line message otherwise."""
    import math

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


def default_out(label: str, speed: float, method: str) -> Path:
    from gaitopt.provenance import repo_root

    suffix = "" if method == "dt" else f"_{method}"
    return repo_root() / "results" / f"gait_{label}_{speed:.2f}{suffix}.json"


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("solve", help="solve one gait at one speed, verify it, save it",
                              description="Compute the torque-optimal cyclic gait at a speed, re-check it "
                                          "with Pinocchio on a finer grid and write a JSON result.")
    p.add_argument("--gait", default="A", help="gait: A (flat foot, impact) or B (flat foot, then toe rotation, impact)")
    p.add_argument("--impactless", action="store_true",
                   help="the swing foot lands at rest: no impulse (the paper's impactless variant)")
    p.add_argument("--toe-angle-range", type=str, default=None, metavar="LO:HI",
                   help="gait B: bounds of the final toe angle, deg (default 5:45, the paper's)")
    p.add_argument("--robot", type=str, default=None, metavar="PATH",
                   help="robot parameter file (default $GAITOPT_ROBOT, else problems/hydroid/hydroid.toml)")
    p.add_argument("--speed", type=str, required=True, help=f"average walking speed, m/s ({MIN_SPEED} to {MAX_SPEED})")
    p.add_argument("--method", default="dt", help="dt (Hermite-Simpson, default) or spline (the paper's)")
    p.add_argument("--nodes", type=str, default="20",
                   help=f"mesh intervals per phase (dt) or grid intervals (spline), 4 to {MAX_NODES} (default 20)")
    p.add_argument("--starts", type=str, default="2",
                   help="cold starts of the flat-foot stage (2, default: two barrier settings, in parallel on two "
                        "cores; the better verified optimum kept, gait B starts from it; 1: one)")
    p.add_argument("--refine", type=str, default="1",
                   help="refinements of the mesh where the fine-grid verification fails, if Ipopt converged "
                        f"(0 to {MAX_REFINE}, default 1)")
    p.add_argument("--grade", type=str, default="0",
                   help="grade the dt mesh at each phase's ends: intervals 2^-G, ..., 1/2 of the others "
                        "(default 0: uniform)")
    p.add_argument("--clearance", type=str, default="0.02", help="swing-foot clearance at mid-step, m")
    p.add_argument("--trunk-roll-zero", action="store_true",
                   help="trunk frontal inclination zero at the double support (the paper's choice)")
    p.add_argument("--max-step-width", type=str, default=None, metavar="W",
                   help="bound the step width (lateral distance between the toes at landing), m")
    p.add_argument("--max-trunk-tilt", type=str, default=None, metavar="DEG",
                   help="bound the trunk's tilt from the vertical (pitch and roll together) throughout the step, deg")
    p.add_argument("--torque-rate", type=str, default=None, metavar="SECONDS",
                   help="smooth the torques: add t_c^2 (1/d) int |dGamma/dt|^2 dt to the NLP's cost, t_c in s "
                        "(e.g. 0.01); the reported J stays the paper's")
    p.add_argument("--torque-rate-between", action="store_true",
                   help="with --torque-rate: the rate also through each interval's quarter points (dt), the "
                        "verification's 4x grid, not only the knots and midpoints")
    p.add_argument("--leg-gap", type=str, default=None, metavar="M",
                   help="least lateral distance of the swing ankle and knee from the stance ones in the trunk's "
                        "frame, m (default: the robot's foot width)")
    p.add_argument("--guess", type=str, default=None, metavar="RESULT",
                   help="warm-start from this result file (any speed or mesh, the same robot's joints) of the same "
                        "gait, or of gait A for gait B (retimed with the heel rising): dt from it, no splines and "
                        "no first guess")
    p.add_argument("--out", type=str, default=None, help="result file (default results/gait_<G>_<v>.json)")
    add_compile_arguments(p)
    p.add_argument("--verbose", action="store_true", help="print Ipopt's iterations")
    p.add_argument("--quiet", action="store_true", help="print no progress, only the result's summary")
    p.set_defaults(handler=run)


def parse_spec(args):
    """The :class:`~gaitopt.problem.spec.GaitSpec` of the command line (every option parsed, also one
    that does not apply, so that a wrong one is refused); InputError with a one-line message."""
    from gaitopt.errors import InputError
    from gaitopt.problem.spec import GAIT_NAMES, GaitSpec, check_toe_range

    gait = str(args.gait).upper()
    if gait not in GAIT_NAMES:
        raise InputError(f"unknown gait {args.gait!r} (available: {', '.join(GAIT_NAMES)})")
    speed = speed_value(args.speed)
    toe = None
    if args.toe_angle_range is not None:  # parsed whatever the gait: an option that does not apply may be wrong
        toe = check_toe_range(parse_toe_range(args.toe_angle_range)) if gait == "B" else None
        if gait != "B":
            parse_toe_range(args.toe_angle_range)
    opts = dict(clearance=_float(args.clearance, "--clearance"), trunk_roll_zero=args.trunk_roll_zero,
                impactless=args.impactless, toe_angle_range=toe,
                max_step_width=None if args.max_step_width is None else _float(args.max_step_width, "--max-step-width"),
                max_trunk_tilt=None if args.max_trunk_tilt is None else _float(args.max_trunk_tilt, "--max-trunk-tilt"),
                torque_rate=None if args.torque_rate is None else _float(args.torque_rate, "--torque-rate"),
                torque_rate_between=args.torque_rate_between,
                leg_gap=None if args.leg_gap is None else _float(args.leg_gap, "--leg-gap"))
    try:
        return GaitSpec(gait, speed, **opts)
    except InputError as e:
        raise InputError(f"{e} (check the options)") from None


def _float(text, name: str) -> float:
    from gaitopt.problem.spec import finite_number

    return finite_number(text, name)


def parse_toe_range(text: str) -> tuple[float, float]:
    """``"LO:HI"`` in degrees -> (lo, hi); InputError unless 0 <= lo <= hi < 90."""
    from gaitopt.errors import InputError
    from gaitopt.problem.spec import check_toe_range

    try:
        lo, hi = (float(x) for x in str(text).split(":"))
    except ValueError:
        raise InputError(f"--toe-angle-range must be LO:HI in degrees, got {text!r}") from None
    try:
        return check_toe_range((lo, hi))
    except InputError:
        raise InputError(f"--toe-angle-range must satisfy 0 <= LO <= HI < 90 deg, got {text!r}") from None


def parse_schedule(args):
    """The :class:`~gaitopt.solve.pipeline.Schedule` of the command line."""
    from gaitopt.errors import InputError, int_option
    from gaitopt.solve.pipeline import Schedule
    from gaitopt.transcription.mesh import MAX_GRADE
    from gaitopt.transcription.methods import METHOD_NAMES

    if args.method not in METHOD_NAMES:
        raise InputError(f"unknown method {args.method!r} (expected one of {', '.join(METHOD_NAMES)})")
    return Schedule(args.method, int_option(args.nodes, "--nodes", 4, MAX_NODES),
                    int_option(args.starts, "--starts", 1, 2), int_option(args.refine, "--refine", 0, MAX_REFINE),
                    int_option(args.grade, "--grade", 0, MAX_GRADE))


def load_guess(path: str, problem):
    """The warm start of ``--guess``: a result file of this robot whose phases are the problem's, or a
    flat-foot result for a gait with a toe phase (InputError if neither)."""
    from gaitopt.errors import InputError
    from gaitopt.result import ResultFile
    from gaitopt.solve.pipeline import is_flat_foot_guess_of_toe_gait

    rf = ResultFile.load(path, biped=problem.biped)
    guess = rf.warm_start(problem.dyn)
    phases, want = list(guess.trajectory.durations), [ph.name for ph in problem.phases]
    if phases != want and not is_flat_foot_guess_of_toe_gait(problem, guess):
        raise InputError(f"--guess {path}: its phases {phases} are neither gait {problem.name}'s {want} nor its "
                         f"flat-foot subphase's")
    return guess


def run(args: argparse.Namespace) -> int:
    from gaitopt.errors import InputError, SolveError
    from gaitopt.io import prove_writable
    from gaitopt.result import ResultFile
    from gaitopt.result.summary import summary
    from gaitopt.robot.model import default_params_path, load_biped
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.solve.progress import ProgressPrinter
    from gaitopt.solve.stage import SolveContext

    spec, schedule = parse_spec(args), parse_schedule(args)
    if spec.torque_rate_between and schedule.method != "dt":
        raise InputError(f"--torque-rate-between needs --method dt, not {schedule.method}")
    # an explicit --out "" is bad input, not the default; the file is created (and removed) to prove it
    out = prove_writable(args.out if args.out is not None else default_out(spec.label, spec.speed, schedule.method))
    mode = compile_mode(args)
    problem = spec.problem(load_biped(args.robot if args.robot else default_params_path()))
    guess = load_guess(args.guess, problem) if args.guess is not None else None
    printer = ProgressPrinter(quiet=args.quiet)
    # the schedule's independent starts in parallel, one process each, on as many cores as there are
    ctx = SolveContext(ipopt_options={"ipopt.print_level": 5} if args.verbose else {}, compile=mode,
                       progress=printer.stage_done, live=None if args.verbose else printer.live,
                       workers=max(1, min(schedule.starts, os.cpu_count() or 1)))
    outcome = solve_gait(problem, schedule, guess=guess, context=ctx)
    result = ResultFile.from_outcome(outcome)
    print(summary(result))
    if outcome.status.value != "optimal":
        why = ", ".join(result.failed) or result.solver["return_status"]
        raise SolveError(f"gait {spec.label} at {spec.speed} m/s: {outcome.status.value} ({why}); no result written",
                         problem=problem, report=result.to_dict())
    result.save(out)
    print(f"wrote {out}")
    return 0
