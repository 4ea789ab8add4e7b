"""``servotraj export DIR``: a plan folder as a drive takes it (per-axis CSV, PVT tables or encoder pulses)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..export import SCHEMA, export_plan


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``export`` subcommand to ``sub``."""
    p = sub.add_parser("export", help="write a plan as a drive takes it: csv, pvt or pulses",
                       description="Export the plan in DIR (written by belt, mintime, coop or program): --format csv "
                                   "(per-axis position, velocity, acceleration, units in the header), pvt (a "
                                   "position-velocity-time table per axis) or pulses (integer encoder counts, "
                                   "no count lost to rounding), at the plan's period or resampled with --period. "
                                   "The files are read back and checked against the plan and its limits first. "
                                   "trajectory.csv and the export are read a piece at a time: any plan folder, "
                                   "however long.")
    p.add_argument("dir", metavar="DIR", help="a plan folder")
    SCHEMA.add_arguments(p)
    p.add_argument("--out", default=None, metavar="OUT", help="folder to write (default DIR/export_<format>)")
    p.add_argument("--force", action="store_true", help="replace OUT even when it holds files servotraj did not write")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--json", action="store_true", help="print export.json on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Export, check and write; exit 0, or 2 (bad input) / 1 (the export fails its checks)."""
    settings = SCHEMA.load(args.config, args)
    meta = export_plan(args.dir, settings, args.out)
    for w in meta["warnings"]:
        print(f"servotraj export: warning: {w}", file=sys.stderr)
    out = Path(args.out) if args.out else Path(args.dir) / f"export_{meta['format']}"
    if args.json:
        print(json.dumps(meta, indent=2))
    elif not args.quiet:
        print(f"export {meta['format']}: {len(meta['axes'])} axes ({', '.join(meta['axes'])}) at "
              f"{meta['period_s']:g} s, {meta['motion']}; checked ({len(meta['verification'])} checks) -> {out}")
    return 0
