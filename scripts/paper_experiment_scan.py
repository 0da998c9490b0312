"""The paper's experiment (spline gaits A and B at 1 m/s) on the robot and on one-at-a-time variants of it:
each documented calibration range at its two ends (issue 17, goal 1: which target moves with which
parameter, and how far).

    nice -n 10 python scripts/paper_experiment_scan.py [--robot PATH] [--set NAME=VALUE ...] [--only NAME ...]
        [--workers 2] [--guess-a RESULT] [--guess-b RESULT] [--csv PATH] [--md PATH] [--write PATH [--name NAME]]

Each variant is the robot file with one range of gaitopt/analysis/calibration.py's RANGES set to its low
or high end (the trunk keeping the total mass), solved by gaitopt/analysis/experiment.py: spline gait A
warm from --guess-a (default: the committed results/gait_A_1.00_spline.json), then spline gait B from
--guess-b (default results/gait_B_1.00_spline.json) and from the variant's own A by the short and the
long toe rotation, the cheapest verified kept. The first row is the robot itself (the same starts).
--set changes ranges of the robot first (a combination to scan around: the first row is then that
combination, and every variant changes one more range of it); --only NAME ... scans those ranges only,
--only none none of them.
Variants run in --workers processes; each finished row is printed at once. --csv writes the tidy rows
(one per variant, scan order), --md a table of them with the provenance; both atomically, at the end.
--write PATH writes the first row's robot (the robot with --set) as a parameter file with its URDF, each
changed value's source saying "calibrated: scripts/paper_experiment_scan.py --set" with the targets it does
not meet and its range's source, if both its gaits verified (else nothing is written, exit 1).
Exit 0 when every row was computed (a variant whose gaits did not verify is a row saying so), 2 on bad
input.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import math
import multiprocessing
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from datetime import datetime, timezone

from gaitopt import __version__
from gaitopt.analysis.calibration import RANGE_SOURCE, RANGES, changes_of, header
from gaitopt.analysis.experiment import run_variant, scan_values
from gaitopt.analysis.variants import variant_biped, with_fixed_total, write_variant
from gaitopt.errors import InputError
from gaitopt.io import atomic_write_text
from gaitopt.provenance import git_commit, relative_path, repo_root
from gaitopt.result import ResultFile
from gaitopt.robot.model import default_params_path, load_biped
from gaitopt.robot.params import load_params

COLUMNS = ("J_A", "T_A", "step_A", "impulse_A", "J_B", "T_f", "T_r", "toe_deg", "step_B", "impulse_B", "ratio")
PAPER = {"J_A": 7090.0, "T_A": 0.39, "step_A": 0.39, "impulse_A": 0.0, "J_B": 3356.6, "T_f": 0.18, "T_r": 0.24,
         "toe_deg": 36.9, "step_B": 0.42, "impulse_B": 0.0, "ratio": 0.47}


def _fmt(key: str, v: float) -> str:
    if not math.isfinite(v):
        return "-"
    if key.startswith("impulse"):
        return f"{100 * v:.1f} %"
    if key.startswith("J"):
        return f"{v:.0f}"
    return f"{v:.1f}" if key == "toe_deg" else f"{v:.3f}"


def line(r: dict) -> str:
    what = "robot" if r["parameter"] == "base" else f"{r['parameter']} = {r['value']:.4g}"
    cells = "  ".join(f"{k} {_fmt(k, r[k])}" for k in COLUMNS)
    status = f"{r['status_A'][:8]:>8s}/{r['status_B'][:8]:<8s}"
    return f"{what:<34s} {status} {cells}  B from {r['B_start'] or '-'}  met {r['met']}/{r['targets']}"


def markdown(rows: list[dict], argv: list[str]) -> str:
    head = ["variant", "A / B", *COLUMNS, "met", "missed"]
    out = ["# The paper's experiment on one-at-a-time variants of the robot\n",
           f"`python scripts/paper_experiment_scan.py {' '.join(argv)}`: gaitopt {__version__}, commit "
           f"{git_commit()}, {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}. Spline gaits A and B at "
           "1 m/s (N = 10); each variant is the robot with one documented range at one end (the trunk keeping the "
           "total mass). A gait that did not verify meets no target.\n",
           "| " + " | ".join(head) + " |", "|" + " --- |" * len(head),
           "| paper | | " + " | ".join(_fmt(k, PAPER[k]) for k in COLUMNS) + " | | |"]
    for r in rows:
        what = "robot" if r["parameter"] == "base" else f"{r['parameter']} = {r['value']:.4g}"
        out.append(f"| {what} | {r['status_A']} / {r['status_B']} | " + " | ".join(_fmt(k, r[k]) for k in COLUMNS)
                   + f" | {r['met']}/{r['targets']} | {r['missed']} |")
    return "\n".join(out) + "\n"


def write_csv(path, rows: list[dict]) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def parse_sets(items: list[str], names: list[str]) -> dict[str, float]:
    """``NAME=VALUE`` items -> {range name: value} (InputError naming a bad item)."""
    out = {}
    for item in items:
        name, eq, value = item.partition("=")
        if not eq or name not in names:
            raise InputError(f"--set {item!r}: expected NAME=VALUE with NAME one of {', '.join(names)}")
        try:
            out[name] = float(value)
        except ValueError:
            raise InputError(f"--set {item!r}: {value!r} is not a number") from None
        if not math.isfinite(out[name]):
            raise InputError(f"--set {item!r}: not a finite number")
    return out


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    with contextlib.ExitStack() as stack:
        return _main(argv, stack)


def _main(argv: list[str], stack) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default=str(default_params_path()))
    ap.add_argument("--set", nargs="+", default=[], metavar="NAME=VALUE", help="ranges changed in every row")
    ap.add_argument("--only", nargs="+", default=None, metavar="NAME", help="ranges to scan (default: all)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--guess-a", default=str(repo_root() / "results" / "gait_A_1.00_spline.json"))
    ap.add_argument("--guess-b", default=str(repo_root() / "results" / "gait_B_1.00_spline.json"))
    ap.add_argument("--csv", default=None)
    ap.add_argument("--md", default=None)
    ap.add_argument("--write", default=None, metavar="PATH", help="the --set robot as a parameter file (+ URDF)")
    ap.add_argument("--name", default=None, help="the written robot's name")
    a = ap.parse_args(argv)
    try:
        names = [r[0] for r in RANGES]
        unknown = [n for n in (a.only or []) if n not in names + ["none"]]
        if unknown:
            raise InputError(f"unknown range {unknown[0]!r} (expected one of {', '.join(names)})")
        if not 1 <= a.workers <= 8:
            raise InputError(f"--workers must be 1 to 8, got {a.workers}")
        sets = parse_sets(a.set, names)
        d = stack.enter_context(tempfile.TemporaryDirectory())
        robot = str(variant_biped(a.robot, changes_of(sets), d, tag="base").source) if sets else a.robot
        biped = load_biped(robot)
        for g in (a.guess_a, a.guess_b):
            ResultFile.load(g, biped=biped)
        tasks = [(None, math.nan)] + [t for t in scan_values(load_params(robot)) if a.only is None or t[0] in a.only]
    except InputError as e:
        print(f"paper_experiment_scan: error: {e}", file=sys.stderr)
        return 2
    rows: dict[int, dict] = {}
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(a.workers, mp_context=ctx) as pool:
        futures = {pool.submit(run_variant, robot, n, v, a.guess_a, a.guess_b): i for i, (n, v) in enumerate(tasks)}
        for f in as_completed(futures):
            r = f.result()
            rows[futures[f]] = r
            print(f"{line(r)}  ({r['seconds']:.0f} s)", flush=True)
    ordered = [rows[i] for i in sorted(rows)]
    if a.csv:
        write_csv(a.csv, ordered)
        print(f"wrote {a.csv}")
    if a.md:
        atomic_write_text(a.md, markdown(ordered, argv))
        print(f"wrote {a.md}")
    if a.write:
        return write_robot(a, argv, sets, ordered[0])
    return 0


def write_robot(a, argv: list[str], sets: dict[str, float], row: dict) -> int:
    """Write the --set robot of ``row`` (the scan's first) to ``a.write``, each changed value with its source."""
    if row["status_A"] != "optimal" or row["status_B"] != "optimal":
        print(f"the --set robot's gaits did not both verify ({row['status_A']}, {row['status_B']}): "
              f"{a.write} not written")
        return 1
    changes = with_fixed_total(load_params(a.robot), changes_of(sets))
    what = ("calibrated: scripts/paper_experiment_scan.py --set, the paper's experiment (splines, N = 10, gaits A "
            "and B at 1 m/s) " + (f"(targets not met: {', '.join(row['missed'].split())})" if row["missed"]
                                  else "(every target met)"))
    src = {k: f"{what}; range: {RANGE_SOURCE.get(k, 'total mass kept: the trunk absorbs the legs')}" for k in changes}
    write_variant(a.robot, changes, a.write, source=src, name=a.name,
                  header=header(relative_path(a.robot), what, argv, "scripts/paper_experiment_scan.py", "issue 17"))
    print(f"wrote {a.write} and its URDF" + (f"; targets not met: {row['missed']}" if row["missed"] else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
