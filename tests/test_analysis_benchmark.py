"""gaitopt.analysis.benchmark: a command timed in a fresh process."""

from gaitopt import __version__
from gaitopt.analysis.benchmark import time_command


def test_a_command_is_timed_with_its_cpu_time_and_last_line():
    c = time_command(["--version"])
    assert c["exit"] == 0 and c["command"] == "gaitopt --version"
    assert __version__ in c["last"]
    assert c["wall_s"] > 0 and c["user_s"] > 0 and c["system_s"] >= 0
    assert c["user_s"] + c["system_s"] < 10 * c["wall_s"] + 1  # a child's CPU, not the test process's


def test_a_failing_command_reports_its_exit_status():
    c = time_command(["solve", "--gait", "A"])
    assert c["exit"] == 2 and "--speed" in c["last"]
