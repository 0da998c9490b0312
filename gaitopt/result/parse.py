"""Parse and validate a result document into a :class:`~gaitopt.result.file.ResultFile`.

Every key is checked for what it must be -- types, shapes, finite and plausible values, the gait and its
phases, the trajectory's times and phases consistent with the durations -- and anything else is an
:class:`~gaitopt.errors.InputError` of one line naming the file and the key. Version 1 documents (no
``schema_version``: the ``options`` dict, the method by name) are read too.
"""

from __future__ import annotations

import math

import numpy as np

from gaitopt.errors import InputError
from gaitopt.problem.spec import MAX_SPEED, GaitSpec
from gaitopt.result.schema import MAX_ABS, Reader
from gaitopt.solve.outcome import Status
from gaitopt.transcription.mesh import MAX_INTERVALS
from gaitopt.transcription.methods import METHOD_NAMES, MethodSpec

#: the most chain coordinates a robot may have (a humanoid leg pair with a passive toe has 13-15)
MAX_NQ = 64
#: the most samples a stored trajectory may have
MAX_SAMPLES = 100_000
#: rad, the largest joint coordinate of a stored trajectory (two turns: beyond any joint's range)
MAX_ANGLE_RAD = 4 * math.pi
V1_OPTIONS = ("clearance", "trunk_roll_zero", "max_step_width", "impactless", "toe_angle_range", "max_impulse_share")
#: the JSON type of each GaitSpec field ("pair": [lo, hi]); GaitSpec itself checks the values, but would
#: convert a string "0.3" or a boolean where a number belongs
SPEC_TYPES = {"gait": "string", "speed": "number", "impactless": "bool", "clearance": "number",
              "trunk_roll_zero": "bool", "max_step_width": "number", "toe_angle_range": "pair",
              "max_impulse_share": "number", "max_trunk_tilt": "number",
              "torque_rate": "number", "leg_gap": "number", "torque_rate_between": "bool"}


def parse_result(cls, d, r: Reader):
    from gaitopt.result.file import (
        MAX_ANGLE_DEG,
        MAX_DURATION,
        MAX_LENGTH,
        PHASES_OF_GAIT,
        ImpactData,
        TrajectoryData,
    )

    r.obj(d, "top level")
    version = d.get("schema_version", 1)
    if version not in (1, 2) or isinstance(version, bool):
        r.fail("schema_version", f"must be 1 or 2, got {version!r}")
    gait = r.string(r.get(d, "gait", "gait"), "gait", tuple(PHASES_OF_GAIT))
    speed = r.number(r.get(d, "speed", "speed"), "speed", 0.0, MAX_SPEED)
    if speed <= 0:
        r.fail("speed", "must be > 0")
    spec = _spec(d, r, version, gait, speed)
    method = _method(d, r, version, PHASES_OF_GAIT[gait])
    status = Status(r.string(r.get(d, "status", "status"), "status", tuple(s.value for s in Status)))
    model = _model(r.obj(r.get(d, "model", "model"), "model"), r)
    nq = len(model.joint_names)

    tr = r.get(d, "trajectory", "trajectory", None)
    if tr is None and status is not Status.ERROR:
        raise InputError(f"{r.where}: missing key 'trajectory' (status {status.value})")
    trajectory = impact = None
    if tr is not None:
        trajectory = _trajectory(r.obj(tr, "trajectory"), r, nq, PHASES_OF_GAIT[gait], TrajectoryData)
        im = r.obj(r.get(d, "impact", "impact"), "impact")
        impact = ImpactData(r.array(r.get(im, "impulse", "impact.impulse"), "impact.impulse", (6,)),
                            r.array(r.get(im, "v_minus", "impact.v_minus"), "impact.v_minus", (nq,)),
                            r.array(r.get(im, "v_plus", "impact.v_plus"), "impact.v_plus", (nq,)))
    durations = _durations(d, r, gait, PHASES_OF_GAIT[gait], MAX_DURATION, trajectory)

    def num(key, lo=-MAX_ABS, hi=MAX_ABS):
        return _nan(r.number(d.get(key), key, lo, hi, optional=True))

    return cls(
        spec=spec, method=method, status=status, cost=num("cost", 0.0), model=model, trajectory=trajectory,
        impact=impact, cost_optimiser=num("cost_optimiser"), cost_terms=_numbers(d.get("cost_terms", {}), "cost_terms", r),
        step_length=num("step_length", -MAX_LENGTH, MAX_LENGTH), step_width=num("step_width", -MAX_LENGTH, MAX_LENGTH),
        durations=durations, twist_deg=num("twist_deg", -MAX_ANGLE_DEG, MAX_ANGLE_DEG),
        toe_angle_deg=num("toe_angle_deg", -MAX_ANGLE_DEG, MAX_ANGLE_DEG), mean_vertical_grf=num("mean_vertical_grf"),
        mean_vertical_grf_continuous=num("mean_vertical_grf_continuous"),
        vertical_impulse_share=num("vertical_impulse_share"), max_violation=num("max_violation", 0.0, math.inf),
        violations=_violations(d.get("violations", {}), r), failed=_strings(d.get("failed", []), "failed", r),
        solver=_solver(d.get("solver", {}), r), constraints=_constraints(d.get("constraints", {}), r),
        provenance=_provenance(d, r), sweep=r.obj(d["sweep"], "sweep") if d.get("sweep") is not None else None)


def _nan(x):
    return math.nan if x is None else x


def _spec(d, r: Reader, version: int, gait: str, speed: float) -> GaitSpec:
    if version >= 2:
        s = r.obj(r.get(d, "spec", "spec"), "spec")
        _spec_types(s, "spec", r)
        spec = GaitSpec.from_dict(s, f"{r.where}: 'spec'")
        if spec.gait != gait or abs(spec.speed - speed) > 1e-12 * max(1.0, speed):
            r.fail("spec", f"gait {spec.gait} at {spec.speed} m/s does not match 'gait' {gait} and 'speed' {speed}")
        return spec
    opts = d.get("options")
    opts = {} if opts is None else opts  # 0, "" or [] are not "no options": refused below
    if not isinstance(opts, dict):
        r.fail("options", "must be an object")
    extra = sorted(set(opts) - set(V1_OPTIONS))
    if extra:
        r.fail("options", f"has unknown key(s) {', '.join(map(str, extra))}")
    _spec_types(opts, "options", r)
    kw = {k: v for k, v in opts.items() if v is not None or k in ("max_step_width", "max_impulse_share")}
    if isinstance(kw.get("toe_angle_range"), list):
        kw["toe_angle_range"] = tuple(kw["toe_angle_range"])
    try:
        return GaitSpec(gait, speed, **kw)
    except (InputError, TypeError) as e:
        raise InputError(f"{r.where}: 'options': {' '.join(str(e).split())}") from None


def _spec_types(s: dict, key: str, r: Reader) -> None:
    for k, v in s.items():
        want = SPEC_TYPES.get(k)
        if v is None or want is None:  # None: the default (GaitSpec says if it may be); unknown: refused there
            continue
        if want == "bool" and not isinstance(v, bool):
            r.fail(f"{key}.{k}", f"must be true or false, got {v!r}"[:120])
        elif want == "string":
            r.string(v, f"{key}.{k}")
        elif want == "number":
            r.number(v, f"{key}.{k}")
        elif want == "pair":
            r.array(v, f"{key}.{k}", (2,))


def _method(d, r: Reader, version: int, phases: tuple[str, ...]) -> MethodSpec:
    if version >= 2:
        from gaitopt.transcription.spline import TOE_MODES

        mesh = r.get(d, "mesh", "mesh")
        if isinstance(mesh, dict) and isinstance(mesh.get("mesh"), dict):  # fractions: numbers (no int overflow)
            for name, f in mesh["mesh"].items():
                r.array(f, f"mesh.mesh.{name}", (None,), 0.0, 1.0)
        m = MethodSpec.from_dict(mesh, f"{r.where}: 'mesh'")
        if isinstance(m.nodes, tuple) and sorted(k for k, _ in m.nodes) != sorted(phases):
            r.fail("mesh.nodes", f"must give the intervals of the phases {', '.join(phases)}, "
                                 f"got {', '.join(repr(k) for k, _ in m.nodes) or 'none'}")
        if m.mesh is not None and m.mesh.names != phases:
            r.fail("mesh.mesh", f"must give the phases {', '.join(phases)} in order, "
                                f"got {', '.join(map(repr, m.mesh.names))}")
        if m.toe not in TOE_MODES:
            r.fail("mesh.toe", f"must be one of {', '.join(TOE_MODES)}, got {m.toe!r}"[:160])
        return m
    name = r.string(d.get("method", "dt"), "method", METHOD_NAMES)
    solver = d.get("solver") or {}
    nodes = solver.get("nodes", 20) if isinstance(solver, dict) else 20
    return MethodSpec(name, r.integer(nodes, "solver.nodes", 1, MAX_INTERVALS))


def _model(m: dict, r: Reader):
    from gaitopt.result.file import ModelInfo

    names = r.get(m, "joint_names", "model.joint_names")
    if not isinstance(names, list) or not 2 <= len(names) <= MAX_NQ:
        r.fail("model.joint_names", f"must be a list of 2 to {MAX_NQ} joint names")
    names = r.strings(names, "model.joint_names")
    if len(set(names)) != len(names):
        r.fail("model.joint_names", "has duplicate names")
    urdf = r.string(r.get(m, "urdf", "model.urdf"), "model.urdf")
    params = r.string(m.get("params", ""), "model.params")
    if not urdf:
        r.fail("model.urdf", "must be a non-empty string")
    return ModelInfo(urdf, params, names, r.number(r.get(m, "mass", "model.mass"), "model.mass", 1e-3, 1e4))


def _trajectory(tr: dict, r: Reader, nq: int, phases: tuple[str, ...], TrajectoryData):
    t = r.array(r.get(tr, "t", "trajectory.t"), "trajectory.t", (None,), 0.0, 1e3)
    n = len(t)
    if not 2 <= n <= MAX_SAMPLES:
        r.fail("trajectory.t", f"needs 2 to {MAX_SAMPLES} samples, got {n}")
    if np.any(np.diff(t) < 0) or not t[-1] - t[0] > 0:
        r.fail("trajectory.t", "must be non-decreasing and span a positive duration")
    ph = r.get(tr, "phase", "trajectory.phase")
    if not isinstance(ph, list) or len(ph) != n or not all(isinstance(p, str) for p in ph):
        r.fail("trajectory.phase", f"must be a list of {n} phase names")
    bad = sorted(set(ph) - set(phases))
    if bad:
        r.fail("trajectory.phase", f"has phase(s) {', '.join(bad)} not of the gait (expected {', '.join(phases)})")
    runs = [p for i, p in enumerate(ph) if i == 0 or ph[i - 1] != p]
    if tuple(runs) != phases:
        r.fail("trajectory.phase", f"runs {runs} are not the gait's phases {list(phases)} in order")
    arrays = {k: r.array(r.get(tr, k, f"trajectory.{k}"), f"trajectory.{k}", (n, c), -bound, bound)
              for k, c, bound in (("q", nq, MAX_ANGLE_RAD), ("v", nq, MAX_ABS), ("a", nq, MAX_ABS), ("tau", nq, MAX_ABS),
                                  ("ground_wrench", 6, MAX_ABS))}
    # NaN (null) where the vertical force vanishes; infinite or absurd values are refused
    z = r.array(r.get(tr, "zmp", "trajectory.zmp"), "trajectory.zmp", (n, 2), allow_nan=True)
    return TrajectoryData(t, tuple(ph), arrays["q"], arrays["v"], arrays["a"], arrays["tau"], arrays["ground_wrench"], z)


def _durations(d, r: Reader, gait: str, phases, max_duration: float, trajectory) -> dict:
    dur = d.get("durations")
    if not dur and dur is not False and not isinstance(dur, (int, float)):  # None or {}: from the samples
        if dur is not None and not isinstance(dur, dict):
            r.fail("durations", "must be an object")
        return trajectory.durations() if trajectory is not None else {}
    r.obj(dur, "durations")
    out = {}
    for k, v in dur.items():
        if k not in ("flat", "toe"):
            r.fail("durations", f"has unknown phase {k!r}")
        out[k] = r.number(v, f"durations.{k}", 0.0, max_duration)
    if trajectory is not None or out:  # an error point (no trajectory) may have none
        for p in phases:
            if not out.get(p, 0.0) > 0:
                r.fail(f"durations.{p}", f"must be > 0 for gait {gait}")
    for p in set(out) - set(phases):
        if out[p] != 0.0:
            r.fail(f"durations.{p}", f"must be 0 for gait {gait}")
    if trajectory is not None:
        span = float(trajectory.t[-1] - trajectory.t[0])
        total = sum(out.values())
        if abs(span - total) > 1e-6 * max(1.0, total):
            r.fail("durations", f"sum to {total:.6g} s, but the trajectory spans {span:.6g} s")
    return out


def _numbers(x, key: str, r: Reader) -> dict:
    r.obj(x, key)
    return {str(k): _nan(r.number(v, f"{key}.{k}", optional=True)) for k, v in x.items()}


def _strings(x, key: str, r: Reader) -> tuple[str, ...]:
    return r.strings(x, key)


def _violations(x, r: Reader) -> dict:
    r.obj(x, "violations")
    out = {}
    for k, v in x.items():
        v = r.obj(v, f"violations.{k}")
        out[str(k)] = {"value": _nan(r.number(v.get("value"), f"violations.{k}.value", 0.0, math.inf, optional=True)),
                       "where": r.string(v.get("where", ""), f"violations.{k}.where")}
    return out


def _solver(x, r: Reader) -> dict:
    r.obj(x, "solver")
    stages = x.get("stages", [])
    if not isinstance(stages, list) or not all(isinstance(s, dict) for s in stages):
        r.fail("solver.stages", "must be a list of objects")
    for i, s in enumerate(stages):
        r.integer(s.get("iterations", 0), f"solver.stages[{i}].iterations", 0, 10**7)
    for k in ("iterations", "total_iterations"):
        if k in x:
            r.integer(x[k], f"solver.{k}", 0, 10**7)
    for k in ("wall_time_s", "build_time_s", "total_wall_time_s"):  # formatted by the summary
        r.number(x.get(k), f"solver.{k}", 0.0, MAX_ABS, optional=True)
    if x.get("nodes") is not None:
        r.integer(x["nodes"], "solver.nodes", 1, MAX_INTERVALS)
    return x


def _constraints(x, r: Reader) -> dict:
    r.obj(x, "constraints")
    return {str(k): list(r.strings(v, f"constraints.{k}")) for k, v in x.items()}


def _provenance(d, r: Reader) -> dict:
    return {k: r.string(d.get(k, ""), k) for k in ("gaitopt_version", "git_commit", "created")}


__all__ = ["parse_result"]
