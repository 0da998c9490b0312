"""The paper's experiment's checks and scan (gaitopt/analysis/experiment.py), on the committed spline optima
of the calibrated robot (no solve), and the scan script's input errors."""

from dataclasses import replace

import pytest

from gaitopt.analysis.calibration import RANGES
from gaitopt.analysis.experiment import Experiment, scan_values
from gaitopt.provenance import repo_root
from gaitopt.result import ResultFile
from gaitopt.robot.model import load_biped
from gaitopt.robot.params import load_params
from gaitopt.solve.outcome import Status

CALIBRATED = repo_root() / "problems" / "hydroid" / "hydroid.toml"
RESULTS = repo_root() / "results"


@pytest.fixture(scope="module")
def committed():
    biped = load_biped(CALIBRATED)
    a = ResultFile.load(RESULTS / "gait_A_1.00_spline.json", biped=biped)
    b = ResultFile.load(RESULTS / "gait_B_1.00_spline.json", biped=biped)
    return a, b, biped.hip_spacing


def test_row_states_the_committed_spline_gaits_against_the_paper(committed):
    a, b, hip = committed
    e = Experiment(a, b, "guess", 1.0, hip)
    r, checks = e.row(), e.checks()
    assert r["ratio"] == pytest.approx(b.cost / a.cost, rel=1e-12)
    assert r["T_f"] == pytest.approx(b.durations["flat"], rel=1e-12) and r["T_r"] == pytest.approx(b.durations["toe"])
    # T_f 0.190 s is within 20 % of the paper's 0.18 s; the toe angle (16.9 deg) is not within 5 of 36.9
    assert checks["B.T_f"] and not checks["B.toe"] and not checks["B.ratio"]
    assert checks["A.step"] == (abs(a.step_length / 0.39 - 1) <= 0.15)
    assert r["met"] == sum(checks.values()) and r["targets"] == len(checks) == 13
    assert set(r["missed"].split()) == {k for k, v in checks.items() if not v}


def test_a_gait_that_did_not_verify_meets_no_target(committed):
    a, b, hip = committed
    failed_b = Experiment(a, replace(b, status=Status.VERIFICATION_FAILED), "A", 1.0, hip).checks()
    assert not any(v for k, v in failed_b.items() if k.startswith("B."))
    assert any(v for k, v in failed_b.items() if k.startswith("A."))
    failed_a = Experiment(replace(a, status=Status.NOT_CONVERGED), b, "A", 1.0, hip).checks()
    assert not any(failed_a.values())
    assert Experiment(None, None).row()["status_A"] == "error" and Experiment(None, None).checks() == {}


def test_scan_values_are_each_ranges_ends_but_the_robots_own_value():
    params = load_params(CALIBRATED)
    values = scan_values(params)
    ends = {(n, float(v)) for n, lo, hi, _ in RANGES for v in (lo, hi)}
    assert set(values) <= ends and len(values) == len(set(values))
    # the calibrated knee stop is the range's low end (-0.35 rad): only its other end (0, straight) is scanned
    assert [v for n, v in values if n == "joints.knee.upper"] == [0.0]
    assert len(values) == 2 * len(RANGES) - 1


def test_scan_script_refuses_bad_input_with_exit_2(script, capsys, tmp_path):
    scan = script("paper_experiment_scan")
    assert scan.main(["--only", "bodies.nose.mass", "--robot", str(CALIBRATED)]) == 2
    assert scan.main(["--robot", str(CALIBRATED), "--guess-a", str(tmp_path / "none.json")]) == 2
    assert scan.main(["--robot", str(CALIBRATED), "--workers", "0"]) == 2
    assert scan.main(["--robot", str(CALIBRATED), "--set", "foot.length=short"]) == 2
    assert scan.main(["--robot", str(CALIBRATED), "--set", "foot.size=0.2"]) == 2
    assert scan.main(["--robot", str(CALIBRATED), "--set", "foot.length=-0.1"]) == 2  # the robot file's own check
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 6 and all(line.startswith("paper_experiment_scan: error:") for line in err)
    assert "bodies.nose.mass" in err[0] and "none.json" in err[1] and "'short'" in err[3] and "foot.size" in err[4]
