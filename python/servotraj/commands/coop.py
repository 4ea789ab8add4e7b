"""``servotraj coop``: two arms on a specified cooperative trajectory (thesis Chapter 3), and its demo case."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from typing import Any, Dict

from .. import coop
from ..cli import add_common_output_flags
from ..config import Settings
from ..planner import write_verified

__all__ = ["register", "run", "run_settings", "demo", "demo_min_time", "THESIS_READING"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``servotraj coop`` to the CLI."""
    p = sub.add_parser("coop", help="split a cooperative trajectory between two arms (thesis Ch. 3)",
                       description="Decompose a cooperative trajectory (locus + trapezoidal time law) into "
                                   "complementary joint trajectories of two planar two-link arms, with the "
                                   "single-arm baseline of Appendix E. Writes trajectory.csv, knots.csv, "
                                   "summary.json and plots into DIR.")
    coop.SCHEMA.add_arguments(p)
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


def run_settings(settings: Settings, out: Path, quiet: bool, as_json: bool, plots: bool = True) -> Dict[str, Any]:
    """Plan (with the search's progress on stderr unless ``quiet``), verify and write DIR; print the
    one-line result (or the summary as JSON). Returns the summary written."""
    progress = None if quiet else _Progress()
    written = False
    try:
        summary = write_verified(out, coop.plan(settings, progress=progress), plots=plots)
        written = True
    finally:
        # A failed search or check: the error is then the only line on stderr (no "levels done" before it).
        if progress is not None:
            progress.close(failed=not written)
    if as_json:
        print(json.dumps(summary, indent=2))
    elif not quiet and summary["planner"] == "coop_mintime":
        single = summary["single_arm_min_s"]
        alone = ", ".join(f"{k.upper()} alone " + ("cannot" if v is None else f"{v:.4f} s") for k, v in single.items())
        speedup = summary["speedup_vs_best_single"]
        print(f"coop (min-time): pair {summary['duration_s']:.4f} s; {alone}"
              + ("" if speedup is None else f"; speed-up {speedup:.3f} over the best single arm")
              + f"; planned in {1e3 * summary['planning_time_s']:.0f} ms -> {out}")
    elif not quiet:
        print(f"coop: {summary['duration_s']:.3f} s cooperative, single arm {summary['mono_duration_s']:.3f} s "
              f"(knot-level f) / {summary['mono_duration_sampled_rule_s']:.3f} s (3f on samples); "
              f"errors x {1e3 * summary['max_err_x_m']['cooperative']:.2f} mm vs "
              f"{1e3 * summary['max_err_x_m']['single_arm']:.2f} mm, y "
              f"{1e3 * summary['max_err_y_m']['cooperative']:.2f} mm vs "
              f"{1e3 * summary['max_err_y_m']['single_arm']:.2f} mm; "
              f"{summary['search']['nodes_generated']} nodes, {summary['search']['fold_backs']} fold-backs; "
              f"planned in {1e3 * summary['planning_time_s']:.1f} ms ({1e3 * summary['total_time_s']:.0f} ms with "
              f"baselines) -> {out}")
    return summary


def run(args: argparse.Namespace) -> int:
    """Load the settings (defaults, --config) and plan; exit 0, or raise InputError / NoSolutionError."""
    settings = coop.SCHEMA.load(args.config, args)
    run_settings(settings, Path(args.out), quiet=args.quiet, as_json=args.json, plots=args.plots)
    return 0


#: The thesis's own comparison, as the demo labels the time-law case (Table 3.2, knot level).
THESIS_READING = "the thesis's reading: 2.80 s against 3.60 s at knot level"
#: The demo's min-time cases: folder suffix and [cooperative] vmax (0: no cap; 0.035: Table 3.1's speed).
MIN_TIME_CASES = (("", 0.0), ("_vmax0.035", 0.035))


def demo(out_dir: Path, quiet: bool) -> None:
    """``servotraj demo`` case: the thesis's time-law S case (its reading, labelled so), written like
    ``servotraj coop --out out_dir``."""
    if not quiet:
        print(f"coop (time law, {THESIS_READING}):")
    run_settings(coop.SCHEMA.defaults(), Path(out_dir), quiet=quiet, as_json=False)


def demo_min_time(out_dir: Path, quiet: bool) -> None:
    """``servotraj demo`` case, the answer first: the pair's minimum time against each arm alone under
    the same bounds, without a speed cap (``out_dir``) and with Table 3.1's 0.035 m/s (``out_dir``_vmax0.035)."""
    for suffix, vmax in MIN_TIME_CASES:
        settings = coop.SCHEMA.load(overrides={"cooperative": {"objective": "min-time", "vmax": vmax}})
        folder = Path(out_dir).with_name(Path(out_dir).name + suffix)
        if not quiet:
            print(f"coop min-time, {'no speed cap' if vmax == 0 else f'vmax {vmax:g} m/s'}:")
        run_settings(settings, folder, quiet=quiet, as_json=False)
