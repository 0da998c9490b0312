"""The relabeling matrix E (paper eqs. (15)-(17)), proven geometrically.

After the impact the old swing foot is the new stance foot. Seen from the old swing toe (T = its world
placement under q) and mirrored in the sagittal plane (M = diag(1, -1, 1)), the robot must be exactly the
robot of the new configuration q' = relabel(q), rooted at the new stance toe, with the legs' roles (st_/sw_)
swapped: for each physical body B,

    pose_{q'}(B)  =  M (T^-1 pose_q(twin(B))) M        (R' = M R M, p' = M p).

Body frames of the two legs sit at different joints (``st_shank`` at the ankle, ``sw_shank`` at the knee),
so the comparison uses mirror-consistent frames: the operational frames of the feet and the trunk (full
placement) and the joint frames of the ankles, knees and hips (positions).
"""

import numpy as np
import pinocchio as pin
import pytest

from gaitopt.robot.model import NA, default_params_path, load_biped
from gaitopt.robot.params import LEG_JOINTS

TOL = 1e-12
MIRROR = np.diag([1.0, -1.0, 1.0])
N_RANDOM = 25

#: operational frames compared by full placement; sole corners swap left/right under the mirror
FULL_FRAMES = [f"{s}_{p}" for s in ("st", "sw") for p in ("toe", "heel", "sole", "sole_fl", "sole_fr",
                                                          "sole_bl", "sole_br")] + ["trunk_center"]
#: joint frames compared by position (their orientations belong to different links on the two legs)
JOINT_FRAMES = [f"{s}_{j}" for s in ("st", "sw") for j in LEG_JOINTS]


def twin(name: str) -> str:
    """The same physical point after the legs swap roles and the robot is mirrored."""
    side = {"st": "sw", "sw": "st"}.get(name[:2])
    if side is None:
        return name  # trunk_center
    rest = name[3:]
    for a, b in (("_fl", "_fr"), ("_bl", "_br")):
        if rest.endswith(a):
            rest = rest[: -len(a)] + b
        elif rest.endswith(b):
            rest = rest[: -len(b)] + a
    return f"{side}_{rest}"


@pytest.fixture(scope="module")
def biped():
    return load_biped(default_params_path())


def test_twin_names():
    assert twin("st_sole_fl") == "sw_sole_fr" and twin("sw_sole_br") == "st_sole_bl"
    assert twin("st_toe") == "sw_toe" and twin("sw_knee") == "st_knee" and twin("trunk_center") == "trunk_center"
    assert all(twin(twin(n)) == n for n in FULL_FRAMES + JOINT_FRAMES)


def _mismatch(biped, q, q_new) -> float:
    """Max abs difference between the relabeled robot and the mirrored robot seen from the old swing toe."""
    m = biped.chain
    d_old, d_new = m.createData(), m.createData()
    pin.framesForwardKinematics(m, d_old, q)
    pin.framesForwardKinematics(m, d_new, q_new)
    T_inv = d_old.oMf[m.getFrameId("sw_toe")].inverse()
    err = 0.0
    for name in FULL_FRAMES + JOINT_FRAMES:
        X = T_inv * d_old.oMf[m.getFrameId(twin(name))]  # the twin, seen from the old swing toe
        Y = d_new.oMf[m.getFrameId(name)]  # JOINT frames share the joint's name
        err = max(err, np.abs(MIRROR @ X.translation - Y.translation).max())
        if name in FULL_FRAMES:
            err = max(err, np.abs(MIRROR @ X.rotation @ MIRROR - Y.rotation).max())
    return err


def test_relabel_is_the_mirrored_swap_of_the_legs(biped):
    rng = np.random.default_rng(20110415)
    worst = 0.0
    for _ in range(N_RANDOM):
        q = biped.random_q(rng)  # toe angle q0 random too
        assert q[0] != 0.0
        q_new = biped.relabel(q)
        assert q_new[0] == 0.0
        worst = max(worst, _mismatch(biped, q, q_new))
    assert worst <= TOL, worst


def test_a_wrong_sign_in_E_is_detected(biped):
    """The geometric test above can fail: flipping one sign of E (any joint) breaks it."""
    rng = np.random.default_rng(7)
    E = biped.relabel_matrix
    for k in range(NA):
        q = biped.random_q(rng)
        E_bad = E.copy()
        E_bad[k] *= -1
        q_bad = np.concatenate([[0.0], E_bad @ q[1:]])
        assert _mismatch(biped, q, q_bad) > 1e-3, k


def test_E_is_a_signed_reversal_and_an_involution(biped):
    E = biped.relabel_matrix
    assert E.shape == (NA, NA)
    np.testing.assert_array_equal(E @ E, np.eye(NA))
    np.testing.assert_array_equal(np.abs(E), np.fliplr(np.eye(NA)))
    # pitch (y) joints flip sign, roll (x) and yaw (z) keep it
    # (the axis read from Pinocchio's joint model, e.g. JointModelRY)
    for k, name in enumerate(biped.actuated_names):
        axis = biped.chain.joints[biped.chain.getJointId(name)].shortname()[-1].lower()
        assert E[k, NA - 1 - k] == (-1.0 if axis == "y" else 1.0), name
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = biped.random_q(rng)
        q[0] = 0.0
        np.testing.assert_array_equal(biped.relabel(biped.relabel(q)), q)


def test_relabel_maps_limits_onto_limits(biped):
    """The swing leg's limits are the image of the stance leg's under E, so relabeling a feasible
    configuration gives a feasible one."""
    E = biped.relabel_matrix
    lo, hi = biped.limits.lower[1:], biped.limits.upper[1:]
    img = np.sort(np.stack([E @ lo, E @ hi]), axis=0)
    np.testing.assert_allclose(img[0], lo, atol=0)
    np.testing.assert_allclose(img[1], hi, atol=0)


def _relative_twist(m, d, frame, ref):
    """Velocity of ``frame``'s origin and its angular velocity relative to frame ``ref``, in ref's axes
    (d must hold forward kinematics with velocities and frame placements)."""
    X_ref = d.oMf[m.getFrameId(ref)]
    X = d.oMf[m.getFrameId(frame)]
    v_ref = pin.getFrameVelocity(m, d, m.getFrameId(ref), pin.LOCAL_WORLD_ALIGNED)
    v = pin.getFrameVelocity(m, d, m.getFrameId(frame), pin.LOCAL_WORLD_ALIGNED)
    R = X_ref.rotation
    w_rel = R.T @ (v.angular - v_ref.angular)
    lin_rel = R.T @ (v.linear - v_ref.linear - np.cross(v_ref.angular, X.translation - X_ref.translation))
    return lin_rel, w_rel


def test_relabel_of_velocities(biped):
    """v' = (0, E v_1:14): the motion relative to the old swing foot, mirrored (linear v -> M v,
    angular w -> -M w, a pseudovector under a reflection), is the new motion with the new stance foot
    at rest. The old toe rate v0 is arbitrary: a rigid rotation of everything does not change it."""
    m = biped.chain
    d_old, d_new = m.createData(), m.createData()
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(N_RANDOM):
        q, v = biped.random_q(rng), rng.uniform(-3.0, 3.0, 15)
        q_new, v_new = biped.relabel(q, v)
        assert q_new[0] == 0.0 and v_new[0] == 0.0
        pin.forwardKinematics(m, d_old, q, v)
        pin.updateFramePlacements(m, d_old)
        pin.forwardKinematics(m, d_new, q_new, v_new)
        pin.updateFramePlacements(m, d_new)
        for name in FULL_FRAMES:
            lin, ang = _relative_twist(m, d_old, twin(name), "sw_toe")
            new = pin.getFrameVelocity(m, d_new, m.getFrameId(name), pin.LOCAL_WORLD_ALIGNED)
            worst = max(worst, np.abs(MIRROR @ lin - new.linear).max(), np.abs(-MIRROR @ ang - new.angular).max())
    assert worst <= 1e-12, worst
