"""``servotraj demo``: every planner on its built-in defaults, then the report."""
from __future__ import annotations

import argparse
import importlib
from pathlib import Path
from typing import Callable, List, Tuple

#: Demo cases in order: (name, module providing ``demo(out_dir: Path, quiet: bool) -> None``).
CASES: Tuple[Tuple[str, str], ...] = (
    ("belt", "servotraj.commands.belt"),
    ("mintime", "servotraj.commands.mintime"),
    ("coop", "servotraj.coop"),
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="run every planner on its defaults and write the report",
                       description="Run every planner on built-in defaults into DIR/<case>/.")
    p.add_argument("--out", default="out/demo", metavar="DIR", help="output folder (default out/demo)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    for name, module in CASES:
        if not args.quiet:
            print(f"== demo: {name} -> {out / name}")
        demo: Callable[[Path, bool], None] = importlib.import_module(module).demo
        demo(out / name, args.quiet)
    return 0
