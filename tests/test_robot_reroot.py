"""Proofs that the re-rooted chain is the URDF's robot (gaitopt.robot.reroot, gaitopt.robot.mirror).

For random states within the limits (seeded), the URDF's own pelvis-rooted floating-base model is put
in the same motion, computed from that model alone: leg angles q_urdf = -q_chain on the stance leg
(reversed) and +q_chain on the swing leg, locked joints at their angles, and the base (the pelvis)
placed, moving and accelerating so that its stance toe frame is where the chain's is: rotated by q0
about the world y axis through the origin, at rate v0 and acceleration a0. Then, to 1e-9:

* every URDF frame is where the chain's copy of it is (placement relative to the stance toe, which is
  the world), and moves as it does (spatial velocity in its own frame);
* the total mass and the centre of mass agree;
* RNEA: with the ground wrench the chain's RNEA reports at its first joint applied to the stance foot
  as an external force, the URDF model's base needs no wrench (residual ~0) and its leg torques are
  the chain's with the sign relation (tau_chain = sign tau_urdf).

The floating model is the chain with a free-flyer at the toe (mass matrix, RNEA, frames), and the
relabeling E is proven geometrically (1e-12), as tests/test_robot_relabel.py does for the Hydroid.
The toy robot (tests/toy_biped.py) always runs; the G1 and Talos need example-robot-data.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import toy_biped
from robots_extra import needs_erd

from gaitopt.provenance import problems_dir
from gaitopt.robot.reroot import FOOT_POINTS, STANCE, SWING, load_rerooted

TOL = 1e-9  #: equality with the URDF model (m, rad, kg, N, N.m)
TOL_RELABEL = 1e-12
N_RANDOM = 20
MIRROR = np.diag([1.0, -1.0, 1.0])
MEASURED: dict[str, float] = {}  #: worst errors, printed at the end of the module (pytest -s)

ROBOTS = ["toy", pytest.param("g1", marks=needs_erd), pytest.param("talos", marks=needs_erd)]


@pytest.fixture(scope="module", params=ROBOTS)
def rb(request, tmp_path_factory):
    if request.param == "toy":
        return load_rerooted(toy_biped.write(tmp_path_factory.mktemp("toy")))
    return load_rerooted(problems_dir() / request.param / f"{request.param}.toml")


@pytest.fixture(scope="module", autouse=True)
def report():
    yield
    print("\nmeasured max abs errors:\n" + "\n".join(f"  {k}: {v:.2e}" for k, v in sorted(MEASURED.items())))


def _measure(rb, name: str, err: float) -> float:
    key = f"{rb.description.name}: {name}"
    MEASURED[key] = max(MEASURED.get(key, 0.0), err)
    return err


def _se3_err(A: pin.SE3, B: pin.SE3) -> float:
    return max(np.abs(A.rotation - B.rotation).max(), np.abs(A.translation - B.translation).max())


def _random_state(rb, rng):
    q = rb.random_q(rng)
    v = rng.uniform(-1.0, 1.0, rb.nq) * np.minimum(rb.limits.velocity, 8.0)
    a = rng.uniform(-20.0, 20.0, rb.nq)
    return q, v, a


class Urdf:
    """The URDF's pelvis-rooted model with a frame at the stance toe, driven by the chain's state."""

    def __init__(self, rb):
        desc = rb.description
        self.model = pin.Model(desc.model)
        self.model.gravity = rb.chain.gravity  # the description's g (the URDF has none)
        st = desc.legs[STANCE]
        foot = self.model.frames[self.model.getFrameId(st.foot, pin.FrameType.BODY)]
        toe = foot.placement * pin.SE3(np.eye(3), st.sole.points()["toe"])
        self.toe = self.model.addFrame(pin.Frame("stance toe", foot.parentJoint, toe, pin.FrameType.OP_FRAME), False)
        self.ankle = foot.parentJoint
        self.data = self.model.createData()
        # the stated relation: stance leg reversed, q_urdf = -q_chain; swing leg q_urdf = +q_chain
        self.legs = [(f"st_{r}", n, -1.0) for r, n in zip(st.roles, st.joints)]
        self.legs += [(f"sw_{r}", n, 1.0) for r, n in zip(desc.legs[SWING].roles, desc.legs[SWING].joints)]
        self.q_locked = desc.locked_configuration()
        self.names = rb.joint_names

    def state(self, q, v, a):
        """(q, v, a) of the URDF model in the chain's motion (base from this model's kinematics only)."""
        m, d = self.model, self.data
        qu, vu, au = self.q_locked.copy(), np.zeros(m.nv), np.zeros(m.nv)
        for c, n, s in self.legs:
            j, k = m.getJointId(n), self.names.index(c)
            qu[m.idx_qs[j]], vu[m.idx_vs[j]], au[m.idx_vs[j]] = s * q[k], s * v[k], s * a[k]
        pin.framesForwardKinematics(m, d, qu)
        base = pin.SE3(pin.utils.rotate("y", q[0]), np.zeros(3)) * d.oMf[self.toe].inverse()
        qu[:7] = pin.SE3ToXYZQUAT(base)
        J = pin.computeFrameJacobian(m, d, qu, self.toe, pin.LOCAL)
        twist = np.array([0, 0, 0, 0, v[0], 0.0])
        vu[:6] = np.linalg.solve(J[:, :6], twist - J[:, 6:] @ vu[6:])
        pin.forwardKinematics(m, d, qu, vu, au)
        bias = pin.getFrameAcceleration(m, d, self.toe, pin.LOCAL).vector
        au[:6] = np.linalg.solve(J[:, :6], np.array([0, 0, 0, 0, a[0], 0.0]) - bias)
        pin.forwardKinematics(m, d, qu, vu, au)
        pin.updateFramePlacements(m, d)
        return qu, vu, au


def test_the_urdf_model_is_driven_as_the_chain(rb):
    """The driver above puts the URDF's stance toe exactly in the chain's motion (else the proofs
    below would compare different motions)."""
    u = Urdf(rb)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, v, a = _random_state(rb, rng)
        u.state(q, v, a)
        m, d = u.model, u.data
        assert _se3_err(d.oMf[u.toe], pin.SE3(pin.utils.rotate("y", q[0]), np.zeros(3))) <= 1e-12
        np.testing.assert_allclose(pin.getFrameVelocity(m, d, u.toe, pin.LOCAL).vector, [0, 0, 0, 0, v[0], 0], atol=1e-11)
        np.testing.assert_allclose(pin.getFrameAcceleration(m, d, u.toe, pin.LOCAL).vector, [0, 0, 0, 0, a[0], 0],
                                   atol=1e-9)


def test_chain_structure(rb):
    m = rb.chain
    n = len(rb.description.legs[STANCE].joints)
    assert rb.nq == m.nq == m.nv == 1 + 2 * n and rb.joint_names[0] == "toe"
    assert [m.parents[i] for i in range(1, m.njoints)] == list(range(m.njoints - 1)), "one serial chain"
    st = [f"st_{r}" for r in reversed(rb.description.legs[STANCE].roles)]
    assert list(rb.joint_names) == ["toe", *st, *[f"sw_{r}" for r in rb.description.legs[SWING].roles]]
    assert m.joints[1].shortname() == "JointModelRY"
    f = rb.floating
    assert f.names[1] == "root_joint" and tuple(f.names[2:]) == rb.actuated_names and f.nv == 6 + rb.na
    for side in ("st", "sw"):
        for p in FOOT_POINTS:
            assert m.existFrame(f"{side}_{p}") and f.existFrame(f"{side}_{p}")
    assert m.existFrame("trunk_center")
    # joint sources: the stated sign relation, the URDF joints by role
    for s in rb.joint_sources[1:]:
        leg = rb.description.legs[STANCE if s.chain.startswith("st_") else SWING]
        assert s.urdf == leg.joints[leg.roles.index(s.role)] and s.sign == (-1.0 if s.chain.startswith("st_") else 1.0)


def test_geometry_at_q0(rb):
    """At q = 0 the robot stands as in the URDF's zero configuration: the stance toe at the origin, the
    soles flat (every sole point at z = 0 when the URDF's soles are coplanar), the pelvis where the URDF
    puts it relative to the stance toe."""
    m, d = rb.chain, rb.chain.createData()
    pin.framesForwardKinematics(m, d, rb.neutral())
    assert _se3_err(d.oMf[m.getFrameId("st_toe")], pin.SE3.Identity()) <= 1e-15
    sole = rb.description.legs[STANCE].sole
    np.testing.assert_allclose(d.oMf[m.getFrameId("st_heel")].translation, [-sole.length, 0, 0], atol=1e-15)
    for side in ("st", "sw"):
        for p in FOOT_POINTS:
            assert abs(d.oMf[m.getFrameId(f"{side}_{p}")].translation[2]) <= 1e-12, (side, p)
    u = Urdf(rb)
    pin.framesForwardKinematics(u.model, u.data, u.q_locked)
    pelvis = u.data.oMf[u.toe].inverse()
    assert _se3_err(d.oMf[m.getFrameId("trunk_center")], pelvis) <= 1e-12


def test_frames_mass_com_equal_the_urdf_model(rb):
    u = Urdf(rb)
    m, d = rb.chain, rb.chain.createData()
    names = [f.name for f in u.model.frames[1:] if f.name not in ("root_joint", "stance toe")]
    assert len(set(names)) == len(names), "frame names unique in the test robots"
    ids = [(u.model.getFrameId(n), m.getFrameId(n)) for n in names]
    root = (u.model.getFrameId("root_joint"), m.getFrameId("trunk_center"))
    mass_u = sum(Y.mass for Y in u.model.inertias)
    assert _measure(rb, "mass", abs(rb.mass - mass_u)) <= TOL
    rng = np.random.default_rng(20110415)
    e_place = e_vel = e_com = 0.0
    for _ in range(N_RANDOM):
        q, v, a = _random_state(rb, rng)
        qu, vu, au = u.state(q, v, a)
        pin.forwardKinematics(m, d, q, v)
        pin.updateFramePlacements(m, d)
        for iu, ic in ids + [root]:
            e_place = max(e_place, _se3_err(u.data.oMf[iu], d.oMf[ic]))
            e_vel = max(e_vel, np.abs(pin.getFrameVelocity(u.model, u.data, iu, pin.LOCAL).vector
                                      - pin.getFrameVelocity(m, d, ic, pin.LOCAL).vector).max())
        e_com = max(e_com, np.abs(pin.centerOfMass(m, d, q) - pin.centerOfMass(u.model, u.data, qu)).max())
    assert _measure(rb, f"frame placements ({len(ids) + 1} frames)", e_place) <= TOL
    assert _measure(rb, "frame velocities", e_vel) <= TOL
    assert _measure(rb, "centre of mass", e_com) <= TOL


def test_rnea_equals_the_urdf_model_with_the_ground_wrench(rb):
    u = Urdf(rb)
    m, d = rb.chain, rb.chain.createData()
    rng = np.random.default_rng(7)
    e_tau = e_base = 0.0
    for _ in range(N_RANDOM):
        q, v, a = _random_state(rb, rng)
        tau = pin.rnea(m, d, q, v, a).copy()
        ground = d.liMi[1].act(d.f[1])  # the world's wrench on the stance foot, world axes, about the origin
        qu, vu, au = u.state(q, v, a)
        fext = [pin.Force.Zero() for _ in range(u.model.njoints)]
        fext[u.ankle] = u.data.oMi[u.ankle].actInv(ground)
        tau_u = pin.rnea(u.model, u.data, qu, vu, au, pin.StdVec_Force(fext))
        e_base = max(e_base, np.abs(tau_u[:6]).max())
        for c, n, s in u.legs:
            e_tau = max(e_tau, abs(tau[rb.joint_names.index(c)] - s * tau_u[u.model.idx_vs[u.model.getJointId(n)]]))
        # the toe joint's torque is the ground moment about the toe line
        e_tau = max(e_tau, abs(tau[0] - pin.SE3(pin.utils.rotate("y", q[0]), np.zeros(3)).actInv(ground).angular[1]))
    assert _measure(rb, "RNEA base wrench residual", e_base) <= TOL
    assert _measure(rb, "RNEA joint torques", e_tau) <= TOL


def _selection(rb) -> np.ndarray:
    """S with floating_v(v) = S v."""
    S = np.zeros((6 + rb.na, rb.nq))
    S[4, 0] = 1.0
    S[6:, 1:] = np.eye(rb.na)
    return S


def test_floating_model_is_the_chain_with_a_free_base(rb):
    m, d = rb.chain, rb.chain.createData()
    f, df = rb.floating, rb.floating.createData()
    S = _selection(rb)
    rng = np.random.default_rng(5)
    e_M = e_tau = e_frames = 0.0
    for _ in range(N_RANDOM):
        q, v, a = _random_state(rb, rng)
        np.testing.assert_array_equal(rb.floating_v(v), S @ v)
        qf = rb.floating_q(q)
        M = pin.crba(m, d, q).copy()
        Mf = pin.crba(f, df, qf).copy()
        M, Mf = np.triu(M) + np.triu(M, 1).T, np.triu(Mf) + np.triu(Mf, 1).T
        e_M = max(e_M, np.abs(M - S.T @ Mf @ S).max())
        tau = pin.rnea(m, d, q, v, a).copy()
        tau_f = pin.rnea(f, df, qf, S @ v, S @ a)
        e_tau = max(e_tau, np.abs(tau - S.T @ tau_f).max(), np.abs(tau_f[:6] - d.f[1].vector).max())
        pin.framesForwardKinematics(m, d, q)
        pin.framesForwardKinematics(f, df, qf)
        for fr in m.frames[1:]:
            if fr.type != pin.FrameType.JOINT or fr.name != "toe":
                e_frames = max(e_frames, _se3_err(d.oMf[m.getFrameId(fr.name, fr.type)],
                                                  df.oMf[f.getFrameId(fr.name)]))
    assert _measure(rb, "floating mass matrix vs chain", e_M) <= TOL
    assert _measure(rb, "floating RNEA vs chain", e_tau) <= TOL
    assert _measure(rb, "floating frames vs chain", e_frames) <= TOL


# --- relabeling --------------------------------------------------------------------------------------
def _twins(rb) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """(full, positions): pairs (frame, the same physical frame after the legs swap roles and the
    robot is mirrored). Full placements: the Hydroid's foot frames (corners fl <-> fr, bl <-> br) and
    trunk_center; positions: the chain's joint frames and the URDF's leg joint and link frames."""
    swap = {"sole_fl": "sole_fr", "sole_fr": "sole_fl", "sole_bl": "sole_br", "sole_br": "sole_bl"}
    full = [(f"{a}_{p}", f"{b}_{swap.get(p, p)}") for a, b in (("st", "sw"), ("sw", "st")) for p in FOOT_POINTS]
    full.append(("trunk_center", "trunk_center"))
    pos = [(n, ("sw_" if n.startswith("st_") else "st_") + n[3:]) for n in rb.actuated_names]
    m0 = rb.description.model
    L, R = rb.description.legs["left"], rb.description.legs["right"]
    for nl, nr in zip(L.joints, R.joints):
        pos += [(nl, nr), (nr, nl)]
        fl = [f.name for f in m0.frames if f.parentJoint == m0.getJointId(nl) and f.type == pin.FrameType.BODY]
        fr = [f.name for f in m0.frames if f.parentJoint == m0.getJointId(nr) and f.type == pin.FrameType.BODY]
        assert len(fl) == len(fr)
        pos += list(zip(fl, fr)) + list(zip(fr, fl))
    return full, pos


def _mismatch(rb, q, q_new) -> float:
    """Max abs difference between the relabeled robot and the mirrored robot seen from the old swing toe."""
    m = rb.chain
    d_old, d_new = m.createData(), m.createData()
    pin.framesForwardKinematics(m, d_old, q)
    pin.framesForwardKinematics(m, d_new, q_new)
    T_inv = d_old.oMf[m.getFrameId("sw_toe")].inverse()
    full, pos = _twins(rb)
    err = 0.0
    for name, twin in full + pos:
        X = T_inv * d_old.oMf[m.getFrameId(twin)]
        Y = d_new.oMf[m.getFrameId(name)]
        err = max(err, np.abs(MIRROR @ X.translation - Y.translation).max())
        if (name, twin) in full:
            err = max(err, np.abs(MIRROR @ X.rotation @ MIRROR - Y.rotation).max())
    return err


def test_relabel_is_the_mirrored_swap_of_the_legs(rb):
    rng = np.random.default_rng(20110415)
    worst = 0.0
    for _ in range(N_RANDOM):
        q = rb.random_q(rng)
        q_new = rb.relabel(q)
        assert q_new[0] == 0.0
        worst = max(worst, _mismatch(rb, q, q_new))
    assert _measure(rb, "relabel (frames)", worst) <= TOL_RELABEL


def test_a_wrong_sign_in_E_is_detected(rb):
    rng = np.random.default_rng(3)
    for k in range(rb.na):
        q = rb.random_q(rng)
        E_bad = rb.relabel_matrix.copy()
        E_bad[k] *= -1
        assert _mismatch(rb, q, np.concatenate([[0.0], E_bad @ q[1:]])) > 1e-3, rb.actuated_names[k]


def test_E_is_a_signed_reversal_an_involution_and_maps_limits_onto_limits(rb):
    E, na = rb.relabel_matrix, rb.na
    np.testing.assert_array_equal(E @ E, np.eye(na))
    np.testing.assert_array_equal(np.abs(E), np.fliplr(np.eye(na)))
    lo, hi = rb.limits.lower[1:], rb.limits.upper[1:]
    img = np.sort(np.stack([E @ lo, E @ hi]), axis=0)
    np.testing.assert_allclose(img[0], lo, atol=1e-6, rtol=0)  # the mirror check's tolerance (rad)
    np.testing.assert_allclose(img[1], hi, atol=1e-6, rtol=0)
    np.testing.assert_array_equal(np.abs(E) @ rb.limits.velocity[1:], rb.limits.velocity[1:])


def test_relabel_of_velocities(rb):
    """v' = (0, E v_1:): the motion relative to the old swing foot, mirrored (linear M v, angular
    -M w), is the new motion with the new stance foot at rest."""
    m = rb.chain
    d_old, d_new = m.createData(), m.createData()
    rng = np.random.default_rng(11)
    full, _ = _twins(rb)
    worst = 0.0
    for _ in range(N_RANDOM):
        q, v, _a = _random_state(rb, rng)
        q_new, v_new = rb.relabel(q, v)
        pin.forwardKinematics(m, d_old, q, v)
        pin.updateFramePlacements(m, d_old)
        pin.forwardKinematics(m, d_new, q_new, v_new)
        pin.updateFramePlacements(m, d_new)
        ref = m.getFrameId("sw_toe")
        R, v_ref = d_old.oMf[ref].rotation, pin.getFrameVelocity(m, d_old, ref, pin.LOCAL_WORLD_ALIGNED)
        for name, twin in full:
            i = m.getFrameId(twin)
            vi = pin.getFrameVelocity(m, d_old, i, pin.LOCAL_WORLD_ALIGNED)
            r = d_old.oMf[i].translation - d_old.oMf[ref].translation
            lin = R.T @ (vi.linear - v_ref.linear - np.cross(v_ref.angular, r))
            ang = R.T @ (vi.angular - v_ref.angular)
            new = pin.getFrameVelocity(m, d_new, m.getFrameId(name), pin.LOCAL_WORLD_ALIGNED)
            worst = max(worst, np.abs(MIRROR @ lin - new.linear).max(), np.abs(-MIRROR @ ang - new.angular).max())
    assert _measure(rb, "relabel (velocities)", worst) <= TOL_RELABEL


def test_urdf_q_puts_the_urdf_model_where_the_chain_is(rb):
    """RerootedBiped.urdf_q (for drawing with the URDF's meshes) agrees with the independent driver."""
    u = Urdf(rb)
    rng = np.random.default_rng(2)
    for _ in range(5):
        q, v, a = _random_state(rb, rng)
        qu, _, _ = u.state(q, v, a)
        mine = rb.urdf_q(q)
        np.testing.assert_allclose(mine[7:], qu[7:], atol=0)
        assert _se3_err(pin.XYZQUATToSE3(mine[:7]), pin.XYZQUATToSE3(qu[:7])) <= TOL
