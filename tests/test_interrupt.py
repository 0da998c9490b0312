"""Interrupts (gaitopt.interrupt): SIGINT or SIGTERM stops a solve at once, from the CLI and from
solve_gait itself, and a plot, writing nothing (issue 10)."""

import re
import signal
import subprocess
import sys
import time

import pytest
from test_plot_figures import synthetic_result, write_result


@pytest.fixture(scope="module")
def limits():
    from gaitopt.robot.model import default_params_path, load_biped

    return load_biped(default_params_path()).limits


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


