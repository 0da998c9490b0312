"""The committed optima with smoothed torques (results/smooth/, README "torques a robot can track"): each
carries its torque-rate penalty, verified, and its torques vary less than the committed optimum of its
gait without the penalty, for a few percent of J. TV/range is recomputed here from the stored torques."""

import pytest

from gaitopt.analysis.smoothness import MAX_RATIO, result_torque_variation
from gaitopt.provenance import repo_root
from gaitopt.result import ResultFile

RES = repo_root() / "results"
#: file in results/smooth/ -> (gait label, t_c s, meets the goal of TV/range <= 4)
SMOOTH = {"gait_A_1.00.json": ("A", 0.01, True),
          "gait_B_1.00_tc0.01.json": ("B", 0.01, False), "gait_B_1.00.json": ("B", 0.03, True),
          "gait_B-impactless_1.00_tc0.01.json": ("B-impactless", 0.01, False),
          "gait_B-impactless_1.00.json": ("B-impactless", 0.03, False),
          # the rate through the quarter points too (--torque-rate-between), each from the file above of its t_c
          "between/gait_A_1.00.json": ("A", 0.01, True), "between/gait_B_1.00.json": ("B", 0.03, True),
          "between/gait_B-impactless_1.00.json": ("B-impactless", 0.03, False)}


@pytest.mark.parametrize("name", list(SMOOTH))
def test_smoothed_optimum(name):
    label, tc, meets = SMOOTH[name]
    smooth, plain = ResultFile.load(RES / "smooth" / name), ResultFile.load(RES / f"gait_{label}_1.00.json")
    assert smooth.status.value == "optimal" and not smooth.failed
    assert smooth.spec.torque_rate == tc and plain.spec.torque_rate is None
    assert smooth.spec.torque_rate_between == name.startswith("between/")
    assert smooth.spec.replace(torque_rate=None, torque_rate_between=False) == plain.spec
    assert "torque_rate" in smooth.cost_terms and smooth.cost_terms["torque_rate"] > 0
    tv_s, tv_p = (result_torque_variation(r).max_ratio for r in (smooth, plain))
    assert tv_s < tv_p
    assert (tv_s <= MAX_RATIO) == meets
    assert plain.cost <= smooth.cost <= 1.07 * plain.cost  # the paper's J: a few percent more
