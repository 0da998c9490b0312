"""Tests for the gaitopt command-line interface."""

import contextlib
import os
import signal
import subprocess
import sys
import types

import pytest

import gaitopt
from gaitopt import cli
from gaitopt.errors import InputError, SolveError
from gaitopt.provenance import repo_root


def test_unknown_subcommand_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["no-such-command"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_missing_subcommand_exits_2():
    with pytest.raises(SystemExit) as exc:
        cli.main([])
    assert exc.value.code == 2


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"gaitopt {gaitopt.__version__}"


def test_model_default_robot(tmp_path, monkeypatch, capsys):
    """``gaitopt model`` shows the default robot of every command, ``$GAITOPT_ROBOT`` if set (before: the
    calibrated Hydroid, whatever the variable), else the calibrated Hydroid."""
    from gaitopt.robot.model import ROBOT_ENV
    from gaitopt.robot.params import load_params
    from gaitopt.robot.urdf import generate_urdf

    src = repo_root() / "problems" / "hydroid-anthropometric" / "hydroid-anthropometric.toml"
    probe = tmp_path / "probe.toml"
    probe.write_text(src.read_text().replace('name = "hydroid-anthropometric"', 'name = "probe-robot"'))
    probe.with_suffix(".urdf").write_text(generate_urdf(load_params(probe)))
    monkeypatch.setenv(ROBOT_ENV, str(probe))
    assert cli.main(["model"]) == 0
    assert capsys.readouterr().out.startswith("Robot 'probe-robot'")
    monkeypatch.delenv(ROBOT_ENV)
    assert cli.main(["model"]) == 0
    assert capsys.readouterr().out.startswith("Robot 'hydroid'")


@pytest.fixture
def fake_command(monkeypatch):
    """Register a subcommand ``boom KIND`` raising the requested error."""
    def handler(args):
        if args.kind == "input":
            raise InputError("bad input\nsecond line")
        if args.kind == "solve":
            raise SolveError("did not converge", problem="p", report={"status": -1})
        return 3

    def add_parser(subparsers):
        p = subparsers.add_parser("boom")
        p.add_argument("kind")
        p.set_defaults(handler=handler)

    mod = types.ModuleType("fake_gaitopt_cmd")
    mod.add_parser = add_parser
    monkeypatch.setitem(sys.modules, "fake_gaitopt_cmd", mod)
    monkeypatch.setattr(cli, "SUBCOMMANDS", [*cli.SUBCOMMANDS, "fake_gaitopt_cmd"])


def test_error_mapping(fake_command, capsys):
    assert cli.main(["boom", "input"]) == 2
    assert capsys.readouterr().err == "gaitopt: error: bad input second line\n"
    assert cli.main(["boom", "solve"]) == 1
    assert capsys.readouterr().err == "gaitopt: error: did not converge\n"
    assert cli.main(["boom", "ok"]) == 3


def test_solve_error_attributes():
    e = SolveError("x", problem="walk", report={"iters": 3})
    assert (e.problem, e.report, str(e)) == ("walk", {"iters": 3}, "x")
    assert SolveError("y").report == {} and SolveError("y").problem is None


def test_model_missing_robot_returns_2(capsys):
    pytest.importorskip("gaitopt.robot.summary")
    assert cli.main(["model", "--robot", "/nonexistent.toml"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt: error: ") and err.count("\n") == 1
    assert "/nonexistent.toml" in err


def test_python_dash_m_and_light_imports():
    r = subprocess.run([sys.executable, "-m", "gaitopt", "--version"],
                       capture_output=True, text=True)
    assert r.returncode == 0 and gaitopt.__version__ in r.stdout
    r = subprocess.run([sys.executable, "-m", "gaitopt", "bogus"], capture_output=True, text=True)
    assert r.returncode == 2
    code = ("import sys, gaitopt, gaitopt.cli; gaitopt.cli.build_parser(); "
            "heavy = {'casadi', 'pinocchio'} & set(sys.modules); assert not heavy, heavy")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


# --- issue 18, cause 3: FIFOs, closed pipes ---------------------------------------------------------

@contextlib.contextmanager
def deadline(seconds: int):
    """Fail (TimeoutError) instead of hanging: a blocked open() of a FIFO is interrupted by SIGALRM."""
    def expired(signum, frame):
        raise TimeoutError(f"still running after {seconds} s (hung)")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _fifo_cases(tmp_path):
    """Command lines where one input file is a FIFO (with no writer: opening it to read would block)."""
    from gaitopt.robot.model import default_params_path

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    robot = tmp_path / "x.toml"  # a valid parameter file whose URDF is a FIFO
    robot.write_text(default_params_path().read_text())
    os.mkfifo(tmp_path / "x.urdf")
    out = str(tmp_path / "out")
    return {
        "model --robot FIFO": ["model", "--robot", str(fifo)],
        "model, URDF a FIFO": ["model", "--robot", str(robot)],
        "solve --robot FIFO": ["solve", "--robot", str(fifo), "--speed", "1.0", "--out", out + ".json"],
        "solve, URDF a FIFO": ["solve", "--robot", str(robot), "--speed", "1.0", "--out", out + ".json"],
        "solve --guess FIFO": ["solve", "--guess", str(fifo), "--speed", "1.0", "--out", out + ".json"],
        "plot FIFO": ["plot", str(fifo), "--out", out],
        "animate FIFO": ["animate", str(fifo), "--out", out + ".gif"],
        "sweep --robot FIFO": ["sweep", "--robot", str(fifo), "--gaits", "A", "--out", out],
        "sweep, URDF a FIFO": ["sweep", "--robot", str(robot), "--gaits", "A", "--out", out],
        "sweep --seed A=FIFO": ["sweep", "--seed", f"A={fifo}", "--gaits", "A", "--out", out],
        "report FIFO": ["report", str(fifo), "--out", out + ".md"],
        "plot-sweep FIFO": ["plot-sweep", str(fifo), "--out", str(tmp_path)],
    }


FIFO_CASES = ["model --robot FIFO", "model, URDF a FIFO", "solve --robot FIFO", "solve, URDF a FIFO",
              "solve --guess FIFO", "plot FIFO", "animate FIFO", "sweep --robot FIFO", "sweep, URDF a FIFO",
              "sweep --seed A=FIFO", "report FIFO", "plot-sweep FIFO"]


@pytest.mark.parametrize("case", FIFO_CASES)
def test_a_fifo_is_refused_without_hanging(tmp_path, capsys, monkeypatch, case):
    """Before: `solve --robot robot.fifo` and `model --robot x.toml` with x.urdf a FIFO hung (others said
    "not found"). Every input file that is not a regular file is refused before it is opened."""
    import gaitopt.solve.pipeline as pipeline

    monkeypatch.setattr(pipeline, "solve_gait", lambda *a, **k: pytest.fail("the solve started"))
    cases = _fifo_cases(tmp_path)
    assert sorted(cases) == sorted(FIFO_CASES)
    argv = cases[case]
    before = sorted(p.name for p in tmp_path.iterdir())
    with deadline(30):
        assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitopt: error: ") and err.count("\n") == 1, err
    assert "FIFO" in err and "not a regular file" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing created


#: `gaitopt solve` whose solve prints a stage line (as each NLP stage does) into a closed stdout
SOLVE_INTO_CLOSED_STDOUT = """
import sys, types
import gaitopt.solve.pipeline as pipeline

def solve_gait(problem, pipeline=None, guess=None, context=None):
    from gaitopt.solve.outcome import StartKind
    from gaitopt.transcription.methods import MethodSpec

    result = types.SimpleNamespace(status="optimal", iterations=3, wall_time=0.2, cost=1.0)
    stage = types.SimpleNamespace(gait="A", method=MethodSpec("dt", 4), start=StartKind.FIRST_GUESS, nodes=4,
                                  warm=False, build_time=0.1, result=result, elastic_scale=1.0)
    for _ in range(100):
        print("stage line", flush=True)  # what a stage prints, into the closed stdout
        context.progress(stage)
    raise SystemExit(99)  # never: the closed stdout stops the command at the first stage line

pipeline.solve_gait = solve_gait
from gaitopt.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _with_closed_stdout(argv: list[str]) -> subprocess.CompletedProcess:
    """Run ``python argv`` with a stdout whose reader has gone (``... | true``: the pipe's read end closed)."""
    r, w = os.pipe()
    os.close(r)
    try:
        return subprocess.run([sys.executable, *argv], stdout=w, stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(w)


@pytest.mark.parametrize("command", ["model", "--help", "report", "solve"])
def test_a_closed_stdout_ends_quietly(tmp_path, command):
    """Before: `gaitopt model | true` ended in a BrokenPipeError traceback (exit 1), and so did `report`
    and the solve's stage lines. As any Unix tool: exit 141 (128 + SIGPIPE) or 0, nothing on stderr."""
    from gaitopt.robot.model import default_params_path

    if command == "model":
        argv = ["-m", "gaitopt", "model", "--robot", str(default_params_path())]
    elif command == "--help":
        argv = ["-m", "gaitopt", "solve", "--help"]
    elif command == "report":
        from test_sweep_store import synthetic

        argv = ["-m", "gaitopt", "report", str(synthetic(tmp_path)), "--out", str(tmp_path / "REPORT.md")]
    else:
        argv = ["-c", SOLVE_INTO_CLOSED_STDOUT, "solve", "--speed", "1.0", "--nodes", "4", "--out", str(tmp_path / "r.json")]
    done = _with_closed_stdout(argv)
    assert done.returncode in (0, 141) and done.stderr == "", (done.returncode, done.stderr[-2000:])
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize("argv, needle", [
    (["solve", "--gait", "A"], "--speed"),
    (["solve", "--speed", "1.0", "--clearance", "abc"], "--clearance"),
    (["solve", "--speed", "1.0", "--max-step-width", "w"], "--max-step-width"),
    (["solve", "--speed", "1.0", "--bogus"], "--bogus"),
    (["plot"], "PATH"),
    (["model", "--robot"], "--robot"),
    (["no-such-command"], "invalid choice"),
])
def test_usage_errors_are_one_line(capsys, argv, needle, no_solve, one_line_error):
    """Before: five lines of usage. (argparse's errors raise SystemExit(2); the options parsed by gaitopt
    itself return 2.)"""
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    assert needle in one_line_error()


def test_usage_errors_of_any_registered_subcommand_are_one_line(capsys, monkeypatch, one_line_error):
    import types

    def add_parser(subparsers):
        p = subparsers.add_parser("later")
        p.add_argument("--count", type=int, required=True)
        p.set_defaults(handler=lambda args: 0)

    mod = types.ModuleType("fake_later_cmd")
    mod.add_parser = add_parser
    monkeypatch.setitem(sys.modules, "fake_later_cmd", mod)
    monkeypatch.setattr(cli, "SUBCOMMANDS", [*cli.SUBCOMMANDS, "fake_later_cmd"])
    for argv in (["later"], ["later", "--count", "x"]):
        with pytest.raises(SystemExit) as exc:
            cli.main(argv)
        assert exc.value.code == 2
        assert "--count" in one_line_error()
