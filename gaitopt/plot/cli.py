"""``gaitopt plot RESULT.json [RESULT.json ...] [--out DIR]``: the paper's Figs. 4-8 of a saved result,
as PNG and PDF, or Figs. 7 and 8 of several results overlaid; ``gaitopt animate RESULT.json``: a 3-D
animation of the walk (GIF, or MP4 with ffmpeg).

This module stays cheap to import; matplotlib and pinocchio are imported by the handlers.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from gaitopt.errors import InputError

#: figure kind -> (module, function); files are ``<stem>_<kind>.png`` and ``.pdf``
FIGURES = {
    "stick": ("gaitopt.plot.stick", "plot_stick"),
    "grf": ("gaitopt.plot.forces", "plot_forces"),
    "zmp": ("gaitopt.plot.zmp", "plot_zmp"),
    "torques": ("gaitopt.plot.joints", "plot_torques"),
    "angles": ("gaitopt.plot.joints", "plot_angles"),
}
#: figures of several results overlaid: kind -> (module, function(results, models)); files are
#: ``<stem 1>_vs_<stem 2>[_vs_...]_<kind>.png`` and ``.pdf``
COMPARE_FIGURES = {
    "torques": ("gaitopt.plot.compare", "plot_torques_compare"),
    "angles": ("gaitopt.plot.compare", "plot_angles_compare"),
}


def add_parser(subparsers) -> None:
    """Register ``gaitopt plot``."""
    p = subparsers.add_parser(
        "plot", help="draw the figures of a result file, or overlay several (PNG + PDF)",
        description="Draw the stick diagram, ground reaction force, ZMP, joint torques and joint angles "
                    "of a result file written by `gaitopt solve` (no re-solve): "
                    "<stem>_{" + ",".join(FIGURES) + "}.png and .pdf. With several files, overlay their "
                    "joint torques and angles against the normalised step time (the paper's Figs. 7 and "
                    "8): <stem1>_vs_<stem2>_{" + ",".join(COMPARE_FIGURES) + "}.png and .pdf.")
    p.add_argument("path", metavar="PATH", nargs="+", help="result JSON file(s)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="output directory, created if missing (default: the directory of the first PATH)")
    p.set_defaults(handler=_run_plot)


def add_animate_parser(subparsers) -> None:
    """Register ``gaitopt animate``."""
    p = subparsers.add_parser(
        "animate", help="3-D animation of several steps of a result (GIF, or MP4 with ffmpeg)",
        description="Animate a stick figure of the robot walking several steps of a result file: the "
                    "steps chained by the relabeling (each the mirror image of the last), a fixed camera, "
                    "the ground with every footprint; the stance leg blue, the swing leg orange.")
    p.add_argument("path", metavar="PATH", help="result JSON file")
    p.add_argument("--steps", type=int, default=4, help="number of steps (default: 4)")
    p.add_argument("--out", metavar="FILE", default=None,
                   help="output .gif or .mp4 (MP4 needs ffmpeg; default: <stem>_walk.gif beside PATH)")
    p.add_argument("--fps", type=float, default=20.0, help="frames per second of playback (default: 20)")
    p.add_argument("--slowdown", type=float, default=None,
                   help="playback this many times slower than real time (default: one step in 2 s)")
    p.set_defaults(handler=_run_animate)


def _run_animate(args: argparse.Namespace) -> int:
    from gaitopt.inputs import check_regular
    from gaitopt.plot.animate import make_animation

    check_regular(args.path, "result file", missing_ok=True)  # before it is opened: a FIFO would hang the read
    print(make_animation(args.path, args.out, steps=args.steps, fps=args.fps, slowdown=args.slowdown))
    return 0


def make_figures(result_path: str | Path, out_dir: str | Path | None = None) -> list[Path]:
    """Load ``result_path``, draw every figure and write it to ``out_dir``; return the written paths.

    All input is validated (result file: every array's shape and finiteness; its robot file, inside
    ``problems/``, and its joint names; the output directory, by creating a file in it) before anything is drawn, and the figures are written all or
    none: each is rendered to a temporary file, and they are renamed together at the end (an error or
    an interrupt before that leaves no new figure, and no temporary file).
    """
    res, model = _load(result_path)
    return _write_figures(out_dir, res.path.parent, res.stem, FIGURES, (res, model))


def make_comparison(result_paths, out_dir: str | Path | None = None) -> list[Path]:
    """Overlay the joint torques and angles of several results (:data:`COMPARE_FIGURES`), written to
    ``out_dir`` (default: the directory of the first) all or none, after validating every file as
    :func:`make_figures` does."""
    loaded = [_load(p) for p in result_paths]
    results, models = [r for r, _ in loaded], [m for _, m in loaded]
    stem = "_vs_".join(r.stem for r in results)
    return _write_figures(out_dir, results[0].path.parent, stem, COMPARE_FIGURES, (results, models))


def _load(result_path):
    """The figures' view of a result file and the drawing model of its robot (the validated robot file
    ``model.params``, its joint names checked; ``model.urdf`` is never opened)."""
    from gaitopt.inputs import check_regular
    from gaitopt.plot.kinematics import load_plot_model
    from gaitopt.plot.result import load_result

    check_regular(result_path, "result file", missing_ok=True)  # before it is opened: a FIFO would hang the read
    res = load_result(result_path)
    return res, load_plot_model(res)


def _write_figures(out_dir, default_dir: Path, stem: str, figures: dict, args: tuple) -> list[Path]:
    """Draw each of ``figures`` with ``args`` into ``<out>/<stem>_<kind>.png|pdf``, all or none."""
    import importlib

    from gaitopt.io import check_writable, commit_all, discard_all, prove_writable
    from gaitopt.plot.save import FORMATS, stage_figure

    if out_dir is not None and not str(out_dir).strip():  # Path("") would be the current directory
        raise InputError(f"output directory is empty: {str(out_dir)!r}")
    out = Path(out_dir) if out_dir is not None else default_dir
    created = _make_dir(out)

    # all or none: render every figure to temporary files, then rename them all together
    staged = []
    try:
        names = [f"{stem}_{kind}.{fmt}" for kind in figures for fmt in FORMATS]
        for name in names:  # every name fits the file system (the renames at the end cannot fail on it)
            check_writable(out / name)
        prove_writable(out / names[0])
        for kind, (module, func) in figures.items():
            fig = getattr(importlib.import_module(module), func)(*args)
            staged += stage_figure(fig, out, f"{stem}_{kind}")
    except BaseException:
        discard_all(staged)
        _remove_dirs(created)
        raise
    return commit_all(staged)


def _shown(path: Path) -> str:
    text = str(path)
    return text if len(text) <= 120 else f"{text[:60]}...{text[-40:]} ({len(text)} characters)"


def _make_dir(out: Path) -> list[Path]:
    """Create the output directory ``out`` and its missing parents; return those it created, deepest
    first. InputError (one line) if it cannot be: a path component or the whole path too long for the
    file system (ENAMETOOLONG), an existing file in the way, no permission; nothing is left created."""
    created: list[Path] = []
    try:
        if out.exists() and not out.is_dir():
            raise InputError(f"output path is not a directory: {_shown(out)}")
        created = [d for d in (out, *out.parents) if not d.exists()]  # deepest first
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        _remove_dirs(created)
        raise InputError(f"cannot create output directory {_shown(out)}: {e.strerror or e}") from None
    return created


def _remove_dirs(created: list[Path]) -> None:
    """Remove the directories this command made (deepest first), as long as they are empty."""
    for d in created:
        try:
            d.rmdir()
        except FileNotFoundError:
            continue
        except OSError:
            break


def _run_plot(args: argparse.Namespace) -> int:
    paths = args.path
    written = make_figures(paths[0], args.out) if len(paths) == 1 else make_comparison(paths, args.out)
    for p in written:
        print(p)
    return 0
