"""The first guess: the double-support inverse kinematics over the range of walking speeds."""

import numpy as np
import pytest

from gaitopt.problem import gait_a
from gaitopt.transcription.guess import double_support, nominal_step

SPEEDS = (0.2, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0)  # 0.7 and 0.8 m/s failed with a direct IK solve


@pytest.fixture(scope="module")
def problem():
    return gait_a(1.0)


@pytest.mark.parametrize("speed", SPEEDS)
def test_double_support_puts_both_feet_flat_at_the_step(problem, speed):
    d, _ = nominal_step(speed)
    q = double_support(problem, d)
    b, dyn = problem.biped, problem.dyn
    assert np.all(q >= b.limits.lower - 1e-8) and np.all(q <= b.limits.upper + 1e-8)
    p_sw, R_sw = (np.array(x) for x in dyn.placement("sw_toe")(q))
    np.testing.assert_allclose(p_sw.ravel(), [d, b.hip_spacing, 0.0], atol=1e-8)
    np.testing.assert_allclose(R_sw[:, 2], [0.0, 0.0, 1.0], atol=1e-8)  # sole horizontal
    _, R_tr = (np.array(x) for x in dyn.placement("trunk_center")(q))
    np.testing.assert_allclose(R_tr, np.eye(3), atol=1e-6)  # trunk upright, no yaw
    assert q[0] == pytest.approx(0.0, abs=1e-10)  # stance foot flat
