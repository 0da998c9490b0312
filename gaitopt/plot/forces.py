"""Ground reaction force on the stance foot (paper Fig. 5)."""

from __future__ import annotations

import numpy as np

from gaitopt.plot.kinematics import PlotModel
from gaitopt.plot.result import Result
from gaitopt.plot.save import mark_phases, new_figure


def plot_forces(res: Result, model: PlotModel):
    """Vertical (dash-dot) and horizontal (solid) force components with the weight mg; below, the
    friction ratio |F_t| / F_z that the Coulomb cone bounds."""
    t, f = res.t, res.wrench[:, :3]
    mg = model.mass * model.gravity
    bounds, spans = res.phase_boundaries(), res.toe_spans()

    fig = new_figure(9.0, 6.5)
    ax, ax2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2.0, 1.0]})
    ax.plot(t, f[:, 2], "-.", color="tab:blue", lw=1.8, label="$F_z$ vertical")
    ax.plot(t, f[:, 0], "-", color="tab:red", lw=1.5, label="$F_x$ horizontal, forward")
    ax.plot(t, f[:, 1], "-", color="tab:green", lw=1.5, label="$F_y$ horizontal, lateral")
    ax.axhline(mg, color="k", ls=":", lw=1.0, label=f"$mg$ = {mg:.1f} N ({model.mass:.2f} kg)")
    span = t[-1] - t[0]
    mean = float(np.sum(0.5 * (f[1:, 2] + f[:-1, 2]) * np.diff(t)) / span) if span > 0 else float(np.mean(f[:, 2]))
    ax.axhline(mean, color="tab:blue", ls="--", lw=0.8, alpha=0.7, label=f"mean $F_z$ = {mean:.1f} N")
    ax.axhline(0.0, color="0.5", lw=0.6)
    mark_phases(ax, bounds, label=True, toe_spans=spans)
    ax.set_ylabel("ground reaction force (N)")
    ax.set_title(f"Ground reaction force on the stance foot \u2014 {res.title()}")
    ax.legend(fontsize=8, loc="center right", framealpha=0.85)
    ax.grid(True, alpha=0.3)

    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.hypot(f[:, 0], f[:, 1]) / f[:, 2]
    ratio[f[:, 2] <= 0] = np.nan
    ax2.plot(t, ratio, color="tab:purple", lw=1.5, label=r"$\sqrt{F_x^2+F_y^2}\,/\,F_z$")
    if model.friction is not None:
        ax2.axhline(model.friction, color="k", ls="--", lw=1.0,
                    label=f"friction coefficient $\\mu$ = {model.friction:g}")
    if np.any(np.isfinite(ratio)):
        ax2.set_title(f"required friction: max {np.nanmax(ratio):.3f}", fontsize=9)
    ax2.set_ylim(bottom=0.0)
    mark_phases(ax2, bounds, toe_spans=spans)
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("friction ratio (-)")
    ax2.legend(fontsize=8, loc="upper left", framealpha=0.85)
    ax2.grid(True, alpha=0.3)
    return fig
