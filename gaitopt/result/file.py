"""The result file of one solve: a typed, versioned, validated JSON document, and its only reader and
writer.

    rf = ResultFile.from_outcome(outcome)          # after a solve
    rf.save("results/gait_A_1.00.json")            # atomic
    rf = ResultFile.load("results/gait_A_1.00.json", biped=biped)   # validated; joint names checked
    problem = rf.problem(biped)                    # the exact problem it was solved for
    guess = rf.warm_start(problem.dyn)             # to start another solve from it

Everything is taken from the independent verification (Pinocchio, fine grid), not from the
optimiser's own expressions, except the cost that Ipopt minimised, reported beside the recomputed one.
The keys are documented in the README ("Result files"); :data:`SCHEMA_VERSION` 2 adds ``spec`` and
``method`` (a :class:`~gaitopt.problem.spec.GaitSpec` and the exact
:class:`~gaitopt.transcription.methods.MethodSpec` with its mesh) in place of version 1's ``options``;
version 1 files still load. A robot's parameter file named inside a result must resolve inside the
repository's ``problems/`` (a result file is input from anyone: it must not make a command read
``/etc/passwd``), or the caller gives the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from gaitopt.errors import InputError
from gaitopt.problem.spec import GaitSpec
from gaitopt.provenance import relative_path
from gaitopt.result.schema import MAX_ABS, Reader, inside, one_line, read_json
from gaitopt.solve.outcome import Status
from gaitopt.transcription.methods import MethodSpec

SCHEMA_VERSION = 2
PHASES_OF_GAIT = {"A": ("flat",), "B": ("flat", "toe")}
#: plausible bounds of stored quantities (beyond them a file is corrupt, not a gait): durations s,
#: step length and width m, angles deg, joint coordinates rad (or rad/s, rad/s^2, N.m: MAX_ABS)
MAX_DURATION, MAX_LENGTH, MAX_ANGLE_DEG = 10.0, 10.0, 360.0


@dataclass(frozen=True, eq=False)  # arrays: compare fields, not objects
class TrajectoryData:
    """The verification grid: t (N,) s, phase (N,), q, v, a, tau (N, nq), ground_wrench (N, 6: fx, fy, fz
    N, mx, my, mz N.m at the stance toe, world axes), zmp (N, 2) m (NaN where f_z vanishes)."""

    t: np.ndarray
    phase: tuple[str, ...]
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    ground_wrench: np.ndarray
    zmp: np.ndarray

    def durations(self) -> dict[str, float]:
        """Each phase's duration from its samples (phases in order of appearance)."""
        out = {}
        for name in dict.fromkeys(self.phase):
            ts = self.t[[i for i, p in enumerate(self.phase) if p == name]]
            out[name] = float(ts[-1] - ts[0])
        return out


@dataclass(frozen=True, eq=False)  # arrays: compare fields, not objects
class ImpactData:
    """impulse (6,: N.s, N.m.s on the landing foot at its toe, world axes), v_minus (nq,) before the
    impact, v_plus (nq,) after it, relabeled (equals the trajectory's first velocity)."""

    impulse: np.ndarray
    v_minus: np.ndarray
    v_plus: np.ndarray


@dataclass(frozen=True)
class ModelInfo:
    """urdf, params: paths relative to the repository (or absolute); joint_names (nq,); mass kg."""

    urdf: str
    params: str
    joint_names: tuple[str, ...]
    mass: float


@dataclass(frozen=True, eq=False)  # arrays: compare fields, not objects
class ResultFile:
    """One solve's result (see the module docstring). ``trajectory`` and ``impact`` are None only for a
    sweep point whose every start failed (status "error")."""

    spec: GaitSpec
    method: MethodSpec
    status: Status
    cost: float
    model: ModelInfo
    trajectory: TrajectoryData | None = None
    impact: ImpactData | None = None
    cost_optimiser: float = math.nan
    cost_terms: dict = field(default_factory=dict)
    step_length: float = math.nan
    step_width: float = math.nan
    durations: dict = field(default_factory=dict)
    twist_deg: float = math.nan
    toe_angle_deg: float = math.nan
    mean_vertical_grf: float = math.nan
    mean_vertical_grf_continuous: float = math.nan
    vertical_impulse_share: float = math.nan
    max_violation: float = math.nan
    violations: dict = field(default_factory=dict)
    failed: tuple[str, ...] = ()
    solver: dict = field(default_factory=dict)
    constraints: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    sweep: dict | None = None
    path: Path | None = field(default=None, compare=False)

    # --- identity -----------------------------------------------------------------------------------
    @property
    def gait(self) -> str:
        return self.spec.gait

    @property
    def label(self) -> str:
        return self.spec.label

    @property
    def speed(self) -> float:
        return self.spec.speed

    @property
    def T(self) -> float:
        """Step duration (s)."""
        return float(sum(self.durations.values()))

    @property
    def iterations(self) -> int:
        return int(sum(int(s.get("iterations", 0)) for s in self.solver.get("stages", [])))

    @property
    def impactless(self) -> bool:
        return self.spec.impactless

    # --- construction -------------------------------------------------------------------------------
    @classmethod
    def from_outcome(cls, outcome) -> "ResultFile":
        """The result of a solve's :class:`~gaitopt.solve.outcome.Outcome`."""
        from gaitopt.provenance import provenance

        prob, rep, fin = outcome.problem, outcome.report, outcome.final
        biped = prob.biped
        # the continuous part from the verification's own quadrature (Simpson per phase on the fine grid)
        I_z, T = float(rep.impact["impulse"][2]), float(rep.t[-1] - rep.t[0])
        mean_cont = float(rep.mean_vertical_grf)
        durations = {"flat": 0.0, "toe": 0.0}
        durations.update(outcome.trajectory.durations)
        stages = [s.stats() for s in outcome.stages]
        solver = {"iterations": fin.result.iterations, "wall_time_s": fin.result.wall_time,
                  "build_time_s": fin.build_time, "return_status": fin.result.status, "nodes": outcome.method.coarsest(),
                  "stages": stages, "total_iterations": sum(s["iterations"] for s in stages),
                  "total_wall_time_s": sum(s["wall_time_s"] + s["build_time_s"] for s in stages)}
        return cls(
            spec=prob.spec, method=outcome.method, status=Status(outcome.status), cost=float(rep.cost),
            model=ModelInfo(relative_path(biped.urdf_path), relative_path(biped.source), tuple(biped.joint_names),
                            float(biped.mass)),
            trajectory=TrajectoryData(np.asarray(rep.t), tuple(rep.phase), rep.q, rep.v, rep.a, rep.tau, rep.wrench,
                                      rep.zmp),
            impact=ImpactData(*(np.asarray(rep.impact[k], dtype=float) for k in ("impulse", "v_minus", "v_plus"))),
            cost_optimiser=float(fin.result.cost), cost_terms=dict(fin.result.cost_terms),
            step_length=float(rep.step_length), step_width=float(rep.step_width), durations=durations,
            twist_deg=float(rep.twist_deg), toe_angle_deg=float(rep.toe_angle_deg),
            mean_vertical_grf=mean_cont + I_z / T, mean_vertical_grf_continuous=mean_cont,
            vertical_impulse_share=impulse_share(I_z, biped.mass * biped.gravity, T),
            max_violation=float(rep.max_violation),
            violations={k: {"value": v.value, "where": v.where} for k, v in rep.violations.items()},
            failed=tuple(rep.failed()), solver=solver,
            constraints={"path": prob.path.names(), "events": prob.events.names(), "costs": prob.cost_names()},
            provenance=provenance())

    @classmethod
    def error_point(cls, spec: GaitSpec, model: ModelInfo, message: str) -> "ResultFile":
        """A sweep point whose every start failed: its spec and the error, no trajectory."""
        from gaitopt.provenance import provenance

        return cls(spec=spec, method=MethodSpec(), status=Status.ERROR, cost=math.nan, model=model,
                   failed=(message,), provenance=provenance())

    def with_sweep(self, sweep: dict) -> "ResultFile":
        return replace(self, sweep=dict(sweep))

    # --- the problem and the warm start -------------------------------------------------------------
    def robot_path(self) -> Path:
        """The robot's parameter file named in the result, resolved inside the repository's ``problems/``
        (InputError otherwise: a result from elsewhere must not make gaitopt read arbitrary files)."""
        from gaitopt.provenance import problems_dir, repo_root

        p = Path(self.model.params)
        p = p if p.is_absolute() else repo_root() / p
        where = self.path or "result"
        named = repr(self.model.params) if len(self.model.params) <= 200 else repr(self.model.params[:200]) + "..."
        if not inside(p, problems_dir()):
            raise InputError(one_line(f"{where}: 'model.params' {named} is not inside {problems_dir()} "
                                      "(pass the robot with --robot)"))
        try:
            found = p.is_file()
        except OSError:  # e.g. a name too long
            found = False
        if not found:
            raise InputError(one_line(f"{where}: 'model.params' {named}: robot parameter file not found "
                                      "(pass the robot with --robot)"))
        return p

    def biped(self):
        """The robot named in the result (:meth:`robot_path`), its joint names checked."""
        from gaitopt.robot.model import load_biped

        b = load_biped(self.robot_path())
        self.check_robot(b)
        return b

    def check_robot(self, biped) -> None:
        """InputError unless the result's joints are ``biped``'s, in order (a guess for another chain must
        be refused, never mapped)."""
        if tuple(self.model.joint_names) != tuple(biped.joint_names):
            raise InputError(f"{self.path or 'result'}: 'model.joint_names' do not match the joints of the robot "
                             f"{biped.source}")

    def problem(self, biped=None, dyn=None):
        """The problem this result was solved for, on ``biped`` (default: the result's own robot)."""
        biped = biped if biped is not None else self.biped()
        self.check_robot(biped)
        return self.spec.problem(biped, dyn)

    def planned_trajectory(self):
        """The stored fine-grid samples as a :class:`~gaitopt.transcription.base.Trajectory` (cubic Hermite
        between the samples, :func:`gaitopt.solve.warm.hermite_sampler`); None without a trajectory."""
        from gaitopt.solve.warm import hermite_sampler
        from gaitopt.transcription.base import Trajectory

        tr = self.trajectory
        if tr is None:
            return None
        return Trajectory(tr.durations(), hermite_sampler(tr.t, tr.q, tr.v, tr.a), np.unique(tr.t))

    def warm_start(self, dyn):
        """A :class:`~gaitopt.solve.warm.WarmStart` from the stored fine-grid samples (see
        :mod:`gaitopt.solve.warm`); V+ and the impulse recomputed by ``dyn``'s impact map."""
        from gaitopt.solve.warm import WarmStart, impact_values

        tr = self.trajectory
        if tr is None or self.impact is None:
            raise InputError(f"{self.path or 'result'} has no trajectory to start from (status {self.status.value})")
        if tuple(self.model.joint_names) != tuple(dyn.biped.joint_names):
            raise InputError(f"{self.path or 'result'}: 'model.joint_names' do not match the joints of the robot "
                             f"{dyn.biped.source}")
        traj = self.planned_trajectory()
        values = impact_values(dyn, tr.q[-1], self.impact.v_minus)
        if not all(np.all(np.isfinite(v)) for v in values.values()):
            raise InputError(f"{self.path or 'result'}: the impact map at its final state is not finite")
        return WarmStart(traj, values, [], self.label, self.speed, self.cost, str(self.path or "result"))

    # --- JSON ---------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        tr, im = self.trajectory, self.impact
        d = {
            "schema_version": SCHEMA_VERSION, "gait": self.gait, "label": self.label, "speed": self.speed,
            "method": self.method.name, "mesh": self.method.to_dict(), "spec": self.spec.to_dict(),
            "status": self.status.value, "cost": self.cost, "cost_optimiser": self.cost_optimiser,
            "cost_terms": self.cost_terms, "step_length": self.step_length, "step_width": self.step_width,
            "durations": self.durations, "twist_deg": self.twist_deg, "toe_angle_deg": self.toe_angle_deg,
            "mean_vertical_grf": self.mean_vertical_grf,
            "mean_vertical_grf_continuous": self.mean_vertical_grf_continuous,
            "vertical_impulse_share": self.vertical_impulse_share, "max_violation": self.max_violation,
            "violations": self.violations, "failed": list(self.failed), "solver": self.solver,
            "constraints": self.constraints,
            "trajectory": None if tr is None else {
                "t": tr.t, "phase": list(tr.phase), "q": tr.q, "v": tr.v, "a": tr.a, "tau": tr.tau,
                "ground_wrench": tr.ground_wrench, "zmp": tr.zmp},
            "impact": None if im is None else {"impulse": im.impulse, "v_minus": im.v_minus, "v_plus": im.v_plus},
            "model": {"urdf": self.model.urdf, "params": self.model.params, "joint_names": list(self.model.joint_names),
                      "mass": self.model.mass},
            **self.provenance,
        }
        if self.sweep is not None:
            d["sweep"] = self.sweep
        return d

    def save(self, path) -> Path:
        """Write the file atomically (:func:`gaitopt.io.atomic_write_json`)."""
        from gaitopt.io import atomic_write_json

        return atomic_write_json(path, self.to_dict())

    @classmethod
    def load(cls, path, biped=None) -> "ResultFile":
        """Read and validate ``path`` (:func:`from_dict`); with ``biped``, its joint names are checked."""
        rf = cls.from_dict(read_json(path), str(path), biped)
        return replace(rf, path=Path(path))

    @classmethod
    def from_dict(cls, d, where: str = "result", biped=None) -> "ResultFile":
        from gaitopt.result.parse import parse_result

        try:
            rf = parse_result(cls, d, Reader(where))
        except InputError as e:  # the spec's and the method's own checks may quote a key with a newline
            raise InputError(one_line(str(e))) from None
        if biped is not None:
            rf.check_robot(biped)
        return rf


def impulse_share(I_z: float, mg: float, T: float) -> float:
    """The landing's vertical impulse as a share of the weight's momentum over the step, I_z / (m g T)."""
    return float(I_z) / (float(mg) * float(T)) if mg > 0 and T > 0 else math.nan


__all__ = ["ResultFile", "TrajectoryData", "ImpactData", "ModelInfo", "SCHEMA_VERSION", "impulse_share", "MAX_ABS"]
