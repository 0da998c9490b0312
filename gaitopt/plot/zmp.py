"""ZMP of the stance foot (paper Fig. 6): its path inside the sole outline, and its coordinates vs time.

The ZMP is x_zmp = -m_y / f_z, y_zmp = m_x / f_z (moments of the ground wrench about the stance toe,
which is the origin; x forward, y left). In the flat-foot subphase it moves inside the sole,
x in [-L_p, 0]; in the toe subphase the passive toe transmits no moment about its axis (m_y = 0,
Gamma_0 = 0), so x_zmp jumps to the toe line x = 0 (Fig. 6b) and only y_zmp moves along it.
"""

from __future__ import annotations

import numpy as np

from gaitopt.plot.kinematics import PlotModel
from gaitopt.plot.result import Result
from gaitopt.plot.save import mark_phases, new_figure

PHASE_COLOR = {"flat": "tab:blue", "toe": "tab:red"}
PHASE_LABEL = {"flat": "flat-foot subphase", "toe": "foot-rotation subphase"}


def _runs(phase: np.ndarray):
    """(phase name, index slice) of each run of equal phases, in time order."""
    change = [0, *(np.flatnonzero(phase[1:] != phase[:-1]) + 1).tolist(), len(phase)]
    return [(str(phase[a]), slice(a, b)) for a, b in zip(change[:-1], change[1:])]


def _by_phase(ax, t, y, phase, lw=1.6, labels=True):
    """Plot y(t) phase by phase (the jump between subphases is left open, not joined)."""
    seen = set()
    for ph, sl in _runs(phase):
        lab = PHASE_LABEL[ph] if labels and ph not in seen else None
        seen.add(ph)
        ax.plot(t[sl], y[sl], "-", color=PHASE_COLOR[ph], lw=lw, label=lab,
                marker="o" if sl.stop - sl.start < 3 else None, markersize=3)


def plot_zmp(res: Result, model: PlotModel):
    """Fig. 6 of the paper: the ZMP path in the sole (left) and its coordinates against time (right), mm."""
    z = res.zmp * 1000.0  # mm
    box = (tuple(1000.0 * v for v in model.foot_x), tuple(1000.0 * v for v in model.foot_y))
    fig = new_figure(12.0, 5.6)
    grid = fig.add_gridspec(2, 2, width_ratios=[1.1, 1.0], height_ratios=[1.3, 1.0])
    _sole_panel(fig.add_subplot(grid[:, 0]), res, z, box)
    axx = fig.add_subplot(grid[0, 1])
    _x_panel(axx, res, z, box)
    _y_panel(fig.add_subplot(grid[1, 1], sharex=axx), res, z, box)
    fig.suptitle(f"Zero moment point \u2014 {res.title()}")
    return fig


def _sole_panel(ax, res: Result, z: np.ndarray, box) -> None:
    """The ZMP path over the stance sole, each phase its own run."""
    from matplotlib.patches import Rectangle

    (x0, x1), (y0, y1) = box
    t = res.t
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=True, facecolor="0.93", edgecolor="k",
                           lw=1.5, label="stance sole"))
    ax.plot([0.0, 0.0], [y0, y1], color="k", lw=3.0, solid_capstyle="butt", label="toe line x = 0", zorder=2)
    for ph in ("flat", "toe"):
        m = res.phase == ph
        if np.any(m):
            # each phase's samples as their own run (NaN elsewhere breaks the line)
            zz = np.where(m[:, None], z, np.nan)
            label = f"{PHASE_LABEL[ph]} ({int(m.sum())} samples)"
            if ph == "toe":  # the ZMP sits on the toe line: open circles stay visible over it
                ax.plot(zz[:, 0], zz[:, 1], "-o", color=PHASE_COLOR[ph], markersize=7, lw=1.2,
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


def _x_panel(axx, res: Result, z: np.ndarray, box) -> None:
    """Fig. 6b: x_zmp vs time, inside the foot's extent [-L_p, 0] in the flat subphase, on the toe line after."""
    (x0, x1), _ = box
    t, bounds, pad = res.t, res.phase_boundaries(), 0.1 * (x1 - x0)
    axx.axhspan(x0, x1, color="0.9", lw=0, label=f"stance foot, x in [{x0:.0f}, {x1:.0f}] mm")
    axx.axhline(0.0, color="k", lw=1.8, label="toe line x = 0")
    _by_phase(axx, t, z[:, 0], res.phase)
    mark_phases(axx, bounds, label=True, toe_spans=res.toe_spans())
    change = np.flatnonzero(res.phase[1:] != res.phase[:-1]) + 1
    for i, tb in zip(change, bounds):
        if res.phase[i] == "toe":  # the jump of the ZMP to the toe line (Fig. 6b)
            axx.annotate("", xy=(tb, z[i, 0]), xytext=(tb, z[i - 1, 0]),
                         arrowprops=dict(arrowstyle="->", color=PHASE_COLOR["toe"], lw=1.2))
            axx.text(tb, 0.5 * (z[i, 0] + z[i - 1, 0]), " jump to the toe line", color=PHASE_COLOR["toe"],
                     fontsize=7.5, va="center", ha="left")
    axx.set_ylim(min(x0 - pad, np.min(z[:, 0]) - pad), max(x1 + pad, np.max(z[:, 0]) + pad))
    axx.set_ylabel("$x_{ZMP}$ (mm)")
    axx.set_title("ZMP coordinates vs time")
    axx.legend(fontsize=7, loc="lower right", framealpha=0.85)
    axx.grid(True, alpha=0.3)
    axx.tick_params(labelbottom=False)


def _y_panel(axy, res: Result, z: np.ndarray, box) -> None:
    """y_zmp vs time, inside the foot's width."""
    (x0, x1), (y0, y1) = box
    pad = 0.1 * (x1 - x0)
    axy.axhspan(y0, y1, color="0.9", lw=0, label=f"foot width, y in [{y0:.0f}, {y1:.0f}] mm")
    _by_phase(axy, res.t, z[:, 1], res.phase, labels=False)
    mark_phases(axy, res.phase_boundaries(), toe_spans=res.toe_spans())
    axy.set_ylim(min(y0 - 3 * pad, np.min(z[:, 1]) - pad), max(y1 + 3 * pad, np.max(z[:, 1]) + pad))
    axy.set_xlabel("time (s)")
    axy.set_ylabel("$y_{ZMP}$ (mm)")
    axy.legend(fontsize=7, loc="lower right", framealpha=0.85)
    axy.grid(True, alpha=0.3)
