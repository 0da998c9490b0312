"""``gaitopt plot RESULT.json [--out DIR]``: the paper's Figs. 4-8 of a saved result, as PNG and PDF.

This module stays cheap to import; matplotlib and pinocchio are imported by the handler.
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


def add_parser(subparsers) -> None:
    """Register ``gaitopt plot``."""
    p = subparsers.add_parser(
        "plot", help="draw the figures of a result file (PNG + PDF)",
        description="Draw the stick diagram, ground reaction force, ZMP, joint torques and joint angles "
                    "of a result file written by `gaitopt solve` (no re-solve). Writes "
                    "<stem>_{" + ",".join(FIGURES) + "}.png and .pdf.")
    p.add_argument("path", metavar="PATH", help="result JSON file")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="output directory, created if missing (default: the directory of PATH)")
    p.set_defaults(handler=_run_plot)


def make_figures(result_path: str | Path, out_dir: str | Path | None = None) -> list[Path]:
    """Load ``result_path``, draw every figure and write it to ``out_dir``; return the written paths.

    All input is validated (result file: every array's shape and finiteness; URDF; the output
    directory, by creating a file in it) before anything is drawn, and the figures are written all or
    none: each is rendered to a temporary file, and they are renamed together at the end (an error or
    an interrupt before that leaves no new figure, and no temporary file).
    """
    import importlib

    from gaitopt.io import commit_all, discard_all, prove_writable
    from gaitopt.plot.kinematics import load_plot_model
    from gaitopt.plot.result import load_result
    from gaitopt.plot.save import stage_figure

    res = load_result(result_path)
    model = load_plot_model(res.urdf)
    if res.joint_names is not None and tuple(res.joint_names) != model.joint_names:
        raise InputError(f"{res.path}: model.joint_names do not match the joints of {model.urdf}")
    if out_dir is not None and not str(out_dir).strip():  # Path("") would be the current directory
        raise InputError(f"output directory is empty: {str(out_dir)!r}")
    out = Path(out_dir) if out_dir is not None else res.path.parent
    if out.exists() and not out.is_dir():
        raise InputError(f"output path is not a directory: {out}")
    created = [d for d in (out, *out.parents) if not d.exists()]  # deepest first
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create output directory {out}: {e.strerror}") from None

    # all or none: render every figure to temporary files, then rename them all together
    staged = []
    try:
        prove_writable(out / f"{res.stem}_{next(iter(FIGURES))}.png")
        for kind, (module, func) in FIGURES.items():
            fig = getattr(importlib.import_module(module), func)(res, model)
            staged += stage_figure(fig, out, f"{res.stem}_{kind}")
    except BaseException:
        discard_all(staged)
        for d in created:  # the directories this call made, if still empty
            try:
                d.rmdir()
            except OSError:
                break
        raise
    return commit_all(staged)


def _run_plot(args: argparse.Namespace) -> int:
    for p in make_figures(args.path, args.out):
        print(p)
    return 0
