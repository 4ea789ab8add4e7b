"""``servotraj coop``: two arms on a specified cooperative trajectory (thesis Chapter 3)."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..cli import add_common_output_flags
from ..coop import KNOTS_HEADER, SCHEMA, TRAJECTORY_HEADER, plan
from ..errors import NoSolutionError
from ..io import atomic_output, jsonable, write_csv, write_json
from ..verify import verify_plan


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``servotraj coop`` to the CLI."""
    p = sub.add_parser("coop", help="split a cooperative trajectory between two arms (thesis Ch. 3)",
                       description="Decompose a cooperative trajectory (locus + trapezoidal time law) into "
                                   "complementary joint trajectories of two planar two-link arms, with the "
                                   "single-arm baseline of Appendix E. Writes trajectory.csv, knots.csv, "
                                   "summary.json and plots into DIR.")
    SCHEMA.add_arguments(p)
    add_common_output_flags(p, "out/coop", plots=True)
    p.set_defaults(func=run)


class _Progress:
    """The search's progress on stderr (servotraj.progress: tqdm on a terminal, else a short counter)."""

    def __init__(self) -> None:
        self._bar = None

    def __call__(self, level: int, needed: int, nodes: int) -> None:
        from ..progress import Progress

        if self._bar is None:
            self._bar = Progress(needed, "coop search", unit="level")
        self._bar(min(level, needed), needed, nodes=nodes)

    def close(self, failed: bool = False) -> None:
        """End the bar (or print the counter's last line, unless the search ``failed``)."""
        if self._bar is not None:
            if failed:
                self._bar.quiet = True
            self._bar.close()


def run_settings(settings, out: Path, quiet: bool, as_json: bool, plots: bool = True) -> int:
    """Plan, verify, and write DIR atomically; used by the CLI and the demo."""
    progress = None if quiet else _Progress()
    verified = False
    try:
        result = plan(settings, progress=progress)
        columns = result.columns()
        summary = result.summary()
        report = verify_plan(columns, summary)
        if not report.ok:
            worst = "; ".join(c.line() for c in report.failures())
            raise NoSolutionError(f"the plan failed its independent verification: {worst}")
        verified = True
    finally:
        # A failed search or check: the error is then the only line on stderr (no "levels done" before it).
        if progress is not None:
            progress.close(failed=not verified)
    summary["verification"] = [c.__dict__ for c in report.checks]
    with atomic_output(out) as stage:
        write_csv(stage / "trajectory.csv", TRAJECTORY_HEADER, [columns[h] for h in TRAJECTORY_HEADER])
        knots = result.knot_columns()
        write_csv(stage / "knots.csv", KNOTS_HEADER, [knots[h] for h in KNOTS_HEADER])
        write_json(stage / "summary.json", summary)
        if plots:
            from ..plots_coop import write_plots

            write_plots(stage, result)
    if as_json:
        print(json.dumps(jsonable(summary), indent=2))
    elif not quiet:
        print(f"coop: {summary['duration_s']:.3f} s cooperative, single arm {summary['mono_duration_s']:.3f} s "
              f"(knot-level f) / {summary['mono_duration_sampled_rule_s']:.3f} s (3f on samples); "
              f"errors x {1e3 * summary['max_err_x_m']['cooperative']:.2f} mm vs "
              f"{1e3 * summary['max_err_x_m']['single_arm']:.2f} mm, y "
              f"{1e3 * summary['max_err_y_m']['cooperative']:.2f} mm vs {1e3 * summary['max_err_y_m']['single_arm']:.2f} mm; "
              f"{summary['search']['nodes_generated']} nodes, {summary['search']['fold_backs']} fold-backs; "
              f"planned in {1e3 * summary['planning_time_s']:.1f} ms ({1e3 * summary['total_time_s']:.0f} ms with "
              f"baselines) -> {out}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Load the settings (defaults, --config) and plan; exit 0, or raise InputError / NoSolutionError."""
    settings = SCHEMA.load(args.config, args)
    return run_settings(settings, Path(args.out), quiet=args.quiet, as_json=args.json, plots=args.plots)
