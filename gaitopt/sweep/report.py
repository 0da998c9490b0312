"""The paper's claims of Section V-C (Figs. 9 and 10) checked against a sweep CSV (``gaitopt report``).

Each claim is a :class:`Claim`: the paper's statement, the number measured from the CSV's verified
optima, and whether it holds by the stated criterion (margins stated here, not tuned to the data):

1. ``crossing``: gait A is cheaper at low speed and gait B above about 0.6 m/s. Measured: the
   speed where J_B - J_A changes sign (linear interpolation between the common speeds). Holds if A is
   cheaper at the lowest common speed, B at every common speed >= 1 m/s, and the sign changes once.
2. ``max_speed``: the toe rotation raises the maximum speed with the same actuators. Measured: the
   maximum verified speeds of A and B. Holds if v_max(B) > v_max(A), with the ratio given.
3. ``impactless``: impactless B costs very little more than B below 1.9 m/s. Measured: the largest
   (J_Bi - J_B) / J_B over the common speeds < 1.9 m/s. Holds if <= IMPACTLESS_MARGIN (10 %).
4. ``step_length`` and ``toe_angle`` of gait B grow with the speed. Measured: the correlation
   coefficient with the speed. Holds if >= TREND_MIN (0.9).
5. ``duration``: gait B's step duration is nearly constant above 0.8 m/s. Measured: (max - min) / mean
   over B's optima above 0.8 m/s. Holds if <= DURATION_SPREAD (15 %).
"""

from __future__ import annotations

import math
import os
import platform
from dataclasses import dataclass
from datetime import datetime, timezone

import numpy as np

from gaitopt.sweep.figures import series
from gaitopt.sweep.store import read_csv

IMPACTLESS_MARGIN = 0.10
TREND_MIN = 0.9
DURATION_SPREAD = 0.15


@dataclass
class Claim:
    key: str
    paper: str  #: the paper's statement and number
    measured: str  #: the measured number(s), or why it cannot be measured
    holds: bool | None  #: None: not measurable from this CSV (a gait missing or too few points)
    value: float = math.nan  #: the headline measured number


def _common(a: dict, b: dict, key: str = "cost"):
    va = dict(zip(a["speed"], a[key]))
    vb = dict(zip(b["speed"], b[key]))
    v = sorted(set(va) & set(vb))
    return np.array(v), np.array([va[x] for x in v]), np.array([vb[x] for x in v])


def crossing(v, ja, jb) -> list[float]:
    """Speeds where jb - ja changes sign, linearly interpolated."""
    d = jb - ja
    out = []
    for i in range(len(v) - 1):
        if d[i] == 0:
            out.append(float(v[i]))
        elif d[i] * d[i + 1] < 0:
            out.append(float(v[i] - d[i] * (v[i + 1] - v[i]) / (d[i + 1] - d[i])))
    return out


def claims(rows: list[dict]) -> list[Claim]:
    data = series(rows)
    A, B, Bi = data.get("A"), data.get("B"), data.get("B-impactless")
    out = []
    paper = "A cheaper below about 0.6 m/s, B above"
    if A and B and len(_common(A, B)[0]) >= 2:
        v, ja, jb = _common(A, B)
        cr = crossing(v, ja, jb)
        high = v >= 1.0 - 1e-9
        ok = bool(ja[0] < jb[0] and np.all(jb[high] < ja[high]) and high.any() and len(cr) == 1)
        out.append(Claim("crossing", paper, f"crossing at {', '.join(f'{c:.2f}' for c in cr) or 'none'} m/s; "
                         f"at {v[0]:.2f} m/s J_A = {ja[0]:.1f}, J_B = {jb[0]:.1f}; B cheaper at "
                         f"{int(np.sum(jb[high] < ja[high]))}/{int(high.sum())} common speeds >= 1 m/s",
                         ok, cr[0] if cr else math.nan))
    else:
        out.append(Claim("crossing", paper, "needs verified optima of A and B at >= 2 common speeds", None))
    paper = "toe rotation raises the maximum speed dramatically (same actuators)"
    if A and B and A["v_max"] and B["v_max"]:
        r = B["v_max"] / A["v_max"]
        out.append(Claim("max_speed", paper, f"v_max A = {A['v_max']:.3f} m/s, B = {B['v_max']:.3f} m/s "
                         f"(ratio {r:.2f})", bool(B["v_max"] > A["v_max"]), r))
    else:
        out.append(Claim("max_speed", paper, "needs verified optima of A and B", None))
    paper = f"impactless B costs very little more than B below 1.9 m/s (stated margin {IMPACTLESS_MARGIN:.0%})"
    if B and Bi and len(_common(B, Bi)[0]):
        v, jb, ji = _common(B, Bi)
        keep = v < 1.9
        if keep.any():
            rel = (ji[keep] - jb[keep]) / jb[keep]
            i = int(np.argmax(rel))
            out.append(Claim("impactless", paper, f"largest excess {rel[i]:+.1%} at {v[keep][i]:.2f} m/s "
                             f"({int(keep.sum())} common speeds < 1.9 m/s)", bool(rel[i] <= IMPACTLESS_MARGIN),
                             float(rel[i])))
        else:
            out.append(Claim("impactless", paper, "no common speed below 1.9 m/s", None))
    else:
        out.append(Claim("impactless", paper, "needs verified optima of B and B-impactless", None))
    for key, name in (("step_length", "step length"), ("toe_angle", "toe angle")):
        paper = f"with toe rotation the {name} grows with speed (correlation >= {TREND_MIN})"
        if B and len(B["speed"]) >= 3:
            r = float(np.corrcoef(B["speed"], B[key])[0, 1])
            out.append(Claim(key, paper, f"correlation {r:.3f} over {len(B['speed'])} speeds "
                             f"({B[key][0]:.3g} at {B['speed'][0]:.2f} m/s -> {B[key][-1]:.3g} at "
                             f"{B['speed'][-1]:.2f} m/s)", bool(r >= TREND_MIN), r))
        else:
            out.append(Claim(key, paper, "needs >= 3 verified optima of B", None))
    paper = f"B's step duration nearly constant above 0.8 m/s (spread <= {DURATION_SPREAD:.0%})"
    if B and sum(s > 0.8 + 1e-9 for s in B["speed"]) >= 2:
        d = np.array([t for s, t in zip(B["speed"], B["duration"]) if s > 0.8 + 1e-9])
        spread = float((d.max() - d.min()) / d.mean())
        out.append(Claim("duration", paper, f"spread {spread:.1%} over {len(d)} speeds ({d.min():.3f} to "
                         f"{d.max():.3f} s)", bool(spread <= DURATION_SPREAD), spread))
    else:
        out.append(Claim("duration", paper, "needs >= 2 verified optima of B above 0.8 m/s", None))
    return out


def impactless_ratios(data: dict) -> list[tuple[float, float, float, float]]:
    """(speed m/s, J_B, J_Bi, J_Bi / J_B) at every speed where both B and impactless B have a verified
    optimum, in speed order (empty if either gait is missing); ``data``: a sweep's :func:`series`."""
    B, Bi = data.get("B"), data.get("B-impactless")
    if not (B and Bi):
        return []
    v, jb, ji = _common(B, Bi)
    return [(float(x), float(b), float(i), float(i / b)) for x, b, i in zip(v, jb, ji)]


def render(rows: list[dict], source: str, comparison: list[str] | None = None) -> str:
    """REPORT.md of a sweep's ``rows``; ``comparison``: Markdown lines appended (the section of
    :func:`gaitopt.sweep.compare.render_comparison`)."""
    from gaitopt import __version__
    from gaitopt.provenance import git_commit

    cl = claims(rows)
    mark = {True: "holds", False: "**does not hold**", None: "not measurable"}
    lines = ["# gaitopt: the paper's claims against the speed sweep", "",
             f"Sweep: `{source}` ({len(rows)} points, {sum(r['status'] == 'optimal' for r in rows)} verified optima).",
             f"gaitopt {__version__}, commit {git_commit()}, "
             f"{datetime.now(timezone.utc).isoformat(timespec='seconds')}, machine {platform.node()} "
             f"({platform.machine()}, {os.cpu_count()} CPUs, {platform.platform()}).", "",
             "| claim | paper | measured | verdict |", "| --- | --- | --- | --- |"]
    for c in cl:
        lines.append(f"| {c.key} | {c.paper} | {c.measured} | {mark[c.holds]} |")
    data = series(rows)
    lines += ["", "Maximum verified speed of each gait (bisection past the last feasible grid point):", ""]
    for g, s in data.items():
        above = [v for v in s["failed"] if s["v_max"] is not None and v > s["v_max"]]
        lines.append(f"- {g}: {s['v_max']} m/s" + (f" (lowest failed above: {min(above)} m/s)" if above
                                                    else " (no failed point above: a lower bound)"))
    ratios = impactless_ratios(data)
    if ratios:
        lines += ["", "Impactless B against B at each common verified speed:", "",
                  "| m/s | J_B | J_B impactless | ratio |", "| --- | --- | --- | --- |"]
        lines += [f"| {v:.2f} | {jb:.1f} | {ji:.1f} | {r:.3f} |" for v, jb, ji, r in ratios]
    if comparison:
        lines += [""] + comparison
    return "\n".join(lines) + "\n"


def write_report(csv_path, out_path, against=None):
    """Write the report of the sweep CSV ``csv_path`` to ``out_path`` (atomically); ``against``: another
    sweep CSV of the same robot by another transcription, compared claim by claim and point by point
    (:mod:`gaitopt.sweep.compare`)."""
    from gaitopt.io import atomic_write_text
    from gaitopt.sweep.compare import compare_sweeps, method_label, render_comparison

    rows = read_csv(csv_path)
    section = None
    if against is not None:
        cmp = compare_sweeps(rows, read_csv(against), (method_label(csv_path), method_label(against)))
        section = render_comparison(cmp, str(against))
    return atomic_write_text(out_path, render(rows, str(csv_path), section))


__all__ = ["Claim", "claims", "render", "write_report", "crossing", "impactless_ratios"]
