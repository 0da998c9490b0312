"""Mesh refinement driven by the verification (gaitopt.solve.refine): only the intervals holding a failing
sample are split; a failure no interval holds doubles the mesh. Then a real case (issue 16): gait A
at 1.7 m/s, N = 10, on the anthropometric robot fails its verification on the uniform mesh, and local
refinements verify it; its mesh round-trips through the result file."""

from types import SimpleNamespace

import numpy as np
import pytest

from gaitopt.solve.refine import doubled_mesh, failing_intervals, refined_mesh, refined_spec
from gaitopt.transcription.mesh import Mesh
from gaitopt.transcription.methods import MethodSpec
from gaitopt.verify.report import Failure


def fake(failures, failed=None, phases=(("flat", 4), ("toe", 2)), durations=(0.4, 0.1), tau0=None):
    mesh = Mesh.uniform([n for n, _ in phases], dict(phases))
    names = [n for n, _ in phases]
    t = np.linspace(0.0, sum(durations), 11)
    report = SimpleNamespace(failures=failures, failed=lambda: list(failed or {f.term for f in failures}),
                             phase=["flat" if x <= durations[0] else "toe" for x in t], t=t,
                             tau=np.zeros((11, 3)) if tau0 is None else tau0)
    problem = SimpleNamespace(path=[SimpleNamespace(name=n) for n in ("flat_contact", "passive_toe", "torque")])
    return SimpleNamespace(method=MethodSpec("dt", 4, 0, mesh), trajectory=SimpleNamespace(durations=dict(zip(names, durations))),
                           report=report, problem=problem)


def test_only_the_failing_intervals_are_split():
    out = fake([Failure("flat_contact", 0.005, "flat", 0.01), Failure("flat_contact", 0.32, "flat", 0.02),
                Failure("passive_toe", 0.47, "toe", 0.02)])
    assert failing_intervals(out) == {"flat": {0, 3}, "toe": {1}}
    m = refined_mesh(out)
    assert m.intervals("flat") == 6 and m.intervals("toe") == 3
    np.testing.assert_allclose(m.fractions("flat"), [0.125, 0.125, 0.25, 0.25, 0.125, 0.125])
    np.testing.assert_allclose(m.fractions("toe"), [0.5, 0.25, 0.25])


def test_a_failure_on_a_knot_splits_both_of_its_intervals():
    out = fake([Failure("torque", 0.2, "flat", 0.01)])  # t = 0.2 s: the knot between intervals 1 and 2
    assert failing_intervals(out) == {"flat": {1, 2}}


def test_a_failure_no_interval_holds_doubles_the_mesh():
    out = fake([], failed=["periodicity"])
    spec = refined_spec(out)
    assert spec.mesh.intervals("flat") == 8 and spec.mesh.intervals("toe") == 4
    assert refined_spec(fake([Failure("torque", 0.1, "flat", 1.0)]), "double").mesh == doubled_mesh(out.method.mesh)
    with pytest.raises(ValueError):
        refined_spec(out, "magic")


def test_a_drift_of_the_passive_toe_splits_where_its_torque_is_largest():
    tau = np.zeros((11, 3))
    tau[10, 0] = 1.0  # the last toe sample (t = 0.5 s, the end of the toe phase's second interval)
    tau[9, 0] = 0.2
    out = fake([], failed=["passive_toe_drift"], tau0=tau)
    assert failing_intervals(out) == {"toe": {1}}


def test_gait_a_at_1_7_m_s_is_verified_by_local_refinements(tmp_path):
    """A case that fails its verification on the uniform mesh: the anthropometric robot's gait A at
    1.7 m/s, N = 10 (until 4ab94a1 the suite used 1.6 m/s, which dt's cold scaling now verifies at once)."""
    from gaitopt.problem import gait_a
    from gaitopt.result import ResultFile
    from gaitopt.solve.outcome import StartKind, Status
    from gaitopt.solve.pipeline import Schedule, solve_gait
    from gaitopt.solve.steps import Solve

    problem = gait_a(1.7)  # the anthropometric robot, the suite's default (tests/conftest.py)
    out = solve_gait(problem, Schedule(nodes=10, starts=1, refine=3))
    uniform, refined = out.stages[0], out.stages[-1]
    assert len(out.stages) > 1  # the uniform mesh's optimum failed its verification
    assert uniform.method.mesh.is_uniform("flat") and uniform.nodes == 10
    assert out.status is Status.OPTIMAL, out.report.summary()
    f = refined.method.mesh.fractions("flat")
    assert 10 < len(f) < 20  # a few intervals split, not the whole mesh doubled
    assert f.min() < 0.1 - 1e-12 < f.max()  # some halved, the others left alone
    rf = ResultFile.from_outcome(out)
    path = rf.save(tmp_path / "a.json")
    back = ResultFile.load(path)
    assert back.method == out.method  # the mesh round-trips through the result file
    again = solve_gait(problem, Solve(back.method, StartKind.GUESS), guess=back.warm_start(problem.dyn))
    assert again.status is Status.OPTIMAL
    assert again.cost == pytest.approx(out.cost, rel=1e-3)
