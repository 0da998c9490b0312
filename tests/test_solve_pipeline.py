"""The default schedule as data (gaitopt.solve.pipeline.default_pipeline) and its runs: gait A's cold
starts, gait B from gait A, the impactless gait from the gait with an impact, the warm routes of a
guess; a user's schedule (scripts/example_pipeline.py) composes the same steps. Two real solves."""

from types import SimpleNamespace

import pytest

from gaitopt.errors import InputError
from gaitopt.problem import gait_a, gait_b
from gaitopt.problem.gait import flat_foot_sibling, with_impact
from gaitopt.solve.outcome import StartKind, Status
from gaitopt.solve.pipeline import (COLD_MU_INITS, FINE_MAX_ITER, FINE_STAGE_OPTIONS, REFINE_STAGE_OPTIONS, TOE_GRADE,
                                    TOE_GRADED_MAX_ITER, TOE_REFINES, TOE_RISES, Schedule, as_is, coarse_nodes,
                                    toe_branches,
                                    default_pipeline, same_motion, solve_gait)
from gaitopt.solve.stage import SolveContext
from gaitopt.solve.steps import FirstUsable, FromGait, MultiStart, RefineOnFailure, Retime, Solve, converged
from gaitopt.transcription.methods import MethodSpec


@pytest.fixture(scope="module")
def problems():
    a = gait_a(1.0)
    return a, gait_b(1.0, biped=a.biped, dyn=a.dyn), gait_b(1.0, impactless=True, biped=a.biped, dyn=a.dyn)


def test_gait_a_is_two_branches_from_cold_starts_on_a_nested_coarse_mesh(problems):
    a, _, _ = problems
    assert (coarse_nodes(20), coarse_nodes(16), coarse_nodes(14), coarse_nodes(10)) == (10, 8, 14, 10)
    p = default_pipeline(a, Schedule(nodes=20))
    assert isinstance(p, RefineOnFailure) and p.times == 1 and p.strategy == "local"
    assert p.ipopt == REFINE_STAGE_OPTIONS == (("ipopt.mu_init", 1e-6),)  # a refinement starts near its optimum
    assert isinstance(p.step, MultiStart) and len(p.step.branches) == 2
    for branch, mu in zip(p.step.branches, COLD_MU_INITS):
        cold, fine = branch.steps
        assert cold == Solve(MethodSpec("dt", 10), StartKind.FIRST_GUESS, ipopt=(("ipopt.mu_init", mu),))
        assert fine == Solve(MethodSpec("dt", 20), ipopt=FINE_STAGE_OPTIONS + (("ipopt.max_iter", FINE_MAX_ITER),))
    one = default_pipeline(a, Schedule(nodes=10, starts=1, refine=0))
    assert one == Solve(MethodSpec("dt", 10), StartKind.FIRST_GUESS, ipopt=(("ipopt.mu_init", COLD_MU_INITS[0]),))
    assert default_pipeline(a, Schedule(method="spline", nodes=10)) == Solve(MethodSpec("spline", 10),
                                                                             StartKind.FIRST_GUESS)


def test_gait_b_starts_from_gait_a_by_two_toe_rotations_and_the_impactless_gait_from_b(problems):
    a, b, free = problems
    p = default_pipeline(b, Schedule(nodes=20, refine=0))
    assert isinstance(p, FromGait) and p.related is flat_foot_sibling and p.transform is as_is
    assert p.pipeline == default_pipeline(a, Schedule(nodes=10, refine=0))  # gait A on the coarse mesh
    assert isinstance(p.then, MultiStart)
    for branch, rise in zip(p.then.branches, TOE_RISES):
        retime, first = branch.steps
        assert retime == Retime(rise)
        # the coarse mesh graded (heel-off and the impact on short intervals), at most TOE_GRADED_MAX_ITER
        # iterations, else the uniform coarse mesh; each refined locally where the verification fails
        # (not the uniform N = 20)
        assert isinstance(first, FirstUsable) and first.accept is converged
        for refined, grade, cap in zip(first.branches, (TOE_GRADE, 0), (TOE_GRADED_MAX_ITER, None)):
            assert isinstance(refined, RefineOnFailure) and (refined.times, refined.strategy) == (TOE_REFINES, "local")
            assert refined.ipopt == REFINE_STAGE_OPTIONS
            [st] = refined.step.steps
            assert (st.method.nodes, st.method.grade, st.start) == (10, grade, StartKind.OTHER_GAIT)
            assert dict(st.ipopt).get("ipopt.max_iter") == cap
    assert TOE_RISES[1].angle > 0.5 > TOE_RISES[0].angle  # the paper's long rotation (30 deg) beside the short one
    q = default_pipeline(free, Schedule(nodes=20, refine=0))
    assert isinstance(q, FromGait) and q.related is with_impact and q.transform is same_motion
    b_first = default_pipeline(with_impact(free), Schedule(nodes=10, refine=0))
    assert q.pipeline.related is b_first.related and q.pipeline.pipeline == b_first.pipeline  # the same gait A
    # gait B's toe branches, not refined locally: that B only warm-starts the impactless stage
    assert q.pipeline.then == toe_branches(Schedule(nodes=10, refine=0), StartKind.OTHER_GAIT, refine=False)
    assert b_first.then == toe_branches(Schedule(nodes=10, refine=0), StartKind.OTHER_GAIT)
    assert isinstance(q.then, FirstUsable)
    assert [[(s.method.nodes, s.method.grade) for s in b.step.steps] for b in q.then.branches] == [
        [(10, TOE_GRADE)], [(10, 0)]]
    flat_free = gait_a(1.0, impactless=True, biped=a.biped, dyn=a.dyn)
    assert [s.method.nodes for s in default_pipeline(flat_free, Schedule(nodes=20, refine=0)).then.steps] == [10, 20]


def test_toe_branches_unrefined_keep_every_stage_but_the_refinements():
    """toe_branches(..., refine=False) (scripts/schedule_experiments.py impactless-start): the same branches,
    stages and fallback, each RefineOnFailure with no refinement."""
    refined = toe_branches(Schedule(nodes=20, refine=0), StartKind.OTHER_GAIT)
    plain = toe_branches(Schedule(nodes=20, refine=0), StartKind.OTHER_GAIT, refine=False)
    for r, p in zip(refined.branches, plain.branches, strict=True):
        assert r.steps[0] == p.steps[0]  # the same retiming
        for rb, pb in zip(r.steps[1].branches, p.steps[1].branches, strict=True):
            assert (rb.times, pb.times) == (TOE_REFINES, 0) and rb.step == pb.step


def test_a_guess_is_used_as_it_is_or_retimed_with_the_heel_rising(problems):
    a, b, _ = problems
    flat = SimpleNamespace(trajectory=SimpleNamespace(durations={"flat": 0.4}), values={}, stages=[])
    both = SimpleNamespace(trajectory=SimpleNamespace(durations={"flat": 0.3, "toe": 0.1}), values={}, stages=[])
    assert default_pipeline(b, Schedule(refine=0), both) == Solve(MethodSpec("dt", 20), StartKind.GUESS)
    retime = default_pipeline(b, Schedule(refine=0), flat)
    assert isinstance(retime, MultiStart)
    assert [br.steps[0] for br in retime.branches] == [Retime(r) for r in TOE_RISES]
    assert all(b.step.steps[0].start is StartKind.OTHER_GAIT for b in retime.branches[0].steps[1].branches)
    assert default_pipeline(a, Schedule(refine=0), flat) == Solve(MethodSpec("dt", 20), StartKind.GUESS)


def test_schedule_checks_its_knobs():
    from gaitopt.solve.refine import MAX_REFINES

    Schedule(refine=MAX_REFINES)
    for bad in (dict(method="magic"), dict(nodes=3), dict(nodes=201), dict(starts=0), dict(starts=3),
                dict(refine=MAX_REFINES + 1), dict(refine=-1), dict(grade=5), dict(nodes=True)):
        with pytest.raises(InputError):
            Schedule(**bad)


def test_two_cold_starts_keep_the_better_verified_optimum(problems):
    """Gait A at N = 8 (the coarse mesh itself): both cold starts are solved, the cheaper verified one is
    kept and is the last stage, the other is recorded before it; in two worker processes as serially."""
    a, _, _ = problems
    serial = solve_gait(a, Schedule(nodes=8, refine=0))
    other, kept = [s for s in serial.stages if s.elastic_scale == 1.0]
    assert other.start is kept.start is StartKind.FIRST_GUESS and serial.final.result.cost == kept.result.cost
    assert serial.status is Status.OPTIMAL, serial.report.summary()
    assert kept.result.cost <= other.result.cost * (1 + 1e-9) or other.result.status != "Solve_Succeeded"
    ctx = SolveContext(workers=2)
    try:
        par = solve_gait(a, Schedule(nodes=8, refine=0), context=ctx)
    finally:
        ctx.close()
    assert par.status is Status.OPTIMAL
    assert par.cost == pytest.approx(serial.cost, rel=1e-9)  # the same NLPs from the same guesses
    assert [s.result.iterations for s in par.stages] == [s.result.iterations for s in serial.stages]


def test_refinement_stages_get_their_own_ipopt_options(monkeypatch):
    """RefineOnFailure hands its ``ipopt`` options to every refined stage (and only to those)."""
    from types import SimpleNamespace

    import gaitopt.solve.refine as refine
    import gaitopt.solve.steps as steps

    failed = SimpleNamespace(status=Status.VERIFICATION_FAILED, method=MethodSpec("dt", 10))
    calls = []

    def stage(problem, spec, guess, start, ctx, ipopt=None, warm_options=None):
        calls.append((start, ipopt))
        return failed if len(calls) < 2 else SimpleNamespace(status=Status.OPTIMAL, method=spec)

    class First:
        def run(self, problem, previous, ctx):
            return failed

    monkeypatch.setattr(steps, "solve_stage", stage)
    monkeypatch.setattr(refine, "refined_spec", lambda out, strategy: MethodSpec("dt", 12))
    out = RefineOnFailure(First(), 3, ipopt=REFINE_STAGE_OPTIONS).run(None, None, SolveContext())
    assert out.status is Status.OPTIMAL and out.method == MethodSpec("dt", 12)
    assert calls == [(StartKind.PREVIOUS, dict(REFINE_STAGE_OPTIONS))] * 2
