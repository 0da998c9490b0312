"""Measurements of a solve, side by side in one run: per stage, iterations, time per iteration and where
it goes; per command, the wall time as a user sees it; the paper's way for comparison.

``scripts/benchmark.py`` prints these rows (ratios hold on a noisy machine; absolute times do not):

* :func:`stage_rows` -- one row per NLP stage of an outcome: the gait, method and mesh, start kind,
  Ipopt's status, iterations, wall time (s), ms per iteration, and per iteration the time in the
  Jacobian, the Lagrangian Hessian and in Ipopt itself (MUMPS included), and function evaluations per
  iteration (line-search trials);
* :func:`time_command` -- a ``gaitopt`` command in a fresh process (imports, model, build, solve,
  verification, file), its wall time and exit status;
* :func:`paper_row` -- the paper's method (SLSQP with finite differences on its splines,
  :mod:`gaitopt.baseline.paper_way`) on gait A.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time


def stage_rows(outcome, robot: str, extra: dict | None = None) -> list[dict]:
    """One row per stage of ``outcome`` (see the module docstring)."""
    rows = []
    for st in outcome.stages:
        r = st.result
        it = max(r.iterations, 1)
        t = r.timing
        calls = r.ipopt_stats.get("n_call_nlp_f")
        rows.append({
            "robot": robot, "gait": st.gait, "method": st.method.describe(), "start": st.start.value,
            "status": r.status, "iterations": r.iterations, "wall_s": r.wall_time, "build_s": st.build_time,
            "ms_per_iteration": 1000 * r.wall_time / it, "jac_ms": 1000 * t.get("jac_g", 0.0) / it,
            "hess_ms": 1000 * t.get("hess_l", 0.0) / it, "ipopt_ms": 1000 * t.get("ipopt", 0.0) / it,
            "evals_per_iteration": (calls / it) if calls is not None else None, "cost": r.cost,
            "elastic_scale": st.elastic_scale, **(extra or {})})
    return rows


def outcome_row(outcome, robot: str, wall: float, extra: dict | None = None) -> dict:
    """The whole solve: status, verified cost, stages, iterations, wall time (s, build and verification
    included)."""
    return {"robot": robot, "gait": outcome.problem.label, "status": outcome.status.value, "cost": outcome.cost,
            "stages": len(outcome.stages), "iterations": outcome.iterations, "wall_s": wall,
            "mesh": outcome.method.describe(), **(extra or {})}


def time_command(argv: list[str], env: dict | None = None, timeout: float = 3600.0) -> dict:
    """Run ``python -m gaitopt ARGV`` in a fresh process; its wall time (s), CPU time (s: user and system, of
    it and its worker processes), exit status and last line."""
    import resource

    r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "gaitopt", *argv], capture_output=True, text=True, timeout=timeout,
                       env={**os.environ, **(env or {})})
    wall, r1 = time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    lines = (p.stdout + p.stderr).strip().splitlines()
    return {"command": "gaitopt " + " ".join(argv), "wall_s": wall, "user_s": r1.ru_utime - r0.ru_utime,
            "system_s": r1.ru_stime - r0.ru_stime, "exit": p.returncode, "last": lines[-1] if lines else ""}


def paper_row(problem, nodes: int, max_iter: int, budget: float) -> dict:
    """The paper's way on ``problem`` (SLSQP, finite differences, its splines on 2 ``nodes`` + 1 points)."""
    from gaitopt.baseline import paper_way

    out = paper_way.run(problem, nodes, max_iter=max_iter, time_budget=budget)
    r = out.result
    return {"robot": "", "gait": problem.label, "method": f"paper (SLSQP, spline grid {nodes})", "start": "first_guess",
            "status": out.status, "iterations": r.iterations, "wall_s": out.pipeline_time, "cost": out.report.cost,
            "evaluations": r.evaluations}


__all__ = ["stage_rows", "outcome_row", "time_command", "paper_row"]
