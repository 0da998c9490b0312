"""Crash-safe output: write to a temporary file in the target's directory, then rename it over the target.

Guarantees (the README's "Result files"):

* a reader sees the old file or the complete new one, never a partial file (``os.replace`` is atomic
  within a directory; the data is fsync-ed before the rename);
* no temporary file outlives its write: it is removed on every failure, including an interrupt
  (:mod:`gaitopt.interrupt`), and one left by a process that was killed (SIGKILL, power loss) is removed
  by the next write into the same directory. Temporary files are named ``.<target>.<pid>.<random>.tmp``
  (dot files: listings of results ignore them); one is stale when process ``<pid>`` no longer exists
  on this machine, or it is older than :data:`STALE_AGE_S` (whatever its name's pid);
* a group of files (the figures of a result) can be written all or none: :func:`stage` each, then
  :func:`commit_all`.

Bad paths raise :class:`gaitopt.errors.InputError` with a one-line message naming the path.
"""

from __future__ import annotations

import enum
import json
import math
import os
import re
import tempfile
import time
from pathlib import Path
from typing import Any, BinaryIO, Callable

import numpy as np

from gaitopt import interrupt
from gaitopt.errors import InputError

#: a temporary file older than this (s) is stale whatever its pid (no write takes that long)
STALE_AGE_S = 24 * 3600.0
_MAX_TMP_STEM = 100  #: characters of the target's name kept in a temporary file's name
#: ``.<target>.<pid>.<8 random characters of tempfile.mkstemp>.tmp``
_TMP = re.compile(r"^\..+\.(?P<pid>\d+)\.[a-z0-9_]{8}\.tmp$")
_LEGACY_TMP = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp$")  #: before the pid was in the name
_LEGACY_AGE_S = 3600.0


def check_writable(path: str | os.PathLike) -> Path:
    """Check that ``path`` names a file that can be written (a non-empty file name in an existing,
    writable directory; not a directory, nor an existing non-regular file such as /dev/null).

    Returns ``path`` as a :class:`~pathlib.Path`; raises :class:`InputError` with a one-line message
    naming the path otherwise. Cheap (no file is created): see :func:`prove_writable`.
    """
    raw = os.fspath(path)
    if not isinstance(raw, str) or not raw.strip():
        raise InputError(f"output path is empty: {raw!r}")
    if "\0" in raw:
        raise InputError(f"output path contains a NUL character: {raw!r}")
    if raw.endswith(("/", os.sep)) or Path(raw).name in ("", ".", ".."):
        raise InputError(f"output path names a directory, not a file: {raw}")
    p = Path(raw)
    d = p.parent
    try:
        _check_path(p, d)
    except OSError as e:  # e.g. a directory name too long, a loop of symbolic links
        raise InputError(f"cannot use output path {p}: {e.strerror or e}") from None
    return p


def _check_path(p: Path, d: Path) -> None:
    if not d.is_dir():
        raise InputError(f"output directory does not exist: {d} (for {p})")
    try:
        name_max = os.pathconf(d, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    if len(os.fsencode(p.name)) > name_max:
        raise InputError(f"output file name is longer than {name_max} bytes: {p.name[:40]}...")
    if p.is_dir():
        raise InputError(f"output path is a directory: {p}")
    if p.exists() and not p.is_file():
        raise InputError(f"output path exists and is not a regular file: {p}")
    if not os.access(d, os.W_OK | os.X_OK):
        raise InputError(f"output directory is not writable: {d} (for {p})")


def prove_writable(path: str | os.PathLike) -> Path:
    """:func:`check_writable`, then prove it: create and remove a temporary file beside ``path``.

    Call this before a long computation so that a bad output path fails at once (``os.access`` can
    say yes where creating a file fails, e.g. in /proc, on a read-only mount, or when full)."""
    p = check_writable(path)
    fd, tmp = _mkstemp(p)
    os.close(fd)
    _unlink(tmp)
    return p


def _mkstemp(p: Path) -> tuple[int, str]:
    try:
        return tempfile.mkstemp(dir=p.parent, prefix=f".{p.name[:_MAX_TMP_STEM]}.{os.getpid()}.", suffix=".tmp")
    except OSError as exc:
        raise InputError(f"cannot create a file in {p.parent}: {exc.strerror or exc}") from None


def _unlink(tmp) -> None:
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return pid > 0  # another user's process (or a pid we cannot test): keep its file
    return True


def is_stale(path: str | os.PathLike, now: float | None = None) -> bool:
    """Whether ``path`` is a temporary file of this module left behind by a write that died."""
    p = Path(path)
    m = _TMP.match(p.name)
    legacy = m is None and _LEGACY_TMP.match(p.name) is not None
    if m is None and not legacy:
        return False
    try:
        age = (time.time() if now is None else now) - p.lstat().st_mtime
    except OSError:
        return False
    if legacy:
        return age > _LEGACY_AGE_S
    return age > STALE_AGE_S or not _alive(int(m["pid"]))


def clean_stale(directory: str | os.PathLike) -> list[Path]:
    """Remove the stale temporary files (:func:`is_stale`) in ``directory``; return them. Errors
    (a file removed meanwhile, no permission) are ignored."""
    removed = []
    try:
        names = [n for n in os.listdir(directory) if n.startswith(".") and n.endswith(".tmp")]
    except OSError:
        return removed
    for n in names:
        f = Path(directory) / n
        if is_stale(f):
            try:
                f.unlink()
                removed.append(f)
            except OSError:
                pass
    return removed


class StagedFile:
    """A complete temporary file beside its target (fsync-ed, with the target's permissions), waiting
    for :meth:`commit` (rename over the target) or :meth:`discard`."""

    def __init__(self, target: Path, tmp: Path) -> None:
        self.target, self.tmp, self.done = target, tmp, False

    def commit(self) -> Path:
        os.replace(self.tmp, self.target)
        self.done = True
        return self.target

    def discard(self) -> None:
        if not self.done:
            _unlink(self.tmp)
            self.done = True


def stage(path: str | os.PathLike, write: Callable[[BinaryIO], None]) -> StagedFile:
    """Write a temporary file beside ``path`` with ``write(binary_file)``; nothing is visible at
    ``path`` until :meth:`StagedFile.commit`. On any error (or interrupt) the temporary file is removed
    and the exception re-raised. Stale temporary files in the directory are removed first."""
    p = check_writable(path)
    clean_stale(p.parent)
    fd, tmp = _mkstemp(p)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600
    except BaseException:
        with interrupt.deferred():  # a second signal must not stop the clean-up
            _unlink(tmp)
        raise
    return StagedFile(p, Path(tmp))


def commit_all(staged: list[StagedFile]) -> list[Path]:
    """Rename every staged file over its target, without letting a signal stop the renames halfway
    (it is raised after them); on an error, discard the files not yet renamed and re-raise."""
    try:
        with interrupt.deferred():
            return [s.commit() for s in staged]
    finally:
        with interrupt.deferred():
            for s in staged:
                s.discard()


def discard_all(staged: list[StagedFile]) -> None:
    """Remove every staged file not yet committed (safe against a second signal)."""
    with interrupt.deferred():
        for s in staged:
            s.discard()


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Atomically write ``data`` to ``path``; return the path."""
    return commit_all([stage(path, lambda f: f.write(data))])[0]


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path``; return the path.

    Readers see either the old file or the complete new one, never a partial file; on any error the
    temporary file is removed and the exception re-raised.
    """
    p = check_writable(path)
    return atomic_write_bytes(p, text.encode("utf-8"))


def to_jsonable(obj: Any) -> Any:
    """Recursively convert numpy arrays/scalars, tuples, enums and paths to JSON types; a non-finite
    float (NaN, +-inf) becomes null, so that the file is standard JSON."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist()) if obj.dtype.kind == "f" and not np.all(np.isfinite(obj)) else obj.tolist()
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, enum.Enum):
        return to_jsonable(obj.value)
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


def atomic_write_json(path: str | os.PathLike, obj: Any) -> Path:
    """Atomically write ``obj`` as standard JSON (full float precision, indent=1; NaN and infinities as
    null)."""
    p = check_writable(path)
    text = json.dumps(to_jsonable(obj), indent=1, allow_nan=False) + "\n"
    return atomic_write_text(p, text)
