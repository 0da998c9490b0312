"""Graded meshes (HermiteSimpson(N, grade)): Simpson points and weights on unequal intervals, the
sampler through the points, and a graded solve that converges and verifies."""

import numpy as np
import pytest

from gaitopt.transcription.base import graded_fractions, simpson


def test_uniform_simpson_is_unchanged():
    s, w = simpson(5)
    np.testing.assert_array_equal(s, np.arange(11) / 10)
    assert w.sum() == pytest.approx(1.0, abs=1e-15)


@pytest.mark.parametrize("N,grade", [(4, 1), (8, 2), (10, 3)])
def test_graded_fractions_and_weights(N, grade):
    f = graded_fractions(N, grade)
    assert f.shape == (N,) and np.all(f > 0) and f.sum() == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(f, f[::-1], rtol=0, atol=1e-15)  # both ends graded alike
    assert f[0] <= f[N // 2] * 2.0 ** -min(grade, N // 2 - 1) + 1e-15
    s, w = simpson(N, f)
    assert np.all(np.diff(s) > 0) and s[0] == 0.0 and s[-1] == 1.0
    rng = np.random.default_rng(3)
    c = rng.normal(size=4)  # Simpson on each interval integrates cubics exactly
    y = c[0] + c[1] * s + c[2] * s**2 + c[3] * s**3
    assert w @ y == pytest.approx(c[0] + c[1] / 2 + c[2] / 3 + c[3] / 4, abs=1e-13)
    np.testing.assert_allclose(s[1::2], (s[:-1:2] + s[2::2]) / 2, atol=1e-15)  # midpoints


def test_bad_fractions_and_grade_are_rejected():
    with pytest.raises(ValueError):
        simpson(3, [0.5, 0.5])
    with pytest.raises(ValueError):
        simpson(2, [0.7, 0.7])
    with pytest.raises(ValueError):
        graded_fractions(4, -1)


def test_graded_solve_converges_verifies_and_samples_through_its_points():
    from gaitopt.problem import gait_a
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.verify.sampling import fine_grid

    out = solve_gait(gait_a(1.0), nodes=8, grade=2)
    assert out.status == "optimal", out.report.summary()
    traj = out.trajectory
    f = graded_fractions(8, 2)
    np.testing.assert_allclose(np.diff(traj.nodes), traj.T * f, rtol=1e-12)
    z = out.values["flat.z"]  # the sampler passes through the collocation points (knots and midpoints)
    s, _ = simpson(8, f)
    q, v, a = traj.sample(traj.T * s)
    np.testing.assert_allclose(q, z[:15].T, atol=1e-10)
    np.testing.assert_allclose(v, z[15:30].T, atol=1e-9)
    np.testing.assert_allclose(a, z[30:].T, atol=1e-7)
    (_, _, T, t), = fine_grid(traj, 4)  # the shortest interval still gets 3 checks inside
    assert np.diff(t).max() <= traj.T * f.min() / 4 * (1 + 1e-9)
