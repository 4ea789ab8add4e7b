"""``servotraj verify DIR``: re-check a written plan against the limits recorded with it."""
from __future__ import annotations

import argparse
import json

from ..verify import verify_dir


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``verify`` subcommand to ``sub``."""
    p = sub.add_parser("verify", help="re-check a written plan against its recorded limits",
                       description="Re-check DIR/trajectory.csv against the limits in DIR/summary.json, "
                                   "with code independent of the planners; a coop-sweep folder's sweep.csv "
                                   "against itself and its summary. Exit 0 verified, 1 violated.")
    p.add_argument("dir", metavar="DIR", help="a folder written by belt, mintime, program, coop or coop-sweep")
    p.add_argument("--config", metavar="MACHINE.toml", default=None,
                   help="check against the limits in this file (the planner's own settings format) instead of "
                        "those the plan states: belt [move] vmax/amax bound the command u; mintime amax; coop "
                        "[robot_a]/[robot_b] joint_accel_limit")
    p.add_argument("--quiet", action="store_true", help="print nothing; the exit status tells")
    p.add_argument("--json", action="store_true", help="print the checks as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Re-check the plan in ``args.dir``; exit 0 when every check holds, 1 otherwise."""
    report = verify_dir(args.dir, args.config)
    if args.json:
        print(json.dumps({"planner": report.planner, "ok": report.ok, "limits_from": report.limits_from,
                          "checks": [c.__dict__ for c in report.checks]}, indent=2))
    elif not args.quiet:
        print(report.text())
    return 0 if report.ok else 1
