"""The solve pipeline's stages: when the spline warm start fails, dt starts from the first guess."""

import gaitopt.solve.pipeline as pipeline
from gaitopt.problem import gait_a


def test_dt_starts_cold_when_the_spline_stage_fails(monkeypatch):
    real = pipeline._stage

    def crippled(problem, method, guess_traj, guess_values, warm, ipopt_options=None, **kw):
        if method.name == "spline":  # 3 iterations: the spline stage cannot converge
            ipopt_options = {**(ipopt_options or {}), "ipopt.max_iter": 3}
        return real(problem, method, guess_traj, guess_values, warm, ipopt_options, **kw)

    monkeypatch.setattr(pipeline, "_stage", crippled)
    out = pipeline.solve_gait(gait_a(1.0), method="dt", nodes=10)
    spline, dt = out.stages
    assert not spline.result.success and spline.result.iterations == 3
    assert dt.result.success and not dt.warm and dt.stats()["warm_start"] is False
    assert out.status == "optimal", out.report.summary()
