"""The scripts a user runs first, end to end on a tiny mesh (N = 6, the anthropometric robot of
tests/conftest.py): scripts/example_pipeline.py composes its own schedule of the library's steps and
runs it; scripts/benchmark.py --compile solves with and without compiled derivatives and writes its
JSON. Seconds each, not a measurement (the speed numbers come from full runs, README "Speed")."""

import json

import pytest


def test_example_pipeline_runs_its_continuation(script, capsys):
    status = script("example_pipeline").main(["--nodes", "6", "--starts", "1", "--toe", "10"])
    out = capsys.readouterr().out
    lines = out.strip().splitlines()
    assert lines[0].startswith("toe >= 5 deg:"), out
    # one continuation step (toe >= 10 deg) and the summary line; exit 0 exactly when the kept one verified
    assert any(line.startswith("toe >= 10 deg:") for line in lines), out
    assert lines[-1].startswith("kept:"), out
    assert status == (0 if "status optimal" in lines[-1] else 1)


def test_benchmark_compile_runs_on_a_tiny_mesh(script, compiled_cache, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GAITOPT_CACHE", str(compiled_cache))
    path = tmp_path / "bench.json"
    status = script("benchmark").main(["--gaits", "A", "--robots", "anthropometric", "--nodes", "6", "--starts", "1",
                                       "--workers", "1", "--compile", "--json", str(path)])
    assert status == 0, capsys.readouterr().err
    doc = json.loads(path.read_text())
    assert [s["compiled"] for s in doc["solves"]] == [False, True]
    assert all(s["iterations"] > 0 and s["stages"] >= 1 for s in doc["solves"])
    # the compiled derivatives are the same functions: the same optimum
    a, b = (s["cost"] for s in doc["solves"])
    assert b == pytest.approx(a, rel=1e-6)
    assert doc["git_commit"] and doc["gaitopt_version"]


def test_benchmark_refuses_bad_input_with_exit_2(script, capsys):
    assert script("benchmark").main(["--gaits", "Z"]) == 2
    assert script("benchmark").main(["--starts", "3", "--gaits", "A", "--robots", "anthropometric"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("benchmark: error:") for line in err)


def test_trunk_posture_prints_a_row_per_result_and_refuses_a_missing_file(script, capsys, tmp_path):
    from gaitopt.provenance import repo_root

    res = repo_root() / "results"
    assert script("trunk_posture").main([str(res / "gait_A_1.00.json"), str(res / "upright" / "gait_B_1.00.json")]) == 0
    rows = capsys.readouterr().out.strip().splitlines()[2:]
    assert len(rows) == 2 and rows[0].startswith("| gait_A_1.00.json | 2308.0 |") and rows[1].endswith("| 15 |")
    assert script("trunk_posture").main([str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "none.json" in err[0]


def test_leg_clearance_prints_a_row_per_result_and_refuses_a_missing_file(script, capsys, tmp_path):
    from gaitopt.provenance import repo_root

    res = repo_root() / "results"
    assert script("leg_clearance").main([str(res / "gait_A_1.00.json"), str(res / "gait_B-impactless_1.00.json")]) == 0
    rows = capsys.readouterr().out.strip().splitlines()[2:]
    assert len(rows) == 2 and rows[0].startswith("| gait_A_1.00.json | 2308.0 |") and rows[1].endswith("| foot width |")
    gap = float(rows[1].split("|")[3])  # the impactless gait B holds the gap at its bound (0.08 m, NLP 2 mm out)
    assert 0.08 <= gap <= 0.083
    assert script("leg_clearance").main([str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "none.json" in err[0]


def test_torque_smoothness_prints_a_row_per_sweep_point_and_refuses_a_missing_file(script, capsys, tmp_path):
    from gaitopt.analysis.smoothness import result_torque_variation
    from gaitopt.provenance import repo_root
    from gaitopt.result import ResultFile
    from gaitopt.sweep.store import read_csv

    csv = repo_root() / "results" / "sweep" / "sweep.csv"
    assert script("torque_smoothness").main([str(csv), str(repo_root() / "results" / "gait_B_1.00.json")]) == 0
    rows = capsys.readouterr().out.strip().splitlines()[2:]
    verified = [r for r in read_csv(csv) if r["status"] == "optimal"]
    assert len(rows) == len(verified) + 1
    worst = result_torque_variation(ResultFile.load(repo_root() / "results" / "gait_B_1.00.json")).worst(1)[0]
    assert rows[-1].startswith("| gait_B_1.00.json | 1753.5 |") and f"{worst[0]} {worst[1]:.1f}" in rows[-1]
    assert script("torque_smoothness").main([str(tmp_path / "none.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "none.json" in err[0]


def test_toe_drift_sensitivity_prints_toe_gaits_only_and_refuses_a_missing_file(script, capsys, tmp_path):
    from gaitopt.provenance import repo_root

    res = repo_root() / "results"
    files = [str(res / "gait_A_1.00.json"), str(res / "gait_B-impactless_1.00.json")]
    assert script("toe_drift_sensitivity").main(files) == 0
    rows = capsys.readouterr().out.strip().splitlines()[2:]
    assert len(rows) == 1 and rows[0].startswith("| gait_B-impactless_1.00.json |")  # gait A has no toe phase
    cells = [c.strip() for c in rows[0].strip("|").split("|")]
    plan_mm, mass_mm, com_mm = float(cells[4]), float(cells[5].split()[0]), float(cells[6].split()[0])
    assert plan_mm <= 1.0 and plan_mm < min(mass_mm, com_mm)  # the plan drifts less than the model is sure of
    assert script("toe_drift_sensitivity").main([str(tmp_path / "none.json")]) == 2
    assert capsys.readouterr().err.strip().startswith("error: ")


def test_rate_derivatives_prints_its_three_variants_and_refuses_bad_input(script, capsys):
    assert script("rate_derivatives").main(["--gait", "A", "--nodes", "2", "--repeat", "1"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| ") and "---" not in line]
    assert [r.split(" | ")[0] for r in rows[1:]] == ["| no rate", "| rate on the points",
                                                     "| rate through the quarter points"]
    assert all(float(r.split(" | ")[1]) > 0 for r in rows[1:])
    assert script("rate_derivatives").main(["--nodes", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("rate_derivatives: error:")
