"""Validation of untrusted JSON: read a file safely, then check each value against what it must be.

A result file is input (to ``plot``, ``animate``, ``solve --guess``, a sweep's resume) and may come from
anyone, so every reader goes through :func:`read_json` (a regular file of bounded size, valid UTF-8
JSON, not absurdly nested) and the checks below, each raising :class:`~gaitopt.errors.InputError` with
one line naming the file and the key: ``results/x.json: 'trajectory.q' has shape (10, 3), expected
(N, 15)``. No other exception escapes (a hypothesis test mutates valid files to prove it).
"""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from gaitopt.errors import InputError

#: the largest result file read (bytes): a result at N = 200 is about 5 MB
MAX_BYTES = 200 * 1024 * 1024
#: the largest magnitude of a stored number (larger ones are corrupt data)
MAX_ABS = 1e12
#: the deepest nesting of arrays and objects read (a result is 6 deep; Python's parser itself fails
#: with a RecursionError near 1000, and a document nested that deep breaks any later save)
MAX_DEPTH = 100
#: integers of more digits than Python converts (its int_max_str_digits, 4300) are read as +-inf, so
#: that the reader's checks name the key instead of the conversion failing (a 5000-digit speed)
MAX_INT_DIGITS = getattr(sys, "get_int_max_str_digits", lambda: 0)() or 4300


def read_json(path, what: str = "result file"):
    """The parsed JSON of ``path``: a regular file (not a FIFO, device or directory: checked before it is
    opened, so nothing hangs), at most MAX_BYTES, UTF-8, nested at most MAX_DEPTH levels; integers of more
    than MAX_INT_DIGITS digits are read as +-inf. Any failure is an InputError of one line."""
    try:
        return _read_json(Path(path), what)
    except InputError as e:
        raise InputError(one_line(str(e))) from None


def _read_json(p: Path, what: str):
    from gaitopt.inputs import check_regular, read_bytes

    try:
        check_regular(p, what)
        if os.stat(p).st_size > MAX_BYTES:
            raise InputError(f"{what} {p} is larger than {_size(MAX_BYTES)}")
        data = read_bytes(p, what, MAX_BYTES + 1)  # regular files only, opened without blocking
        if len(data) > MAX_BYTES:  # grew since the check
            raise InputError(f"{what} {p} is larger than {_size(MAX_BYTES)}")
    except InputError as e:
        if "not found" in str(e):
            raise InputError(f"{what} not found: {p}") from None
        raise
    try:
        doc = json.loads(data.decode("utf-8"), parse_int=_int)
    except UnicodeDecodeError:
        raise InputError(f"{p}: not a UTF-8 text file") from None
    except json.JSONDecodeError as e:
        raise InputError(f"{p}: invalid JSON: {e.msg} (line {e.lineno}, column {e.colno})") from None
    except RecursionError:
        raise InputError(f"{p}: JSON nested too deeply") from None
    except ValueError as e:  # e.g. an integer of more digits than Python converts
        raise InputError(f"{p}: invalid JSON: {' '.join(str(e).split())[:80]}") from None
    except OSError as e:
        raise InputError(f"cannot read {what} {p}: {e.strerror or e}") from None
    if _depth_exceeds(doc, MAX_DEPTH):
        raise InputError(f"{p}: JSON nested too deeply (more than {MAX_DEPTH} levels)")
    return doc


def _int(digits: str):
    return int(digits) if len(digits.lstrip("-")) <= MAX_INT_DIGITS else float(digits)


def _depth_exceeds(doc, limit: int) -> bool:
    """Arrays and objects nested more than ``limit`` deep in ``doc`` (iteratively: no recursion)."""
    stack = [(doc, 1)]
    while stack:
        node, depth = stack.pop()
        children = node.values() if isinstance(node, dict) else node if isinstance(node, list) else ()
        for c in children:
            if isinstance(c, (dict, list)):
                if depth + 1 > limit:
                    return True
                stack.append((c, depth + 1))
    return False


def _size(n: int) -> str:
    return f"{n / 2**20:g} MB" if n >= 2**20 else f"{n} bytes"


def one_line(text: str) -> str:
    """``text`` with every line break and other non-printable character escaped (``\\n``): a message
    that quotes a key or a value from a file stays one line."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


#: the Python types of a JSON number or null (bool, a subclass of int, is not one)
_NUMERIC = (int, float, type(None))


class Reader:
    """Checks of one document, each naming ``where`` (the file) and the dotted key."""

    def __init__(self, where: str):
        self.where = where

    def fail(self, key: str, message: str):
        raise InputError(one_line(f"{self.where}: '{key}' {message}"))

    def obj(self, d, key: str) -> dict:
        if not isinstance(d, dict):
            self.fail(key, f"must be an object, got {type(d).__name__}")
        return d

    def get(self, d: dict, key: str, path: str, default=..., ):
        if not isinstance(d, dict):
            self.fail(path.rpartition(".")[0] or path, "must be an object")
        if key not in d:
            if default is ...:
                raise InputError(f"{self.where}: missing key '{path}'")
            return default
        return d[key]

    def number(self, x, key: str, lo: float = -MAX_ABS, hi: float = MAX_ABS, optional: bool = False) -> float | None:
        if x is None and optional:
            return None
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            self.fail(key, f"must be a number, got {_short(x)}")
        try:
            v = float(x)
        except OverflowError:
            self.fail(key, "is too large")
        if not math.isfinite(v):
            self.fail(key, f"must be finite, got {v!r}")
        if not lo <= v <= hi:
            self.fail(key, f"must be in [{lo:g}, {hi:g}], got {v:g}")
        return v

    def integer(self, x, key: str, lo: int, hi: int) -> int:
        if isinstance(x, bool) or not isinstance(x, int) or not lo <= x <= hi:
            self.fail(key, f"must be an integer {lo} to {hi}, got {_short(x)}")
        return int(x)

    def string(self, x, key: str, choices=None, optional: bool = False) -> str | None:
        if x is None and optional:
            return None
        if not isinstance(x, str):
            self.fail(key, f"must be a string, got {_short(x)}")
        if choices is not None and x not in choices:
            self.fail(key, f"must be one of {', '.join(map(str, choices))}, got {_short(x)}")
        return x

    def strings(self, x, key: str, n: int | None = None) -> tuple[str, ...]:
        if not isinstance(x, list) or not all(isinstance(s, str) for s in x):
            self.fail(key, "must be a list of strings")
        if n is not None and len(x) != n:
            self.fail(key, f"must have {n} entries, got {len(x)}")
        return tuple(x)

    def array(self, x, key: str, shape: tuple, lo: float = -MAX_ABS, hi: float = MAX_ABS,
              allow_nan: bool = False) -> np.ndarray:
        """A numeric array of ``shape`` (None for a free dimension), every value finite within [lo, hi]
        (``allow_nan``: NaN, stored as null, too). Its entries must be JSON numbers: a string "1.0" or a
        boolean is refused, not converted."""
        if not isinstance(x, list):
            self.fail(key, f"must be a numeric array, got {type(x).__name__}")
        bad = _not_number(x, len(shape))
        if bad is not None:
            idx, v = bad
            self.fail(f"{key}[{', '.join(map(str, idx))}]", f"must be a number, got {_short(v)}")
        try:
            a = np.asarray(x, dtype=float)
        except OverflowError:
            self.fail(key, "has a number too large")
        except (TypeError, ValueError):
            self.fail(key, "is not a numeric array")
        if a.dtype == object or a.ndim != len(shape) or any(w is not None and s != w for s, w in zip(a.shape, shape)):
            want = ", ".join("N" if w is None else str(w) for w in shape)
            self.fail(key, f"has shape {a.shape}, expected ({want}{',' if len(shape) == 1 else ''})")
        out = ~((a >= lo) & (a <= hi))  # also NaN
        bad = np.argwhere(out & ~np.isnan(a) if allow_nan else out)
        if len(bad):
            idx = ", ".join(str(int(i)) for i in bad[0])
            v = float(a[tuple(bad[0])])
            what = "not finite" if not math.isfinite(v) else f"outside [{lo:g}, {hi:g}]"
            self.fail(f"{key}[{idx}]", f"is {v!r}: {what}")
        return a


def _not_number(x: list, depth: int):
    """(index, entry) of the first entry ``depth`` levels down the nested lists ``x`` that is neither a
    number nor null (lists shorter or ragged are left to the shape check), or None."""
    if depth == 1 and all(type(v) in _NUMERIC for v in x):
        return None
    if depth == 2 and all(type(v) in _NUMERIC for row in x if type(row) is list for v in row):
        return None
    stack = [((), x, depth)]
    while stack:
        idx, node, d = stack.pop(0)
        for i, v in enumerate(node):
            if d > 1:
                if isinstance(v, list):
                    stack.append(((*idx, i), v, d - 1))
            elif type(v) not in _NUMERIC:
                return (*idx, i), v
    return None


def _short(x) -> str:
    r = repr(x)
    return r if len(r) <= 40 else r[:37] + "..."


def inside(path: Path, root: Path) -> bool:
    """``path`` resolves inside ``root`` (symbolic links followed)."""
    try:
        path.resolve().relative_to(root.resolve())
        return True
    except (ValueError, OSError, RuntimeError):
        return False


__all__ = ["read_json", "Reader", "inside", "one_line", "MAX_BYTES", "MAX_ABS", "MAX_DEPTH"]
