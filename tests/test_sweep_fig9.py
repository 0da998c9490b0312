"""CI reproduction of Fig. 9 (Section V-C) on a reduced sweep: gaits A, B and impactless B at
0.4, 0.8, 1.2, 1.6, 2.0, 2.4 m/s on a coarse mesh (N = 8, one start per point), each gait's maximum
speed searched by bisection to 0.1 m/s, each gait seeded at 1 m/s from the committed results (A from
results/gait_A_1.00.json, both B from results/gait_B_1.00.json: a cold start of gait B costs
minutes); then the paper's claims on the default (calibrated) robot:

- A is cheaper at the lowest speed, B from 1 m/s up, with one crossing between them;
- B reaches a higher maximum speed than A (same actuators);
- impactless B costs at most IMPACTLESS_MARGIN (10 %) more than B below 1.9 m/s.

A claim that does not hold on this robot is an xfail(strict=True) with the measured numbers, never a
loosened assertion (README, "Speed sweeps")."""

import pytest

from gaitopt.problem.gait import GAITS

#: the sweep takes about 3 minutes on 2 cores: outside the default run (pyproject's addopts), run by
#: .ci/run as its second step (``python -m pytest -q -m slow``)
pytestmark = pytest.mark.slow

if "B" not in GAITS:
    pytest.skip("gait B is not implemented yet (issue 6): Fig. 9 compares A with B", allow_module_level=True)

from gaitopt.sweep.figures import series  # noqa: E402
from gaitopt.sweep.report import IMPACTLESS_MARGIN, crossing  # noqa: E402
from gaitopt.sweep.store import read_csv  # noqa: E402

from gaitopt.provenance import repo_root  # noqa: E402

SPEEDS = "0.4,0.8,1.2,1.6,2.0,2.4"
#: the calibrated robot, named explicitly (the suite's default robot is the anthropometric one, conftest.py)
ROBOT = repo_root() / "problems" / "hydroid" / "hydroid.toml"
SEED_A = repo_root() / "results" / "gait_A_1.00.json"
SEED_B = repo_root() / "results" / "gait_B_1.00.json"
if not (SEED_A.is_file() and SEED_B.is_file()):
    pytest.skip("needs the committed results of gaits A and B at 1 m/s as seeds", allow_module_level=True)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    from gaitopt.cli import main

    out = tmp_path_factory.mktemp("fig9")
    assert main(["sweep", "--gaits", "A", "B", "B-impactless", "--speeds", SPEEDS, "--nodes", "8", "--starts", "1",
                 "--stop-after", "1", "--tol", "0.1", "--max-iter", "300", "--refine", "0", "--workers", "2", "--out", str(out),
                 "--robot", str(ROBOT), "--seed", f"A={SEED_A}", "--seed", f"B={SEED_B}", "--seed", f"B-impactless={SEED_B}"]) == 0
    return series(read_csv(out / "sweep.csv"))


def common(s, a, b):
    va, vb = dict(zip(s[a]["speed"], s[a]["cost"])), dict(zip(s[b]["speed"], s[b]["cost"]))
    v = sorted(set(va) & set(vb))
    return v, [va[x] for x in v], [vb[x] for x in v]


@pytest.mark.xfail(strict=True, reason="does not hold on the calibrated robot in this reduced sweep (N = 8, one start, "
                   "at 258f80e): at 0.4 m/s J_A = 2113.7 > J_B = 2000.1 (the bent stance knee's holding torque costs "
                   "more per metre at low speed: J_A 2032.4 at 0.8 m/s)")
def test_a_is_cheaper_at_the_lowest_speed(sweep):
    v, ja, jb = common(sweep, "A", "B")
    assert v and v[0] == 0.4, f"A and B not both verified at 0.4 m/s: {v}"
    assert ja[0] < jb[0], f"at {v[0]} m/s J_A = {ja[0]:.1f}, J_B = {jb[0]:.1f}"


@pytest.mark.xfail(strict=True, reason="not measurable on the calibrated robot in this reduced sweep (N = 8, one start, "
                   "at 258f80e): A verified at 0.4 and 0.8 m/s, B at 0.4 only (above, Ipopt converged and the fine-grid "
                   "verification failed: A on the swing clearance and the ZMP; B, continued from the committed 45 deg "
                   "rotation, on the toe's drift, which --refine 0 leaves unrefined; at 2.4 A did not converge)")
def test_b_is_cheaper_from_1_m_s_up_with_one_crossing(sweep):
    import numpy as np

    v, ja, jb = common(sweep, "A", "B")
    high = [(x, a, b) for x, a, b in zip(v, ja, jb) if x >= 1.0]
    assert high, f"no common verified speed >= 1 m/s: {v}"
    assert all(b < a for _, a, b in high), f"(v, J_A, J_B) = {high}"
    cr = crossing(np.array(v), np.array(ja), np.array(jb))
    assert len(cr) == 1, f"crossings at {cr} m/s"


@pytest.mark.xfail(strict=True, reason="does not hold in this reduced sweep (N = 8, 300 iterations, one start): "
                   "on the calibrated robot at 258f80e A was verified up to 0.8 m/s and B at 0.4 only "
                   "(the anthropometric robot, a914e3b: v_max A = 1.4, B = 1.2 m/s)")
def test_b_reaches_a_higher_maximum_speed(sweep):
    a, b = sweep["A"]["v_max"], sweep["B"]["v_max"]
    assert a is not None and b is not None and b > a, f"v_max A = {a}, B = {b} m/s"


@pytest.mark.xfail(strict=True, reason="not shown in this reduced sweep: on the calibrated robot (258f80e, N = 8) impactless B "
                   "verified only at 1.2 m/s (J 2469.6), where B did not (the committed optimum at 1 m/s, 258f80e, costs 1.29x the committed gait B; "
                   "on the anthropometric robot it was 2.5x)")
def test_impactless_b_costs_little_more_than_b_below_1_9(sweep):
    v, jb, ji = common(sweep, "B", "B-impactless")
    rel = [(x, (i - b) / b) for x, b, i in zip(v, jb, ji) if x < 1.9]
    assert rel, f"no common verified speed of B and impactless B below 1.9 m/s: {v}"
    assert max(r for _, r in rel) <= IMPACTLESS_MARGIN, f"(v, excess) = {rel}"
