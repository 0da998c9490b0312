"""Warm starts: an earlier optimum (a solve :class:`~gaitopt.solve.pipeline.Outcome` or a saved result
file) as the starting point of another solve, possibly at another speed, mesh or gait.

    from gaitopt.solve.warm import load_result
    guess = load_result("results/gait_A_1.00.json")            # or from_outcome(outcome)
    outcome = solve_gait(gait_a(1.1), nodes=20, guess=guess)     # one dt stage from it, no spline stage

A :class:`WarmStart` has what :func:`~gaitopt.solve.pipeline.solve_gait` reads from a guess:

* ``trajectory``: a :class:`~gaitopt.transcription.base.Trajectory` whose sampler interpolates the
  stored fine-grid samples t_i, q_i, v_i, a_i (s, rad, rad/s, rad/s^2) -- on [t_i, t_i+1] with
  h = t_i+1 - t_i and tau = (t - t_i) / h, q is the cubic Hermite interpolant of (q_i, v_i, q_i+1,
  v_i+1), v that of (v_i, a_i, v_i+1, a_i+1), a linear; so q, v, a are continuous, and exact for the
  cubic pieces of a dt optimum sampled at its own knots;
* ``values``: ``impact.V_plus`` (20, 1: the post-impact floating-base velocity, m/s and rad/s) and
  ``impact.impulse`` (6, 1: N.s, N.m.s) recomputed with the impact map (12) from the stored pre-impact
  state (q(T), v-), which the result file keeps (``trajectory.q[-1]``, ``impact.v_minus``).

The duals are not in a result file: a warm start is primal only (see ``lam_g`` in the sweep notes).
:func:`retimed` relabels the phases of a guess (same motion in time, other phase durations), so that
a gait with a toe phase can start from a flat-foot optimum and back.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitopt.errors import InputError
from gaitopt.transcription.base import Trajectory

NQ = 15


@dataclass
class WarmStart:
    """An earlier optimum to start from (see the module docstring); ``gait``, ``speed`` (m/s),
    ``cost`` (N^2.m.s) and ``source`` (file path or "outcome") say where it came from."""

    trajectory: Trajectory
    values: dict
    gait: str = ""
    speed: float = math.nan
    cost: float = math.nan
    source: str = ""
    impactless: bool = False
    info: dict = field(default_factory=dict, repr=False)


def hermite_sampler(t, q, v, a):
    """Sampler (times (n,) -> q, v, a, each (n, 15)) interpolating samples at increasing times ``t``
    (m,), duplicates allowed (a phase junction stored twice: the later sample is used from that time
    on); outside [t_0, t_m-1] the end samples' interpolants are extrapolated no further than the ends."""
    t = np.asarray(t, dtype=float).ravel()
    q, v, a = (np.asarray(x, dtype=float).reshape(len(t), NQ) for x in (q, v, a))
    keep = np.concatenate([np.diff(t) > 1e-12, [True]])  # of equal times keep the last
    t, q, v, a = t[keep], q[keep], v[keep], a[keep]
    if len(t) < 2:
        raise InputError("a warm start needs at least two trajectory samples")

    def sampler(ts):
        ts = np.clip(np.asarray(ts, dtype=float).ravel(), t[0], t[-1])
        k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, len(t) - 2)
        h = (t[k + 1] - t[k])[:, None]
        s = ((ts - t[k]) / h[:, 0])[:, None]
        s2, s3 = s * s, s * s * s
        h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        qs = h00 * q[k] + h10 * h * v[k] + h01 * q[k + 1] + h11 * h * v[k + 1]
        vs = h00 * v[k] + h10 * h * a[k] + h01 * v[k + 1] + h11 * h * a[k + 1]
        as_ = (1 - s) * a[k] + s * a[k + 1]
        return qs, vs, as_

    return sampler


def read_result(source) -> tuple[dict, str]:
    if isinstance(source, dict):
        return source, "dict"
    p = Path(source)
    if not p.is_file():
        raise InputError(f"warm-start file not found: {p}")
    try:
        return json.loads(p.read_text(encoding="utf-8")), str(p)
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read warm-start file {p}: {exc}") from None


def impact_values(dyn, q_end, v_minus) -> dict:
    """``impact.V_plus`` (20, 1) and ``impact.impulse`` (6, 1) of the impact map at (q(T), v-)."""
    Vp, imp = dyn.impact(np.asarray(q_end, dtype=float), np.asarray(v_minus, dtype=float))
    return {"impact.V_plus": np.array(Vp, dtype=float).reshape(-1, 1),
            "impact.impulse": np.array(imp, dtype=float).reshape(-1, 1)}


def load_result(source, dyn=None) -> WarmStart:
    """A :class:`WarmStart` from a result file written by ``gaitopt solve`` / ``gaitopt sweep`` (a path,
    or its parsed dict). ``dyn``: the :class:`~gaitopt.dynamics.symbolic.BipedDynamics` for the impact
    map (default: built from the result's own ``model.params``). A file without a trajectory (e.g. an
    infeasible point's) raises InputError."""
    d, where = read_result(source)
    try:
        tr = d["trajectory"]
        t = np.asarray(tr["t"], dtype=float)
        q, v, a = (np.asarray(tr[k], dtype=float) for k in ("q", "v", "a"))
        phases = list(tr["phase"])
        v_minus = np.asarray(d["impact"]["v_minus"], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{where} is not a gaitopt result with a trajectory ({exc})") from None
    if q.shape != (len(t), NQ) or v.shape != q.shape or a.shape != q.shape or len(phases) != len(t):
        raise InputError(f"{where}: trajectory arrays do not match (t {t.shape}, q {q.shape})")
    durations = {}
    for name in dict.fromkeys(phases):  # phases in order of appearance
        ts = t[[i for i, p in enumerate(phases) if p == name]]
        durations[name] = float(ts[-1] - ts[0])
    if dyn is None:
        dyn = _dynamics_of(d, where)
    traj = Trajectory(durations, hermite_sampler(t, q, v, a), np.unique(t))
    return WarmStart(traj, impact_values(dyn, q[-1], v_minus), str(d.get("gait", "")),
                     float(d.get("speed", math.nan)), float(d.get("cost", math.nan)), where,
                     bool(d.get("options", {}).get("impactless", False)), info={"status": d.get("status")})


def _dynamics_of(d: dict, where: str):
    from gaitopt.dynamics.symbolic import BipedDynamics
    from gaitopt.provenance import repo_root
    from gaitopt.robot.model import default_params_path, load_biped

    params = d.get("model", {}).get("params")
    path = default_params_path() if not params else Path(params)
    if not path.is_absolute():
        path = repo_root() / path
    if not path.is_file():
        raise InputError(f"{where}: robot parameter file {path} not found (pass dyn=)")
    return BipedDynamics(load_biped(path))


def from_outcome(outcome) -> WarmStart:
    """A :class:`WarmStart` from a solve's :class:`~gaitopt.solve.pipeline.Outcome` (its own interpolant
    and values; ``solve_gait(guess=outcome)`` works as well)."""
    from gaitopt.solve.pipeline import warm_values

    prob = outcome.problem
    return WarmStart(outcome.trajectory, warm_values(outcome.values), prob.name, prob.speed,
                     float(outcome.report.cost), "outcome", bool(prob.options.get("impactless", False)))


def retimed(guess: WarmStart, phases: dict[str, float]) -> WarmStart:
    """The same motion in time with other phases: ``phases`` maps each new phase name to its share of
    the step (shares summing to 1), e.g. ``{"flat": 0.7, "toe": 0.3}`` to start a gait with a toe phase
    from a flat-foot optimum (the toe joint then starts at 0 and the optimiser opens it), or
    ``{"flat": 1.0}`` for the converse (the toe angle is clipped to its flat-foot bound 0)."""
    shares = np.array(list(phases.values()), dtype=float)
    if not (np.all(shares > 0) and abs(shares.sum() - 1.0) < 1e-9):
        raise InputError(f"phase shares must be > 0 and sum to 1, got {phases}")
    T = guess.trajectory.T
    traj = Trajectory({k: float(s * T) for k, s in phases.items()}, guess.trajectory.sampler,
                      guess.trajectory.nodes)
    return WarmStart(traj, dict(guess.values), guess.gait, guess.speed, guess.cost, guess.source,
                     guess.impactless, dict(guess.info))


__all__ = ["WarmStart", "load_result", "read_result", "from_outcome", "retimed", "hermite_sampler", "impact_values"]
