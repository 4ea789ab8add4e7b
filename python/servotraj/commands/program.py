"""``servotraj program``: a whole G-code program planned in order (every contour, rapid, dwell and
stop), verified independently before anything is written. ``servotraj mintime --locus FILE.nc``
plans the same way (:func:`servotraj.mintime.plan` hands G-code files to :mod:`servotraj.program`)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Dict

from ..cli import add_common_output_flags
from ..planner import write_verified
from ..program import SCHEMA, plan

__all__ = ["register", "run", "warn", "text"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``program`` subcommand to ``sub``."""
    p = sub.add_parser("program", help="plan a whole G-code program (contours, rapids, dwells, stops)",
                       description="Read a whole G-code program (LinuxCNC/grbl rules; anything unsupported is "
                                   "refused naming its line), plan every block in order at minimum time under the "
                                   "machine limits and feeds, verify the samples independently, and write "
                                   "trajectory.csv (t,xa,ya,xb,yb,xc,yc,line), summary.json and plots into DIR.")
    p.add_argument("gcode", nargs="?", metavar="FILE", help="the G-code program (or --program / the TOML's program)")
    SCHEMA.add_arguments(p)
    add_common_output_flags(p, "out/program")
    p.set_defaults(func=run)


def warn(p: Any) -> None:
    """The plan's warnings, one line each on stderr (they are in summary.json too)."""
    for w in p.warnings:
        print(f"servotraj: warning: {p.program.path}: {w}", file=sys.stderr)


def text(summary: Dict[str, Any], out: Path) -> str:
    """The one-line report."""
    prog = summary["program"]
    gap = summary["optimality_gap"]
    gap_text = "n/a" if gap is None else f"{100 * gap:+.3f}%"
    return (f"program {Path(prog['source']).name}: {len(prog['blocks'])} blocks, cycle {summary['duration_s']:.4f} s "
            f"(limit {summary['limit_s']:.4f} s, gap {gap_text}), feed {1e3 * prog['feed_length_m']:.1f} mm, "
            f"rapid {1e3 * prog['rapid_length_m']:.1f} mm, {len(prog['warnings'])} warning(s), "
            f"planned in {summary['planning_time_s']:.2f} s -> {out}")


def run(args: argparse.Namespace) -> int:
    """Plan the program given by the config file, the flags or FILE."""
    settings = SCHEMA.load(args.config, args)
    if args.gcode and getattr(args, "cfg____program", None) is None:
        settings[""]["program"] = args.gcode
    out = Path(args.out)
    p = plan(settings)
    summary = write_verified(out, p, plots=settings[""]["plots"])
    if not args.quiet:
        warn(p)
    if args.json:
        print(json.dumps(summary, indent=2))
    elif not args.quiet:
        print(text(summary, out))
    return 0
