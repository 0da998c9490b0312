"""A one-screen text summary of a result (what ``gaitopt solve`` prints)."""

from __future__ import annotations

import math

from gaitopt.analysis.smoothness import result_torque_variation
from gaitopt.result.file import ResultFile


def summary(rf: ResultFile) -> str:
    """The gait, its cost, step, timing, impulse, Ipopt's last stage and the verification's worst rows."""
    s = {k: math.nan if v is None else v for k, v in rf.solver.items()}  # null: a time not recorded
    lines = [
        f"gait {rf.label} at {rf.speed:.2f} m/s, method {rf.method.describe()}: {rf.status.value.upper()}",
        f"  cost J = {rf.cost:.1f} N^2.m.s (optimiser {rf.cost_optimiser:.1f})",
        f"  step {rf.step_length:.3f} m x {rf.step_width:.3f} m in "
        + " + ".join(f"{k} {v:.3f} s" for k, v in rf.durations.items() if v > 0),
        f"  twist {rf.twist_deg:.2f} deg, toe angle {rf.toe_angle_deg:.2f} deg",
        f"  mean vertical GRF {rf.mean_vertical_grf:.1f} N incl. impulse "
        f"({rf.mean_vertical_grf_continuous:.1f} N continuous part; impulse share "
        f"{100 * rf.vertical_impulse_share:.1f} %), m g = {rf.model.mass * 9.81:.1f} N",
        f"  Ipopt (last stage): {s.get('return_status')}, {s.get('iterations')} iterations, "
        f"{s.get('wall_time_s', math.nan):.2f} s solve, {s.get('build_time_s', math.nan):.2f} s build; all "
        f"{len(s.get('stages', []))} stages: {s.get('total_iterations', 0)} iterations, "
        f"{s.get('total_wall_time_s', math.nan):.1f} s",
        f"  verification (Pinocchio, finer grid): max scaled violation {rf.max_violation:.2e}",
    ]
    worst = sorted(rf.violations.items(), key=lambda kv: -(kv[1]["value"] or 0.0))[:3]
    lines += [f"    {k}: {v['value']:.2e} at {v['where']}" for k, v in worst]
    if rf.trajectory is not None and len(rf.trajectory.t) > 1:
        w = result_torque_variation(rf).worst(2)
        lines.append("  torques' total variation / range (worst): " + ", ".join(f"{j} {r:.1f}" for j, r in w))
    if rf.failed:
        lines.append(f"  FAILED: {', '.join(rf.failed)}")
    return "\n".join(lines)


__all__ = ["summary"]
