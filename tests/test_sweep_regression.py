"""Regression guard: every committed result re-solved on a coarse mesh (N = 10, dt warm-started from the result
itself) has the status and costs what results/regression.csv recorded, within 0.5 % (gaitopt.sweep.regression; regenerate the
table with `python -m gaitopt.sweep.regression` when a result or the pipeline changes on purpose)."""

import functools

import pytest

from gaitopt.result import ResultFile
from gaitopt.sweep.regression import NODES, TOLERANCE, committed_results, read_table, resolve

RESULTS = committed_results()


@functools.cache
def resolved(path) -> dict:
    """The coarse re-solve of a committed result (one solve per file for the tests below)."""
    return resolve(path)


def test_every_committed_result_has_a_recorded_cost():
    table = read_table()
    files = {f"results/{p.name}" for p in RESULTS}
    assert files <= set(table), (f"no recorded coarse-mesh cost for {sorted(files - set(table))}: "
                                 "run python -m gaitopt.sweep.regression")
    assert all(int(table[f]["nodes"]) == NODES for f in files)


@pytest.mark.parametrize("path", RESULTS, ids=[p.name for p in RESULTS])
def test_coarse_resolve_matches_the_recorded_cost(path):
    rec = read_table().get(f"results/{path.name}")
    if rec is None:
        pytest.fail(f"results/{path.name} has no row in results/regression.csv (python -m gaitopt.sweep.regression)")
    row = resolved(path)
    assert row["status"] == rec["status"]
    assert float(row["cost"]) == pytest.approx(float(rec["cost"]), rel=TOLERANCE), (
        f"cost {float(row['cost']):.3f} vs recorded {float(rec['cost']):.3f} (at {rec['git_commit']})")


CALIBRATED_A = next((p for p in RESULTS if p.name == "gait_A_1.00.json"), None)


def calibrated_gait_a() -> dict:
    """The coarse re-solve of the committed gait A at 1 m/s, which must be the calibrated robot's."""
    if CALIBRATED_A is None:
        pytest.skip("no committed results/gait_A_1.00.json")
    rf = ResultFile.load(CALIBRATED_A)
    assert rf.model.params == "problems/hydroid/hydroid.toml" and rf.speed == 1.0
    assert not rf.spec.impactless and rf.spec.max_step_width is None
    return resolved(CALIBRATED_A)


def test_calibrated_gait_a_walks_the_paper_step():
    """Issue 7: gait A at 1 m/s on the calibrated robot (N = 10, from the committed N = 20 optimum): T_f and the step length within 15 % of
    the paper's 0.39 s and 0.39 m."""
    from gaitopt.analysis.targets import PAPER_A

    row = calibrated_gait_a()
    assert row["status"] == "optimal"
    assert float(row["duration"]) == pytest.approx(PAPER_A["T"], rel=0.15)
    assert float(row["step_length"]) == pytest.approx(PAPER_A["step"], rel=0.15)


@pytest.mark.xfail(strict=True, reason="issue 7, not met: the calibrated robot's gait A lands with a vertical "
                                       "impulse share of 5.1 % (N = 10; 5.0 % at N = 20), the paper's about 0; the knee stop "
                                       "lowered it from 18-24 % (README, Fidelity)")
def test_calibrated_gait_a_lands_softly():
    """Issue 7: the vertical impulse share I_z / (m g T) <= 2 % (the paper's mean vertical force equals
    the weight)."""
    assert float(calibrated_gait_a()["impulse_share"]) <= 0.02
