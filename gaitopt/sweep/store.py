"""The sweep's tidy CSV (one row per (gait, speed)) and each point's JSON beside it, crash-safe.

Layout of a sweep directory ``OUT``::

    OUT/sweep.csv            one row per point, sorted by (gait, speed), columns COLUMNS
    OUT/sweep.json           the settings of the sweep (nodes, starts, robot, options, seeds, ...):
                             a rerun must have the same, except that it may add gaits with seeds
    OUT/points/<gait>_<speed>.json   the kept start's result (``gaitopt solve``'s format) + "sweep"
    OUT/sweep.lock           the writer's lock (:mod:`gaitopt.sweep.lock`): one sweep writes at a time

A point is written when it finishes: its JSON first, then the whole CSV, each atomically (temp file +
rename, :mod:`gaitopt.io`), so a kill at any moment leaves either the old CSV or the new one, and every
row's JSON exists. A rerun takes the lock, reads the CSV, skips the points it has and merges the new
rows in. Every opening checks the whole store (:mod:`gaitopt.sweep.integrity`): the sweep drops a
damaged row and solves its point again; the readers (:func:`read_csv`) refuse a damaged store.

Columns (units): speed m/s; cost N^2.m.s (the verification's); step_length, step_width m; T_flat,
T_toe s; toe_angle_deg, twist_deg deg; vertical_impulse_share I_z / (m g T); max_violation scaled;
iterations (Ipopt, all stages of the kept start); wall_time_s (all starts of the point, s); start (the
kept start's label); kind ("grid" or "bisection"); return_status (Ipopt's); failed (violated
constraints, ";"-separated, or the error); starts (every start's label=status;...); json (path
relative to OUT). Numbers are written in Python's shortest round-trip form, empty when undefined.
"""

from __future__ import annotations

import csv
import io
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from gaitopt.errors import InputError
from gaitopt.io import atomic_write_json, atomic_write_text
from gaitopt.sweep.integrity import read_manifest, scan
from gaitopt.sweep.layout import COLUMNS, VOLATILE, point_name, speed_key, start_records
from gaitopt.sweep.lock import LOCK_NAME, StoreLock


def _num(x) -> str:
    if x is None:
        return ""
    if isinstance(x, bool):
        return str(x)
    if isinstance(x, int):
        return str(x)
    x = float(x)
    return repr(x) if math.isfinite(x) else ""


def _line(text) -> str:
    """A text value on one line (the store writes one row per line: gaitopt.sweep.integrity)."""
    return " ".join(str(text).split())


def row_of(gait: str, speed: float, kind: str, nodes: int, kept, outcomes: list, json_rel: str) -> dict:
    """The CSV row of a finished point from its kept start and all its starts
    (:class:`~gaitopt.sweep.tasks.StartResult`, the kept one's result a
    :class:`~gaitopt.result.file.ResultFile` or None)."""
    r = kept.result
    starts = ";".join(f"{o.start}={o.status}" for o in outcomes)
    wall = _num(round(sum(float(o.wall_time_s or 0.0) for o in outcomes), 3))
    if r is None:
        return {"gait": gait, "speed": _num(round(float(speed), 4)), "kind": kind, "status": "error",
                **{c: "" for c in COLUMNS if c not in ("gait", "speed", "kind", "status")},
                "wall_time_s": wall, "start": _line(kept.start), "failed": _line(kept.error or ""),
                "starts": _line(starts), "nodes": str(int(nodes)), "json": json_rel}
    d = r.durations
    return {
        "gait": gait, "speed": _num(round(float(speed), 4)), "kind": kind, "status": r.status.value,
        "cost": _num(r.cost), "step_length": _num(r.step_length), "step_width": _num(r.step_width),
        "T_flat": _num(d.get("flat")), "T_toe": _num(d.get("toe")), "toe_angle_deg": _num(r.toe_angle_deg),
        "twist_deg": _num(r.twist_deg), "vertical_impulse_share": _num(r.vertical_impulse_share),
        "max_violation": _num(r.max_violation), "iterations": _num(r.iterations), "wall_time_s": wall,
        "start": _line(kept.start), "return_status": _line(r.solver.get("return_status", "")),
        "failed": _line(";".join(r.failed)), "starts": _line(starts),
        "nodes": str(int(r.solver.get("nodes", nodes))), "json": json_rel,  # refined: its mesh
    }


def read_csv(path) -> list[dict]:
    """The rows (strings) of the sweep CSV ``path``, after checking the whole store it belongs to (its
    directory: :func:`gaitopt.sweep.integrity.scan`); InputError (one line) if it is not a sweep CSV or
    any row is damaged, naming the first damaged row. For ``gaitopt report`` and ``plot-sweep``: a
    damaged row is never drawn nor counted."""
    p = Path(path)
    found = scan(p.parent, p)
    if (p.parent / "sweep.json").exists():
        read_manifest(p.parent / "sweep.json")
    if found.damaged:
        first, n = found.damaged[0], len(found.damaged)
        more = f" ({n} damaged rows)" if n > 1 else ""
        raise InputError(f"damaged sweep store: {first.message(p)}{more}; `gaitopt sweep --out {p.parent}` with "
                         "the sweep's options drops the damaged rows and re-solves their points")
    return found.rows


def csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for r in sorted(rows, key=lambda r: (r["gait"], float(r["speed"]))):
        w.writerow(r)
    return buf.getvalue()


class SweepStore:
    """A sweep directory open for writing: its rows keyed by (gait, speed_key), its settings, its points'
    JSON. Opening it creates the directory if needed (its parent must exist), takes the store's lock
    (:class:`gaitopt.sweep.lock.StoreLock`: a second writer waits), checks the settings against
    ``sweep.json`` and the whole store (:func:`gaitopt.sweep.integrity.scan`). A damaged row is dropped,
    with one line on ``stream`` (default stderr) naming it, and the CSV rewritten without it: its point
    is then computed again, as if it had never been. Damage of the store itself (a CSV that is not a
    sweep CSV, a ``sweep.json`` that is not JSON, or none beside a CSV) is refused (InputError) and
    nothing is written. :meth:`close` (or the end of a ``with`` block) releases the lock."""

    def __init__(self, out, settings: dict, stream=None):
        self.out = Path(out)
        self.csv = self.out / "sweep.csv"
        self.rows: dict[tuple[str, str], dict] = {}
        self.stream = stream
        created = _make_dir(self.out)
        self.lock = StoreLock(self.out, stream)
        try:
            self.lock.acquire()
            self._open(settings)
        except BaseException:
            self.lock.release()
            if created:
                _remove_new_dir(self.out)
            raise

    def _open(self, settings: dict) -> None:
        manifest = self.out / "sweep.json"
        merged = dict(settings)
        old = None
        if manifest.exists():
            old = read_manifest(manifest)
            diff = sorted(k for k in set(old) | set(settings) if k != "seeds" and old.get(k) != settings.get(k))
            seeds_old, seeds_new = old.get("seeds", {}), settings.get("seeds", {})
            if not isinstance(seeds_old, dict):
                diff.append("seeds")
                seeds_old = {}
            diff += [f"seed of {g}" for g in sorted(set(seeds_old) & set(seeds_new)) if seeds_old[g] != seeds_new[g]]
            if diff:
                raise InputError(f"{self.out} holds a sweep with other settings ({', '.join(diff)}: "
                                 f"{_clip([old.get(k) for k in diff])} there, {_clip([settings.get(k) for k in diff])} "
                                 "asked); use another --out")
            merged["seeds"] = {**seeds_old, **seeds_new}  # a rerun may add gaits with their seeds
        elif self.csv.exists():
            raise InputError(f"{manifest} missing beside {self.csv}: the settings of its rows are unknown; restore it "
                             "or use another --out")
        points = self.out / "points"
        if points.exists() and not points.is_dir():
            raise InputError(f"{points} is not a directory: not a sweep store; use another --out")
        found = scan(self.out) if self.csv.exists() else None
        # checked: now write
        if old is None or merged != old:
            atomic_write_json(manifest, merged)
        points.mkdir(exist_ok=True)
        if found is None:
            return
        for r in found.rows:
            self.rows[(r["gait"], speed_key(float(r["speed"])))] = r
        for d in found.damaged:
            print(f"gaitopt: warning: damaged sweep store: {d.message(self.csv)}; row dropped (its point will be "
                  "solved again)", file=self.stream or sys.stderr, flush=True)
        if found.damaged:
            atomic_write_text(self.csv, csv_text(list(self.rows.values())))

    def close(self) -> None:
        """Release the store's lock (the store cannot be written after)."""
        self.lock.release()

    def __enter__(self) -> "SweepStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def get(self, gait: str, speed: float) -> dict | None:
        return self.rows.get((gait, speed_key(speed)))

    def load_point(self, row: dict):
        """The point file of a row of this store, as a validated
        :class:`~gaitopt.result.file.ResultFile` (checked when the store was opened, or written by it)."""
        from gaitopt.result import ResultFile

        path = self.out / point_name(row["gait"], float(row["speed"]))
        try:
            return ResultFile.load(path)
        except InputError as e:
            raise InputError(f"{path} is damaged ({e}); rerun the sweep to solve it again") from None

    def as_of(self, row: dict, label: str | None = None) -> dict:
        """``row`` as its point stood when its start ``label`` had run (None: when its first pass had):
        the status and the starts column of that moment. What a gait's plan was sent then, so that a
        rerun replays its decisions (a revisit that repaired a bisection point must not move the
        bisection, nor hide from the plan the revisits it made)."""
        import json

        done = start_records(row)
        labels = [lab for lab, _ in done]
        if label is None:
            later = set(json.loads((self.out / row["json"]).read_text(encoding="utf-8"))["sweep"].get("revisits", []))
            n = next((i for i, lab in enumerate(labels) if lab in later), len(done))
        else:
            n = labels.index(label) + 1 if label in labels else len(done)
        if n == len(done):
            return row
        statuses = [st for _, st in done[:n]]
        status = "optimal" if "optimal" in statuses else (row["status"] if row["status"] != "optimal" else statuses[0])
        return {**row, "status": status, "starts": ";".join(f"{lab}={st}" for lab, st in done[:n])}

    def revisit(self, gait: str, speed: float, nodes: int, new) -> dict:
        """Add the start ``new`` (a :class:`~gaitopt.sweep.tasks.StartResult`) to a point already stored: the
        better of its kept start and ``new`` (:func:`~gaitopt.solve.outcome.select_best`) is kept, every
        start is recorded (the earlier ones as their records), and the row keeps its kind; return the row."""
        import json

        from gaitopt.solve.outcome import select_best
        from gaitopt.sweep.tasks import StartResult

        row = self.get(gait, speed)
        if row is None:
            raise RuntimeError(f"revisit of {gait} at {speed} m/s: no such point in {self.csv}")
        kept = self.load_point(row) if row["status"] != "error" else None  # an error point has no result file
        if kept is not None:
            sweep = kept.sweep
        else:
            sweep = json.loads((self.out / point_name(gait, speed)).read_text(encoding="utf-8"))["sweep"]
        records = [RecordedStart.of(r) for r in sweep["starts"]]
        kept_rec = next(r for r in records if r.start == sweep["start"])
        old = StartResult(kept_rec.start, kept_rec.wall_time_s, kept, sweep.get("error"))
        outcomes = [old if r is kept_rec else r for r in records] + [new]
        extra = {k: v for k, v in sweep.items() if k not in ("gait", "kind", "start", "error", "starts")}
        extra["revisits"] = [*extra.get("revisits", []), new.start]
        return self.put(gait, speed, row["kind"], nodes, select_best([old, new]), outcomes, extra)

    def put(self, gait: str, speed: float, kind: str, nodes: int, kept, outcomes: list, extra: dict) -> dict:
        """Write the point's JSON, then the CSV with its row merged in (both atomic); return the row."""
        if self.lock.fd is None:
            raise RuntimeError(f"sweep store {self.out} is closed")
        rel = point_name(gait, speed)
        sweep = {"gait": gait, "kind": kind, "start": kept.start, "error": kept.error, **extra,
                 "starts": [_start_record(o) for o in outcomes]}
        if kept.result is not None:
            kept.result.with_sweep(sweep).save(self.out / rel)
        else:  # every start raised: a record of the point, no result (no trajectory, no robot to name)
            from gaitopt.provenance import provenance

            atomic_write_json(self.out / rel, {"gait": gait, "speed": speed, "status": "error", "sweep": sweep,
                                               **provenance()})
        row = row_of(gait, speed, kind, nodes, kept, outcomes, rel)
        self.rows[(gait, speed_key(speed))] = row
        atomic_write_text(self.csv, csv_text(list(self.rows.values())))
        return row


@dataclass(frozen=True)
class RecordedStart:
    """A start recorded in a point's JSON (``sweep.starts``) whose result was not kept: what a revisit
    carries over of it (label, wall time s, status, cost, error, Ipopt's return status)."""

    start: str
    wall_time_s: float = 0.0
    status: str = "error"
    cost: float | None = None
    error: str | None = None
    return_status: str | None = None
    result = None

    @classmethod
    def of(cls, record: dict) -> "RecordedStart":
        return cls(str(record.get("start")), float(record.get("wall_time_s") or 0.0), str(record.get("status")),
                   record.get("cost"), record.get("error"), record.get("return_status"))


def _start_record(o) -> dict:
    """A start's entry in the point's JSON (``sweep.starts``)."""
    if isinstance(o, RecordedStart):
        return {"start": o.start, "wall_time_s": o.wall_time_s, "status": o.status, "cost": o.cost, "error": o.error,
                "return_status": o.return_status}
    return {"start": o.start, "wall_time_s": o.wall_time_s, "status": o.status,
            "cost": o.cost if o.result is not None else None, "error": o.error,
            "return_status": o.result.solver.get("return_status") if o.result is not None else None}


def _clip(x, n: int = 120) -> str:
    text = str(x)
    return text if len(text) <= n else text[: n - 3] + "..."


def _make_dir(out: Path) -> bool:
    """Create the store's directory if it does not exist (not its parents); whether it was created."""
    try:
        if out.is_dir():
            return False
        if out.exists():
            raise InputError(f"sweep output {out} exists and is not a directory")
        if not out.parent.is_dir():
            raise InputError(f"sweep output directory's parent does not exist: {out.parent}")
        out.mkdir()
        return True
    except FileExistsError:  # made meanwhile by another sweep
        return False
    except OSError as e:
        raise InputError(f"cannot create sweep output directory {out}: {e.strerror or e}") from None


def _remove_new_dir(out: Path) -> None:
    """Remove a store directory this process has just made, if it holds nothing but the lock file."""
    try:
        if {p.name for p in out.iterdir()} <= {LOCK_NAME}:
            (out / LOCK_NAME).unlink(missing_ok=True)
            out.rmdir()
    except OSError:
        pass


__all__ = ["COLUMNS", "VOLATILE", "SweepStore", "read_csv", "row_of", "speed_key", "point_name", "csv_text"]
