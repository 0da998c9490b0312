"""`gaitopt solve` rejects bad input with a one-line error, exit code 2, and no file."""

import subprocess
import sys

import pytest

from gaitopt.cli import main

BAD = [
    (["--gait", "Z", "--speed", "1.0"], "unknown gait"),
    (["--gait", "A", "--speed", "0"], "--speed"),
    (["--gait", "A", "--speed", "-1"], "--speed"),
    (["--gait", "A", "--speed", "nan"], "--speed"),
    (["--gait", "A", "--speed", "fast"], "--speed"),
    (["--gait", "A", "--speed", "1.0", "--nodes", "3"], "--nodes"),
    (["--gait", "A", "--speed", "1.0", "--method", "magic"], "unknown method"),
    (["--gait", "A", "--speed", "1.0", "--clearance", "-0.01"], "clearance"),
    (["--gait", "A", "--speed", "1.0", "--max-step-width", "-0.1"], "max step width"),
    (["--gait", "A", "--speed", "1.0", "--max-step-width", "nan"], "--max-step-width"),
    (["--gait", "Z", "--impactless", "--speed", "1.0"], "unknown gait"),
    (["--gait", "B", "--speed", "1.0", "--toe-angle-range", "5:95"], "--toe-angle-range"),
    (["--gait", "B", "--speed", "1.0", "--toe-angle-range=-1:45"], "--toe-angle-range"),
    (["--gait", "B", "--speed", "1.0", "--toe-angle-range", "30:10"], "--toe-angle-range"),
    (["--gait", "B", "--speed", "1.0", "--toe-angle-range", "abc"], "--toe-angle-range"),
    (["--gait", "A", "--speed", "1.0", "--starts", "0"], "--starts"),
    (["--gait", "A", "--speed", "1.0", "--starts", "two"], "--starts"),
    (["--gait", "A", "--speed", "1.0", "--refine", "-1"], "--refine"),
    (["--gait", "A", "--speed", "1.0", "--grade", "5"], "--grade"),
    (["--gait", "A", "--speed", "1.0", "--guess", "no/such/result.json"], "result file not found"),
    (["--gait", "A", "--speed", "1.0", "--guess", "results/gait_B_1.00.json"], "phases"),
]


@pytest.mark.parametrize("argv,needle", BAD)
def test_bad_input_exits_2_without_file(argv, needle, tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["solve", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_unwritable_out_exits_2_before_solving(tmp_path, capsys):
    out = tmp_path / "missing_dir" / "r.json"
    assert main(["solve", "--gait", "A", "--speed", "1.0", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing_dir" in err[0]
    assert not out.parent.exists()


def test_prototyping_example_runs(capsys):
    """The README's symbolic-prototyping example: a user constraint and cost term, solved and verified."""
    sys.path.insert(0, "scripts")
    try:
        import example_prototyping
    finally:
        sys.path.pop(0)
    assert example_prototyping.main(["--nodes", "10"]) == 0
    text = capsys.readouterr().out
    assert "status optimal" in text and "'smooth'" in text
    assert "trunk_pitch: max violation" in text and "swing_height: max violation" in text


def test_solve_with_compiled_derivatives(compiled_cache, tmp_path, monkeypatch, capsys):
    """``--compile``: the same gait, solved with the per-point derivatives compiled (and cached)."""
    import json

    monkeypatch.setenv("GAITOPT_CACHE", str(compiled_cache))
    out = tmp_path / "a.json"
    assert main(["solve", "--gait", "A", "--speed", "1.0", "--nodes", "6", "--compile", "--out", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["status"] == "optimal" and result["max_violation"] <= 1e-6
    assert all(st["compiled"] for st in result["solver"]["stages"])
    assert len(list(compiled_cache.glob("nodes_*.so"))) >= 1


def test_guess_of_gait_a_is_accepted_for_gait_b():
    """--guess: a gait B result for gait B, and a gait A result (its flat-foot subphase) for gait B."""
    from gaitopt.problem import gait_b
    from gaitopt.provenance import repo_root
    from gaitopt.solve.cli import load_guess

    b = gait_b(1.0)
    for name in ("gait_A_1.00.json", "gait_B_1.00.json"):
        g = load_guess(str(repo_root() / "results" / "hydroid-anthropometric" / name), b)
        assert list(g.trajectory.durations)[0] == "flat"


# --- issue 18, cause 3: the speed is bounded; an option that does not apply is still checked ------------

@pytest.fixture
def no_solve(monkeypatch):
    """Any solve fails the test: what is tested here is decided before the solve."""
    import gaitopt.solve.pipeline as pipeline

    def solve_gait(*args, **kwargs):
        raise AssertionError("the solve started")

    monkeypatch.setattr(pipeline, "solve_gait", solve_gait)


@pytest.mark.parametrize("speed", ["1e20", "1e300", "inf", "-inf", "5.001", "0.0099", "1" + "0" * 400, "1e-300"])
def test_speed_is_bounded(tmp_path, capsys, no_solve, speed):
    """Before: --speed 1e20 asked the first guess for 581 GiB, 1e300 was a traceback."""
    assert main(["solve", f"--speed={speed}", "--out", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err
    from gaitopt.solve.cli import MAX_SPEED, MIN_SPEED

    assert err.count("\n") == 1 and "--speed" in err and f"{MIN_SPEED} to {MAX_SPEED} m/s" in err, err
    assert len(err) < 200 and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("speed", ["0.01", "5.0"])
def test_the_speed_bounds_are_accepted(tmp_path, no_solve, speed):
    with pytest.raises(AssertionError, match="the solve started"):
        main(["solve", "--speed", speed, "--nodes", "4", "--out", str(tmp_path / "r.json")])


def test_an_option_that_does_not_apply_is_still_checked(tmp_path, capsys, no_solve):
    """Before: `--toe-angle-range abc` with gait A was ignored and the result written."""
    assert main(["solve", "--gait", "A", "--speed", "1.0", "--toe-angle-range", "abc",
                 "--out", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--toe-angle-range" in err
    with pytest.raises(AssertionError, match="the solve started"):  # a valid range that does not apply: no error
        main(["solve", "--gait", "A", "--speed", "1.0", "--toe-angle-range", "10:30", "--out", str(tmp_path / "r.json")])
    assert list(tmp_path.iterdir()) == []
