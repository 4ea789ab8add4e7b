"""``servotraj report``: one HTML page with the plans of a demo folder set beside the thesis."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..cli import add_common_output_flags
from ..report import write_report

#: Where ``servotraj demo`` writes its plans, and so where the report looks by default.
DEFAULT_FROM = "out/demo"


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``report`` subcommand to ``sub``."""
    p = sub.add_parser("report", help="write the HTML report of the plans in a demo folder",
                       description="Read the plan folders below --from (written by `servotraj demo`) and write "
                                   "one self-contained page, DIR/report.html: the thesis tables with servotraj's "
                                   "figures beside them, limits and optimality gaps, verification, assumptions, "
                                   "figures and animations. A missing planner is reported in the page.")
    add_common_output_flags(p, "out/demo/report")
    p.add_argument("--from", dest="source", default=DEFAULT_FROM, metavar="DEMO_DIR",
                   help=f"folder holding the plans (default {DEFAULT_FROM})")
    p.add_argument("--no-animations", dest="animations", action="store_false",
                   help="leave the GIF animations out (faster)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the report and say where it is."""
    data = write_report(args.source, args.out, animations=args.animations, quiet=args.quiet or args.json)
    found = {k: [str(p.path) for p in v] for k, v in data.plans.items()}
    missing = [k for k, v in found.items() if not v]
    if args.json:
        print(json.dumps({"report": str(data.page), "plans": found, "missing": missing,
                          "verified": {str(p.path): p.verified for ps in data.plans.values() for p in ps},
                          "animations": [str(v) for v in data.animations.values()],
                          "problems": data.problems}, indent=2))
    elif not args.quiet:
        print(f"wrote {data.page}")
        if missing:
            print(f"  no plan found for: {', '.join(missing)} (the page says so)")
        for problem in data.problems:
            print(f"  note: {problem}")
        print(f"  open it with a browser: file://{Path(data.page).resolve()}")
    return 0
