"""Issue 10: interrupts, non-finite data, output paths, bounds, stale temporary files, usage errors.

Each test reproduces one of the issue's items (it failed on the code before the fix) and checks the
contract: a one-line error, the documented exit status, and no file (nor temporary file) left behind.
The property-based test of the parameter loader is tests/test_params_property.py.
"""

import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from gaitopt import cli, io
from gaitopt.errors import InputError

from test_plot_figures import synthetic_result, write_result


@pytest.fixture
def no_solve(monkeypatch):
    """Make any solve fail loudly: the tests below must be decided before the solve starts."""
    import gaitopt.solve.pipeline as pipeline

    def solve_gait(*args, **kwargs):
        raise AssertionError("the solve started")

    monkeypatch.setattr(pipeline, "solve_gait", solve_gait)


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("gaitopt: error: ") and err.count("\n") == 1, err
    return err


def _tree(d):
    return sorted(p.name for p in d.rglob("*"))


# --- 1. interrupts ---------------------------------------------------------------------------------

ITERATION = re.compile(r"^\s*10r?\s+[-+]?\d\.\d+e[-+]\d+")  #: Ipopt's log line of iteration 10


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_mid_solve_stops_at_once_and_writes_nothing(tmp_path, sig, status):
    """Before: CasADi swallowed the KeyboardInterrupt, dt restarted cold, the command exited 0 and wrote."""
    out = tmp_path / "r.json"
    p = subprocess.Popen([sys.executable, "-m", "gaitopt", "solve", "--speed", "1.0", "--nodes", "4",
                          "--verbose", "--out", str(out)], cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in p.stdout:  # wait until Ipopt is iterating (the spline stage)
            if ITERATION.match(line):
                break
        else:
            pytest.fail("the solve ended before Ipopt's 10th iteration")
        p.send_signal(sig)
        t0 = time.perf_counter()
        _, err = p.communicate(timeout=120)
        waited = time.perf_counter() - t0
    finally:
        p.kill()
        p.wait()
    assert p.returncode == status, err
    assert err.strip().splitlines()[-1] == f"gaitopt: interrupted by {signal.Signals(sig).name}"
    assert "Traceback" not in err
    assert waited < 10.0, waited  # at once: the rest of the pipeline (dt, verification) did not run
    assert list(tmp_path.iterdir()) == []  # no result, no temporary file


SOLVE_IN_LIBRARY = """
import sys
from gaitopt.interrupt import Interrupted, handle_signals
from gaitopt.problem import gait_a
from gaitopt.solve.pipeline import Schedule, solve_gait
from gaitopt.solve.stage import SolveContext

with handle_signals():  # as gaitopt.cli.main does for every subcommand (gaitopt sweep too)
    try:  # no progress callback
        solve_gait(gait_a(1.0), Schedule(nodes=4, starts=1), context=SolveContext(ipopt_options={"ipopt.print_level": 5}))
    except Interrupted as e:
        print("raised", e.exit_status, flush=True)
        sys.exit(e.exit_status)
print("not interrupted", flush=True)
"""


def test_signal_mid_solve_raises_from_solve_gait_itself(tmp_path):
    """Every caller of solve_gait (a sweep, a script) is stopped, not only ``gaitopt solve``."""
    p = subprocess.Popen([sys.executable, "-c", SOLVE_IN_LIBRARY], cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in p.stdout:
            if ITERATION.match(line):
                break
        else:
            pytest.fail("the solve ended before Ipopt's 10th iteration")
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
    finally:
        p.kill()
        p.wait()
    assert p.returncode == 130 and out.strip().splitlines()[-1] == "raised 130", (out[-300:], err[-500:])


INTERRUPT_PLOT = """
import os, signal, sys
from gaitopt import cli
from gaitopt.plot import cli as plot_cli, forces

def interrupted(*args):
    os.kill(os.getpid(), signal.{sig})
    return forces.plot_forces(*args)

# the cheap figures, then one during which the signal arrives
plot_cli.FIGURES = {{k: plot_cli.FIGURES[k] for k in ("grf", "zmp")}}
plot_cli.FIGURES["torques"] = ("__main__", "interrupted")
sys.exit(cli.main(["plot", sys.argv[1], "--out", sys.argv[2]]))
"""


@pytest.mark.parametrize("sig, status", [("SIGINT", 130), ("SIGTERM", 143)])
def test_signal_while_plotting_leaves_no_figure(tmp_path, limits, sig, status):
    """Before: SIGINT was a KeyboardInterrupt traceback (exit 1) after 2 figures, SIGTERM a kill."""
    path = write_result(tmp_path / "r.json", synthetic_result(limits, n=9))
    out = tmp_path / "figs"
    r = subprocess.run([sys.executable, "-c", INTERRUPT_PLOT.format(sig=sig), str(path), str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == status, r.stderr
    assert r.stderr.strip().splitlines() == [f"gaitopt: interrupted by {sig}"]
    assert not out.exists()  # created by the command, removed with its (temporary) figures


# --- 2. non-finite data, figures all or none -------------------------------------------------------

@pytest.fixture(scope="module")
def limits():
    from gaitopt.robot.model import default_params_path, load_biped

    return load_biped(default_params_path()).limits


@pytest.mark.parametrize("key, index, value, shown", [
    ("tau", (3, 7), np.inf, "inf"),
    ("q", (0, 2), np.nan, "nan"),
    ("zmp", (4, 1), np.inf, "inf"),  # NaN is allowed there: the ZMP of a vanishing vertical force
    ("ground_wrench", (2, 5), -np.inf, "-inf"),
    ("t", (6,), np.nan, None),
    ("tau", (1, 1), 1e300, "1e+300"),
])
def test_non_finite_arrays_are_bad_input(tmp_path, capsys, limits, key, index, value, shown):
    """Before: inf in tau was a 24-line traceback after 6 of 10 figures; NaN was drawn, exit 0."""
    doc = synthetic_result(limits, n=9)
    doc["trajectory"][key][index] = value
    path = write_result(tmp_path / "r.json", doc)
    out = tmp_path / "figs"
    assert cli.main(["plot", str(path), "--out", str(out)]) == 2
    err = _one_line_error(capsys)
    assert f"trajectory.{key}" in err
    if shown is not None:
        assert f"[{', '.join(map(str, index))}]" in err and shown in err
    assert not out.exists()


def _failing_figures(monkeypatch, kind):
    """The two cheap figures, then ``kind`` failing as it is drawn."""
    from gaitopt.plot import cli as plot_cli

    def broken(res, model):
        raise InputError(f"figure {kind} cannot be drawn")

    figures = {k: plot_cli.FIGURES[k] for k in ("grf", "zmp")}
    figures[kind] = ("test_hardening", "_broken")
    monkeypatch.setattr(plot_cli, "FIGURES", figures)
    monkeypatch.setattr(sys.modules[__name__], "_broken", broken, raising=False)


def test_figures_are_written_all_or_none(tmp_path, capsys, limits, monkeypatch):
    """A failure while drawing the 3rd figure leaves none of the new figures, no temporary file, and
    the figures of an earlier plot untouched. Before: the first 2 figures were written."""
    from gaitopt.plot import cli as plot_cli

    path = write_result(tmp_path / "r.json", synthetic_result(limits, n=9))
    out = tmp_path / "figs"
    out.mkdir()
    old = out / "r_grf.png"
    old.write_bytes(b"earlier figure")
    _failing_figures(monkeypatch, "torques")
    assert cli.main(["plot", str(path), "--out", str(out)]) == 2
    assert "figure torques" in _one_line_error(capsys)
    assert _tree(out) == ["r_grf.png"] and old.read_bytes() == b"earlier figure"


def test_plot_into_new_directory_removes_it_on_failure(tmp_path, capsys, limits, monkeypatch):
    path = write_result(tmp_path / "r.json", synthetic_result(limits, n=9))
    _failing_figures(monkeypatch, "angles")
    assert cli.main(["plot", str(path), "--out", str(tmp_path / "a" / "b")]) == 2
    _one_line_error(capsys)
    assert _tree(tmp_path) == ["r.json"]


def test_plot_out_empty_is_bad_input(tmp_path, capsys, limits, monkeypatch):
    """Like ``solve --out ""``: before, the figures went to the current directory."""
    path = write_result(tmp_path / "r.json", synthetic_result(limits, n=9))
    monkeypatch.chdir(tmp_path)
    assert cli.main(["plot", str(path), "--out", ""]) == 2
    assert "empty" in _one_line_error(capsys)
    assert _tree(tmp_path) == ["r.json"]


# --- 3., 4. output paths ---------------------------------------------------------------------------

@pytest.mark.parametrize("out, needle", [
    ("", "empty"),
    ("  ", "empty"),
    ("results/", "directory"),
    ("x\0y.json", "NUL"),
    ("/dev/null", "not a regular file"),
    ("a" * 300 + ".json", "longer than"),
])
def test_invalid_out_is_bad_input_before_the_solve(tmp_path, capsys, monkeypatch, no_solve, out, needle):
    """Before: ``--out ""`` solved and overwrote results/gait_A_1.00.json (the default)."""
    import gaitopt.solve.cli as solve_cli

    default = tmp_path / "default.json"
    monkeypatch.setattr(solve_cli, "default_out", lambda *a: default)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "results").mkdir()
    assert cli.main(["solve", "--speed", "1.0", "--nodes", "6", "--out", out]) == 2
    assert needle in _one_line_error(capsys)
    assert _tree(tmp_path) == ["results"]


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_unwritable_out_fails_before_the_solve(capsys, no_solve):
    """Before: /proc passed os.access, the solve ran 23 s, then writing failed."""
    assert cli.main(["solve", "--speed", "1.0", "--out", "/proc/x.json"]) == 2
    err = _one_line_error(capsys)
    assert "cannot create a file in /proc" in err


def test_prove_writable_leaves_nothing(tmp_path):
    assert io.prove_writable(tmp_path / "r.json") == tmp_path / "r.json"
    assert list(tmp_path.iterdir()) == []


# --- 5. parameter files: not UTF-8, physical ranges -------------------------------------------------

def _params_copy(tmp_path, old=None, new=None):
    from gaitopt.robot.model import default_params_path

    text = default_params_path().read_text(encoding="utf-8")
    if old is not None:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = tmp_path / "robot.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_non_utf8_parameter_file_is_bad_input(tmp_path, capsys):
    """Before: a UnicodeDecodeError traceback (exit 1) from load_params and from ``gaitopt model``."""
    from gaitopt.robot.params import load_params

    path = _params_copy(tmp_path)
    path.write_bytes(path.read_bytes().replace("Winter".encode(), "W\xe9nter".encode("latin-1"), 1))
    with pytest.raises(InputError, match="not a UTF-8 text file") as err:
        load_params(path)
    assert "\n" not in str(err.value)
    assert cli.main(["model", "--robot", str(path)]) == 2
    assert "not a UTF-8 text file" in _one_line_error(capsys)


@pytest.mark.parametrize("old, new, needle", [
    ("com_fraction = { value = 0.626,", "com_fraction = { value = 5.0,", "bodies.trunk.com_fraction"),
    ("com_fraction = { value = 0.626,", "com_fraction = { value = -0.1,", "bodies.trunk.com_fraction"),
    ("gyration_transverse = { value = 0.323,", "gyration_transverse = { value = 3.23,",
     "bodies.thigh.gyration_transverse"),
    ("ankle_to_heel = { value = 0.045,", "ankle_to_heel = { value = 0.2,", "foot.ankle_to_heel"),
    ('lower = { value = -0.10, unit = "rad", source = "assumed: +-5.7 deg; the paper',
     'lower = { value = -10.0, unit = "rad", source = "assumed: +-5.7 deg; the paper', "joints.ankle_twist.lower"),
    ("[joints.ankle_twist]\naxis = \"z\"", "[joints.ankle_twist]\naxis = [\"z\"]", "joints.ankle_twist.axis"),
    ("total_mass = { value = 40.75,", "total_mass = { value = 1" + "0" * 400 + ",", "robot.total_mass"),
    ('name = "hydroid-anthropometric"', 'name = "<hydroid>"', "robot.name"),
])
def test_physical_ranges_and_types(tmp_path, old, new, needle):
    """Before: a com_fraction of 5.0 was accepted; an axis of ["z"] and an integer beyond the float
    range were TypeError and OverflowError tracebacks; a "<" in the name broke the URDF."""
    from gaitopt.robot.params import load_params

    with pytest.raises(InputError) as err:
        load_params(_params_copy(tmp_path, old, new))
    msg = str(err.value)
    assert needle in msg and "\n" not in msg and len(msg) < 300, msg


# --- 6. GAITOPT_CACHE is a file ---------------------------------------------------------------------

def test_cache_that_is_a_file_is_bad_input(tmp_path, capsys, monkeypatch, no_solve):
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
    assert cli.main(["solve", "--speed", "1.0", "--compile", "--out", str(tmp_path / "r.json")]) == 2
    assert str(cache) in _one_line_error(capsys)
    assert _tree(tmp_path) == ["cache"]


# --- 7. --nodes is bounded --------------------------------------------------------------------------

def test_nodes_bound(tmp_path, capsys, no_solve):
    """Before: --nodes 100000 was accepted and grew to gigabytes."""
    out = tmp_path / "r.json"
    assert cli.main(["solve", "--speed", "1.0", "--nodes", "100000", "--out", str(out)]) == 2
    from gaitopt.solve.cli import MAX_NODES

    assert f"--nodes must be 4 to {MAX_NODES}" in _one_line_error(capsys)
    with pytest.raises(AssertionError, match="the solve started"):  # the bound itself is accepted
        cli.main(["solve", "--speed", "1.0", "--nodes", str(MAX_NODES), "--out", str(out)])
    assert list(tmp_path.iterdir()) == []


# --- 8. stale temporary files -----------------------------------------------------------------------

KILLED_WRITE = """
import os, signal, sys
from gaitopt import io
os.replace = lambda *a: os.kill(os.getpid(), signal.SIGKILL)  # killed between the temp file and the rename
io.atomic_write_text(sys.argv[1], "new")
"""


def test_temp_file_of_a_killed_write_is_cleaned(tmp_path):
    target = tmp_path / "r.json"
    target.write_text("old")
    r = subprocess.run([sys.executable, "-c", KILLED_WRITE, str(target)], capture_output=True, text=True)
    assert r.returncode == -signal.SIGKILL
    left = [p.name for p in tmp_path.iterdir() if p.name != "r.json"]
    assert len(left) == 1 and left[0].startswith(".r.json.") and left[0].endswith(".tmp")  # reproduced
    assert target.read_text() == "old"
    io.atomic_write_text(target, "newer")  # the next write into the directory removes it
    assert _tree(tmp_path) == ["r.json"] and target.read_text() == "newer"


def test_live_and_foreign_files_are_kept(tmp_path):
    """A temporary file of a running writer (this process) and unrelated dot files stay; one of a
    dead writer, or of the old naming scheme older than an hour, goes."""
    live = tmp_path / f".a.json.{os.getpid()}.abcd1234.tmp"
    dead_pid = 2 ** 22 + 12345  # above the default pid_max: no such process
    dead = tmp_path / f".b.json.{dead_pid}.abcd1234.tmp"
    legacy_old = tmp_path / ".c.json.k2j4h5g6.tmp"
    legacy_new = tmp_path / ".d.json.k2j4h5g6.tmp"
    other = [tmp_path / ".gitkeep", tmp_path / ".notes.tmp", tmp_path / "e.tmp"]
    for p in (live, dead, legacy_old, legacy_new, *other):
        p.write_text("x")
    hour_ago = time.time() - 3700
    os.utime(legacy_old, (hour_ago, hour_ago))
    assert sorted(io.clean_stale(tmp_path)) == sorted([dead, legacy_old])
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in (live, legacy_new, *other))


def test_failed_write_removes_its_temp_file(tmp_path, monkeypatch):
    def fail(*a):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError):
        io.atomic_write_json(tmp_path / "r.json", {"a": 1})
    assert list(tmp_path.iterdir()) == []


# --- 9. usage errors: one line, naming the flag, for every subcommand ----------------------------

@pytest.mark.parametrize("argv, needle", [
    (["solve", "--gait", "A"], "--speed"),
    (["solve", "--speed", "1.0", "--clearance", "abc"], "--clearance"),
    (["solve", "--speed", "1.0", "--max-step-width", "w"], "--max-step-width"),
    (["solve", "--speed", "1.0", "--bogus"], "--bogus"),
    (["plot"], "PATH"),
    (["model", "--robot"], "--robot"),
    (["no-such-command"], "invalid choice"),
])
def test_usage_errors_are_one_line(capsys, argv, needle, no_solve):
    """Before: five lines of usage. (argparse's errors raise SystemExit(2); the options parsed by gaitopt
    itself return 2.)"""
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    assert needle in _one_line_error(capsys)


def test_usage_errors_of_any_registered_subcommand_are_one_line(capsys, monkeypatch):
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
        assert "--count" in _one_line_error(capsys)
