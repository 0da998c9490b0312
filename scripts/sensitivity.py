"""What drives the gait A optimum: dJ*/dp for every unknown robot parameter (envelope theorem), the
active inequality constraints, and how T and the step move when re-solved at p +- 20 %.

    nice -n 10 python scripts/sensitivity.py [--robot PATH] [--speed 1.0] [--nodes 10] [--resolve 6]
                                             [--frac 0.2] [--csv PATH] [--guess RESULT]

One solve at the base robot; each dJ*/dp then costs two transcriptions (no solve, see
gaitopt/analysis/sensitivity.py); the ``--resolve`` parameters with the largest relative sensitivity
are re-solved at p (1 +- frac), warm-started from the base optimum (the same local minimum, followed).
Prints tables; ``--csv`` also writes the sensitivities as a tidy CSV (one row per parameter). The
parameters and their table live in gaitopt/analysis/parameters.py.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
import tempfile
import time

from gaitopt.analysis.parameters import PARAMETERS, fixed_step, parameter
from gaitopt.analysis.sensitivity import active_inequalities, base_point, envelope_derivative
from gaitopt.analysis.targets import GaitFeatures
from gaitopt.analysis.variants import variant_biped
from gaitopt.errors import InputError
from gaitopt.io import atomic_write_text
from gaitopt.problem.gait import gait_a
from gaitopt.robot.model import default_params_path, load_biped
from gaitopt.solve.pipeline import Schedule, solve_gait

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default=str(default_params_path()))
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--nodes", type=int, default=10)
    ap.add_argument("--resolve", type=int, default=6, help="re-solve the K most sensitive parameters")
    ap.add_argument("--frac", type=float, default=0.2)
    ap.add_argument("--only", nargs="*", default=None, help="parameter names (default: all)")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--start", choices=("default", "paper-step"), default="default",
                    help="base optimum: the pipeline's (default), or released from the optimum with the step "
                         "fixed at the paper's 0.39 m (the long-step local minimum where one exists)")
    ap.add_argument("--guess", default=None, metavar="RESULT",
                    help="base optimum: one dt solve warm-started from this result file (e.g. the committed "
                         "results/gait_A_1.00.json of the same robot), instead of --start")
    ap.add_argument("--scan", nargs="+", default=None, metavar=("NAME", "VALUE"),
                    help="instead of the table: re-solve at each VALUE of parameter NAME (continuation from the "
                         "base optimum, then each value from the previous one); NAME may also be "
                         "joints.all.velocity (every motorised joint's speed limit)")
    a = ap.parse_args(argv)
    try:
        return run(a)
    except InputError as e:
        print(f"sensitivity: error: {e}", file=sys.stderr)
        return 2


def scan(a, base, make, out, f0) -> int:
    """Re-solve at each value of one parameter, by continuation; print the features of each optimum."""
    name, values = a.scan[0], [float(v) for v in a.scan[1:]]
    try:
        par = parameter(name)
    except KeyError:
        raise InputError(f"unknown parameter {name!r} for --scan") from None
    print(f"\nscan of {name} (continuation):\n  base {'':<31s} {f0.line()}")
    guess = out
    with tempfile.TemporaryDirectory() as d:
        for i, v in enumerate(values):
            b = variant_biped(base, par.changes(v), d, tag=f"scan{i}")
            o = solve_gait(make(b), Schedule(nodes=a.nodes), guess=guess)
            f = GaitFeatures.of(o)
            why = "" if o.status == "optimal" else f"  failed: {', '.join(o.report.failed()) or o.final.result.status}"
            print(f"  {name + ' = ' + format(v, '.4g'):<36s} {f.line()}{why}", flush=True)
            if o.status == "optimal":
                guess = o
    return 0


def _resolve(a, base, make, schedule, out, f0, chosen, rows: list[dict]) -> None:
    """Re-solve at p (1 +- frac) for the --resolve parameters of largest relative sensitivity, warm from the
    base optimum; their J, T and step go into ``rows``."""
    top = sorted(rows, key=lambda r: -abs(r["relative"]))[:a.resolve]
    if top:
        print(f"\nre-solved at p (1 +- {a.frac:g}), warm-started from the base optimum:")
        print(f"  base {'':<31s} {f0.line()}")
    with tempfile.TemporaryDirectory() as d:
        for r in top:
            par = next(p for p in chosen if p.name == r["parameter"])
            for sign in (-1.0, 1.0):
                v = r["value"] * (1 + sign * a.frac) if r["value"] != 0 else sign * a.frac
                try:
                    b = variant_biped(base, par.changes(v), d, tag=f"r{len(rows)}")
                except InputError as e:
                    print(f"  {par.name} = {v:.4g}: {e}")
                    continue
                o = solve_gait(make(b), schedule, guess=out)
                f = GaitFeatures.of(o)
                print(f"  {par.name + ' = ' + format(v, '.4g'):<36s} {f.line()}", flush=True)
                r[f"J_{'minus' if sign < 0 else 'plus'}"] = f.J
                r[f"T_{'minus' if sign < 0 else 'plus'}"] = f.T
                r[f"step_{'minus' if sign < 0 else 'plus'}"] = f.step


def _write_csv(path, rows: list[dict]) -> None:
    keys = ["parameter", "value", "unit", "dJdp", "relative", "J_minus", "J_plus", "T_minus", "T_plus",
            "step_minus", "step_plus"]
    buf = io.StringIO()
    w = csv.DictWriter(buf, keys, extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(path, buf.getvalue())
    print(f"wrote {path}")


def run(a) -> int:
    base = a.robot
    biped = load_biped(base)

    def make(b):
        return gait_a(a.speed, biped=b)

    t0 = time.perf_counter()
    schedule = Schedule(nodes=a.nodes)
    if a.guess is not None:
        from gaitopt.result import ResultFile

        problem = make(biped)
        out = solve_gait(problem, schedule, guess=ResultFile.load(a.guess, biped=biped).warm_start(problem.dyn))
    elif a.start == "paper-step":
        out = solve_gait(make(biped), schedule, guess=solve_gait(fixed_step(make(biped)), schedule))
    else:
        out = solve_gait(make(biped), schedule)
    f0 = GaitFeatures.of(out)
    print(f"base: {base}, gait A at {a.speed} m/s, N = {a.nodes} ({time.perf_counter() - t0:.1f} s)")
    print(f"  {f0.line()}  J_NLP {out.final.result.cost:.2f}")
    if out.status != "optimal":
        print("base solve not optimal; sensitivities of a non-optimum are meaningless", file=sys.stderr)
        return 1
    if a.scan:
        return scan(a, base, make, out, f0)
    pt = base_point(out, make, biped)
    print(f"  Lagrangian at the optimum {pt.lagrangian:.4f} (J* {pt.cost:.4f}); stationarity residual "
          f"{pt.stationarity:.1e} (scaled)")

    print("\nactive inequality constraints (shadow price J_REF sum|lam|, points active):")
    for label, price, n in active_inequalities(pt, biped)[:25]:
        print(f"  {label:<40s} {price:10.3f}  {n}")
    print("\nverification's tightest points (violation 'where'):")
    for name, v in out.report.violations.items():
        print(f"  {name:<20s} {v.value:9.2e}  at {v.where}")

    chosen = [p for p in PARAMETERS if a.only is None or p.name in a.only]  # the library's table
    rows = []
    print(f"\n{'parameter':<36s} {'value':>9s} {'unit':<6s} {'dJ*/dp':>12s} {'(p/J) dJ/dp':>12s}")
    for par in chosen:
        p, d = envelope_derivative(pt, out, make, base, par)
        rel = p / pt.cost * d
        rows.append({"parameter": par.name, "value": p, "unit": par.unit, "dJdp": d, "relative": rel})
        print(f"{par.name:<36s} {p:9.4g} {par.unit:<6s} {d:12.4g} {rel:12.4f}", flush=True)

    _resolve(a, base, make, schedule, out, f0, chosen, rows)
    if a.csv:
        _write_csv(a.csv, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
