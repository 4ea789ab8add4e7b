"""Jerk-limited planning on issue 13's goal cases: servotraj's time and planning time beside the
acceleration-only planner's, the issue's reference optimum, and the independent NLP (bench/nlp_jerk.py,
CasADi + IPOPT) solved in the same run.

    .venv/bin/python bench/jerk.py [--repeats N] [--sample-time T] [--nlp-grids N ...] [--no-nlp] [--json FILE]

:func:`jerk_cases` lists the cases, :func:`jerk_rows` plans them (and, given NLP grids, solves the NLP
of each case with an exact path); bench/jerk_vs_nlp.py is the same comparison as rows of `make bench`.
All planning times are CPU times of this process (best of --repeats), servotraj's call being the one
users make: ``mintime.plan_along`` with its certificate.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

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


def _nlp_case(case: Dict[str, Any]):
    """bench/nlp_jerk.py's case with the same path and limits (None for a smoothed path: the NLP
    follows the programmed arcs only)."""
    import nlp_jerk

    if case["curvature_tolerance_m"] > 0.0:
        return None
    rel = case["jerk_m_s3"] * case["robots"]
    for c in nlp_jerk.cases():
        if (c.limits.jerk == rel and c.robots == case["robots"]
                and c.name.startswith("circle" if case["locus_spec"] == "circle" else "S")):
            return c
    return None


def _nlp(case: Dict[str, Any], grids: Sequence[int]) -> Optional[Dict[str, Any]]:
    """The NLP's optimum and CPU times on ``grids`` (warm-started grid to grid, as nlp_jerk runs it)."""
    import nlp_jerk

    c = _nlp_case(case)
    if c is None:
        return None
    ref = nlp_jerk.reference(c.name, c.arcs, c.limits, grids)
    return {"nlp_case": c.name, "nlp_s": ref.best_s, "nlp_finest_s": ref.finest_s, "nlp_finest_n": ref.finest_n,
            "nlp_converged": ref.ok, "nlp_cpu_s": ref.cpu_s, "nlp_ladder_cpu_s": sum(g.cpu_s for g in ref.solves),
            "nlp_coarsest_n": ref.solves[0].n, "nlp_coarsest_s": ref.solves[0].time_s,
            "nlp_coarsest_cpu_s": ref.solves[0].cpu_s,
            "nlp_grids": [{"n": g.n, "time_s": g.time_s, "cpu_s": g.cpu_s, "iterations": g.iterations, "ok": g.ok}
                          for g in ref.solves]}


def jerk_rows(sample_time: float = 0.002, repeats: int = 1,
              nlp_grids: Optional[Sequence[int]] = None) -> List[Dict[str, Any]]:
    """One row per goal case: servotraj's jerk-limited duration_s, planning_time_s, jerk_limit_s
    (certificate) and ratio to reference_s, beside the acceleration-only duration and planning time;
    the planner's work: samples, braking rollouts simulated and their periods (rollout_steps). With
    ``nlp_grids`` (CasADi installed) also the NLP's optimum and CPU times on those grids, and
    nlp_speedup = NLP CPU of its finest grid / servotraj's planning CPU."""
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
        nlp = _nlp(c, nlp_grids) if nlp_grids else None
        if nlp is not None:
            nlp["nlp_speedup"] = nlp["nlp_cpu_s"] / max(cpu_jerk, 1e-9)
            nlp["nlp_ladder_speedup"] = nlp["nlp_ladder_cpu_s"] / max(cpu_jerk, 1e-9)
            nlp["nlp_coarsest_speedup"] = nlp["nlp_coarsest_cpu_s"] / max(cpu_jerk, 1e-9)
            rows[-1].update(nlp)
    return rows


def _fmt(v: Optional[float], spec: str, width: int) -> str:
    return f"{'-':>{width}}" if v is None else f"{v:>{width}{spec}}"


def main(argv=None) -> int:
    import nlp_jerk

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="planning times: the best of N runs (default 3)")
    ap.add_argument("--sample-time", type=float, default=0.002)
    ap.add_argument("--nlp-grids", type=int, nargs="+", default=list(nlp_jerk.ISSUE_GRIDS),
                    help="intervals per phase of the NLP ladder (default: the issue's, "
                    + " ".join(map(str, nlp_jerk.ISSUE_GRIDS)) + ")")
    ap.add_argument("--no-nlp", action="store_true", help="skip the NLP (CasADi) columns")
    ap.add_argument("--json", metavar="FILE", help="also write the rows as JSON")
    args = ap.parse_args(argv)
    grids = None
    if not args.no_nlp:
        try:
            import casadi  # noqa: F401
            grids = args.nlp_grids
        except ImportError:
            print("bench/jerk.py: casadi is not installed (make bench-deps): no NLP columns", file=sys.stderr)
    rows = jerk_rows(args.sample_time, args.repeats, grids)
    # The issue's table: durations, and planning CPU against the acceleration-only planner and the NLP.
    print(f"{'case':<14}{'jerk':>6}{'tol (um)':>9}{'servotraj (s)':>14}{'reference (s)':>14}{'over':>9}"
          f"{'NLP here (s)':>13}{'jerk limit (s)':>15}{'plan CPU (ms)':>14}{'x accel-only':>13}{'NLP CPU (ms)':>13}"
          f"{'NLP / servotraj':>16}")
    for r in rows:
        nlp_ms = None if "nlp_cpu_s" not in r else 1e3 * r["nlp_cpu_s"]
        print(f"{r['case']:<14}{r['relative_jerk_m_s3']:>6g}{1e6 * r['curvature_tolerance_m']:>9g}"
              f"{r['duration_s']:>14.4f}{r['reference_s']:>14.4f}{100 * r['over_reference']:>+8.2f}%"
              f"{_fmt(r.get('nlp_s'), '.4f', 13)}{r['jerk_limit_s']:>15.4f}{1e3 * r['planning_cpu_s']:>14.1f}"
              f"{r['planning_cpu_ratio']:>13.1f}{_fmt(nlp_ms, '.0f', 13)}"
              f"{_fmt(r.get('nlp_speedup'), '.0f', 15)}{'' if 'nlp_speedup' not in r else 'x'}")
    print("\nplan CPU: servotraj's plan_along with its certificate, best of the repeats; x accel-only: its ratio to "
          "the acceleration-only plan of the same case (goal <= 10); NLP CPU: the NLP's finest grid (goal NLP / "
          "servotraj >= 100).")
    print(f"\n{'case':<14}{'jerk':>6}{'plan (ms)':>11}{'accel-only (ms)':>16}{'accel-only CPU (ms)':>20}"
          f"{'wall ratio':>11}{'rollouts':>10}{'per sample':>11}{'mean length':>12}")
    for r in rows:
        print(f"{r['case']:<14}{r['relative_jerk_m_s3']:>6g}{1e3 * r['planning_time_s']:>11.1f}"
              f"{1e3 * r['accel_only_planning_time_s']:>16.1f}{1e3 * r['accel_only_planning_cpu_s']:>20.2f}"
              f"{r['planning_time_ratio']:>11.1f}{r['rollouts']:>10d}{r['rollouts'] / r['samples']:>11.2f}"
              f"{r['rollout_steps'] / max(1, r['rollouts']):>12.1f}")
    if grids:
        print(f"\nNLP (CasADi {nlp_jerk.casadi_version()}, IPOPT {nlp_jerk.IPOPT_SUMMARY}), CPU per grid "
              "(N intervals per phase; each grid warm-started from the last, the first from a septic profile):")
        for r in rows:
            if "nlp_grids" not in r:
                continue
            per = ", ".join(f"N={g['n']}: {g['time_s']:.5f} s, {g['iterations']} it, {1e3 * g['cpu_s']:.0f} ms"
                            + ("" if g["ok"] else " (not converged)") for g in r["nlp_grids"])
            print(f"  {r['nlp_case']}: {per}; ladder {1e3 * r['nlp_ladder_cpu_s']:.0f} ms "
                  f"({r['nlp_ladder_speedup']:.0f}x servotraj), the cold N={r['nlp_coarsest_n']} solve alone "
                  f"{r['nlp_coarsest_speedup']:.0f}x")
    sys.stdout.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
