"""Input files: regular files only, of bounded size, opened without blocking.

A FIFO, a device or a directory given where a file is expected must not hang the command or end it in a
traceback: ``open()`` of a FIFO waits for a writer, ``/dev/zero`` never ends, ``/dev/stdin`` waits for
the terminal. So every input file that gaitopt opens itself goes through :func:`read_bytes` (or
:func:`read_text`): the path is refused unless ``stat`` says it is a regular file, then opened with
``O_NONBLOCK`` (which cannot block, even if the path was replaced by a FIFO meanwhile) and checked again
on the open descriptor, and at most ``max_bytes`` are read. :func:`check_regular` is the check alone,
for a file that another library opens (a result file read by :mod:`gaitopt.solve.warm`).

Errors are :class:`gaitopt.errors.InputError` with one line naming the file and what it is.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from gaitopt.errors import InputError

#: the largest input file read (bytes): a result file at the largest mesh (200 intervals) is a few MB
MAX_INPUT_BYTES = 64 * 2**20

_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def _shown(path) -> str:
    text = os.fsdecode(os.fspath(path))
    return text if len(text) <= 200 else text[:100] + "..." + text[-60:]


def check_regular(path, what: str = "input file", missing_ok: bool = False) -> Path:
    """``path`` as a Path if it names an existing regular file (symbolic links followed); InputError with
    one line naming ``what`` and the path otherwise. Opens nothing. ``missing_ok``: a path that does not
    exist passes (its reader says so in its own words)."""
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        if missing_ok:
            return p
        raise InputError(f"cannot read {what} {_shown(p)}: not found") from None
    except (OSError, ValueError) as e:  # too long, a loop of links, a NUL character, no permission
        raise InputError(f"cannot use {what} {_shown(p)}: {getattr(e, 'strerror', None) or e}") from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{what} {_shown(p)} is {_kind(st.st_mode)}, not a regular file")
    return p


def read_bytes(path, what: str = "input file", max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The content of the regular file ``path`` (see the module docstring); InputError (one line) if it
    is not a regular file, cannot be read, or is longer than ``max_bytes``."""
    p = check_regular(path, what)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(p, flags)
    except OSError as e:
        raise InputError(f"cannot read {what} {_shown(p)}: {e.strerror or e}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):  # replaced since the check
            raise InputError(f"{what} {_shown(p)} is {_kind(st.st_mode)}, not a regular file")
        if st.st_size > max_bytes:
            raise InputError(f"{what} {_shown(p)} is {st.st_size} bytes, more than the {max_bytes} expected")
        chunks, size = [], 0
        while True:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > max_bytes:  # it grew while being read
                raise InputError(f"{what} {_shown(p)} is more than the {max_bytes} bytes expected")
        return b"".join(chunks)
    except OSError as e:
        raise InputError(f"cannot read {what} {_shown(p)}: {e.strerror or e}") from None
    finally:
        os.close(fd)


def read_text(path, what: str = "input file", max_bytes: int = MAX_INPUT_BYTES) -> str:
    """:func:`read_bytes` decoded as UTF-8 (InputError naming the first bad byte's offset otherwise)."""
    data = read_bytes(path, what, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"{what} {_shown(path)}: not a UTF-8 text file (byte 0x{data[e.start]:02x} at offset "
                         f"{e.start})") from None


__all__ = ["MAX_INPUT_BYTES", "check_regular", "read_bytes", "read_text"]
