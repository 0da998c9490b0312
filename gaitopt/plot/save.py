"""Shared figure helpers: atomic PNG + PDF output (staged, so that a set of figures is written all or
none) and common decorations."""

from __future__ import annotations

import os
from pathlib import Path

from gaitopt.io import StagedFile, commit_all, discard_all, stage

FORMATS = ("png", "pdf")
DPI = 150
PHASE_STYLE = dict(color="0.35", linestyle=":", linewidth=1.2)
#: shading of the foot-rotation (toe) subphase on time plots
TOE_SPAN_STYLE = dict(color="tab:red", alpha=0.08, linewidth=0)


def new_figure(width: float, height: float):
    """A matplotlib Figure not tied to pyplot (headless; Agg renders PNG, the pdf backend PDF)."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def stage_savefig(fig, path: str | os.PathLike, fmt: str) -> StagedFile:
    """Render ``fig`` in format ``fmt`` to a temporary file beside ``path`` (see
    :func:`gaitopt.io.stage`); nothing appears at ``path`` until the returned file is committed."""
    # no creation date: the same result gives the same PDF bytes
    meta = {"CreationDate": None} if fmt == "pdf" else {}
    return stage(path, lambda f: fig.savefig(f, format=fmt, dpi=DPI, metadata=meta))


def atomic_savefig(fig, path: str | os.PathLike, fmt: str) -> Path:
    """Save ``fig`` to ``path`` in format ``fmt``: temp file in the same directory, then os.replace."""
    return commit_all([stage_savefig(fig, path, fmt)])[0]


def freeze_layout(fig) -> None:
    """Run the figure's layout engine once and keep the result (else every savefig re-runs it: the
    constrained layout of the 14-panel grids costs about 2 s a time)."""
    import matplotlib

    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)
        # None (not "none", which leaves a placeholder engine that still costs savefig a layout pass)
        with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
            fig.set_layout_engine(None)


def stage_figure(fig, out_dir: Path, name: str) -> list[StagedFile]:
    """Render ``out_dir/name.png`` and ``out_dir/name.pdf`` to temporary files (commit them with
    :func:`gaitopt.io.commit_all`); on an error nothing of this figure is left."""
    freeze_layout(fig)
    staged: list[StagedFile] = []
    try:
        for fmt in FORMATS:
            staged.append(stage_savefig(fig, Path(out_dir) / f"{name}.{fmt}", fmt))
    except BaseException:
        discard_all(staged)
        raise
    return staged


def save_figure(fig, out_dir: Path, name: str) -> list[Path]:
    """Write ``out_dir/name.png`` and ``out_dir/name.pdf`` (both or neither); return their paths."""
    return commit_all(stage_figure(fig, out_dir, name))


def mark_phases(ax, boundaries, label: bool = False, toe_spans=()) -> None:
    """Vertical line(s) at the flat -> toe switching time(s), and the toe subphase(s) ``toe_spans``
    ((start, end) in the axis' time unit) shaded."""
    for i, tb in enumerate(boundaries):
        ax.axvline(tb, **PHASE_STYLE, label="flat \u2192 toe" if label and i == 0 else None)
    for i, (a, b) in enumerate(toe_spans):
        ax.axvspan(a, b, **TOE_SPAN_STYLE, label="toe subphase" if label and i == 0 else None)
