"""The ``servotraj`` command line: a thin shell over the Python API.

Each subcommand lives in ``servotraj.commands.<name>`` and provides ``register(subparsers)``.
Bad input exits 2 and "no solution" exits 1, each with one line on stderr and no traceback.
"""
from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading
from typing import Optional, Sequence

from .errors import InputError, ServotrajError, exit_code

__all__ = ["main", "build_parser", "COMMANDS"]

#: Subcommands, in the order ``--help`` lists them.
COMMANDS = ("belt", "mintime", "program", "coop", "coop_sweep", "demo", "verify", "export", "report", "animate")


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


def add_common_output_flags(parser: argparse.ArgumentParser, default_out: str, plots: bool = False) -> None:
    """``--out``, ``--force``, ``--quiet`` and ``--json`` (and ``--plots/--no-plots`` when ``plots``),
    shared by every planning command."""
    parser.add_argument("--out", default=default_out, metavar="DIR",
                        help=f"output folder, replaced whole by the new plan (default {default_out})")
    parser.add_argument("--force", action="store_true",
                        help="replace --out even when it holds files servotraj did not write")
    parser.add_argument("--quiet", action="store_true", help="print nothing but errors")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    if plots:
        add_plot_flags(parser)


def add_plot_flags(parser: argparse.ArgumentParser) -> None:
    """``--plots`` (the default) / ``--no-plots``: write the PNG figures or not."""
    parser.add_argument("--plots", dest="plots", action=argparse.BooleanOptionalAction, default=True,
                        help="write the PNG figures (default: yes)")


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread so that clean-ups run as for Ctrl-C."""


def _on_terminate(signum: int, frame: object) -> None:
    raise Terminated(signum)


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that Python's last flush at exit does not fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the CLI; returns the exit status (0 ok, 1 no solution, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(list(argv) if argv is not None else None)
    from .io import force_overwrite

    previous = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, signal.SIGHUP):
            previous[sig] = signal.signal(sig, _on_terminate)
    try:
        if getattr(args, "out", None) == "":
            raise InputError("--out: empty; name a folder")
        with force_overwrite(bool(getattr(args, "force", False))):
            status = int(args.func(args) or 0)
        sys.stdout.flush()  # inside the try, so a closed pipe is reported here and not at exit
        return status
    except ServotrajError as e:
        print(f"servotraj {args.command}: error: {e}", file=sys.stderr)
        return exit_code(e)
    except BrokenPipeError:
        # The reader (say `| head`) went away: stop quietly, as Unix tools do.
        _quiet_stdout()
        return 141
    except KeyboardInterrupt as e:
        what = "terminated" if isinstance(e, Terminated) else "interrupted"
        print(f"servotraj {args.command}: {what}", file=sys.stderr)
        return 128 + int(e.args[0]) if isinstance(e, Terminated) and e.args else 130
    except MemoryError:
        print(f"servotraj {args.command}: error: out of memory; ask for fewer samples (a longer sample time "
              f"or a coarser tolerance)", file=sys.stderr)
        return 2
    except RecursionError:
        print(f"servotraj {args.command}: error: an input is nested too deeply", file=sys.stderr)
        return 2
    except OSError as e:
        # Disk full, /dev/full as stdout, an unreadable or vanishing file: one line, not a traceback.
        if getattr(e, "filename", None):
            print(f"servotraj {args.command}: error: {e.filename}: {e.strerror or e}", file=sys.stderr)
        else:
            _quiet_stdout()
            print(f"servotraj {args.command}: error: cannot write (standard output): {e.strerror or e}",
                  file=sys.stderr)
        return 2
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def run() -> None:  # pragma: no cover - console entry point
    # From the start, so that a signal while the commands are still being imported (seconds on a
    # loaded machine) also ends with one line and 130 / 143, not a traceback.
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _on_terminate)
    try:
        sys.exit(main())
    except KeyboardInterrupt as e:
        command = next((a for a in sys.argv[1:] if a in COMMANDS), "")
        what = "terminated" if isinstance(e, Terminated) else "interrupted"
        print(f"servotraj {command}: {what}" if command else f"servotraj: {what}", file=sys.stderr)
        sys.exit(128 + int(e.args[0]) if isinstance(e, Terminated) and e.args else 130)


if __name__ == "__main__":  # pragma: no cover
    run()
