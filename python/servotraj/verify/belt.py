"""Independent checks of a belt plan, on the written samples only (numpy, no planner code).

The reference r must respect vmax and amax as the servo sees it (first and second differences of
the samples), start and end at rest at the recorded positions, and reach the target by the
closed-form duration. When the written input u is a shaped reference, u must respect the same limits.
"""
from __future__ import annotations

import math
from typing import Any, List, Mapping

import numpy as np

from . import Check, within
from .limits import difference_checks

__all__ = ["checks", "closed_form_duration", "COLUMNS", "POSITIVE_LIMITS", "FINITE_LIMITS"]

#: Trajectory columns the checks read, and the numbers of summary["limits"] they need.
COLUMNS = ("t", "r", "u")
POSITIVE_LIMITS = ("sample_time", "vmax", "amax")
FINITE_LIMITS = ("start", "distance", "duration_s")


def closed_form_duration(distance: float, vmax: float, amax: float, jerk: float | None) -> float:
    """Minimum rest-to-rest time, recomputed here: trapezoid/triangle, or 7-segment S-curve."""
    d = abs(distance)
    if d == 0:
        return 0.0
    if not jerk:
        return 2 * math.sqrt(d / amax) if d <= vmax * vmax / amax else d / vmax + vmax / amax
    # S-curve: accelerate to the peak velocity v in time t(v) = v/a + a/j if v j >= a^2, else 2 sqrt(v/j);
    # the move is the shortest with v t(v) <= d, plus cruise at vmax for the rest.
    def accel_time(v: float) -> float:
        return v / amax + amax / jerk if v * jerk >= amax * amax else 2 * math.sqrt(v / jerk)
    if vmax * accel_time(vmax) <= d:
        return 2 * accel_time(vmax) + (d - vmax * accel_time(vmax)) / vmax
    lo, hi = 0.0, vmax
    for _ in range(200):  # bisection on the peak velocity: v t(v) = d is increasing in v
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid * accel_time(mid) < d else (lo, mid)
    return 2 * accel_time(0.5 * (lo + hi))


def _limit_checks(name: str, x: np.ndarray, T: float, vmax: float, amax: float, jerk, rnd: float) -> List[Check]:
    return difference_checks(name, x, T, vmax, amax, jerk, rnd, unit="rad")


def checks(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> List[Check]:
    """Checks of trajectory columns t, r, u against summary["limits"]."""
    lim = summary["limits"]
    T, vmax, amax, jerk = lim["sample_time"], lim["vmax"], lim["amax"], lim.get("jerk")
    start, distance = lim["start"], lim["distance"]
    target = start + distance
    t, r, u = (np.asarray(columns[k], dtype=float) for k in ("t", "r", "u"))
    # The CSV keeps 12 significant digits: allow that much rounding on every position.
    rnd = 1e-11 * max(1.0, float(np.max(np.abs(r))), float(np.max(np.abs(u))))
    out: List[Check] = []
    out.append(within("max |t[k] - k T| (s)", np.max(np.abs(t - np.arange(t.size) * T)) if t.size else 0.0,
                      1e-9 * max(1.0, t[-1] if t.size else 1.0)))
    out += _limit_checks("r", r, T, vmax, amax, jerk, rnd)
    out.append(within("|r[0] - start| (rad)", abs(r[0] - start), rnd))
    out.append(within("|r[-1] - target| (rad)", abs(r[-1] - target), rnd))
    if r.size >= 2:
        out.append(within("|r[1] - r[0]|/T at the start (rad/s)", abs(r[1] - r[0]) / T,
                          amax * T / 2 * (1 + 1e-9) + 2 * rnd / T))
        out.append(within("|r[-1] - r[-2]|/T at the end (rad/s)", abs(r[-1] - r[-2]) / T, 2 * rnd / T))
    duration = closed_form_duration(distance, vmax, amax, jerk)
    out.append(within("|duration_s - closed form| (s)", abs(lim["duration_s"] - duration), 1e-9 * max(1.0, duration)))
    k_end = int(math.ceil(duration / T - 1e-9))
    if distance != 0:
        k_end = max(k_end, 1)  # a move shorter than one sample still arrives at sample 1, not 0
    if k_end < r.size:
        out.append(within("max |r - target| after the duration (rad)", np.max(np.abs(r[k_end:] - target)), rnd))
    out.append(within("|u[-1] - target| (rad)", abs(u[-1] - target), 1e-6 * max(1.0, abs(distance))))
    if lim.get("u_within_limits"):
        # The command's own limits (the motor's) when recorded: a fitted reference is slower than them.
        u_vmax, u_amax = lim.get("u_vmax", vmax), lim.get("u_amax", amax)
        out += _limit_checks("u", u, T, float(u_vmax), float(u_amax), lim.get("u_jerk", jerk), rnd)
    return out
