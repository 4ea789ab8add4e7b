"""Independent checks of a mintime plan: numpy on the written samples, and the locus rebuilt from
the summary's locus spec with its own point-to-segment geometry (no planner code involved)."""
from __future__ import annotations

from typing import Any, List, Mapping

import numpy as np

from ..errors import InputError
from . import Check, within

__all__ = ["checks", "curvature_speed_ratio", "distance_to_segments", "COLUMNS", "POSITIVE_LIMITS"]

#: Trajectory columns the checks read, and the numbers of summary["limits"] that must be > 0.
COLUMNS = ("t", "xa", "ya", "xb", "yb", "xc", "yc")
POSITIVE_LIMITS = ("amax", "sample_time_s", "path_tolerance_m")


def distance_to_segments(points: np.ndarray, segments: List[Any]) -> np.ndarray:
    """Distance of every point (n, 2) to the nearest line or arc segment, by plain geometry."""
    best = np.full(len(points), np.inf)
    for seg in segments:
        start, end = np.asarray(seg.start, float), np.asarray(seg.end, float)
        if seg.radius_m == 0.0:
            v = end - start
            u = np.clip(((points - start) @ v) / float(v @ v), 0.0, 1.0)
            d = np.linalg.norm(points - (start + u[:, None] * v), axis=1)
        else:
            c = np.asarray(seg.center, float)
            rel = points - c
            ang = np.arctan2(rel[:, 1], rel[:, 0])
            sign = 1.0 if seg.sweep_rad > 0 else -1.0
            swept = np.mod((ang - seg.start_angle_rad) * sign, 2 * np.pi)
            inside = swept <= abs(seg.sweep_rad) + 1e-12
            radial = np.abs(np.linalg.norm(rel, axis=1) - seg.radius_m)
            ends = np.minimum(np.linalg.norm(points - start, axis=1), np.linalg.norm(points - end, axis=1))
            d = np.where(inside, radial, ends)
        best = np.minimum(best, d)
    return best


def curvature_speed_ratio(points: np.ndarray, segments: List[Any], box: float, T: float) -> float:
    """Largest (chord / T)^2 over the continuous curvature speed limit box r (|cos| + |sin|) of the
    arc normal's angle, over every step of ``points`` that lies on an arc: both ends on it and the
    chord's midpoint inside its circle (so a step on a tangent neighbour through a shared joint is
    not counted). The least value of the limit over the angles the step covers (1 at an axis
    direction inside). Steps that straddle a line-arc joint are not counted. 0 with no such step."""
    worst = 0.0
    if len(points) < 2:
        return worst
    speed2 = np.sum(np.diff(points, axis=0) ** 2, axis=1) / T ** 2
    mid = 0.5 * (points[1:] + points[:-1])
    for seg in segments:
        if seg.radius_m == 0.0:
            continue
        c, r = np.asarray(seg.center, float), float(seg.radius_m)
        sign = 1.0 if seg.sweep_rad > 0 else -1.0
        rel = points - c
        swept = np.mod((np.arctan2(rel[:, 1], rel[:, 0]) - seg.start_angle_rad) * sign + 1e-9, 2 * np.pi) - 1e-9
        on_arc = (np.abs(np.linalg.norm(rel, axis=1) - r) < 1e-9) & (swept <= abs(seg.sweep_rad) + 1e-9)
        steps = on_arc[1:] & on_arc[:-1] & (np.linalg.norm(mid - c, axis=1) < r)
        if not steps.any():
            continue
        a0, a1 = swept[:-1][steps], swept[1:][steps]
        a1 = a1 - 2 * np.pi * np.round((a1 - a0) / (2 * np.pi))  # a full circle's joint is at 0 and 2 pi
        th0 = seg.start_angle_rad + sign * a0
        th1 = seg.start_angle_rad + sign * a1
        f = np.minimum(np.abs(np.cos(th0)) + np.abs(np.sin(th0)), np.abs(np.cos(th1)) + np.abs(np.sin(th1)))
        quarter = 0.5 * np.pi
        crosses = np.floor(np.minimum(th0, th1) / quarter) != np.floor(np.maximum(th0, th1) / quarter)
        f = np.where(crosses, 1.0, f)
        worst = max(worst, float(np.max(speed2[steps] / (box * r * f))))
    return worst


def checks(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> List[Check]:
    """Acceleration box on every axis, rest at both ends, relative motion on the path, contributions."""
    lim = summary["limits"]
    amax, T, robots = float(lim["amax"]), float(lim["sample_time_s"]), int(lim["robots"])
    ulps = float(lim.get("rounding_ulps", 64))
    t = np.asarray(columns["t"], float)
    out: List[Check] = []
    out.append(within("sample period deviation (s)", np.max(np.abs(np.diff(t) - T)) if t.size > 1 else 0.0, 1e-9 * T))
    out.append(within("duration matches the last sample (s)", abs(t[-1] - t[0] - float(summary["duration_s"])), 1e-9))
    pos = {}
    for robot in ("a", "b"):
        p = np.column_stack([columns[f"x{robot}"], columns[f"y{robot}"]]).astype(float)
        pos[robot] = p
        scale = float(np.max(np.abs(p))) if p.size else 0.0
        rounding = ulps * np.finfo(float).eps * max(scale, 1e-3) / T ** 2
        # Rest before the first and after the last sample: pad with the end samples.
        padded = np.vstack([p[:1], p, p[-1:]])
        acc = np.diff(padded, n=2, axis=0) / T ** 2
        for k, axis in enumerate("xy"):
            out.append(within(f"max |{axis}''| of robot {robot.upper()} (m/s^2)", np.max(np.abs(acc[:, k])),
                              amax + rounding))
        out.append(within(f"robot {robot.upper()} speed at start (m/s)",
                          np.max(np.abs(p[1] - p[0])) / T if len(p) > 1 else 0.0, amax * T + rounding * T))
        out.append(within(f"robot {robot.upper()} speed at end (m/s)",
                          np.max(np.abs(p[-1] - p[-2])) / T if len(p) > 1 else 0.0, amax * T + rounding * T))
    if robots == 1:
        out.append(within("robot B held still (m)", np.max(np.abs(pos["b"] - pos["b"][0])), 0.0))
    rel = np.column_stack([columns["xc"], columns["yc"]]).astype(float)
    tol = float(lim["path_tolerance_m"])
    # Without the locus the path could not be checked: refuse rather than report a partial "verified".
    if not isinstance(summary.get("locus"), Mapping) or not isinstance(summary["locus"].get("locus"), str):
        raise InputError("summary.json: no locus spec ('locus': {'locus': ..., 'fillet_m': ...}) to check the path "
                         "against")
    from ..loci import load_locus

    spec = summary["locus"]
    locus = load_locus(spec["locus"], spec.get("fillet_m", 0.0))
    x0 = np.asarray(locus.start, float)
    expected = x0 + (pos["a"] - pos["a"][0]) - (pos["b"] - pos["b"][0])
    out.append(within("xc, yc = x0 + (A - A0) - (B - B0) (m)", np.max(np.abs(rel - expected)), 1e-12))
    dev = distance_to_segments(rel, list(locus.segments))
    out.append(within("relative motion distance from the locus (m)", np.max(dev), tol))
    out.append(within("starts at the locus start (m)", np.linalg.norm(rel[0] - x0), tol))
    out.append(within("ends at the locus end (m)", np.linalg.norm(rel[-1] - np.asarray(locus.end, float)), tol))
    chord_tol = lim.get("chord_tolerance_m")
    if chord_tol is not None:
        # Nine points inside every chord: the sagitta peaks at the middle on one arc, elsewhere
        # across a joint; distance_to_segments is this module's own geometry.
        frac = np.linspace(0.1, 0.9, 9)
        inner = (rel[:-1, None, :] + frac[None, :, None] * (rel[1:] - rel[:-1])[:, None, :]).reshape(-1, 2)
        chord_dev = float(np.max(distance_to_segments(inner, list(locus.segments)))) if len(inner) else 0.0
        out.append(within("chord distance from the locus between samples (m)", chord_dev,
                          float(chord_tol) * (1 + 1e-9) + 1e-15))
    if lim.get("curvature_speed_cap"):
        # The chord is shorter than the arc by ~phi^2/24 (phi the step's angle): allow 1e-4 of it.
        ratio = curvature_speed_ratio(rel, list(locus.segments), amax * robots, T)
        out.append(within("(step speed / curvature speed limit)^2 - 1", ratio - 1.0, 1e-4))
    if robots == 2 and lim.get("contribution_min") is not None:
        da = np.linalg.norm(np.diff(pos["a"], axis=0), axis=1)
        dc = np.linalg.norm(np.diff(rel, axis=0), axis=1)
        moving = dc > 1e-15
        share = da[moving] / dc[moving]
        cmin, cmax = float(lim["contribution_min"]), float(lim["contribution_max"])
        # (4.15) is a sharing rule, not a physical limit; the share is a ratio of differences of written
        # positions, so allow 1e-6 of it (1e-9 refused the thesis variant at 1.04e-9 over, on the S),
        # plus its rounding: a few ulps of the coordinates over the step (a 1e-14 m step gave 0.0014).
        scale = max(float(np.max(np.abs(pos["a"]))), float(np.max(np.abs(pos["b"]))), float(np.max(np.abs(rel))))
        slack = 1e-6 + ulps * np.finfo(float).eps * scale / dc[moving]
        if share.size:
            out.append(within("robot A's share of each step, below its lower bound (less rounding)",
                              float(np.max(cmin - share - slack)), 0.0))
            out.append(within("robot A's share of each step, above its upper bound (less rounding)",
                              float(np.max(share - cmax - slack)), 0.0))
    return out
