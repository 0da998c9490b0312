"""Interrupts (SIGINT, SIGTERM): stop the command at once, leave no partial file, exit 128 + signal.

Why a module of its own: CasADi runs Python's signal handlers while Ipopt iterates (it polls
``PyErr_CheckSignals`` between iterations) but *swallows* the exception a handler raises: Ipopt
returns ``NonIpopt_Exception_Thrown``, CasADi prints a ``KeyboardInterruptException`` warning, and
the Python code after the solve carries on as if the solve had merely failed (measured: Ctrl-C
during the spline stage of ``gaitopt solve`` made dt start cold, and the command exited 0 and wrote
its result). So :func:`handle_signals` installs a handler that

1. records the signal (sticky: :func:`received` returns it until the context exits), and
2. raises :class:`Interrupted`, which stops pure-Python code (verification, plotting, file output)
   at once;

and :func:`check` re-raises the recorded signal. Call it after every call into CasADi that may
have swallowed the exception: ``gaitopt solve`` does so after each NLP stage (through
``solve_gait``'s ``progress`` callback) and before writing; :func:`gaitopt.cli.main` does so after
every subcommand, and maps any exception that escapes after a signal to the signal's exit status
(130 for SIGINT, 143 for SIGTERM).

:class:`Interrupted` derives from :class:`BaseException`, like :class:`KeyboardInterrupt`, so an
``except Exception`` clause does not catch it; the clean-up of :mod:`gaitopt.io` catches
``BaseException`` and removes its temporary file. Inside :func:`deferred` (renames that must happen
all together, clean-up that must finish) a signal is recorded only, and raised when the block ends.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

#: the signals handled, and their names for messages
SIGNALS = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}


class Interrupted(BaseException):
    """The command was interrupted by a signal; ``exit_status`` = 128 + its number (SIGINT: 130)."""

    def __init__(self, signum: int) -> None:
        super().__init__(f"interrupted by {SIGNALS.get(signum, f'signal {signum}')}")
        self.signum = int(signum)

    @property
    def exit_status(self) -> int:
        return 128 + self.signum


class _State:
    signum: int | None = None  #: first signal received inside handle_signals
    count: int = 0  #: signals received so far
    defer: int = 0  #: > 0: inside deferred(), record only
    armed: bool = False  #: the handler raises (False once the CLI is reporting the outcome)


_state = _State()


def _handler(signum, frame) -> None:
    if _state.signum is None:
        _state.signum = signum
    _state.count += 1
    if _state.armed and _state.defer == 0:
        raise Interrupted(signum)


@contextmanager
def handle_signals():
    """Install the handler for SIGINT and SIGTERM for the duration of the block (main thread only;
    elsewhere a no-op), then restore the previous handlers. The recorded signal is reset on entry."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    _state.signum, _state.count, _state.defer, _state.armed = None, 0, 0, True
    for s in SIGNALS:
        signal.signal(s, _handler)
    try:
        yield
    finally:
        _state.armed = False
        for s, h in previous.items():
            signal.signal(s, h)


def received() -> int | None:
    """The signal recorded since :func:`handle_signals` was entered, or None."""
    return _state.signum


def check() -> None:
    """Raise :class:`Interrupted` if a signal has been recorded (e.g. one that CasADi swallowed)."""
    if _state.signum is not None:
        raise Interrupted(_state.signum)


def disarm() -> None:
    """From now on until :func:`handle_signals` exits, signals are recorded only (used while the CLI
    prints the outcome, so that a second Ctrl-C cannot turn a one-line message into a traceback)."""
    _state.armed = False


@contextmanager
def deferred():
    """A block that a signal must not cut short: a signal arriving inside is recorded, and raised as
    :class:`Interrupted` when the block ends normally (if the block raises, its exception wins)."""
    before = _state.count
    _state.defer += 1
    try:
        yield
    finally:
        _state.defer -= 1
    if _state.count != before and _state.armed and _state.defer == 0:
        raise Interrupted(_state.signum)


__all__ = ["Interrupted", "handle_signals", "received", "check", "disarm", "deferred", "SIGNALS"]
