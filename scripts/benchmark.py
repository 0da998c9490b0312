"""How long a solve takes and where the time goes, side by side in one run.

    python scripts/benchmark.py [--gaits A,B,B-impactless] [--robots default,anthropometric] [--speed 1.0]
        [--nodes 20] [--workers 2] [--starts 2] [--compile] [--paper] [--cli] [--sweep SPEEDS] [--json PATH]

For each robot and gait: the default pipeline (``gaitopt solve``'s, from the first guess), one row per
NLP stage (gaitopt/analysis/benchmark.py: iterations, ms per iteration and its parts) and one for the
whole solve. ``--compile``: the same with compiled per-point derivatives (and with ``--cli`` each
command also with ``--no-compile``). ``--paper``: the paper's
method (SLSQP with finite differences) on gait A beside it. ``--cli``: the commands of the README timed
as a user runs them, in fresh processes (wall, user and system CPU time). ``--sweep SPEEDS``: a three-gait sweep (gaitopt sweep) into a
temporary directory, its wall time. Ratios hold on a noisy machine; absolute times do not.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time

from gaitopt.analysis.benchmark import outcome_row, paper_row, stage_rows, time_command
from gaitopt.errors import InputError
from gaitopt.io import atomic_write_json, check_writable
from gaitopt.provenance import problems_dir, provenance
from gaitopt.solve.pipeline import Schedule, solve_gait
from gaitopt.solve.stage import SolveContext
from gaitopt.sweep.tasks import GAIT_VARIANTS, spec_of

ROBOTS = {"default": problems_dir() / "hydroid" / "hydroid.toml",
          "anthropometric": problems_dir() / "hydroid-anthropometric" / "hydroid-anthropometric.toml"}


def print_rows(rows: list[dict]) -> None:
    print(f"\n{'robot':<15}{'gait':<13}{'stage':<32}{'start':<12}{'status':<14}{'iter':>6}{'s':>8}{'ms/it':>8}"
          f"{'jac':>7}{'hess':>7}{'ipopt':>7}{'f/it':>6}{'cost':>10}")
    for r in rows:
        ev = "-" if r.get("evals_per_iteration") is None else f"{r['evals_per_iteration']:.1f}"
        print(f"{r['robot']:<15}{r['gait']:<13}{r['method'][:31]:<32}{r['start']:<12}{r['status'][:13]:<14}"
              f"{r['iterations']:6d}{r['wall_s']:8.1f}{r.get('ms_per_iteration', 0):8.0f}{r.get('jac_ms', 0):7.0f}"
              f"{r.get('hess_ms', 0):7.0f}{r.get('ipopt_ms', 0):7.0f}{ev:>6}{r['cost']:10.1f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--gaits", default="A,B,B-impactless")
    ap.add_argument("--robots", default="default,anthropometric")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--nodes", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2, help="processes for the parallel starts (default 2)")
    ap.add_argument("--starts", type=int, default=2, help="cold starts of the flat-foot stage (1 or 2; default 2)")
    ap.add_argument("--compile", action="store_true", help="also solve with compiled per-point derivatives")
    ap.add_argument("--paper", action="store_true", help="the paper's way (SLSQP) on gait A beside")
    ap.add_argument("--paper-max-iter", type=int, default=2000)
    ap.add_argument("--paper-budget", type=float, default=1800.0, help="s")
    ap.add_argument("--cli", action="store_true", help="time the README's solve commands in fresh processes")
    ap.add_argument("--sweep", default=None, metavar="SPEEDS", help="also time a three-gait sweep over SPEEDS")
    ap.add_argument("--json", default=None, metavar="PATH")
    a = ap.parse_args(argv)
    try:
        return run(a)
    except InputError as e:
        print(f"benchmark: error: {e}", file=sys.stderr)
        return 2


def run(a) -> int:
    gaits = [g.strip() for g in a.gaits.split(",") if g.strip()]
    robots = [r.strip() for r in a.robots.split(",") if r.strip()]
    for g in gaits:
        if g not in GAIT_VARIANTS:
            raise InputError(f"unknown gait {g!r} (expected {', '.join(GAIT_VARIANTS)})")
    for r in robots:
        if r not in ROBOTS:
            raise InputError(f"unknown robot {r!r} (expected {', '.join(ROBOTS)})")
    if a.json:
        check_writable(a.json)
    from gaitopt.dynamics.symbolic import BipedDynamics
    from gaitopt.robot.model import load_biped

    stages, solves, commands = [], [], []
    for robot in robots:
        biped = load_biped(ROBOTS[robot])
        dyn = BipedDynamics(biped)
        for compiled in ((False, True) if a.compile else (False,)):
            for g in gaits:
                problem = spec_of(g, a.speed).problem(biped, dyn)
                ctx = SolveContext(workers=a.workers, compile=compiled)
                t0 = time.perf_counter()
                try:
                    out = solve_gait(problem, Schedule(nodes=a.nodes, starts=a.starts), context=ctx)
                finally:
                    ctx.close()
                wall = time.perf_counter() - t0
                tag = {"compiled": compiled, "speed": a.speed}
                stages += stage_rows(out, robot, tag)
                solves.append(outcome_row(out, robot, wall, tag))
                print(f"{robot} gait {g}{' compiled' if compiled else ''}: {out.status.value}, J {out.cost:.1f}, "
                      f"{out.iterations} iterations, {wall:.1f} s", flush=True)
        if a.paper and "A" in gaits:
            row = paper_row(spec_of("A", a.speed).problem(biped, dyn), 8, a.paper_max_iter, a.paper_budget)
            row["robot"] = robot
            stages.append(row)
    print_rows(stages)
    print(f"\n{'robot':<15}{'gait':<14}{'status':<20}{'stages':>7}{'iter':>7}{'wall s':>9}{'cost':>10}  mesh")
    for r in solves:
        print(f"{r['robot']:<15}{r['gait'] + (' (c)' if r['compiled'] else ''):<14}{r['status']:<20}{r['stages']:7d}"
              f"{r['iterations']:7d}{r['wall_s']:9.1f}{r['cost']:10.1f}  {r['mesh']}")
    if a.cli:
        with tempfile.TemporaryDirectory() as d:
            # with --compile, each command also with --no-compile, one after the other (the default: the
            # compiled library if cached, else interpreted and built in the background)
            modes = (["--no-compile"], []) if a.compile else ([],)
            for (g, extra), mode in ((ge, m) for ge in (("A", []), ("B", []), ("B", ["--impactless"])) for m in modes):
                cmd = ["solve", "--gait", g, *extra, "--speed", f"{a.speed:g}", *mode, "--quiet",
                       "--out", f"{d}/{g}{len(extra)}.json"]
                commands.append(time_command(cmd))
                c = commands[-1]
                print(f"{c['command']}: exit {c['exit']}, {c['wall_s']:.1f} s wall, {c['user_s']:.1f} s user, "
                      f"{c['system_s']:.1f} s system", flush=True)
    sweep = None
    if a.sweep:
        with tempfile.TemporaryDirectory() as d:
            c = time_command(["sweep", "--gaits", "A", "B", "B-impactless", "--speeds", a.sweep, "--out", f"{d}/s",
                              "--workers", str(a.workers)])
            sweep = c
            print(f"sweep {a.sweep}: exit {c['exit']}, {c['wall_s']:.1f} s ({c['last']})", flush=True)
    if a.json:
        atomic_write_json(a.json, {"stages": stages, "solves": solves, "commands": commands, "sweep": sweep,
                                   **provenance()})
        print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
