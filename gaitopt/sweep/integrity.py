"""A sweep store's integrity, checked whenever it is opened: every row of ``sweep.csv`` parses, and its
point file exists and matches it.

A store can be damaged by hand edits, a full disk, a copy cut short or another tool: bytes that are
not UTF-8, a speed "fast", a row cut short, a point file truncated or deleted, a ``sweep.json`` that
is not JSON. :func:`scan` reads the whole store and sorts what it finds:

* **damage of the store itself** raises :class:`~gaitopt.errors.InputError` (one line, naming the
  file): the CSV or ``sweep.json`` is not a regular file or too large, the CSV's header is not the
  sweep's columns, ``sweep.json`` is not a JSON object;
* **a damaged row** is returned as a :class:`Damage` (its line in the CSV and what is wrong), apart
  from the valid rows. A row is valid when it has exactly the sweep's columns, every value is UTF-8
  text, its gait is a sweep gait, its speed a walking speed, its kind and status known, every number
  column empty or a finite number (iterations and nodes integers), its ``json`` exactly
  ``points/<gait>_<speed>.json`` (the point file is always found from the gait and the speed, never
  from a path in the file), no earlier row has its (gait, speed), and its point file is a regular
  JSON file whose object has the row's gait (``sweep.gait``), speed, status and cost.

What is done with a damaged row is the caller's (:class:`gaitopt.sweep.store.SweepStore`): the sweep
drops it and re-solves its point; ``gaitopt report`` and ``plot-sweep`` refuse the store, naming the row.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

from gaitopt.errors import InputError
from gaitopt.inputs import read_bytes
from gaitopt.solve.cli import MAX_SPEED, MIN_SPEED
from gaitopt.sweep.layout import COLUMNS, point_name, speed_key
from gaitopt.sweep.tasks import GAIT_VARIANTS

#: the statuses a point can have (gaitopt.solve.pipeline's, and "error" for a start that raised)
STATUSES = ("optimal", "not_converged", "verification_failed", "error")
KINDS = ("grid", "bisection")
#: columns holding a number (or nothing); of them, INTEGER_COLUMNS hold integers
NUMBER_COLUMNS = ("cost", "step_length", "step_width", "T_flat", "T_toe", "toe_angle_deg", "twist_deg",
                  "vertical_impulse_share", "max_violation", "iterations", "wall_time_s", "nodes")
INTEGER_COLUMNS = ("iterations", "nodes")
#: largest sweep.csv read (bytes): 1000 speeds x 3 gaits, plus bisections, at under 1 kB a row
MAX_CSV_BYTES = 16 * 2**20
MAX_MANIFEST_BYTES = 2**20


@dataclass(frozen=True)
class Damage:
    """A damaged row: its ``line`` in the CSV (the header is line 1), what it claims to be (``gait``,
    ``speed`` as written; empty if unreadable) and ``reason``."""

    line: int
    gait: str
    speed: str
    reason: str

    def message(self, csv_path) -> str:
        """One line: the CSV, the line, the row's gait and speed as written, what is wrong."""
        what = f" ({_clip(self.gait)} at {_clip(self.speed)} m/s)" if self.gait and self.speed else ""
        return f"{csv_path} line {self.line}{what}: {self.reason}"


@dataclass
class Scan:
    rows: list[dict]  #: the valid rows, in the file's order
    damaged: list[Damage]


def _clip(text: str, n: int = 40) -> str:
    text = str(text).encode("utf-8", "backslashreplace").decode("ascii", "backslashreplace")
    return text if len(text) <= n else text[: n - 3] + "..."


def read_manifest(path: Path) -> dict:
    """The settings in ``sweep.json``; InputError (one line) if it is not a JSON object."""
    data = read_bytes(path, "sweep settings", MAX_MANIFEST_BYTES)
    try:
        doc = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as e:
        why = f"{type(e).__name__}: {_clip(e, 60)}"
        raise InputError(f"{path} is damaged ({why}): the sweep's settings are unknown; restore it or use another "
                         "--out") from None
    if not isinstance(doc, dict):
        raise InputError(f"{path} is damaged (not a JSON object): restore it or use another --out")
    return doc


def _number(text: str, integer: bool) -> float:
    if integer:
        if not text.isascii() or not text.isdigit() or len(text) > 12:
            raise ValueError
        return int(text)
    if len(text) > 40:
        raise ValueError
    x = float(text)
    if not math.isfinite(x):
        raise ValueError
    return x


def check_row(row: dict, columns: list[str]) -> str | None:
    """Why the CSV row ``row`` (of :func:`read_rows`; ``columns``: the CSV's header) is not a valid row, or None."""
    if None in row:
        return "more values than the header's columns"
    if any(v is None for v in row.values()):
        return "fewer values than the header's columns (cut short?)"
    for k in columns:
        if any(0xDC80 <= ord(c) <= 0xDCFF for c in row[k]):
            return f"column {k} is not UTF-8 text"
    if row["gait"] not in GAIT_VARIANTS:
        return f"unknown gait {_clip(row['gait'])!r}"
    try:
        speed = float(row["speed"]) if len(row["speed"]) <= 40 else math.nan
    except ValueError:
        speed = math.nan
    if not (math.isfinite(speed) and MIN_SPEED <= speed <= MAX_SPEED):
        return f"speed {_clip(row['speed'])!r} is not a walking speed in m/s"
    if row["kind"] not in KINDS:
        return f"kind {_clip(row['kind'])!r} is not one of {', '.join(KINDS)}"
    if row["status"] not in STATUSES:
        return f"status {_clip(row['status'])!r} is not one of {', '.join(STATUSES)}"
    for k in NUMBER_COLUMNS:
        if row[k] != "":
            try:
                _number(row[k], k in INTEGER_COLUMNS)
            except ValueError:
                return f"column {k} = {_clip(row[k])!r} is not a finite number"
    if row["nodes"] == "":
        return "column nodes is empty"
    if row["status"] == "optimal" and row["cost"] == "":
        return "an optimal point without a cost"
    if row["json"] != point_name(row["gait"], speed):
        return f"column json = {_clip(row['json'])!r}, not {point_name(row['gait'], speed)}"
    return None


def check_point(out: Path, row: dict) -> str | None:
    """Why the point file of the valid row ``row`` does not match it, or None. A point with a result is
    read as a :class:`~gaitopt.result.file.ResultFile` (fully validated); an error point is a record of
    the point (gait, speed, status, the starts' errors)."""
    from gaitopt.result import ResultFile
    from gaitopt.result.schema import read_json

    rel = point_name(row["gait"], float(row["speed"]))
    path = out / rel
    try:
        if row["status"] == "error":
            doc = read_json(path, "point file")
            if not isinstance(doc, dict) or not isinstance(doc.get("sweep"), dict):
                return f"{rel} is not a sweep point (no sweep object)"
            gait, speed, status, cost = doc["sweep"].get("gait"), doc.get("speed"), doc.get("status"), None
            if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not abs(speed) <= 1e6:
                return f"{rel} has speed {_clip(speed)!r}, the row {row['speed']}"
        else:
            rf = ResultFile.load(path)
            if rf.sweep is None:
                return f"{rel} is not a sweep point (no sweep object)"
            gait, speed, status, cost = rf.sweep.get("gait"), rf.speed, rf.status.value, rf.cost
    except InputError as e:
        return str(e)
    if gait != row["gait"]:
        return f"{rel} is of gait {_clip(gait)!r}, the row of {row['gait']}"
    if speed_key(speed) != speed_key(float(row["speed"])):
        return f"{rel} has speed {_clip(speed)!r}, the row {row['speed']}"
    if status != row["status"]:
        return f"{rel} has status {_clip(status)!r}, the row {row['status']}"
    written = "" if cost is None or not math.isfinite(cost) else repr(float(cost))
    if (written == "") != (row["cost"] == "") or (written and float(written) != float(row["cost"])):
        return f"{rel} has cost {written or 'none'}, the row {row['cost'] or 'none'}"
    return None


def read_rows(csv_path: Path, columns: list[str]) -> tuple[list[str], list[tuple[int, dict | str]]]:
    """The header and (line, row) of every non-blank line of the CSV: a row is a dict (the header's
    columns; None for a missing value, key None for extra values), or a string saying why the line is
    not CSV. The store writes one row per line (no value holds a line break:
    :func:`gaitopt.sweep.store.row_of`), so one damaged line damages one row. Bytes that are not UTF-8
    are kept as surrogates (their row is damaged, the others are read). InputError if the file is not a
    sweep CSV."""
    data = read_bytes(csv_path, "sweep CSV", MAX_CSV_BYTES)
    lines = data.decode("utf-8", "surrogateescape").split("\n")
    try:
        header = next(csv.reader([lines[0]]))
    except csv.Error:
        header = []
    missing = [c for c in columns if c not in header]
    if missing or len(header) != len(set(header)):
        shown = ", ".join(missing) if missing else "a column twice"
        raise InputError(f"{csv_path} is not a sweep CSV (header: missing {_clip(shown, 80)}); restore it or use "
                         "another --out")
    out: list[tuple[int, dict | str]] = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        try:
            values = next(csv.reader([line]))
        except csv.Error as e:
            out.append((number, f"not a CSV row ({_clip(e, 60)})"))
            continue
        row = dict(zip(header, values + [None] * (len(header) - len(values))))
        if len(values) > len(header):
            row[None] = values[len(header):]
        out.append((number, row))
    return header, out


def scan(out, csv_path=None) -> Scan:
    """Check the store in directory ``out`` (its CSV ``csv_path``, default ``out/sweep.csv``); see the
    module docstring."""
    out = Path(out)
    csv_path = Path(csv_path) if csv_path is not None else out / "sweep.csv"
    header, lines = read_rows(csv_path, COLUMNS)
    rows, damaged, seen = [], [], set()
    for line, row in lines:
        if isinstance(row, str):
            damaged.append(Damage(line, "", "", row))
            continue
        reason = check_row(row, header)
        key = None
        if reason is None:
            key = (row["gait"], speed_key(float(row["speed"])))
            reason = "a second row of this gait and speed" if key in seen else check_point(out, row)
        if reason is None:
            seen.add(key)
            rows.append(row)
        else:
            gait, speed = row.get("gait"), row.get("speed")
            damaged.append(Damage(line, gait if isinstance(gait, str) else "", speed if isinstance(speed, str) else "",
                                  reason))
    return Scan(rows, damaged)


__all__ = ["Damage", "Scan", "STATUSES", "scan", "check_row", "check_point", "read_manifest"]
