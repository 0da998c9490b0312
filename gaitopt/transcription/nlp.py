"""Assemble a gait problem and a transcription method into one NLP and solve it with Ipopt.

The NLP (scaled variables x = decision / scale):

    minimise   J(x) / J_ref,     J = (1/d) sum_terms w_term sum_phases T_p sum_i weights_i L_term(point_i)
                                     + (1/d) sum_rate_terms sum_phases R_term,p / T_p
    subject to lbg <= g(x) <= ubg,  lbx <= x <= ubx,

with d = v T (imposed by the ``speed`` event; v is the NLP's parameter p, so that one transcription
serves every speed: :meth:`Transcribed.for_problem`), g stacking, in this order: the method's equalities
(collocation defects, junctions), each phase's path constraints at its points (one per-point CasADi
Function ``map``-ped over the mesh, never expanded into one big expression), and the event constraints.
Every row block is recorded in :attr:`Transcribed.rows` under its term's name, so that results can
report each constraint. Exact Hessian, MUMPS.
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from gaitopt.errors import InputError
from gaitopt.problem.terms import EventContext, NodeContext, bounds_vector
from gaitopt.transcription.blocks import (
    IMPULSE, IMPULSE_SCALE, V_PLUS, V_PLUS_BOUND, V_PLUS_SCALE, carry_over, integral_block,
)
from gaitopt.transcription.compiled import (
    AUTO, cache_dir, cached_or_background, compile_functions, compiler, mode_key,
)
from gaitopt.transcription.elastic import declare_elastic, elastic_block, initial_slacks
from gaitopt.transcription.ipopt import ACCEPTABLE, IterationRelay, default_blas_threads
from gaitopt.transcription.layout import Layout
from gaitopt.transcription.between import BetweenRate
from gaitopt.transcription.rates import ROW_SCALE, rate_block, rate_outputs, rate_sums
from gaitopt.transcription.structured import PointBlock, hessian_function, jacobian_function

if TYPE_CHECKING:
    from gaitopt.problem.gait import GaitProblem
    from gaitopt.transcription.base import Method

J_REF = 1000.0  # N^2.m.s, cost scale: the paper's costs are a few thousand
@dataclass
class RowBlock:
    """Rows of g: ``size`` rows from ``start``, repeated ``count`` times every ``stride`` rows (path terms
    sit inside the point-major path block of their phase)."""

    name: str  # term name (path terms: "<phase>/<name>")
    start: int
    size: int
    kind: str  # "equality" | "path" | "path-term" | "event"
    stride: int = 0
    count: int = 1

    def indices(self) -> np.ndarray:
        return (self.start + np.arange(self.count)[:, None] * self.stride + np.arange(self.size)).ravel()


@dataclass
class Transcribed:
    """An assembled NLP, ready to solve repeatedly from different initial guesses."""

    problem: "GaitProblem"
    method: "Method"
    layout: Layout
    solver: ca.Function
    lbg: np.ndarray
    ubg: np.ndarray
    rows: list[RowBlock]
    cost_terms_p: ca.Function  # (x, p) -> per-term cost values (N^2.m.s), in problem.cost_names() order
    g_p: ca.Function  # (x, p) -> scaled g
    build_time: float = 0.0
    #: "<phase>.integral" -> Function x -> the quadrature its integral variables must equal
    quadratures: dict = field(default_factory=dict)
    speed: float = math.nan  #: m/s, the parameter p[0] that solve() passes
    #: the elastic terms' weights are multiplied by this (p[1]); raised when a slack stays positive
    elastic_scale: float = 1.0
    #: Ipopt's iteration callback (:class:`~gaitopt.transcription.ipopt.IterationRelay`), kept alive here
    relay: IterationRelay | None = field(default=None, repr=False)
    #: (elastic term names, Function (x, speed) -> their rows without the slacks, scaled), or None
    elastic: tuple | None = field(default=None, repr=False)
    #: whether the per-point derivatives are compiled C (:mod:`gaitopt.transcription.compiled`)
    compiled: bool = False
    #: the libraries being built in the background for this NLP (compile AUTO): once one has appeared,
    #: an NLPCache builds the NLP again to use it
    awaiting: tuple = ()

    def __post_init__(self):
        if math.isnan(self.speed):
            self.speed = float(self.problem.speed)

    @property
    def p(self) -> np.ndarray:
        """The NLP's parameter vector: (speed m/s, elastic weight scale)."""
        return np.array([self.speed, self.elastic_scale])

    @property
    def cost_terms(self) -> ca.Function:
        """x -> per-term cost values (N^2.m.s) at this NLP's current speed."""
        return _bind(self.cost_terms_p, self.p)

    @property
    def g_fn(self) -> ca.Function:
        """x -> scaled g at this NLP's current speed."""
        return _bind(self.g_p, self.p)

    def for_problem(self, problem) -> "Transcribed":
        """This NLP for ``problem``, which must be the transcribed problem at another speed (same gait,
        robot, options and terms: :meth:`~gaitopt.problem.gait.GaitProblem.structure`): only the
        parameter p = v changes, nothing is rebuilt. Returns self."""
        if problem.structure() != self.problem.structure():
            raise ValueError(f"cannot reuse the NLP of gait {self.problem.name} for another problem structure")
        self.problem, self.speed, self.elastic_scale = problem, float(problem.speed), 1.0
        return self

    def rows_of(self, term: str, phase: str | None = None) -> list[RowBlock]:
        """The row blocks of the term (or method block) named ``term``: one per phase for a path term
        (``phase`` to select one), one for an event or a method's own block."""
        out = []
        for r in self.rows:
            if r.kind == "path":
                continue
            ph, _, name = r.name.rpartition("/") if r.kind == "path-term" else ("", "", r.name)
            if name == term and (phase is None or ph == phase):
                out.append(r)
        return out

    def start_from(self, trajectory, values: dict) -> None:
        """Set the initial guess: the method's samples of ``trajectory``, the impact's unknowns and cost
        integrals ``values`` carries (:func:`~gaitopt.transcription.blocks.carry_over`), then the
        integrals and slacks that make the guess's rows hold (:meth:`initialise_integrals`)."""
        self.method.guess_from(self.problem, self.layout, trajectory, values)
        for name, value in carry_over(values).items():
            if name in self.layout:
                self.layout.set_initial(name, value)
        self.initialise_integrals()

    def initialise_integrals(self) -> None:
        """Set the integral variables of the initial guess to the quadratures of its trajectory, so that
        the integral rows hold and the objective is the guess's true cost (with zeros, Ipopt first
        lowers the cost by breaking those rows and needs ~200 iterations to recover); and the slacks of
        elastic terms just above what the guess violates them by."""
        x0 = np.clip(self.layout.initial(), *self.layout.bounds())  # as solve() will start
        for name, quad in self.quadratures.items():
            self.layout.set_initial(name, np.array(quad(x0)))
        if self.elastic:  # slacks just large enough that the start satisfies the elastic rows
            names, rows_fn = self.elastic
            initial_slacks(self.problem, self.layout, names, np.array(rows_fn(x0, self.p)).ravel())


#: node_function's results by (problem structure, phase, compile mode, cache and compiler): the per-point
#: Functions depend on neither the mesh nor the speed, so every NLP of one problem (each refinement's
#: mesh, each speed) shares them. Building them was most of an NLP's build: gait B's two phases took 0.7 s
#: of its NLP's 0.8 s interpreted, and 2.5-3.5 s of 3.0 s with AUTO (CasADi's C generation for the
#: library's hash); the next NLPs of the problem now build in 0.3 s and 0.4 s. Each entry holds its
#: problem, so that the ids in its structure stay its objects'
NODE_FUNCTIONS_KEPT = 16
_NODE_FUNCTIONS: "OrderedDict[tuple, tuple]" = OrderedDict()


def node_function(problem, phase_name: str, compile: bool | str = False, awaiting: list | None = None):
    """Per-point Function z = (q, v, a) (3 nq,), s, sigma -> (g scaled, L per cost term, y of the rate
    terms), its Jacobian and Hessian Functions (compiled to C if ``compile`` is True, or AUTO and cached,
    see :mod:`gaitopt.transcription.compiled`), the term blocks within g, the scaled bounds of one point,
    and with rate terms (Function z, s, sigma -> (y, dy/dz), each term's size of y, and for rates through
    the quarter points the pair of Functions z, s, sigma, rho -> d2(rho' y)/dz2 and z, s, sigma -> y in SX,
    else None), else None. With AUTO
    and the library not cached yet, its path is appended to ``awaiting``. Built once per problem
    structure and phase (:data:`NODE_FUNCTIONS_KEPT` kept); with AUTO built again once the awaited library
    has appeared."""
    mode = mode_key(compile)
    key = (problem.structure(), phase_name, mode) + ((str(cache_dir()), compiler()) if mode else ())
    hit = _NODE_FUNCTIONS.get(key)
    if hit is not None and (hit[2] is None or not hit[2].exists()):
        _NODE_FUNCTIONS.move_to_end(key)
        out, pending = hit[1], hit[2]
    else:
        pending_list: list = []
        out = _node_function(problem, phase_name, compile, pending_list)
        pending = pending_list[0] if pending_list else None
        _NODE_FUNCTIONS[key] = (problem, out, pending)
        while len(_NODE_FUNCTIONS) > NODE_FUNCTIONS_KEPT:
            _NODE_FUNCTIONS.popitem(last=False)
    if pending is not None and awaiting is not None:
        awaiting.append(pending)
    F, derivs, blocks, lb, ub, rates = out
    return F, derivs, list(blocks), lb.copy(), ub.copy(), rates


def _node_function(problem, phase_name: str, compile: bool | str, awaiting: list):
    dyn, nq = problem.dyn, problem.biped.dims.nq
    z, s, sigma = ca.SX.sym("z", 3 * nq), ca.SX.sym("s"), ca.SX.sym("sigma")
    ctx = NodeContext(dyn, z[:nq], z[nq:2 * nq], z[2 * nq:], s, sigma)
    g, blocks, lb, ub = [], [], [], []
    off = 0
    for term in problem.path:
        if not term.applies(phase_name):
            continue
        e = ca.vec(term.fn(ctx))
        lo, hi, sc = bounds_vector(term, e.numel(), with_margin=True)
        g.append(e / ca.DM(sc))
        lb.append(lo / sc)
        ub.append(hi / sc)
        blocks.append((term.name, off, e.numel(), term.interior, term.at_phase_start))
        off += e.numel()
    costs = [ca.SX(term.fn(ctx)) if term.applies(phase_name) else ca.SX(0) for term in problem.costs]
    g, L = ca.vertcat(*g), ca.vertcat(*costs)
    y, ysizes = rate_outputs(problem, ctx)
    F = ca.Function(f"node_{phase_name}", [z, s, sigma], [g, L, y], ["z", "s", "sigma"], ["g", "L", "y"])
    lam, nu, rho = ca.SX.sym("lam", g.numel()), ca.SX.sym("nu", L.numel()), ca.SX.sym("rho", y.numel())
    H = ca.hessian(ca.dot(lam, g) + ca.dot(nu, L) + ca.dot(rho, y), z)[0]
    Hf = ca.Function(f"node_hess_{phase_name}", [z, s, sigma, lam, nu, rho], [H])
    Jf = ca.Function(f"node_jac_{phase_name}", [z, s, sigma], [ca.jacobian(g, z), ca.jacobian(L, z)])
    fns = [Jf, Hf]
    if ysizes:  # y and its Jacobian alone: what the rate rows' derivatives need, not the path rows' too
        fns.append(ca.Function(f"node_rate_{phase_name}", [z, s, sigma], [y, ca.jacobian(y, z)]))
    between = bool(ysizes) and between_points(problem)
    if between:  # the quarter points' own Hessian of rho' y (:mod:`gaitopt.transcription.between`)
        fns.append(ca.Function(f"node_rate_hess_{phase_name}", [z, s, sigma, rho], [ca.hessian(ca.dot(rho, y), z)[0]]))
    if compile == AUTO:
        fns, pending = cached_or_background(fns)
        if pending is not None:
            awaiting.append(pending)
    elif compile:
        fns = compile_functions(fns)
    # through the quarter points: their derivatives' Functions, and y alone as SX for the rows' values
    # (CasADi differentiates g itself for its multipliers, which a compiled Function does not allow)
    extra = (fns[3], ca.Function(f"node_y_{phase_name}", [z, s, sigma], [y])) if between else None
    rates = (fns[2], ysizes, extra) if ysizes else None
    return F, (fns[0], fns[1]), blocks, np.concatenate(lb), np.concatenate(ub), rates


class _Rows:
    """The constraint vector being assembled: its expressions, bounds and row blocks, and which rows'
    Hessian CasADi derives (``rest``: all but the per-point ones)."""

    def __init__(self):
        self.g, self.lbg, self.ubg, self.blocks, self.rest = [], [], [], [], []

    def push(self, name, expr, lo, hi, kind, structured=False) -> int:
        start = sum(r.size for r in self.blocks if r.kind != "path-term")
        self.blocks.append(RowBlock(name, start, expr.numel(), kind))
        self.g.append(expr)
        self.lbg.append(np.broadcast_to(lo, (expr.numel(),)))
        self.ubg.append(np.broadcast_to(hi, (expr.numel(),)))
        if not structured:
            self.rest.append((expr, start))
        return start


def _declare_common(problem, layout, elastic: bool) -> list[str]:
    """The blocks every method shares: each phase's cost integrals, the impact's V+ and impulse, and with
    ``elastic`` the elastic terms' slacks (their names returned)."""
    mg = problem.biped.mass * problem.biped.gravity
    ncost = len(problem.costs.names())
    nrate = len(problem.rates.names())
    for ph in problem.phases:
        layout.add(integral_block(ph.name), (ncost, 1), 0.0 if ncost else -np.inf, np.inf, 0.0, 1e4)
        if nrate:
            layout.add(rate_block(ph.name), (nrate, 1), 0.0, np.inf, 0.0, ROW_SCALE)
    layout.add(V_PLUS, (problem.biped.dims.nv_float, 1), -V_PLUS_BOUND, V_PLUS_BOUND, 0.0, V_PLUS_SCALE)
    layout.add(IMPULSE, (6, 1), -mg, mg, 0.0, IMPULSE_SCALE)
    return declare_elastic(problem, layout) if elastic else []


def _phase_rows(problem, method, ip, ps, nph, compile, awaiting, x, var, rows: _Rows, quadratures) -> PointBlock | None:
    """Phase ``ip``'s path constraints at its points (one point-major block, with per-term views), its
    integral rows and its rate-sum rows (:mod:`gaitopt.transcription.rates`); the per-point derivative
    pieces if its points are a layout block."""
    F, (Jf, Hf), blocks, lb, ub, rates = node_function(problem, ps.name, compile, awaiting)
    n = len(ps.s)
    sigma = problem.step_fraction(ip, ps.s)
    G, L, Y = F.map(n, "serial")(ca.vertcat(ps.Q, ps.V, ps.A), ca.DM(ps.s).T, ca.DM(sigma).T)
    structured = ps.z_block is not None
    lbn, ubn = np.tile(lb[:, None], n), np.tile(ub[:, None], n)
    ends = [i for i in range(n) if (ip == 0 and i == 0) or (ip == nph - 1 and i == n - 1)]
    for name, off, size, interior, at_start in blocks:
        if interior:
            lbn[off:off + size, ends], ubn[off:off + size, ends] = -np.inf, np.inf
        if not at_start:
            lbn[off:off + size, 0], ubn[off:off + size, 0] = -np.inf, np.inf
    start = rows.push(f"{ps.name}/path", ca.vec(G), lbn.ravel(order="F"), ubn.ravel(order="F"), "path", structured)
    ng = G.shape[0]
    for name, off, size, *_ in blocks:  # per-term views of the point-major path block, for reports
        rows.blocks.append(RowBlock(f"{ps.name}/{name}", start + off, size, "path-term", stride=ng, count=n))
    integral, quad = var[integral_block(ps.name)], ca.mtimes(L, ca.DM(ps.weights))
    quadratures[integral_block(ps.name)] = ca.Function(f"quad_{ps.name}", [x], [quad])
    istart = rows.push(f"{ps.name}/integral", (integral - quad) / 1e4, 0.0, 0.0, "equality", structured)
    pb = PointBlock(Jf, Hf, ps.z_block, ps.s, sigma, start, n, ng, istart, ps.weights, integral)
    if rates is not None:
        pb.rate, pb.rate_sizes, between = rates
        pb.rate_sum = var[rate_block(ps.name)]
        # through the quarter points too (dt's interpolant, :mod:`gaitopt.transcription.between`); another
        # method's samples are its own grid, and its rate runs through them (the spline stage of dt's pipeline)
        if between is not None and hasattr(method, "between"):
            Zb, sb = method.between(problem, var, ps.name)
            pb.between = BetweenRate(pb.rate, *between, x, Zb, ps.s, sigma, sb, problem.step_fraction(ip, sb),
                                     pb.rate_sizes)
            R = pb.between.sums(Y)
        else:
            R = rate_sums(Y, np.diff(ps.s), pb.rate_sizes)
        quadratures[rate_block(ps.name)] = ca.Function(f"rates_{ps.name}", [x], [R])
        pb.rate_start = rows.push(f"{ps.name}/rate_sum", (pb.rate_sum - R) / ROW_SCALE, 0.0, 0.0, "equality",
                                  structured)
    return pb if structured else None


def between_points(problem) -> bool:
    """Whether the problem's rate terms run through the quarter points (all or none of them do)."""
    flags = {term.between for term in problem.rates}
    if len(flags) > 1:
        raise InputError("rate terms must all run through the quarter points or none of them")
    return flags == {True}


def _event_rows(problem, ectx, var, elastic, elastic_scale, rows: _Rows):
    """The event constraints at the impact; an elastic term's row gets its slack (lb <= g / scale + s,
    s >= 0) and the slacks' weighted sum goes into the cost (an exact penalty). Returns (penalty, the
    elastic rows without their slacks)."""
    penalty, raw = 0, []
    for term in problem.events:
        e = ca.vec(term.fn(ectx))
        lo, hi, sc = bounds_vector(term, e.numel())
        if term.name in elastic:
            s_el = var[elastic_block(term.name)]
            raw.append(e / ca.DM(sc))
            e = e + ca.DM(sc) * (s_el if np.all(np.isinf(hi)) else -s_el)
            penalty = penalty + elastic_scale * float(term.elastic) * ca.sum1(s_el)
        rows.push(term.name, e / ca.DM(sc), lo / sc, hi / sc, "event")
    return penalty, raw


def transcribe(problem, method, ipopt_options: dict | None = None, compile: bool | str = False,
               elastic: bool = True) -> Transcribed:
    """Build the NLP of ``problem`` with ``method`` and create its Ipopt solver (``compile``: the
    per-point Jacobians and Hessians as compiled C, cached; True, False or AUTO, see
    :mod:`gaitopt.transcription.compiled`; ``elastic``: the terms that say so in elastic mode, else
    every term hard)."""
    t0 = time.perf_counter()
    default_blas_threads()  # CasADi's OpenBLAS to one thread, once per process (loaded already or not)
    layout = Layout()
    method.declare(problem, layout)
    elastic = _declare_common(problem, layout, elastic)
    x = ca.MX.sym("x", layout.size)
    pvec = ca.MX.sym("p", 2)  # the NLP's parameters: the speed (m/s) and the elastic terms' weight scale
    speed, elastic_scale = pvec[0], pvec[1]
    var = layout.symbols(x)
    samples = method.samples(problem, var)
    T_total = sum(ps.T for ps in samples)

    rows, quadratures = _Rows(), {}
    for name, expr, scale in method.equalities(problem, var):
        rows.push(name, expr / ca.DM(scale), 0.0, 0.0, "equality")
    for name, expr, lo, hi, scale in method.inequalities(problem, var):
        sc = np.broadcast_to(np.asarray(scale, dtype=float), (expr.numel(),))
        rows.push(name, expr / ca.DM(sc), np.asarray(lo) / sc, np.asarray(hi) / sc, "method")
    awaiting: list = []
    points = [pb for ip, ps in enumerate(samples)
              if (pb := _phase_rows(problem, method, ip, ps, len(samples), compile, awaiting, x, var, rows,
                                    quadratures)) is not None]
    b = method.boundary(problem, var)
    ectx = EventContext(problem.dyn, b.q_end, b.v_end, var[V_PLUS], var[IMPULSE], b.q_start, b.v_start, T_total, speed)
    penalty, raw = _event_rows(problem, ectx, var, elastic, elastic_scale, rows)

    d = speed * T_total
    terms = ca.vertcat(*[term.weight * sum(ps.T * var[integral_block(ps.name)][j] for ps in samples) / d
                         for j, term in enumerate(problem.costs)],
                       *[sum(var[rate_block(ps.name)][k] / ps.T for ps in samples) / d for k in range(len(problem.rates.names()))])
    J = ca.sum1(terms) / J_REF + penalty
    gx = ca.vertcat(*rows.g)
    relay = IterationRelay(f"live_{problem.name}_{method.name}", x.numel(), gx.numel())
    opts = {"ipopt.print_level": 0, "print_time": False, "record_time": True, "ipopt.max_iter": 3000,
            "ipopt.linear_solver": "mumps", "ipopt.tol": 1e-8, "ipopt.sb": "yes", **ACCEPTABLE,
            "iteration_callback": relay}
    if points:
        opts["hess_lag"] = hessian_function(x, pvec, J, gx.numel(), rows.rest, points, layout)
        opts["jac_g"] = jacobian_function(x, pvec, gx, rows.blocks, rows.rest, points, layout)
    opts.update(ipopt_options or {})
    solver = ca.nlpsol(f"gait_{problem.name}_{method.name}", "ipopt", {"x": x, "p": pvec, "f": J, "g": gx}, opts)
    tp = Transcribed(problem, method, layout, solver, np.concatenate(rows.lbg), np.concatenate(rows.ubg), rows.blocks,
                     ca.Function("cost_terms", [x, pvec], [terms]), ca.Function("g", [x, pvec], [gx]),
                     time.perf_counter() - t0, quadratures, relay=relay,
                     compiled=bool(points) and all(pb.hess.is_a("External") for pb in points),
                     awaiting=tuple(awaiting))
    if elastic:
        tp.elastic = (list(elastic), ca.Function("elastic_rows", [x, pvec], [ca.vertcat(*raw)]))
    return tp


def _bind(fn: ca.Function, p) -> ca.Function:
    """x -> fn(x, p)."""
    x = ca.MX.sym("x", fn.size1_in(0))
    return ca.Function(fn.name(), [x], [fn(x, ca.DM(p))])
