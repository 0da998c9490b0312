"""Named pieces of a gait problem: path constraints, event constraints and cost terms.

A term is a small dataclass holding a function of a *context* and its bounds. Path terms see a
:class:`NodeContext` (one collocation point: q, v, a and what the model derives from them), event terms
an :class:`EventContext` (the end of the step, the impact and the start of the next step). Terms are
registered by name on a :class:`~gaitopt.problem.gait.GaitProblem`, so that results report each one.

Every term carries a ``scale``: the NLP imposes ``lb/scale <= g/scale <= ub/scale`` and the verification
reports violations in those units (e.g. torques as a fraction of their limit, forces per m g).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Callable

import casadi as ca
import numpy as np

if TYPE_CHECKING:
    from gaitopt.dynamics.symbolic import BipedDynamics


@dataclass
class NodeContext:
    """Symbols of one collocation point of a phase.

    q, v, a: chain coordinates, velocities, accelerations (nq,), rad, rad/s, rad/s^2.
    s: normalised time in the phase [0, 1]; sigma: normalised time in the whole step [0, 1].
    tau (nq,), wrench (6,): inverse dynamics (N.m; N and N.m about the stance toe, world axes).
    """

    dyn: "BipedDynamics"
    q: ca.SX
    v: ca.SX
    a: ca.SX
    s: ca.SX
    sigma: ca.SX
    #: True when building the NLP (terms may then apply their back-offs), False when verifying
    backoff: bool = True

    @cached_property
    def _id(self):
        return self.dyn.inverse_dynamics(self.q, self.v, self.a)

    @property
    def tau(self):
        return self._id[0]

    @property
    def wrench(self):
        return self._id[1]

    def position(self, frame: str):
        """World position (3,) of a named frame."""
        return self.dyn.placement(frame)(self.q)[0]

    def rotation(self, frame: str):
        """World rotation (3, 3) of a named frame."""
        return self.dyn.placement(frame)(self.q)[1]

    def velocity(self, frame: str):
        """World linear velocity (3,) of a named frame's origin."""
        return self.dyn.velocity(frame)(self.q, self.v)[0]


@dataclass
class EventContext:
    """Symbols of the step's end, the impact and the next step's start.

    q_end, v_end: chain state just before the impact (nq,); V_plus (nq + 5,): floating-base velocity
    just after it; impulse (6,) on the landing foot (N.s, N.m.s, world axes, about its toe); q_start,
    v_start: the step's initial chain state (nq,); T: step duration (s); speed: imposed speed (m/s).
    """

    dyn: "BipedDynamics"
    q_end: ca.MX
    v_end: ca.MX
    V_plus: ca.MX
    impulse: ca.MX
    q_start: ca.MX
    v_start: ca.MX
    T: ca.MX
    speed: float

    def position(self, frame: str, q=None):
        return self.dyn.placement(frame)(self.q_end if q is None else q)[0]

    def rotation(self, frame: str, q=None):
        return self.dyn.placement(frame)(self.q_end if q is None else q)[1]

    def post_impact_velocity(self, frame: str):
        """World linear velocity of a frame just after the impact."""
        return self.dyn.floating_velocity(frame)(self.q_end, self.V_plus)[0]

    @property
    def v_plus_chain(self):
        """Post-impact joint rates relative to the landing foot, as a chain velocity (nq,), toe part 0."""
        return ca.vertcat(0, self.V_plus[6:])


@dataclass
class PathConstraint:
    """lb <= fn(ctx) <= ub at every collocation point of the phases named (all if None)."""

    name: str
    fn: Callable[[NodeContext], ca.SX]
    lb: np.ndarray | float
    ub: np.ndarray | float
    scale: np.ndarray | float = 1.0
    phases: tuple[str, ...] | None = None
    doc: str = ""
    #: not imposed at the step's first and last points (where other constraints already fix the
    #: quantity: imposing it twice would make the active constraints linearly dependent)
    interior: bool = False
    #: False: not imposed in the NLP at the first point of each phase (where the junction with the
    #: previous phase already fixes the quantity, e.g. the toe angle 0 at heel-off: a bound that an
    #: equality holds exactly on leaves Ipopt's barrier no interior); the verification checks it there
    at_phase_start: bool = True
    #: the verification's pass threshold for this term (scaled units) when it cannot be the global
    #: one: an equality imposed at the points only (the passive toe) has a residual between them that
    #: is a discretisation error, shrinking with the mesh; None: the global tolerance
    verify_tolerance: float | None = None
    #: back-off (same units as fn) by which the NLP tightens finite bounds, so that the trajectory
    #: between collocation points, where nothing is imposed, still satisfies the true bounds; the
    #: verification checks the true bounds [lb, ub]
    margin: np.ndarray | float = 0.0
    #: the verification's independent (Pinocchio) check of this term, by key in
    #: :mod:`gaitopt.verify.path`; None: the verification evaluates ``fn`` itself (user terms)
    check: str | None = None
    #: the term's own parameters, which its check reads too (e.g. the clearance's ``height``, m)
    params: dict = field(default_factory=dict)

    def applies(self, phase: str) -> bool:
        return self.phases is None or phase in self.phases


@dataclass
class EventConstraint:
    """lb <= fn(ctx) <= ub once per step (at the impact / step junction)."""

    name: str
    fn: Callable[[EventContext], ca.MX]
    lb: np.ndarray | float
    ub: np.ndarray | float
    scale: np.ndarray | float = 1.0
    doc: str = ""
    #: the verification's independent check, by key in :mod:`gaitopt.verify.events`; None: ``fn``
    check: str | None = None
    #: the term's own parameters, which its check reads too
    params: dict = field(default_factory=dict)
    #: elastic mode: the NLP penalises a violation by this weight (J_REF per unit of the scaled row)
    #: instead of forbidding it -- an exact penalty when the weight exceeds the row's multiplier, so the
    #: optimum is the same; None: a hard constraint. The verification checks the term exactly.
    elastic: float | None = None


@dataclass
class CostTerm:
    """weight * (1/d) * integral of fn(ctx) dt over the phases named (all if None); d the step length."""

    name: str
    fn: Callable[[NodeContext], ca.SX]
    weight: float = 1.0
    phases: tuple[str, ...] | None = None
    doc: str = ""
    #: the verification's independent check (``"torque_squared"``); None: ``fn`` on the fine grid
    check: str | None = None

    def applies(self, phase: str) -> bool:
        return self.phases is None or phase in self.phases


@dataclass
class RateCost:
    """weight * (1/d) * sum_phases int ||d fn(ctx)/dt||^2 dt: a penalty on the rate of change of a
    vector fn of one point (e.g. the torques), evaluated on each phase's points as
    sum_i ||fn_i+1 - fn_i||^2 / (t_i+1 - t_i). Phases are not coupled: a jump at a phase junction is
    free. ``weight`` in s^2 when fn is a torque: the NLP then minimises J + weight (1/d) int
    ||dGamma/dt||^2 dt, in J's units (N^2.m.s). With ``between`` the sum also runs through the
    interpolant's quarter points of every interval (``--method dt``: t_k + h/4, t_k + 3h/4, between the
    knots and the midpoints), the verification's 4x grid: a bow of fn inside an interval then costs
    too (:mod:`gaitopt.transcription.between`)."""

    name: str
    fn: Callable[[NodeContext], ca.SX]
    weight: float
    doc: str = ""
    between: bool = False


@dataclass
class Registry:
    """Terms by name, in insertion order; adding a name twice is an error."""

    items: dict = field(default_factory=dict)

    def add(self, term):
        if term.name in self.items:
            raise ValueError(f"{type(term).__name__} {term.name!r} already registered")
        self.items[term.name] = term
        return term

    def remove(self, name: str):
        del self.items[name]

    def __iter__(self):
        return iter(self.items.values())

    def __getitem__(self, name):
        return self.items[name]

    def __contains__(self, name):
        return (name.name if hasattr(name, "name") else name) in self.items

    def names(self):
        return list(self.items)


def bounds_vector(term, n: int, with_margin: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lb, ub, scale) of a term broadcast to its size n; ``with_margin``: bounds tightened by the
    term's margin (path constraints in the NLP)."""
    f = lambda x: np.broadcast_to(np.asarray(x, dtype=float), (n,)).copy()  # noqa: E731
    lb, ub = f(term.lb), f(term.ub)
    if with_margin:
        m = f(getattr(term, "margin", 0.0))
        lb, ub = np.where(np.isfinite(lb), lb + m, lb), np.where(np.isfinite(ub), ub - m, ub)
    return lb, ub, f(term.scale)
