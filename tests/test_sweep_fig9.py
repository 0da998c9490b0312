"""CI reproduction of Fig. 9 (Section V-C) from the committed sweeps of the calibrated robot, by dt and by
the paper's splines (compare like with like: the paper's numbers are optima of its splines), and of
hydroid-paper by the splines.

``results/sweep`` (dt), ``results/sweep-spline`` and ``results/hydroid-paper/sweep-spline`` are written
by the README's sweep commands (gaits A, B and impactless B, 0.2-2.4 m/s, each gait seeded at 1 m/s from
the committed results; about 46 minutes on 2 cores for dt, README "Speed sweeps"). Here every
verified point of each is re-solved at this commit on its own mesh (or spline grid), warm from its own
optimum (:func:`gaitopt.sweep.regression.resolve`, the regression guard's re-solve): it must again be a
verified optimum, within the guard's TOLERANCE of its recorded cost. The paper's claims are then
evaluated on the re-solved costs by the criteria of ``gaitopt report``
(:func:`gaitopt.sweep.report.claims`): each claim that holds in a committed sweep is asserted, each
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

#: about 8 minutes on 2 cores (the dt sweep's 36 re-solves, the splines' faster): outside the default run
#: (pyproject's addopts), run by .ci/run as its second step (``python -m pytest -q -m slow``)
pytestmark = pytest.mark.slow

#: the committed sweeps of the calibrated robot, by transcription (README "Speed sweeps"), and the splines'
#: sweep of hydroid-paper, the robot re-identified against the paper's experiment (README "The paper's
#: experiment as the target")
SWEEPS = {"dt": repo_root() / "results" / "sweep", "spline": repo_root() / "results" / "sweep-spline",
          "hydroid-paper spline": repo_root() / "results" / "hydroid-paper" / "sweep-spline"}
if not all((d / "sweep.csv").is_file() for d in SWEEPS.values()):
    pytest.skip("needs the committed sweeps results/sweep and results/sweep-spline (README, Speed sweeps)",
                allow_module_level=True)

ROWS = {name: read_csv(d / "sweep.csv") for name, d in SWEEPS.items()}


def _verified(name):
    return [r for r in ROWS[name] if r["status"] == "optimal"]


_RESOLVED: dict = {}


def resolved(name) -> dict:
    """(gait, speed) -> the re-solve's row, for every verified point of sweep ``name`` (two processes;
    once per sweep)."""
    if name not in _RESOLVED:
        paths = [str(SWEEPS[name] / r["json"]) for r in _verified(name)]
        with cf.ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn")) as ex:
            rows = list(ex.map(resolve, paths))
        _RESOLVED[name] = {(r["gait"], float(r["speed"])): row for r, row in zip(_verified(name), rows)}
    return _RESOLVED[name]


def verdicts(name) -> dict:
    """claim key -> Claim, on sweep ``name``'s rows with each verified point's re-solved cost."""
    rows = []
    for r in ROWS[name]:
        row = dict(r)
        if r["status"] == "optimal":
            row["cost"] = float(resolved(name)[(r["gait"], float(r["speed"]))]["cost"])
        rows.append(row)
    return {c.key: c for c in claims(rows)}


@pytest.mark.parametrize("name", sorted(SWEEPS))
def test_every_verified_point_re_solves_to_its_cost(name):
    bad = []
    for r in _verified(name):
        row = resolved(name)[(r["gait"], float(r["speed"]))]
        if row["status"] != "optimal" or abs(float(row["cost"]) - float(r["cost"])) > TOLERANCE * float(r["cost"]):
            bad.append(f"{r['gait']} {float(r['speed']):g} m/s: {row['status']}, J {float(row['cost']):.1f} "
                       f"against {float(r['cost']):.1f} recorded")
    assert not bad, "; ".join(bad)


@pytest.mark.parametrize("name", sorted(SWEEPS))
def test_the_re_solved_verdicts_are_the_committed_ones(name):
    """The claims on the re-solved costs say what they say on the committed CSV (gaitopt report)."""
    committed = {c.key: c.holds for c in claims(ROWS[name])}
    assert {k: c.holds for k, c in verdicts(name).items()} == committed


# the claims of Section V-C (gaitopt report's keys) that hold in each committed sweep, and those that do
# not, with the committed sweep's numbers (README "Speed sweeps")
HOLDS = {"dt": ("crossing", "max_speed", "step_length", "toe_angle"),
         "spline": ("crossing", "max_speed", "step_length", "toe_angle"),
         "hydroid-paper spline": ("max_speed", "step_length")}
DOES_NOT_HOLD = {
    "dt": {
        "impactless": "impactless B costs 1.54-1.64x B at every common speed 0.2-1.8 m/s (+64.4 % at 1.2 m/s): "
                      "landing at rest costs more than the impact on this robot",
        "duration": "B's step duration spreads 40.3 % over 1.0-2.4 m/s (0.309 to 0.475 s)",
    },
    "spline": {
        "impactless": "impactless B costs 1.28-1.74x B at every common speed 0.2-1.8 m/s (+73.9 % at 0.6 m/s)",
        "duration": "B's step duration spreads 33.4 % over 1.0-2.4 m/s (0.263 to 0.370 s)",
    },
    "hydroid-paper spline": {
        "crossing": "B is cheaper than A at every common speed, 0.2 m/s included (4856.7 against 5006.4)",
        "impactless": "impactless B costs 1.24-1.42x B at every common speed 0.2-1.6 m/s (+42.3 % at 1.6 m/s)",
        "toe_angle": "the toe angle grows with speed with a correlation of 0.798 (5 deg at 0.2 to 35.2 at 1.85 m/s)",
        "duration": "B's step duration spreads 37.6 % above 0.8 m/s (0.325 to 0.474 s)",
    },
}


@pytest.mark.parametrize("name,key", [(n, k) for n in sorted(SWEEPS) for k in sorted(HOLDS[n])])
def test_claim_holds(name, key):
    c = verdicts(name)[key]
    assert c.holds is True, f"{name} {key}: {c.measured}"


@pytest.mark.parametrize("name,key", [pytest.param(n, k, marks=pytest.mark.xfail(strict=True, reason=why))
                                      for n in sorted(SWEEPS) for k, why in sorted(DOES_NOT_HOLD[n].items())])
def test_claim_that_does_not_hold(name, key):
    c = verdicts(name)[key]
    assert c.holds is True, f"{name} {key}: {c.measured}"


@pytest.mark.parametrize("name", sorted(SWEEPS))
def test_every_claim_is_stated_here(name):
    assert set(HOLDS[name]) | set(DOES_NOT_HOLD[name]) == set(verdicts(name))
    assert not set(HOLDS[name]) & set(DOES_NOT_HOLD[name])
