"""Warm starts (gaitopt.solve.warm): the interpolant of a saved result, the recomputed impact values,
retiming, a solve started from the committed gait A result of the anthropometric robot at a
neighbouring speed (one dt stage, N = 8), and the same guess sent to worker processes."""

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from gaitopt.errors import InputError
from gaitopt.result import ResultFile
from gaitopt.solve.parallel import can_travel, pack, unpack
from gaitopt.solve.warm import from_outcome, hermite_sampler, retimed, travels
from gaitopt.transcription.blocks import IMPULSE, V_PLUS

RESULT = Path(__file__).resolve().parent.parent / "results" / "hydroid-anthropometric" / "gait_A_1.00.json"


@pytest.fixture(scope="module")
def saved():
    return json.loads(RESULT.read_text())


@pytest.fixture(scope="module")
def problem():
    from gaitopt.problem import gait_a

    return gait_a(1.05)  # the suite's default robot: the anthropometric one (tests/conftest.py)


@pytest.fixture(scope="module")
def guess(problem):
    return ResultFile.load(RESULT, biped=problem.biped).warm_start(problem.dyn)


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
    assert guess.label == "A" and guess.speed == 1.0 and guess.cost == saved["cost"]


def test_impact_values_recomputed_match_the_stored_impulse(saved, guess, problem):
    assert guess.values[V_PLUS].shape == (problem.biped.dims.nv_float, 1)
    assert np.max(np.abs(guess.values[IMPULSE].ravel() - np.asarray(saved["impact"]["impulse"]))) < 1e-9


def test_retimed_keeps_the_motion(guess):
    r = retimed(guess, {"flat": 0.45, "toe": 0.55})
    assert r.trajectory.T == pytest.approx(guess.trajectory.T)
    assert r.trajectory.durations["toe"] == pytest.approx(0.55 * guess.trajectory.T)
    t = np.linspace(0, guess.trajectory.T, 7)
    assert np.array_equal(r.trajectory.sample(t)[0], guess.trajectory.sample(t)[0])
    with pytest.raises(InputError, match="sum to 1"):
        retimed(guess, {"flat": 0.5, "toe": 0.2})


def test_a_result_file_without_a_trajectory_is_no_warm_start(problem, tmp_path):
    from gaitopt.problem.spec import GaitSpec
    from gaitopt.result.file import ModelInfo

    rf = ResultFile.error_point(GaitSpec("A", 1.0), ModelInfo("x.urdf", "x.toml", problem.biped.joint_names, 40.0), "e")
    with pytest.raises(InputError, match="no trajectory"):
        rf.warm_start(problem.dyn)


@pytest.fixture(scope="module")
def solved(guess, problem):
    """The problem solved from the saved result at another speed (one dt stage, N = 8), and the stages
    the progress callback saw."""
    from gaitopt.solve.pipeline import Schedule, solve_gait
    from gaitopt.solve.stage import SolveContext

    seen = []
    out = solve_gait(problem, Schedule(nodes=8, refine=0), guess=guess, context=SolveContext(progress=seen.append))
    return out, seen


def test_solve_from_a_saved_result_at_another_speed(solved):
    out, seen = solved
    assert [s.method.name for s in out.stages] == ["dt"] and out.stages[0].warm and seen == out.stages
    assert out.status.value == "optimal", out.report.summary()
    assert out.trajectory.T == pytest.approx(out.report.step_length / 1.05, rel=1e-6)  # d = v T
    w = from_outcome(out)
    assert w.speed == 1.05 and w.cost == out.report.cost and set(w.values) >= {V_PLUS, IMPULSE}
    assert not travels(w) and can_travel(out)  # an outcome's interpolant is a closure: it travels as its values


def test_a_saved_warm_start_travels_to_a_worker_as_it_is(guess):
    """A warm start read from a file (retimed too) pickles with its samples: the copy samples the same
    q, v, a to the last bit, and a Parcel carries it unchanged."""
    ts = np.linspace(0.0, guess.trajectory.T, 97)
    for g in (guess, retimed(guess, {"flat": 0.6, "toe": 0.4})):
        assert travels(g) and can_travel(g)
        copy = pickle.loads(pickle.dumps(g))
        for x, y in zip(g.trajectory.sample(ts), copy.trajectory.sample(ts)):
            np.testing.assert_array_equal(x, y)
        assert copy.trajectory.durations == g.trajectory.durations and copy.label == g.label
        assert unpack(pack(g), None) is g
    assert can_travel(None) and not can_travel(object())


def test_branches_from_a_saved_result_run_in_two_workers_as_serially(guess, problem, monkeypatch):
    """A multi-start from a saved result (gait B from a saved gait A takes this route) runs its branches
    in worker processes: the same NLPs from the same guess give the same optima, iteration for iteration."""
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.solve.stage import SolveContext
    from gaitopt.solve.steps import MultiStart, Solve
    from gaitopt.transcription.methods import MethodSpec

    branches = MultiStart(tuple(Solve(MethodSpec("dt", 8), StartKind.GUESS, ipopt=(("ipopt.mu_init", mu),))
                                for mu in (1e-4, 1e-3)))
    from gaitopt.solve.parallel import WorkerPool

    serial = solve_gait(problem, branches, guess=guess)
    sent, original = [], WorkerPool.map_branches
    monkeypatch.setattr(WorkerPool, "map_branches", lambda self, *a: sent.append(a[2]) or original(self, *a))
    ctx = SolveContext(workers=2)
    try:
        par = solve_gait(problem, branches, guess=guess, context=ctx)
    finally:
        ctx.close()
    assert sent == [guess]  # the branches went to the workers, from the file's warm start
    assert len(par.stages) == len(serial.stages) == 2
    assert [s.result.iterations for s in par.stages] == [s.result.iterations for s in serial.stages]
    assert par.cost == pytest.approx(serial.cost, rel=1e-12) and par.status is serial.status


def test_multipliers_travel_with_an_outcome_and_serve_only_the_same_nlp(solved, problem):
    """Issue 16's lever 6: a warm start from an outcome carries its multipliers; a stage of the same NLP
    (problem structure, exact mesh, elastic mode) starts from them when the context asks for it, any other
    stage ignores them. From the optimum itself, with the barrier and the pushes at 1e-6 and 1e-8, Ipopt
    stops at once with them and needs about 20 iterations without (they do not pay across a continuation
    step, where the active set changes: SolveContext.dual_warm is off by default)."""
    from gaitopt.solve.outcome import StartKind
    from gaitopt.solve.pipeline import solve_gait
    from gaitopt.solve.stage import SolveContext
    from gaitopt.solve.steps import Solve
    from gaitopt.transcription.methods import MethodSpec

    first = solved[0]
    w = from_outcome(first)
    assert w.duals is not None and w.duals.fits(problem, first.method, elastic=False)
    assert not w.duals.fits(problem, MethodSpec("dt", 10).build().exact_spec(problem), elastic=False)
    assert not w.duals.fits(problem, first.method, elastic=True)
    assert retimed(w, {"flat": 1.0}).duals is None  # another timing of the motion: not these multipliers
    small = (("ipopt.mu_init", 1e-6), ("ipopt.bound_push", 1e-8), ("ipopt.warm_start_bound_push", 1e-8),
             ("ipopt.warm_start_mult_bound_push", 1e-8))
    runs = {}
    for dual in (False, True):
        out = solve_gait(problem, Solve(first.method, StartKind.GUESS, ipopt=small), guess=w,
                         context=SolveContext(dual_warm=dual))
        assert out.stages[-1].duals is dual and out.stages[-1].stats()["dual_warm_start"] is dual
        assert out.status.value == "optimal" and out.cost == pytest.approx(first.cost, rel=1e-9)
        runs[dual] = out.stages[-1].result.iterations
    assert runs[True] <= 3 < runs[False], runs
    other = solve_gait(problem, Solve(MethodSpec("dt", 10), StartKind.GUESS, ipopt=(("ipopt.max_iter", 1),)),
                       guess=w, context=SolveContext(dual_warm=True))
    assert other.stages[-1].duals is False
