"""``servotraj demo``: every planner on its built-in defaults, then the report."""
from __future__ import annotations

import argparse
import importlib
import json
from pathlib import Path
from typing import Callable, Tuple

#: Demo cases in order: (name, "module" providing ``demo(out_dir: Path, quiet: bool) -> None``, or
#: "module:function" naming another such function). The two arms' fair answer (min-time, issue 14)
#: comes before the thesis's time-law case.
CASES: Tuple[Tuple[str, str], ...] = (
    ("belt", "servotraj.commands.belt"),
    ("mintime", "servotraj.commands.mintime"),
    ("coop_mintime", "servotraj.commands.coop:demo_min_time"),
    ("coop", "servotraj.commands.coop"),
    ("coop_sweep", "servotraj.commands.coop_sweep"),
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``demo`` subcommand to ``sub``."""
    p = sub.add_parser("demo", help="run every planner on its defaults and write the report",
                       description="Run every planner on built-in defaults into DIR/<case>/, then write the "
                                   "report DIR/report/report.html.")
    p.add_argument("--out", default="out/demo", metavar="DIR", help="output folder (default out/demo)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--json", action="store_true", help="print the case folders and the report's path as JSON")
    p.add_argument("--no-report", dest="report", action="store_false", help="run the cases only, no report")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run every case, then write the report from the case folders."""
    out = Path(args.out)
    quiet = args.quiet or args.json
    cases = {}
    for name, module in CASES:
        if not quiet:
            print(f"== demo: {name} -> {out / name}")
        module_name, _, function = module.partition(":")
        demo: Callable[[Path, bool], None] = getattr(importlib.import_module(module_name), function or "demo")
        demo(out / name, quiet)
        cases[name] = str(out / name)
    page = None
    if args.report:
        from ..report import write_report

        if not quiet:
            print(f"== demo: report -> {out / 'report'}")
        page = write_report(out, out / "report", quiet=quiet).page
        if not quiet:
            print(f"open the report: file://{Path(page).resolve()}")
    if args.json:
        print(json.dumps({"cases": cases, "report": None if page is None else str(page)}, indent=2))
    return 0
