"""Mesh refinement driven by the verification: split only the intervals where a constraint fails.

The constraints of a direct transcription hold at its points; the verification checks them on a grid
``factor`` times finer and lists every sample where one fails (:class:`~gaitopt.verify.report.Failure`).
A failure between the points is a discretisation error of the interval that holds it, so
:func:`refined_mesh` halves those intervals (Betts' error-driven refinement; GPOPS-II does the same
with its collocation error) and leaves the rest of the mesh alone: the NLP grows by a few intervals,
not by a factor of two. A failure that no interval holds (an event at the impact, the momentum balance)
is not local; :func:`refined_spec` then doubles every phase.

Where a failing sample sits on a knot, both intervals around it are split. The passive toe's drift
(its zero dynamics simulated between the points) is attributed to the toe intervals where the
residual torque Gamma_0 is largest (at least half its worst value on the fine grid).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gaitopt.transcription.mesh import MAX_INTERVALS, Mesh
from gaitopt.transcription.methods import MethodSpec

if TYPE_CHECKING:
    from gaitopt.solve.outcome import Outcome

STRATEGIES = ("local", "double")

#: the most refinements a schedule may ask for (``--refine``). Each splits only the failing intervals, so a
#: refinement costs a few dozen iterations (30-90 on the points below). In the committed sweep at
#: --refine 3 (as of 6d6ffdf), points between the maxima failed after their 3: gait A at 1.4 m/s
#: (the heel's ZMP row between the points, 4.2e-4 over its tolerance at 16 intervals) and gait B at
#: 2.0 m/s (the passive toe's drift). From those failed optima, 1 more refinement verified A at 1.4
#: (J 3759.5, 17 intervals, 8.7 s) and 2 more verified B at 2.0 (J 2717.1, toe 23, 27.8 s), A at 1.8
#: (J 9451.6) and impactless B at 1.8 (J 3139.7), points the sweep had reported above the maxima
MAX_REFINES = 8


def failing_intervals(outcome: "Outcome") -> dict[str, set[int]]:
    """phase -> the indices of its mesh intervals that hold a failing sample of a path constraint (and,
    for a failed passive-toe drift, the toe intervals of largest residual)."""
    mesh = outcome.method.mesh
    durations = outcome.trajectory.durations
    starts = dict(zip(durations, np.concatenate([[0.0], np.cumsum(list(durations.values()))])))
    out: dict[str, set[int]] = {name: set() for name in mesh.names}
    rep = outcome.report

    def add(phase: str, t: float) -> None:
        T = durations[phase]
        s = (t - starts[phase]) / T if T > 0 else 0.0
        k = mesh.knots(phase)
        i = mesh.interval_of(phase, s)
        out[phase].add(i)
        if i > 0 and abs(s - k[i]) <= 1e-9:  # on a knot: the interval before it too
            out[phase].add(i - 1)
        if i + 1 < len(k) - 1 and abs(s - k[i + 1]) <= 1e-9:
            out[phase].add(i + 1)

    for f in rep.failures:
        if f.phase in out:
            add(f.phase, f.t)
    drift = [n for n in rep.failed() if n.endswith("_drift")]
    if drift:
        toe = np.array([p == "toe" for p in rep.phase])
        if np.any(toe) and "toe" in out:
            r = np.abs(rep.tau[toe, 0])
            for t in np.asarray(rep.t)[toe][r >= 0.5 * r.max()]:
                add("toe", float(t))
    return {k: v for k, v in out.items() if v}


def refined_mesh(outcome: "Outcome") -> Mesh | None:
    """The outcome's mesh with its failing intervals halved (None if no failure is local, or nothing
    can be split: every failing interval at the finest fraction, or the phase at MAX_INTERVALS)."""
    mesh = outcome.method.mesh
    fails = failing_intervals(outcome)
    if not fails:
        return None
    new = mesh
    for phase, which in fails.items():
        new = new.split(phase, sorted(which))
    return None if new == mesh else new


def _nonlocal(outcome) -> bool:
    """Failures that no interval holds: events, the momentum balance."""
    path = {t.name for t in outcome.problem.path}
    return any(n not in path and not n.endswith("_drift") for n in outcome.report.failed())


def doubled_mesh(mesh: Mesh) -> Mesh | None:
    """Every interval of every phase halved (None beyond MAX_INTERVALS)."""
    if any(2 * len(f) > MAX_INTERVALS for _, f in mesh.phases):
        return None
    new = mesh
    for name, f in mesh.phases:
        new = new.split(name, range(len(f)))
    return new


def refined_spec(outcome: "Outcome", strategy: str = "local") -> MethodSpec | None:
    """The method spec of the next refinement of a dt outcome that failed its verification: "local"
    splits the failing intervals (and doubles the mesh if a failure is not local), "double" doubles
    every phase; None if nothing can be refined."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown refinement strategy {strategy!r} (expected one of {', '.join(STRATEGIES)})")
    mesh = outcome.method.mesh
    if mesh is None:
        return None
    if strategy == "double" or _nonlocal(outcome):
        new = doubled_mesh(mesh)
    else:
        new = refined_mesh(outcome)
    return None if new is None else MethodSpec("dt", outcome.method.nodes, outcome.method.grade, new)


__all__ = ["MAX_REFINES", "refined_mesh", "refined_spec", "failing_intervals", "doubled_mesh", "STRATEGIES"]
