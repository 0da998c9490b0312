"""Gait A end to end on a coarse mesh: converges, verifies independently, and is physically coherent.

One solve (the default schedule at N = 10: two cold starts at N = 10, in two worker processes) is
shared by the tests of this module.
"""

import json

import numpy as np
import pytest

from gaitopt.problem import gait_a
from gaitopt.result import ResultFile
from gaitopt.solve.pipeline import Schedule, solve_gait
from gaitopt.solve.stage import SolveContext

NODES = 10


@pytest.fixture(scope="module")
def outcome():
    ctx = SolveContext(workers=2)
    try:
        return solve_gait(gait_a(1.0), Schedule(nodes=NODES, refine=0), context=ctx)
    finally:
        ctx.close()


@pytest.fixture(scope="module")
def result(outcome):
    return ResultFile.from_outcome(outcome).to_dict()


def test_converges_and_verifies(outcome, result):
    cold = [s for s in outcome.stages if s.elastic_scale == 1.0]  # (an elastic weight raise re-solves a stage)
    assert [(s.method.name, s.nodes, s.warm) for s in cold] == [("dt", NODES, False)] * 2
    assert outcome.final.result.success, [s.result.status for s in outcome.stages]
    assert outcome.report.passed, outcome.report.summary()
    assert result["status"] == "optimal"
    assert result["max_violation"] <= 1e-6
    assert outcome.final.result.elastic_slack <= 1e-6  # the elastic rear takeoff holds: an exact penalty


def test_mean_vertical_force_is_the_weight(outcome, result):
    mg = outcome.problem.biped.mass * outcome.problem.biped.gravity
    assert abs(result["mean_vertical_grf"] - mg) <= 0.02 * mg
    # the continuous part and the impulse add up to the weight (modelling note 7), 1e-3 relative
    T = outcome.trajectory.T
    total = result["mean_vertical_grf_continuous"] * T + result["impact"]["impulse"][2]
    assert total == pytest.approx(mg * T, rel=1e-3)


def test_the_kept_start_is_the_cheaper(outcome):
    finals = [s for s in outcome.stages if s.result.success]
    assert outcome.final.result.cost <= min(s.result.cost for s in finals) * (1 + 1e-9)


def test_cost_recomputed_by_pinocchio_matches_the_optimiser(result):
    # fine-grid Simpson with Pinocchio torques vs the NLP's quadrature: same trajectory, 1 % apart at most
    assert result["cost"] == pytest.approx(result["cost_optimiser"], rel=1e-2)


def test_periodicity(outcome, result):
    """The relabeled post-impact state equals the initial state, recomputed with impulseDynamics."""
    t = result["trajectory"]
    v_plus = np.asarray(result["impact"]["v_plus"])
    assert np.max(np.abs(v_plus[1:] - np.asarray(t["v"][0])[1:])) <= 1e-8
    q0 = np.asarray(t["q"][0])
    qT = np.asarray(t["q"][-1])
    assert np.max(np.abs(outcome.problem.biped.relabel(qT)[1:] - q0[1:])) <= 1e-8


def test_speed_and_landing(outcome, result):
    assert result["step_length"] == pytest.approx(1.0 * outcome.trajectory.T, abs=1e-8)
    assert result["durations"]["flat"] == pytest.approx(outcome.trajectory.T)
    assert result["durations"]["toe"] == 0.0


def test_result_is_json_serialisable(result, tmp_path):
    from gaitopt.io import atomic_write_json

    p = atomic_write_json(tmp_path / "a.json", result)
    d = json.loads(p.read_text())
    for key in ("schema_version", "gait", "speed", "spec", "mesh", "method", "status", "cost", "step_length",
                "step_width", "durations", "twist_deg", "toe_angle_deg", "mean_vertical_grf", "max_violation", "solver",
                "trajectory", "impact", "model", "gaitopt_version", "git_commit", "created"):
        assert key in d, key
    n = len(d["trajectory"]["t"])
    assert n == 4 * NODES + 1
    assert np.asarray(d["trajectory"]["q"]).shape == (n, len(d["model"]["joint_names"]))
    assert np.asarray(d["trajectory"]["ground_wrench"]).shape == (n, 6)
    assert {"iterations", "wall_time_s", "build_time_s"} <= set(d["solver"])
