"""Crash-safe output: write to a temp file in the target directory, then rename."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from gaitopt.errors import InputError


def check_writable(path: str | os.PathLike) -> Path:
    """Check that ``path`` can be written (its directory exists and is writable).

    Call this before a long solve so a bad output path fails immediately.
    Returns ``path`` as a :class:`~pathlib.Path`; raises :class:`InputError`
    with a one-line message naming the path otherwise.
    """
    p = Path(path)
    d = p.parent
    if not d.is_dir():
        raise InputError(f"output directory does not exist: {d} (for {p})")
    if p.is_dir():
        raise InputError(f"output path is a directory: {p}")
    if not os.access(d, os.W_OK | os.X_OK):
        raise InputError(f"output directory is not writable: {d} (for {p})")
    return p


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path``; return the path.

    Readers see either the old file or the complete new one, never a partial
    file; on any error the temp file is removed and the exception re-raised.
    """
    p = check_writable(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    except OSError as exc:
        raise InputError(f"cannot write to {p.parent}: {exc.strerror}") from exc
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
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


def to_jsonable(obj: Any) -> Any:
    """Recursively convert numpy arrays/scalars, tuples and paths to JSON types."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


def atomic_write_json(path: str | os.PathLike, obj: Any) -> Path:
    """Atomically write ``obj`` as JSON (full float precision, indent=1)."""
    p = check_writable(path)
    text = json.dumps(to_jsonable(obj), indent=1) + "\n"
    return atomic_write_text(p, text)
