"""The sweep's tidy CSV (one row per (gait, speed)) and each point's JSON beside it, crash-safe.

Layout of a sweep directory ``OUT``::

    OUT/sweep.csv            one row per point, sorted by (gait, speed), columns COLUMNS
    OUT/sweep.json           the settings of the sweep (nodes, starts, robot, options, seeds, ...):
                             a rerun must have the same, except that it may add gaits with seeds
    OUT/points/<gait>_<speed>.json   the kept start's result (``gaitopt solve``'s format) + "sweep"

A point is written when it finishes: its JSON first, then the whole CSV, each atomically (temp file +
rename, :mod:`gaitopt.io`), so a kill at any moment leaves either the old CSV or the new one, and every
row's JSON exists. A rerun reads the CSV, skips the points it has and merges the new rows in.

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
import json
import math
from pathlib import Path

from gaitopt.errors import InputError
from gaitopt.io import atomic_write_json, atomic_write_text

COLUMNS = ["gait", "speed", "kind", "status", "cost", "step_length", "step_width", "T_flat", "T_toe",
           "toe_angle_deg", "twist_deg", "vertical_impulse_share", "max_violation", "iterations",
           "wall_time_s", "start", "return_status", "failed", "starts", "nodes", "json"]
#: columns that differ from run to run of the same sweep (timings)
VOLATILE = ("wall_time_s",)


def speed_key(speed: float) -> str:
    """Speeds are identified to 0.1 mm/s."""
    return f"{float(speed):.4f}"


def point_name(gait: str, speed: float) -> str:
    return f"points/{gait}_{speed_key(speed)}.json"


def _num(x) -> str:
    if x is None:
        return ""
    if isinstance(x, bool):
        return str(x)
    if isinstance(x, int):
        return str(x)
    x = float(x)
    return repr(x) if math.isfinite(x) else ""


def row_of(gait: str, speed: float, kind: str, nodes: int, kept: dict, outcomes: list[dict], json_rel: str) -> dict:
    """The CSV row of a finished point from its kept start and all its starts' outcomes."""
    r = kept.get("result") or {}
    status = r.get("status", "error")
    durations = r.get("durations", {})
    solver = r.get("solver", {})
    failed = ";".join(r.get("failed", [])) if r else (kept.get("error") or "")
    iterations = sum(int(s.get("iterations", 0)) for s in solver.get("stages", [])) if solver else None
    starts = ";".join(f"{o['start']}={(o.get('result') or {}).get('status', 'error')}" for o in outcomes)
    row = {
        "gait": gait, "speed": _num(round(float(speed), 4)), "kind": kind, "status": status,
        "cost": _num(r.get("cost")), "step_length": _num(r.get("step_length")),
        "step_width": _num(r.get("step_width")), "T_flat": _num(durations.get("flat")),
        "T_toe": _num(durations.get("toe")), "toe_angle_deg": _num(r.get("toe_angle_deg")),
        "twist_deg": _num(r.get("twist_deg")), "vertical_impulse_share": _num(r.get("vertical_impulse_share")),
        "max_violation": _num(r.get("max_violation")), "iterations": _num(iterations),
        "wall_time_s": _num(round(sum(float(o.get("wall_time_s", 0.0)) for o in outcomes), 3)),
        "start": kept["start"], "return_status": solver.get("return_status", ""), "failed": failed,
        "starts": starts, "nodes": str(int(solver.get("nodes", nodes))), "json": json_rel,  # refined: its mesh
    }
    return row


def read_csv(path) -> list[dict]:
    """Rows of a sweep CSV (strings); InputError if it is not one."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"sweep CSV not found: {p}")
    with p.open(newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        missing = [c for c in ("gait", "speed", "status", "cost") if c not in (reader.fieldnames or [])]
        if missing:
            raise InputError(f"{p} is not a sweep CSV (missing columns: {', '.join(missing)})")
        return list(reader)


def csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n", extrasaction="ignore")
    w.writeheader()
    for r in sorted(rows, key=lambda r: (r["gait"], float(r["speed"]))):
        w.writerow(r)
    return buf.getvalue()


class SweepStore:
    """A sweep directory: its rows keyed by (gait, speed_key), its settings, its points' JSON."""

    def __init__(self, out, settings: dict | None = None):
        self.out = Path(out)
        self.csv = self.out / "sweep.csv"
        self.rows: dict[tuple[str, str], dict] = {}
        if not self.out.is_dir():
            raise InputError(f"sweep output directory does not exist: {self.out}")
        manifest = self.out / "sweep.json"
        if settings is not None:
            merged = dict(settings)
            if manifest.is_file():
                old = json.loads(manifest.read_text(encoding="utf-8"))
                diff = sorted(k for k in set(old) | set(settings)
                              if k != "seeds" and old.get(k) != settings.get(k))
                seeds_old, seeds_new = old.get("seeds", {}), settings.get("seeds", {})
                diff += [f"seed of {g}" for g in sorted(set(seeds_old) & set(seeds_new))
                         if seeds_old[g] != seeds_new[g]]
                if diff:
                    raise InputError(f"{self.out} holds a sweep with other settings ({', '.join(diff)}: "
                                     f"{[old.get(k) for k in diff]} there, {[settings.get(k) for k in diff]} "
                                     "asked); use another --out")
                merged["seeds"] = {**seeds_old, **seeds_new}  # a rerun may add gaits with their seeds
            if not manifest.is_file() or merged != old:
                atomic_write_json(manifest, merged)
        (self.out / "points").mkdir(exist_ok=True)
        if self.csv.is_file():
            for r in read_csv(self.csv):
                self.rows[(r["gait"], speed_key(float(r["speed"])))] = r

    def get(self, gait: str, speed: float) -> dict | None:
        return self.rows.get((gait, speed_key(speed)))

    def load_point(self, row: dict) -> dict:
        return json.loads((self.out / row["json"]).read_text(encoding="utf-8"))

    def put(self, gait: str, speed: float, kind: str, nodes: int, kept: dict, outcomes: list[dict],
            extra: dict) -> dict:
        """Write the point's JSON, then the CSV with its row merged in (both atomic); return the row."""
        rel = point_name(gait, speed)
        body = dict(kept["result"]) if kept.get("result") else {"gait": gait, "speed": speed, "status": "error"}
        body["sweep"] = {"gait": gait, "kind": kind, "start": kept["start"], "error": kept.get("error"), **extra,
                         "starts": [{"start": o["start"], "wall_time_s": o.get("wall_time_s"),
                                     "status": (o.get("result") or {}).get("status", "error"),
                                     "cost": (o.get("result") or {}).get("cost"), "error": o.get("error"),
                                     "return_status": (o.get("result") or {}).get("solver", {}).get("return_status")}
                                    for o in outcomes]}
        if "created" not in body:
            from gaitopt.provenance import provenance

            body.update(provenance())
        atomic_write_json(self.out / rel, body)
        row = row_of(gait, speed, kind, nodes, kept, outcomes, rel)
        self.rows[(gait, speed_key(speed))] = row
        atomic_write_text(self.csv, csv_text(list(self.rows.values())))
        return row


__all__ = ["COLUMNS", "VOLATILE", "SweepStore", "read_csv", "row_of", "speed_key", "csv_text"]
