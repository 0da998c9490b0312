"""Transcribed NLPs kept for reuse across speeds (rockit's ``parameter`` / ``set_value``).

The speed v is the parameter p of every transcribed NLP (:mod:`gaitopt.transcription.nlp`), so a
sweep's neighbouring speed needs no rebuild: the cache hands back the NLP built for a problem of the
same structure (:meth:`~gaitopt.problem.gait.GaitProblem.structure`: gait, robot, options, terms),
method, mesh, solver options and compilation, with p set to the new speed. An NLP built interpreted
while its compiled library was being built in the background (compile AUTO,
:mod:`gaitopt.transcription.compiled`) is built again once the library has appeared.

    ctx = SolveContext(cache=NLPCache())
    a = solve_gait(gait_a(1.0, biped=b, dyn=d), context=ctx)
    a2 = solve_gait(gait_a(1.1, biped=b, dyn=d), guess=a, context=ctx)  # no build: a2.final.reused

One cache per process (the NLPs hold CasADi Functions, which are not shared across processes); the
sweep's workers each keep one.
"""

from __future__ import annotations

from collections import OrderedDict

from gaitopt.transcription.compiled import mode_key
from gaitopt.transcription.nlp import Transcribed, transcribe


class NLPCache:
    """Up to ``size`` transcribed NLPs, least recently used dropped first."""

    def __init__(self, size: int = 8):
        self.size = size
        self._items: OrderedDict = OrderedDict()
        self.hits = self.misses = 0

    @staticmethod
    def key(problem, method, ipopt_options: dict, compile: bool | str, elastic: bool = True) -> tuple:
        """The problem's structure, the method's exact spec (mesh included), the options, compilation
        (True, False or AUTO), elastic mode."""
        return (problem.structure(), method.exact_spec(problem), repr(sorted((ipopt_options or {}).items())),
                mode_key(compile), bool(elastic))

    def get(self, problem, method, ipopt_options: dict | None = None, compile: bool | str = False,
            elastic: bool = True) -> tuple[Transcribed, bool]:
        """(the NLP of ``problem`` with ``method``, set to its speed; whether it was reused)."""
        k = self.key(problem, method, ipopt_options, compile, elastic)
        tp = self._items.get(k)
        if tp is not None and any(lib.exists() for lib in tp.awaiting):
            tp = None  # its compiled library has appeared: build it again to use it
        if tp is not None:
            self._items.move_to_end(k)
            self.hits += 1
            return tp.for_problem(problem), True
        self.misses += 1
        tp = transcribe(problem, method, ipopt_options, compile=compile, elastic=elastic)
        self._items[k] = tp
        while len(self._items) > self.size:
            self._items.popitem(last=False)
        return tp, False

    def __len__(self) -> int:
        return len(self._items)
