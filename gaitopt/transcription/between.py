"""A rate penalty through the quarter points (``RateCost.between``, ``--torque-rate-between``) and its
exact derivatives.

On the points alone (knots and midpoints, :mod:`gaitopt.transcription.rates`) a rate term does not see
what its vector does inside an interval: the torques of dt's optima bow there (the module docstring of
:mod:`gaitopt.transcription.hermite_simpson`), and the verification's 4x grid measures them. With
``between`` the sum R_k = sum_j ||y_j+1 - y_j||^2 / ds_j runs over the 4N+1 samples of a phase in time
order (knot, tau = 1/4, midpoint, tau = 3/4, next knot), the quarter points' z_b the interpolant of
:meth:`~gaitopt.transcription.hermite_simpson.HermiteSimpson.between`: linear in the interval's points,
bilinear in them and the duration T (through h = f_k T).

With zeta_j the sample's z (a point's own, or z_b(x)), D_j = dzeta_j/dx, J_j = dy/dz at zeta_j and
rho_j = dR/dy_j (:func:`~gaitopt.transcription.rates.point_weights` over the samples):

    dR/dx   = sum_j rho_j' J_j D_j,
    d2R/dx2 = sum_j D_j' (rho_j . d2y/dz2) D_j                       (per sample)
            + sum_k (Delta J D)_k' diag(2 / ds) (Delta J D)_k          (Gauss-Newton's, exact)
            + sum_quarter j (J_j' rho_j) . d2zeta_j/dx2                 (the interpolant's bilinearity).

A point's per-sample term joins its per-point Hessian (as the rate's multipliers ``rho``); a quarter
point's is its own per-sample Hessian Function mapped over the 2N quarter points. Equal to CasADi's
automatic derivatives in ``tests/test_transcription_nlp.py``; they cost 12x the structured Hessian on
gait B's mesh, which is why this module exists.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from gaitopt.transcription.rates import difference, point_weights, rate_sums
from gaitopt.transcription.structured import offsets


def interleave(points: list, quarters: list) -> list:
    """Samples in time order: point 0, quarter 0, point 1, ..., point n-1 (len(quarters) = n - 1)."""
    out = [p for pair in zip(points[:-1], quarters) for p in pair]
    return out + [points[-1]]


class BetweenRate:
    """One structured phase's rate sums through its quarter points. ``y``: the per-sample Function
    z = (q, v, a), s, sigma -> (y, dy/dz); ``hess``: z, s, sigma, rho -> d2(rho' y)/dz2 (both from
    :func:`~gaitopt.transcription.nlp.node_function`, compiled where its derivatives are); ``value``:
    z, s, sigma -> y, in SX (the rows' values, which CasADi differentiates for its multipliers); ``Zb``
    (nz, 2N) the quarter points' z as expressions of the NLP's x, ``s``/``sigma`` the points' phase and
    step times (2N+1,), ``sb``/``sigmab`` the quarter points' (2N,), ``sizes`` each term's size of y."""

    def __init__(self, y: ca.Function, hess: ca.Function, value: ca.Function, x, Zb, s, sigma, sb, sigmab,
                 sizes: list[int]):
        self.y, self.hess, self.value = y, hess, value
        self.x, self.Zb, self.sizes = x, Zb, list(sizes)
        self.s, self.sigma, self.sb, self.sigmab = (np.asarray(a, dtype=float) for a in (s, sigma, sb, sigmab))
        self.ds = np.diff(interleave(list(self.s), list(self.sb)))
        self.Db = ca.jacobian(ca.vec(Zb), x)  # (nz 2N, nx): the quarter points' D_j, stacked
        G = ca.MX.sym("G", *Zb.shape)  # sum_j g_j' zeta_j(x), g fixed: the interpolant's own curvature
        self._curvature = ca.Function("between_curvature", [x, G], [ca.hessian(ca.dot(G, Zb), x)[0]])

    def _samples(self, Z):
        """(Y (sum ny, 4N+1), the samples' J_j) at the points' z (nz, 2N+1)."""
        n, nb, nz = Z.shape[1], self.Zb.shape[1], Z.shape[0]
        Yp, Jp = self.y.map(n, "serial")(Z, ca.DM(self.s).T, ca.DM(self.sigma).T)
        Yq, Jq = self.y.map(nb, "serial")(self.Zb, ca.DM(self.sb).T, ca.DM(self.sigmab).T)
        Y = ca.horzcat(*interleave([Yp[:, i] for i in range(n)], [Yq[:, i] for i in range(nb)]))
        J = interleave([Jp[:, i * nz:(i + 1) * nz] for i in range(n)], [Jq[:, i * nz:(i + 1) * nz] for i in range(nb)])
        return Y, J

    def sums(self, Y):
        """R_k (nterms, 1) through the 4N+1 samples, from the points' y (sum ny, 2N+1)."""
        nb = self.Zb.shape[1]
        Yq = self.value.map(nb, "serial")(self.Zb, ca.DM(self.sb).T, ca.DM(self.sigmab).T)
        Y4 = ca.horzcat(*interleave([Y[:, i] for i in range(Y.shape[1])], [Yq[:, i] for i in range(nb)]))
        return rate_sums(Y4, self.ds, self.sizes)

    def _jd(self, J, P, nz: int):
        """J_j D_j (sum ny, nx) per sample, in time order (P: the points' selection, z = P x; nz: a
        point's size of z)."""
        out = []
        for j, Jj in enumerate(J):
            i = j // 2
            D = P[i * nz:(i + 1) * nz, :] if j % 2 == 0 else self.Db[i * nz:(i + 1) * nz, :]
            out.append(ca.mtimes(Jj, D))
        return out

    def jacobian_rows(self, Z, P):
        """dR_k/dx (nterms, nx)."""
        Y, J = self._samples(Z)
        rho, JD = point_weights(Y, self.ds), self._jd(J, P, Z.shape[0])
        return ca.vertcat(*[sum(ca.mtimes(rho[k:k + m, j].T, JDj[k:k + m, :]) for j, JDj in enumerate(JD))
                            for k, m in offsets(self.sizes)])

    def hessian_terms(self, Z, P, mu):
        """(the points' rho (sum ny, 2N+1), mu-weighted, for their per-point Hessian; the rest of
        sum_k mu_k d2R_k/dx2 (nx, nx)) with mu the terms' multipliers."""
        nb, nz = self.Zb.shape[1], Z.shape[0]
        Y, J = self._samples(Z)
        w, JD = point_weights(Y, self.ds), self._jd(J, P, nz)
        rho = ca.vertcat(*[mu[t] * w[k:k + m, :] for t, (k, m) in enumerate(offsets(self.sizes))])
        rq = rho[:, 1::2]
        Hq = self.hess.map(nb, "serial")(self.Zb, ca.DM(self.sb).T, ca.DM(self.sigmab).T, rq)
        H = ca.mtimes(self.Db.T, ca.mtimes(ca.diagcat(*[Hq[:, i * nz:(i + 1) * nz] for i in range(nb)]), self.Db))
        G = ca.horzcat(*[ca.mtimes(J[2 * i + 1].T, rq[:, i]) for i in range(nb)])
        H = H + self._curvature(self.x, G)
        for t, (k, m) in enumerate(offsets(self.sizes)):
            DJ = ca.mtimes(difference(len(JD), m), ca.vertcat(*[JDj[k:k + m, :] for JDj in JD]))
            H = H + mu[t] * ca.mtimes(DJ.T, ca.mtimes(ca.diag(ca.DM(np.repeat(2.0 / self.ds, m))), DJ))
        return rho[:, 0::2], H


__all__ = ["BetweenRate", "interleave"]
