"""The rate penalties' rows and their exact derivatives (:class:`~gaitopt.problem.terms.RateCost`).

A rate term k penalises R_k = sum_i ||y_i+1 - y_i||^2 / ds_i over a phase's points i = 0..n-1 (y_i =
sqrt(w_k) fn_k(z_i), ny_k values, ds_i = s_i+1 - s_i the phase-time steps); its cost is R_k / (T d),
i.e. w_k (1/d) int ||d fn_k/dt||^2 dt for fn_k linear between the points. Like the cost integrals, R_k is lifted:
a variable r_k (the layout block :func:`rate_block`) with the row (r_k - R_k(Z)) / 1e4 = 0, so that
the objective stays cheap and the coupling of neighbouring points lives in one row per term.

Where a phase's points are a layout block (direct transcription), the row's derivatives are
assembled from per-point pieces, as the path rows' are (:mod:`gaitopt.transcription.nlp`):

    dR/dz_j = rho_j' J_j,         rho_j = g_j-1 - g_j,   g_i = 2 (y_i+1 - y_i) / ds_i  (g_-1 = g_n-1 = 0),
    d2R/dz2 = (Delta J)' diag(2 / ds) (Delta J) + sum_j rho_j . d2y/dz_j2,

with J_j = dy/dz at point j, J = diag(J_0..J_n-1) and Delta the difference of neighbouring points. The
second sum is per point (it joins the per-point Hessian, as the extra multipliers ``rho`` of
:func:`gaitopt.transcription.nlp.node_function`); the first is block tridiagonal (Gauss-Newton's
term, exact here since R is a sum of squares of differences).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

#: the rows are (r - R) / ROW_SCALE, as the cost integrals' rows
ROW_SCALE = 1e4


def rate_block(phase: str) -> str:
    """The layout block of a phase's rate sums R_k (one per rate term)."""
    return f"{phase}.rate_sum"


def rate_outputs(problem, ctx) -> tuple[ca.SX, list[int]]:
    """Every rate term's y = sqrt(w_k) fn_k at one point (stacked) and each term's size. R_k then carries
    its weight (N^2.m^2.s^2 for a torque rate; its cost is R_k / (T d)), so that r_k is of the cost
    integrals' magnitude and the rows (r_k - R_k) / 1e4 are scaled alike. (Lifted unweighted, R of gait
    B's toe subphase is ~1e8 and Ipopt diverged.)"""
    ys = [math.sqrt(term.weight) * ca.vec(term.fn(ctx)) for term in problem.rates]
    return (ca.vertcat(*ys) if ys else ca.SX(0, 1)), [y.numel() for y in ys]


def rate_sums(Y, ds: np.ndarray, sizes: list[int]):
    """R_k for each term from Y (sum ny, n): a column (nterms, 1)."""
    dY = Y[:, 1:] - Y[:, :-1]
    w = ca.DM(1.0 / ds).T
    out, k = [], 0
    for m in sizes:
        d = dY[k:k + m, :]
        out.append(ca.sum2(ca.sum1(d * d) * w))
        k += m
    return ca.vertcat(*out)


def point_weights(Y, ds: np.ndarray):
    """rho (sum ny, n): dR/dy_j, the per-point weights of the rate sums' gradients."""
    g = 2 * (Y[:, 1:] - Y[:, :-1]) * ca.repmat(ca.DM(1.0 / ds).T, Y.shape[0], 1)
    zero = ca.MX.zeros(Y.shape[0], 1)
    return ca.horzcat(zero, g) - ca.horzcat(g, zero)


def difference(n: int, m: int) -> ca.DM:
    """Delta ((n-1) m, n m): rows y_i+1 - y_i for blocks of m values."""
    D = np.zeros((n - 1, n))
    D[np.arange(n - 1), np.arange(n - 1)] = -1.0
    D[np.arange(n - 1), np.arange(1, n)] = 1.0
    return ca.sparsify(ca.DM(np.kron(D, np.eye(m))))


def gauss_newton(JY: list, ds: np.ndarray, sizes: list[int], mu) -> ca.MX:
    """sum_k mu_k (Delta J_k)' diag(2 / ds) (Delta J_k) over the points' z (n nz square), JY the points'
    dy/dz (sum ny, nz) each, mu the terms' multipliers (nterms,)."""
    n, k, out = len(JY), 0, 0
    for t, m in enumerate(sizes):
        Jbig = ca.diagcat(*[J[k:k + m, :] for J in JY])
        DJ = ca.mtimes(difference(n, m), Jbig)
        c = ca.DM(np.repeat(2.0 / ds, m))
        out = out + mu[t] * ca.mtimes(DJ.T, ca.mtimes(ca.diag(c), DJ))
        k += m
    return out


def jacobian_row(JY: list, rho, sizes: list[int]) -> ca.MX:
    """dR_k/dz over the points (nterms, n nz): row k is [rho_k,0' J_k,0, ..., rho_k,n-1' J_k,n-1]."""
    rows, k = [], 0
    for m in sizes:
        rows.append(ca.horzcat(*[ca.mtimes(rho[k:k + m, j].T, J[k:k + m, :]) for j, J in enumerate(JY)]))
        k += m
    return ca.vertcat(*rows)


__all__ = ["ROW_SCALE", "rate_block", "rate_outputs", "rate_sums", "point_weights", "difference", "gauss_newton",
           "jacobian_row"]
