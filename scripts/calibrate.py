"""Identify the lost Table I: search robot parameters, within documented plausible ranges, whose gait A
optimum at 1 m/s meets the paper's gait A targets (gaitopt/analysis/targets.py).

    nice -n 10 python scripts/calibrate.py [--robot PATH] [--candidates 40] [--nodes 8] [--seed 0]
                                           [--csv PATH] [--write PATH]

Each candidate is a Latin-hypercube sample of the ranges below (the trunk mass compensates the leg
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
import time

import numpy as np

from gaitopt.analysis.targets import GaitFeatures, gait_a_checks, gait_a_distance
from gaitopt.analysis.variants import variant_biped, with_fixed_total, write_variant
from gaitopt.errors import GaitoptError, InputError
from gaitopt.io import atomic_write_text
from gaitopt.problem.gait import gait_a
from gaitopt.robot.model import default_params_path
from gaitopt.robot.params import load_params
from gaitopt.solve.pipeline import solve_gait

#: (parameter entry, low, high, source of the range). Symmetric ranges set lower = -r, upper = +r.
RANGES = [
    ("bodies.foot.mass", 0.59, 1.5, "Winter 0.0145 M = 0.59 kg (human) up to the reconstruction notes' "
                                    "robot-like 1.0 kg plus a 6-axis force sensor and sole plate"),
    ("bodies.shank.mass", 1.9, 3.5, "Winter 0.0465 M = 1.9 kg (human) up to robot shanks carrying the "
                                    "ankle actuators (reconstruction notes: 2.5 kg)"),
    ("bodies.thigh.mass", 4.0, 6.0, "Winter 0.100 M = 4.1 kg (human) up to robot thighs carrying the knee "
                                    "actuator (reconstruction notes: 4.5 kg)"),
    ("bodies.shank.com_fraction", 0.45, 0.70, "Winter 0.567 from the ankle; robots with the ankle "
                                              "actuators near the knee put it higher"),
    ("bodies.trunk.com_fraction", 0.15, 0.65, "Winter HAT 0.626; the paper: 'only its locomotor system is "
                                              "realized', a pelvis-like trunk has its CoM near the hips"),
    ("segments.shank_length", 0.28, 0.40, "Drillis-Contini 0.246 H for H = 1.15-1.60 m"),
    ("segments.thigh_length", 0.28, 0.40, "Drillis-Contini 0.245 H for H = 1.15-1.60 m"),
    ("pelvis.hip_spacing", 0.10, 0.22, "Drillis-Contini bitrochanteric 0.191 H (H 1.15-1.6 m) less the "
                                       "joint offsets; humanoid pelvises 0.10-0.20 m"),
    ("foot.length", 0.16, 0.24, "Drillis-Contini 0.152 H for H 1.05-1.6 m; robot soles 0.2-0.24 m"),
    ("joints.hip_yaw.range", 0.03, 0.20, "twist at landing 6.5 deg (paper) = 0.11 rad over 4 yaw joints; "
                                         "the file's +-0.10 rad"),
    ("joints.knee.velocity", 2.5, 8.0, "assumed class range for humanoid knee actuators, 2.5-8 rad/s (human "
                                       "knee speeds in walking reach about 7 rad/s); the sensitivity "
                                       "analysis found it the one parameter that moves T"),
    ("joints.hip_pitch.velocity", 2.5, 8.0, "same class range as the knee"),
    ("joints.knee.upper", -0.35, 0.0, "the knee's extension stop, 0 (straight) to 20 deg of flexion: the "
                                      "paper's stance knee carries one of the largest torques (Section V-B), "
                                      "which a straight stance knee does not (its torque is near zero), and "
                                      "position-controlled humanoids keep the knee off its straight-leg "
                                      "singularity"),
]
SYMMETRIC = {"joints.hip_yaw.range": ("joints.hip_yaw.lower", "joints.hip_yaw.upper")}
#: parameter-file entry -> the source of its range (a symmetric range's two entries share it)
RANGE_SOURCE = {e: src for k, _, _, src in RANGES for e in SYMMETRIC.get(k, (k,))}
PAPER_STEP = 0.39  # m


def changes_of(sample: dict[str, float]) -> dict[str, float]:
    out = {}
    for k, v in sample.items():
        if k in SYMMETRIC:
            lo, hi = SYMMETRIC[k]
            out[lo], out[hi] = -v, v
        else:
            out[k] = v
    return out


def latin_hypercube(n: int, rng: np.random.Generator) -> np.ndarray:
    """n points in [0, 1]^d, one per stratum of each coordinate."""
    d = len(RANGES)
    u = (rng.permuted(np.tile(np.arange(n), (d, 1)), axis=1).T + rng.uniform(size=(n, d))) / n
    return u


def fixed_step(problem, step: float):
    problem.add_event_constraint("paper_step", lambda e: e.position("sw_toe")[0], lb=step, ub=step, scale=0.01,
                                 doc=f"step length fixed at {step} m (a start, then released)")
    return problem


def impulse_share_max(problem, share: float):
    """Optional: I_z <= share * m g T. The paper's mean vertical ground force, 400.5 N "coherent with the
    weight" m g = 399.8 N (Section V-A), leaves the impact almost no share of the weight's momentum."""
    mg = problem.biped.mass * problem.biped.gravity
    problem.add_event_constraint("impulse_share", lambda e: e.impulse[2] - share * mg * e.T, lb=-math.inf, ub=0.0,
                                 scale=1.0, doc=f"vertical impulse <= {share:g} m g T")
    return problem


GAIT_OPTIONS: dict = {}  #: extra problem options of this run (set in run(): --max-impulse-share)


def problem_of(biped, speed):
    p = gait_a(speed, biped=biped)
    if GAIT_OPTIONS.get("max_impulse_share") is not None:
        impulse_share_max(p, GAIT_OPTIONS["max_impulse_share"])
    return p


def solve_candidate(biped, speed, nodes, refs, best, cold=False):
    """Every start of one candidate: (list of (start name, GaitFeatures or None, Outcome or None, s),
    the features of its fixed-step optimum). ``refs``: {"free": Outcome, "step": Outcome} on the base."""
    starts = []

    def run(name, fn):
        t0 = time.perf_counter()
        try:
            o = fn()
            starts.append((name, GaitFeatures.of(o), o, time.perf_counter() - t0))
        except (GaitoptError, RuntimeError) as e:
            print(f"    {name}: failed ({' '.join(str(e).split())[:100]})", flush=True)
            starts.append((name, None, None, time.perf_counter() - t0))

    run("base", lambda: solve_gait(problem_of(biped, speed), nodes=nodes, guess=refs["free"]))
    forced = []

    def paper_step():
        o = solve_gait(fixed_step(problem_of(biped, speed), PAPER_STEP), nodes=nodes, guess=refs["step"])
        forced.append(o)
        return solve_gait(problem_of(biped, speed), nodes=nodes, guess=o)

    run("paper-step", paper_step)
    if best is not None:
        run("best", lambda: solve_gait(problem_of(biped, speed), nodes=nodes, guess=best))
    if cold:
        run("cold", lambda: solve_gait(problem_of(biped, speed), nodes=nodes))
    return starts, (GaitFeatures.of(forced[0]) if forced else None)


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


def header(base, what: str, argv: list[str]) -> str:
    """The written parameter file's description: what it is, and the command that wrote it."""
    import textwrap

    args, skip = [], False
    for x in argv:  # the command without its --csv output (not part of the calibration)
        if skip or x == "--csv":
            skip = not skip
            continue
        args.append(x)
    cmd = textwrap.wrap("python scripts/calibrate.py " + " ".join(args), 100, break_on_hyphens=False,
                        subsequent_indent="    ")
    intro = textwrap.wrap(
        "Hydroid (LISV) biped, calibrated reconstruction of the paper's lost Table I (Tlalolini, Chevallereau "
        f"& Aoustin, 2011): the robot of {base} with the values whose source says \"calibrated: ...\" changed "
        f"so that its optima walk like the paper's (issue 7; README \"Fidelity\"). {what}.", 100)
    return "\n".join([
        *[f"# {line}" for line in intro],
        "#",
        "# Written by scripts/calibrate.py, never edited by hand; the command:",
        *[f"#   {line}" for line in cmd],
        "#",
        "# Its URDF is generated from it (python scripts/generate_urdf.py PATH); loading refuses a URDF that",
        "# is not its fresh generation.",
    ])


def run(a, argv: list[str] | None = None) -> int:
    base = a.robot
    params = load_params(base)
    rng = np.random.default_rng(a.seed)
    U = latin_hypercube(a.candidates, rng)
    samples = [{k: lo + u * (hi - lo) for (k, lo, hi, _), u in zip(RANGES, row)} for row in U]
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
    names = [k for k, *_ in RANGES]
    rows, best, best_cand = [], None, None
    print(f"calibrate: {len(samples)} candidates, gait A at {a.speed} m/s, N = {a.nodes}, seed {a.seed}")
    from gaitopt.robot.model import load_biped

    b0 = load_biped(base)
    GAIT_OPTIONS["max_impulse_share"] = a.max_impulse_share
    refs = {"free": solve_gait(problem_of(b0, a.speed), nodes=a.nodes),
            "step": solve_gait(fixed_step(problem_of(b0, a.speed), PAPER_STEP), nodes=a.nodes)}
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
            starts, forced = solve_candidate(biped, a.speed, a.nodes, refs, best["outcome"] if best else None,
                                             a.cold)
            if forced is not None:
                print(f"    forced step {PAPER_STEP}: {forced.line()}", flush=True)
            ok = [(n, f, o) for n, f, o, _ in starts if f is not None and f.status == "optimal"]
            for n, f, o, t in starts:
                if f is not None:
                    why = "" if f.status == "optimal" else f"  failed: {', '.join(o.report.failed()) or o.final.result.status}"
                    print(f"    {n:<10s} {f.line()}  dist {gait_a_distance(f):.3g}  ({t:.0f} s){why}", flush=True)
                row = {"candidate": i, "start": n, **{k: s.get(k, math.nan) for k in names},
                       **(f.row() if f is not None else {"status": "failed"}),
                       "distance": gait_a_distance(f) if f is not None else math.inf,
                       "forced_J": forced.J if forced is not None else math.nan}
                rows.append(row)
            if a.csv:
                write_csv(a.csv, rows)  # after every candidate: an interrupted run keeps what it found
            if not ok:
                continue
            n, f, o = min(ok, key=lambda t: t[1].J)  # the candidate's optimum: its cheapest verified start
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
        chosen = best_cand or best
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
        print(f"wrote {a.write} and its URDF: the {'candidate meeting every target' if best_cand else 'closest candidate'}"
              + (f"; targets not met: {', '.join(unmet)}" if unmet else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
