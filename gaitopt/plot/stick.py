"""Stick diagram of one step (paper Fig. 4): sagittal (x-z) and frontal (y-z) views side by side."""

from __future__ import annotations

import numpy as np

from gaitopt.plot.kinematics import PlotModel
from gaitopt.plot.result import Result
from gaitopt.plot.save import new_figure

#: Polylines of one snapshot: (points, part)
SEGMENTS = (
    (("st_toe", "st_heel", "st_ankle_pitch", "st_toe"), "stance"),
    (("st_ankle_pitch", "st_knee", "st_hip_pitch"), "stance"),
    (("st_hip_pitch", "trunk_center", "sw_hip_pitch"), "trunk"),
    (("trunk_center", "trunk_top"), "trunk"),
    (("sw_hip_pitch", "sw_knee", "sw_ankle_pitch"), "swing"),
    (("sw_ankle_pitch", "sw_heel", "sw_toe", "sw_ankle_pitch"), "swing"),
)
STYLE = {"stance": dict(linestyle="-", linewidth=1.6),
         "swing": dict(linestyle="--", linewidth=1.3),
         "trunk": dict(linestyle="-", linewidth=2.4)}
LABEL = {"stance": "stance (right) leg", "swing": "swing (left) leg", "trunk": "pelvis and trunk"}


def snapshot_indices(res: Result, count: int = 7) -> list[int]:
    """About ``count`` samples evenly spread in time, first and last included, plus the first sample
    of each new phase."""
    t = res.t
    targets = np.linspace(t[0], t[-1], count)
    idx = {int(np.argmin(np.abs(t - x))) for x in targets}
    idx |= {int(i) for i in np.flatnonzero(res.phase[1:] != res.phase[:-1]) + 1}
    return sorted(idx)


def plot_stick(res: Result, model: PlotModel, count: int = 7):
    """The stick-diagram Figure."""
    from matplotlib import cm, colors

    pts = [model.points(q) for q in res.q]
    snaps = snapshot_indices(res, count)
    norm = colors.Normalize(float(res.t[0]), float(res.t[-1]))
    cmap = cm.viridis

    fig = new_figure(12.5, 6.0)
    axs = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1.0]})
    views = ((axs[0], 0, "x (m), forward", "sagittal view (x-z)"),
             (axs[1], 1, "y (m), left", "frontal view (y-z)"))
    for ax, h, xlabel, title in views:
        for k in snaps:
            c = cmap(norm(res.t[k]))
            for names, part in SEGMENTS:
                xy = np.array([pts[k][n] for n in names])
                ax.plot(xy[:, h], xy[:, 2], color=c, **STYLE[part])
            for n in ("st_knee", "st_hip_pitch", "sw_hip_pitch", "sw_knee", "st_ankle_pitch", "sw_ankle_pitch"):
                ax.plot(pts[k][n][h], pts[k][n][2], "o", color=c, markersize=2.5)
        # paths over the whole step
        for n, style, label in (("trunk_center", dict(color="tab:red", lw=1.0), "pelvis centre path"),
                                ("com", dict(color="tab:orange", lw=1.0, ls="-."), "centre of mass path"),
                                ("sw_toe", dict(color="tab:purple", lw=1.0, ls=":"), "swing toe path")):
            path = np.array([p[n] for p in pts])
            ax.plot(path[:, h], path[:, 2], label=label, **style)
        ax.axhline(0.0, color="0.3", linewidth=0.8)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("z (m), up")
        ax.set_title(title)
        ax.grid(True, alpha=0.3)

    # legend: line styles of the parts + paths
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="0.2", label=LABEL[p], **STYLE[p]) for p in ("stance", "swing", "trunk")]
    h2, l2 = axs[0].get_legend_handles_labels()
    axs[0].legend(handles + h2, [h.get_label() for h in handles] + l2, loc="upper left", fontsize=8,
                  framealpha=0.85)
    sm = cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=axs, label="time of snapshot (s)", shrink=0.8, pad=0.01)
    fig.suptitle(f"Stick diagram of one step \u2014 {res.title()} ({len(snaps)} snapshots)")
    return fig
