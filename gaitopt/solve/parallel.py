"""A multi-start's branches in worker processes, so that both cores work (CasADi holds Python's GIL while
Ipopt runs: threads would not overlap).

A worker cannot receive the problem itself (its CasADi Functions and Pinocchio models, and a user's
lambdas, do not pickle), so it receives the problem's :class:`~gaitopt.problem.spec.GaitSpec` and
robot file and rebuilds it (once per worker: models and NLPs are cached there), the branch (a frozen
step), and the previous optimum as its method spec, NLP values and history, or a warm start read from
a file as it is (its samples, :func:`~gaitopt.solve.warm.travels`). It sends back the branch's
history, method, values and verification report; the parent rebuilds the trajectory from the values
on its own problem, exactly. Only problems built from a spec alone run in parallel
(:func:`portable`): a problem with a user's terms runs serially.

Workers ignore SIGINT (the parent stops them), end when their parent dies (a watchdog thread polls the
parent's pid), and are stopped when the context closes.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

from gaitopt.solve.outcome import Outcome

if TYPE_CHECKING:
    from gaitopt.transcription.methods import MethodSpec
    from gaitopt.verify.report import VerificationReport


@dataclass
class Parcel:
    """An optimum in transit: method spec, NLP values, history and (for a result) its report."""

    method: "MethodSpec"
    values: dict
    stages: list
    report: "VerificationReport | None" = None
    spec: object = None  #: the GaitSpec of the outcome's problem (another gait's, for a gait B branch)
    warm: object = None  #: a WarmStart that travels as it is (read from a file), in place of the rest


def portable(problem) -> bool:
    """The problem can be rebuilt from its spec and robot file in a worker (no user terms)."""
    return not getattr(problem, "custom", False) and getattr(problem.biped, "source", None) is not None


def can_travel(previous) -> bool:
    """``previous`` can be sent to a worker: None, an Outcome, or a warm start read from a file."""
    from gaitopt.solve.warm import travels

    return previous is None or isinstance(previous, Outcome) or travels(previous)


def pack(outcome) -> Parcel | None:
    """An Outcome, a warm start that travels (:func:`can_travel`) or None, as a Parcel."""
    if outcome is None:
        return None
    if not isinstance(outcome, Outcome):
        if not can_travel(outcome):
            raise TypeError("only an Outcome, a warm start read from a file, or no previous travels to a worker")
        return Parcel(None, dict(outcome.values), list(outcome.stages), warm=outcome)
    return Parcel(outcome.method, outcome.values, list(outcome.stages), outcome.report, outcome.problem.spec)


def unpack(parcel: Parcel | None, problem):
    """The parcel as an Outcome of ``problem``, or of the problem of its own spec on ``problem``'s robot
    (another gait's optimum as a gait's start); its trajectory rebuilt from the values by its method."""
    if parcel is None:
        return None
    if parcel.warm is not None:
        return parcel.warm
    if parcel.spec is not None and parcel.spec != problem.spec:
        problem = parcel.spec.problem(problem.biped, problem.dyn)
    traj = parcel.method.build().trajectory(problem, parcel.values)
    return Outcome(problem, parcel.method, list(parcel.stages), traj, parcel.report, parcel.values)


_MODELS: dict = {}  # per worker: robot path -> (biped, dyn), so that the NLP cache serves every spec
_CONTEXT = None  # per worker: SolveContext with an NLP cache


def _worker_init(parent: int) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watchdog():  # the parent died (kill -9): nothing will collect this worker's work
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(0.5)

    threading.Thread(target=watchdog, daemon=True).start()


def _run_branch(robot: str, spec, branch, previous: Parcel | None, ipopt: dict, verify_factor: int,
                compile: bool, dual_warm: bool = False) -> Parcel:
    global _CONTEXT
    from gaitopt.dynamics.symbolic import BipedDynamics
    from gaitopt.robot.model import load_biped
    from gaitopt.solve.reuse import NLPCache
    from gaitopt.solve.stage import SolveContext

    if robot not in _MODELS:
        biped = load_biped(robot)
        _MODELS[robot] = (biped, BipedDynamics(biped))
    problem = spec.problem(*_MODELS[robot])
    if _CONTEXT is None:
        _CONTEXT = SolveContext(cache=NLPCache(size=8))
    _CONTEXT.ipopt_options, _CONTEXT.verify_factor, _CONTEXT.compile = dict(ipopt), verify_factor, compile
    _CONTEXT.dual_warm = dual_warm
    out = branch.run(problem, unpack(previous, problem), _CONTEXT)
    return pack(out)


class WorkerPool:
    """Up to ``workers`` worker processes (spawned when first needed, kept for the run)."""

    def __init__(self, workers: int):
        self.workers = int(workers)
        self._ex = None

    def map_branches(self, problem, branches, previous, ctx) -> list:
        """Run ``branches`` from ``previous``; their Outcomes on ``problem``, in order."""
        import multiprocessing as mp

        if self._ex is None:
            self._ex = cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=mp.get_context("spawn"),
                                              initializer=_worker_init, initargs=(os.getpid(),))
        robot = str(problem.biped.source)
        parcel = pack(previous)
        futures = [self._ex.submit(_run_branch, robot, problem.spec, b, parcel, ctx.ipopt_options, ctx.verify_factor,
                                   ctx.compile, ctx.dual_warm) for b in branches]
        try:
            outs = [unpack(f.result(), problem) for f in futures]
        except BaseException:
            self.close()
            raise
        for o in outs:
            for st in o.stages[len(previous.stages) if previous is not None else 0:]:
                ctx.notify(st)
        return outs

    def close(self) -> None:
        ex, self._ex = self._ex, None
        if ex is not None:
            stop_executor(ex)


def stop_executor(ex) -> None:
    """Cancel the queued work of process pool ``ex`` and end its workers now (work in flight is lost)."""
    procs = list(getattr(ex, "_processes", {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)


__all__ = ["WorkerPool", "Parcel", "pack", "unpack", "portable", "can_travel"]
