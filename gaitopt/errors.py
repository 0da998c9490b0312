"""Exception types shared across gaitopt.

The CLI maps them to exit codes: :class:`InputError` -> 2 (so are argparse's usage errors),
:class:`SolveError` -> 1 (see :mod:`gaitopt.cli`); an interrupt is
:class:`gaitopt.interrupt.Interrupted` (a BaseException, not defined here) -> 128 + the signal's
number: 130 for SIGINT, 143 for SIGTERM.
"""

from __future__ import annotations

from typing import Any


class GaitoptError(Exception):
    """Base class of all errors raised deliberately by gaitopt."""


class InputError(GaitoptError):
    """Bad user input: missing/invalid file, bad option value, unwritable path.

    The message should be one line; the CLI prints it as
    ``gaitopt: error: <message>`` on stderr and exits with status 2.
    """


def int_option(text, name: str, lo: int, hi: int | None = None) -> int:
    """The integer value of command-line option ``name`` within [lo, hi] (hi None: no upper bound);
    InputError with a one-line message otherwise."""
    try:
        n = int(text)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an integer, got {text!r}") from None
    if hi is None and n < lo:
        raise InputError(f"{name} must be >= {lo}, got {n}")
    if hi is not None and not lo <= n <= hi:
        raise InputError(f"{name} must be {lo} to {hi}, got {n}")
    return n


class SolveError(GaitoptError):
    """An optimisation failed or its result could not be verified (exit 1).

    Attributes:
        problem: optional name/identifier of the problem that failed.
        report: dict of diagnostic details (solver status, residuals, ...).
    """

    def __init__(self, message: str, problem: Any = None,
                 report: dict | None = None) -> None:
        """Store the one-line ``message`` plus optional ``problem`` and ``report``."""
        super().__init__(message)
        self.problem = problem
        self.report: dict = dict(report) if report else {}
