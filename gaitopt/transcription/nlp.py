"""Assemble a gait problem and a transcription method into one NLP and solve it with Ipopt.

The NLP (scaled variables x = decision / scale):

    minimise   J(x) / J_ref,     J = (1/d) sum_terms w_term sum_phases T_p sum_i weights_i L_term(point_i)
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
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from gaitopt.problem.terms import EventContext, NodeContext, bounds_vector
from gaitopt.robot.model import NQ
from gaitopt.transcription.compiled import compile_functions
from gaitopt.transcription.layout import Layout

J_REF = 1000.0  # N^2.m.s, cost scale: the paper's costs are a few thousand
#: Ipopt's "acceptable" stop: 10 consecutive iterates with the scaled KKT error below 1e-4, the
#: constraints satisfied to 1e-8 (scaled) and the objective changing by less than 1e-5 (relative) per
#: iteration. Gait B at N = 20 otherwise crept along a flat valley for hundreds of iterations of
#: tiny full steps (cost 459.61 -> 459.58 in iterations 540-550, dual infeasibility 8e-6 throughout).
#: The return status says which stop it was; the verification checks feasibility independently.
ACCEPTABLE = {"ipopt.acceptable_tol": 1e-4, "ipopt.acceptable_iter": 10, "ipopt.acceptable_constr_viol_tol": 1e-8,
              "ipopt.acceptable_obj_change_tol": 1e-5}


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

    problem: object
    method: object
    layout: Layout
    solver: ca.Function
    lbg: np.ndarray
    ubg: np.ndarray
    rows: list[RowBlock]
    cost_terms_p: ca.Function  # (x, speed) -> per-term cost values (N^2.m.s), in problem.costs order
    g_p: ca.Function  # (x, speed) -> scaled g
    build_time: float = 0.0
    #: "<phase>.integral" -> Function x -> the quadrature its integral variables must equal
    quadratures: dict = field(default_factory=dict)
    speed: float = math.nan  #: m/s, the value of the parameter p that solve() passes

    def __post_init__(self):
        if math.isnan(self.speed):
            self.speed = float(self.problem.speed)

    @property
    def cost_terms(self) -> ca.Function:
        """x -> per-term cost values (N^2.m.s) at this NLP's current speed."""
        return _bind(self.cost_terms_p, self.speed)

    @property
    def g_fn(self) -> ca.Function:
        """x -> scaled g at this NLP's current speed."""
        return _bind(self.g_p, self.speed)

    def for_problem(self, problem) -> "Transcribed":
        """This NLP for ``problem``, which must be the transcribed problem at another speed (same gait,
        robot, options and terms: :meth:`~gaitopt.problem.gait.GaitProblem.structure`): only the
        parameter p = v changes, nothing is rebuilt. Returns self."""
        if problem.structure() != self.problem.structure():
            raise ValueError(f"cannot reuse the NLP of gait {self.problem.name} for another problem structure")
        self.problem, self.speed = problem, float(problem.speed)
        return self

    def initialise_integrals(self) -> None:
        """Set the integral variables of the initial guess to the quadratures of its trajectory, so that
        the integral rows hold and the objective is the guess's true cost (with zeros, Ipopt first
        lowers the cost by breaking those rows and needs ~200 iterations to recover)."""
        x0 = np.clip(self.layout.initial(), *self.layout.bounds())  # as solve() will start
        for name, quad in self.quadratures.items():
            self.layout.set_initial(name, np.array(quad(x0)))


@dataclass
class NLPResult:
    values: dict
    x: np.ndarray
    lam_g: np.ndarray
    cost: float
    cost_terms: dict
    success: bool
    status: str
    iterations: int
    wall_time: float
    max_scaled_violation: float = field(default=np.nan)
    lam_x: np.ndarray | None = field(default=None, repr=False)  #: bound multipliers (scaled x)
    #: Ipopt's counters and timers as CasADi reports them: n_call_<callback>, t_wall_<...>, t_proc_<...>
    #: (s; callbacks nlp_f, nlp_g, nlp_grad_f, nlp_jac_g, nlp_hess_l)
    ipopt_stats: dict = field(default_factory=dict, repr=False)

    @property
    def timing(self) -> dict:
        """Wall times (s): "total", per callback "f", "g", "grad_f", "jac_g", "hess_l" (function and
        derivative evaluations), and "ipopt", the rest (Ipopt's own work, MUMPS included)."""
        return ipopt_timing(self.ipopt_stats)


def _node_function(problem, phase_name: str, compile: bool = False):
    """Per-point Function z = (q, v, a) (45,), s, sigma -> (g scaled, L per cost term), its Jacobian
    and Hessian Functions (compiled to C if ``compile``, see :mod:`gaitopt.transcription.compiled`),
    the term blocks within g and the scaled bounds of one point."""
    dyn = problem.dyn
    z, s, sigma = ca.SX.sym("z", 3 * NQ), ca.SX.sym("s"), ca.SX.sym("sigma")
    ctx = NodeContext(dyn, z[:NQ], z[NQ:2 * NQ], z[2 * NQ:], s, sigma)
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
    F = ca.Function(f"node_{phase_name}", [z, s, sigma], [g, L], ["z", "s", "sigma"], ["g", "L"])
    lam, nu = ca.SX.sym("lam", g.numel()), ca.SX.sym("nu", L.numel())
    H = ca.hessian(ca.dot(lam, g) + ca.dot(nu, L), z)[0]
    Hf = ca.Function(f"node_hess_{phase_name}", [z, s, sigma, lam, nu], [H])
    Jf = ca.Function(f"node_jac_{phase_name}", [z, s, sigma], [ca.jacobian(g, z), ca.jacobian(L, z)])
    if compile:
        Jf, Hf = compile_functions([Jf, Hf])
    return F, (Jf, Hf), blocks, np.concatenate(lb), np.concatenate(ub)


def transcribe(problem, method, ipopt_options: dict | None = None, compile: bool = False) -> Transcribed:
    """Build the NLP of ``problem`` with ``method`` and create its Ipopt solver (``compile``: the
    per-point Jacobians and Hessians as compiled C, cached)."""
    t0 = time.perf_counter()
    layout = Layout()
    method.declare(problem, layout)
    mg = problem.biped.mass * problem.biped.gravity
    ncost = len(problem.costs.names())
    for ph in problem.phases:
        layout.add(f"{ph.name}.integral", (ncost, 1), 0.0 if ncost else -np.inf, np.inf, 0.0, 1e4)
    layout.add("impact.V_plus", (NQ + 5, 1), -20.0, 20.0, 0.0, 1.0)
    layout.add("impact.impulse", (6, 1), -mg, mg, 0.0, 10.0)
    x = ca.MX.sym("x", layout.size)
    speed = ca.MX.sym("speed")  # the NLP's parameter p, m/s
    var = layout.symbols(x)
    samples = method.samples(problem, var)
    T_total = sum(ps.T for ps in samples)

    g, lbg, ubg, rows = [], [], [], []
    rest = []  # (expr, row slice) of rows whose Hessian CasADi derives (not the per-point ones)
    quadratures = {}
    nodes = []  # per-point Hessian pieces: (Hf, z_block, s, sigma, path row start, n, ng, integral row start, w)

    def push(name, expr, lo, hi, kind, structured=False):
        start = sum(r.size for r in rows if r.kind != "path-term")
        rows.append(RowBlock(name, start, expr.numel(), kind))
        g.append(expr)
        lbg.append(np.broadcast_to(lo, (expr.numel(),)))
        ubg.append(np.broadcast_to(hi, (expr.numel(),)))
        if not structured:
            rest.append((expr, start))
        return start

    for name, expr, scale in method.equalities(problem, var):
        push(name, expr / ca.DM(scale), 0.0, 0.0, "equality")
    for name, expr, lo, hi, scale in method.inequalities(problem, var):
        sc = np.broadcast_to(np.asarray(scale, dtype=float), (expr.numel(),))
        push(name, expr / ca.DM(sc), np.asarray(lo) / sc, np.asarray(hi) / sc, "method")

    nph = len(samples)
    for ip, ps in enumerate(samples):
        F, (Jf, Hf), blocks, lb, ub = _node_function(problem, ps.name, compile)
        n = len(ps.s)
        sigma = problem.step_fraction(ip, ps.s)
        z = ca.vertcat(ps.Q, ps.V, ps.A)
        G, L = F.map(n, "serial")(z, ca.DM(ps.s).T, ca.DM(sigma).T)
        structured = ps.z_block is not None
        lbn, ubn = np.tile(lb[:, None], n), np.tile(ub[:, None], n)
        ends = [i for i in range(n) if (ip == 0 and i == 0) or (ip == nph - 1 and i == n - 1)]
        for name, off, size, interior, at_start in blocks:
            if interior:
                lbn[off:off + size, ends], ubn[off:off + size, ends] = -np.inf, np.inf
            if not at_start:
                lbn[off:off + size, 0], ubn[off:off + size, 0] = -np.inf, np.inf
        start = push(f"{ps.name}/path", ca.vec(G), lbn.ravel(order="F"), ubn.ravel(order="F"), "path", structured)
        ng = G.shape[0]
        for name, off, size, *_ in blocks:  # per-term views of the point-major path block, for reports
            rows.append(RowBlock(f"{ps.name}/{name}", start + off, size, "path-term", stride=ng, count=n))
        integral, quad = var[f"{ps.name}.integral"], ca.mtimes(L, ca.DM(ps.weights))
        quadratures[f"{ps.name}.integral"] = ca.Function(f"quad_{ps.name}", [x], [quad])
        istart = push(f"{ps.name}/integral", (integral - quad) / 1e4, 0.0, 0.0, "equality", structured)
        if structured:
            nodes.append((Jf, Hf, ps.z_block, ps.s, sigma, start, n, ng, istart, ps.weights, integral))

    b = method.boundary(problem, var)
    ectx = EventContext(problem.dyn, b.q_end, b.v_end, var["impact.V_plus"], var["impact.impulse"], b.q_start,
                        b.v_start, T_total, speed)
    for term in problem.events:
        e = ca.vec(term.fn(ectx))
        lo, hi, sc = bounds_vector(term, e.numel())
        push(term.name, e / ca.DM(sc), lo / sc, hi / sc, "event")

    d = speed * T_total
    terms = ca.vertcat(*[term.weight * sum(ps.T * var[f"{ps.name}.integral"][j] for ps in samples) / d
                         for j, term in enumerate(problem.costs)])
    J = ca.sum1(terms) / J_REF
    gx = ca.vertcat(*g)
    opts = {"ipopt.print_level": 0, "print_time": False, "record_time": True, "ipopt.max_iter": 3000,
            "ipopt.linear_solver": "mumps", "ipopt.tol": 1e-8, "ipopt.sb": "yes", **ACCEPTABLE}
    if nodes:
        opts["hess_lag"] = _hessian(x, speed, J, gx.numel(), rest, nodes, layout)
        opts["jac_g"] = _jacobian(x, speed, gx, rows, rest, nodes, layout)
    opts.update(ipopt_options or {})
    solver = ca.nlpsol(f"gait_{problem.name}_{method.name}", "ipopt", {"x": x, "p": speed, "f": J, "g": gx}, opts)
    return Transcribed(problem, method, layout, solver, np.concatenate(lbg), np.concatenate(ubg), rows,
                       ca.Function("cost_terms", [x, speed], [terms]), ca.Function("g", [x, speed], [gx]),
                       time.perf_counter() - t0, quadratures)


def _bind(fn: ca.Function, speed: float) -> ca.Function:
    """x -> fn(x, speed)."""
    x = ca.MX.sym("x", fn.size1_in(0))
    return ca.Function(fn.name(), [x], [fn(x, speed)])


def _hessian(x, p, J, ng, rest, nodes, layout) -> ca.Function:
    """Hessian of the Lagrangian lam_f J + lam_g' g (upper triangle), for Ipopt.

    Per-point part: for each structured phase, the path rows of point i and its cost integrands only
    depend on that point's z_i = D x_i (D the block's scales), so their Hessian is
    sum_i D H_i(z_i, lam_i, -mu w_i) D, one SX Function mapped over the points and placed block-diagonally.
    The rest (collocation, events, cost) is differentiated by CasADi on its own, smaller graph.
    """
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    lag = lam_f * J
    for expr, start in rest:
        lag = lag + ca.dot(lam_g[start:start + expr.numel()], expr)
    H = ca.hessian(lag, x)[0]
    var = layout.symbols(x)
    for _, Hf, zname, s, sigma, start, n, ng_pt, istart, w, _ in nodes:
        blk = layout.blocks[zname]
        lam = ca.reshape(lam_g[start:start + n * ng_pt], ng_pt, n)
        mu = lam_g[istart:istart + Hf.size1_in(4)] / 1e4
        nu = -ca.mtimes(mu, ca.DM(w).T)  # (ncost, n): d/dL of the integral rows
        Hn = Hf.map(n, "serial")(var[zname], ca.DM(s).T, ca.DM(sigma).T, lam, nu)
        m = blk.shape[0]
        bd = ca.diagcat(*[Hn[:, i * m:(i + 1) * m] for i in range(n)])
        P = _selection(blk, x.numel())
        H = H + ca.mtimes(P.T, ca.mtimes(bd, P))
    return ca.Function("hess_lag", [x, p, lam_f, lam_g], [ca.triu(H)], ["x", "p", "lam_f", "lam_g"],
                       ["triu_hess_gamma_x_x"])


def _selection(blk, nx: int) -> ca.DM:
    """P (block size, nx): z_physical = P x for a layout block (its scales on the diagonal)."""
    idx = list(range(blk.size))
    return ca.DM(ca.Sparsity.triplet(blk.size, nx, idx, [blk.offset + i for i in idx]), blk.scale.ravel(order="F"))


def _jacobian(x, p, gx, rows, rest, nodes, layout) -> ca.Function:
    """Constraint Jacobian, row block by row block: CasADi's for the rest, and for the per-point path
    rows and integral rows the mapped per-point Jacobians placed block-diagonally (dense rows such as
    an integral over the mesh would otherwise defeat CasADi's seed colouring)."""
    parts = {start: ca.jacobian(expr, x) for expr, start in rest}
    var = layout.symbols(x)
    for Jf, _, zname, s, sigma, start, n, ng_pt, istart, w, integral in nodes:
        blk = layout.blocks[zname]
        P = _selection(blk, x.numel())
        Jg, JL = Jf.map(n, "serial")(var[zname], ca.DM(s).T, ca.DM(sigma).T)
        m = blk.shape[0]
        parts[start] = ca.mtimes(ca.diagcat(*[Jg[:, i * m:(i + 1) * m] for i in range(n)]), P)
        wJL = ca.horzcat(*[-w[i] * JL[:, i * m:(i + 1) * m] for i in range(n)])
        parts[istart] = (ca.jacobian(integral, x) + ca.mtimes(wJL, P)) / 1e4
    blocks = [parts[r.start] for r in rows if r.kind != "path-term"]
    return ca.Function("jac_g", [x, p], [gx, ca.vertcat(*blocks)], ["x", "p"], ["g", "jac_g_x"])


def solve(tp: Transcribed, x0: np.ndarray | None = None, lam_g0=None, lam_x0=None) -> NLPResult:
    """Run Ipopt from ``x0`` (scaled; default: the layout's initial guess) at the speed ``tp.speed``,
    with the multipliers ``lam_g0``, ``lam_x0`` if given (they are used only if the solver was built
    with ``ipopt.warm_start_init_point`` = "yes")."""
    lbx, ubx = tp.layout.bounds()
    x0 = tp.layout.initial() if x0 is None else x0
    args = dict(x0=np.clip(x0, lbx, ubx), p=tp.speed, lbx=lbx, ubx=ubx, lbg=tp.lbg, ubg=tp.ubg)
    if lam_g0 is not None:
        args["lam_g0"] = lam_g0
    if lam_x0 is not None:
        args["lam_x0"] = lam_x0
    t0 = time.perf_counter()
    sol = tp.solver(**args)
    wall = time.perf_counter() - t0
    st = tp.solver.stats()
    xs = np.array(sol["x"]).ravel()
    terms = np.array(tp.cost_terms_p(xs, tp.speed)).ravel()
    gv = np.array(tp.g_p(xs, tp.speed)).ravel()
    viol = max(np.max(np.maximum(tp.lbg - gv, 0), initial=0), np.max(np.maximum(gv - tp.ubg, 0), initial=0))
    return NLPResult(tp.layout.unpack(xs), xs, np.array(sol["lam_g"]).ravel(), float(terms.sum()),
                     dict(zip(tp.problem.costs.names(), terms.tolist())), bool(st["success"]),
                     str(st["return_status"]), int(st["iter_count"]), wall, float(viol),
                     np.array(sol["lam_x"]).ravel(),
                     {k: v for k, v in st.items() if k.startswith(("n_call_", "t_wall_", "t_proc_"))})


CALLBACKS = ("f", "g", "grad_f", "jac_g", "hess_l")


def ipopt_timing(stats: dict, clock: str = "wall") -> dict:
    """Times (s) from a CasADi Ipopt solver's ``stats()`` (``record_time``), ``clock`` "wall" or "proc"
    (CPU): the total, each callback's (``t_<clock>_nlp_<name>``), and "ipopt", the rest (Ipopt's own
    work, MUMPS included)."""
    out = {"total": float(stats.get(f"t_{clock}_total", math.nan))}
    for name in CALLBACKS:
        out[name] = float(stats.get(f"t_{clock}_nlp_{name}", 0.0))
    out["ipopt"] = out["total"] - sum(out[n] for n in CALLBACKS)
    return out
