"""The first guess: the double-support inverse kinematics over the range of walking speeds."""

import numpy as np
import pytest

from gaitopt.errors import SolveError
from gaitopt.problem import gait_a
from gaitopt.transcription.guess import double_support, longest_double_support, nominal_step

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


def test_a_step_out_of_reach_raises_or_settles_for_the_longest_reached(problem):
    """1.5 m is beyond two legs (0.67 m each): the strict IK raises; longest_double_support returns the
    longest step its continuation reached, with both feet flat there; a reachable step gives the strict IK's q."""
    b, dyn = problem.biped, problem.dyn
    with pytest.raises(SolveError, match="inverse kinematics of the double support failed at step length"):
        double_support(problem, 1.5)
    d, q = longest_double_support(problem, 1.5)
    assert 0.3 < d < 2 * b.leg_length
    assert np.all(q >= b.limits.lower - 1e-8) and np.all(q <= b.limits.upper + 1e-8)
    p_sw, R_sw = (np.array(x) for x in dyn.placement("sw_toe")(q))
    np.testing.assert_allclose(p_sw.ravel(), [d, b.hip_spacing, 0.0], atol=1e-8)
    np.testing.assert_allclose(R_sw[:, 2], [0.0, 0.0, 1.0], atol=1e-8)
    with pytest.raises(SolveError):  # a stride beyond what it reached fails
        double_support(problem, d + 0.05)
    d4, q4 = longest_double_support(problem, 0.4)
    assert d4 == pytest.approx(0.4, abs=1e-15)
    np.testing.assert_array_equal(q4, double_support(problem, 0.4))


def test_the_first_guess_takes_the_longest_double_support_when_the_nominal_step_is_out_of_reach(problem, monkeypatch):
    import gaitopt.transcription.guess as guess

    monkeypatch.setattr(guess, "nominal_step", lambda v: (1.5, 1.5 / v))
    traj = guess.swing_trajectory(problem)
    d, _ = longest_double_support(problem, 1.5)
    assert traj.T * problem.speed == pytest.approx(d, rel=1e-12)  # the same speed, a shorter step
