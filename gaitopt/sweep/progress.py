"""A sweep's progress on its stream: one line per finished point or revisit, with the count, the failed
points and an ETA."""

from __future__ import annotations

import math
import sys
import time


class Progress:
    """One line per finished point: points done / planned, failed, ETA (from the mean point time and
    the points left, an upper bound on the grid plus ~4 bisection steps per gait). A revisit (one more
    start of a point already counted) has its own line and counts as no new point; ``failed`` is the
    points whose row, as it stands, is not optimal."""

    def __init__(self, planned: int, workers: int, stream=None):
        self.planned, self.workers, self.stream = planned, max(1, workers), stream or sys.stderr
        self.done = self.skipped = self.revisits = 0
        self.t0, self.work = time.perf_counter(), 0.0
        self._failed: set = set()

    @property
    def failed(self) -> int:
        return len(self._failed)

    def point(self, gait, speed, row, resumed: bool, revisit: bool = False, added_s: float = 0.0) -> None:
        """``added_s``: a computed revisit's own wall time (the row's is all its starts')."""
        key = (gait, round(float(speed), 4))
        if row["status"] == "optimal":
            self._failed.discard(key)  # a revisit may have repaired it
        else:
            self._failed.add(key)
        if revisit:
            if not resumed:
                self.revisits += 1
                self.work += added_s
                self._line("revisit", gait, speed, row, "")
            return
        self.done += 1
        if resumed:
            self.skipped += 1
            return
        self.work += float(row["wall_time_s"] or 0.0)
        computed = self.done - self.skipped
        elapsed = time.perf_counter() - self.t0
        left = max(self.planned - self.done, 0)
        eta = elapsed / computed * left if computed else math.nan
        self._line(f"{self.done:3d}/~{self.planned}", gait, speed, row, f" | ETA {_hms(eta)}")

    def _line(self, head, gait, speed, row, tail) -> None:
        cost = f"J={float(row['cost']):.1f}" if row["cost"] else "J=-"
        print(f"[{head}] {gait:<12} {speed:6.4g} m/s {row['kind']:<9} {row['status']:<19} "
              f"{cost:<10} ({row['start']}, {float(row['wall_time_s']):.1f} s) | failed {self.failed}{tail}",
              file=self.stream, flush=True)


def _hms(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


__all__ = ["Progress"]
