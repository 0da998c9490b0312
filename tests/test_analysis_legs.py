"""gaitopt.analysis.legs: the segments' distance against brute-force sampling (fixed seed), the legs'
gaps on poses whose answer is known, and on the committed optima against the verification's bound."""

import numpy as np
import pytest

from gaitopt.analysis.legs import leg_clearance, segment_distance
from gaitopt.provenance import repo_root
from gaitopt.result import ResultFile
from gaitopt.robot.model import default_params_path, load_biped


@pytest.fixture(scope="module")
def biped():
    return load_biped(default_params_path())


def test_segment_distance_equals_the_sampled_minimum():
    rng = np.random.default_rng(7)
    s = np.linspace(0.0, 1.0, 801)[:, None]
    for _ in range(30):
        a, b, c, d = rng.normal(size=(4, 3))
        P, Q = a + s * (b - a), c + s * (d - c)
        sampled = np.min(np.linalg.norm(P[:, None, :] - Q[None, :, :], axis=2))
        got = segment_distance(a, b, c, d)
        assert got <= sampled + 1e-12  # the exact minimum is below every sampled pair
        assert got == pytest.approx(sampled, abs=2e-3 * np.linalg.norm(b - a + d - c) + 1e-9)
    # crossing segments touch; parallel ones keep their offset
    assert segment_distance([0, 0, 0], [1, 0, 0], [0.5, -1, 0], [0.5, 1, 0]) == pytest.approx(0.0, abs=1e-12)
    assert segment_distance([0, 0, 0], [1, 0, 0], [0, 0.3, 0], [1, 0.3, 0]) == pytest.approx(0.3, abs=1e-12)


class _Traj:
    def __init__(self, q):
        self.q = q


class _Result:
    def __init__(self, q):
        self.trajectory = _Traj(q)


def test_the_straight_robot_stands_with_its_legs_a_hip_spacing_apart(biped):
    c = leg_clearance(_Result(np.zeros((1, biped.chain.nq))), biped)
    assert c.ankle_gap == pytest.approx(biped.hip_spacing, abs=1e-12)
    assert c.knee_gap == pytest.approx(biped.hip_spacing, abs=1e-12)
    assert c.shank_distance == pytest.approx(biped.hip_spacing, abs=1e-12)
    names = list(biped.joint_names)
    q = np.zeros((1, biped.chain.nq))
    q[0, names.index("sw_hip_roll")] = -0.45  # the swing leg swung inwards, its ankle past the stance one
    crossed = leg_clearance(_Result(q), biped)
    assert crossed.ankle_gap < 0 < crossed.knee_gap and crossed.shank_distance < 1e-9  # in one frontal plane: they meet


@pytest.mark.parametrize("name", ["gait_A_1.00.json", "gait_B_1.00.json", "gait_B-impactless_1.00.json"])
def test_committed_optima_keep_their_legs_apart(name):
    rf = ResultFile.load(repo_root() / "results" / name)
    c = leg_clearance(rf)  # on the result's own robot (the calibrated one)
    gap = rf.biped().foot_width if rf.spec.leg_gap is None else rf.spec.leg_gap
    assert min(c.ankle_gap, c.knee_gap) >= gap - 1e-6, c.line()
    assert c.shank_distance >= gap - 1e-6, c.line()  # the axes themselves at least a foot width apart
