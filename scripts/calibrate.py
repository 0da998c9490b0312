"""Identify the lost Table I: search robot parameters, within documented plausible ranges, whose gait A
optimum at 1 m/s meets the paper's gait A targets (gaitopt/analysis/targets.py).

    nice -n 10 python scripts/calibrate.py [--robot PATH] [--candidates 40] [--nodes 8] [--seed 0]
                                           [--csv PATH] [--write PATH]

The search space, its sampling and the starts live in gaitopt/analysis/calibration.py; this script parses
the command line and prints. Each candidate is a Latin-hypercube sample of the documented ranges (the trunk mass compensates the leg
masses, so the total stays 40.75 kg; mu, the stance ankle's torque limits and the toe range stay the
paper's), solved from several starts, to beat local minima. Two reference optima are computed once on
the base robot, with the full pipeline (first guess, splines, dt): its free gait A optimum and its
optimum with the step fixed at the paper's 0.39 m (an event constraint). Each candidate's starts are
then single warm dt stages (a full pipeline per start costs ~3x more):

1. ``base``: from the base robot's free optimum;
2. ``paper-step``: the candidate's own fixed-step (0.39 m) optimum, warm from the base robot's, then
   released (the free problem warm-started from it);
3. ``best``: from the best optimum found so far on another candidate (continuation);
4. with ``--cold``, also the full pipeline from the candidate's own first guess.

The candidate's optimum is its cheapest verified start (the problem is the paper's: minimise J); its
distance to the targets (:func:`~gaitopt.analysis.targets.gait_a_distance`) ranks the candidates.
Every start is printed (flushed) and, with ``--csv``, written as a tidy CSV (one row per start).
``--write PATH``: write the first candidate that meets every gait A target, else the closest verified
one, there as a parameter file with its URDF; each changed value's source says "calibrated: ...", the
targets it does not meet, and its range's source. Nothing is written if no candidate verified.
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import sys
import tempfile

import numpy as np

from gaitopt.analysis.calibration import (RANGE_SOURCE, RANGES, best_start, candidate_starts, changes_of, header,
                                          latin_hypercube, problem_of, samples_of)
from gaitopt.analysis.parameters import fixed_step
from gaitopt.analysis.targets import PAPER_A, GaitFeatures, gait_a_checks, gait_a_distance
from gaitopt.analysis.variants import variant_biped, with_fixed_total, write_variant
from gaitopt.errors import InputError
from gaitopt.io import atomic_write_text
from gaitopt.robot.model import default_params_path
from gaitopt.robot.params import load_params
from gaitopt.solve.pipeline import Schedule, solve_gait

__all__ = ["RANGES", "latin_hypercube", "changes_of", "main"]  # the library's, re-exported for the tests


def write_csv(path, rows) -> None:
    """Tidy CSV, one row per start (atomic)."""
    buf = io.StringIO()
    keys = list(dict.fromkeys(k for r in rows for k in r))
    w = csv.DictWriter(buf, keys)
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default=str(default_params_path()))
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--nodes", type=int, default=8)
    ap.add_argument("--candidates", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--include-base", action="store_true", help="candidate 0 is the base file itself")
    ap.add_argument("--cold", action="store_true", help="also start each candidate from its own first guess")
    ap.add_argument("--set", nargs="+", default=None, metavar="NAME=VALUE",
                    help="evaluate this one candidate (names of the ranges table; others keep the base value) "
                         "instead of the Latin hypercube")
    ap.add_argument("--max-impulse-share", type=float, default=None, metavar="S",
                    help="optional constraint I_z <= S m g T (the paper's mean vertical force equals the weight)")
    ap.add_argument("--one-at-a-time", action="store_true",
                    help="with --set: also evaluate the candidate with each of its values reverted to the base "
                         "robot's, one at a time (which changes matter)")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--write", default=None,
                    help="parameter file to write (with its URDF): the candidate meeting every gait A target, "
                         "else the closest verified one, its unmet targets in each calibrated value's source")
    ap.add_argument("--name", default=None, help="with --write: the written robot's name")
    a = ap.parse_args(argv)
    try:
        return run(a, sys.argv[1:] if argv is None else list(argv))
    except InputError as e:
        print(f"calibrate: error: {e}", file=sys.stderr)
        return 2


def _samples(a) -> list[dict]:
    """The candidates: the Latin hypercube's, or the --set one (and, with --one-at-a-time, it with each
    value reverted in turn); the base robot first with --include-base."""
    samples = samples_of(latin_hypercube(a.candidates, np.random.default_rng(a.seed)))
    if a.set is not None:
        known = {k for k, *_ in RANGES}
        try:
            samples = [{k: float(v) for k, v in (item.split("=", 1) for item in a.set)}]
        except ValueError:
            raise InputError(f"--set expects NAME=VALUE items, got {a.set}") from None
        unknown = set(samples[0]) - known
        if unknown:
            raise InputError(f"--set: unknown parameter(s) {', '.join(sorted(unknown))}")
        if a.one_at_a_time:
            full = samples[0]
            samples += [{k: v for k, v in full.items() if k != drop} for drop in full]
    if a.include_base:
        samples.insert(0, {})
    return samples


def _write(a, argv, base, chosen: dict | None, meets_all: bool) -> int:
    """Write the chosen candidate's robot file (--write), each changed value with its source."""
    if chosen is None:
        print(f"no candidate verified: {a.write} not written")
        return 1
    unmet = [k for k, v in gait_a_checks(chosen["features"]).items() if not v]
    which = "--set" if a.set is not None else f"seed {a.seed} candidate {chosen['index']}"
    what = (f"calibrated: scripts/calibrate.py {which}, N = {a.nodes}, gait A at {a.speed} m/s "
            + (f"(targets not met: {', '.join(unmet)})" if unmet else "(every target met)"))
    src = {k: f"{what}; range: {RANGE_SOURCE.get(k, 'total mass kept: the trunk absorbs the legs')}"
           for k in chosen["changes"]}
    write_variant(base, chosen["changes"], a.write, source=src, name=a.name, header=header(base, what, argv))
    print(f"wrote {a.write} and its URDF: the {'candidate meeting every target' if meets_all else 'closest candidate'}"
          + (f"; targets not met: {', '.join(unmet)}" if unmet else ""))
    return 0


def run(a, argv: list[str] | None = None) -> int:
    base = a.robot
    params = load_params(base)
    samples = _samples(a)
    names = [k for k, *_ in RANGES]
    rows, best, best_cand = [], None, None
    print(f"calibrate: {len(samples)} candidates, gait A at {a.speed} m/s, N = {a.nodes}, seed {a.seed}")
    from gaitopt.robot.model import load_biped

    b0 = load_biped(base)
    share = a.max_impulse_share
    schedule = Schedule(nodes=a.nodes)
    refs = {"free": solve_gait(problem_of(b0, a.speed, share), schedule),
            "step": solve_gait(fixed_step(problem_of(b0, a.speed, share)), schedule)}
    for k, o in refs.items():
        print(f"  reference ({k}) on the base robot: {GaitFeatures.of(o).line()}", flush=True)
    with tempfile.TemporaryDirectory() as d:
        for i, s in enumerate(samples):
            try:
                ch = with_fixed_total(params, changes_of(s))
                biped = variant_biped(base, ch, d, tag=f"c{i}", fixed_total=False)
            except InputError as e:
                print(f"[{i}] skipped: {e}", flush=True)
                continue
            print(f"[{i}] " + ", ".join(f"{k.split('.', 1)[1]}={v:.3g}" for k, v in s.items()), flush=True)
            if a.set is not None and a.one_at_a_time and i > 0:
                print(f"    (the --set candidate with {(set(samples[0]) - set(s)).pop()} at the base value)")
            starts, forced = candidate_starts(biped, a.speed, a.nodes, refs, best["outcome"] if best else None,
                                              a.cold, share)
            if forced is not None:
                print(f"    forced step {PAPER_A['step']}: {forced.line()}", flush=True)
            for st in starts:
                f, o = st.features, st.outcome
                if f is not None:
                    why = "" if f.status == "optimal" else f"  failed: {', '.join(o.report.failed()) or o.final.result.status}"
                    print(f"    {st.name:<10s} {f.line()}  dist {gait_a_distance(f):.3g}  ({st.seconds:.0f} s){why}",
                          flush=True)
                else:
                    print(f"    {st.name}: failed ({st.error})", flush=True)
                rows.append({"candidate": i, "start": st.name, **{k: s.get(k, math.nan) for k in names},
                             **(f.row() if f is not None else {"status": "failed"}),
                             "distance": gait_a_distance(f) if f is not None else math.inf,
                             "forced_J": forced.J if forced is not None else math.nan})
            if a.csv:
                write_csv(a.csv, rows)  # after every candidate: an interrupted run keeps what it found
            kept = best_start(starts)
            if kept is None:
                continue
            n, f, o = kept.name, kept.features, kept.outcome
            dist = gait_a_distance(f)
            checks = gait_a_checks(f)
            print(f"    optimum ({n}): dist {dist:.3g}; met: {', '.join(k for k, v in checks.items() if v) or '-'}",
                  flush=True)
            if best is None or dist < best["dist"]:
                best = {"dist": dist, "features": f, "outcome": o, "sample": s, "changes": ch, "index": i}
            if all(checks.values()) and best_cand is None:
                best_cand = best
    if best is not None:
        print(f"\nclosest candidate [{best['index']}]: dist {best['dist']:.3g}: {best['features'].line()}")
        print("  " + ", ".join(f"{k}={v:.4g}" for k, v in best["sample"].items()))
    if a.csv and rows:
        write_csv(a.csv, rows)
        print(f"wrote {a.csv}")
    if a.write:
        return _write(a, argv, base, best_cand or best, best_cand is not None)
    return 0


if __name__ == "__main__":
    sys.exit(main())
