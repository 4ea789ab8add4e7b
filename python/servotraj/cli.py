"""The ``servotraj`` command line: a thin shell over the Python API.

Each subcommand lives in ``servotraj.commands.<name>`` and provides ``register(subparsers)``.
Bad input exits 2 and "no solution" exits 1, each with one line on stderr and no traceback.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Optional, Sequence

from .errors import ServotrajError, exit_code

__all__ = ["main", "build_parser", "COMMANDS"]

#: Subcommands, in the order ``--help`` lists them.
COMMANDS = ("belt", "mintime", "coop", "demo", "verify", "report", "animate")


class _Parser(argparse.ArgumentParser):
    """argparse, but usage errors are one line and exit 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The full parser, with every subcommand registered."""
    parser = _Parser(prog="servotraj", description="Offline trajectory planner for servo-driven machines.")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"servotraj {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"servotraj.commands.{name}").register(sub)
    return parser


def add_common_output_flags(parser: argparse.ArgumentParser, default_out: str) -> None:
    """``--out``, ``--quiet`` and ``--json``, shared by every planning command."""
    parser.add_argument("--out", default=default_out, metavar="DIR", help=f"output folder (default {default_out})")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the CLI; returns the exit status (0 ok, 1 no solution, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(list(argv) if argv is not None else None)
    try:
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # inside the try, so a closed pipe is reported here and not at exit
        return status
    except ServotrajError as e:
        print(f"servotraj {args.command}: error: {e}", file=sys.stderr)
        return exit_code(e)
    except BrokenPipeError:
        # The reader (say `| head`) went away: stop quietly, as Unix tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except KeyboardInterrupt:
        print(f"servotraj {args.command}: interrupted", file=sys.stderr)
        return 130


def run() -> None:  # pragma: no cover - console entry point
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    run()
