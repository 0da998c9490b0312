"""The result file of one solve (JSON; keys documented in the README, "Result files").

Everything is taken from the independent verification (Pinocchio, fine grid), not from the optimiser's
own expressions, except the cost that Ipopt minimised, which is reported beside the recomputed one.
"""

from __future__ import annotations

import numpy as np

from gaitopt.provenance import provenance, repo_root


def _rel(path) -> str:
    try:
        return str(path.resolve().relative_to(repo_root()))
    except ValueError:
        return str(path)


def vertical_force_means(t, fz, impulse_z, mg) -> tuple[float, float, float]:
    """Mean vertical ground force over a step (N), impulse included as a Dirac at the impact, the same
    without the impulse, and the impulse's share I_z / (m g T). For an exactly periodic gait the first
    equals m g (modelling note 7); the paper's 400.5 N for gait A (m g = 399.8 N) fits this reading,
    since the continuous part alone would exceed m g only with a negative impulse."""
    T = float(t[-1] - t[0])
    integral = float(np.trapezoid(fz, t))
    return (integral + impulse_z) / T, integral / T, impulse_z / (mg * T)


def outcome_to_dict(outcome) -> dict:
    """The JSON-ready dict of a solve :class:`~gaitopt.solve.pipeline.Outcome`."""
    prob, rep, fin = outcome.problem, outcome.report, outcome.final
    biped = prob.biped
    # the continuous part from the verification's own quadrature (Simpson per phase on the fine grid):
    # a trapezoid rule here put the momentum balance 1.8e-3 off on a gait A at N = 10
    I_z, T = float(rep.impact["impulse"][2]), float(rep.t[-1] - rep.t[0])
    mean_cont = float(rep.mean_vertical_grf)
    mean, share = mean_cont + I_z / T, I_z / (biped.mass * biped.gravity * T)
    durations = {"flat": 0.0, "toe": 0.0}
    durations.update(outcome.trajectory.durations)
    stats = fin.stats()
    out = {
        "gait": prob.name,
        "speed": prob.speed,
        "method": outcome.method,
        "status": outcome.status,
        "cost": rep.cost,
        "cost_optimiser": fin.result.cost,
        "cost_terms": fin.result.cost_terms,
        "step_length": rep.step_length,
        "step_width": rep.step_width,
        "durations": durations,
        "twist_deg": rep.twist_deg,
        "toe_angle_deg": rep.toe_angle_deg,
        "mean_vertical_grf": mean,
        "mean_vertical_grf_continuous": mean_cont,
        "vertical_impulse_share": share,
        "max_violation": rep.max_violation,
        "violations": {k: {"value": v.value, "where": v.where} for k, v in rep.violations.items()},
        "failed": rep.failed(),
        "solver": {
            "iterations": stats["iterations"],
            "wall_time_s": stats["wall_time_s"],
            "build_time_s": stats["build_time_s"],
            "return_status": stats["status"],
            "nodes": outcome.nodes,
            "stages": [s.stats() for s in outcome.stages],
        },
        "options": dict(prob.options),
        "constraints": {"path": prob.path.names(), "events": prob.events.names(), "costs": prob.costs.names()},
        "trajectory": {
            "t": rep.t,
            "phase": list(rep.phase),
            "q": rep.q,
            "v": rep.v,
            "a": rep.a,
            "tau": rep.tau,
            "ground_wrench": rep.wrench,
            "zmp": rep.zmp,
        },
        "impact": {k: rep.impact[k] for k in ("impulse", "v_minus", "v_plus")},
        "model": {"urdf": _rel(biped.urdf_path), "params": _rel(biped.params.path),
                  "joint_names": list(biped.joint_names), "mass": biped.mass},
    }
    out.update(provenance())
    return out


def summary(d: dict) -> str:
    """A one-screen text summary of a result dict."""
    lines = [
        f"gait {d['gait']} at {d['speed']:.2f} m/s, method {d['method']}: {d['status'].upper()}",
        f"  cost J = {d['cost']:.1f} N^2.m.s (optimiser {d['cost_optimiser']:.1f})",
        f"  step {d['step_length']:.3f} m x {d['step_width']:.3f} m in "
        + " + ".join(f"{k} {v:.3f} s" for k, v in d["durations"].items() if v > 0),
        f"  twist {d['twist_deg']:.2f} deg, toe angle {d['toe_angle_deg']:.2f} deg",
        f"  mean vertical GRF {d['mean_vertical_grf']:.1f} N incl. impulse "
        f"({d['mean_vertical_grf_continuous']:.1f} N continuous part; impulse share "
        f"{100 * d['vertical_impulse_share']:.1f} %), m g = {d['model']['mass'] * 9.81:.1f} N",
        f"  Ipopt: {d['solver']['return_status']}, {d['solver']['iterations']} iterations, "
        f"{d['solver']['wall_time_s']:.2f} s solve, {d['solver']['build_time_s']:.2f} s build",
        f"  verification (Pinocchio, 4x finer grid): max scaled violation {d['max_violation']:.2e}",
    ]
    worst = sorted(d["violations"].items(), key=lambda kv: -kv[1]["value"])[:3]
    lines += [f"    {k}: {v['value']:.2e} at {v['where']}" for k, v in worst]
    if d["failed"]:
        lines.append(f"  FAILED: {', '.join(d['failed'])}")
    return "\n".join(lines)


__all__ = ["outcome_to_dict", "summary", "vertical_force_means"]
