"""The paper's Figs. 9 and 10 from a sweep CSV alone (``gaitopt plot-sweep results/sweep/sweep.csv``).

* Fig. 9: the cost J = (1/d) int Gamma'Gamma dt (N^2.m.s) against the speed (m/s) of each gait,
  verified optima only (gait A circles, gait B squares, impactless B stars, as in the paper); each
  gait's maximum verified speed is marked by a vertical dotted line in its colour, and the failed
  points by crosses on the axis.
* Fig. 10: against the speed, (a) the step length (m), (b) the step duration T_flat + T_toe (s),
  (c) the largest toe angle (deg).

PNG and PDF beside the CSV (or in ``--out``): ``fig9_cost.{png,pdf}``, ``fig10_gait_parameters.{png,pdf}``.
"""

from __future__ import annotations

import math
from pathlib import Path

from gaitopt.errors import InputError
from gaitopt.sweep.store import read_csv

STYLE = {"A": dict(marker="o", color="C0"), "B": dict(marker="s", color="C1"),
         "B-impactless": dict(marker="*", color="C2", markersize=9)}


def _f(x: str) -> float:
    return float(x) if x not in ("", None) else math.nan


def series(rows: list[dict]) -> dict:
    """gait -> {"speed", "cost", "step_length", "duration", "toe_angle"} lists of the verified optima in
    speed order, "failed": speeds of the failed points, "v_max": the largest verified speed (or None)."""
    out = {}
    for r in rows:
        s = out.setdefault(r["gait"], {"speed": [], "cost": [], "step_length": [], "duration": [],
                                       "toe_angle": [], "failed": []})
        v = float(r["speed"])
        if r["status"] != "optimal":
            s["failed"].append(v)
            continue
        s["speed"].append(v)
        s["cost"].append(_f(r["cost"]))
        s["step_length"].append(_f(r["step_length"]))
        s["duration"].append(_f(r["T_flat"]) + (_f(r["T_toe"]) if r.get("T_toe") else 0.0))
        s["toe_angle"].append(_f(r["toe_angle_deg"]))
    for s in out.values():
        order = sorted(range(len(s["speed"])), key=s["speed"].__getitem__)
        for k in ("speed", "cost", "step_length", "duration", "toe_angle"):
            s[k] = [s[k][i] for i in order]
        s["failed"].sort()
        s["v_max"] = max(s["speed"]) if s["speed"] else None
    return out


def _order(gaits):
    known = [g for g in STYLE if g in gaits]
    return known + sorted(g for g in gaits if g not in STYLE)


def fig9(data: dict):
    from gaitopt.plot.save import new_figure

    fig = new_figure(6.4, 4.2)
    ax = fig.add_subplot()
    for g in _order(data):
        s, st = data[g], STYLE.get(g, dict(marker="^"))
        line, = ax.plot(s["speed"], s["cost"], linestyle="-", linewidth=1, label=f"gait {g}", **st)
        if s["v_max"] is not None:
            ax.axvline(s["v_max"], color=line.get_color(), linestyle=":", linewidth=1.2)
            ax.annotate(f"max {s['v_max']:.3g} m/s", (s["v_max"], 1), xycoords=("data", "axes fraction"),
                        rotation=90, va="top", ha="right", fontsize=7, color=line.get_color())
        if s["failed"]:
            ax.plot(s["failed"], [0.0] * len(s["failed"]), "x", color=line.get_color(), clip_on=False)
    ax.set_xlabel("walking speed (m/s)")
    ax.set_ylabel(r"cost $J_\Gamma$ (N$^2\cdot$m$\cdot$s)")
    ax.set_ylim(bottom=0)
    ax.set_title("Fig. 9: torque cost against speed (x: failed points, dotted: maximum speed)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


def fig10(data: dict):
    from gaitopt.plot.save import new_figure

    fig = new_figure(6.4, 7.5)
    axes = fig.subplots(3, 1, sharex=True)
    panels = [("step_length", "(a) step length (m)"), ("duration", "(b) step duration (s)"),
              ("toe_angle", "(c) toe angle (deg)")]
    for ax, (key, label) in zip(axes, panels):
        for g in _order(data):
            s = data[g]
            ax.plot(s["speed"], s[key], linestyle="-", linewidth=1, label=f"gait {g}", **STYLE.get(g, dict(marker="^")))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("walking speed (m/s)")
    axes[0].set_title("Fig. 10: gait parameters against speed", fontsize=9)
    return fig


def plot_sweep(csv_path, out_dir=None) -> list[Path]:
    """Draw Figs. 9 and 10 of the sweep CSV; return the files written (PNG and PDF of each)."""
    from gaitopt.plot.save import FORMATS, atomic_savefig

    rows = read_csv(csv_path)
    if not rows:
        raise InputError(f"{csv_path} has no rows")
    out = Path(out_dir) if out_dir else Path(csv_path).parent
    try:
        is_dir = out.is_dir()
    except OSError as e:  # a name too long
        raise InputError(f"cannot use output directory {str(out)[:120]}: {e.strerror or e}") from None
    if not is_dir:
        raise InputError(f"output directory does not exist: {str(out)[:120]}")
    data = series(rows)
    written = []
    for name, fig in (("fig9_cost", fig9(data)), ("fig10_gait_parameters", fig10(data))):
        for fmt in FORMATS:
            written.append(atomic_savefig(fig, out / f"{name}.{fmt}", fmt))
    return written


__all__ = ["plot_sweep", "series", "fig9", "fig10"]
