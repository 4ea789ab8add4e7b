"""``servotraj belt``: plan, compensate, simulate and verify one belt-drive move (thesis Ch. 2)."""
from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any, Dict

from .. import belt
from ..cli import add_common_output_flags
from ..planner import write_verified

__all__ = ["register", "run", "demo"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``belt`` subcommand to ``sub``."""
    p = sub.add_parser("belt", help="belt drive: minimum-time move, compensator F = H/G_L, 4th-order simulation",
                       description="Plan a rest-to-rest minimum-time move for the belt drive of thesis Ch. 2, "
                                   "compensate it with F = H/G_L (or an input shaper), simulate the 4th-order "
                                   "model and write DIR/trajectory.csv, DIR/summary.json and plots.")
    belt.SCHEMA.add_arguments(p)
    add_common_output_flags(p, "out/belt")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.set_defaults(func=run)


def _print(s: Dict[str, Any], out: Path) -> None:
    print(f"belt: {s['profile']} of {s['distance_rad']:g} rad in {s['duration_s'] * 1e3:.4f} ms, "
          f"input {s['input']}, verified ({len(s['verification'])} checks) -> {out}")
    for name in ("compensated", "uncompensated", "rigid_compensated", "shaped"):
        if name in s:
            f = s[name]
            ts = "not settled" if f["settling_time_s"] is None else f"{f['settling_time_s'] * 1e3:.1f} ms"
            print(f"  {name:18s} max error {f['max_tracking_error_rad']:.4g} rad, overshoot "
                  f"{f['overshoot_rad']:.3g} rad, vibration {f['residual_vibration_rad']:.3g} rad p-p, "
                  f"settling {ts}, motor velocity spike {f['motor_velocity_spike_rad_s']:.3g} rad/s")


def run(args: argparse.Namespace) -> int:
    """Plan the move from the config file and flags, verify it and write DIR."""
    settings = belt.SCHEMA.load(args.config, args)
    out = Path(args.out)
    summary = write_verified(out, belt.plan(settings), plots=not args.no_plots)
    if args.json:
        print(json.dumps(summary, indent=2))
    elif not args.quiet:
        _print(summary, out)
    return 0


def demo(out_dir: Path, quiet: bool) -> None:
    """``servotraj demo``'s belt case: the defaults (configs/belt.toml)."""
    out = Path(out_dir)
    summary = write_verified(out, belt.plan(belt.SCHEMA.defaults()))
    if not quiet:
        _print(summary, out)
