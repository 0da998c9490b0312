"""gaitopt.dynamics.symbolic against Pinocchio's own algorithms, hand-computed wrenches and finite
differences.

The CasADi recursion reads the Pinocchio model; here every Function is compared with the corresponding
Pinocchio algorithm (rnea, data.f, centerOfMass, computeCentroidalMomentum, framesForwardKinematics,
getFrameVelocity, crba, impulseDynamics) at seeded random states, and its CasADi derivative with central
finite differences.
"""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from gaitopt.dynamics.symbolic import BipedDynamics
from gaitopt.robot.model import NQ, default_params_path, load_biped

TOL = 1e-9
N_STATES = 50
N_IMPACTS = 12
OPERATIONAL_FRAMES = [f"{s}_{p}" for s in ("st", "sw") for p in ("toe", "heel", "sole", "sole_fl", "sole_fr",
                                                                 "sole_bl", "sole_br")] + ["trunk_center"]


@pytest.fixture(scope="module")
def biped():
    return load_biped(default_params_path())


@pytest.fixture(scope="module")
def dyn(biped):
    return BipedDynamics(biped)


def _np(x):
    return np.array(x, dtype=float).squeeze()


def _states(biped, n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield biped.random_q(rng), rng.uniform(-3.0, 3.0, NQ), rng.uniform(-20.0, 20.0, NQ)


def _maxerr(a, b):
    return float(np.max(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))))


# ---------------------------------------------------------------- against Pinocchio -----------------
def test_inverse_dynamics_equals_rnea_and_data_f(biped, dyn):
    m, d = biped.chain, biped.chain.createData()
    e_tau = e_w = 0.0
    for q, v, a in _states(biped, N_STATES, 1):
        tau, w = dyn.inverse_dynamics(q, v, a)
        tau_pin = pin.rnea(m, d, q, v, a)
        w_pin = d.liMi[1].act(d.f[1]).vector  # joint 1 hangs from the world at O_s: world axes, about O_s
        e_tau = max(e_tau, _maxerr(_np(tau), tau_pin))
        e_w = max(e_w, _maxerr(_np(w), w_pin))
        # the toe torque is the moment of the ground wrench about the toe line (y at q0 = 0, rotated by q0)
        assert _np(tau)[0] == pytest.approx(float(d.f[1].angular[1]), abs=TOL)
    assert e_tau <= TOL, e_tau
    assert e_w <= TOL, e_w


def test_com_and_angular_momentum(biped, dyn):
    m, d = biped.chain, biped.chain.createData()
    e_c = e_h = 0.0
    for q, v, _ in _states(biped, N_STATES, 2):
        e_c = max(e_c, _maxerr(_np(dyn.com(q)), pin.centerOfMass(m, d, q)))
        pin.computeCentroidalMomentum(m, d, q, v)  # hg about the CoM
        h_toe = d.hg.angular + np.cross(d.com[0], d.hg.linear)
        e_h = max(e_h, _maxerr(_np(dyn.angular_momentum(q, v)), h_toe))
    assert e_c <= TOL, e_c
    assert e_h <= TOL, e_h


def test_frame_placements_and_velocities(biped, dyn):
    m, d = biped.chain, biped.chain.createData()
    place = {f: dyn.placement(f) for f in OPERATIONAL_FRAMES}
    vel = {f: dyn.velocity(f) for f in OPERATIONAL_FRAMES}
    e_p = e_v = 0.0
    for q, v, _ in _states(biped, N_STATES, 3):
        pin.forwardKinematics(m, d, q, v)
        pin.updateFramePlacements(m, d)
        for f in OPERATIONAL_FRAMES:
            fid = m.getFrameId(f)
            p, R = place[f](q)
            e_p = max(e_p, _maxerr(_np(p), d.oMf[fid].translation), _maxerr(_np(R), d.oMf[fid].rotation))
            lin, ang = vel[f](q, v)
            fv = pin.getFrameVelocity(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
            e_v = max(e_v, _maxerr(_np(lin), fv.linear), _maxerr(_np(ang), fv.angular))
    assert e_p <= TOL, e_p
    assert e_v <= TOL, e_v


def test_mass_matrix_equals_crba(biped, dyn):
    m, d = biped.chain, biped.chain.createData()
    e = 0.0
    for q, _, _ in _states(biped, N_STATES, 4):
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        Mc = _np(dyn.mass_matrix(q))
        e = max(e, _maxerr(Mc, M))
        assert _maxerr(Mc, Mc.T) <= TOL
    assert e <= TOL, e


def test_impact_equals_impulse_dynamics(biped, dyn):
    fm, fd = biped.floating, biped.floating.createData()
    fid = fm.getFrameId("sw_toe")
    land_lin_ang = dyn.floating_velocity("sw_toe")
    e_V = e_I = e_land = e_r = 0.0
    for q, v, _ in _states(biped, N_IMPACTS, 5):
        Vp, imp = (_np(x) for x in dyn.impact(q, v))
        fq, fv = biped.floating_q(q), biped.floating_v(v)
        pin.computeJointJacobians(fm, fd, fq)
        pin.updateFramePlacements(fm, fd)
        J = pin.getFrameJacobian(fm, fd, fid, pin.LOCAL_WORLD_ALIGNED)
        dq_after = pin.impulseDynamics(fm, fd, fq, fv, J, 0.0, 0.0)
        e_V = max(e_V, _maxerr(Vp, dq_after))
        e_I = max(e_I, _maxerr(imp, fd.impulse_c))
        lin, ang = land_lin_ang(q, Vp)
        e_land = max(e_land, float(np.abs(np.r_[_np(lin), _np(ang)]).max()))
        e_r = max(e_r, float(np.abs(_np(dyn.impact_residual(q, v, Vp, imp))).max()))
        # the impulse is not trivially zero: the landing foot was moving before the impact
        lin0, ang0 = land_lin_ang(q, fv)
        assert np.abs(np.r_[_np(lin0), _np(ang0)]).max() > 1e-2
        assert np.abs(imp).max() > 1e-2
    assert e_V <= TOL, e_V
    assert e_I <= TOL, e_I
    assert e_land <= TOL, e_land
    assert e_r <= TOL, e_r


def test_floating_velocity_matches_chain_velocity(biped, dyn):
    """The floating model with the base rotating about the toe line at q0dot is the chain."""
    e = 0.0
    for q, v, _ in _states(biped, 10, 6):
        V = biped.floating_v(v)
        np.testing.assert_array_equal(_np(dyn.floating_from_chain(v)), V)
        for f in ("sw_toe", "sw_heel", "trunk_center", "st_heel"):
            a = np.r_[[_np(x) for x in dyn.floating_velocity(f)(q, V)]]
            b = np.r_[[_np(x) for x in dyn.velocity(f)(q, v)]]
            e = max(e, _maxerr(a, b))
    assert e <= TOL, e


def test_static_wrench_is_the_weight(biped, dyn):
    mg = 40.75 * 9.81
    assert mg == pytest.approx(399.7575, abs=1e-12)
    rng = np.random.default_rng(8)
    z = np.zeros(NQ)
    for _ in range(20):
        q = biped.random_q(rng)
        _, w = dyn.inverse_dynamics(q, z, z)
        w = _np(w)
        assert w[2] == pytest.approx(mg, abs=TOL)
        assert abs(w[0]) <= TOL and abs(w[1]) <= TOL
        # the moment is the weight's: c x (0, 0, m g), so the ZMP is under the CoM
        c = _np(dyn.com(q))
        np.testing.assert_allclose(w[3:], np.cross(c, [0.0, 0.0, mg]), atol=TOL)
        np.testing.assert_allclose(_np(dyn.zmp(w)), c[:2], atol=TOL)


# ---------------------------------------------------------------- contact formulas ------------------
def _point_force(f, x, y):
    """Wrench about O_s of a force f = (fx, fy, fz) applied at the sole point (x, y, 0)."""
    f = np.asarray(f, dtype=float)
    return np.r_[f, np.cross([x, y, 0.0], f)]


def test_zmp_of_a_vertical_force(dyn):
    for x, y in ((-0.05, 0.01), (-0.17, -0.039), (0.0, 0.0), (-0.3, 0.2)):
        w = _point_force([0.0, 0.0, 350.0], x, y)
        np.testing.assert_allclose(_np(dyn.zmp(w)), [x, y], atol=1e-15)


def test_flat_contact_formulas(biped, dyn):
    L, lw, mu = biped.foot_length, biped.foot_width, biped.friction
    fz = 400.0
    # inside the sole: every condition holds, and equals the hand-computed value
    x, y = -0.06, 0.015
    g = _np(dyn.flat_contact(_point_force([30.0, -20.0, fz], x, y)))
    np.testing.assert_allclose(g, [fz, mu * fz - np.sqrt(30.0**2 + 20.0**2 + 1e-6), -x * fz, (L + x) * fz,
                                   (lw / 2 - y) * fz, (lw / 2 + y) * fz], rtol=1e-14, atol=1e-10)
    assert g.shape == (6,) and np.all(g > 0)
    # one condition fails for each way of leaving the support rectangle
    cases = {2: (0.01, 0.0), 3: (-L - 0.01, 0.0), 4: (-0.05, lw / 2 + 0.01), 5: (-0.05, -lw / 2 - 0.01)}
    for k, (x, y) in cases.items():
        g = _np(dyn.flat_contact(_point_force([0.0, 0.0, fz], x, y)))
        assert g[k] < 0 and np.all(np.delete(g, k) > 0), (k, g)
    # friction: outside the cone -> g[1] < 0; pulling on the ground -> g[0] < 0
    assert _np(dyn.flat_contact(_point_force([0.8 * fz, 0.0, fz], -0.05, 0.0)))[1] < 0
    assert _np(dyn.flat_contact(_point_force([0.0, 0.0, -fz], -0.05, 0.0)))[0] < 0
    # the ZMP at the corners is on the boundary (the ZMP rows; row 1 is the friction cone)
    for x, y in ((0.0, lw / 2), (-L, -lw / 2)):
        g = _np(dyn.flat_contact(_point_force([0.0, 0.0, fz], x, y)))
        assert np.min(np.delete(g, 1)) == pytest.approx(0.0, abs=1e-10)


def test_toe_contact_formulas(biped, dyn):
    lw, mu = biped.foot_width, biped.friction
    fz = 300.0
    g = _np(dyn.toe_contact(_point_force([10.0, 5.0, fz], 0.0, 0.02)))
    np.testing.assert_allclose(g, [fz, mu * fz - np.sqrt(125.0 + 1e-6), (lw / 2 - 0.02) * fz, (lw / 2 + 0.02) * fz],
                               rtol=1e-14, atol=1e-10)
    assert g.shape == (4,)
    g = _np(dyn.toe_contact(_point_force([0.0, 0.0, fz], 0.0, -lw / 2 - 0.005)))
    assert g[3] < 0 and np.all(g[:3] > 0)
    g = _np(dyn.toe_contact(_point_force([0.0, 0.0, fz], 0.0, lw / 2 + 0.005)))
    assert g[2] < 0 and g[3] > 0


def test_relabel_function_equals_biped_relabel(biped, dyn):
    rng = np.random.default_rng(9)
    q, v = biped.random_q(rng), rng.uniform(-1, 1, NQ)
    qn, vn = dyn.relabel(q, v)
    q_ref, v_ref = biped.relabel(q, v)
    np.testing.assert_array_equal(_np(qn), q_ref)
    np.testing.assert_array_equal(_np(vn), v_ref)


# ---------------------------------------------------------------- derivatives ----------------------
def _jacobian(f: ca.Function):
    """CasADi Jacobian of all outputs (stacked, column-major) w.r.t. all inputs (stacked)."""
    syms = [ca.MX.sym(f"x{i}", *f.size_in(i)) for i in range(f.n_in())]
    outs = f.call(syms)
    y = ca.vertcat(*[ca.vec(o) for o in outs])
    x = ca.vertcat(*[ca.vec(s) for s in syms])
    return ca.Function("J", syms, [ca.jacobian(y, x)])


def _stacked(f: ca.Function, x, sizes):
    parts = np.split(x, np.cumsum(sizes)[:-1])
    return np.concatenate([np.array(o, dtype=float).ravel(order="F") for o in f.call([ca.DM(p) for p in parts])])


def _fd_check(f: ca.Function, args, h=1e-6, rtol=1e-6):
    """Max over rows of |J - J_fd| / scale_row, scale_row = max(1, |y_row|, max |J_row|).

    Central differences: truncation error ~ h^2 |y'''| / 6 ~ 1e-13 here, round-off ~ eps |y| / h
    ~ 2e-10 |y| (eps = 2.2e-16). So the error relative to the row's own magnitude is ~1e-9; rtol = 1e-6
    leaves a margin of ~1000 yet catches any wrong term, whose error is O(|J|). Rows are scaled by their
    own size (the friction-cone row is in N^2, the ZMP rows in N.m)."""
    sizes = [int(np.size(a)) for a in args]
    x0 = np.concatenate([np.ravel(a, order="F") for a in args]).astype(float)
    J = np.array(_jacobian(f).call([ca.DM(a) for a in args])[0], dtype=float)
    y0 = _stacked(f, x0, sizes)
    Jfd = np.empty_like(J)
    for k in range(x0.size):
        e = np.zeros_like(x0)
        e[k] = h
        Jfd[:, k] = (_stacked(f, x0 + e, sizes) - _stacked(f, x0 - e, sizes)) / (2 * h)
    scale = np.maximum(1.0, np.maximum(np.abs(y0), np.abs(J).max(axis=1)))
    rel = float((np.abs(J - Jfd).max(axis=1) / scale).max())
    assert np.abs(J).max() > 1e-3  # a non-trivial Jacobian
    return rel


@pytest.fixture(scope="module")
def point(biped, dyn):
    rng = np.random.default_rng(10)
    q, v, a = biped.random_q(rng), rng.uniform(-3, 3, NQ), rng.uniform(-20, 20, NQ)
    Vp, imp = (_np(x) for x in dyn.impact(q, v))
    return q, v, a, Vp, imp


@pytest.mark.parametrize("name", ["inverse_dynamics", "com", "angular_momentum", "placement_sw_toe",
                                  "velocity_sw_heel", "impact_residual", "flat_contact", "toe_contact"])
def test_derivatives_match_finite_differences(dyn, point, name):
    q, v, a, Vp, imp = point
    cases = {
        "inverse_dynamics": (dyn.inverse_dynamics, [q, v, a]),
        "com": (dyn.com, [q]),
        "angular_momentum": (dyn.angular_momentum, [q, v]),
        "placement_sw_toe": (dyn.placement("sw_toe"), [q]),
        "velocity_sw_heel": (dyn.velocity("sw_heel"), [q, v]),
        "impact_residual": (dyn.impact_residual, [q, v, Vp, imp]),
        "flat_contact": (dyn.flat_contact, [_np(dyn.inverse_dynamics(q, v, a)[1])]),
        "toe_contact": (dyn.toe_contact, [_np(dyn.inverse_dynamics(q, v, a)[1])]),
    }
    f, args = cases[name]
    rel = _fd_check(f, args)
    assert rel <= 1e-6, rel


def test_impact_derivative_matches_finite_differences(dyn, point):
    """The impact map solves the KKT system [M -J'; J 0], condition number ~3e5 here, so round-off in the
    finite differences is amplified: measured ~1e-11 / h relative (1e-5 at h = 1e-6, above rtol), while
    truncation is ~2 h^2 (2e-6 at h = 1e-3). h = 1e-4 balances the two at ~1e-7 (measured 4e-8 to 1.5e-7
    over seeds); the same rtol = 1e-6 still catches any wrong term."""
    q, v, _, _, _ = point
    rel = _fd_check(dyn.impact, [q, v], h=1e-4)
    assert rel <= 1e-6, rel
