"""Warm starts from a saved result (gaitopt.solve.warm): the interpolant, the recomputed impact values,
and a solve started from the committed gait A result at a neighbouring speed (one dt stage, N = 6)."""

import json
from pathlib import Path

import numpy as np
import pytest

from gaitopt.errors import InputError
from gaitopt.solve.warm import from_outcome, hermite_sampler, load_result, retimed

RESULT = Path(__file__).resolve().parent.parent / "results" / "gait_A_1.00.json"


@pytest.fixture(scope="module")
def saved():
    return json.loads(RESULT.read_text())


@pytest.fixture(scope="module")
def guess():
    return load_result(RESULT)


def test_sampler_is_exact_for_a_cubic_and_takes_the_later_of_duplicate_times():
    rng = np.random.default_rng(0)
    c = rng.normal(size=(4, 15))
    t = np.array([0.0, 0.1, 0.25, 0.25, 0.4])  # a junction stored twice
    q = lambda s: c[0] + np.outer(s, c[1]) + np.outer(s**2, c[2]) + np.outer(s**3, c[3])  # noqa: E731
    v = lambda s: np.outer(np.ones_like(s), c[1]) + np.outer(2 * s, c[2]) + np.outer(3 * s**2, c[3])  # noqa: E731
    a = lambda s: np.outer(2 * np.ones_like(s), c[2]) + np.outer(6 * s, c[3])  # noqa: E731
    aa = a(t)
    aa[2] += 100.0  # the first of the duplicates is ignored
    f = hermite_sampler(t, q(t), v(t), aa)
    ts = np.linspace(0, 0.4, 37)
    qs, vs, as_ = f(ts)
    assert np.max(np.abs(qs - q(ts))) < 1e-12 and np.max(np.abs(vs - v(ts))) < 1e-12
    # a is linear between samples: exact at the samples, within the cubic's curvature elsewhere
    assert np.max(np.abs(f(t[[0, 1, 3, 4]])[2] - a(t[[0, 1, 3, 4]]))) < 1e-12


def test_load_result_reproduces_the_stored_samples(saved, guess):
    tr = saved["trajectory"]
    q, v, a = guess.trajectory.sample(np.asarray(tr["t"]))
    keep = np.concatenate([np.diff(tr["t"]) > 1e-12, [True]])
    for got, key in ((q, "q"), (v, "v"), (a, "a")):
        assert np.max(np.abs(got[keep] - np.asarray(tr[key])[keep])) < 1e-12
    assert guess.trajectory.durations == pytest.approx({"flat": saved["durations"]["flat"]}, abs=1e-12)
    assert guess.gait == "A" and guess.speed == 1.0 and guess.cost == saved["cost"]


def test_impact_values_recomputed_match_the_stored_impulse(saved, guess):
    assert guess.values["impact.V_plus"].shape == (20, 1)
    assert np.max(np.abs(guess.values["impact.impulse"].ravel() - np.asarray(saved["impact"]["impulse"]))) < 1e-9


def test_retimed_keeps_the_motion(guess):
    r = retimed(guess, {"flat": 0.45, "toe": 0.55})
    assert r.trajectory.T == pytest.approx(guess.trajectory.T)
    assert r.trajectory.durations["toe"] == pytest.approx(0.55 * guess.trajectory.T)
    t = np.linspace(0, guess.trajectory.T, 7)
    assert np.array_equal(r.trajectory.sample(t)[0], guess.trajectory.sample(t)[0])
    with pytest.raises(InputError, match="sum to 1"):
        retimed(guess, {"flat": 0.5, "toe": 0.2})


def test_load_result_errors(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_result(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text('{"gait": "A"}')
    with pytest.raises(InputError, match="not a gaitopt result"):
        load_result(tmp_path / "bad.json")
    (tmp_path / "junk.json").write_text("{")
    with pytest.raises(InputError, match="cannot read"):
        load_result(tmp_path / "junk.json")


def test_solve_from_a_saved_result_at_another_speed(guess):
    from gaitopt.problem import gait_a
    from gaitopt.solve.pipeline import solve_gait

    seen = []
    # N = 8: from the committed optimum (the 0.327 m step since 7f561fc) N = 6 broke the lateral ZMP
    # between its points (verification_failed, 4.5e-2 of m g L_p); N = 8 verifies in 49 iterations
    out = solve_gait(gait_a(1.05), nodes=8, guess=guess, progress=seen.append)
    assert [s.method for s in out.stages] == ["dt"] and out.stages[0].warm and seen == out.stages
    assert out.status == "optimal", out.report.summary()
    assert out.trajectory.T == pytest.approx(out.report.step_length / 1.05, rel=1e-6)  # d = v T
    w = from_outcome(out)
    assert w.speed == 1.05 and w.cost == out.report.cost and set(w.values) >= {"impact.V_plus", "impact.impulse"}
