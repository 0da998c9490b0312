"""ZMP of the stance foot (paper Fig. 6): its path inside the sole outline, and its coordinates vs time."""

from __future__ import annotations

import numpy as np

from gaitopt.plot.kinematics import PlotModel
from gaitopt.plot.result import Result
from gaitopt.plot.save import mark_phases, new_figure

PHASE_COLOR = {"flat": "tab:blue", "toe": "tab:red"}
PHASE_LABEL = {"flat": "flat-foot subphase", "toe": "foot-rotation subphase"}


def plot_zmp(res: Result, model: PlotModel):
    from matplotlib.patches import Rectangle

    z, t = res.zmp * 1000.0, res.t  # mm
    (x0, x1), (y0, y1) = (tuple(1000.0 * v for v in model.foot_x), tuple(1000.0 * v for v in model.foot_y))

    fig = new_figure(11.0, 5.0)
    ax, axt = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.25, 1.0]})
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=True, facecolor="0.93", edgecolor="k",
                           lw=1.5, label="stance sole"))
    ax.plot([0.0], [0.0], "k^", markersize=5, label="stance toe (origin)", zorder=2)
    for ph in ("flat", "toe"):
        m = res.phase == ph
        if np.any(m):
            # each phase's samples as their own run (NaN elsewhere breaks the line)
            zz = np.where(m[:, None], z, np.nan)
            label = f"{PHASE_LABEL[ph]} ({int(m.sum())} samples)"
            if ph == "toe":  # the ZMP sits at (or near) the toe: open circles stay visible over it
                ax.plot(zz[:, 0], zz[:, 1], "-o", color=PHASE_COLOR[ph], markersize=9, lw=1.2,
                        fillstyle="none", label=label, zorder=4)
            else:
                ax.plot(zz[:, 0], zz[:, 1], "-o", color=PHASE_COLOR[ph], markersize=2.5, lw=1.2,
                        label=label, zorder=3)
    ax.plot(z[0, 0], z[0, 1], "s", color="tab:green", markersize=6, label=f"start (t = {t[0]:.3f} s)", zorder=5)
    ax.plot(z[-1, 0], z[-1, 1], "x", color="k", markersize=6, mew=1.5, label=f"end (t = {t[-1]:.3f} s)",
            zorder=5)
    ax.set_aspect("equal", adjustable="box")
    pad = 0.1 * (x1 - x0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - 3 * pad, y1 + 3 * pad)
    ax.set_xlabel("x (mm), forward from the stance toe")
    ax.set_ylabel("y (mm), left")
    ax.set_title("ZMP path in the stance-foot sole")
    ax.legend(fontsize=7.5, loc="lower left", framealpha=0.85)
    ax.grid(True, alpha=0.3)

    axt.plot(t, z[:, 0], color="tab:blue", lw=1.5, label="$x_{ZMP}$")
    axt.plot(t, z[:, 1], color="tab:orange", lw=1.5, label="$y_{ZMP}$")
    for v, c, lab in ((x0, "tab:blue", "sole bounds in x"), (x1, "tab:blue", None),
                      (y0, "tab:orange", "sole bounds in y"), (y1, "tab:orange", None)):
        axt.axhline(v, color=c, ls="--", lw=0.8, alpha=0.7, label=lab)
    mark_phases(axt, res.phase_boundaries(), label=True)
    axt.set_xlabel("time (s)")
    axt.set_ylabel("ZMP coordinate (mm)")
    axt.set_title("ZMP coordinates vs time")
    axt.legend(fontsize=7.5, loc="best", framealpha=0.85)
    axt.grid(True, alpha=0.3)
    fig.suptitle(f"Zero moment point \u2014 {res.title()}")
    return fig
