"""Run a sweep: each gait's plan (:mod:`gaitopt.sweep.plan`) driven over an executor, points written as
they finish (:mod:`gaitopt.sweep.store`).

Parallelism. Continuation makes the points of one gait sequential (a point starts from its neighbour's
optimum), so the parallel work is across gaits and across the K starts of a point: at any time the
driver has in flight the starts of the current point of every gait whose inputs are ready. Gait i may
take a cross start from gait j < i at the same speed (sweep gait order), so gait i's point waits for
gait j's point at that speed (or for gait j's plan to end) when K asks for cross starts. With
``revisit``, a gait's cross revisits (:func:`~gaitopt.sweep.plan.cross_revisits`) wait for the end of
its own plan and of the plans of the gaits that restrict it; they are independent of one another and
all run at once, each as a chain of one request.

Executors: ``workers`` local processes (``concurrent.futures.ProcessPoolExecutor``, spawn; 1 runs the
starts in this process), or, with ``scheduler``, a Dask distributed cluster at that address (its
``Client.get_executor``): the same picklable tasks, results back to the driver, which alone writes.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import sys
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Generator

from gaitopt.errors import InputError
from gaitopt.solve.outcome import select_best
from gaitopt.solve.parallel import stop_executor
from gaitopt.sweep.plan import cross_revisits, gait_plan, restricting, started_from, starts_for
from gaitopt.sweep.progress import Progress
from gaitopt.sweep.store import SweepStore
from gaitopt.sweep.tasks import GAIT_VARIANTS, StartResult, StartTask, run_start

if TYPE_CHECKING:
    from gaitopt.sweep.plan import Request


@dataclass
class SweepConfig:
    gaits: list[str]
    speeds: list[float]
    out: str
    nodes: int = 20
    starts: int = 2
    workers: int = 1
    scheduler: str | None = None
    robot: str | None = None
    options: dict = field(default_factory=dict)
    max_iter: int = 1000
    stop_after: int = 2
    tol: float = 0.0125
    seeds: dict = field(default_factory=dict)  #: gait -> result file its first point starts from
    #: per-point derivatives as compiled C: True, False or AUTO (gaitopt.transcription.compiled)
    compile: bool | str = False
    refine: int = 0  #: mesh doublings of a point whose NLP converged but whose verification failed
    grade: int = 0  #: dt meshes graded at each phase's ends (HermiteSimpson's grade)
    revisit: bool = False  #: revisit every point from its neighbours' optima after the descent (plan.py)
    method: str = "dt"  #: transcription of every start: "dt" or "spline" (the paper's parameterisation)

    def settings(self) -> dict:
        """What makes two runs the same sweep (checked against OUT/sweep.json on a rerun). Not ``revisit``:
        a rerun may add the revisits to a sweep (they only add starts to its points)."""
        out = {"nodes": self.nodes, "starts": self.starts, "robot": self.robot, "options": self.options,
               "max_iter": self.max_iter, "stop_after": self.stop_after, "tol": self.tol,
               "seeds": {g: str(p) for g, p in sorted(self.seeds.items())}}
        if self.compile is True:  # AUTO (the default) is not recorded: compiled or not, the same iterates
            out["compile"] = True
        if self.refine:
            out["refine"] = self.refine
        if self.grade:
            out["grade"] = self.grade
        if self.method != "dt":
            out["method"] = self.method
        return out


class _InlineExecutor(cf.Executor):
    """Runs each task in this process when submitted (workers = 1)."""

    def submit(self, fn, /, *args, **kwargs):
        f = cf.Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except Exception as exc:  # an interrupt (BaseException) propagates at once
            f.set_exception(exc)
        return f


#: seconds to wait for the Dask scheduler before --scheduler is refused
SCHEDULER_TIMEOUT_S = 10.0


def make_executor(workers: int, scheduler: str | None):
    """(executor, closer) for the run."""
    if scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--scheduler needs Dask distributed: pip install 'gaitopt[distributed]'") from None
        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
        except Exception as exc:  # OSError, TimeoutError, ValueError (a malformed address), ...
            msg = " ".join(str(exc).split())[:200] or type(exc).__name__
            raise InputError(f"cannot connect to the Dask scheduler at {scheduler}: {msg}") from None
        return client.get_executor(pure=False), client.close
    if workers <= 1:
        return _InlineExecutor(), lambda: None
    import multiprocessing as mp

    ex = cf.ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                                initializer=worker_init, initargs=(os.getpid(),))
    return ex, lambda: stop_executor(ex)  # a start in flight is lost, never recorded


#: seconds between two checks of a worker that its driver is alive
WATCH_S = 0.5


def worker_init(driver: int) -> None:
    """Initialise a local worker process of driver ``driver`` (its pid).

    Workers leave Ctrl-C to the driver (else CasADi would turn it into a failed solve, recorded). And a
    worker ends when its driver dies, however it dies: after ``kill -9`` of the driver nobody would
    read a worker's result, yet it would sleep on the pool's pipe (hundreds of MB, for as long as anyone
    waited), keeping the resource tracker alive too. On Linux the kernel kills the worker with the
    driver (``prctl(PR_SET_PDEATHSIG, SIGKILL)``, which acts even while Ipopt holds the GIL; strictly,
    with the driver's thread that submitted the start, the one that ran :func:`run_sweep`);
    everywhere, a watchdog thread sees the driver gone (the worker's parent pid changes) within
    :data:`WATCH_S` s and ends the worker."""
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != driver:  # the driver died before the line above
        os._exit(1)
    threading.Thread(target=_watch_driver, args=(driver,), name="gaitopt-driver-watchdog", daemon=True).start()


def _watch_driver(driver: int) -> None:
    while True:
        time.sleep(WATCH_S)
        if os.getppid() != driver:
            os._exit(1)


@dataclass
class _Chain:
    gait: str
    plan: Generator | None  # None: a chain of one cross revisit
    request: "Request | None" = None
    finished: bool = False  # its plan has ended
    result: tuple = (None, None)  # (v_max, v_fail)
    inflight: dict = field(default_factory=dict)  # start label -> outcome (None while running)
    starts: list = field(default_factory=list)
    speeds: set = field(default_factory=set)  # the speeds its plan requested
    cross: list | None = None  # its cross revisits (None: not planned yet; [] once they are chains of their own)

    @property
    def done(self) -> bool:
        return self.finished and self.request is None and self.cross == []


def run_sweep(cfg: SweepConfig, stream=None) -> dict:
    """Run (or complete) the sweep ``cfg``; return {gait: {"v_max", "v_fail"}} and timings."""
    unknown = [g for g in cfg.gaits if g not in GAIT_VARIANTS]
    if unknown:
        raise InputError(f"unknown sweep gait(s) {', '.join(unknown)} (available: {', '.join(GAIT_VARIANTS)})")
    from gaitopt.problem.gait import GAITS

    missing = [g for g in cfg.gaits if GAIT_VARIANTS[g][0] not in GAITS]
    if missing:
        raise InputError(f"gait(s) {', '.join(missing)} not implemented yet (available: {', '.join(GAITS)})")
    # every input is checked before the store is opened (created): the seeds, the scheduler
    seed_speeds = {g: _seed_speed(cfg.seeds.get(g)) for g in cfg.gaits}
    executor, close = make_executor(cfg.workers, cfg.scheduler)
    try:
        with SweepStore(cfg.out, cfg.settings(), stream) as store:
            return _run(cfg, store, executor, seed_speeds, stream)
    finally:
        close()


def _run(cfg: SweepConfig, store: SweepStore, executor, seed_speeds: dict, stream) -> dict:
    """Drive every gait's chain of points to its end: feed stored rows, submit starts, store results."""
    chains = [_Chain(g, gait_plan(cfg.speeds, cfg.stop_after, cfg.tol, seed_speeds[g], cfg.revisit)) for g in cfg.gaits]
    progress = Progress(len(cfg.gaits) * (len(cfg.speeds) + 4), cfg.workers, stream)
    t0 = time.perf_counter()
    futures: dict = {}  # future -> (chain, label)
    for c in chains:
        _advance(c, None)
    while True:
        _submit_ready(cfg, chains, store, executor, futures, progress)
        if all(c.done for c in chains):
            break
        if not futures:
            raise RuntimeError("sweep scheduler stalled (no task in flight, no chain ready)")
        done, _ = cf.wait(list(futures), return_when=cf.FIRST_COMPLETED)
        for f in done:
            _collect(cfg, store, progress, *futures.pop(f), f)
    return _report(chains, progress, time.perf_counter() - t0)


def _submit_ready(cfg: SweepConfig, chains: list, store: SweepStore, executor, futures: dict,
                  progress: Progress) -> None:
    """Until nothing changes: feed each idle chain the row already in the CSV, or submit its starts."""
    progressed = True
    while progressed:
        progressed = False
        for i, c in enumerate(chains):  # it also visits the chains appended on the way
            if c.done or c.inflight:
                continue
            if c.finished and c.request is None:
                if c.cross is None and _plan_cross(cfg, c, chains, store):
                    # in the list at once: a chain waiting for this gait now waits for them too
                    chains.extend(_Chain(c.gait, None, req, finished=True, cross=[]) for req in c.cross)
                    c.cross = []
                    progressed = True  # its revisits may start, and a chain waiting for it go on
                continue
            row = store.get(c.gait, c.request.speed)
            revisit = c.request.kind == "revisit"
            again = c.request.start() if revisit else None
            if row is not None and (not revisit or again.label in started_from(row)):
                progress.point(c.gait, c.request.speed, row, resumed=True, revisit=revisit)
                _advance(c, store.as_of(row, again.label if revisit else None))
                progressed = True
                continue
            if revisit:
                c.starts = [again]
            else:
                sources = _cross_sources(c, chains[:i], store, cfg.starts, c.gait in cfg.seeds)
                if sources is None:
                    continue  # waits for an earlier gait at this speed
                c.starts = starts_for(c.gait, c.request, cfg.starts, sources, cfg.seeds.get(c.gait))
            for st in c.starts:
                task = _task(cfg, c, st, store)
                c.inflight[st.label] = None
                futures[executor.submit(run_start, task)] = (c, st.label)
            progressed = True


def _collect(cfg: SweepConfig, store: SweepStore, progress: Progress, c, label: str, f) -> None:
    """Record a finished start; when the point's starts are all in, store the best and advance."""
    try:
        c.inflight[label] = f.result()
    except Exception as exc:  # a worker died: recorded as the start's error
        c.inflight[label] = StartResult(label, 0.0, None, f"{type(exc).__name__}: {exc}")
    if any(v is None for v in c.inflight.values()):
        return
    outcomes = [c.inflight[s.label] for s in c.starts]
    req = c.request
    revisit = req.kind == "revisit"
    if revisit:
        row = store.revisit(c.gait, req.speed, cfg.nodes, outcomes[0])
    else:
        row = store.put(c.gait, req.speed, req.kind, cfg.nodes, select_best(outcomes), outcomes,
                        {"continue_from": req.continue_from})
    c.inflight = {}
    progress.point(c.gait, req.speed, row, resumed=False, revisit=revisit,
                   added_s=float(outcomes[0].wall_time_s or 0.0) if revisit else 0.0)
    _advance(c, row)


def _report(chains: list, progress: Progress, wall: float) -> dict:
    """Print each gait's maximum speed and the sweep's totals; return them."""
    summary = {c.gait: {"v_max": c.result[0], "v_fail": c.result[1]} for c in chains if c.plan is not None}
    computed = progress.done - progress.skipped
    for g, s in summary.items():
        top = "" if s["v_fail"] is not None else " (the grid's top: a lower bound)"
        print(f"gait {g}: maximum verified speed {s['v_max']} m/s{top}; lowest failed above it: {s['v_fail']}",
              file=progress.stream)
    print(f"sweep: {computed} points computed ({progress.skipped} already done), {progress.revisits} revisits, "
          f"{progress.failed} not optimal, "
          f"wall {wall:.1f} s, {computed / wall if wall > 0 else 0:.3f} points/s, "
          f"{progress.work:.1f} s of solves", file=progress.stream)
    return {"gaits": summary, "wall_time_s": wall, "computed": computed, "skipped": progress.skipped,
            "revisits": progress.revisits, "work_s": progress.work}


def _seed_speed(path) -> float | None:
    """A seeded gait's grid starts at its seed's speed (continuation outwards from it)."""
    if not path:
        return None
    from gaitopt.inputs import check_regular
    from gaitopt.result import ResultFile
    from gaitopt.solve.cli import speed_value

    check_regular(path, "--seed file")
    try:
        speed = ResultFile.load(path).speed
    except InputError as exc:
        raise InputError(f"--seed: {exc}") from None
    return speed_value(speed, f"--seed file {path}: speed")


def _advance(c: _Chain, row) -> None:
    if c.finished:  # a cross revisit has been stored
        c.request = None
        return
    try:
        c.request = c.plan.send(row) if row is not None else next(c.plan)
        c.speeds.add(c.request.speed)
    except StopIteration as stop:
        c.finished, c.request = True, None
        c.result = stop.value or (None, None)


def _plan_cross(cfg: SweepConfig, c: _Chain, chains: list, store) -> bool:
    """Plan the cross revisits of a chain whose plan has ended (``c.cross``); False while a gait that
    restricts it is still running. They are planned once, when every chain of those gaits is done,
    from the rows as they then stand (so that a rerun plans the same ones). Each revisit is
    independent of the others (one point, one fixed source optimum): the caller runs each as a chain
    of its own, all at once."""
    sources = [e for e in chains if e.gait in restricting(c.gait, cfg.gaits)]
    if not cfg.revisit or not sources:
        c.cross = []
        return True
    if not all(e.done for e in sources):
        return False
    own = {v: r for v in c.speeds if (r := store.get(c.gait, v)) is not None}
    rows = {e.gait: {v: r for v in own if (r := store.get(e.gait, v)) is not None} for e in sources}
    c.cross = cross_revisits(c.gait, own, rows)
    return True


def _cross_sources(c: _Chain, earlier: list, store, k: int, seeded: bool = False):
    """Earlier gaits optimal at this speed (nearest first); None while one may still solve it and K asks
    for cross starts."""
    needs = k > (c.request.continue_from is not None or seeded) + 1
    if not needs:
        return []
    out = []
    for e in reversed(earlier):
        row = store.get(e.gait, c.request.speed)
        if row is None:
            if not e.finished:
                return None
            continue
        if row["status"] == "optimal":
            out.append(e.gait)
    return out


def _task(cfg: SweepConfig, c: _Chain, st, store) -> StartTask:
    guess = None
    if st.kind == "continuation":
        guess = store.load_point(store.get(c.gait, st.source_speed))
    elif st.kind == "cross":
        guess = store.load_point(store.get(st.source_gait, c.request.speed))
    elif st.kind == "seed":
        from gaitopt.result import ResultFile

        guess = ResultFile.load(st.source_file)
    return StartTask(c.gait, c.request.speed, st, cfg.nodes, cfg.robot, dict(cfg.options), cfg.max_iter, guess,
                     cfg.compile, cfg.refine, cfg.grade, cfg.method)


__all__ = ["SweepConfig", "run_sweep", "make_executor"]
