"""The committed sweep with the trunk kept within 15 deg of the vertical (``results/sweep-upright``, README
"The trunk's posture"): every verified point carries the bound in its spec and, measured independently of
its verification (gaitopt.analysis.posture, Pinocchio on the stored grid), keeps its trunk within it."""

import pytest

from gaitopt.analysis.posture import trunk_posture
from gaitopt.provenance import repo_root
from gaitopt.result import ResultFile
from gaitopt.sweep.store import read_csv

SWEEP = repo_root() / "results" / "sweep-upright"
if not (SWEEP / "sweep.csv").is_file():
    pytest.skip("needs the committed sweep results/sweep-upright", allow_module_level=True)

BOUND = 15.0


def test_every_verified_point_keeps_its_trunk_within_the_bound():
    rows = [r for r in read_csv(SWEEP / "sweep.csv") if r["status"] == "optimal"]
    assert len(rows) >= 20
    worst = []
    for r in rows:
        rf = ResultFile.load(SWEEP / r["json"])
        assert rf.spec.max_trunk_tilt == BOUND, r["json"]
        tilt = trunk_posture(rf).max_tilt
        worst.append(tilt)
        assert tilt <= BOUND + 1e-4, f"{r['gait']} {r['speed']} m/s: trunk tilt {tilt:.3f} deg"
    assert max(worst) > BOUND - 1.0  # the bound is active somewhere (else the test would prove nothing new)
