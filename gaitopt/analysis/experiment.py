"""The paper's experiment on one robot: gaits A and B at 1 m/s by its own spline parameterisation,
each checked against the paper's numbers (issue 17, goal 1; targets in :mod:`gaitopt.analysis.targets`).

:func:`paper_experiment` solves, on a robot ``biped``:

* gait A by the splines (``--method spline``, N knots), from ``guess_a`` (e.g. the base robot's spline
  optimum) or, without it, from the first guess;
* gait B by the splines from every start it is given: ``guess_b`` (a gait B optimum, e.g. the base
  robot's), and this robot's gait A optimum retimed by both
  :data:`~gaitopt.solve.pipeline.TOE_RISES` (the short rotation, 6 deg, and the paper's long one,
  30 deg); the cheapest verified optimum is kept (:func:`~gaitopt.solve.outcome.select_best`).

Its :class:`Experiment` holds both result files and states each target met or not: gait A's
(:func:`~gaitopt.analysis.targets.gait_a_checks`: T, step, twist, impulse share, width, J) and gait B's
(:func:`~gaitopt.analysis.targets.gait_b_checks`: T_f, T_r, step, final toe angle, J_B / J_A, J) with B's
impulse share at most 2 % (the paper's: "~0"). :func:`scan_values` gives the one-at-a-time scan of the
calibration's documented ranges (:data:`~gaitopt.analysis.calibration.RANGES`): each range's two ends.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass

from gaitopt.analysis.calibration import RANGES, changes_of
from gaitopt.analysis.targets import GaitFeatures, gait_a_checks, gait_b_checks
from gaitopt.analysis.variants import get_value
from gaitopt.errors import GaitoptError
from gaitopt.result import ResultFile
from gaitopt.solve.outcome import Status, select_best

#: the paper's experiment: 1 m/s, 10 spline intervals (its 3 knots per phase; our spline grid's default)
SPEED, NODES = 1.0, 10
#: gait B's impulse share target (the paper's gait B lands "with a very low" impulse: ~0)
B_IMPULSE_SHARE = 0.02


@dataclass(frozen=True)
class Experiment:
    """Gaits A and B of one robot (result files; None if the solve raised), the start B's optimum came
    from, and the wall time (s)."""

    a: ResultFile | None
    b: ResultFile | None
    b_start: str = ""
    seconds: float = math.nan
    hip_spacing: float = math.nan

    def checks(self) -> dict[str, bool]:
        """Every target, "A.<name>" and "B.<name>": met or not (a gait that did not verify meets none)."""
        out: dict[str, bool] = {}
        a_ok = self.a is not None and self.a.status is Status.OPTIMAL
        b_ok = self.b is not None and self.b.status is Status.OPTIMAL
        if self.a is not None:
            fa = GaitFeatures.of_result(self.a, self.hip_spacing)
            out.update({f"A.{k}": bool(v and a_ok) for k, v in gait_a_checks(fa).items()})
        if self.b is not None and self.a is not None:
            b = gait_b_checks(self.b, float(self.a.cost))
            b["impulse"] = self.b.vertical_impulse_share <= B_IMPULSE_SHARE
            out.update({f"B.{k}": bool(v and a_ok and b_ok) for k, v in b.items()})
        return out

    def row(self) -> dict:
        """The experiment's numbers as one flat row (NaN where a gait is missing) and the targets missed."""
        def get(r, f):
            return f(r) if r is not None else math.nan

        a, b = self.a, self.b
        checks = self.checks()
        return {
            "status_A": a.status.value if a is not None else "error",
            "J_A": get(a, lambda r: float(r.cost)), "T_A": get(a, lambda r: r.T),
            "step_A": get(a, lambda r: float(r.step_length)), "twist_A": get(a, lambda r: float(r.twist_deg)),
            "impulse_A": get(a, lambda r: float(r.vertical_impulse_share)),
            "status_B": b.status.value if b is not None else "error",
            "J_B": get(b, lambda r: float(r.cost)), "T_f": get(b, lambda r: float(r.durations.get("flat", math.nan))),
            "T_r": get(b, lambda r: float(r.durations.get("toe", math.nan))),
            "toe_deg": get(b, lambda r: float(r.toe_angle_deg)), "step_B": get(b, lambda r: float(r.step_length)),
            "impulse_B": get(b, lambda r: float(r.vertical_impulse_share)),
            "ratio": (float(b.cost) / float(a.cost)) if a is not None and b is not None else math.nan,
            "B_start": self.b_start, "met": sum(checks.values()), "targets": len(checks),
            "missed": " ".join(k for k, v in checks.items() if not v), "seconds": self.seconds,
        }


def paper_experiment(biped, guess_a=None, guess_b=None, speed: float = SPEED, nodes: int = NODES) -> Experiment:
    """Gaits A and B of ``biped`` by the splines at ``speed`` (see the module docstring). ``guess_a``,
    ``guess_b``: result files (or WarmStarts) to start A and B from; B also starts from this robot's A."""
    from gaitopt.problem.gait import gait_a, gait_b
    from gaitopt.solve.pipeline import Schedule, solve_gait

    t0 = time.perf_counter()
    warm = Schedule(method="spline", nodes=nodes, starts=1)

    def start(guess, problem):
        return guess.warm_start(problem.dyn) if isinstance(guess, ResultFile) else guess

    pa = gait_a(speed, biped=biped)
    try:
        a = solve_gait(pa, warm, guess=start(guess_a, pa))
    except (GaitoptError, RuntimeError):
        return Experiment(None, None, seconds=time.perf_counter() - t0, hip_spacing=biped.hip_spacing)
    candidates = []
    if guess_b is not None:
        pb = gait_b(speed, biped=biped)
        try:
            candidates.append(("guess", solve_gait(pb, warm, guess=start(guess_b, pb))))
        except (GaitoptError, RuntimeError):
            pass
    try:  # both toe rises from this robot's A (the short and the long rotation)
        rises = Schedule(method="spline", nodes=nodes)
        candidates.append(("A", solve_gait(gait_b(speed, biped=biped), rises, guess=a)))
    except (GaitoptError, RuntimeError):
        pass
    ra = ResultFile.from_outcome(a)
    if not candidates:
        return Experiment(ra, None, seconds=time.perf_counter() - t0, hip_spacing=biped.hip_spacing)
    b = select_best([o for _, o in candidates])
    name = next(n for n, o in candidates if o is b)
    return Experiment(ra, ResultFile.from_outcome(b), name, time.perf_counter() - t0, biped.hip_spacing)


def scan_values(params) -> list[tuple[str, float]]:
    """The one-at-a-time scan of :data:`~gaitopt.analysis.calibration.RANGES`: (range name, value) for
    each range's low and high end, except an end equal to the robot's own value (``params``: its
    :class:`~gaitopt.robot.params.RobotParams`; a symmetric range is read at its upper entry)."""
    out = []
    for name, lo, hi, _ in RANGES:
        entries = list(changes_of({name: 1.0}))
        entry = name if name in entries else next(e for e in entries if e.endswith(".upper"))
        base = get_value(params, entry)
        for v in (lo, hi):
            if not math.isclose(v, base, rel_tol=1e-9, abs_tol=1e-12):
                out.append((name, float(v)))
    return out


def run_variant(base_path: str, name: str | None, value: float, guess_a: str | None, guess_b: str | None,
                speed: float = SPEED, nodes: int = NODES) -> dict:
    """One row of a scan (a worker process's task: paths and numbers only): the experiment on the robot
    ``base_path`` with range ``name`` set to ``value`` (None: the robot itself), warm from the result
    files ``guess_a`` and ``guess_b``."""
    from gaitopt.analysis.variants import variant_biped
    from gaitopt.robot.model import load_biped

    with tempfile.TemporaryDirectory() as d:
        biped = load_biped(base_path) if name is None else variant_biped(base_path, changes_of({name: value}), d)
        ga = ResultFile.load(guess_a, biped=biped) if guess_a else None
        gb = ResultFile.load(guess_b, biped=biped) if guess_b else None
        e = paper_experiment(biped, ga, gb, speed, nodes)
    return {"parameter": name or "base", "value": value, **e.row()}


__all__ = ["Experiment", "paper_experiment", "scan_values", "run_variant", "SPEED", "NODES", "B_IMPULSE_SHARE"]
