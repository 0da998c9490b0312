"""The order of a gait's points: continuation up the speed grid, then bisection of the maximum speed.

A gait's plan is a generator. It yields :class:`Request` (the next speed, its kind, and the speed of the
nearest verified optimum of the same gait to continue from) and is sent back the finished point's row.
Its decisions depend on the rows only, so a rerun that feeds it the rows already in the CSV replays the
same requests: the resumed sweep computes exactly the points an uninterrupted one would, from the same
warm starts.

* Grid: speeds ascending from ``start`` (default the lowest; with a seed result file, the seed's
  speed), then descending from the first speed below ``start``. Each point continues from the nearest
  optimum solved before it. On the way up, after the first optimum, ``stop_after`` consecutive failed
  grid points end the ascent (the gait's maximum speed is below them); before the first optimum
  every grid point is tried, and so is every point on the way down.
* Bisection: between the last optimal grid speed v_ok and the first failed one above it v_bad, the
  midpoint (rounded to 0.1 mm/s), continuing from the current lower end, until v_bad - v_ok <= tol.
  The maximum feasible speed is the final v_ok (a lower bound; the point above it failed for every
  start tried). If the grid ends on an optimum, the maximum is at least the grid's top.
* Revisits (``revisit=True``, ``gaitopt sweep --revisit``): continuation runs outwards from where a
  gait starts, so a point never starts from the neighbour on its other side, and the seed's point
  starts from no neighbour at all. After the descent, every point so far (ascending) is revisited from
  its nearest optimum below and above it, each one it has not started from yet ("continuation:V" not in
  its row's starts): one more start, kept if it is better (:meth:`~gaitopt.sweep.store.SweepStore.revisit`).
  A point fails at a speed where a neighbour on each side verified: the revisit is what fills such a hole.
  The maximum speed is not revisited from above (nothing above it verified).
* Cross revisits (also ``revisit=True``): a gait's optimum is a feasible point of every gait it
  restricts (:data:`RESTRICTS`: every impactless gait B is a gait B, so B's optimum costs at most
  impactless B's). When a gait's plan and the plans of the gaits that restrict it have ended, each of
  its points is revisited once from each such gait's optimum at its speed (:func:`cross_revisits`,
  "cross:G" in its row's starts), kept if it is better. Without them B's continuation chain can stay in
  one basin of the toe rotation over the whole grid while impactless B finds a cheaper one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gaitopt.errors import InputError
from gaitopt.sweep.tasks import GAIT_VARIANTS


@dataclass(frozen=True)
class Request:
    speed: float  #: m/s
    kind: str  #: "grid" | "bisection" | "revisit" (one more start of a point already solved)
    continue_from: float | None  #: speed of the same gait's optimum to warm-start from, or None
    source_gait: str | None = None  #: a cross revisit: the gait whose optimum at this speed it starts from

    def start(self):
        """The :class:`~gaitopt.sweep.tasks.Start` of a revisit (from a neighbour or from another gait)."""
        from gaitopt.sweep.tasks import Start

        if self.source_gait is not None:
            return Start("cross", source_gait=self.source_gait)
        return Start("continuation", source_speed=self.continue_from)


#: sweep gait -> the sweep gaits it restricts: its optima are feasible points of theirs (an impactless
#: gait B is a gait B whose swing foot lands at rest), the sources of their cross revisits
RESTRICTS: dict[str, tuple[str, ...]] = {"B-impactless": ("B",)}

#: most grid speeds of a sweep: 1000 speeds x 3 gaits x 2 starts at 10-60 s a start is 17 hours to 4 days
#: of one core (the paper's grid, 0.2:2.4:0.1, has 23); a longer grid is a typo, not a plan (the
#: bisection finds each maximum speed finer than any grid)
MAX_SPEEDS = 1000
#: speeds are identified to 0.1 mm/s (:func:`gaitopt.sweep.store.speed_key`): a finer STEP repeats speeds
SPEED_RESOLUTION = 1e-4
#: cold first guesses of a point, their step length as multiples of the nominal one (:func:`starts_for`)
STEP_FACTORS = (0.6, 1.6, 0.4, 2.0)
#: most starts of a point (--starts): continuation or seed, cold, a cross start from each other sweep gait,
#: the cold first guesses; more would repeat one
MAX_STARTS = 2 + (len(GAIT_VARIANTS) - 1) + len(STEP_FACTORS)


def _clip(text: str) -> str:
    return text if len(text) <= 40 else text[:37] + "..."


def _speed(text: str, whole: str) -> float:
    from gaitopt.solve.cli import MAX_SPEED, MIN_SPEED

    try:
        v = float(text)
    except ValueError:
        raise InputError(f"--speeds must be LO:HI:STEP or a comma-separated list of m/s, got {_clip(whole)!r}") \
            from None
    if not (math.isfinite(v) and MIN_SPEED <= v <= MAX_SPEED):
        raise InputError(f"--speeds: {_clip(text.strip())!r} is not a walking speed ({MIN_SPEED} to {MAX_SPEED} m/s, "
                         f"the bound of gaitopt solve --speed)")
    return v


def parse_speeds(text: str) -> list[float]:
    """Comma-separated items, each a speed or ``LO:HI:STEP`` (HI included), e.g. ``"0.2:2.4:0.1,2.8,3.2"``
    -> sorted distinct speeds in m/s, rounded to 0.1 mm/s. Every speed within the solve's bounds
    (:data:`gaitopt.solve.cli.MAX_SPEED`), STEP at least :data:`SPEED_RESOLUTION`, at most
    :data:`MAX_SPEEDS` speeds (counted before any is made); InputError with one line otherwise."""
    text = str(text)
    if len(text) > 100 * MAX_SPEEDS:
        raise InputError(f"--speeds is {len(text)} characters long: at most {MAX_SPEEDS} speeds")
    speeds: set[float] = set()
    for item in text.split(","):
        item = item.strip()
        if not item:
            continue
        if ":" in item:
            parts = item.split(":")
            if len(parts) != 3:
                raise InputError(f"--speeds range {_clip(item)!r} must be LO:HI:STEP")
            lo, hi = _speed(parts[0], text), _speed(parts[1], text)
            try:
                step = float(parts[2])
            except ValueError:
                raise InputError(f"--speeds range {_clip(item)!r}: STEP must be a number (m/s)") from None
            if not (math.isfinite(step) and step >= SPEED_RESOLUTION) or hi < lo:
                raise InputError(f"--speeds range {_clip(item)!r} needs LO <= HI and STEP >= {SPEED_RESOLUTION} m/s "
                                 "(speeds are identified to 0.1 mm/s)")
            n = int((hi - lo) / step + 1e-9) + 1
            if n + len(speeds) > MAX_SPEEDS:
                raise InputError(f"--speeds gives more than {MAX_SPEEDS} speeds ({_clip(item)!r} alone is {n})")
            speeds.update(round(lo + i * step, 4) for i in range(n))
        else:
            speeds.add(round(_speed(item, text), 4))
        if len(speeds) > MAX_SPEEDS:
            raise InputError(f"--speeds gives more than {MAX_SPEEDS} speeds")
    if not speeds:
        raise InputError(f"--speeds must give at least one speed (m/s), got {_clip(text)!r}")
    return sorted(speeds)


def started_from(row) -> set[str]:
    """The labels of the starts a point's row records (its ``starts`` column: label=status;...)."""
    from gaitopt.sweep.layout import start_records

    return {label for label, _ in start_records(row)}


def gait_plan(speeds: list[float], stop_after: int = 2, tol: float = 0.0125, start: float | None = None,
              revisit: bool = False):
    """The generator described in the module docstring; its return value (StopIteration.value) is
    ``(v_max, v_fail)``: the maximum verified speed (None if none) and the lowest failed speed above it
    (None if the grid ended on an optimum). ``start`` (m/s, default the lowest speed): the grid is
    walked upwards from the first grid speed >= start, then (after the bisection) downwards from the
    last one below it, each point continuing from the nearest optimum solved before it; ``revisit``:
    then every point is revisited from its neighbours' optima (module docstring)."""
    ok = lambda row: row is not None and row["status"] == "optimal"  # noqa: E731
    grid = sorted(speeds)
    start = grid[0] if start is None else min(float(start), grid[-1])
    up, down = [v for v in grid if v >= start - 1e-9], [v for v in reversed(grid) if v < start - 1e-9]
    solved, fails, v_ok, v_bad = [], 0, None, None

    def nearest(v):
        return min(solved, key=lambda s: (abs(s - v), s), default=None)

    rows: dict[float, dict] = {}
    for v in up:
        row = rows[v] = yield Request(v, "grid", nearest(v))
        if ok(row):
            solved.append(v)
            fails, v_ok, v_bad = 0, v, None
        else:
            if v_ok is not None and v_bad is None:
                v_bad = v
            fails += v_ok is not None
            if v_ok is not None and fails >= stop_after:
                break
    if v_ok is not None and v_bad is not None:
        while v_bad - v_ok > tol + 1e-9:
            mid = round((v_ok + v_bad) / 2, 4)
            if mid in (v_ok, v_bad):
                break
            row = rows[mid] = yield Request(mid, "bisection", v_ok)
            if ok(row):
                solved.append(mid)
                v_ok = mid
            else:
                v_bad = mid
    for v in down:
        row = rows[v] = yield Request(v, "grid", nearest(v))
        if ok(row):
            solved.append(v)
            v_ok = v if v_ok is None else v_ok
    if revisit:
        for v in sorted(rows):
            below = max((s for s in solved if s < v), default=None)
            above = min((s for s in solved if s > v), default=None)
            for u in (below, above):
                if u is None or Request(v, "revisit", u).start().label in started_from(rows[v]):
                    continue
                row = rows[v] = yield Request(v, "revisit", u)
                if ok(row) and v not in solved:
                    solved.append(v)
    return v_ok, v_bad


def starts_for(gait: str, request: Request, k: int, cross_sources: list[str], seed: str | None = None) -> list:
    """The first ``k`` starts of a point, in order of preference: continuation from the same gait's
    nearest optimum, or if there is none and the gait has a ``seed`` result file, that file; the cold
    pipeline; cross starts from the earlier gaits (in the sweep's gait order,
    nearest first) optimal at this speed; cold first guesses with a step length of 0.6, 1.6, 0.4, 2.0
    times the nominal one."""
    from gaitopt.sweep.tasks import Start

    cands = []
    if request.continue_from is not None:
        cands.append(Start("continuation", source_speed=request.continue_from))
    elif seed:
        cands.append(Start("seed", source_file=str(seed)))
    cands.append(Start("cold"))
    cands += [Start("cross", source_gait=g) for g in cross_sources]
    cands += [Start("cold-step", step_factor=f) for f in STEP_FACTORS]
    return cands[:max(1, int(k))]


def restricting(gait: str, gaits) -> list[str]:
    """The gaits among ``gaits`` that restrict ``gait`` (:data:`RESTRICTS`), in the sweep's order."""
    return [g for g in gaits if gait in RESTRICTS.get(g, ())]


def cross_revisits(gait: str, own: dict, sources: dict) -> list[Request]:
    """The cross revisits of a gait whose plan has ended (module docstring): ``own`` speed -> its row,
    ``sources`` restricting gait -> (speed -> row), each plan ended. One revisit per (speed, source)
    where the source's point is optimal and the gait's point has not started from it, ascending."""
    out = []
    for v in sorted(own):
        for g, rows in sources.items():
            src = rows.get(v)
            req = Request(v, "revisit", None, g)
            if src is not None and src["status"] == "optimal" and req.start().label not in started_from(own[v]):
                out.append(req)
    return out


__all__ = ["RESTRICTS", "cross_revisits", "restricting", "MAX_SPEEDS", "MAX_STARTS", "SPEED_RESOLUTION", "STEP_FACTORS", "Request", "gait_plan", "parse_speeds", "starts_for",
           "started_from"]
