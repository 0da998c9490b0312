"""Tests for the gaitopt command-line interface."""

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


def test_model_default_robot():
    args = cli.build_parser().parse_args(["model"])
    assert args.robot == str(repo_root() / "problems" / "hydroid" / "hydroid.toml")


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
