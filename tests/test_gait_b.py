"""Gait B end to end on a coarse mesh: the toe-rotation subphase and its impact, and the impactless
variant (warm-started from gait B's optimum).

The solves are shared by the module's tests; the verification re-checks each with Pinocchio on a 4x
finer grid.
"""

import numpy as np
import pytest

from gaitopt.problem import gait_b
from gaitopt.result import ResultFile
from gaitopt.solve.outcome import StartKind
from gaitopt.solve.pipeline import Schedule, solve_gait
from gaitopt.solve.stage import SolveContext
from gaitopt.transcription.blocks import IMPULSE, V_PLUS
from gaitopt.verify.underactuated import toe_drift

NODES = 8


@pytest.fixture(scope="module")
def outcome_b():
    ctx = SolveContext(workers=2)
    try:
        return solve_gait(gait_b(1.0), Schedule(nodes=NODES), context=ctx)
    finally:
        ctx.close()


@pytest.fixture(scope="module")
def outcome_free(outcome_b):
    return solve_gait(gait_b(1.0, impactless=True, biped=outcome_b.problem.biped, dyn=outcome_b.problem.dyn),
                      Schedule(nodes=NODES), guess=outcome_b)


def test_gait_b_converges_and_verifies(outcome_b):
    out = outcome_b
    # gait B starts from gait A's optimum (two cold starts), retimed with the heel rising
    assert [(s.gait, s.start) for s in out.stages[:3]] == [("A", StartKind.FIRST_GUESS)] * 2 + [
        ("B", StartKind.OTHER_GAIT)]
    assert all(s.gait == "B" for s in out.stages[2:])
    assert out.final.warm and out.final.result.success, out.final.result.status
    assert out.report.passed, out.report.summary()
    assert out.status == "optimal"
    r = ResultFile.from_outcome(out).to_dict()
    assert r["durations"]["flat"] > 0 and r["durations"]["toe"] > 0
    assert set(r["trajectory"]["phase"]) == {"flat", "toe"}
    assert 5.0 - 1e-6 <= r["toe_angle_deg"] <= 45.0 + 1e-6
    assert r["step_length"] == pytest.approx(1.0 * out.trajectory.T, abs=1e-8)


def test_passive_toe_on_the_fine_grid(outcome_b):
    """The toe simulated by its zero dynamics displaces no frame of the robot by more than 1 mm (the pass
    criterion);
    Gamma_0 recomputed by pin.rnea on the 4x finer grid is reported, with its worst sample, and is small
    against m g L_p; the heel never goes below the ground."""
    rep = outcome_b.report
    toe = np.array([p == "toe" for p in rep.phase])
    b = outcome_b.problem.biped
    mgl = b.mass * b.gravity * b.foot_length
    reported = rep.violations["passive_toe"]
    assert reported.value == pytest.approx(np.max(np.abs(rep.tau[toe, 0])) / mgl, rel=1e-12)
    assert reported.passes(rep.tolerance) and reported.value <= 0.1
    assert rep.violations["passive_toe_drift"].value <= 1.0  # per mm
    assert np.all(rep.q[toe, 0] >= -1e-9)
    drift = toe_drift(b, outcome_b.trajectory)
    assert drift is not None and drift.max_displacement <= 1e-3, drift
    assert drift.max_displacement <= drift.max_angle * drift.reach + 1e-15


def test_rear_foot_on_its_toe_at_the_impact(outcome_b):
    rep = outcome_b.report
    assert rep.q[-1, 0] >= np.radians(5.0) - 1e-6  # the rear heel is up at the landing
    assert rep.impact["impulse"][2] >= 0.0
    assert rep.violations["rear_takeoff"].value <= rep.tolerance


def test_impactless_problem(outcome_b):
    """The impactless variant's landing: at rest instead of from above with the rear foot taking off,
    and ``with_impact`` (its warm start) restores the landing of gait B. Gait B's optimum lands with
    the swing foot moving, so the impactless problem's verification rejects it on landing_at_rest.
    It has no impulse-cone row: at a zero impulse the smoothed cone cannot hold."""
    from gaitopt.problem.gait import with_impact
    from gaitopt.verify import verify

    free = gait_b(1.0, impactless=True, biped=outcome_b.problem.biped, dyn=outcome_b.problem.dyn)
    assert "landing_at_rest" in free.events
    assert not {"rear_takeoff", "landing_approach", "impulse"} & set(free.events.names())
    back = with_impact(free)
    assert set(back.events.names()) == set(outcome_b.problem.events.names())
    assert back.spec.impactless is False and free.spec.impactless is True
    v = outcome_b.values
    rep = verify(free, outcome_b.trajectory, v[V_PLUS].ravel(), v[IMPULSE].ravel())
    assert "landing_at_rest" in rep.failed()
    assert rep.violations["landing_at_rest"].value > 1.0  # more than 1 cm/s or 0.01 rad/s


def test_impactless_variant(outcome_b, outcome_free):
    out = outcome_free
    assert out.status == "optimal", out.report.summary()
    imp = np.asarray(out.report.impact["impulse"])
    mg = out.problem.biped.mass * out.problem.biped.gravity
    assert np.max(np.abs(imp[:3])) <= 1e-6 * mg * out.trajectory.T  # no impulse (Pinocchio's impact map)
    # no impulse: at least as costly as gait B, else B's solve found a worse local minimum
    assert out.report.cost >= outcome_b.report.cost * (1 - 1e-3)
    assert ResultFile.from_outcome(out).spec.impactless is True
