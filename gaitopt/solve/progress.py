"""What a solve shows while it runs: one line per finished stage, and the running stage's progress.

On a terminal the running stage is one line rewritten in place (stage, iteration, cost, constraint
violation, elapsed time); elsewhere (a pipe, a log file, CI) a line every ``every`` seconds, so that a
two-minute stage is not silent. ``quiet`` prints nothing. Used by ``gaitopt solve`` through the
:class:`~gaitopt.solve.stage.SolveContext`'s ``progress`` and ``live`` callbacks.
"""

from __future__ import annotations

import sys
import time

from gaitopt.transcription.nlp import J_REF


class ProgressPrinter:
    """``stage_done(stage)`` and ``live(label, iteration, scaled cost, violation)`` for a SolveContext."""

    def __init__(self, stream=None, quiet: bool = False, every: float = 10.0, tty: bool | None = None):
        self.stream = stream or sys.stderr
        self.quiet = quiet
        self.every = float(every)
        self.tty = self.stream.isatty() if tty is None else tty
        self._label = None
        self._t0 = self._last = time.perf_counter()
        self._width = 0

    def live(self, label: str, iteration: int, f: float, violation: float) -> None:
        if self.quiet:
            return
        now = time.perf_counter()
        if label != self._label or iteration == 0:
            self._label, self._t0, self._last = label, now, now
        line = (f"  {label}: iteration {iteration:4d}, cost {f * J_REF:10.1f}, violation {violation:8.1e}, "
                f"{now - self._t0:6.1f} s")
        if self.tty:
            pad = max(self._width - len(line), 0)
            self.stream.write("\r" + line + " " * pad)
            self.stream.flush()
            self._width = len(line)
        elif now - self._last >= self.every:
            print(line, file=self.stream, flush=True)
            self._last = now

    def stage_done(self, stage) -> None:
        if self.quiet:
            return
        self._clear()
        r = stage.result
        scale = "" if stage.elastic_scale == 1.0 else f", elastic weights x{stage.elastic_scale:g}"
        print(f"  stage {stage.gait} {stage.method.describe()} from {stage.start.value}: {r.status}, "
              f"{r.iterations} iterations, {r.wall_time:.1f} s (build {stage.build_time:.1f} s), cost {r.cost:.1f}"
              f"{scale}", file=self.stream, flush=True)
        self._label = None

    def _clear(self) -> None:
        if self.tty and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
            self._width = 0


__all__ = ["ProgressPrinter"]
