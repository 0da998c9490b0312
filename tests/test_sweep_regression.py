"""Regression guard: every committed result re-solved on a coarse mesh (N = 8, the default pipeline)
costs what results/regression.csv recorded, within 0.5 % (gaitopt.sweep.regression; regenerate the
table with `python -m gaitopt.sweep.regression` when a result or the pipeline changes on purpose)."""

import pytest

from gaitopt.sweep.regression import NODES, TOLERANCE, committed_results, read_table, resolve

RESULTS = committed_results()


def test_every_committed_result_has_a_recorded_cost():
    table = read_table()
    files = {f"results/{p.name}" for p in RESULTS}
    assert files <= set(table), (f"no recorded coarse-mesh cost for {sorted(files - set(table))}: "
                                 "run python -m gaitopt.sweep.regression")
    assert all(table[f]["status"] == "optimal" and int(table[f]["nodes"]) == NODES for f in files)


@pytest.mark.parametrize("path", RESULTS, ids=[p.name for p in RESULTS])
def test_coarse_resolve_matches_the_recorded_cost(path):
    rec = read_table().get(f"results/{path.name}")
    if rec is None:
        pytest.fail(f"results/{path.name} has no row in results/regression.csv (python -m gaitopt.sweep.regression)")
    row = resolve(path)
    assert row["status"] == "optimal"
    assert float(row["cost"]) == pytest.approx(float(rec["cost"]), rel=TOLERANCE), (
        f"cost {float(row['cost']):.3f} vs recorded {float(rec['cost']):.3f} (at {rec['git_commit']})")
