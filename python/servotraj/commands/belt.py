"""``servotraj belt``: plan, compensate, simulate and verify one belt-drive move (thesis Ch. 2)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..belt import SCHEMA, run_belt
from ..cli import add_common_output_flags
from ..errors import NoSolutionError
from ..io import atomic_output, jsonable, write_csv, write_json
from ..verify import verify_plan

HEADER = ("t", "r", "u", "theta_m", "theta_l")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``belt`` subcommand to ``sub``."""
    p = sub.add_parser("belt", help="belt drive: minimum-time move, compensator F = H/G_L, 4th-order simulation",
                       description="Plan a rest-to-rest minimum-time move for the belt drive of thesis Ch. 2, "
                                   "compensate it with F = H/G_L (or an input shaper), simulate the 4th-order "
                                   "model and write DIR/trajectory.csv, DIR/summary.json and plots.")
    SCHEMA.add_arguments(p)
    add_common_output_flags(p, "out/belt", plots=True)
    p.set_defaults(func=run)


def write_plan(out: Path, settings, plots: bool = True, quiet: bool = False, as_json: bool = False) -> dict:
    """Run the planner on validated settings, verify the samples, and write DIR atomically."""
    result = run_belt(settings)
    report = verify_plan(result.columns, jsonable(result.summary))
    if not report.ok:
        failed = "; ".join(c.line() for c in report.failures())
        raise NoSolutionError(f"the sampled plan fails its own verification: {failed}")
    with atomic_output(out) as stage:
        write_csv(stage / "trajectory.csv", HEADER, [result.columns[h] for h in HEADER])
        write_json(stage / "summary.json", result.summary)
        if plots:
            from ..plots_belt import write_plots
            write_plots(stage, result)
    for warning in result.summary.get("warnings", []):
        print(f"servotraj belt: warning: {warning}", file=sys.stderr)
    if as_json:
        print(json.dumps(jsonable(result.summary), indent=2))
    elif not quiet:
        s = result.summary
        print(f"belt: {s['profile']} of {s['distance_rad']:g} rad in {s['duration_s'] * 1e3:.4f} ms, "
              f"input {s['input']}, verified ({len(report.checks)} checks) -> {out}")
        for name in ("compensated", "uncompensated", "rigid_compensated", "shaped"):
            if name in s:
                f = s[name]
                ts = "not settled" if f["settling_time_s"] is None else f"{f['settling_time_s'] * 1e3:.1f} ms"
                print(f"  {name:18s} max error {f['max_tracking_error_rad']:.4g} rad, overshoot "
                      f"{f['overshoot_rad']:.3g} rad, vibration {f['residual_vibration_rad']:.3g} rad p-p, "
                      f"settling {ts}, motor velocity spike {f['motor_velocity_spike_rad_s']:.3g} rad/s")
        fit = s.get("fit_command")
        if fit:
            print(f"  fit-command: reference slowed to {fit['scale']:.4g} x vmax, {fit['scale'] ** 2:.4g} x amax; "
                  f"{fit['duration_s'] * 1e3:.4f} ms instead of {fit['unfitted_duration_s'] * 1e3:.4f} ms "
                  f"(+{fit['cost_s'] * 1e3:.4f} ms)")
    return result.summary


def run(args: argparse.Namespace) -> int:
    """Plan the move from the config file and flags, verify it and write DIR."""
    settings = SCHEMA.load(args.config, args)
    write_plan(Path(args.out), settings, plots=args.plots, quiet=args.quiet, as_json=args.json)
    return 0


def demo(out_dir: Path, quiet: bool) -> None:
    """``servotraj demo``'s belt case: the defaults (configs/belt.toml)."""
    write_plan(Path(out_dir), SCHEMA.defaults(), plots=True, quiet=quiet)
