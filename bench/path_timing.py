"""Part 3: minimum time along a path, servotraj mintime against toppra.

toppra gets an exact path (bench/locus_path.py: the Locus's own lines and arcs, no spline fit),
one ``JointAccelerationConstraint`` with the per-axis box, the ``seidel`` solver wrapper and the
``ParametrizeConstAccel`` parametrizer, from rest to rest. Its gridpoints are uniform in arc
length plus every segment joint and a point just either side of it (the curvature jumps there); the
headline uses HEADLINE_GRID of them, and a sweep shows how its duration moves as the grid is refined.

toppra's forward pass keeps only 0.9999 of each step's reachable squared speed (and subtracts a
tiny constant), so refining the grid does not converge to the limit: past some grid its duration
rises again. That is measured here as it is, not tuned away.

One robot: the box is a per axis. Two robots: the relative motion can have 2a per axis, so toppra
and the limit use a box of 2a (docs/assumptions.md), and servotraj plans two robots at a each.
The limit comes from servotraj's exact time-optimal reference solver (grid refined until it
converges). servotraj plans at T = 2 ms.
"""
from __future__ import annotations

import time
from typing import Dict, List, Optional

import numpy as np

import adapters
from common import (MEASURED, NOT_MEASURED, UNAVAILABLE, Unavailable, anchor_label, best_of, check_size,
                    import_anchor, missing, row, speedup)

SECTION = "minimum time along a path"
#: 300 gridpoints: where toppra lands within 0.5% of the limit (issue 12 item 8: equal precision).
HEADLINE_GRID = 300
#: Gridpoints also sit this fraction of the length either side of every segment joint, so that toppra
#: sees the curvature on both sides of a jump (at the joint itself the path reports the incoming side).
JOINT_EPS = 1e-7
SWEEP = {"full": (100, 300, 1000, 3000, 10000, 30000, 100000), "quick": (100, 1000, 10000), "tiny": (50,)}
REPEATS = {"full": 5, "quick": 3, "tiny": 1}
#: Both sides repeat until they have run this long (s), so that the best time is not one noisy run.
MIN_TIME_S = {"full": 0.5, "quick": 0.5, "tiny": 0.0}
SAMPLE_TIME_S = 0.002
GOAL_SPEEDUP = 10.0
GOAL_GAP = 0.005
#: docs/assumptions.md reference limits (two methods agreeing within 0.05%), for a cross-check.
NOTES_LIMITS = {("S", 1.0): 0.85397, ("S", 2.0): 0.60385, ("V", 0.5): 1.2106, ("V", 1.0): 0.85605}


#: The name ``servotraj mintime --locus`` takes for each benchmarked locus (the same path).
CLI_LOCUS = {"S": "s", "V": "v", "circle r=2cm": "circle", "rounded rectangle 10x5cm r=1cm": "rectangle"}


def loci():
    """(name, locus, per-robot amax m/s^2) of the benchmarked paths."""
    import servotraj as st
    return [
        ("S", st.make_s_locus(0.01), 1.0),
        ("V", st.make_v_locus(), 0.5),
        ("circle r=2cm", st.make_circle([0.0, 0.0], 0.02), 1.0),
        ("rounded rectangle 10x5cm r=1cm", st.make_rounded_rectangle(0.10, 0.05, 0.01), 1.0),
    ]


def toppra_solve(locus, box: float, gridpoints: int):
    """toppra's rest-to-rest time (s) in the per-axis box, and the trajectory (None if it failed)."""
    toppra = import_anchor("toppra")
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from locus_path import toppra_path
    toppra.setup_logging("WARNING")
    path = toppra_path(locus)
    joints = path.inner.joints()
    eps = JOINT_EPS * locus.length
    gp = np.union1d(np.linspace(0.0, locus.length, gridpoints), np.concatenate([joints - eps, joints, joints + eps]))
    pc = constraint.JointAccelerationConstraint(np.array([[-box, box], [-box, box]]))
    inst = algo.TOPPRA([pc], path, gridpoints=gp, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel")
    traj = inst.compute_trajectory(0.0, 0.0)
    return (None if traj is None else float(traj.duration)), traj


def toppra_accel_excess(traj, box: float, samples: int = 20000) -> float:
    """Largest sampled |axis acceleration| of toppra's trajectory over the box, minus 1."""
    ts = np.linspace(0.0, traj.duration, samples)
    acc = np.asarray(traj(ts, 2))
    return float(np.abs(acc).max() / box - 1.0)


def _plan_one_thread(locus, amax: float, robots: int):
    """mintime.plan_along with its certificate, all in the calling thread's core call."""
    from servotraj import mintime
    return mintime.plan_along(locus, amax=amax, sample_time=SAMPLE_TIME_S, robots=robots, certificate=True,
                              certificate_beside_plan=False)


def best_cpu_of(fn, repeats: int) -> float:
    """Best CPU time of the process (every thread) over ``repeats`` calls of fn (s)."""
    best = float("inf")
    for _ in range(max(1, repeats)):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def _gap(duration: Optional[float], limit: Optional[float]) -> Optional[float]:
    return None if duration is None or limit is None else duration / limit - 1.0


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of part 3."""
    check_size(size)
    reps = REPEATS[size]
    headline = HEADLINE_GRID if size != "tiny" else SWEEP["tiny"][0]
    rows: List[Dict[str, object]] = []
    cases = loci() if size != "tiny" else loci()[:1]
    try:
        import_anchor("toppra")
        t_label = anchor_label("toppra")
        t_err = None
    except Unavailable as e:
        t_label, t_err = "toppra", str(e)
        rows.append(missing(SECTION, "all", "toppra side", t_err, anchor="toppra", status=UNAVAILABLE))

    for name, locus, amax in cases:
        for robots in (1, 2):
            box = amax * robots
            case = f"{name}, {robots} robot{'s' if robots > 1 else ''}, a={amax:g}, box {box:g} m/s^2"
            # the limit, from servotraj's reference solver
            try:
                lim = adapters.time_optimal_limit(locus, box)
                limit = lim["limit_s"]
                note = f"grid step {lim['grid_step_m']:.2e} m"
                ref = NOTES_LIMITS.get((name, box))
                if ref is not None:
                    note += f"; docs/assumptions.md: {ref:g} s ({(limit / ref - 1) * 100:+.3f}%)"
                rows.append(row(SECTION, case, "limit (exact time-optimal reference)", unit="s",
                                servotraj=limit, note=note))
            except Unavailable as e:
                limit = None
                rows.append(missing(SECTION, case, "limit (exact time-optimal reference)", str(e)))

            # servotraj mintime
            try:
                dur, _ = adapters.mintime_plan(locus, amax, robots, SAMPLE_TIME_S)
                # Timed: the call users make, plan and certificate (mintime.plan_along, as the CLI runs it).
                t_st = best_of(lambda locus=locus, amax=amax, robots=robots: adapters.mintime_plan(
                    locus, amax, robots, SAMPLE_TIME_S, certificate=True), reps, min_time_s=MIN_TIME_S[size])
                cpu_st = best_cpu_of(lambda locus=locus, amax=amax, robots=robots: adapters.mintime_plan(
                    locus, amax, robots, SAMPLE_TIME_S, certificate=True), reps)
            except Unavailable as e:
                dur = t_st = cpu_st = None
                rows.append(missing(SECTION, case, "servotraj mintime", str(e), anchor=t_label))

            # The same call in one thread (the certificate before the steps, not beside them), wall and CPU.
            t_one = cpu_one = None
            if dur is not None:
                t_one = best_of(lambda locus=locus, amax=amax, robots=robots: _plan_one_thread(
                    locus, amax, robots), reps, min_time_s=MIN_TIME_S[size])
                cpu_one = best_cpu_of(lambda locus=locus, amax=amax, robots=robots: _plan_one_thread(
                    locus, amax, robots), reps)

            # The CLI's call: mintime.plan on settings naming the locus (adds loading and the sample-count guard).
            t_cli = None
            if dur is not None and name in CLI_LOCUS:
                d_cli, _ = adapters.mintime_plan_settings(CLI_LOCUS[name], amax, robots, SAMPLE_TIME_S)
                assert d_cli == dur, f"mintime.plan and plan_along disagree on {case}: {d_cli} s, {dur} s"
                t_cli = best_of(lambda name=name, amax=amax, robots=robots: adapters.mintime_plan_settings(
                    CLI_LOCUS[name], amax, robots, SAMPLE_TIME_S), reps, min_time_s=MIN_TIME_S[size])

            # the thesis's literal rules, for reference (same planner, --variant thesis)
            try:
                d_th, _ = adapters.mintime_plan(locus, amax, robots, SAMPLE_TIME_S, variant="thesis")
                rows.append(row(SECTION, case, "servotraj thesis variant: duration / limit - 1", unit="1",
                                servotraj=_gap(d_th, limit) if limit is not None else None,
                                status=MEASURED if limit is not None else NOT_MEASURED,
                                note=f"duration {d_th:.6g} s (steps a-w taken literally)"))
            except Unavailable:
                pass
            except Exception as e:  # the literal rules may fail on a locus the thesis never tried
                rows.append(missing(SECTION, case, "servotraj thesis variant", f"{type(e).__name__}: {e}"))

            # toppra at the headline grid
            t_dur = t_tp = excess = None
            if t_err is None:
                t_dur, traj = toppra_solve(locus, box, headline)
                t_tp = best_of(lambda locus=locus, box=box: toppra_solve(locus, box, headline), reps,
                               min_time_s=MIN_TIME_S[size])
                if traj is not None:
                    excess = toppra_accel_excess(traj, box)

            if dur is not None or t_dur is not None:
                rows.append(row(SECTION, case, "duration", unit="s", servotraj=dur, anchor=t_label,
                                anchor_value=t_dur, status=MEASURED,
                                note=f"servotraj at T = {SAMPLE_TIME_S * 1e3:g} ms; toppra on {headline} gridpoints"))
            if limit is not None:
                g_st, g_tp = _gap(dur, limit), _gap(t_dur, limit)
                if g_st is not None or g_tp is not None:
                    rows.append(row(SECTION, case, "duration / limit - 1", unit="1", servotraj=g_st, anchor=t_label,
                                    anchor_value=g_tp,
                                    note=f"goal for servotraj: |gap| <= {GOAL_GAP:g}; below 0 by about "
                                    f"T/duration = {SAMPLE_TIME_S / dur * 100 if dur else float('nan'):.2f}% is "
                                    "the sampled problem's one-sample head start"))
            if excess is not None:
                rows.append(row(SECTION, case, "toppra sampled max |axis accel| / box - 1", unit="1",
                                anchor=t_label, anchor_value=excess,
                                note="> 0: toppra's plan exceeds the box between its gridpoints"))
            if t_st is not None or t_tp is not None:
                sp = speedup(t_tp, t_st)
                rows.append(row(SECTION, case, "planning time", unit="ms",
                                servotraj=None if t_st is None else t_st * 1e3, anchor=t_label,
                                anchor_value=None if t_tp is None else t_tp * 1e3, ratio=sp,
                                status=MEASURED if sp is not None else NOT_MEASURED,
                                note="speed-up = toppra / servotraj; best of >= %d runs and >= %g s; servotraj: "
                                "the whole mintime.plan_along call with its certificate (beside the steps, in a "
                                "second thread; CPU time of both threads %.3f ms)" % (reps, MIN_TIME_S[size],
                                                                                       cpu_st * 1e3)))
                if t_one is not None:
                    rows.append(row(SECTION, case, "planning time, one thread (certificate before the steps)",
                                    unit="ms", servotraj=t_one * 1e3, anchor=t_label,
                                    anchor_value=None if t_tp is None else t_tp * 1e3, ratio=speedup(t_tp, t_one),
                                    status=MEASURED if t_tp is not None else NOT_MEASURED,
                                    note=f"certificate_beside_plan=False; CPU time {cpu_one * 1e3:.3f} ms (best of "
                                    f">= {reps}); the row above runs the certificate in a second thread; same run"))
                if t_cli is not None:
                    rows.append(row(SECTION, case, "planning time, mintime.plan (the CLI's call)", unit="ms",
                                    servotraj=t_cli * 1e3, anchor=t_label,
                                    anchor_value=None if t_tp is None else t_tp * 1e3, ratio=speedup(t_tp, t_cli),
                                    status=MEASURED if t_tp is not None else NOT_MEASURED,
                                    note=f"settings locus = {CLI_LOCUS[name]!r}: load, sample-count guard, plan and "
                                    "certificate; same run as the row above"))
                if sp is not None and limit is not None and dur is not None:
                    met = sp >= GOAL_SPEEDUP and abs(_gap(dur, limit)) <= GOAL_GAP
                    rows.append(row(SECTION, case, "goal: >= 10x faster than toppra and within 0.5% of the limit",
                                    servotraj=float(met), anchor=t_label, ratio=sp,
                                    note=("met" if met else "NOT met") +
                                    f" (speed-up {sp:.1f}x, gap {_gap(dur, limit) * 100:+.3f}%)"))

            # toppra's convergence as its grid is refined (one robot only: the two-robot case is the
            # same problem at another box)
            if t_err is None and robots == 1:
                for n in SWEEP[size]:
                    t0 = time.perf_counter()
                    d_n, _ = toppra_solve(locus, box, n)
                    dt = time.perf_counter() - t0
                    g = _gap(d_n, limit)
                    rows.append(row(SECTION, case, f"toppra duration on {n} gridpoints", unit="s",
                                    anchor=t_label, anchor_value=d_n,
                                    ratio=g, note=("ratio column = duration / limit - 1; " if g is not None else "")
                                    + f"one solve {dt * 1e3:.1f} ms"))
    return rows


def ratio_table(rows: List[Dict[str, object]]) -> str:
    """The per-locus summary of ``run``'s rows: servotraj's call (certificate beside the steps, and in
    one thread) against toppra at the headline grid, same run, with each gap to the limit."""
    by_case: Dict[str, Dict[str, Dict[str, object]]] = {}
    for r in rows:
        by_case.setdefault(str(r["case"]), {})[str(r["quantity"])] = r
    lines = [f"{'case':<58}{'servotraj ms':>13}{'1 thread ms':>12}{'toppra ms':>10}{'speed-up':>9}{'1 thread':>9}"
             f"{'gap':>9}{'toppra gap':>11}"]

    def num(r, key, fmt):
        v = None if r is None else r.get(key)
        return format(v, fmt) if isinstance(v, float) else "-"

    for case, q in by_case.items():
        t, one, gap = q.get("planning time"), q.get("planning time, one thread (certificate before the steps)"), \
            q.get("duration / limit - 1")
        if t is None:
            continue
        lines.append(f"{case:<58}{num(t, 'servotraj', '13.3f')}{num(one, 'servotraj', '12.3f')}"
                     f"{num(t, 'anchor_value', '10.2f')}{num(t, 'ratio', '8.1f')}x{num(one, 'ratio', '8.1f')}x"
                     f"{num(gap, 'servotraj', '+9.2%')}{num(gap, 'anchor_value', '+11.2%')}")
    return "\n".join(lines)


if __name__ == "__main__":
    import argparse
    import sys
    ap = argparse.ArgumentParser(description="mintime against toppra: the per-locus ratio table")
    ap.add_argument("--size", default="full", choices=sorted(REPEATS))
    print(ratio_table(run(ap.parse_args(sys.argv[1:]).size)))
