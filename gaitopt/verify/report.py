"""The outcome of a verification: each named constraint's worst violation and the fine-grid samples
(see :func:`gaitopt.verify.check.verify`)."""

from __future__ import annotations

import math

from dataclasses import dataclass, field

import numpy as np

QUADRATURE = "composite Simpson per phase on the fine grid (3/8 rule on the last 3 intervals if odd)"


@dataclass
class Violation:
    """One named constraint's worst violation.

    value: max over samples and rows of ``max(lb - g, g - ub, 0) / scale`` (>= 0, the term's scaled
    units, see ``scale_note``). where: the sample and row of the worst point -- when the term is
    satisfied, of its tightest point (smallest margin), e.g. ``"t=0.213 s (flat), sw_knee"``.
    """

    name: str
    value: float
    where: str
    scale_note: str
    #: the term's own pass threshold (scaled units), if it states one; else the report's tolerance
    tolerance: float | None = None

    @property
    def reported_only(self) -> bool:
        """The term states no pass threshold (tolerance inf): its value is reported, never fails."""
        return self.tolerance == math.inf

    def passes(self, default: float) -> bool:
        return bool(self.value <= (default if self.tolerance is None else self.tolerance))


@dataclass(frozen=True)
class Failure:
    """A fine-grid sample where a path constraint exceeds its pass threshold: the term, the time (s)
    and phase of the sample, the scaled violation there. The mesh refinement splits the intervals
    that hold them (:mod:`gaitopt.solve.refine`)."""

    term: str
    t: float
    phase: str
    value: float


@dataclass
class VerificationReport:
    """Outcome of :func:`verify`, with the fine-grid samples for the result file.

    t (N,) s, phase (N,) names; q, v, a (N, nq) rad, rad/s, rad/s^2; tau (N, nq) N.m; wrench (N, 6)
    (N, N.m, world axes, about O_s); zmp (N, 2) m relative to O_s (NaN where |f_z| < 1e-9 m g). A phase
    junction appears twice (end of one phase, start of the next).
    impact: ``impulse`` (6,) and ``V_plus`` (nq + 5,) recomputed by Pinocchio, ``v_minus`` (nq,) the
    pre-impact chain velocity, ``v_plus`` (nq,) the relabeled post-impact chain velocity (0, E V+[6:]),
    ``V_plus_solver`` / ``impulse_solver`` the optimiser's values (or None). V_plus: recomputed (nq + 5,).
    cost: (1/d) int sum(tau[1:]^2) dt (N^2.m^2.s/m), d = step_length; cost_terms: every registered cost
    term, weight included (same units). mean_vertical_grf: (int f_z dt) / T (N).
    vertical_momentum_residual: (int f_z dt + I_z - m g T) / (m g T) (-), zero for a periodic gait
    (modelling note 7); it fails the report if its magnitude exceeds ``momentum_tolerance``.
    step_length: distance walked per step (m), half the two-step displacement (the second step mirrored
    in the landing foot's frame; the swing toe's x at landing when the foot lands untwisted); step_width:
    swing toe y at landing in the stance toe's frame (m); twist_deg: swing sole yaw at landing (deg);
    toe_angle_deg: max q0 over the step (deg).
    """

    max_violation: float
    violations: dict[str, Violation]
    tolerance: float
    passed: bool
    t: np.ndarray
    phase: list[str]
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    wrench: np.ndarray
    zmp: np.ndarray
    impact: dict
    V_plus: np.ndarray
    cost: float
    mean_vertical_grf: float
    vertical_momentum_residual: float
    step_length: float
    step_width: float
    twist_deg: float
    toe_angle_deg: float
    momentum_tolerance: float = 1e-3
    cost_terms: dict[str, float] = field(default_factory=dict)
    quadrature: str = QUADRATURE
    notes: list[str] = field(default_factory=list)
    #: every fine-grid sample where a path constraint fails (:class:`Failure`), in time order per term
    failures: list[Failure] = field(default_factory=list)

    def momentum_ok(self) -> bool:
        r = self.vertical_momentum_residual
        return bool(np.isfinite(r) and abs(r) <= self.momentum_tolerance)

    def failed(self) -> list[str]:
        """Names of the constraints violated by more than the tolerance (and ``"vertical_momentum"`` if
        the momentum balance is off by more than ``momentum_tolerance``)."""
        out = [n for n, v in self.violations.items() if not v.passes(self.tolerance)]
        if not self.momentum_ok():
            out.append("vertical_momentum")
        return out

    def summary(self) -> str:
        """One line per constraint, then the momentum check and the recomputed cost."""
        lines = [f"verification: {'PASSED' if self.passed else 'FAILED'}  max violation "
                 f"{self.max_violation:.3e} (tolerance {self.tolerance:.1e}), {len(self.t)} samples"]
        w = max([len(n) for n in self.violations] + [17])
        for n, v in self.violations.items():
            flag = "ok  " if v.passes(self.tolerance) else "FAIL"
            own = ("" if v.tolerance is None else ", reported (not a pass criterion)" if v.reported_only
                   else f", its tolerance {v.tolerance:.1e}")
            lines.append(f"  {n:<{w}s} {flag} {v.value:10.3e}  at {v.where}  [{v.scale_note}{own}]")
        flag = "ok  " if self.momentum_ok() else "FAIL"
        lines.append(f"  {'vertical_momentum':<{w}s} {flag} {self.vertical_momentum_residual:10.3e}  "
                     f"(int f_z dt + I_z - m g T) / (m g T), tolerance {self.momentum_tolerance:.0e}")
        lines.append(f"  cost (1/d) int tau'tau dt = {self.cost:.6g} N^2.m.s  (d = {self.step_length:.4f} m, "
                     f"{self.quadrature})")
        return "\n".join(lines)
