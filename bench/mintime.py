"""Planning times of the mintime planner on S and V, one and two robots, both variants.

    .venv/bin/python bench/mintime.py [--repeats N] [--sample-time T ...] [--json FILE]

:func:`cases` and :func:`measure` are what a side-by-side benchmark (e.g. against toppra) calls:
each case is (name, locus, amax per robot, robots); ``measure`` returns the best planning time of
N runs with the duration and the optimality gap against the exact time-optimal limit.
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Dict, List, Tuple

from servotraj import make_s_locus, make_v_locus
from servotraj.mintime import VARIANTS, plan_timed


def cases() -> List[Tuple[str, Any, float, int]]:
    """The thesis's cases: S at amax = 1 m/s^2 and V at 0.5 m/s^2, one and two robots."""
    s, v = make_s_locus(0.01), make_v_locus()
    return [("S", s, 1.0, 1), ("S", s, 1.0, 2), ("V", v, 0.5, 1), ("V", v, 0.5, 2)]


def measure(locus, amax: float, robots: int, variant: str = "improved", sample_time: float = 0.002,
            repeats: int = 3) -> Dict[str, Any]:
    """Best-of-``repeats`` planning time (s), duration (s), limit (s), gap and fold-backs of one case."""
    return plan_timed(locus, amax, robots, variant=variant, sample_time=sample_time, repeats=repeats)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sample-time", type=float, nargs="+", default=[0.002, 0.001, 0.0005])
    ap.add_argument("--json", metavar="FILE", help="also write the rows as JSON")
    args = ap.parse_args(argv)
    rows = []
    print(f"{'case':<6}{'robots':>7}{'variant':>10}{'T (ms)':>8}{'duration (s)':>14}{'limit (s)':>11}"
          f"{'gap':>9}{'fold-backs':>12}{'plan (ms)':>11}")
    for T in args.sample_time:
        for variant in VARIANTS:
            for name, locus, amax, robots in cases():
                r = measure(locus, amax, robots, variant, T, args.repeats)
                r["case"] = name
                rows.append(r)
                print(f"{name:<6}{robots:>7}{variant:>10}{1e3 * T:>8.2f}{r['duration_s']:>14.4f}{r['limit_s']:>11.5f}"
                      f"{100 * r['optimality_gap']:>+8.3f}%{r['fold_backs']:>12}{1e3 * r['planning_time_s']:>11.1f}")
                sys.stdout.flush()
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
