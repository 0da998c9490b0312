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


def test_write_robot_writes_the_set_robot_with_its_sources_and_refuses_an_unverified_row(script, tmp_path):
    from types import SimpleNamespace

    from gaitopt.analysis.variants import get_value

    scan = script("paper_experiment_scan")
    sets = {"foot.length": 0.16, "joints.knee.velocity": 2.5, "bodies.thigh.mass": 5.0}
    out = tmp_path / "paper.toml"
    a = SimpleNamespace(robot=str(CALIBRATED), write=str(out), name="hydroid-paper")
    argv = ["--set", "foot.length=0.16", "--only", "none", "--md", "x.md", "--write", str(out)]
    bad = {"status_A": "optimal", "status_B": "verification_failed", "missed": ""}
    assert scan.write_robot(a, argv, sets, bad) == 1 and not out.exists()
    row = {"status_A": "optimal", "status_B": "optimal", "missed": "A.twist B.T_f"}
    assert scan.write_robot(a, argv, sets, row) == 0
    p, base = load_params(out), load_params(CALIBRATED)
    params = dict(p.all_params())
    assert p.name == "hydroid-paper" and params["foot.length"].value == pytest.approx(0.16)
    assert params["joints.knee.velocity"].value == pytest.approx(2.5)
    # the trunk keeps the total mass: it absorbs twice the thigh's change
    assert get_value(p, "bodies.trunk.mass") == pytest.approx(get_value(base, "bodies.trunk.mass") - 2 * (5.0 - 4.75))
    src = params["foot.length"].source
    assert src.startswith("calibrated: scripts/paper_experiment_scan.py --set") and "not met: A.twist, B.T_f" in src
    text = out.read_text()
    assert "python scripts/paper_experiment_scan.py --set foot.length=0.16 --only none --write" in text
    assert "x.md" not in text and (tmp_path / "paper.urdf").exists()
    assert "the robot of problems/hydroid/hydroid.toml" in " ".join(text.replace("#", " ").split())


def test_the_committed_paper_robot_meets_every_goal_1_target_but_the_flat_subphase():
    """results/hydroid-paper/ (README "The paper's experiment as the target"): of goal 1's targets only
    B's T_f is missed (and issue 7's twist, which goal 1 does not list)."""
    robot = repo_root() / "problems" / "hydroid-paper" / "hydroid-paper.toml"
    biped = load_biped(robot)
    a = ResultFile.load(RESULTS / "hydroid-paper" / "gait_A_1.00_spline.json", biped=biped)
    b = ResultFile.load(RESULTS / "hydroid-paper" / "gait_B_1.00_spline.json", biped=biped)
    assert a.model.params.endswith("hydroid-paper.toml") and a.status is Status.OPTIMAL is b.status
    checks = Experiment(a, b, "A", 1.0, biped.hip_spacing).checks()
    assert {k for k, v in checks.items() if not v} == {"A.twist", "B.T_f"}
