"""A gait problem: phases, the impact that ends the step, periodicity, constraints and costs by name.

The problem reads like the paper's (35): minimise J = (1/d) sum_phases int Gamma'Gamma dt subject to
path constraints on every phase, event constraints at the impact, and v = d / T. A transcription
(:mod:`gaitopt.transcription`) turns it into an NLP; nothing here knows the decision vector.

Example -- add a constraint and a cost term by name, with the model's CasADi Functions::

    from gaitopt.problem import gait_a
    prob = gait_a(speed=1.0)
    prob.add_path_constraint("trunk_pitch", lambda c: c.rotation("trunk_center")[0, 2],
                             lb=-0.087, ub=0.087)          # sin(pitch) within +-5 deg
    prob.add_cost("swing_height", lambda c: c.position("sw_sole")[2] ** 2, weight=1e3)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from gaitopt.errors import InputError
from gaitopt.problem import library as lib
from gaitopt.problem.terms import CostTerm, EventConstraint, PathConstraint, Registry


@dataclass(frozen=True)
class Phase:
    """A subphase of single support.

    name: "flat" (stance foot flat, q0 = 0, fully actuated) or "toe" (rotation about the stance toe,
    q0 free and passive). duration bounds in s.
    """

    name: str
    toe_free: bool
    duration_bounds: tuple[float, float] = (0.1, 1.5)


FLAT = Phase("flat", toe_free=False)
TOE = Phase("toe", toe_free=True)


@dataclass
class GaitProblem:
    """One step of a cyclic gait for a biped at an imposed speed (m/s)."""

    name: str
    biped: object
    dyn: object
    speed: float
    phases: tuple[Phase, ...]
    path: Registry = field(default_factory=Registry)
    events: Registry = field(default_factory=Registry)
    costs: Registry = field(default_factory=Registry)
    options: dict = field(default_factory=dict)

    # --- the problem API: terms by name --------------------------------------------------------------
    def add_path_constraint(self, name, fn, lb=0.0, ub=math.inf, scale=1.0, phases=None, doc="", margin=0.0):
        """``lb <= fn(ctx) <= ub`` at every collocation point; ``ctx`` is a
        :class:`~gaitopt.problem.terms.NodeContext` (q, v, a, tau, wrench, position(frame), ...).

        Nothing is imposed between the points, where the verification checks too: a constraint that
        becomes active needs a ``margin`` (same units as fn) by which the NLP tightens its bounds."""
        return self.path.add(PathConstraint(name, fn, lb, ub, scale, phases, doc, margin=margin))

    def add_event_constraint(self, name, fn, lb=0.0, ub=0.0, scale=1.0, doc=""):
        """``lb <= fn(ctx) <= ub`` once, at the impact; ``ctx`` is an EventContext."""
        return self.events.add(EventConstraint(name, fn, lb, ub, scale, doc))

    def add_cost(self, name, fn, weight=1.0, phases=None, doc=""):
        """Add ``weight * (1/d) int fn(ctx) dt`` to the cost."""
        return self.costs.add(CostTerm(name, fn, weight, phases, doc))

    def phase_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.phases)


def _check_speed(speed) -> float:
    try:
        v = float(speed)
    except (TypeError, ValueError):
        raise InputError(f"speed must be a number, got {speed!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"speed must be a finite number > 0 m/s, got {speed!r}")
    return v


def single_support_step(name, biped, dyn, speed, phases, clearance=0.02, trunk_roll_zero=False,
                        max_step_width=None) -> GaitProblem:
    """The common structure of gaits A and B: the paper's constraints on every phase, then the impact,
    the rear foot's takeoff and periodicity. Options: swing ``clearance`` at mid-step (m), the trunk's
    roll zero at the double support, an upper bound on the step width (m)."""
    if not (math.isfinite(clearance) and clearance >= 0):
        raise InputError(f"clearance must be >= 0 m, got {clearance!r}")
    if max_step_width is not None and not (math.isfinite(max_step_width) and max_step_width > 0):
        raise InputError(f"max step width must be > 0 m, got {max_step_width!r}")
    prob = GaitProblem(name, biped, dyn, _check_speed(speed), tuple(phases),
                       options={"clearance": clearance, "trunk_roll_zero": trunk_roll_zero,
                                "max_step_width": max_step_width})
    for term in (lib.torque_limits(biped), lib.joint_angle_limits(biped), lib.joint_velocity_limits(biped),
                 lib.flat_foot_contact(biped), lib.toe_line_contact(biped), lib.passive_toe(biped),
                 lib.swing_clearance(biped, clearance)):
        if any(term.applies(p) for p in prob.phase_names()):
            prob.path.add(term)
    for term in (lib.landing_flat(), lib.landing_approach(), lib.step_speed(), lib.impact_equations(biped), lib.impulse_validity(biped),
                 lib.rear_foot_takeoff(), lib.periodicity()):
        prob.events.add(term)
    if trunk_roll_zero:
        prob.events.add(lib.trunk_roll_zero())
    if max_step_width is not None:
        prob.events.add(lib.step_width_max(max_step_width))
    prob.costs.add(lib.torque_squared())
    return prob


def gait_a(speed: float = 1.0, biped=None, dyn=None, **options) -> GaitProblem:
    """Gait A (Section II-A1): flat-foot single support ended by a passive impact."""
    biped, dyn = _model(biped, dyn)
    return single_support_step("A", biped, dyn, speed, (FLAT,), **options)


def _model(biped, dyn):
    if biped is None:
        from gaitopt.robot.model import default_params_path, load_biped

        biped = load_biped(default_params_path())
    if dyn is None:
        from gaitopt.dynamics.symbolic import BipedDynamics

        dyn = BipedDynamics(biped)
    return biped, dyn


GAITS = {"A": gait_a}
