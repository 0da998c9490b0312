"""Command-line entry point: ``gaitopt <subcommand> ...``.

Subcommands are registered through :data:`SUBCOMMANDS`.  Each entry is
``"module:function"`` (function defaults to ``add_parser``); that function
receives the argparse ``subparsers`` object, adds its parser and sets
``handler=<callable(args) -> int | None>`` via ``set_defaults``.  Keep those
modules cheap to import: import casadi/pinocchio inside the handler.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys

from gaitopt import __version__, interrupt
from gaitopt.errors import InputError, SolveError
from gaitopt.interrupt import Interrupted
from gaitopt.provenance import repo_root

SUBCOMMANDS: list[str] = [
    "gaitopt.cli:add_model_parser",
    "gaitopt.solve.cli:add_parser",
    "gaitopt.plot.cli:add_parser",
    "gaitopt.plot.cli:add_animate_parser",
    "gaitopt.sweep.cli:add_parser",
]


class Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line, like every other error of the CLI:
    ``gaitopt: error: <message naming the flag> (see `gaitopt solve --help`)``, exit status 2.

    ``add_subparsers`` makes every subcommand's parser of this class too, so it holds for all of them.
    """

    def error(self, message: str):
        """Print the one-line message and exit 2 (argparse's contract: never returns)."""
        text = " ".join(str(message).split())
        print(f"gaitopt: error: {text} (see `{self.prog} --help`)", file=sys.stderr)
        raise SystemExit(2)


def add_model_parser(subparsers) -> None:
    """Register ``gaitopt model [--robot PATH]``: print a summary of the robot model."""
    default = repo_root() / "problems" / "hydroid" / "hydroid.toml"
    p = subparsers.add_parser("model", help="print a summary of the robot model",
                              description="Print a summary of the robot model: a Hydroid parameter file's "
                                          "bodies, joints and parameters, or a biped description's re-rooted "
                                          "chain, each number with its provenance.")
    p.add_argument("--robot", metavar="PATH", default=None,
                   help="robot file: a Hydroid parameter file or a biped description such as "
                        f"problems/g1/g1.toml (default: $GAITOPT_ROBOT if set, else {default})")
    p.set_defaults(handler=_run_model)


def _run_model(args: argparse.Namespace) -> int:
    """Handle ``gaitopt model``: delegate to gaitopt.robot.summary.print_summary (which tells a biped
    description from a Hydroid parameter file), on the default robot of every command
    (:func:`gaitopt.robot.model.default_params_path`) unless ``--robot``."""
    from gaitopt.robot.model import default_params_path  # lazy: pulls in pinocchio
    from gaitopt.robot.summary import print_summary

    if args.robot is None:
        args.robot = str(default_params_path())
    print_summary(args)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every subcommand in :data:`SUBCOMMANDS`."""
    parser = Parser(prog="gaitopt", description="Energy-optimal walking gaits for a 3-D biped.")
    parser.add_argument("--version", action="version", version=f"gaitopt {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for spec in SUBCOMMANDS:
        module, _, func = spec.partition(":")
        getattr(importlib.import_module(module), func or "add_parser")(subparsers)
    return parser


def _error(exc: Exception) -> None:
    """Print ``gaitopt: error: <message>`` as a single line on stderr."""
    message = " ".join(str(exc).split()) or type(exc).__name__
    print(f"gaitopt: error: {message}", file=sys.stderr)


#: exit status when stdout (or stderr) is closed by its reader, as for a Unix tool killed by SIGPIPE
BROKEN_PIPE_STATUS = 128 + 13


def _silence_output() -> None:
    """Point stdout and stderr at /dev/null, so that the interpreter's final flush of the text still
    buffered for a closed pipe does not print "Exception ignored ... BrokenPipeError"."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    for stream in (sys.stdout, sys.stderr):
        try:
            os.dup2(devnull, stream.fileno())
        except (OSError, ValueError, AttributeError):  # no file descriptor (a test's capture)
            pass
    os.close(devnull)


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the exit status: 0 done, 1 solve failure, 2 bad input (usage errors too:
    SystemExit(2)), 130 / 143 interrupted by SIGINT / SIGTERM (128 + the signal's number; see
    :mod:`gaitopt.interrupt`), 141 (128 + SIGPIPE) when the reader of stdout closed it (``gaitopt model |
    head -3``): the command stops quietly, as a Unix tool does. Every error is one line on stderr."""
    try:
        try:
            return _main(argv)
        finally:  # also after --help (SystemExit): a closed pipe is found here, not at the interpreter's exit
            sys.stdout.flush()
    except BrokenPipeError:
        _silence_output()
        return BROKEN_PIPE_STATUS


def _main(argv: list[str] | None) -> int:
    args = build_parser().parse_args(argv)
    with interrupt.handle_signals():
        try:
            status = args.handler(args)
            interrupt.check()  # a signal that CasADi swallowed during the last solve
        except BaseException as exc:
            interrupt.disarm()  # a second signal must not turn the message into a traceback
            signum = interrupt.received()
            if signum is None and isinstance(exc, KeyboardInterrupt):
                signum = int(signal.SIGINT)
            if signum is not None:  # whatever the exception: it follows the interrupt
                print(f"gaitopt: {Interrupted(signum)}", file=sys.stderr)
                return 128 + signum
            if isinstance(exc, InputError):
                _error(exc)
                return 2
            if isinstance(exc, SolveError):
                _error(exc)
                return 1
            raise  # a BrokenPipeError too: main ends quietly
    return 0 if status is None else int(status)
