"""``gaitopt sweep`` (speed sweeps), ``gaitopt plot-sweep`` (Figs. 9 and 10 from the CSV) and
``gaitopt report`` (the paper's claims against the CSV).

Exit codes: 0 done (infeasible points are results, recorded in the CSV), 2 bad input.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from gaitopt.transcription.compiled import add_compile_arguments, compile_mode


def add_parser(subparsers) -> None:
    from gaitopt.sweep.tasks import GAIT_VARIANTS

    p = subparsers.add_parser("sweep", help="solve gaits over a range of speeds (resumable, parallel)",
                              description="Solve each gait at each speed with continuation and multi-start, "
                                          "find each gait's maximum speed by bisection, and write one CSV "
                                          "row and one JSON per point (a rerun completes an interrupted sweep).")
    p.add_argument("--gaits", nargs="+", default=["A", "B", "B-impactless"], metavar="GAIT",
                   help=f"sweep gaits ({', '.join(GAIT_VARIANTS)}; default all three, in this order)")
    p.add_argument("--speeds", default="0.2:2.4:0.1", help="m/s: comma-separated speeds and LO:HI:STEP ranges (HI included), e.g. 0.2:2.4:0.1,2.8")
    p.add_argument("--robot", default=None, metavar="PATH", help="robot parameter file (default: the default robot)")
    p.add_argument("--out", default=None, help="sweep directory (default results/sweep; created)")
    p.add_argument("--workers", type=str, default=None,
                   help="local worker processes (default: the number of CPUs; 1 runs in this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the starts on the Dask distributed cluster at ADDRESS (gaitopt[distributed])")
    p.add_argument("--starts", type=str, default="2",
                   help="starts per point, best verified optimum kept (default 2: continuation + cold)")
    p.add_argument("--nodes", type=str, default="20", help="mesh intervals per phase (>= 4)")
    p.add_argument("--max-iter", type=str, default="1000", help="Ipopt iterations per stage (default 1000)")
    p.add_argument("--stop-after", type=str, default="2",
                   help="consecutive failed grid points that end a gait's grid (default 2)")
    p.add_argument("--tol", type=float, default=0.0125, help="bisection of the maximum speed down to TOL m/s")
    p.add_argument("--seed", action="append", default=[], metavar="GAIT=FILE",
                   help="start GAIT's sweep at this result's speed, warm-started from it, and continue up then "
                        "down from there (e.g. A=results/gait_A_1.00.json; repeatable)")
    add_compile_arguments(p)
    p.add_argument("--refine", type=str, default="1",
                   help="mesh doublings of a start whose NLP converged but whose fine-grid verification failed "
                        "(default 1; 0: none)")
    p.add_argument("--grade", type=str, default="0",
                   help="grade the dt meshes at each phase's ends: intervals 2^-G, ..., 1/2 of the others "
                        "(default 0: uniform)")
    p.add_argument("--method", type=str, default="dt",
                   help="transcription of every start: dt (default) or the paper's splines (gaitopt solve --method)")
    p.add_argument("--revisit", action="store_true",
                   help="after the grid, restart every point from its neighbours' optima it did not start from "
                        "(one more start each, the better kept; a rerun may add this to a sweep)")
    p.add_argument("--clearance", type=float, default=0.02, help="swing-foot clearance at mid-step, m")
    p.add_argument("--trunk-roll-zero", action="store_true", help="trunk roll zero at the double support")
    p.add_argument("--max-step-width", type=float, default=None, metavar="W", help="bound the step width, m")
    p.add_argument("--max-trunk-tilt", type=float, default=None, metavar="DEG",
                   help="bound the trunk's tilt from the vertical throughout the step, deg")
    p.add_argument("--torque-rate", type=float, default=None, metavar="SECONDS",
                   help="smooth the torques: add t_c^2 (1/d) int |dGamma/dt|^2 dt to the NLP's cost, t_c in s")
    p.add_argument("--torque-rate-between", action="store_true",
                   help="with --torque-rate: the rate also through each interval's quarter points (dt)")
    p.add_argument("--leg-gap", type=float, default=None, metavar="M",
                   help="least lateral distance of the swing ankle and knee from the stance ones, m "
                        "(default: the robot's foot width)")
    p.set_defaults(handler=run_sweep_cmd)

    q = subparsers.add_parser("plot-sweep", help="draw Figs. 9 and 10 from a sweep CSV",
                              description="Fig. 9 (cost against speed, maximum speeds marked) and Fig. 10 "
                                          "(step length, step duration, toe angle against speed), PNG and PDF.")
    q.add_argument("csv", help="sweep CSV (e.g. results/sweep/sweep.csv)")
    q.add_argument("--out", default=None, help="directory of the figures (default: the CSV's)")
    q.set_defaults(handler=run_plot_cmd)

    r = subparsers.add_parser("report", help="write REPORT.md: the paper's claims against a sweep CSV",
                              description="Each claim of the paper's Section V-C with the measured number "
                                          "beside the paper's and whether it holds.")
    r.add_argument("csv", nargs="?", default=None, help="sweep CSV (default results/sweep/sweep.csv)")
    r.add_argument("--out", default=None, help="report file (default results/REPORT.md)")
    r.add_argument("--against", default=None, metavar="CSV",
                   help="another sweep CSV of the robot by another transcription (e.g. results/sweep-spline/"
                        "sweep.csv): each claim on both, and the costs at every point both verified")
    r.set_defaults(handler=run_report_cmd)


#: most local worker processes: at most gaits x starts starts are ever in flight, and more processes than
#: cores only compete for them (each holds its own models and NLPs, about 300 MB)
MAX_WORKERS = 256
#: most Ipopt iterations per stage: Ipopt's max_iter is a C int; 100,000 iterations of the largest mesh
#: would take days, and the pipeline's stages converge in hundreds
MAX_ITER = 100_000


def _int(text, name, lo, hi=None) -> int:
    from gaitopt.errors import int_option

    return int_option(text, name, lo, hi)


def _float(value, name: str, lo: float, strict: bool = True) -> float:
    from gaitopt.errors import InputError

    ok = math.isfinite(value) and (value > lo if strict else value >= lo)
    if not ok:
        raise InputError(f"{name} must be {'>' if strict else '>='} {lo:g}, got {value!r}")
    return value


def _check_out(out: Path) -> None:
    """The sweep directory: an existing directory (a store to complete) or a new one whose parent
    exists and can hold it (proved by creating and removing a file there); nothing is created."""
    from gaitopt.errors import InputError
    from gaitopt.io import prove_writable

    try:
        if out.is_dir():
            prove_writable(out / "sweep.csv")
            return
        if out.exists() or out.is_symlink():
            raise InputError(f"--out {out} exists and is not a directory")
        if not out.parent.is_dir():
            raise InputError(f"--out {out}: its parent directory does not exist")
    except OSError as e:  # a name too long, a loop of links
        raise InputError(f"cannot use --out {out}: {e.strerror or e}") from None
    prove_writable(out.parent / f"{out.name}.sweep.csv")


def config_from_args(args):
    """Validate the whole command line (InputError, one line) and build the SweepConfig. Nothing is
    created: the sweep directory is made by :func:`gaitopt.sweep.runner.run_sweep`, after the seeds and
    the scheduler (the checks that need them) have been checked too. The bounds of the options that
    ``gaitopt solve`` has too (nodes, refine, grade, speed) are the solve's own constants."""
    import os

    from gaitopt.errors import InputError
    from gaitopt.inputs import check_regular
    from gaitopt.provenance import repo_root
    from gaitopt.robot.model import default_params_path, load_biped
    from gaitopt.solve.cli import MAX_NODES, MAX_REFINE
    from gaitopt.sweep.plan import MAX_SPEEDS, MAX_STARTS, parse_speeds
    from gaitopt.sweep.runner import SweepConfig
    from gaitopt.sweep.tasks import GAIT_VARIANTS
    from gaitopt.transcription.hermite_simpson import MAX_GRADE
    from gaitopt.transcription.methods import METHOD_NAMES

    gaits = list(dict.fromkeys(args.gaits))
    bad = [g for g in gaits if g not in GAIT_VARIANTS]
    if bad:
        raise InputError(f"unknown gait(s) {', '.join(bad)} (available: {', '.join(GAIT_VARIANTS)})")
    speeds = parse_speeds(args.speeds)
    nodes = _int(args.nodes, "--nodes", 4, MAX_NODES)
    starts = _int(args.starts, "--starts", 1, MAX_STARTS)
    workers = _int(args.workers, "--workers", 1, MAX_WORKERS) if args.workers is not None else (os.cpu_count() or 1)
    max_iter = _int(args.max_iter, "--max-iter", 1, MAX_ITER)
    stop_after = _int(args.stop_after, "--stop-after", 1, MAX_SPEEDS)
    refine = _int(args.refine, "--refine", 0, MAX_REFINE)
    grade = _int(args.grade, "--grade", 0, MAX_GRADE)
    if args.method not in METHOD_NAMES:
        raise InputError(f"--method must be one of {', '.join(METHOD_NAMES)}, got {str(args.method)[:40]!r}")
    tol = _float(args.tol, "--tol (m/s)", 0.0)
    clearance = _float(args.clearance, "--clearance (m)", 0.0, strict=False)
    w = args.max_step_width
    if w is not None:
        _float(w, "--max-step-width (m)", 0.0)
    seeds = {}
    for item in args.seed:
        g, sep, f = str(item).partition("=")
        if not sep or g not in gaits:
            raise InputError(f"--seed must be GAIT=FILE with GAIT one of {', '.join(gaits)}, got {str(item)[:80]!r}")
        if ";" in Path(f).name:  # the seed's start label, seed:NAME, is an item of the CSV's starts column
            raise InputError(f"--seed file name must not contain ';', got {Path(f).name[:80]!r}")
        seeds[g] = str(check_regular(f, "--seed file").resolve())
    robot = str(check_regular(args.robot, "robot file").resolve()) if args.robot else None
    load_biped(robot or default_params_path())  # the robot's files parse (a bad one would fail every point)
    mode = compile_mode(args)
    if args.out is not None and not str(args.out).strip():
        raise InputError(f"--out is empty: {args.out!r}")
    out = Path(args.out) if args.out else repo_root() / "results" / "sweep"
    _check_out(out)
    from gaitopt.problem.spec import GaitSpec

    options = {"clearance": clearance, "trunk_roll_zero": args.trunk_roll_zero, "max_step_width": w}
    for flag, key in (("--max-trunk-tilt", "max_trunk_tilt"), ("--torque-rate", "torque_rate"), ("--leg-gap", "leg_gap")):
        value = getattr(args, key)
        if value is None:  # only when given: a sweep without it keeps its settings
            continue
        try:  # the spec's own check, once here rather than a failed point each
            options[key] = getattr(GaitSpec(**{key: value}), key)
        except InputError as e:
            raise InputError(f"{flag}: {e}") from None
    if args.torque_rate_between:
        if "torque_rate" not in options:
            raise InputError("--torque-rate-between needs --torque-rate")
        options["torque_rate_between"] = True
    return SweepConfig(gaits, speeds, str(out), nodes, starts, workers, args.scheduler, robot, options, max_iter,
                       stop_after, tol, seeds, mode, refine, grade, args.revisit, args.method)


def run_sweep_cmd(args: argparse.Namespace) -> int:
    from gaitopt.sweep.runner import run_sweep

    cfg = config_from_args(args)
    run_sweep(cfg)
    print(f"wrote {Path(cfg.out) / 'sweep.csv'}")
    return 0


def run_plot_cmd(args: argparse.Namespace) -> int:
    from gaitopt.sweep.figures import plot_sweep

    for p in plot_sweep(args.csv, args.out):
        print(f"wrote {p}")
    return 0


def run_report_cmd(args: argparse.Namespace) -> int:
    from gaitopt.provenance import repo_root
    from gaitopt.sweep.report import write_report

    csv = args.csv or repo_root() / "results" / "sweep" / "sweep.csv"
    out = args.out or repo_root() / "results" / "REPORT.md"
    print(f"wrote {write_report(csv, out, args.against)}")
    return 0
