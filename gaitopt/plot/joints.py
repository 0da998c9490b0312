"""Joint torques (paper Fig. 7) and joint angles (Fig. 8) vs time, with their limits.

The grid has one row per leg role of the robot (the roles of its stance joints in chain order from the
ankle, :func:`gaitopt.plot.kinematics.leg_roles`: the Hydroid's 7, ankle twist, roll, pitch, knee, hip
pitch, roll, yaw; the G1's 6), the stance (right) leg on the left and the swing (left) leg on the right;
the angle figure adds the passive toe. Angles in deg, torques in N.m, time in s.
"""

from __future__ import annotations

import numpy as np

from gaitopt.plot.kinematics import LEGS, PlotModel
from gaitopt.plot.result import Result
from gaitopt.plot.save import mark_phases, new_figure

LIMIT_STYLE = dict(color="tab:red", ls="--", lw=1.0)


def pretty_name(name: str) -> str:
    """A joint's name for a panel title: "toe (passive)", "stance knee", "swing hip pitch"."""
    if name == "toe":
        return "toe (passive)"
    side = "stance" if name.startswith("st_") else "swing"
    return f"{side} {name[3:].replace('_', ' ')}"


def figure_height(rows: int, base: float, base_rows: int) -> float:
    """Height (inches) of a grid of ``rows`` rows of panels, scaled from ``base`` inches for ``base_rows``
    rows (the Hydroid's: 7 rows of torques in 13 in, 8 rows of angles in 14 in)."""
    return base * rows / base_rows


def _blank(ax) -> None:
    """A cell of a role the robot's leg lacks (a robot whose legs differ: none of those the figures know)."""
    ax.axis("off")


def _grid(fig, rows: int):
    axs = fig.subplots(rows, 2, sharex=True, squeeze=False)
    for ax in axs[-1]:
        ax.set_xlabel("time (s)")
    return axs


def _panel(ax, t, y, lo, hi, res, name, unit, index, symbol="q", show_limits=True):
    ax.plot(t, y, color="tab:blue", lw=1.4)
    if show_limits:
        ax.axhline(lo, **LIMIT_STYLE)
        ax.axhline(hi, **LIMIT_STYLE)
    mark_phases(ax, res.phase_boundaries(), toe_spans=res.toe_spans())
    ax.set_title(f"${symbol}_{{{index}}}$ {pretty_name(name)}", fontsize=9, loc="left")
    ax.set_ylabel(unit, fontsize=8)
    ax.tick_params(labelsize=7.5)
    ax.grid(True, alpha=0.3)


def _legend(fig, bounds, what: str):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Line2D([], [], color="tab:blue", lw=1.4, label=what),
               Line2D([], [], label="limits", **LIMIT_STYLE)]
    if bounds:
        from gaitopt.plot.save import PHASE_STYLE, TOE_SPAN_STYLE

        handles.append(Line2D([], [], label="flat \u2192 toe", **PHASE_STYLE))
        handles.append(Patch(label="toe subphase", **{**TOE_SPAN_STYLE, "alpha": 0.25}))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=9)


def plot_torques(res: Result, model: PlotModel):
    """One panel per motorised joint (2 rows of roles): its torque (N.m) with the +-limit."""
    t, bounds = res.t, res.phase_boundaries()
    roles = model.roles
    fig = new_figure(10.0, figure_height(len(roles), 13.0, 7))
    axs = _grid(fig, len(roles))
    for r, role in enumerate(roles):
        for c, side in enumerate(LEGS):
            name, j = f"{side}_{role}", model.index(side, role)
            if j is None:
                _blank(axs[r, c])
                continue
            lim, y = model.torque[j], res.tau[:, j]
            ax = axs[r, c]
            _panel(ax, t, y, -lim, lim, res, name, "torque (N·m)", j, symbol="\\tau")
            peak = float(np.max(np.abs(y)))
            ax.set_title(f"peak {peak:.1f} N·m = {100 * peak / lim:.0f}% of ±{lim:g}" if lim > 0
                         else f"peak {peak:.1f} N·m", fontsize=8, loc="right", color="0.3")
            ax.set_ylim(-1.1 * max(lim, peak), 1.1 * max(lim, peak))
    fig.suptitle(f"Joint torques \u2014 {res.title()}\nleft: stance (right) leg, right: swing (left) leg")
    _legend(fig, bounds, "torque")
    return fig


def plot_angles(res: Result, model: PlotModel):
    """One panel per chain angle (deg) with its limits: a row per leg role, the passive toe in the last
    row."""
    t, bounds = res.t, res.phase_boundaries()
    q, lo, hi = np.degrees(res.q), np.degrees(model.lower), np.degrees(model.upper)
    roles = model.roles
    fig = new_figure(10.0, figure_height(len(roles) + 1, 14.0, 8))
    axs = _grid(fig, len(roles) + 1)
    for r, role in enumerate(roles):
        for c, side in enumerate(LEGS):
            j = model.index(side, role)
            if j is None:
                _blank(axs[r, c])
                continue
            _panel(axs[r, c], t, q[:, j], lo[j], hi[j], res, model.joint_names[j], "angle (deg)", j)
    _panel(axs[-1, 0], t, q[:, 0], lo[0], hi[0], res, "toe", "angle (deg)", 0)
    ax = axs[-1, 1]  # gait summary in the spare cell
    ax.axis("off")
    ax.set_xlabel("")
    lines = [res.title()]
    if res.durations:
        lines.append("durations: " + ", ".join(f"{k} {v:.3f} s" for k, v in res.durations.items()))
    if res.step_width is not None:
        lines.append(f"step width {res.step_width:.3f} m")
    if res.toe_angle_deg is not None and np.any(res.phase == "toe"):
        lines.append(f"final toe angle {res.toe_angle_deg:.1f} deg")
    if res.status is not None:
        lines.append(f"status: {res.status}" + (f" ({res.method})" if res.method else ""))
    ax.text(0.02, 0.9, "\n".join(lines), transform=ax.transAxes, va="top", fontsize=8.5)
    axs[-2, 1].xaxis.set_tick_params(labelbottom=True)  # the cell below it is empty
    axs[-2, 1].set_xlabel("time (s)")
    fig.suptitle(f"Joint angles \u2014 {res.title()}\nleft: stance (right) leg, right: swing (left) leg")
    _legend(fig, bounds, "angle")
    return fig
