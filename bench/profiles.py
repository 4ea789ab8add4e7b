"""Part 1: random rest-to-rest 1-D profiles against Ruckig at max_jerk = inf.

The problems: distances with random sign and a log-uniform magnitude from 1e-4 to 2 rad (so
both triangles and trapezoids occur), vmax log-uniform in [1, 50] rad/s, amax log-uniform in
[100, 1e4] rad/s^2, random start positions. Ruckig with an infinite jerk limit plans the same
minimum-time trapezoid, so the durations must agree to rounding.

Timing: Ruckig has no batch API, so its time per profile is one ``calculate`` call from Python
per problem over the whole batch, best of several passes. servotraj is timed the same way for
single calls (``plan_trapezoid``), and through its vectorised call for the batch.
"""
from __future__ import annotations

import math
from typing import Dict, List

import numpy as np

import adapters
from common import (MEASURED, NOT_MEASURED, UNAVAILABLE, Unavailable, anchor_label, best_of, check_size,
                    import_anchor, missing, row, speedup)

SECTION = "1-D profiles"
COUNTS = {"full": 10_000, "quick": 2_000, "tiny": 50}
REPEATS = {"full": 5, "quick": 3, "tiny": 1}


def problems(n: int, seed: int = 5) -> Dict[str, np.ndarray]:
    """n random rest-to-rest problems (start, distance, vmax, amax), reproducible from seed."""
    rng = np.random.default_rng(seed)
    sign = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    return {
        "start": rng.uniform(-3.0, 3.0, n),
        "distance": sign * 10.0 ** rng.uniform(-4.0, math.log10(2.0), n),
        "vmax": 10.0 ** rng.uniform(0.0, math.log10(50.0), n),
        "amax": 10.0 ** rng.uniform(2.0, 4.0, n),
    }


def closed_form(distance: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> np.ndarray:
    """Minimum rest-to-rest time (docs/assumptions.md): 2 sqrt(d/a) if d <= v^2/a, else d/v + v/a."""
    d = np.abs(distance)
    return np.where(d <= vmax ** 2 / amax, 2.0 * np.sqrt(d / amax), d / vmax + vmax / amax)


def ruckig_durations(p: Dict[str, np.ndarray]):
    """Durations from Ruckig (one calculate per problem) and a callable that replans them all."""
    ruckig = import_anchor("ruckig")
    inp = ruckig.InputParameter(1)
    otg = ruckig.Ruckig(1)
    traj = ruckig.Trajectory(1)
    inp.max_jerk = [math.inf]
    start, dist, vmax, amax = (p[k].tolist() for k in ("start", "distance", "vmax", "amax"))
    n = len(start)
    out = np.empty(n)
    working = ruckig.Result.Working

    def plan_all():
        for i in range(n):
            inp.current_position = [start[i]]
            inp.target_position = [start[i] + dist[i]]
            inp.max_velocity = [vmax[i]]
            inp.max_acceleration = [amax[i]]
            if otg.calculate(inp, traj) != working:
                raise RuntimeError(f"ruckig failed on problem {i}")
            out[i] = traj.duration
        return out

    plan_all()
    return out.copy(), plan_all


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of part 1."""
    check_size(size)
    n, reps = COUNTS[size], REPEATS[size]
    p = problems(n)
    case = f"{n} random problems"
    rows: List[Dict[str, object]] = []
    ref = closed_form(p["distance"], p["vmax"], p["amax"])

    try:
        r_dur, r_plan = ruckig_durations(p)
        r_label = anchor_label("ruckig")
        r_time = best_of(r_plan, reps) / n
    except Unavailable as e:
        r_dur = r_plan = r_time = None
        r_label = "ruckig"
        rows.append(missing(SECTION, case, "Ruckig side", str(e), anchor="ruckig", status=UNAVAILABLE))

    if r_dur is not None:
        rel = np.abs(r_dur - ref) / ref
        rows.append(row(SECTION, case, "max relative duration difference, bench closed form vs Ruckig",
                        servotraj=float(rel.max()), anchor=r_label, unit="1",
                        note="sanity check of the problem set (numpy closed form, not servotraj)"))

    # servotraj, single Python calls
    try:
        plan = adapters.trapezoid_single_fn()
        start, dist, vmax, amax = (p[k].tolist() for k in ("start", "distance", "vmax", "amax"))
        s_single = np.empty(n)

        def plan_all_single():
            for i in range(n):
                s_single[i] = plan(start[i], dist[i], vmax[i], amax[i]).duration_s
            return s_single

        plan_all_single()
        single = s_single.copy()
        t_single = best_of(plan_all_single, reps) / n
    except Unavailable as e:
        single = t_single = None
        rows.append(missing(SECTION, case, "servotraj single-call profiles", str(e), anchor=r_label))

    try:
        batch = adapters.trapezoid_batch(p["distance"], p["vmax"], p["amax"])
        t_batch = best_of(lambda: adapters.trapezoid_batch(p["distance"], p["vmax"], p["amax"]), max(reps, 5)) / n
    except Unavailable as e:
        batch = t_batch = None
        rows.append(missing(SECTION, case, "servotraj vectorised profiles", str(e), anchor=r_label))

    goal = 1e-9
    for label, dur in (("single call", single), ("vectorised", batch)):
        if dur is None:
            continue
        if r_dur is not None:
            rel = float((np.abs(dur - r_dur) / r_dur).max())
            rows.append(row(SECTION, case, f"max relative duration difference vs Ruckig ({label})",
                            servotraj=rel, anchor=r_label, unit="1",
                            note=f"goal <= {goal:g}: {'met' if rel <= goal else 'NOT met'}"))
        else:
            rel = float((np.abs(dur - ref) / ref).max())
            rows.append(row(SECTION, case, f"max relative duration difference vs closed form ({label})",
                            servotraj=rel, unit="1", note="Ruckig unavailable; against the numpy closed form"))

    if t_single is not None or r_time is not None:
        rows.append(row(SECTION, case, "time per profile, one Python call each",
                        unit="us", servotraj=None if t_single is None else t_single * 1e6,
                        anchor=r_label, anchor_value=None if r_time is None else r_time * 1e6,
                        ratio=speedup(r_time, t_single),
                        status=MEASURED if t_single is not None and r_time is not None else NOT_MEASURED,
                        note="speed-up = Ruckig / servotraj; best of %d passes" % reps))
    if t_batch is not None:
        rows.append(row(SECTION, case, "time per profile, vectorised batch (Ruckig: one call each)",
                        unit="us", servotraj=t_batch * 1e6, anchor=r_label,
                        anchor_value=None if r_time is None else r_time * 1e6, ratio=speedup(r_time, t_batch),
                        status=MEASURED if r_time is not None else NOT_MEASURED,
                        note="Ruckig has no batch call; speed-up = Ruckig / servotraj"))
    return rows
