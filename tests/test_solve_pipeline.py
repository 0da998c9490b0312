"""The solve pipeline's stages: when the spline warm start fails, dt starts from the first guess (on
the coarse mesh COLD_DT_NODES, then refined)."""

import gaitopt.solve.pipeline as pipeline
from gaitopt.problem import gait_a


def test_dt_starts_cold_when_the_spline_stage_fails(monkeypatch):
    real = pipeline._stage

    def crippled(problem, method, guess_traj, guess_values, warm, run, ipopt_options=None):
        if method.name == "spline":  # 3 iterations: the spline stage cannot converge
            ipopt_options = {**(ipopt_options or {}), "ipopt.max_iter": 3}
        return real(problem, method, guess_traj, guess_values, warm, run, ipopt_options)

    monkeypatch.setattr(pipeline, "_stage", crippled)
    out = pipeline.solve_gait(gait_a(1.0), method="dt", nodes=10)
    spline, dt, fine = out.stages
    assert not spline.result.success and spline.result.iterations == 3
    # from the first guess on the coarse mesh, then refined to the mesh asked for from that optimum
    assert dt.nodes == pipeline.COLD_DT_NODES < 10 and fine.nodes == 10 == out.nodes
    assert dt.result.success and not dt.warm and dt.stats()["warm_start"] is False
    assert fine.result.success and fine.warm
    assert out.status == "optimal", out.report.summary()


def test_impactless_is_solved_coarse_from_the_impact_gait_then_refined(monkeypatch):
    """The mesh schedule of an impactless solve without a guess: the gait with an impact and the
    impactless gait at IMPACTLESS_FROM_NODES, then the impactless gait at the mesh asked for."""
    from types import SimpleNamespace

    from gaitopt.problem import gait_b

    calls = []

    def fake_stage(label, nodes):
        return SimpleNamespace(gait=label, nodes=nodes)

    def fake_flat_foot(problem, nodes, *args):
        calls.append(("B", nodes))
        return SimpleNamespace(stages=[fake_stage("B", nodes)], trajectory=None, values={})

    def fake_from(problem, method, nodes, guess, *args):
        label = "B-impactless" if problem.options.get("impactless") else "B"
        calls.append((label, nodes))
        return SimpleNamespace(stages=[fake_stage(label, nodes)], trajectory=None, values={})

    monkeypatch.setattr(pipeline, "_solve_from_flat_foot", fake_flat_foot)
    monkeypatch.setattr(pipeline, "_solve_from", fake_from)
    coarse = pipeline.IMPACTLESS_FROM_NODES
    out = pipeline.solve_gait(gait_b(1.0, impactless=True), method="dt", nodes=2 * coarse)
    assert calls == [("B", coarse), ("B-impactless", coarse), ("B-impactless", 2 * coarse)]
    assert [(s.gait, s.nodes) for s in out.stages] == calls
    calls.clear()
    pipeline.solve_gait(gait_b(1.0, impactless=True), method="dt", nodes=coarse - 2)  # no refinement
    assert calls == [("B", coarse - 2), ("B-impactless", coarse - 2)]


def test_an_nlp_is_reused_across_speeds_and_gives_the_same_optimum():
    """A cached NLP at another speed (speed = the NLP's parameter) solves to the same optimum as a
    freshly built one, from the same guess, without a build."""
    from gaitopt.solve.reuse import NLPCache

    a = gait_a(1.0)
    cache = NLPCache()
    first = pipeline.solve_gait(a, nodes=8, cache=cache)
    assert first.status == "optimal" and not any(s.reused for s in first.stages) and cache.misses == 2
    b = gait_a(1.1, biped=a.biped, dyn=a.dyn)
    reused = pipeline.solve_gait(b, nodes=8, guess=first, cache=cache)
    fresh = pipeline.solve_gait(b, nodes=8, guess=first)
    assert reused.final.reused and reused.final.build_time == 0.0 and cache.hits == 1
    assert not fresh.final.reused and fresh.final.build_time > 0
    assert reused.status == fresh.status == "optimal", reused.report.summary()
    assert abs(reused.report.cost - fresh.report.cost) <= 1e-6 * fresh.report.cost
    assert reused.final.result.iterations == fresh.final.result.iterations
    assert abs(reused.trajectory.T * 1.1 - fresh.trajectory.T * 1.1) < 1e-9  # same step at 1.1 m/s
    t = reused.final.result.timing
    assert t["total"] > 0 and t["hess_l"] > 0 and t["ipopt"] > 0


def test_refine_doubles_the_mesh_while_the_verification_fails(monkeypatch):
    """refine = K: a converged solve whose verification fails is re-solved at 2N from its optimum, at
    most K times; a passing or unconverged solve is not."""
    from types import SimpleNamespace

    def outcome(nodes, passed, success=True):
        st = SimpleNamespace(nodes=nodes, result=SimpleNamespace(success=success))
        return SimpleNamespace(nodes=nodes, stages=[st], final=st, report=SimpleNamespace(passed=passed))

    calls = []

    def fake_from(problem, method, nodes, guess, run):
        calls.append((nodes, guess.nodes))
        return outcome(nodes, passed=nodes >= 32)

    monkeypatch.setattr(pipeline, "_solve_cold", lambda problem, method, nodes, run: outcome(nodes, False))
    monkeypatch.setattr(pipeline, "_solve_from", fake_from)
    out = pipeline.solve_gait(gait_a(1.0), nodes=8, refine=3)
    assert calls == [(16, 8), (32, 16)] and out.nodes == 32 and out.report.passed
    assert [s.nodes for s in out.stages] == [8, 16, 32]
    calls.clear()
    assert pipeline.solve_gait(gait_a(1.0), nodes=8, refine=1).nodes == 16 and calls == [(16, 8)]
    calls.clear()
    monkeypatch.setattr(pipeline, "_solve_cold", lambda problem, method, nodes, run: outcome(nodes, False, False))
    assert pipeline.solve_gait(gait_a(1.0), nodes=8, refine=3).nodes == 8 and calls == []  # not converged


def test_two_starts_keep_the_better_verified_optimum():
    """starts = 2: dt from the spline optimum and from the first guess; the cheaper verified one is
    kept and is the last stage, the other is recorded before it."""
    out = pipeline.solve_gait(gait_a(1.0), nodes=8, starts=2)
    spline, other, kept = out.stages
    assert spline.method == "spline" and other.method == kept.method == "dt"
    assert {other.warm, kept.warm} == {True, False}  # one from the spline, one cold
    assert out.status == "optimal", out.report.summary()
    assert out.final is kept and out.final.result.cost <= other.result.cost + 1e-6 * other.result.cost


def test_a_flat_foot_guess_starts_a_toe_gait_through_the_heel_rise(monkeypatch):
    """solve_gait(gait B, guess=a gait A result) goes the way a cold gait B goes from its gait A optimum
    (_toe_gait_from: retimed, heel rising, coarse then fine); a gait B guess is one plain warm stage."""
    from types import SimpleNamespace

    from gaitopt.problem import gait_b

    calls = []
    monkeypatch.setattr(pipeline, "_toe_gait_from",
                        lambda problem, method, nodes, prior, earlier, run: calls.append(("toe", nodes, earlier)) or "toe")
    monkeypatch.setattr(pipeline, "_solve_from",
                        lambda problem, method, nodes, guess, run: calls.append(("warm", nodes)) or "warm")
    b = gait_b(1.0)
    flat = SimpleNamespace(trajectory=SimpleNamespace(durations={"flat": 0.4}), values={})
    both = SimpleNamespace(trajectory=SimpleNamespace(durations={"flat": 0.3, "toe": 0.1}), values={})
    assert pipeline.solve_gait(b, nodes=20, guess=flat) == "toe"
    assert pipeline.solve_gait(b, nodes=20, guess=both) == "warm"
    assert pipeline.solve_gait(gait_a(1.0, biped=b.biped, dyn=b.dyn), nodes=20, guess=flat) == "warm"
    assert calls == [("toe", 20, []), ("warm", 20), ("warm", 20)]
