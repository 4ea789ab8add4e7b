"""Independent checks of a ``servotraj coop`` plan: numpy on the written samples, own FK.

- every joint's sampled acceleration (second differences, rest before and after) within 3f;
- own FK of the written joint angles reproduces xa, ya, xb, yb within ``fk_tolerance_m``;
- (xc, yc) is the relative motion of the written end effectors, and meets the objective knots;
- (xc, yc) stays within ``objective_tolerance_m`` of the objective trajectory (locus + trapezoid);
- both arms at rest at both ends.
"""
from __future__ import annotations

from typing import Any, List, Mapping

import numpy as np

from . import Check, within

#: Trajectory columns the checks read, and the numbers of summary["limits"] that must be > 0.
COLUMNS = ("t", "alpha_a", "beta_a", "alpha_b", "beta_b", "xa", "ya", "xb", "yb", "xc", "yc")
POSITIVE_LIMITS = ("sample_time", "segment_time", "joint_accel_a", "joint_accel_b", "vmax", "amax",
                   "objective_tolerance_m", "fk_tolerance_m")


def _fk(q: np.ndarray, links, base, mirrored) -> np.ndarray:
    """(3.12) in the arm's own frame, then (3.1) into the common frame."""
    l2, l3 = links
    x = l2 * np.sin(q[:, 0]) + l3 * np.sin(q[:, 0] + q[:, 1])
    y = l2 * np.cos(q[:, 0]) + l3 * np.cos(q[:, 0] + q[:, 1])
    return np.column_stack([base[0] + (-x if mirrored else x), base[1] + y])


def fk_checks(columns: Mapping[str, np.ndarray], lim: Mapping[str, Any], qa: np.ndarray, qb: np.ndarray,
              out: List[Check]) -> tuple:
    """Both arms' own FK against the written end effectors and relative motion (appended to ``out``);
    returns the FK positions (pa, pb) and the relative motion pc they give."""
    pa = _fk(qa, lim["links_a"], lim["base_a"], lim["mirrored_a"])
    pb = _fk(qb, lim["links_b"], lim["base_b"], lim["mirrored_b"])
    wa = np.column_stack([columns["xa"], columns["ya"]])
    wb = np.column_stack([columns["xb"], columns["yb"]])
    tol = float(lim["fk_tolerance_m"])
    out.append(within("own FK of robot A vs written xa, ya (m)", np.abs(pa - wa).max(), tol))
    out.append(within("own FK of robot B vs written xb, yb (m)", np.abs(pb - wb).max(), tol))
    x0 = np.asarray(lim["locus_start"], float)
    pc = x0 + (pa - pa[0]) - (pb - pb[0])
    wc = np.column_stack([columns["xc"], columns["yc"]])
    out.append(within("relative motion of own FK vs written xc, yc (m)", np.abs(pc - wc).max(), tol))
    return pa, pb, pc


def _accel(q: np.ndarray, ts: float) -> np.ndarray:
    padded = np.concatenate([q[:1], q, q[-1:]])
    return np.abs(np.diff(padded, 2, axis=0)) / ts ** 2


def _trapezoid(t: np.ndarray, length: float, vmax: float, amax: float) -> np.ndarray:
    if length <= 0:
        return np.zeros_like(t)
    if length >= vmax ** 2 / amax:
        total, vp = length / vmax + vmax / amax, vmax
    else:
        total, vp = 2 * np.sqrt(length / amax), np.sqrt(length * amax)
    ta = vp / amax
    tc = np.clip(t, 0, total)
    return np.where(tc <= ta, 0.5 * amax * tc ** 2,
                    np.where(tc <= total - ta, 0.5 * amax * ta ** 2 + vp * (tc - ta),
                             length - 0.5 * amax * (total - tc) ** 2))


def _time_law_s(t: np.ndarray, length: float, stops, vmax: float, amax: float) -> np.ndarray:
    """Arc length under rest-to-rest trapezoids between the stops (sharp corners)."""
    edges = [0.0] + [float(x) for x in stops] + [length]
    s = np.zeros_like(t)
    t0 = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        d = b - a
        dur = (d / vmax + vmax / amax) if d >= vmax ** 2 / amax else 2 * np.sqrt(d / amax)
        s = np.where(t >= t0, a + _trapezoid(t - t0, d, vmax, amax), s)
        t0 += dur
    return s


def checks(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> List[Check]:
    """The checks of one coop plan."""
    lim = summary["limits"]
    ts, seg = float(lim["sample_time"]), float(lim["segment_time"])
    t = np.asarray(columns["t"], float)
    qa = np.column_stack([columns["alpha_a"], columns["beta_a"]])
    qb = np.column_stack([columns["alpha_b"], columns["beta_b"]])
    out: List[Check] = []
    for name, q, bound in (("a", qa, lim["joint_accel_a"]), ("b", qb, lim["joint_accel_b"])):
        acc = _accel(q, ts).max(axis=0)
        out.append(within(f"robot {name} max |alpha''| on the samples (rad/s^2)", acc[0], bound * (1 + 1e-9)))
        out.append(within(f"robot {name} max |beta''| on the samples (rad/s^2)", acc[1], bound * (1 + 1e-9)))
    pa, pb, pc = fk_checks(columns, lim, qa, qb, out)
    knots = np.asarray(lim["objective_knots"], float)
    per = int(round(seg / ts))
    idx = np.arange(len(knots)) * per
    ok_idx = idx < len(pc)
    out.append(within("relative motion at the knots vs objective knots (m)",
                      np.linalg.norm(pc[idx[ok_idx]] - knots[ok_idx], axis=1).max(), 1e-7))
    # The objective between knots: the locus under the trapezoid, after the lead-in segment.
    from ..loci import load_locus

    locus = load_locus(str(lim["locus"]), float(lim.get("locus_fillet_m", 0.0)), units=lim.get("locus_units"))
    s = _time_law_s(t - seg, locus.length, lim.get("stops_m", []), float(lim["vmax"]), float(lim["amax"]))
    obj = np.asarray(locus.positions(s), float)
    out.append(within("relative motion vs objective trajectory, all samples (m)",
                      np.linalg.norm(pc - obj, axis=1).max(), float(lim["objective_tolerance_m"])))
    for name, q, bound in (("a", qa, lim["joint_accel_a"]), ("b", qb, lim["joint_accel_b"])):
        v0 = np.abs(q[1] - q[0]).max() / ts
        v1 = np.abs(q[-1] - q[-2]).max() / ts
        # From rest, one sample at the bound moves at most bound * Ts / 2 per sample.
        out.append(within(f"robot {name} joint speed over the first step, from rest (rad/s)", v0, bound * ts))
        out.append(within(f"robot {name} joint speed over the last step, to rest (rad/s)", v1, bound * ts))
    return out
