"""`gaitopt solve` rejects bad input with a one-line error, exit code 2, and no file."""

import os
import sys

import pytest
from conftest import tree

from gaitopt.cli import main
from gaitopt.errors import InputError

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
    (["--gait", "A", "--speed", "1.0", "--max-trunk-tilt", "90"], "max trunk tilt"),
    (["--gait", "B", "--speed", "1.0", "--max-trunk-tilt", "0"], "max trunk tilt"),
    (["--gait", "A", "--speed", "1.0", "--max-trunk-tilt", "inf"], "--max-trunk-tilt"),
    (["--gait", "A", "--speed", "1.0", "--torque-rate", "0"], "torque rate"),
    (["--gait", "B", "--speed", "1.0", "--torque-rate", "2"], "torque rate"),
    (["--gait", "A", "--speed", "1.0", "--torque-rate", "nan"], "--torque-rate"),
    (["--gait", "A", "--speed", "1.0", "--torque-rate-between"], "needs a torque rate"),
    (["--gait", "A", "--speed", "1.0", "--torque-rate", "0.01", "--torque-rate-between", "--method", "spline"],
     "needs --method dt"),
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
    assert main(["solve", "--gait", "A", "--speed", "1.0", "--nodes", "6", "--starts", "1", "--compile", "--out", str(out)]) == 0
    result = json.loads(out.read_text())
    assert result["status"] == "optimal" and result["max_violation"] <= 1e-6
    assert all(st["compiled"] for st in result["solver"]["stages"])
    assert len(list(compiled_cache.glob("nodes_*.so"))) >= 1


def test_compile_flags_and_their_default(monkeypatch, tmp_path, capsys):
    """Neither flag: AUTO (a cached library, else one built in the background), resolved to False where it
    cannot compile (GAITOPT_COMPILE=0, as in this suite); --compile waits, --no-compile never; not both."""
    from gaitopt.cli import build_parser
    from gaitopt.transcription.compiled import AUTO, compile_mode

    parse = build_parser().parse_args
    base = ["solve", "--speed", "1.0"]
    assert parse(base).compile == AUTO
    assert parse(base + ["--compile"]).compile is True and parse(base + ["--no-compile"]).compile is False
    monkeypatch.setenv("GAITOPT_CACHE", str(tmp_path))
    monkeypatch.setenv("GAITOPT_COMPILE", "0")
    assert compile_mode(parse(base)) is False
    monkeypatch.setenv("GAITOPT_COMPILE", "1")
    assert compile_mode(parse(base)) == AUTO
    assert compile_mode(parse(["sweep", "--gaits", "A", "--speeds", "1.0", "--no-compile"])) is False
    with pytest.raises(SystemExit) as e:
        parse(base + ["--compile", "--no-compile"])
    assert e.value.code == 2 and "not allowed with argument" in capsys.readouterr().err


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


@pytest.mark.parametrize("out, needle", [
    ("", "empty"),
    ("  ", "empty"),
    ("results/", "directory"),
    ("x\0y.json", "NUL"),
    ("/dev/null", "not a regular file"),
    ("a" * 300 + ".json", "longer than"),
])
def test_invalid_out_is_bad_input_before_the_solve(tmp_path, capsys, monkeypatch, no_solve, out, needle, one_line_error):
    """Before: ``--out ""`` solved and overwrote results/gait_A_1.00.json (the default)."""
    import gaitopt.solve.cli as solve_cli

    default = tmp_path / "default.json"
    monkeypatch.setattr(solve_cli, "default_out", lambda *a: default)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "results").mkdir()
    assert main(["solve", "--speed", "1.0", "--nodes", "6", "--out", out]) == 2
    assert needle in one_line_error()
    assert tree(tmp_path) == ["results"]


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_unwritable_out_fails_before_the_solve(capsys, no_solve, one_line_error):
    """Before: /proc passed os.access, the solve ran 23 s, then writing failed."""
    assert main(["solve", "--speed", "1.0", "--out", "/proc/x.json"]) == 2
    err = one_line_error()
    assert "cannot create a file in /proc" in err


def test_cache_that_is_a_file_is_bad_input(tmp_path, capsys, monkeypatch, no_solve, one_line_error):
    """Before: a FileExistsError traceback from the first compilation."""
    import casadi as ca

    from gaitopt.transcription.compiled import compile_functions

    cache = tmp_path / "cache"
    cache.write_text("not a directory")
    x = ca.SX.sym("x")
    with pytest.raises(InputError, match="not a directory") as err:
        compile_functions([ca.Function("sq", [x], [x * x])], cache=cache)
    assert "GAITOPT_CACHE" in str(err.value) and "\n" not in str(err.value)
    monkeypatch.setenv("GAITOPT_CACHE", str(cache))
    assert main(["solve", "--speed", "1.0", "--compile", "--out", str(tmp_path / "r.json")]) == 2
    assert str(cache) in one_line_error()
    assert tree(tmp_path) == ["cache"]


def test_nodes_bound(tmp_path, capsys, no_solve, one_line_error):
    """Before: --nodes 100000 was accepted and grew to gigabytes."""
    out = tmp_path / "r.json"
    assert main(["solve", "--speed", "1.0", "--nodes", "100000", "--out", str(out)]) == 2
    from gaitopt.solve.cli import MAX_NODES

    assert f"--nodes must be 4 to {MAX_NODES}" in one_line_error()
    with pytest.raises(AssertionError, match="the solve started"):  # the bound itself is accepted
        main(["solve", "--speed", "1.0", "--nodes", str(MAX_NODES), "--out", str(out)])
    assert list(tmp_path.iterdir()) == []
