"""``gaitopt animate``: a 3-D stick-figure animation of several steps of a saved gait (GIF or MP4).

The steps are chained by the relabeling (:mod:`gaitopt.plot.walk`); the camera is fixed and frames
the whole walk; the ground is drawn with the footprint of every stance foot. The stance leg is blue,
the swing leg orange, the pelvis and trunk dark grey (the legs swap colours at each impact, as they swap
roles). Frames are uniform in time: a walk of ``steps`` steps of duration T played ``slowdown`` times
slower than real time at ``fps`` frames per second has round(steps T slowdown fps) + 1 frames, the
first at the start of the walk and the last at its end (by default a step plays in
:data:`STEP_PLAYBACK_S` s).

Headless (Agg). GIF through matplotlib's PillowWriter; MP4 through its FFMpegWriter where ffmpeg is
installed. The file is written atomically (:func:`gaitopt.io.stage`: a temporary file beside the
target, renamed at the end): an error or an interrupt leaves no file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from gaitopt.errors import InputError
from gaitopt.plot.result import Result, load_result
from gaitopt.plot.walk import Walk, load_model

FORMATS = (".gif", ".mp4")
STEP_PLAYBACK_S = 2.0  #: default playback duration of one step (s)
MAX_FRAMES = 2000
MAX_STEPS = 40
DPI = 80
FIGSIZE = (6.0, 5.4)  #: inches: 480 x 432 pixels at DPI

COLORS = {"stance": "tab:blue", "swing": "tab:orange", "trunk": "0.15"}
#: polylines of the stick figure: (model frames, part)
SEGMENTS = (
    (("st_sole_fl", "st_sole_fr", "st_sole_br", "st_sole_bl", "st_sole_fl"), "stance"),
    (("st_sole", "st_ankle_pitch", "st_knee", "st_hip_pitch"), "stance"),
    (("sw_sole_fl", "sw_sole_fr", "sw_sole_br", "sw_sole_bl", "sw_sole_fl"), "swing"),
    (("sw_sole", "sw_ankle_pitch", "sw_knee", "sw_hip_pitch"), "swing"),
    (("st_hip_pitch", "trunk_center", "sw_hip_pitch"), "trunk"),
    (("trunk_center", "trunk_top"), "trunk"),
)
WIDTH = {"stance": 2.6, "swing": 2.2, "trunk": 3.0}
PHASE_TEXT = {"flat": "stance foot flat", "toe": "stance foot on its toe"}


def check_options(steps: int, fps: float, slowdown: float | None, out: str | os.PathLike) -> Path:
    """Validate the options (one-line InputError naming the option); return the output path."""
    if not isinstance(steps, int) or not 1 <= steps <= MAX_STEPS:
        raise InputError(f"--steps must be an integer in [1, {MAX_STEPS}], got {steps!r}")
    if not np.isfinite(fps) or not 0 < fps <= 50:
        raise InputError(f"--fps must be in (0, 50] frames per second, got {fps!r}")
    if slowdown is not None and (not np.isfinite(slowdown) or not 0 < slowdown <= 1e4):
        raise InputError(f"--slowdown must be a positive factor (at most 1e4), got {slowdown!r}")
    p = Path(out)
    if p.suffix.lower() not in FORMATS:
        raise InputError(f"--out must end in {' or '.join(FORMATS)}, got {str(out)!r}")
    if p.suffix.lower() == ".mp4":
        from matplotlib import animation

        if not animation.writers.is_available("ffmpeg"):
            raise InputError(f"--out {p.name}: MP4 needs ffmpeg, which was not found on PATH (write a .gif)")
    return p


def frame_times(walk: Walk, fps: float, slowdown: float | None) -> tuple[np.ndarray, float]:
    """Walk times (s) of the frames, and the slow-down factor used."""
    T = walk.step_duration
    if slowdown is None:
        slowdown = STEP_PLAYBACK_S / T if T > 0 else 1.0
    n = int(round(walk.duration * slowdown * fps)) + 1
    if n > MAX_FRAMES:
        raise InputError(f"the animation would have {n} frames (at most {MAX_FRAMES}): "
                         "lower --steps, --fps or --slowdown")
    return np.linspace(0.0, walk.duration, max(n, 2)), slowdown


class _Scene:
    """The figure: fixed 3-D axes framing the whole walk, the ground, footprints, and the stick figure."""

    def __init__(self, walk: Walk, times: np.ndarray, slowdown: float):
        from matplotlib.figure import Figure
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        self.walk, self.slowdown = walk, slowdown
        self.frames = [self._points(t) for t in times]
        allp = np.array([x for _, pts, _ in self.frames for x in pts.values()])
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        pad = 0.08
        lo[:2], hi[:2] = lo[:2] - pad, hi[:2] + pad
        lo[2], hi[2] = 0.0, hi[2] + 0.05

        self.fig = fig = Figure(figsize=FIGSIZE, dpi=DPI)
        ax = self.ax = fig.add_axes((0.0, 0.04, 1.0, 0.9), projection="3d")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(tuple(hi - lo), zoom=1.0)  # equal scale on the three axes
        ax.computed_zorder = False  # draw in zorder: ground, footprints, robot (mplot3d's sort hides the feet)
        ax.view_init(elev=12, azim=-66)
        ax.set_proj_type("persp", focal_length=0.6)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.pane.set_alpha(0.0)
            axis.set_tick_params(labelsize=6, pad=0)
        ax.set_xlabel("x (m)", fontsize=7, labelpad=-4)
        ax.set_ylabel("y (m)", fontsize=7, labelpad=-4)
        ax.set_zticks([0.0, 0.5, 1.0] if hi[2] > 1.0 else [0.0, 0.5])
        ax.grid(False)
        ground = [[(lo[0], lo[1], 0.0), (hi[0], lo[1], 0.0), (hi[0], hi[1], 0.0), (lo[0], hi[1], 0.0)]]
        ax.add_collection3d(Poly3DCollection(ground, facecolor="0.9", edgecolor="0.6", alpha=1.0, zorder=0))
        for fp in walk.footprints():
            ax.plot(fp[:, 0], fp[:, 1], np.zeros(len(fp)), color="0.45", lw=0.9, zorder=1)
        self.com = ax.plot([], [], [], color="tab:red", lw=0.9, zorder=2)[0]  # CoM ground track so far
        self.lines = [ax.plot([], [], [], color=COLORS[part], lw=WIDTH[part], solid_capstyle="round",
                              zorder=3 if part == "swing" else 4)[0] for _, part in SEGMENTS]
        self.head = ax.plot([], [], [], "o", color=COLORS["trunk"], markersize=7, zorder=5)[0]
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color=COLORS[p], lw=WIDTH[p], label=lab) for p, lab in
                   (("stance", "stance leg"), ("swing", "swing leg"), ("trunk", "pelvis, trunk"))]
        handles.append(Line2D([], [], color="0.45", lw=0.9, label="footprints"))
        handles.append(Line2D([], [], color="tab:red", lw=0.8, label="CoM on the ground"))
        fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.01, 0.93), fontsize=6.5, framealpha=0.8)
        self.title = fig.suptitle("", fontsize=8.5, y=0.985)
        self._com_track = [np.array([c[0], c[1], 0.0]) for _, _, c in self.frames]

    def _points(self, time: float):
        k, t = self.walk.locate(time)
        q = self.walk.q_at(t)
        return (k, t), self.walk.world_points(k, q), self.walk.world_com(k, q)

    def draw(self, i: int) -> None:
        (k, t), pts, _ = self.frames[i]
        for line, (names, _) in zip(self.lines, SEGMENTS):
            xyz = np.array([pts[n] for n in names])
            line.set_data_3d(xyz[:, 0], xyz[:, 1], xyz[:, 2])
        top = pts["trunk_top"]
        self.head.set_data_3d([top[0]], [top[1]], [top[2]])
        track = np.array(self._com_track[: i + 1])
        self.com.set_data_3d(track[:, 0], track[:, 1], track[:, 2])
        walk, res = self.walk, self.walk.res
        self.title.set_text(f"{res.label()} \u2014 step {k + 1}/{walk.steps}, t = {t:.3f} s "
                            f"({PHASE_TEXT.get(walk.phase_at(t), '')}), slowed {self.slowdown:.3g}x")


def _gif_writer(fps: float):
    from matplotlib.animation import PillowWriter

    class GifWriter(PillowWriter):
        """PillowWriter into an open binary file (the staged temporary file): the format is given, not
        guessed from the file name."""

        def setup(self, fig, outfile, dpi=None):
            super().setup(fig, os.devnull, dpi=dpi)  # the base class wants a path (it checks its directory)
            self.outfile = outfile

        def finish(self):
            self._frames[0].save(self.outfile, format="GIF", save_all=True, append_images=self._frames[1:],
                                 duration=int(round(1000 / self.fps)), loop=0)

    return GifWriter(fps=fps)


def _render(scene: _Scene, writer, outfile) -> None:
    from gaitopt import interrupt

    writer.setup(scene.fig, outfile, dpi=DPI)
    try:
        for i in range(len(scene.frames)):
            interrupt.check()
            scene.draw(i)
            writer.grab_frame()
    except BaseException:
        proc = getattr(writer, "_proc", None)  # ffmpeg: stop it, keep nothing
        if proc is not None:
            proc.kill()
            proc.wait()
        raise
    writer.finish()


def make_animation(result_path, out=None, steps: int = 4, fps: float = 20.0,
                   slowdown: float | None = None) -> Path:
    """Animate ``steps`` steps of the result at ``result_path`` into ``out`` (.gif or .mp4; default
    ``<stem>_walk.gif`` beside the result), on the robot of its robot file (``model.params``, any robot
    kind). Every input is checked before any frame is drawn."""
    from gaitopt.io import commit_all, prove_writable, stage

    res: Result = load_result(result_path)
    out = check_options(steps, fps, slowdown, out if out is not None else res.path.with_name(f"{res.stem}_walk.gif"))
    biped = load_model(res)  # the validated robot file, its joint names checked (never model.urdf)
    if not res.t[-1] > res.t[0]:
        raise InputError(f"{res.path}: 'trajectory.t' spans no time (t[0] = t[-1] = {res.t[0]!r})")
    prove_writable(out)
    walk = Walk(res, biped, steps)
    times, slowdown = frame_times(walk, fps, slowdown)
    scene = _Scene(walk, times, slowdown)

    if out.suffix.lower() == ".gif":
        staged = stage(out, lambda f: _render(scene, _gif_writer(fps), f))
    else:
        from matplotlib.animation import FFMpegWriter

        def write_mp4(f):  # ffmpeg writes a named file: a private one, then its bytes into the staged file
            with tempfile.TemporaryDirectory(prefix="gaitopt-mp4-") as d:
                tmp = Path(d) / "walk.mp4"
                _render(scene, FFMpegWriter(fps=fps, codec="h264", bitrate=-1), str(tmp))
                f.write(tmp.read_bytes())

        staged = stage(out, write_mp4)
    return commit_all([staged])[0]
