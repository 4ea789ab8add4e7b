"""``servotraj program``: a whole G-code program planned in order (every contour, rapid, dwell and
stop), verified independently before anything is written. ``servotraj mintime --locus FILE.nc``
delegates here (:func:`from_mintime`)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Dict

from ..cli import add_common_output_flags
from ..errors import NoSolutionError
from ..io import atomic_output, jsonable, write_csv, write_json
from ..program import SCHEMA, plan
from ..verify import verify_plan

__all__ = ["register", "run", "run_plan", "from_mintime", "text"]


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


def run_plan(settings: Dict[str, Any], out_dir: Path, *, warn: bool = True) -> Dict[str, Any]:
    """Plan, verify and write one program; returns the summary. Warnings go to stderr too."""
    p = plan(settings)
    columns = p.columns()
    summary = jsonable(p.summary())
    report = verify_plan(columns, summary)
    if not report.ok:
        failed = "; ".join(c.line() for c in report.failures())
        raise NoSolutionError(f"plan fails verification, nothing written: {failed}")
    with atomic_output(out_dir) as stage:
        write_csv(stage / "trajectory.csv", list(columns), list(columns.values()), precision=17)
        write_json(stage / "summary.json", summary)
        if settings[""]["plots"]:
            p.write_plots(stage)
    if warn:
        for w in summary["program"]["warnings"]:
            print(f"servotraj: warning: {p.program.path}: {w}", file=sys.stderr)
    return summary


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
    summary = run_plan(settings, out, warn=not args.quiet)
    if args.json:
        print(json.dumps(summary, indent=2))
    elif not args.quiet:
        print(text(summary, out))
    return 0


def from_mintime(mintime_settings: Dict[str, Any]) -> Dict[str, Any]:
    """Program settings from ``servotraj mintime`` settings whose locus is a G-code file: every key
    both commands know is carried over, tables included."""
    settings = SCHEMA.defaults()
    for table, values in mintime_settings.items():
        if table not in settings:
            continue
        for key, value in values.items():
            if key in settings[table] and value is not None:
                settings[table][key] = value
    settings[""]["program"] = mintime_settings[""]["locus"]
    return settings
