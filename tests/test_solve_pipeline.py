"""The default schedule as data (gaitopt.solve.pipeline.default_pipeline) and its runs: gait A's cold
starts, gait B from gait A, the impactless gait from the gait with an impact, the warm routes of a
guess; a user's schedule (scripts/example_pipeline.py) composes the same steps. Two real solves."""

from types import SimpleNamespace

import pytest

from gaitopt.errors import InputError
from gaitopt.problem import gait_a, gait_b
from gaitopt.problem.gait import flat_foot_sibling, with_impact
from gaitopt.solve.outcome import StartKind, Status
from gaitopt.solve.pipeline import (COLD_DT_NODES, COLD_MU_INITS, IMPACTLESS_FROM_NODES, TOE_FROM_FLAT_NODES,
                                    Schedule, default_pipeline, same_motion, solve_gait, toe_gait_from_flat)
from gaitopt.solve.stage import SolveContext
from gaitopt.solve.steps import FromGait, MultiStart, RefineOnFailure, Retime, Sequence, Solve
from gaitopt.transcription.methods import MethodSpec


@pytest.fixture(scope="module")
def problems():
    a = gait_a(1.0)
    return a, gait_b(1.0, biped=a.biped, dyn=a.dyn), gait_b(1.0, impactless=True, biped=a.biped, dyn=a.dyn)


def test_gait_a_is_two_cold_starts_on_a_coarse_mesh_then_the_mesh(problems):
    a, _, _ = problems
    p = default_pipeline(a, Schedule(nodes=20))
    assert isinstance(p, RefineOnFailure) and p.times == 1 and p.strategy == "local"
    cold, fine = p.step.steps
    assert isinstance(cold, MultiStart)
    assert [b.method for b in cold.branches] == [MethodSpec("dt", COLD_DT_NODES)] * 2
    assert [b.start for b in cold.branches] == [StartKind.FIRST_GUESS] * 2
    assert [dict(b.ipopt)["ipopt.mu_init"] for b in cold.branches] == list(COLD_MU_INITS)
    assert fine == Solve(MethodSpec("dt", 20))
    one = default_pipeline(a, Schedule(nodes=COLD_DT_NODES, starts=1, refine=0))
    assert one == Solve(MethodSpec("dt", COLD_DT_NODES), StartKind.FIRST_GUESS, ipopt=(("ipopt.mu_init", 1e-2),))
    assert default_pipeline(a, Schedule(method="spline", nodes=10)) == Solve(MethodSpec("spline", 10),
                                                                             StartKind.FIRST_GUESS)


def test_gait_b_starts_from_gait_a_and_the_impactless_gait_from_b(problems):
    a, b, free = problems
    p = default_pipeline(b, Schedule(nodes=20, refine=0))
    assert isinstance(p, FromGait) and p.related is flat_foot_sibling and p.transform is toe_gait_from_flat
    assert p.pipeline == default_pipeline(a, Schedule(nodes=20, refine=0))
    assert p.then == Sequence((Solve(MethodSpec("dt", TOE_FROM_FLAT_NODES), StartKind.OTHER_GAIT),
                               Solve(MethodSpec("dt", 20))))
    q = default_pipeline(free, Schedule(nodes=20, refine=0))
    assert isinstance(q, FromGait) and q.related is with_impact and q.transform is same_motion
    assert q.pipeline == default_pipeline(with_impact(free), Schedule(nodes=IMPACTLESS_FROM_NODES, refine=0))
    assert [s.method.nodes for s in q.then.steps] == [IMPACTLESS_FROM_NODES, 20]


def test_a_guess_is_used_as_it_is_or_retimed_with_the_heel_rising(problems):
    a, b, _ = problems
    flat = SimpleNamespace(trajectory=SimpleNamespace(durations={"flat": 0.4}), values={}, stages=[])
    both = SimpleNamespace(trajectory=SimpleNamespace(durations={"flat": 0.3, "toe": 0.1}), values={}, stages=[])
    assert default_pipeline(b, Schedule(refine=0), both) == Solve(MethodSpec("dt", 20), StartKind.GUESS)
    retime = default_pipeline(b, Schedule(refine=0), flat)
    assert isinstance(retime, Sequence) and retime.steps[0] == Retime(toe_gait_from_flat)
    assert retime.steps[1].steps[0].start is StartKind.OTHER_GAIT
    assert default_pipeline(a, Schedule(refine=0), flat) == Solve(MethodSpec("dt", 20), StartKind.GUESS)


def test_schedule_checks_its_knobs():
    for bad in (dict(method="magic"), dict(nodes=3), dict(nodes=201), dict(starts=0), dict(starts=3),
                dict(refine=4), dict(grade=5), dict(nodes=True)):
        with pytest.raises(InputError):
            Schedule(**bad)


def test_two_cold_starts_keep_the_better_verified_optimum(problems):
    """Gait A at N = 8 (the coarse mesh itself): both cold starts are solved, the cheaper verified one is
    kept and is the last stage, the other is recorded before it; in two worker processes as serially."""
    a, _, _ = problems
    serial = solve_gait(a, Schedule(nodes=COLD_DT_NODES, refine=0))
    other, kept = serial.stages
    assert other.start is kept.start is StartKind.FIRST_GUESS and serial.final is kept
    assert serial.status is Status.OPTIMAL, serial.report.summary()
    assert kept.result.cost <= other.result.cost * (1 + 1e-9) or other.result.status != "Solve_Succeeded"
    ctx = SolveContext(workers=2)
    try:
        par = solve_gait(a, Schedule(nodes=COLD_DT_NODES, refine=0), context=ctx)
    finally:
        ctx.close()
    assert par.status is Status.OPTIMAL
    assert par.cost == pytest.approx(serial.cost, rel=1e-9)  # the same NLPs from the same guesses
    assert [s.result.iterations for s in par.stages] == [s.result.iterations for s in serial.stages]
