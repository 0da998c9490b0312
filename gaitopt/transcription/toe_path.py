"""The toe-rotation subphase as in the paper (Section III-B2-4, eqs. (18)-(33)): a geometric path
q_r(s) and the time law s(t) of the zero dynamics about the stance toe.

Path (18). Each of the 15 chain coordinates (toe q0 first) is a cubic in a path variable s in [0, 1],
the Hermite cubic from (q_int, dq_r/ds(0)) to (q_f, dq_r/ds(1)) (rad; dq_r/ds in rad per unit s):

    q_r(s) = H0(s) q_int + H1(s) m0 + H2(s) q_f + H3(s) m1,     m0 = v_int / sdot(0),  m1 = dq_r/ds(1),

with H the cubic Hermite basis on [0, 1]. (q_int, v_int) is the heel-off state that ends the flat
subphase (q0 = 0, q0dot = 0), so the velocity is continuous there: qdot(0) = m0 sdot(0) = v_int. The
parameters of the subphase are the paper's: q_f, m1 (``spline.dq_f``) and sdot(0) > 0
(``spline.sdot0``, 1/s).

Time law. The chain is rooted at the stance toe and q0 rotates the whole robot about the toe axis
(world y through O_s), so the kinetic energy does not depend on q0 and the momentum conjugate to q0 is
the angular momentum about that axis, sigma = M(q)[0, :] qdot (N.m.s). With qdot = dq_r/ds sdot (19),
sigma = I(s) sdot, I(s) = M(q_r(s))[0, :] dq_r/ds (kg.m^2, the paper's (20)), and Lagrange's equation
of q0 with Gamma_0 = 0 reads d sigma/dt = G(q) = -d U/d q0 = m g x_G (N.m, x_G the centre of mass
ahead of the toe, (10)); in our dynamics G(q) = -tau_0(q, 0, 0). Dividing by sdot gives
d(sigma^2/2)/ds = I G, whence the closed form (21)-(22):

    V(s) = -int_0^s I(xi) G(q_r(xi)) dxi,     sdot(s) = sqrt(I(0)^2 sdot(0)^2 - 2 V(s)) / |I(s)|,

(V in kg^2.m^4/s^2, as sigma^2), and T_r = int_0^1 ds / sdot (26). Accelerations (27): qddot =
d2q_r/ds2 sdot^2 + dq_r/ds sddot; Gamma_0(q, qdot, qddot) is affine in sddot with slope I(s) ((28)-(31)),
so Gamma_0 = 0 fixes sddot wherever I(s) != 0 (23).

How it is transcribed, and why not (22) directly. The NLP evaluates constraints and the cost at grid
points with *numeric* Simpson weights in time and per-point derivatives (block-diagonal Hessians of
z_k = (q, v, a)(t_k)); see :mod:`gaitopt.transcription.nlp`. Sampling the path at points uniform in s
with sdot from (22) would put the points at unknown times t_k = int ds/sdot, so that the time
quadrature's weights would be variables (dw_k = ds / sdot_k), and V(s_k) would be a running integral
over the whole path at every point. Instead the toe subphase keeps its grid uniform in *time*,
t_k = T_r s_k (the 2M + 1 Simpson points), and the path variable's state at the points is lifted:

    lambda_k, lambdadot_k, lambdaddot_k = s(t_k), sdot(t_k), sddot(t_k)    (``toe.path``, 3 x (2M+1)),

tied together by the separated Hermite-Simpson rule of the 1-DoF double integrator (as
:mod:`gaitopt.transcription.hermite_simpson` does for q, but *without* the linear-acceleration rows:
here sddot is not free, it is fixed at each point by the zero moment), with h = T_r / M,

    lambda_m = (lambda_k + lambda_k+1)/2 + h/8 (lambdadot_k - lambdadot_k+1),
    lambdadot_m = (lambdadot_k + lambdadot_k+1)/2 + h/8 (lambdaddot_k - lambdaddot_k+1),
    lambda_k+1 - lambda_k = h/6 (lambdadot_k + 4 lambdadot_m + lambdadot_k+1),
    lambdadot_k+1 - lambdadot_k = h/6 (lambdaddot_k + 4 lambdaddot_m + lambdaddot_k+1),

with lambda_0 = 0, lambda_2M = 1 (this fixes T_r, (26)), lambdadot_0 = sdot(0), and lambdadot_k >= SDOT_MIN
> 0 (monotony, (23)-(24)). The lifted states z_k of :class:`~gaitopt.transcription.spline.PaperSpline`
are then (q_r(lambda_k), dq_r/ds(lambda_k) lambdadot_k, d2q_r/ds2(lambda_k) lambdadot_k^2 + dq_r/ds(lambda_k)
lambdaddot_k), and the problem's ``passive_toe`` path constraint Gamma_0(z_k) = 0 *is* the zero-moment
condition (31) that determines lambdaddot_k. Counting: per interval 6 new unknowns (lambda, lambdadot,
lambdaddot at the midpoint and the next knot) against 4 defects and 2 zero-moment rows, so for a
given path and sdot(0) the time law is determined, as in the paper; Hermite-Simpson is fourth order,
so the collocated lambdadot_k agrees with (22) to O(h^4) (:func:`closed_form_sdot`, tested; at 1 m/s
the largest relative difference was 5e-6 at M = 5 and 9e-9 at M = 20). The condition I(s) != 0 of
(23) is not imposed as a constraint: with Gamma_0 = I sddot + ... = 0 at the points, I -> 0 would
need an unbounded sddot, which the acceleration bounds of the lifted states exclude; on the optima
seen I(s) > 1 kg.m^2 throughout (:func:`closed_form_sdot` reports min |I|).

Limits, for every t, not only at the points (:meth:`ToePath.inequalities`). On each interval of the
grid, lambda(t) (the cubic Hermite below) stays in [lambda_k, lambda_k+1] if its Bezier control points do
(lambda_k + h lambdadot_k / 3 <= lambda_k+1, lambda_k+1 - h lambdadot_k+1 / 3 >= lambda_k; 2 rows per
interval), and sdot(t) >= 0 if the inner control points of its cubic are (lambdadot_k + h lambdaddot_k / 3,
lambdadot_k+1 - h lambdaddot_k+1 / 3; the knots have lambdadot >= SDOT_MIN): monotony (24) between the points.
Angles: the cubic path stays in the convex hull of its Bezier control points q_int, q_int + m0/3,
q_f - m1/3, q_f over s in [0, 1], so bounding the two inner ones bounds q for all t. Speeds: qdot =
dq_r/ds(lambda) sdot is a product; on interval k, dq_r/ds (a quadratic in s) lies in the hull of its
control points over [lambda_k, lambda_k+1], c = dq_r/ds(lambda_k), dq_r/ds(lambda_k) + (lambda_k+1 - lambda_k)/2
d2q_r/ds2(lambda_k), dq_r/ds(lambda_k+1), and sdot(t) in [0, D_k], D_k a variable (``toe.sdot_bound``,
1/s) above the four control points of its cubic; then |c_i| D_k <= qdot_max (45 rows per interval)
bounds |qdot| for all t. The bound is conservative by the hull's slack, which vanishes with the mesh
(O(h)).

Between the points (:meth:`ToePath.sampler`) lambda and lambdadot are interpolated with the
collocation's own scheme (lambda the cubic Hermite of (lambda, lambdadot) at the knots, lambdadot that of
(lambdadot, lambdaddot), both passing through the midpoints by the interpolation rows), and lambdaddot is
the paper's (31) at (lambda(t), lambdadot(t)): the sddot for which Gamma_0 = 0, (-Gamma_0 at sddot = 0) /
I(lambda); at the points it is the collocated lambdaddot_k (Gamma_0 = 0 holds there). Gamma_0 then
vanishes on any grid by construction, and what remains of the collocation error is the mismatch
between lambdaddot(t) and d lambdadot/dt, which the verification's simulation of the zero dynamics
(``passive_toe_drift``) measures: at 1 m/s, 4.5e-7 rad at M = 5 and 9e-9 rad at M = 20 (with the
quadratic interpolant of lambdaddot through the three points instead, 4.9e-7 rad at M = 5, and a
residual Gamma_0 of 9e-4 m g L_p between the points; 1.6e-2, beyond the verification's tolerance, on
an M = 5 optimum without the speed hull). q, v, a then follow from the path (19), (27). Units: s,
lambda dimensionless; sdot 1/s; sddot 1/s^2; T_r s.
"""

from __future__ import annotations

import weakref

import casadi as ca
import numpy as np

#: lower bound of the path speed sdot at every point (1/s): monotony (23)-(24) with a margin (the toe
#: subphase lasts at most 1 s, so the mean sdot is at least 1/s)
SDOT_MIN = 0.1
SDOT_MAX = 500.0  #: 1/s, a box for conditioning only
SDDOT_MAX = 1e5  #: 1/s^2, a box for conditioning only
PATH_SCALE = np.array([1.0, 10.0, 100.0])  #: nominal lambda, lambdadot, lambdaddot


def hermite_basis(x):
    """The cubic Hermite basis on [0, 1] at x (numpy array or CasADi row): lists (H, dH/dx, d2H/dx2) of
    the four functions for (p0, m0, p1, m1)."""
    x2, x3 = x * x, x * x * x
    H = [2 * x3 - 3 * x2 + 1, x3 - 2 * x2 + x, -2 * x3 + 3 * x2, x3 - x2]
    dH = [6 * x2 - 6 * x, 3 * x2 - 4 * x + 1, -6 * x2 + 6 * x, 3 * x2 - 2 * x]
    ddH = [12 * x - 6, 6 * x - 4, -12 * x + 6, 6 * x - 2]
    return H, dH, ddH


def path_eval(q0, m0, q1, m1, s):
    """q_r(s), dq_r/ds, d2q_r/ds2 (nq, n) of the Hermite path from (q0, m0) at s = 0 to (q1, m1) at s = 1,
    at path values s: CasADi row (1, n) with (nq, 1) columns, or numpy (n,) with (nq,) vectors."""
    cols = [q0, m0, q1, m1]
    if any(isinstance(c, (ca.MX, ca.SX)) for c in cols + [s]):
        return tuple(sum(ca.mtimes(c, B[k]) for k, c in enumerate(cols)) for B in hermite_basis(s))
    s = np.asarray(s, dtype=float)
    return tuple(sum(np.outer(np.ravel(c), B[k]) for k, c in enumerate(cols)) for B in hermite_basis(s))


def hs_defects(lam, lamd, lamdd, h):
    """The separated Hermite-Simpson defects of the double integrator lambda'' = lambdaddot over the
    intervals of a grid of 2M + 1 points in time order (rows (1, 2M+1) each): interpolation of lambda
    and lambdadot at the midpoints (dimensionless, 1/s) and Simpson collocation divided by h (1/s,
    1/s^2)."""
    n = lam.shape[1]
    k, m, k1 = slice(0, n - 2, 2), slice(1, n - 1, 2), slice(2, n, 2)
    il = lam[:, m] - (lam[:, k] + lam[:, k1]) / 2 - h / 8 * (lamd[:, k] - lamd[:, k1])
    ild = lamd[:, m] - (lamd[:, k] + lamd[:, k1]) / 2 - h / 8 * (lamdd[:, k] - lamdd[:, k1])
    cl = (lam[:, k1] - lam[:, k]) / h - (lamd[:, k] + 4 * lamd[:, m] + lamd[:, k1]) / 6
    cld = (lamd[:, k1] - lamd[:, k]) / h - (lamdd[:, k] + 4 * lamdd[:, m] + lamdd[:, k1]) / 6
    return il, ild, cl, cld


def hs_interpolate(path, T, tau):
    """lambda, lambdadot, lambdaddot (n,) at phase times tau (n,) in [0, T] (s) from the collocated
    states ``path`` (3, 2M+1) at t_i = T i / (2M): on each interval (knots k, k+1, midpoint m) lambda is
    the cubic Hermite of (lambda, lambdadot), lambdadot that of (lambdadot, lambdaddot), and lambdaddot
    the quadratic through its three values, so that all three pass through every point."""
    path = np.asarray(path, dtype=float)
    M = (path.shape[1] - 1) // 2
    h = T / M
    tau = np.clip(np.asarray(tau, dtype=float), 0.0, T)
    j = np.clip(np.floor(tau / h).astype(int), 0, M - 1)
    x = np.clip(tau / h - j, 0.0, 1.0)
    lk, lk1 = path[:, 2 * j], path[:, 2 * j + 2]
    ddm = path[2, 2 * j + 1]
    H = hermite_basis(x)[0]
    lam = H[0] * lk[0] + H[1] * h * lk[1] + H[2] * lk1[0] + H[3] * h * lk1[1]
    lamd = H[0] * lk[1] + H[1] * h * lk[2] + H[2] * lk1[1] + H[3] * h * lk1[2]
    l0, l1, l2 = 2 * (x - 0.5) * (x - 1), -4 * x * (x - 1), 2 * x * (x - 0.5)
    lamdd = l0 * lk[2] + l1 * ddm + l2 * lk1[2]
    return lam, lamd, lamdd


class ToePath:
    """The toe subphase's path q_r(s) and lifted time law on ``2 M + 1`` points (see the module
    docstring). ``phase``: the toe phase's name (its blocks are ``<phase>.path``, ``<phase>.T``)."""

    def __init__(self, M: int, phase: str = "toe", nq: int = 15):
        self.M = int(M)
        self.phase = phase
        self.nq = int(nq)  #: chain coordinates (the robot's Dims.nq)

    @property
    def block(self) -> str:
        return f"{self.phase}.path"

    @property
    def bound_block(self) -> str:
        """D_k (1, M), 1/s: an upper bound of sdot(t) on interval k (the speed limits' hull)."""
        return f"{self.phase}.sdot_bound"

    # --- declaration --------------------------------------------------------------------------------
    def declare(self, layout, limits, T_max: float) -> None:
        """``spline.dq_f`` (nq, rad per unit s), ``spline.sdot0`` (1/s) and the lifted states."""
        vmax = limits.velocity
        layout.add("spline.dq_f", (self.nq, 1), -vmax * T_max, vmax * T_max, 0.0, 0.1)
        layout.add("spline.sdot0", (1, 1), SDOT_MIN, SDOT_MAX, 10.0, 10.0)
        n = 2 * self.M + 1
        lo = np.tile(np.array([0.0, SDOT_MIN, -SDDOT_MAX])[:, None], n)
        hi = np.tile(np.array([1.0, SDOT_MAX, SDDOT_MAX])[:, None], n)
        hi[0, 0] = 0.0  # lambda(0) = 0
        lo[0, -1] = 1.0  # lambda(T_r) = 1: the subphase ends where the path does (26)
        layout.add(self.block, (3, n), lo, hi, 0.0, PATH_SCALE)
        layout.add(self.bound_block, (1, self.M), 0.0, 2 * SDOT_MAX, 10.0, 10.0)

    # --- symbolic (and numeric) views ---------------------------------------------------------------
    @staticmethod
    def params(var, q_int, v_int):
        """(q_int, m0, q_f, m1) of the path, m0 = v_int / sdot(0)."""
        return q_int, v_int / var["spline.sdot0"], var["spline.q_f"], var["spline.dq_f"]

    def points(self, var, q_int, v_int):
        """q, v, a (nq, 2M+1) at the toe subphase's points, from the path and the lifted lambda."""
        lam = var[self.block]
        q, dq, ddq = path_eval(*self.params(var, q_int, v_int), lam[0, :])
        ld, ldd = lam[1, :], lam[2, :]
        if isinstance(q, (ca.MX, ca.SX)):
            rep = lambda r: ca.repmat(r, self.nq, 1)  # noqa: E731
        else:
            rep = lambda r: np.tile(np.asarray(r).reshape(1, -1), (self.nq, 1))  # noqa: E731
        return q, dq * rep(ld), ddq * rep(ld * ld) + dq * rep(ldd)

    def end_velocity(self, var):
        """qdot at the impact (nq, 1): dq_r/ds(1) sdot(1) (25)."""
        return var["spline.dq_f"] * var[self.block][1, -1]

    def equalities(self, var):
        lam = var[self.block]
        h = var[f"{self.phase}.T"] / self.M
        il, ild, cl, cld = hs_defects(lam[0:1, :], lam[1:2, :], lam[2:3, :], h)
        M = self.M
        return [(f"{self.phase}.path_interpolation", ca.vec(il), np.full(M, 0.01)),
                (f"{self.phase}.path_interpolation_rate", ca.vec(ild), np.full(M, 0.1)),
                (f"{self.phase}.path_collocation", ca.vec(cl), np.full(M, 1.0)),
                (f"{self.phase}.path_collocation_rate", ca.vec(cld), np.full(M, 10.0)),
                (f"{self.phase}.path_start_rate", lam[1, 0] - var["spline.sdot0"], 1.0)]

    def inequalities(self, var, q_int, v_int, limits):
        """Angle and speed limits for all t (see the module docstring): the path's angle hull (all 15
        rows; the first inner control point's toe row is q0 = 0 identically, relaxed as in
        HermiteSimpson), lambda(t) within its interval and sdot(t) >= 0, sdot(t) <= D_k, and the speed
        hull |c_i| D_k <= qdot_max."""
        q0, m0, q1, m1 = self.params(var, q_int, v_int)
        lo = limits.lower.copy()
        lo[0] = -np.inf
        P, D, M = var[self.block], var[self.bound_block], self.M
        h = var[f"{self.phase}.T"] / M
        lk, lk1 = P[0, 0:2 * M - 1:2], P[0, 2:2 * M + 1:2]
        dk, dk1 = P[1, 0:2 * M - 1:2], P[1, 2:2 * M + 1:2]
        ak, ak1 = P[2, 0:2 * M - 1:2], P[2, 2:2 * M + 1:2]
        d_in, d_out = dk + h / 3 * ak, dk1 - h / 3 * ak1
        _, dq, ddq = path_eval(q0, m0, q1, m1, P[0, 0:2 * M + 1:2])
        c = [dq[:, :M], dq[:, :M] + ca.repmat((lk1 - lk) / 2, self.nq, 1) * ddq[:, :M], dq[:, 1:]]
        vm = np.tile(limits.velocity[:, None], M).ravel("F")
        Dr = ca.repmat(D, self.nq, 1)
        out = [(f"{self.phase}.path_hull_q_in", q0 + m0 / 3, lo, limits.upper, 1.0),
               (f"{self.phase}.path_hull_q_out", q1 - m1 / 3, limits.lower, limits.upper, 1.0),
               (f"{self.phase}.path_within_interval",
                ca.vec(ca.vertcat(lk1 - lk - h / 3 * dk, lk1 - h / 3 * dk1 - lk)), 0.0, np.inf, 0.1),
               (f"{self.phase}.path_monotony", ca.vec(ca.vertcat(d_in, d_out)), 0.0, np.inf, 10.0),
               (f"{self.phase}.path_sdot_bound", ca.vec(ca.vertcat(D - dk, D - d_in, D - d_out, D - dk1)),
                0.0, np.inf, 10.0)]
        for i, ci in enumerate(c):
            out.append((f"{self.phase}.path_hull_v{i}", ca.vec(ci * Dr), -vm, vm, vm))
        return out

    # --- numeric ------------------------------------------------------------------------------------
    def sampler(self, values, q_int, v_int, dyn):
        """tau (n,) (s, from heel-off) -> q, v, a (n, 15) of the toe subphase (numeric ``values``):
        lambda, lambdadot interpolated, lambdaddot by the zero moment (31) (see the module docstring)."""
        path = np.asarray(values[self.block], dtype=float).reshape(3, -1)
        T = float(np.ravel(values[f"{self.phase}.T"])[0])
        pars = [np.ravel(p) for p in self.params(values, np.ravel(q_int), np.ravel(v_int))]
        zm = zero_moment_function(dyn)

        def sample(tau):
            lam, ld, ldd = hs_interpolate(path, T, tau)
            q, dq, ddq = path_eval(*pars, lam)
            if len(lam):
                by31, I = (np.array(x).ravel() for x in zm.map(len(lam))(q, dq, ddq, ld))
                ok = np.abs(I) > 1e-9  # (23); elsewhere the interpolant
                ldd = np.where(ok, by31, ldd)
            return q.T, (dq * ld).T, (ddq * ld**2 + dq * ldd).T

        return sample

    def guess(self, T: float, v_f) -> dict:
        """Initial values: the path as today's cubic in time, s = t / T_r (sdot = 1/T_r, sddot = 0,
        dq_r/ds(1) = v_f T_r). Gamma_0 = 0 then does not hold; the solver makes it hold."""
        n = 2 * self.M + 1
        path = np.vstack([np.linspace(0.0, 1.0, n), np.full(n, 1.0 / T), np.zeros(n)])
        return {"spline.sdot0": np.array([1.0 / T]), "spline.dq_f": np.ravel(v_f) * T, self.block: path,
                self.bound_block: np.full((1, self.M), 1.2 / T)}


_ZERO_MOMENT = weakref.WeakKeyDictionary()


def zero_moment_function(dyn) -> ca.Function:
    """(q, dq/ds, d2q/ds2 (nq,), sdot) -> (sddot, I): the paper's (31), sddot = -Gamma_0(q, dq/ds sdot,
    d2q/ds2 sdot^2) / I with I = M(q)[0, :] dq/ds (Gamma_0 is affine in sddot with slope I). Cached
    per dynamics object."""
    if dyn not in _ZERO_MOMENT:
        nq = dyn.nq
        q, dq, ddq, ld = (ca.MX.sym(n, k) for n, k in (("q", nq), ("dq", nq), ("ddq", nq), ("sdot", 1)))
        I = ca.mtimes(dyn.mass_matrix(q)[0, :], dq)
        g0 = dyn.inverse_dynamics(q, dq * ld, ddq * ld**2)[0][0]
        _ZERO_MOMENT[dyn] = ca.Function("zero_moment_sddot", [q, dq, ddq, ld], [-g0 / I, I])
    return _ZERO_MOMENT[dyn]


# --- the paper's closed form, numerically (a check of the transcription) ---------------------------
def path_functions(dyn):
    """Numeric CasADi Functions of a point of the path: (q, dq/ds) -> I = M(q)[0, :] dq/ds (kg.m^2) and
    q -> G = -tau_0(q, 0, 0) = m g x_G (N.m), the gravity moment about the toe axis."""
    nq = dyn.nq
    q, dq = ca.SX.sym("q", nq), ca.SX.sym("dq", nq)
    I = ca.mtimes(dyn.mass_matrix(q)[0, :], dq)
    G = -dyn.inverse_dynamics(q, ca.SX.zeros(nq), ca.SX.zeros(nq))[0][0]
    return ca.Function("path_inertia", [q, dq], [I]), ca.Function("gravity_moment", [q], [G])


def closed_form_sdot(dyn, q_int, m0, q_f, m1, sdot0: float, s, fine: int = 2000):
    """sdot(s) by the paper's (21)-(22) for the path (q_int, m0) -> (q_f, m1) and sdot(0) = sdot0, at
    path values s (n,) in [0, 1], with V(s) = -int_0^s I G dxi by the composite Simpson rule on
    ``fine`` intervals (then linearly interpolated, whose error is O(fine^-2)). Also returns T_r =
    int_0^1 ds / sdot (26) (s) and min |I| (kg.m^2). NaN where I(0)^2 sdot0^2 - 2 V(s) < 0 (the path
    cannot be travelled: s would stop and turn back)."""
    If, Gf = path_functions(dyn)
    xi = np.linspace(0.0, 1.0, 2 * fine + 1)
    q, dq, _ = path_eval(q_int, m0, q_f, m1, xi)
    I = np.array(If.map(len(xi))(q, dq)).ravel()
    G = np.array(Gf.map(len(xi))(q)).ravel()
    f = -I * G  # dV/ds
    V = np.zeros_like(xi)  # cumulative Simpson on pairs of intervals, trapezoid-corrected at the odd ones
    dx = xi[1] - xi[0]
    V[2::2] = np.cumsum(dx / 3 * (f[0:-2:2] + 4 * f[1:-1:2] + f[2::2]))
    V[1::2] = V[0:-1:2] + dx / 12 * (5 * f[0:-1:2] + 8 * f[1::2] - f[2::2])  # quadratic through 3 points
    rad = I[0] ** 2 * sdot0**2 - 2 * V
    sd = np.where(rad >= 0, np.sqrt(np.maximum(rad, 0.0)), np.nan) / np.abs(I)
    inv = 1.0 / sd
    Tr = dx / 3 * (inv[0] + 4 * inv[1:-1:2].sum() + 2 * inv[2:-1:2].sum() + inv[-1])
    return np.interp(np.asarray(s, dtype=float), xi, sd), float(Tr), float(np.min(np.abs(I)))
