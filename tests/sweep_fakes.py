"""A fake start runner for the tests of the sweep's machinery (store, lock, CLI, workers): no solve, a
plausible result after ``$FAKE_START_S`` seconds (default 0). Points up to 1.5 m/s are "optimal", faster
ones "not_converged". Not a test module: imported by the tests, and by the worker processes of a sweep
run with ``python -c`` (:data:`DRIVER`), which find it on the sys.path that multiprocessing's spawn hands
them."""

import os
import time
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from gaitopt.sweep.tasks import GAIT_VARIANTS, StartResult

TESTS = Path(__file__).resolve().parent
#: ``python -c DRIVER sweep ...``: `gaitopt sweep` with the fake start runner, in the driver and its workers
DRIVER = (f"import sys; sys.path.insert(0, {str(TESTS)!r}); import sweep_fakes; "
          "sys.exit(sweep_fakes.main(sys.argv[1:]))")


@lru_cache(maxsize=None)
def _template(gait: str):
    from gaitopt.provenance import repo_root
    from gaitopt.result import ResultFile

    return ResultFile.load(repo_root() / "results" / "hydroid-anthropometric" / f"gait_{gait}_1.00.json")


def fake_result(sweep_gait: str, speed: float, status: str = "optimal", cost: float = 100.0, step_length: float = 0.3,
                t_toe: float = 0.0, toe_angle: float = 0.0, viol: float = 0.0, iterations: int = 7, nodes: int = 8):
    """A valid :class:`~gaitopt.result.file.ResultFile` with these figures (the committed anthropometric
    result of the gait as its trajectory, times scaled to the phases' durations): no solve."""
    from gaitopt.solve.outcome import Status

    gait, impactless = GAIT_VARIANTS[sweep_gait]
    rf = _template(gait)
    tr, old = rf.trajectory, rf.durations
    t_flat = 0.2 if gait == "B" else 0.3
    t_toe = (t_toe or 0.05) if gait == "B" else 0.0
    t0, split = float(tr.t[0]), float(tr.t[0]) + old["flat"]
    t = np.where(tr.t <= split, t0 + (tr.t - t0) * t_flat / old["flat"],
                 t0 + t_flat + (tr.t - split) * (t_toe / old["toe"] if gait == "B" else 0.0))
    ok = status == "optimal"
    return replace(rf, spec=rf.spec.replace(speed=speed, impactless=impactless), status=Status(status), cost=cost,
                   trajectory=replace(tr, t=t), durations={"flat": t_flat, "toe": t_toe}, step_length=step_length,
                   step_width=0.2, toe_angle_deg=toe_angle, twist_deg=1.0, vertical_impulse_share=0.1,
                   max_violation=viol, failed=() if ok else ("torque",),
                   solver={"return_status": "Solve_Succeeded", "nodes": nodes, "stages": [{"iterations": iterations}]})


def run_start(task) -> StartResult:
    """What gaitopt.sweep.tasks.run_start returns, without a solve."""
    time.sleep(float(os.environ.get("FAKE_START_S", "0")))
    ok = task.speed <= 1.5
    res = fake_result(task.gait, task.speed, "optimal" if ok else "not_converged", 100.0 + 10.0 * task.speed,
                      0.3 * task.speed ** 0.5, viol=0.0 if ok else 0.5, nodes=task.nodes)
    return StartResult(task.start.label, 0.01, res)


def install(monkeypatch) -> None:
    """Make the sweeps of this process use the fake start runner (workers = 1: the starts run here)."""
    import gaitopt.sweep.runner as runner

    monkeypatch.setattr(runner, "run_start", run_start)


def main(argv) -> int:
    import gaitopt.sweep.runner as runner
    from gaitopt.cli import main as cli_main

    runner.run_start = run_start
    return cli_main(argv)
