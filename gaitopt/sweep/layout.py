"""The names of a sweep store (:mod:`gaitopt.sweep.store`): its CSV's columns and its point files. Shared
by the store that writes them and the check that reads them (:mod:`gaitopt.sweep.integrity`)."""

from __future__ import annotations

COLUMNS = ["gait", "speed", "kind", "status", "cost", "step_length", "step_width", "T_flat", "T_toe",
           "toe_angle_deg", "twist_deg", "vertical_impulse_share", "max_violation", "iterations",
           "wall_time_s", "start", "return_status", "failed", "starts", "nodes", "json"]
#: columns that differ from run to run of the same sweep (timings)
VOLATILE = ("wall_time_s",)


def speed_key(speed: float) -> str:
    """Speeds are identified to 0.1 mm/s."""
    return f"{float(speed):.4f}"


def start_records(row) -> list[tuple[str, str]]:
    """The (label, status) of each start a row records, in order: its ``starts`` column,
    ``label=status;label=status;...`` (a label may hold '=', never ';')."""
    text = (row or {}).get("starts") or ""
    return [tuple(item.rsplit("=", 1)) for item in text.split(";") if item]


def point_name(gait: str, speed: float) -> str:
    """A point's file, relative to the store's directory."""
    return f"points/{gait}_{speed_key(speed)}.json"


__all__ = ["COLUMNS", "VOLATILE", "speed_key", "point_name", "start_records"]
