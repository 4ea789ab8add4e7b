"""``servotraj mintime``: minimum-time cooperative trajectories of two Cartesian robots along a
locus (thesis Ch. 4), verified independently before anything is written.

Also provides :func:`demo`, the ``servotraj demo`` case: S and V with one and two robots, both
variants, and a table set against Table 4.3 and the time-optimal limits.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any, Dict, List

from ..cli import add_common_output_flags
from ..config import Key, Schema
from ..errors import NoSolutionError
from ..io import atomic_output, write_csv, write_json
from ..loci import FORMATS, is_gcode, load_locus, locus_spec
from ..program import DEFAULT_CORNER_TOLERANCE_M, DEFAULT_Z_AMAX_M_S2, DEFAULT_Z_VMAX_M_S
from ..mintime import THESIS_TABLE_4_3, VARIANTS, plan
from ..verify import verify_plan
from .program import text as program_text

__all__ = ["SCHEMA", "register", "run", "run_plan", "demo"]

#: Every setting of the command. Robot start positions are not given by the thesis: (0.15, 0.30) m
#: is where Fig. 4.7 shows robot A; both end effectors start at the same point, as in 4.1.3.
SCHEMA = Schema({"": [
    Key("locus", "str", "s", help="s, v, circle, rectangle, a .csv polyline or a G-code file (a G-code file is "
        "planned whole, as `servotraj program` does)", flag="--locus"),
    Key("format", "str", "auto", help="reader of the locus file: auto (by suffix), gcode or csv", choices=FORMATS,
        flag="--format"),
    Key("corner_tolerance", "float", DEFAULT_CORNER_TOLERANCE_M, "m", "G-code programs: corners blended within this "
        "distance of the programmed path (G64 P / G61 override it); 0: exact stop at every corner", nonnegative=True,
        flag="--corner-tolerance"),
    Key("fillet", "float", 0.0, "m", "corner fillet radius for CSV polylines", nonnegative=True, flag="--fillet"),
    Key("robots", "int", 2, help="2: cooperative; 1: robot B held still", choices=(1, 2), flag="--robots"),
    Key("amax", "float", 1.0, "m/s^2", "per-axis acceleration limit of each robot", positive=True, flag="--amax"),
    Key("sample_time", "float", 0.002, "s", "segmentation (sampling) time T", positive=True, flag="--sample-time"),
    Key("variant", "str", "improved", help="improved (default) or thesis (steps a-w literally)",
        choices=VARIANTS, flag="--variant"),
    Key("contribution_min", "float", 0.35, help="lower bound of each robot's share of a step (4.15)",
        minimum=0.0, maximum=0.5),
    Key("contribution_max", "float", 0.65, help="upper bound of each robot's share of a step (4.15)",
        minimum=0.5, maximum=1.0),
    Key("start_a", "vec2", [0.15, 0.30], "m", "robot A's end-effector start in the common frame"),
    Key("start_b", "vec2", [0.15, 0.30], "m", "robot B's end-effector start in the common frame"),
    Key("step_budget", "int", 20_000_000, help="budget of path evaluations before giving up", positive=True,
        flag="--budget"),
    Key("time_budget", "float", 60.0, "s", "wall time the planner may take before giving up", positive=True,
        flag="--time-budget"),
    Key("braking_guide", "bool", True, help="improved variant: guide steps and fold-backs by the exact braking "
        "curve (same durations, far fewer fold-backs)", flag="--braking-guide"),
    Key("speed_cap", "bool", True, help="improved variant with the braking guide: hold each step's path speed "
        "within the continuous curvature speed limit (no step enters an arc faster than it allows)",
        flag="--speed-cap"),
    Key("chord_tolerance", "float", 1e-5, "m", "improved variant with the braking guide: every step's chord (the "
        "motion between two samples) within this distance of the path; 0: unbounded", minimum=0.0,
        flag="--chord-tolerance"),
    Key("plots", "bool", True, help="write the PNG figures", flag="--plots"),
], "z": [Key("vmax", "float", DEFAULT_Z_VMAX_M_S, "m/s", "G-code programs: Z velocity limit", positive=True),
         Key("amax", "float", DEFAULT_Z_AMAX_M_S2, "m/s^2", "G-code programs: Z acceleration limit", positive=True)]})


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``mintime`` subcommand to ``sub``."""
    p = sub.add_parser("mintime", help="minimum-time trajectories of two Cartesian robots along a locus (Ch. 4)",
                       description="Plan minimum-time, rest-to-rest, complementary trajectories of two Cartesian "
                                   "robots (or one) along a locus under per-axis acceleration limits; verify the "
                                   "samples independently; write trajectory.csv, summary.json and plots into DIR.")
    SCHEMA.add_arguments(p)
    add_common_output_flags(p, "out/mintime")
    p.set_defaults(func=run)


def run_plan(settings: Dict[str, Any], out_dir: Path, title: str = "") -> Dict[str, Any]:
    """Plan, verify and write one case; returns the summary. Raises NoSolutionError if verification fails."""
    cfg = settings[""]
    if cfg["contribution_min"] > cfg["contribution_max"]:
        from ..errors import InputError

        raise InputError("contribution_min: must not exceed contribution_max")
    if is_gcode(cfg["locus"], cfg["format"]):
        from ..errors import InputError
        from .program import from_mintime, run_plan as run_program

        if cfg["fillet"] > 0:
            raise InputError(f"fillet: applies to CSV polylines only, not to the G-code file {cfg['locus']}")
        return run_program(from_mintime(settings), out_dir)
    locus = load_locus(cfg["locus"], cfg["fillet"], fmt=cfg["format"])
    p = plan(locus, amax=cfg["amax"], sample_time=cfg["sample_time"], robots=cfg["robots"], variant=cfg["variant"],
             contribution=(cfg["contribution_min"], cfg["contribution_max"]), start_a=cfg["start_a"],
             start_b=cfg["start_b"], step_budget=cfg["step_budget"], braking_guide=cfg["braking_guide"],
             time_budget=cfg["time_budget"], speed_cap=cfg["speed_cap"],
             chord_tolerance=cfg["chord_tolerance"])
    columns = p.columns()
    summary = p.summary(locus_spec(cfg["locus"], cfg["fillet"]))
    report = verify_plan(columns, summary)
    if not report.ok:
        failed = "; ".join(c.line() for c in report.failures())
        raise NoSolutionError(f"plan fails verification, nothing written: {failed}")
    with atomic_output(out_dir) as stage:
        write_csv(stage / "trajectory.csv", list(columns), list(columns.values()), precision=17)
        write_json(stage / "summary.json", summary)
        if cfg["plots"]:
            from ..plots_mintime import write_plots

            write_plots(p, stage, title or cfg["locus"])
    return summary


def _text(summary: Dict[str, Any], out: Path) -> str:
    acc = summary["max_abs_accel"]
    worst = max(v for r in acc.values() for v in r.values())
    return (f"mintime {summary['variant']}, {summary['robots']} robot(s): {summary['duration_s']:.4f} s "
            f"(limit {summary['limit_s']:.5f} s, gap {100 * summary['optimality_gap']:+.3f}%), "
            f"max |accel| {worst:.6g} of {summary['amax']:g} m/s^2, {summary['fold_backs']} fold-backs, "
            f"planned in {1e3 * summary['planning_time_s']:.1f} ms -> {out}")


def run(args: argparse.Namespace) -> int:
    """Plan the case given by the config file and flags, verify it and write DIR."""
    settings = SCHEMA.load(args.config, args)
    out = Path(args.out)
    summary = run_plan(settings, out)
    if args.json:
        print(json.dumps(summary, indent=2))
    elif not args.quiet:
        print(program_text(summary, out) if summary.get("planner") == "program" else _text(summary, out))
    return 0


def demo(out_dir: Path, quiet: bool) -> None:
    """S and V, one and two robots, both variants; plus demo_table.md/json against Table 4.3."""
    out_dir = Path(out_dir)
    rows: List[Dict[str, Any]] = []
    for locus, amax in (("s", 1.0), ("v", 0.5)):
        for robots in (1, 2):
            for variant in VARIANTS:
                name = f"{locus}_{robots}robot{'s' if robots == 2 else ''}_{variant}"
                settings = SCHEMA.load(overrides={"": {"locus": locus, "amax": amax, "robots": robots,
                                                       "variant": variant}})
                summary = run_plan(settings, out_dir / name, title=f"{locus.upper()} locus")
                rows.append({"case": name, "locus": locus, "robots": robots, "variant": variant, "amax": amax,
                             "duration_s": summary["duration_s"], "limit_s": summary["limit_s"],
                             "optimality_gap": summary["optimality_gap"],
                             "thesis_table_4_3_s": THESIS_TABLE_4_3[(locus, robots)],
                             "fold_backs": summary["fold_backs"], "planning_time_s": summary["planning_time_s"]})
                if not quiet:
                    print(_text(summary, out_dir / name))
    lines = ["| locus | robots | variant | duration (s) | limit (s) | gap | Table 4.3 (s) | Table 4.3 vs limit | fold-backs |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['locus'].upper()} | {r['robots']} | {r['variant']} | {r['duration_s']:.4f} | "
                     f"{r['limit_s']:.5f} | {100 * r['optimality_gap']:+.2f}% | {r['thesis_table_4_3_s']:.3f} | "
                     f"{100 * (r['thesis_table_4_3_s'] / r['limit_s'] - 1):+.2f}% | {r['fold_backs']} |")
    note = ("\nT = 2 ms; S at amax = 1 m/s^2, V at 0.5 m/s^2 per axis and robot. The limit is the exact "
            "time-optimal rest-to-rest time (one robot: box amax; two robots: box 2 amax). Table 4.3's S "
            "figures lie below the limit, so they cannot have met the stated bound on the sampled plan.\n")
    with atomic_output(out_dir) as stage:
        (stage / "demo_table.md").write_text("\n".join(lines) + "\n" + note)
        write_json(stage / "demo_table.json", {"rows": rows})
