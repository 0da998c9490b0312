"""A sweep's starts as pipelines (gaitopt.sweep.tasks.pipeline_of), by dt and by the paper's splines
(``gaitopt sweep --method spline``), and the method as a setting of the sweep. No solve."""

import pytest

from gaitopt.errors import InputError
from gaitopt.solve.outcome import StartKind
from gaitopt.solve.steps import RefineOnFailure, Solve
from gaitopt.sweep.runner import SweepConfig
from gaitopt.sweep.store import SweepStore
from gaitopt.sweep.tasks import Start, StartTask, build_problem, pipeline_of


def methods(step) -> set[str]:
    """The transcription names of every Solve in a pipeline (any composition of steps)."""
    if isinstance(step, Solve):
        return {step.method.name}
    parts = []
    for name in ("step", "steps", "branches", "pipeline", "then"):
        part = getattr(step, name, None)
        parts += list(part) if isinstance(part, tuple) else [part]
    return set().union(*(methods(p) for p in parts if hasattr(p, "run")))


@pytest.mark.parametrize("gait", ["A", "B"])
def test_every_start_of_a_spline_sweep_solves_the_splines(gait):
    problem = build_problem(gait, 1.0)
    for start in (Start("cold"), Start("cold-step", step_factor=0.6)):
        spline, _ = pipeline_of(problem, StartTask(gait, 1.0, start, nodes=10, refine=1, method="spline"))
        dt, _ = pipeline_of(problem, StartTask(gait, 1.0, start, nodes=10, refine=1))
        assert methods(spline) == {"spline"}, (start, spline)
        assert "dt" in methods(dt) and "spline" not in methods(dt)
        assert not isinstance(spline, RefineOnFailure)  # the splines' grid is not refined
    cold_step, _ = pipeline_of(problem, StartTask(gait, 1.0, Start("cold-step", step_factor=0.6), nodes=10,
                                                  method="spline"))
    assert cold_step.start is StartKind.FIRST_GUESS and cold_step.method.nodes == 10


def test_the_method_is_a_setting_of_the_sweep(tmp_path):
    dt, spline = SweepConfig(["A"], [1.0], str(tmp_path)), SweepConfig(["A"], [1.0], str(tmp_path), method="spline")
    assert "method" not in dt.settings() and spline.settings()["method"] == "spline"  # dt sweeps as before
    SweepStore(tmp_path, spline.settings()).close()
    with pytest.raises(InputError, match="other settings .*method"):
        SweepStore(tmp_path, dt.settings())
