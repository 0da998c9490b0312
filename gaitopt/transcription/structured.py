"""The exact derivatives of the NLP from per-point Functions (:func:`gaitopt.transcription.nlp.transcribe`).

A structured phase's path rows and cost integrands at point i depend on that point's variables z_i only,
so the Jacobian of its rows is block diagonal and the Hessian of the Lagrangian block diagonal (block
tridiagonal with a rate term): each block is one per-point SX Function ``map``-ped over the mesh, placed
by a selection matrix P (z_physical = P x). The rest of the NLP (collocation, events, cost) is
differentiated by CasADi on its own, smaller graph. Without this, dense rows such as an integral over
the mesh defeat CasADi's seed colouring.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from gaitopt.transcription.rates import ROW_SCALE, gauss_newton, jacobian_row, point_weights


@dataclass
class PointBlock:
    """The per-point pieces of one structured phase: its Jacobian and Hessian Functions, the layout
    block of its points' z (nz, n), its points' phase times s and step fractions sigma (n,), the start
    row of its path block and of its integral rows, the rows per point ng, the quadrature weights (n,)
    and its integral variables (symbolic); with rate terms (:mod:`gaitopt.transcription.rates`), the
    per-point Function z, s, sigma -> (y, dy/dz), each term's size of y, the start row of the rate rows
    and the rate sums r_k (symbolic)."""

    jac: ca.Function
    hess: ca.Function
    z_block: str
    s: np.ndarray
    sigma: np.ndarray
    path_start: int
    n: int
    ng: int
    integral_start: int
    weights: np.ndarray
    integral: ca.MX
    rate: ca.Function | None = None
    rate_sizes: list = field(default_factory=list)
    rate_start: int | None = None
    rate_sum: ca.MX | None = None
    #: the rate through the quarter points too (:class:`~gaitopt.transcription.between.BetweenRate`), or None
    between: object = None

    def rate_pieces(self, z):
        """(dy/dz at each point, rho (sum ny, n)) of the rate terms at the points' z (nz, n)."""
        Y, JY = self.rate.map(self.n, "serial")(z, ca.DM(self.s).T, ca.DM(self.sigma).T)
        m = z.shape[0]
        return [JY[:, i * m:(i + 1) * m] for i in range(self.n)], point_weights(Y, np.diff(self.s))


def hessian_function(x, p, J, ng, rest, points: list[PointBlock], layout) -> ca.Function:
    """Hessian of the Lagrangian lam_f J + lam_g' g (upper triangle), for Ipopt.

    Per-point part: for each structured phase, the path rows of point i and its cost integrands only
    depend on that point's z_i = D x_i (D the block's scales), so their Hessian is
    sum_i D H_i(z_i, lam_i, -mu w_i) D, one SX Function mapped over the points and placed block-diagonally;
    the rate-sum rows add their per-point part through H_i's multipliers rho and their coupling of
    neighbouring points as a block-tridiagonal term (:mod:`gaitopt.transcription.rates`).
    The rest (collocation, events, cost) is differentiated by CasADi on its own, smaller graph.
    """
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    lag = lam_f * J
    for expr, start in rest:
        lag = lag + ca.dot(lam_g[start:start + expr.numel()], expr)
    H = ca.hessian(lag, x)[0]
    var = layout.symbols(x)
    for pb in points:
        blk, n = layout.blocks[pb.z_block], pb.n
        lam = ca.reshape(lam_g[pb.path_start:pb.path_start + n * pb.ng], pb.ng, n)
        mu = lam_g[pb.integral_start:pb.integral_start + pb.hess.size1_in(4)] / 1e4
        nu = -ca.mtimes(mu, ca.DM(pb.weights).T)  # (ncost, n): d/dL of the integral rows
        P, gn, extra = selection(blk, x.numel()), 0, 0
        if pb.rate_start is None:
            rho = ca.MX(0, n)
        else:  # the rate rows' multipliers: per point (rho), and the points' coupling (Gauss-Newton's term)
            mu_r = -lam_g[pb.rate_start:pb.rate_start + len(pb.rate_sizes)] / ROW_SCALE
            if pb.between is not None:  # through the quarter points: their terms in x directly
                rho, extra = pb.between.hessian_terms(var[pb.z_block], P, mu_r)
            else:
                JY, w = pb.rate_pieces(var[pb.z_block])
                rho = ca.vertcat(*[mu_r[t] * w[k:k + m_, :] for t, (k, m_) in enumerate(offsets(pb.rate_sizes))])
                gn = gauss_newton(JY, np.diff(pb.s), pb.rate_sizes, mu_r)
        Hn = pb.hess.map(n, "serial")(var[pb.z_block], ca.DM(pb.s).T, ca.DM(pb.sigma).T, lam, nu, rho)
        m = blk.shape[0]
        bd = ca.diagcat(*[Hn[:, i * m:(i + 1) * m] for i in range(n)]) + gn
        H = H + ca.mtimes(P.T, ca.mtimes(bd, P)) + extra
    return ca.Function("hess_lag", [x, p, lam_f, lam_g], [ca.triu(H)], ["x", "p", "lam_f", "lam_g"],
                       ["triu_hess_gamma_x_x"])


def offsets(sizes):
    """(start, size) of each block of consecutive sizes."""
    return list(zip(np.cumsum([0, *sizes[:-1]]).tolist(), sizes))


def selection(blk, nx: int) -> ca.DM:
    """P (block size, nx): z_physical = P x for a layout block (its scales on the diagonal)."""
    idx = list(range(blk.size))
    return ca.DM(ca.Sparsity.triplet(blk.size, nx, idx, [blk.offset + i for i in idx]), blk.scale.ravel(order="F"))


def jacobian_function(x, p, gx, rows, rest, points: list[PointBlock], layout) -> ca.Function:
    """Constraint Jacobian, row block by row block: CasADi's for the rest, and for the per-point path
    rows and integral rows the mapped per-point Jacobians placed block-diagonally (dense rows such as
    an integral over the mesh would otherwise defeat CasADi's seed colouring)."""
    parts = {start: ca.jacobian(expr, x) for expr, start in rest}
    var = layout.symbols(x)
    for pb in points:
        blk, n = layout.blocks[pb.z_block], pb.n
        P = selection(blk, x.numel())
        Jg, JL = pb.jac.map(n, "serial")(var[pb.z_block], ca.DM(pb.s).T, ca.DM(pb.sigma).T)
        m = blk.shape[0]
        parts[pb.path_start] = ca.mtimes(ca.diagcat(*[Jg[:, i * m:(i + 1) * m] for i in range(n)]), P)
        wJL = ca.horzcat(*[-pb.weights[i] * JL[:, i * m:(i + 1) * m] for i in range(n)])
        parts[pb.integral_start] = (ca.jacobian(pb.integral, x) + ca.mtimes(wJL, P)) / 1e4
        if pb.between is not None:
            parts[pb.rate_start] = (ca.jacobian(pb.rate_sum, x) - pb.between.jacobian_rows(var[pb.z_block], P)) / ROW_SCALE
        elif pb.rate_start is not None:
            JY, w = pb.rate_pieces(var[pb.z_block])
            parts[pb.rate_start] = (ca.jacobian(pb.rate_sum, x) - ca.mtimes(jacobian_row(JY, w, pb.rate_sizes), P)) / ROW_SCALE
    blocks = [parts[r.start] for r in rows if r.kind != "path-term"]
    return ca.Function("jac_g", [x, p], [gx, ca.vertcat(*blocks)], ["x", "p"], ["g", "jac_g_x"])


__all__ = ["PointBlock", "hessian_function", "jacobian_function", "offsets", "selection"]
