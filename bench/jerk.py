"""Jerk-limited planning on issue 13's goal cases: servotraj's time and planning time beside the
acceleration-only planner's, and the issue's reference optimum (direct transcription, NLP).

    .venv/bin/python bench/jerk.py [--repeats N] [--sample-time T] [--json FILE]

:func:`jerk_cases` lists the cases, :func:`jerk_rows` plans them; a side-by-side benchmark (the NLP
reference column of bench/, see /work/wt/briefs/jerk-api.md) calls them with the same limits.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any, Dict, List

from servotraj import make_circle, make_s_locus
from servotraj.mintime import plan_along

#: Issue 13's goals: per-axis amax of the relative motion 1 m/s^2 (two robots: 1 each, relative 2),
#: vmax 0.5 m/s, rest to rest with zero acceleration at both ends; reference optima (s).
_GOALS = [
    # name, locus, robots, amax and jerk per robot, curvature tolerance (m), reference (s), goal
    ("circle r=2cm", "circle", 1, 1.0, 10.0, 0.0, 1.1416, "within 1%"),
    ("circle r=2cm", "circle", 1, 1.0, 50.0, 0.0, 1.0300, "within 1%"),
    ("circle r=2cm", "circle", 1, 1.0, 200.0, 0.0, 1.0152, "within 1%"),
    ("S exact", "s", 1, 1.0, 50.0, 0.0, 0.9960, "within 1%"),
    ("S exact", "s", 1, 1.0, 200.0, 0.0, 0.9660, "within 1%"),
    ("S tol 50um", "s", 1, 1.0, 200.0, 5e-5, 0.8590, ">= 5% faster than S exact (0.8590 at best)"),
    ("S two robots", "s", 2, 1.0, 50.0, 0.0, 0.7165, "within 1%"),
]


def jerk_cases() -> List[Dict[str, Any]]:
    """The goal cases as plain data: name, locus (a servotraj Locus), robots, amax_m_s2 and jerk_m_s3
    per robot and axis, vmax_m_s per robot and axis, curvature_tolerance_m, reference_s, goal."""
    loci = {"circle": make_circle((0.0, 0.0), 0.02), "s": make_s_locus(0.01)}
    out = []
    for name, locus, robots, amax, jerk, tol, ref, goal in _GOALS:
        out.append({"name": name, "locus": loci[locus], "locus_spec": locus, "robots": robots, "amax_m_s2": amax,
                    "jerk_m_s3": jerk, "vmax_m_s": 0.5 / robots, "curvature_tolerance_m": tol, "reference_s": ref,
                    "goal": goal})
    return out


def _plan(case: Dict[str, Any], jerk: float, sample_time: float, repeats: int):
    """The best planning time (wall, of the C++ planner) of ``repeats`` runs, the best CPU time of
    this process for the whole call (steadier on a shared machine), and the last plan."""
    from servotraj.machine import RobotLimits

    lim = RobotLimits((case["amax_m_s2"],) * 2, vmax_m_s=(case["vmax_m_s"],) * 2,
                      jerk_m_s3=(jerk if jerk > 0 else math.inf,) * 2)
    best, best_cpu, p = math.inf, math.inf, None
    for _ in range(max(1, repeats)):
        t0 = time.process_time()
        p = plan_along(case["locus"], amax=case["amax_m_s2"], sample_time=sample_time, robots=case["robots"],
                       robot_a=lim, robot_b=lim, curvature_tolerance=case["curvature_tolerance_m"])
        best_cpu = min(best_cpu, time.process_time() - t0)
        best = min(best, p.planning_time_s)
    return best, best_cpu, p


def jerk_rows(sample_time: float = 0.002, repeats: int = 1) -> List[Dict[str, Any]]:
    """One row per goal case: servotraj's jerk-limited duration_s, planning_time_s, jerk_limit_s
    (certificate) and ratio to reference_s, beside the acceleration-only duration and planning time;
    the planner's work: samples, braking rollouts simulated and their periods (rollout_steps)."""
    rows = []
    for c in jerk_cases():
        t_jerk, cpu_jerk, pj = _plan(c, c["jerk_m_s3"], sample_time, repeats)
        t_acc, cpu_acc, pa = _plan(c, 0.0, sample_time, repeats)
        rows.append({"case": c["name"], "robots": c["robots"], "jerk_m_s3": c["jerk_m_s3"],
                     "relative_jerk_m_s3": c["jerk_m_s3"] * c["robots"],
                     "curvature_tolerance_m": c["curvature_tolerance_m"], "sample_time_s": sample_time,
                     "duration_s": pj.duration_s, "planning_time_s": t_jerk, "jerk_limit_s": pj.jerk_limit_s,
                     "reference_s": c["reference_s"], "over_reference": pj.duration_s / c["reference_s"] - 1.0,
                     "goal": c["goal"], "accel_only_duration_s": pa.duration_s, "accel_only_planning_time_s": t_acc,
                     "planning_time_ratio": t_jerk / t_acc, "planning_cpu_s": cpu_jerk,
                     "accel_only_planning_cpu_s": cpu_acc, "planning_cpu_ratio": cpu_jerk / max(cpu_acc, 1e-9),
                     "samples": len(pj.s),
                     "rollouts": int(pj.stats["steps"]), "rollout_steps": int(pj.stats["rollout_steps"])})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="planning times: the best of N runs (default 3)")
    ap.add_argument("--sample-time", type=float, default=0.002)
    ap.add_argument("--json", metavar="FILE", help="also write the rows as JSON")
    args = ap.parse_args(argv)
    print(f"{'case':<14}{'jerk':>6}{'tol (um)':>9}{'servotraj (s)':>14}{'reference (s)':>14}{'over':>9}"
          f"{'jerk limit (s)':>15}{'accel-only (s)':>15}{'plan (ms)':>11}{'accel-only (ms)':>16}{'ratio':>7}"
          f"{'CPU ratio':>10}{'rollouts':>10}{'per sample':>11}{'mean length':>12}")
    rows = jerk_rows(args.sample_time, args.repeats)
    for r in rows:
        print(f"{r['case']:<14}{r['relative_jerk_m_s3']:>6g}{1e6 * r['curvature_tolerance_m']:>9g}"
              f"{r['duration_s']:>14.4f}{r['reference_s']:>14.4f}{100 * r['over_reference']:>+8.2f}%"
              f"{r['jerk_limit_s']:>15.4f}{r['accel_only_duration_s']:>15.4f}{1e3 * r['planning_time_s']:>11.1f}"
              f"{1e3 * r['accel_only_planning_time_s']:>16.1f}{r['planning_time_ratio']:>7.1f}"
              f"{r['planning_cpu_ratio']:>10.1f}{r['rollouts']:>10d}{r['rollouts'] / r['samples']:>11.2f}"
              f"{r['rollout_steps'] / max(1, r['rollouts']):>12.1f}")
        sys.stdout.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
