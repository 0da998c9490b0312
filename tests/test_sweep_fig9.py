"""CI reproduction of Fig. 9 (Section V-C) from the committed sweep of the calibrated robot.

``results/sweep`` is written by the README's sweep command (gaits A, B and impactless B, 0.2-2.4 m/s,
each gait seeded at 1 m/s from the committed results, every point revisited from its neighbours; about
46 minutes on 2 cores, README "Speed sweeps"). Here every verified point of it is re-solved at this commit on its own mesh, warm from its own
optimum (:func:`gaitopt.sweep.regression.resolve`, the regression guard's re-solve): it must again be a
verified optimum, within the guard's TOLERANCE of its recorded cost. The paper's claims are then
evaluated on the re-solved costs by the criteria of ``gaitopt report``
(:func:`gaitopt.sweep.report.claims`): each claim that holds in the committed sweep is asserted, each
one that does not is an xfail(strict=True) with its numbers, never a loosened assertion. The failed
points (above each gait's maximum speed: every start tried converged to an optimum that failed the
fine-grid verification, or did not converge) are taken as the CSV records them."""

import concurrent.futures as cf
import multiprocessing as mp

import pytest

from gaitopt.provenance import repo_root
from gaitopt.sweep.regression import TOLERANCE, resolve
from gaitopt.sweep.report import claims
from gaitopt.sweep.store import read_csv

#: about 8 minutes on 2 cores (36 re-solves): outside the default run (pyproject's addopts), run by .ci/run as its
#: second step (``python -m pytest -q -m slow``)
pytestmark = pytest.mark.slow

SWEEP = repo_root() / "results" / "sweep"
if not (SWEEP / "sweep.csv").is_file():
    pytest.skip("needs the committed sweep results/sweep (README, Speed sweeps)", allow_module_level=True)

ROWS = read_csv(SWEEP / "sweep.csv")
VERIFIED = [r for r in ROWS if r["status"] == "optimal"]


@pytest.fixture(scope="module")
def resolved() -> dict:
    """(gait, speed) -> the re-solve's row, for every verified point (two processes)."""
    paths = [str(SWEEP / r["json"]) for r in VERIFIED]
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn")) as ex:
        rows = list(ex.map(resolve, paths))
    return {(r["gait"], float(r["speed"])): row for r, row in zip(VERIFIED, rows)}


@pytest.fixture(scope="module")
def verdicts(resolved) -> dict:
    """claim key -> Claim, on the sweep's rows with each verified point's re-solved cost."""
    rows = []
    for r in ROWS:
        row = dict(r)
        if r["status"] == "optimal":
            row["cost"] = float(resolved[(r["gait"], float(r["speed"]))]["cost"])
        rows.append(row)
    return {c.key: c for c in claims(rows)}


def test_every_verified_point_re_solves_to_its_cost(resolved):
    bad = []
    for r in VERIFIED:
        row = resolved[(r["gait"], float(r["speed"]))]
        if row["status"] != "optimal" or abs(float(row["cost"]) - float(r["cost"])) > TOLERANCE * float(r["cost"]):
            bad.append(f"{r['gait']} {float(r['speed']):g} m/s: {row['status']}, J {float(row['cost']):.1f} "
                       f"against {float(r['cost']):.1f} recorded")
    assert not bad, "; ".join(bad)


def test_the_re_solved_verdicts_are_the_committed_ones(verdicts):
    """The claims on the re-solved costs say what they say on the committed CSV (gaitopt report)."""
    committed = {c.key: c.holds for c in claims(ROWS)}
    assert {k: c.holds for k, c in verdicts.items()} == committed


# the claims of Section V-C (gaitopt report's keys) that hold in the committed sweep, and those that do
# not, with the committed sweep's numbers (README "Speed sweeps")
HOLDS = ("crossing", "max_speed", "step_length", "toe_angle")
DOES_NOT_HOLD = {
    "impactless": "impactless B costs 1.54-1.64x B at every common speed 0.2-1.8 m/s (+64.4 % at 1.2 m/s): "
                  "landing at rest costs more than the impact on this robot",
    "duration": "B's step duration spreads 40.3 % over 1.0-2.4 m/s (0.309 to 0.475 s)",
}


@pytest.mark.parametrize("key", sorted(HOLDS))
def test_claim_holds(verdicts, key):
    c = verdicts[key]
    assert c.holds is True, f"{key}: {c.measured}"


@pytest.mark.parametrize("key", [pytest.param(k, marks=pytest.mark.xfail(strict=True, reason=why))
                                 for k, why in sorted(DOES_NOT_HOLD.items())])
def test_claim_that_does_not_hold(verdicts, key):
    c = verdicts[key]
    assert c.holds is True, f"{key}: {c.measured}"


def test_every_claim_is_stated_here(verdicts):
    assert set(HOLDS) | set(DOES_NOT_HOLD) == set(verdicts) and not set(HOLDS) & set(DOES_NOT_HOLD)
