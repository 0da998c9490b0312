"""A fake start runner for the tests of the sweep's machinery (store, lock, CLI, workers): no solve, a
plausible result after ``$FAKE_START_S`` seconds (default 0). Points up to 1.5 m/s are "optimal", faster
ones "not_converged". Not a test module: imported by the tests, and by the worker processes of a sweep
run with ``python -c`` (:data:`DRIVER`), which find it on the sys.path that multiprocessing's spawn hands
them."""

import os
import sys
import time
from pathlib import Path

from gaitopt.sweep.tasks import GAIT_VARIANTS

TESTS = Path(__file__).resolve().parent
#: ``python -c DRIVER sweep ...``: `gaitopt sweep` with the fake start runner, in the driver and its workers
DRIVER = (f"import sys; sys.path.insert(0, {str(TESTS)!r}); import sweep_fakes; "
          "sys.exit(sweep_fakes.main(sys.argv[1:]))")


def run_start(task) -> dict:
    """What gaitopt.sweep.tasks.run_start returns, without a solve."""
    time.sleep(float(os.environ.get("FAKE_START_S", "0")))
    ok = task.speed <= 1.5
    res = {"gait": GAIT_VARIANTS[task.gait][0], "speed": task.speed, "status": "optimal" if ok else "not_converged",
           "cost": 100.0 + 10.0 * task.speed, "step_length": 0.3 * task.speed ** 0.5, "step_width": 0.2,
           "durations": {"flat": 0.3}, "toe_angle_deg": 0.0, "twist_deg": 1.0, "vertical_impulse_share": 0.1,
           "max_violation": 0.0 if ok else 0.5, "failed": [] if ok else ["torque"],
           "solver": {"return_status": "Solve_Succeeded", "nodes": task.nodes, "stages": [{"iterations": 7}]},
           "sweep_gait": task.gait}
    return {"start": task.start.label, "result": res, "error": None, "wall_time_s": 0.01}


def install(monkeypatch) -> None:
    """Make the sweeps of this process use the fake start runner (workers = 1: the starts run here)."""
    import gaitopt.sweep.runner as runner

    monkeypatch.setattr(runner, "run_start", run_start)


def main(argv) -> int:
    import gaitopt.sweep.runner as runner
    from gaitopt.cli import main as cli_main

    runner.run_start = run_start
    return cli_main(argv)
