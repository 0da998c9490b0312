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
from copy import copy
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np

from gaitopt.errors import InputError
from gaitopt.problem import library as lib
from gaitopt.problem.spec import DEFAULT_TOE_ANGLE_RANGE, GaitSpec  # noqa: F401 (re-exported)
from gaitopt.problem.terms import CostTerm, EventConstraint, PathConstraint, Registry

if TYPE_CHECKING:
    from gaitopt.dynamics.symbolic import BipedDynamics
    from gaitopt.robot.model import Biped


@dataclass(frozen=True)
class Phase:
    """A subphase of single support, named by its contact mode (terms select phases by that name).

    name: "flat" (stance foot flat, q0 = 0, fully actuated) or "toe" (rotation about the stance toe,
    q0 free and passive). duration bounds in s.
    """

    name: str
    duration_bounds: tuple[float, float] = (0.05, 1.5)
    #: relative weight of this phase in the step fraction sigma (:meth:`GaitProblem.step_fraction`)
    weight: float = 1.0

    def __post_init__(self):
        if self.name not in CONTACT_MODES:
            raise ValueError(f"unknown contact mode {self.name!r} (expected one of {CONTACT_MODES})")

    @property
    def toe_free(self) -> bool:
        """The toe coordinate q0 is a (passive) degree of freedom in this phase."""
        return self.name == "toe"


CONTACT_MODES = ("flat", "toe")
#: The durations' bounds only keep the mesh non-degenerate; none is active at the optima we know
#: (gait A at 1 m/s: 0.151 s; gait B: 0.075 + 0.049 s, with a lower bound of 0.1 s on the flat
#: subphase it sat on it).
FLAT = Phase("flat", duration_bounds=(0.05, 1.5))
#: the toe subphase is a fifth of the step fraction that the swing clearance profile follows
TOE = Phase("toe", duration_bounds=(0.02, 1.0), weight=0.25)


@dataclass
class GaitProblem:
    """One step of a cyclic gait for a biped at an imposed speed: its :class:`~gaitopt.problem.spec.GaitSpec`
    (gait, speed m/s, options), the robot and its dynamics, the phases, and the terms by name."""

    name: str
    biped: "Biped"
    dyn: "BipedDynamics"
    speed: float
    phases: tuple[Phase, ...]
    path: Registry = field(default_factory=Registry)
    events: Registry = field(default_factory=Registry)
    costs: Registry = field(default_factory=Registry)
    #: penalties on the rate of change of a per-point vector, e.g. the torques (:class:`~gaitopt.problem.terms.RateCost`)
    rates: Registry = field(default_factory=Registry)
    spec: GaitSpec = field(default_factory=GaitSpec)
    #: a term was added by hand (the problem is more than its spec: it cannot be rebuilt from it, e.g. in
    #: a worker process)
    custom: bool = False

    # --- the problem API: terms by name --------------------------------------------------------------
    def add_path_constraint(self, name, fn, lb=0.0, ub=math.inf, scale=1.0, phases=None, doc="", margin=0.0):
        """``lb <= fn(ctx) <= ub`` at every collocation point; ``ctx`` is a
        :class:`~gaitopt.problem.terms.NodeContext` (q, v, a, tau, wrench, position(frame), ...).

        Nothing is imposed between the points, where the verification checks too: a constraint that
        becomes active needs a ``margin`` (same units as fn) by which the NLP tightens its bounds."""
        self.custom = True
        return self.path.add(PathConstraint(name, fn, lb, ub, scale, phases, doc, margin=margin))

    def add_event_constraint(self, name, fn, lb=0.0, ub=0.0, scale=1.0, doc=""):
        """``lb <= fn(ctx) <= ub`` once, at the impact; ``ctx`` is an EventContext."""
        self.custom = True
        return self.events.add(EventConstraint(name, fn, lb, ub, scale, doc))

    def add_cost(self, name, fn, weight=1.0, phases=None, doc=""):
        """Add ``weight * (1/d) int fn(ctx) dt`` to the cost."""
        self.custom = True
        return self.costs.add(CostTerm(name, fn, weight, phases, doc))

    @property
    def label(self) -> str:
        """"A", "B" or "B-impactless" (:attr:`GaitSpec.label`)."""
        return self.spec.label

    @property
    def impactless(self) -> bool:
        return self.spec.impactless

    @property
    def has_toe_phase(self) -> bool:
        return any(p.toe_free for p in self.phases)

    def cost_names(self) -> list[str]:
        """The names of the NLP's cost terms in its order: the integral costs, then the rate penalties."""
        return self.costs.names() + self.rates.names()

    def phase_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.phases)

    def at_speed(self, speed: float) -> "GaitProblem":
        """The same problem (terms included) at another speed: the transcribed NLP is shared
        (:meth:`structure` is unchanged; the speed is the NLP's parameter)."""
        out = copy(self)
        out.spec = self.spec.replace(speed=speed)
        out.speed = out.spec.speed
        return out

    def structure(self) -> tuple:
        """What the transcribed NLP depends on besides the speed (the NLP's parameter): the gait, the
        robot and dynamics objects, the phases, the spec without its speed, and every term's fields (its
        function by its code object). Two problems of equal structure share one NLP
        (:meth:`~gaitopt.transcription.nlp.Transcribed.for_problem`)."""
        def term_key(term):
            return tuple((f.name, getattr(term, f.name).__code__ if f.name == "fn" else repr(getattr(term, f.name)))
                         for f in fields(term) if f.name != "doc")

        return (self.name, id(self.biped), id(self.dyn), self.phases, self.spec.structure(),
                *(tuple(term_key(t) for t in reg) for reg in (self.path, self.events, self.costs, self.rates)))

    def step_fraction(self, phase_index: int, s):
        """The step's normalised time sigma in [0, 1] at phase time s in [0, 1] of phase ``phase_index``:
        each phase takes a fixed share of [0, 1], its ``weight`` over the phases' total, whatever its
        duration (gait B: flat 0.8, toe 0.2). The swing clearance profile is a function of it; the NLP
        and the verification both use this definition. sigma = t / T would couple every point to the
        durations, which the per-point derivatives do not see; with equal shares the profile peaked at
        heel-off, 2 cm up 0.04 s before the landing of gait B's optimum, and the foot dipped 0.4 mm
        below it between the points at N = 8."""
        w = np.array([p.weight for p in self.phases], dtype=float)
        start = w[:phase_index].sum()
        return (start + w[phase_index] * np.asarray(s, dtype=float)) / w.sum()


PHASES_OF = {"A": (FLAT,), "B": (FLAT, TOE)}


def problem_of(spec: GaitSpec, biped=None, dyn=None) -> GaitProblem:
    """The problem of ``spec`` (:meth:`GaitSpec.problem`): the paper's constraints on every phase, then
    the impact, the rear foot's takeoff and periodicity.

    The rear foot's takeoff is checked at its sole points still on the ground before the impact: all
    four corners after a flat phase, the two toe corners after a toe phase. An impactless landing
    leaves every velocity unchanged (the rear foot's contact points are at rest, as before the
    landing), so ``rear_takeoff`` is then dropped: it would be an identity (0 >= 0) and make the active
    constraints linearly dependent; so would ``landing_approach`` (the corners' vertical velocity is
    then zero), which is dropped too."""
    biped, dyn = _model(biped, dyn)
    phases = PHASES_OF[spec.gait]
    if spec.toe_angle_range is not None:
        _check_toe_range_on(spec.toe_angle_range, biped)
    prob = GaitProblem(spec.gait, biped, dyn, spec.speed, phases, spec=spec)
    for term in (lib.torque_limits(biped), lib.joint_angle_limits(biped), lib.joint_velocity_limits(biped),
                 lib.flat_foot_contact(biped), lib.toe_line_contact(biped), lib.passive_toe(biped),
                 lib.toe_angle_limits(biped), lib.swing_clearance(biped, spec.clearance)):
        if any(term.applies(p) for p in prob.phase_names()):
            prob.path.add(term)
    prob.path.add(lib.leg_gap(biped.foot_width if spec.leg_gap is None else spec.leg_gap))
    if spec.max_trunk_tilt is not None:
        prob.path.add(lib.trunk_tilt_max(spec.max_trunk_tilt))
    for term in (lib.landing_flat(), lib.step_speed(), lib.impact_equations(biped)):
        prob.events.add(term)
    _add_landing(prob, spec.impactless)
    prob.events.add(lib.periodicity())
    if spec.toe_angle_range is not None:
        lo, hi = spec.toe_angle_range
        prob.events.add(lib.final_toe_angle(math.radians(lo), math.radians(hi)))
    if spec.trunk_roll_zero:
        prob.events.add(lib.trunk_roll_zero())
    if spec.max_step_width is not None:
        prob.events.add(lib.step_width_max(spec.max_step_width))
    if spec.max_impulse_share is not None:
        prob.events.add(lib.impulse_share_max(biped, spec.max_impulse_share))
    prob.costs.add(lib.torque_squared())
    if spec.torque_rate is not None:
        prob.rates.add(lib.torque_rate(spec.torque_rate, between=spec.torque_rate_between))
    return prob


def single_support_step(name, biped, dyn, speed, phases=None, **options) -> GaitProblem:
    """Gait ``name`` ("A" or "B") at ``speed`` with the options of :class:`GaitSpec` (``phases`` must be
    the gait's own: kept for callers of the earlier signature)."""
    if phases is not None and tuple(phases) != PHASES_OF.get(name, ()):
        raise InputError(f"gait {name}: phases {tuple(p.name for p in phases)} are not the gait's")
    return problem_of(GaitSpec(name, speed, **options), biped, dyn)


def _check_toe_range_on(rng, biped) -> None:
    lo, hi = rng
    top = math.degrees(float(biped.limits.upper[0]))
    if lo > top:
        raise InputError(f"toe angle range {lo:g}..{hi:g} deg lies above the toe joint's range (<= {top:.1f} deg)")


LANDING_WITH_IMPACT = ("impulse", "landing_approach", "rear_takeoff")
LANDING_AT_REST = ("landing_at_rest",)


def _add_landing(prob: GaitProblem, impactless: bool) -> None:
    """The landing's events: at rest (impactless), or with an impulse inside the friction cone, from
    above, with the rear foot taking off. The impulse's cone is not imposed on an impactless landing:
    the impulse is then zero, where the cone, smoothed on the safe side (mu I_z - sqrt(I_x^2 + I_y^2 +
    eps^2) >= 0), cannot hold; with it, no impactless solve converged."""
    if impactless:
        prob.events.add(lib.landing_at_rest())
        return
    rear = lib.TOE_CORNERS if prob.phases[-1].toe_free else lib.STANCE_CORNERS
    prob.events.add(lib.impulse_validity(prob.biped))
    prob.events.add(lib.landing_approach())
    prob.events.add(lib.rear_foot_takeoff(rear))


def with_impact(prob: GaitProblem) -> GaitProblem:
    """The same problem (user terms included) with a landing that may have an impact instead of an
    impactless one: the impactless variant's warm start (the default pipeline's ``FromGait``)."""
    out = copy(prob)
    out.events = Registry(dict(prob.events.items))
    for name in LANDING_AT_REST:
        if name in out.events:
            out.events.remove(name)
    _add_landing(out, impactless=False)
    out.spec = prob.spec.replace(impactless=False)
    return out


def flat_foot_sibling(prob: GaitProblem) -> GaitProblem:
    """The same problem (options and user terms kept) with its flat-foot phase only: gait A for gait B,
    whose optimum is gait B's warm start (the default pipeline's ``FromGait``). Terms that apply to no
    remaining phase are dropped, the toe-angle event too, and the rear foot's takeoff is checked at all
    four corners again."""
    out = copy(prob)
    out.name = "A"
    out.phases = tuple(p for p in prob.phases if not p.toe_free)
    out.path = Registry({k: t for k, t in prob.path.items.items() if any(t.applies(p.name) for p in out.phases)})
    out.costs = Registry(dict(prob.costs.items))
    out.events = Registry({k: t for k, t in prob.events.items.items()
                           if k not in ("final_toe_angle",) + LANDING_WITH_IMPACT + LANDING_AT_REST})
    _add_landing(out, prob.spec.impactless)
    out.spec = prob.spec.replace(gait="A", toe_angle_range=None)
    return out


def gait_a(speed: float = 1.0, biped=None, dyn=None, **options) -> GaitProblem:
    """Gait A (Section II-A1): flat-foot single support ended by a passive impact; ``options`` are
    :class:`GaitSpec`'s."""
    return problem_of(GaitSpec("A", speed, **options), biped, dyn)


def gait_b(speed: float = 1.0, biped=None, dyn=None, **options) -> GaitProblem:
    """Gait B (Section II-A2): a flat-foot subphase of free duration T_f, then an underactuated
    subphase of free duration T_r in which the stance foot rotates about its toe (q0 free, Gamma_0 = 0,
    eq. (6); ZMP on the toe line, eq. (11)), ended by the impact of the swing foot landing flat while the
    rear foot is on its toe. v = d / (T_f + T_r); the final toe angle within ``toe_angle_range`` deg."""
    return problem_of(GaitSpec("B", speed, **options), biped, dyn)


def _model(biped, dyn):
    if biped is None:
        from gaitopt.robot.model import default_params_path, load_biped

        biped = load_biped(default_params_path())
    if dyn is None:
        from gaitopt.dynamics.symbolic import BipedDynamics

        dyn = BipedDynamics(biped)
    return biped, dyn


GAITS = {"A": gait_a, "B": gait_b}
