"""Gait B end to end on a coarse mesh: the toe-rotation subphase, its impact, and the impactless variant.

One solve of each (shared by the module's tests) on a coarse mesh; the verification re-checks each
with Pinocchio on a 4x finer grid.
"""

import numpy as np
import pytest

from gaitopt.problem import gait_b
from gaitopt.solve.pipeline import solve_gait
from gaitopt.solve.result import outcome_to_dict
from gaitopt.verify.underactuated import toe_drift

NODES = 8


@pytest.fixture(scope="module")
def outcome_b():
    return solve_gait(gait_b(1.0), method="dt", nodes=NODES)


@pytest.fixture(scope="module")
def outcome_free(outcome_b):
    return solve_gait(gait_b(1.0, impactless=True), method="dt", nodes=NODES, guess=outcome_b)


def test_gait_b_converges_and_verifies(outcome_b):
    out = outcome_b
    # the spline stage may stop at its iteration cap with a nearly feasible iterate: dt starts from it
    assert [s.method for s in out.stages] == ["spline", "dt"] and out.final.warm
    assert out.final.result.success, out.final.result.status
    assert out.report.passed, out.report.summary()
    assert out.status == "optimal"
    r = outcome_to_dict(out)
    assert r["durations"]["flat"] > 0 and r["durations"]["toe"] > 0
    assert set(r["trajectory"]["phase"]) == {"flat", "toe"}
    assert 5.0 - 1e-6 <= r["toe_angle_deg"] <= 45.0 + 1e-6
    assert r["step_length"] == pytest.approx(1.0 * out.trajectory.T, abs=1e-8)


def test_passive_toe_on_the_fine_grid(outcome_b):
    """Gamma_0 recomputed by pin.rnea on the 4x finer grid is within the passive_toe term's
    verification tolerance, and the toe angle the zero dynamics would give drifts little from the plan."""
    rep = outcome_b.report
    toe = np.array([p == "toe" for p in rep.phase])
    mgl = outcome_b.problem.biped.mass * outcome_b.problem.biped.gravity * outcome_b.problem.biped.foot_length
    assert np.max(np.abs(rep.tau[toe, 0])) / mgl <= outcome_b.problem.path["passive_toe"].verify_tolerance
    assert np.all(rep.q[toe, 0] >= -1e-9)  # the heel never goes below the ground
    drift = toe_drift(outcome_b.problem.biped, outcome_b.trajectory)
    assert drift is not None and drift.max_angle <= np.radians(0.5), drift


def test_rear_foot_on_its_toe_at_the_impact(outcome_b):
    rep = outcome_b.report
    assert rep.q[-1, 0] >= np.radians(5.0) - 1e-6  # the rear heel is up at the landing
    assert rep.impact["impulse"][2] >= 0.0
    assert rep.violations["rear_takeoff"].value <= rep.tolerance


def test_impactless_variant(outcome_b, outcome_free):
    out = outcome_free
    assert out.status == "optimal", out.report.summary()
    imp = np.asarray(out.report.impact["impulse"])
    mg = out.problem.biped.mass * out.problem.biped.gravity
    assert np.max(np.abs(imp[:3])) <= 1e-6 * mg * out.trajectory.T
    # no impulse: at least as costly as gait B, else B's solve found a worse local minimum
    assert out.report.cost >= outcome_b.report.cost * (1 - 1e-3)
    assert outcome_to_dict(out)["options"]["impactless"] is True
