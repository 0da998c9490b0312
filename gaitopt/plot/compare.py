"""Several results on the same axes (paper Figs. 7 and 8: gait A in blue, gait B in red).

Torques and joint angles are drawn against the normalised step time s = (t - t_0) / T in [0, 1], so that
gaits of different step durations T share an axis. Each result's flat -> toe boundary is marked, in its
colour, at s = T_f / T; the legend names each result's gait (with "impactless" when
``options.impactless`` is true) and speed. One row per leg role (:func:`gaitopt.plot.kinematics.leg_roles`)
of the first result's robot, then any role only another robot has; each result is drawn in the panel of
its own joint of that role (results of different robots: the panel titles name the joint without its
index, and no limits are drawn). Angles in deg, torques in N.m.
"""

from __future__ import annotations

import numpy as np

from gaitopt.plot.joints import figure_height, pretty_name
from gaitopt.plot.kinematics import LEGS, PlotModel
from gaitopt.plot.result import Result
from gaitopt.plot.save import new_figure

#: the paper's colours first (A blue, B red)
COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink", "tab:olive")
#: joint limits: grey, so as not to be taken for a result; outside the data's range they are off the axes
#: (the range is the data's: the paper's Figs. 7 and 8 are scaled to the curves), and named in the title
LIMIT_STYLE = dict(color="0.45", ls="--", lw=1.0)


def color(i: int) -> str:
    return COLORS[i % len(COLORS)]


def _panel(ax, curves, scale, lo, hi, title, unit):
    """``curves``: (colour index, result, values (N,)) of the results that have this panel's joint."""
    ys = [scale * y for _, _, y in curves]
    for (i, res, _), y in zip(curves, ys):
        ax.plot(res.normalised_time(), y, color=color(i), lw=1.3)
        T = float(res.t[-1] - res.t[0])
        for tb in res.phase_boundaries():
            ax.axvline((tb - res.t[0]) / T if T > 0 else 0.0, color=color(i), ls=":", lw=1.1)
    y0, y1 = min(float(y.min()) for y in ys), max(float(y.max()) for y in ys)
    pad = 0.1 * max(y1 - y0, 1e-3 * max(abs(y0), abs(y1), 1.0))
    if lo is not None:
        ax.axhline(lo, **LIMIT_STYLE)
        ax.axhline(hi, **LIMIT_STYLE)
        ax.set_title(f"limits [{lo:.3g}, {hi:.3g}] {unit}", fontsize=7.5, loc="right", color="0.35")
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_xlim(0.0, 1.0)
    ax.set_title(title, fontsize=9, loc="left")
    ax.tick_params(labelsize=7.5)
    ax.grid(True, alpha=0.3)


def _roles(models) -> tuple[str, ...]:
    """The first robot's leg roles, then those only a later robot has (each once)."""
    return tuple(dict.fromkeys(r for m in models for r in m.roles))


def _cell(ax, results, models, leg, role, column, scale, same, lo, hi, symbol, unit) -> None:
    """The panel of joint ``<leg>_<role>`` (``leg`` None: the passive toe): one curve per result whose
    robot has it, ``column(res, j)`` its values; a blank cell if none has it."""
    idx = [0 if leg is None else m.index(leg, role) for m in models]
    curves = [(i, res, column(res, j)) for i, (res, j) in enumerate(zip(results, idx)) if j is not None]
    if not curves:
        ax.axis("off")
        return
    j = idx[0]
    name = "toe" if leg is None else f"{leg}_{role}"
    title = f"${symbol}_{{{j}}}$ {pretty_name(name)}" if len(set(idx)) == 1 else pretty_name(name)
    _panel(ax, curves, scale, lo[j] if same else None, hi[j] if same else None, title, unit)


def _legend(fig, results, with_limits: bool, with_boundary: bool):
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=color(i), lw=1.6, label=r.label()) for i, r in enumerate(results)]
    if with_limits:
        handles.append(Line2D([], [], label="limits (where in range)", **LIMIT_STYLE))
    if with_boundary:
        handles.append(Line2D([], [], color="0.3", ls=":", lw=1.1, label="flat \u2192 toe (each result's colour)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), fontsize=9)


def _grid(fig, rows):
    axs = fig.subplots(rows, 2, sharex=True, squeeze=False)
    for ax in axs[-1]:
        ax.set_xlabel("normalised step time $t / T$")
    return axs


def _same_model(models) -> bool:
    """All results are of the same robot (file and joints): its limits can be drawn."""
    return all(m.source.resolve() == models[0].source.resolve() and m.joint_names == models[0].joint_names
               for m in models)


def _any_boundary(results) -> bool:
    return any(r.phase_boundaries() for r in results)


def _subtitle(results, same: bool) -> str:
    durations = ", ".join(f"{r.label()}: T = {float(r.t[-1] - r.t[0]):.3f} s" for r in results)
    note = "" if same else " (results of different robot models: no limits drawn)"
    return f"{durations}{note}\nleft: stance (right) leg, right: swing (left) leg"


def plot_torques_compare(results: list[Result], models: list[PlotModel]):
    """One panel per motorised joint (a row per leg role): the torques (N.m) of every result, with the
    +-limits of their robot when they share one."""
    same = _same_model(models)
    roles = _roles(models)
    lim = models[0].torque
    fig = new_figure(10.0, figure_height(len(roles), 13.0, 7))
    axs = _grid(fig, len(roles))
    for r, role in enumerate(roles):
        for c, side in enumerate(LEGS):
            _cell(axs[r, c], results, models, side, role, lambda res, j: res.tau[:, j], 1.0, same, -lim, lim,
                  "\\tau", "N·m")
            axs[r, c].set_ylabel("torque (N·m)", fontsize=8)
    fig.suptitle("Joint torques \u2014 " + _subtitle(results, same), fontsize=10)
    _legend(fig, results, same, _any_boundary(results))
    return fig


def plot_angles_compare(results: list[Result], models: list[PlotModel]):
    """One panel per chain angle (deg; a row per leg role) of every result, the passive toe in the last
    row, with the limits of their robot when they share one."""
    same = _same_model(models)
    roles = _roles(models)
    lo, hi = np.degrees(models[0].lower), np.degrees(models[0].upper)
    fig = new_figure(10.0, figure_height(len(roles) + 1, 14.0, 8))
    axs = _grid(fig, len(roles) + 1)
    cells = [(axs[r, c], side, role) for r, role in enumerate(roles) for c, side in enumerate(LEGS)]
    cells.append((axs[-1, 0], None, "toe"))
    for ax, side, role in cells:
        _cell(ax, results, models, side, role, lambda res, j: res.q[:, j], 180.0 / np.pi, same, lo, hi, "q", "deg")
        ax.set_ylabel("angle (deg)", fontsize=8)
    ax = axs[-1, 1]
    ax.axis("off")
    lines = []
    for r in results:
        parts = [r.label()]
        if r.durations:
            parts.append(", ".join(f"{k} {v:.3f} s" for k, v in r.durations.items()))
        if r.cost is not None:
            parts.append(f"cost {r.cost:.4g}")
        if r.toe_angle_deg is not None and np.any(r.phase == "toe"):
            parts.append(f"toe {r.toe_angle_deg:.1f} deg")
        lines.append("; ".join(parts))
    ax.text(0.02, 0.95, "\n".join(lines), transform=ax.transAxes, va="top", fontsize=7.5)
    axs[-2, 1].xaxis.set_tick_params(labelbottom=True)
    axs[-2, 1].set_xlabel("normalised step time $t / T$")
    fig.suptitle("Joint angles \u2014 " + _subtitle(results, same), fontsize=10)
    _legend(fig, results, same, _any_boundary(results))
    return fig
