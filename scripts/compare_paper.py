"""The paper's gaits A and B at 1 m/s against each robot's committed optima (issue 7), as one markdown
table, and which of the paper's targets (gaitopt/analysis/targets.py) each robot's optimum meets.

    python scripts/compare_paper.py [--robot LABEL=DIR ...] [--out results/fidelity/comparison.md]

Each ``--robot LABEL=DIR`` names a directory holding ``gait_A_1.00.json`` and ``gait_B_1.00.json``
(``gaitopt solve`` result files; gait B may be missing); ``LABEL=DIR@spline`` reads the results of the
paper's splines there (``gait_A_1.00_spline.json``, ``gaitopt solve --method spline``). Default: the
calibrated robot by the splines and by dt (``calibrated spline=results@spline``, ``calibrated
dt=results``), ``anthropometric=results/hydroid-anthropometric``, and the robot re-identified against the
paper's experiment by both (``hydroid-paper spline=results/hydroid-paper@spline``, ``hydroid-paper
dt=results/hydroid-paper``). The table is printed and, with ``--out``, written
(atomically). Exit 2 on a missing directory or gait A file, or a result that is not verified.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from gaitopt.analysis.targets import PAPER_A, PAPER_B, GaitFeatures, gait_a_checks, gait_b_checks
from gaitopt.errors import InputError
from gaitopt.io import atomic_write_text
from gaitopt.provenance import provenance, repo_root
from gaitopt.result import ResultFile
from gaitopt.solve.cli import default_out

DEFAULT = ["calibrated spline=results@spline", "calibrated dt=results", "anthropometric=results/hydroid-anthropometric",
           "hydroid-paper spline=results/hydroid-paper@spline", "hydroid-paper dt=results/hydroid-paper"]


def _load(path: Path) -> ResultFile | None:
    if not path.is_file():
        return None
    rf = ResultFile.load(path)
    if rf.status.value != "optimal":
        raise InputError(f"{path}: status {rf.status.value!r}, not a verified optimum")
    return rf


def robot_results(spec: str) -> tuple[str, ResultFile, ResultFile | None, float]:
    """(label, gait A result, gait B result or None, hip spacing m) of a ``LABEL=DIR[@spline]`` item."""
    label, sep, d = spec.partition("=")
    d, at, method = d.partition("@")
    if not sep or not label or not d or (at and method != "spline"):
        raise InputError(f"--robot expects LABEL=DIR or LABEL=DIR@spline, got {spec!r}")
    method = method or "dt"
    root = Path(d) if Path(d).is_absolute() else repo_root() / d
    if not root.is_dir():
        raise InputError(f"--robot {spec}: no directory {root}")
    name_a, name_b = (default_out(g, 1.0, method).name for g in ("A", "B"))  # gaitopt solve's file names
    a = _load(root / name_a)
    if a is None:
        raise InputError(f"--robot {spec}: no {name_a} in {root}")
    spacing = a.biped().hip_spacing
    b = _load(root / name_b)
    if b is not None and b.model.params != a.model.params:
        raise InputError(f"--robot {spec}: gait B was solved on {b.model.params}, gait A on {a.model.params}")
    return label, a, b, spacing


def _durations(d: ResultFile | None) -> str:
    if d is None:
        return "-"
    t = d.durations
    return f"{t['flat']:.3f} + {t['toe']:.3f}" if t.get("toe", 0) > 0 else f"{t['flat']:.3f}"


def table(robots: list[tuple[str, dict, dict | None, float]]) -> str:
    """Markdown: one column per gait and source (the paper, then each robot)."""
    cols = [("paper A", None), *[(f"{lab} A", (a, sp)) for lab, a, _, sp in robots],
            ("paper B", None), *[(f"{lab} B", (b, sp, a)) for lab, a, b, sp in robots]]
    paper = {"paper A": {"T": f"{PAPER_A['T']}", "step": f"{PAPER_A['step']}", "width": "narrow (Fig. 4)",
                         "J": f"{PAPER_A['J']:g}", "ratio": "", "toe": "", "twist": f"{PAPER_A['twist_deg']}",
                         "impulse": "~0 (mean force 400.5 N)", "met": ""},
             "paper B": {"T": f"{PAPER_B['T_f']} + {PAPER_B['T_r']}", "step": f"{PAPER_B['step']}",
                         "width": "narrow (Fig. 4)", "J": f"{PAPER_B['J']:g}", "ratio": f"{PAPER_B['ratio']}",
                         "toe": f"{PAPER_B['toe_deg']}", "twist": "6.9", "impulse": "~0 (mean force 398.9 N)",
                         "met": ""}}
    cells = {}
    for name, v in cols:
        if v is None:
            cells[name] = paper[name]
            continue
        d = v[0]
        if d is None:
            cells[name] = dict.fromkeys(paper["paper A"], "-")
            continue
        c = {"T": _durations(d), "step": f"{d.step_length:.3f}", "width": f"{abs(d.step_width):.3f}",
             "J": f"{d.cost:.1f}", "ratio": "", "toe": "", "twist": f"{d.twist_deg:.1f}",
             "impulse": f"{100 * d.vertical_impulse_share:.1f} %"}
        if len(v) == 2:
            checks = gait_a_checks(GaitFeatures.of_result(d, v[1]))
        else:
            a = v[2]
            c["ratio"], c["toe"] = f"{d.cost / a.cost:.3f}", f"{d.toe_angle_deg:.1f}"
            checks = gait_b_checks(d, float(a.cost))
        c["met"] = f"{sum(checks.values())}/{len(checks)}: " + ", ".join(
            k + ("" if ok else " (not)") for k, ok in checks.items())
        cells[name] = c
    rows = [("T", "T_f (+ T_r) s"), ("step", "step length m"), ("width", "step width m"), ("J", "J N^2.m.s"),
            ("ratio", "J_B / J_A"), ("toe", "final toe angle deg"), ("twist", "foot twist at landing deg"),
            ("impulse", "vertical impulse share I_z / (m g T)"), ("met", "paper's targets met (issue 7)")]
    out = ["| | " + " | ".join(n for n, _ in cols) + " |", "|---" * (len(cols) + 1) + "|"]
    out += ["| " + label + " | " + " | ".join(cells[n][key] for n, _ in cols) + " |" for key, label in rows]
    return "\n".join(out) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", action="append", default=None, metavar="LABEL=DIR")
    ap.add_argument("--out", default=None, help="markdown file to write (atomically)")
    a = ap.parse_args(argv)
    try:
        robots = [robot_results(s) for s in (a.robot or DEFAULT)]
    except InputError as e:
        print(f"compare_paper: error: {e}", file=sys.stderr)
        return 2
    text = table(robots)
    print(text, end="")
    if a.out:
        prov = provenance()
        sources = ", ".join(f"{lab}: {a.provenance.get('git_commit')}" for lab, a, _, _ in robots)
        atomic_write_text(a.out, f"# Gaits A and B at 1 m/s: the paper against each robot\n\n"
                                 f"Written by `python scripts/compare_paper.py` (gaitopt {prov['gaitopt_version']}, "
                                 f"{prov['git_commit']}, {prov['created']}); results solved at {sources}.\n\n{text}")
        print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
