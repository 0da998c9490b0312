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
import sys
from pathlib import Path

from gaitopt import __version__
from gaitopt.errors import InputError, SolveError
from gaitopt.provenance import repo_root

SUBCOMMANDS: list[str] = [
    "gaitopt.cli:add_model_parser",
    "gaitopt.solve.cli:add_parser",
    "gaitopt.plot.cli:add_parser",
]


def add_model_parser(subparsers) -> None:
    """Register ``gaitopt model [--robot PATH]``: print a summary of the robot model."""
    default = repo_root() / "problems" / "hydroid" / "hydroid.toml"
    p = subparsers.add_parser("model", help="print a summary of the robot model",
                              description="Print a summary of the robot model.")
    p.add_argument("--robot", metavar="PATH", default=str(default),
                   help=f"robot description file (default: {default})")
    p.set_defaults(handler=_run_model)


def _run_model(args: argparse.Namespace) -> int:
    """Handle ``gaitopt model``: delegate to gaitopt.robot.summary.print_summary."""
    if not Path(args.robot).is_file():
        raise InputError(f"robot file not found: {args.robot}")
    from gaitopt.robot.summary import print_summary  # lazy: pulls in pinocchio
    print_summary(args)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every subcommand in :data:`SUBCOMMANDS`."""
    parser = argparse.ArgumentParser(
        prog="gaitopt", description="Energy-optimal walking gaits for a 3-D biped.")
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


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the exit status (0 ok, 1 solve failure, 2 bad input)."""
    args = build_parser().parse_args(argv)  # usage errors: SystemExit(2)
    try:
        status = args.handler(args)
    except InputError as exc:
        _error(exc)
        return 2
    except SolveError as exc:
        _error(exc)
        return 1
    return 0 if status is None else int(status)
