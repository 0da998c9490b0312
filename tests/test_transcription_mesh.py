"""The mesh as data (gaitopt.transcription.mesh): per-phase interval fractions, grading, splitting,
round trips; Simpson points and weights on unequal intervals; a graded solve that converges, verifies
and samples through its points."""

import numpy as np
import pytest

from gaitopt.errors import InputError
from gaitopt.transcription.base import simpson
from gaitopt.transcription.mesh import MAX_INTERVALS, Mesh, graded_fractions
from gaitopt.transcription.methods import MethodSpec


def test_uniform_simpson_is_unchanged():
    s, w = simpson(5)
    np.testing.assert_array_equal(s, np.arange(11) / 10)
    assert w.sum() == pytest.approx(1.0, abs=1e-15)
    s2, w2 = simpson(5, np.full(5, 0.2))  # explicit uniform fractions take the exact formula
    np.testing.assert_array_equal(s2, s)
    np.testing.assert_array_equal(w2, w)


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
    for bad in ({"flat": [0.5, 0.6]}, {"flat": [1.0, -0.0]}, {"flat": []}, {"flat": ["a"]}, [], {"flat": [2.0] * 300}):
        with pytest.raises(InputError):
            Mesh.from_dict(bad)
    with pytest.raises(InputError):
        Mesh.uniform(("flat",), MAX_INTERVALS + 1)


def test_mesh_per_phase_split_and_round_trip():
    m = Mesh.uniform(("flat", "toe"), {"flat": 8, "toe": 4}, grade=1)
    assert m.intervals("flat") == 8 and m.intervals("toe") == 4 and m.total_intervals == 12
    np.testing.assert_allclose(m.fractions("toe"), graded_fractions(4, 1))
    s = m.split("flat", [0, 7])
    f0, f1 = m.fractions("flat"), s.fractions("flat")
    assert len(f1) == 10 and f1.sum() == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(f1[:2], f0[0] / 2) and np.testing.assert_allclose(f1[-2:], f0[-1] / 2)
    np.testing.assert_allclose(f1[2:-2], f0[1:-1])  # only the split intervals change
    np.testing.assert_array_equal(s.fractions("toe"), m.fractions("toe"))
    assert Mesh.from_dict(s.to_dict()) == s
    assert m.interval_of("flat", 0.0) == 0 and m.interval_of("flat", 1.0) == 7
    spec = MethodSpec("dt", {"flat": 8, "toe": 4}, 1)
    assert MethodSpec.from_dict(spec.to_dict()) == spec
    exact = MethodSpec("dt", 8, 0, s)
    assert MethodSpec.from_dict(exact.to_dict()) == exact and exact.build().mesh == s


def test_graded_solve_converges_verifies_and_samples_through_its_points():
    from gaitopt.problem import gait_a
    from gaitopt.solve.pipeline import Schedule, solve_gait
    from gaitopt.verify.sampling import fine_grid

    out = solve_gait(gait_a(1.0), Schedule(nodes=8, grade=2, starts=1))
    assert out.status.value == "optimal", out.report.summary()
    traj = out.trajectory
    f = graded_fractions(8, 2)
    np.testing.assert_allclose(np.diff(traj.knot_times), traj.T * f, rtol=1e-12)
    np.testing.assert_allclose(out.method.mesh.fractions("flat"), f, rtol=1e-15)  # the outcome knows its mesh
    nq = out.problem.biped.dims.nq
    z = out.values["flat.z"]  # the sampler passes through the collocation points (knots and midpoints)
    s, _ = simpson(8, f)
    q, v, a = traj.sample(traj.T * s)
    np.testing.assert_allclose(q, z[:nq].T, atol=1e-10)
    np.testing.assert_allclose(v, z[nq:2 * nq].T, atol=1e-9)
    np.testing.assert_allclose(a, z[2 * nq:].T, atol=1e-7)
    (_, _, T, t), = fine_grid(traj, 4)  # every interval, the shortest too, split into 4 for the checks
    assert len(t) == 4 * 8 + 1
    assert np.diff(t).max() <= traj.T * f.max() / 4 * (1 + 1e-9)
    np.testing.assert_allclose(t[::4], traj.knot_times, atol=1e-12)
