"""Shared figure helpers: atomic PNG + PDF output and common decorations."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from gaitopt.errors import InputError
from gaitopt.io import check_writable

FORMATS = ("png", "pdf")
DPI = 150
PHASE_STYLE = dict(color="0.35", linestyle=":", linewidth=1.2)


def new_figure(width: float, height: float):
    """A matplotlib Figure not tied to pyplot (headless; Agg renders PNG, the pdf backend PDF)."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def atomic_savefig(fig, path: str | os.PathLike, fmt: str) -> Path:
    """Save ``fig`` to ``path`` in format ``fmt``: temp file in the same directory, then os.replace."""
    p = check_writable(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as exc:
        raise InputError(f"cannot write to {p.parent}: {exc.strerror}") from exc
    try:
        with os.fdopen(fd, "wb") as f:
            # no creation date: the same result gives the same PDF bytes
            meta = {"CreationDate": None} if fmt == "pdf" else {}
            fig.savefig(f, format=fmt, dpi=DPI, metadata=meta)
            f.flush()
            os.fsync(f.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return p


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


def save_figure(fig, out_dir: Path, name: str) -> list[Path]:
    """Write ``out_dir/name.png`` and ``out_dir/name.pdf``; return their paths."""
    freeze_layout(fig)
    return [atomic_savefig(fig, Path(out_dir) / f"{name}.{fmt}", fmt) for fmt in FORMATS]


def mark_phases(ax, boundaries, label: bool = False) -> None:
    """Vertical line(s) at the flat -> toe switching time(s)."""
    for i, tb in enumerate(boundaries):
        ax.axvline(tb, **PHASE_STYLE, label="flat \u2192 toe" if label and i == 0 else None)
