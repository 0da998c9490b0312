"""`gaitopt sweep`'s command line (gaitopt.sweep.cli): every input is checked before anything is created
(issue 18, cause 4). No solve: the start runner is the fake of tests/sweep_fakes.py."""

import contextlib
import signal

import pytest

import sweep_fakes
from gaitopt import cli


@contextlib.contextmanager
def deadline(seconds: int):
    """Fail (TimeoutError) instead of hanging (before: `--speeds 0.1:1e9:1e-9` hung)."""
    def expired(signum, frame):
        raise TimeoutError(f"still running after {seconds} s (hung)")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _files(tmp_path):
    (tmp_path / "bad.toml").write_text("this is [not TOML\n")
    (tmp_path / "bad.json").write_text('{"gait": "A", "speed": ')
    (tmp_path / "fast.json").write_text('{"gait": "A", "speed": 1e300}')
    (tmp_path / "a_file").write_text("not a directory")


#: (arguments, text the one-line message must hold); each probe of the issue, then the other options
BAD = {
    "speeds to inf": (["--speeds", "0.2:inf:0.1"], "--speeds"),
    "speeds inf": (["--speeds", "inf"], "--speeds"),
    "speeds 1e9 by 1e-9": (["--speeds", "0.1:1e9:1e-9"], "--speeds"),
    "11001 speeds": (["--speeds", "0.2:2.4:0.0002"], "more than 1000 speeds"),
    "max-iter 0": (["--max-iter", "0"], "--max-iter"),
    "grade 99": (["--grade", "99"], "--grade"),
    "stop-after 0": (["--stop-after", "0"], "--stop-after"),
    "seed not JSON": (["--seed", "A={tmp}/bad.json"], "--seed"),
    "seed missing": (["--seed", "A={tmp}/none.json"], "--seed file"),
    "seed name with ;": (["--seed", "A={tmp}/a;b.json"], "must not contain ';'"),
    "seed speed 1e300": (["--seed", "A={tmp}/fast.json"], "speed"),
    "scheduler unreachable": (["--scheduler", "tcp://127.0.0.1:9"], "Dask scheduler"),
    "robot not TOML": (["--robot", "{tmp}/bad.toml"], "invalid TOML"),
    "nodes 100000": (["--nodes", "100000"], "--nodes must be 4 to 200"),
    "refine 100": (["--refine", "100"], "--refine must be 0 to 8"),
    "method rk4": (["--method", "rk4"], "--method must be one of"),
    "out onto a file": (["--out", "{tmp}/a_file"], "not a directory"),
    "out in a missing directory": (["--out", "{tmp}/no/such/dir"], "parent directory does not exist"),
    "starts 0": (["--starts", "0"], "--starts"),
    "starts 99": (["--starts", "99"], "--starts must be 1 to 8"),
    "workers 100000": (["--workers", "100000"], "--workers"),
    "tol inf": (["--tol", "inf"], "--tol"),
    "max-trunk-tilt 90": (["--max-trunk-tilt", "90"], "--max-trunk-tilt"),
    "max-trunk-tilt -5": (["--max-trunk-tilt", "-5"], "--max-trunk-tilt"),
    "torque-rate 0": (["--torque-rate", "0"], "--torque-rate"),
    "torque-rate inf": (["--torque-rate", "inf"], "--torque-rate"),
    "torque-rate-between alone": (["--torque-rate-between"], "--torque-rate-between needs --torque-rate"),
    "speeds of 5000 digits": (["--speeds", "1" + "0" * 5000], "--speeds"),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_input_creates_nothing(tmp_path, capsys, monkeypatch, case):
    """Before: tracebacks (OverflowError, FileExistsError), a hang, 11001 points accepted, `--nodes
    100000` accepted, a status=error row for a robot file that is not TOML, and for --max-iter 0,
    --grade 99, --stop-after 0, a bad seed, an unreachable scheduler: exit 2 with the output directory
    left behind."""
    import gaitopt.sweep.runner as runner

    sweep_fakes.install(monkeypatch)
    monkeypatch.setattr(runner, "SCHEDULER_TIMEOUT_S", 1.0, raising=False)  # (before: 10 s, fixed)
    _files(tmp_path)
    args, needle = BAD[case]
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    if "--out" not in args:
        args += ["--out", str(tmp_path / "out")]
    before = sorted(p.name for p in tmp_path.rglob("*"))
    with deadline(30):
        status = cli.main(["sweep", "--gaits", "A", "--speeds", "1.0", "--workers", "1", *args])
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.startswith("gaitopt: error: ") and err.count("\n") == 1 and len(err) < 500, err
    assert needle in err, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing created


def test_the_bounds_themselves_are_accepted(tmp_path, monkeypatch, capsys):
    """The caps are the solve's (nodes 200, refine 8) and the plan's (1000 speeds, 8 starts)."""
    from gaitopt.sweep.store import read_csv

    sweep_fakes.install(monkeypatch)
    out = tmp_path / "out"
    speeds = "1.498:2.497:0.001"  # 1000 speeds; the fake fails above 1.5 m/s: the ascent stops at 1.501
    assert cli.main(["sweep", "--gaits", "A", "--speeds", speeds, "--nodes", "200", "--refine", "8", "--starts", "8",
                     "--stop-after", "1", "--tol", "1", "--workers", "1", "--out", str(out)]) == 0
    rows = read_csv(out / "sweep.csv")
    assert [r["speed"] for r in rows] == ["1.498", "1.499", "1.5", "1.501"] and rows[-1]["status"] == "not_converged"
    assert {r["nodes"] for r in rows} == {"200"}
    # every start there is for gait A alone: cold and the 4 cold first guesses, then continuation too
    assert [r["starts"].count("=") for r in rows] == [5, 6, 6, 6]


def test_spec_options_reach_every_point_only_when_given(tmp_path):
    """--max-trunk-tilt and --torque-rate go into the sweep's options (and so into every point's GaitSpec)
    only when given: a sweep without them keeps the settings it was started with."""
    import argparse

    from gaitopt.sweep.cli import add_parser, config_from_args
    from gaitopt.sweep.tasks import spec_of

    parser = argparse.ArgumentParser()
    add_parser(parser.add_subparsers())
    base = ["sweep", "--gaits", "B", "--speeds", "1.0", "--out", str(tmp_path / "s")]
    plain = config_from_args(parser.parse_args(base))
    assert not {"torque_rate", "max_trunk_tilt", "leg_gap"} & set(plain.options)
    cfg = config_from_args(parser.parse_args([*base, "--torque-rate", "0.02", "--max-trunk-tilt", "15",
                                              "--leg-gap", "0.1"]))
    spec = spec_of("B", 1.0, cfg.options)
    assert (spec.torque_rate, spec.max_trunk_tilt, spec.leg_gap) == (0.02, 15.0, 0.1)
    assert not spec.torque_rate_between and "torque_rate_between" not in cfg.options
    between = config_from_args(parser.parse_args([*base, "--torque-rate", "0.02", "--torque-rate-between"]))
    assert spec_of("B", 1.0, between.options).torque_rate_between
    assert spec.problem().rates.names() == ["torque_rate"]
