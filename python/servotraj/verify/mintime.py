"""Independent checks of a mintime plan: numpy on the written samples, and the locus rebuilt from
the summary's locus spec with its own point-to-segment geometry (no planner code involved)."""
from __future__ import annotations

from typing import Any, Callable, Iterable, List, Mapping, Optional

import numpy as np

from ..errors import InputError
from . import Check, within
from .limits import least_box_factor, signed_share_excess, third_difference_check

__all__ = ["checks", "checks_streamed", "curvature_speed_ratio", "distance_to_segments", "nearest_segment",
           "third_differences", "unique_segments", "COLUMNS", "POSITIVE_LIMITS", "SECOND_PASS"]

#: Trajectory columns the checks read, and the numbers of summary["limits"] that must be > 0.
COLUMNS = ("t", "xa", "ya", "xb", "yb", "xc", "yc")
POSITIVE_LIMITS = ("amax", "sample_time_s", "path_tolerance_m")
#: Rounding allowance of the acceleration check, in units in the last place of the largest coordinate.
ROUNDING_ULPS = 64.0


#: Largest turn of the tangent (rad) between the nodes from which clothoid distances start.
CLOTHOID_NODE_TURN_RAD = 0.05
_GL5_NODE = np.array([-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640])
_GL5_WEIGHT = np.array([0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                        0.2369268850561891])


def third_differences(p: np.ndarray, T: float) -> np.ndarray:
    """Third differences / T^3 of the samples (n, 2), padded with two copies of the first and the
    last sample: at rest with zero acceleration before and after (m/s^3)."""
    p = np.asarray(p, float).reshape(-1, 2)
    padded = np.vstack([p[:1], p[:1], p, p[-1:], p[-1:]])
    return np.diff(padded, n=3, axis=0) / T ** 3


def _is_clothoid(seg: Any) -> bool:
    return getattr(seg.kind, "name", "") == "Clothoid"


class _Clothoid:
    """A clothoid (heading h + k u + c u^2 / 2) from its own parameters: nodes at most
    CLOTHOID_NODE_TURN_RAD of turn apart, positions between them by 5-point Gauss-Legendre."""

    def __init__(self, seg: Any):
        self.length = float(seg.length_m)
        self.h, self.k, self.c = float(seg.heading_rad), float(seg.curvature_start_per_m), float(
            seg.curvature_rate_per_m2)
        self.kmax = max(abs(self.k), abs(self.k + self.c * self.length))
        n = max(2, int(np.ceil(self.kmax * self.length / CLOTHOID_NODE_TURN_RAD)))
        self.u = np.linspace(0.0, self.length, n + 1)
        steps = self._integral(self.u[:-1], self.u[1:])
        self.p = np.asarray(seg.start, float) + np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
        # Between nodes the curve stays within kappa_max h^2 / 8 of its chord.
        self.sagitta = self.kmax * (self.length / n) ** 2 / 8

    def heading(self, u: np.ndarray) -> np.ndarray:
        return self.h + u * (self.k + 0.5 * self.c * u)

    def _integral(self, u0: np.ndarray, u1: np.ndarray) -> np.ndarray:
        half = 0.5 * (u1 - u0)
        q = (0.5 * (u0 + u1))[:, None] + half[:, None] * _GL5_NODE[None, :]
        th = self.heading(q)
        return half[:, None] * np.stack([np.cos(th) @ _GL5_WEIGHT, np.sin(th) @ _GL5_WEIGHT], axis=1)

    def position(self, u: np.ndarray) -> np.ndarray:
        i = np.clip(np.searchsorted(self.u, u) - 1, 0, len(self.u) - 2)
        i = np.where(u - self.u[i] > self.u[i + 1] - u, i + 1, i)  # integrate from the nearer node
        return self.p[i] + self._integral(self.u[i], u)

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Distance of every point to the curve: Newton on (P(u) - p).T(u) from the nearest node,
        u kept in [0, L]. Every value is |p - P(u)| for a point P(u) of the curve (or an end), so
        it is never below the true distance: exact where Newton finds the nearest point, which it
        does for points near the curve (within its radius of curvature), as a plan's samples are."""
        d2 = np.sum((points[:, None, :] - self.p[None, :, :]) ** 2, axis=2)
        u = self.u[np.argmin(d2, axis=1)]
        for _ in range(12):
            q = self.position(u)
            th = self.heading(u)
            t = np.stack([np.cos(th), np.sin(th)], axis=1)
            w = q - points
            g = np.sum(w * t, axis=1)
            dg = 1.0 + (w[:, 1] * t[:, 0] - w[:, 0] * t[:, 1]) * (self.k + self.c * u)
            step = np.where(dg > 0.1, g / np.maximum(dg, 0.1), g)
            u = np.clip(u - step, 0.0, self.length)
        best = np.linalg.norm(self.position(u) - points, axis=1)
        ends = np.minimum(np.linalg.norm(points - self.p[0], axis=1), np.linalg.norm(points - self.p[-1], axis=1))
        return np.minimum(best, ends)


def _segment_distances(points: np.ndarray, seg: Any) -> np.ndarray:
    """Distance of every point (n, 2) to one line, arc or clothoid segment, by plain geometry (a
    clothoid: numerically, see _Clothoid.distances)."""
    if _is_clothoid(seg):
        return _Clothoid(seg).distances(np.asarray(points, float).reshape(-1, 2))
    start, end = np.asarray(seg.start, float), np.asarray(seg.end, float)
    if seg.radius_m == 0.0:
        v = end - start
        vv = float(v @ v)
        u = np.clip(((points - start) @ v) / vv, 0.0, 1.0) if vv > 0 else np.zeros(len(points))
        return np.linalg.norm(points - (start + u[:, None] * v), axis=1)
    c = np.asarray(seg.center, float)
    rel = points - c
    ang = np.arctan2(rel[:, 1], rel[:, 0])
    sign = 1.0 if seg.sweep_rad > 0 else -1.0
    swept = np.mod((ang - seg.start_angle_rad) * sign, 2 * np.pi)
    inside = swept <= abs(seg.sweep_rad) + 1e-12
    radial = np.abs(np.linalg.norm(rel, axis=1) - seg.radius_m)
    ends = np.minimum(np.linalg.norm(points - start, axis=1), np.linalg.norm(points - end, axis=1))
    return np.where(inside, radial, ends)


def _bbox(seg: Any) -> np.ndarray:
    """(xmin, ymin, xmax, ymax) of a segment (an arc: of its whole circle, which holds it)."""
    if _is_clothoid(seg):
        c = _Clothoid(seg)
        return np.concatenate([c.p.min(axis=0) - c.sagitta, c.p.max(axis=0) + c.sagitta])
    if seg.radius_m == 0.0:
        a, b = np.asarray(seg.start, float), np.asarray(seg.end, float)
        return np.concatenate([np.minimum(a, b), np.maximum(a, b)])
    c, r = np.asarray(seg.center, float), float(seg.radius_m)
    return np.concatenate([c - r, c + r])


#: Points measured at a time by :func:`distance_to_segments`.
_CHUNK = 8192


def _geometry_key(seg: Any) -> tuple:
    """What a segment covers, whatever its direction: a path that retraces itself repeats it."""
    a = tuple(round(float(v), 12) for v in seg.start)
    b = tuple(round(float(v), 12) for v in seg.end)
    if _is_clothoid(seg):  # its shape is not fixed by its ends: key it by its own parameters
        return ("clothoid", a, b, round(float(seg.heading_rad), 12), round(float(seg.curvature_start_per_m), 9),
                round(float(seg.curvature_rate_per_m2), 6), round(float(seg.length_m), 12))
    a, b = min(a, b), max(a, b)
    if seg.radius_m == 0.0:
        return ("line", a, b)
    c = tuple(round(float(v), 12) for v in seg.center)
    return ("arc", a, b, c, round(float(seg.radius_m), 12), round(abs(float(seg.sweep_rad)), 12))


def unique_segments(segments: List[Any]) -> List[int]:
    """Indices of the first segment of each distinct geometry, in path order.

    A zigzag back and forth over the same lines (or a program that retraces its contour) repeats
    segments; measured once each, a point near them costs one segment, not one per pass."""
    seen: dict = {}
    for k, seg in enumerate(segments):
        seen.setdefault(_geometry_key(seg), k)
    return sorted(seen.values())


def _grid(boxes: np.ndarray, points: np.ndarray) -> tuple:
    """The segments' grid over their boxes and ``points``: (lo, h, ncol, registrations sorted by cell)."""
    lo = np.minimum(boxes[:, :2].min(axis=0), points.min(axis=0))
    hi = np.maximum(boxes[:, 2:].max(axis=0), points.max(axis=0))
    extent = float(np.max(hi - lo))
    sizes = np.max(boxes[:, 2:] - boxes[:, :2], axis=1)
    h = max(float(np.median(sizes)), extent / 512, 1e-9)
    ncol = int(np.floor((hi[0] - lo[0]) / h)) + 3
    # Every segment's cells, all at once, in the order a loop over the segments lists them (i outer,
    # j inner): a Python loop over 100 000 segments, once a chunk of points, took minutes.
    first_cell = np.floor((boxes[:, :2] - h - lo) / h).astype(int) + 1
    last_cell = np.floor((boxes[:, 2:] + h - lo) / h).astype(int) + 1
    ni, nj = last_cell[:, 0] - first_cell[:, 0] + 1, last_cell[:, 1] - first_cell[:, 1] + 1
    cnt = ni * nj
    seg = np.repeat(np.arange(len(boxes)), cnt)
    off = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    ii = first_cell[seg, 0] + off // nj[seg]
    jj = first_cell[seg, 1] + off % nj[seg]
    reg = np.stack([jj * ncol + ii, seg], axis=1)
    return lo, h, ncol, reg[np.argsort(reg[:, 0], kind="stable")]


def _candidates(points: np.ndarray, segments: List[Any], grid: Optional[tuple] = None) -> tuple:
    """Grid candidates: (pairs of point and segment index, grouped by segment: ``bounds``, cell size h).

    The segments are binned on a grid of cells of size h, each registered in every cell its box
    grown by h touches: every segment within h of a point is among the candidates of its cell.
    ``grid``: :func:`_grid` of the segments over all points, when the caller measures them one
    chunk after another (built once, not once a chunk; the distances are exact whatever h is)."""
    if grid is None:
        grid = _grid(np.array([_bbox(seg) for seg in segments]), points)
    lo, h, ncol, reg = grid
    ij = np.floor((points - lo) / h).astype(int) + 1
    cell = ij[:, 1] * ncol + ij[:, 0]
    first = np.searchsorted(reg[:, 0], cell, side="left")
    last = np.searchsorted(reg[:, 0], cell, side="right")
    counts = last - first
    pair_point = np.repeat(np.arange(len(points)), counts)
    offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    pair_seg = reg[np.repeat(first, counts) + offsets, 1]
    order = np.argsort(pair_seg, kind="stable")
    pair_point, pair_seg = pair_point[order], pair_seg[order]
    bounds = np.searchsorted(pair_seg, np.arange(len(segments) + 1))
    return pair_point, bounds, h


def distance_to_segments(points: np.ndarray, segments: List[Any]) -> np.ndarray:
    """Distance of every point (n, 2) to the nearest line or arc segment, by plain geometry.

    O(points + segments) for points near the path, also where the path retraces itself: each
    distinct geometry is measured once (:func:`unique_segments`), against the points of the grid
    cells it touches (:func:`_candidates`); the nearest candidate, when within the cell size h, is
    the nearest segment. Points with none within h (far from the path) are measured against all."""
    points = np.asarray(points, float).reshape(-1, 2)
    segments = [segments[k] for k in unique_segments(list(segments))] if len(segments) > 16 else list(segments)
    if len(points) > _CHUNK and len(segments) > 16:
        # In chunks, so that memory stays bounded; the segments' grid once for all chunks.
        grid = _grid(np.array([_bbox(seg) for seg in segments]), points)
        return np.concatenate([_distance_to_unique(points[i:i + _CHUNK], segments, grid)
                               for i in range(0, len(points), _CHUNK)])
    return _distance_to_unique(points, segments, None)


def _distance_to_unique(points: np.ndarray, segments: List[Any], grid: Optional[tuple]) -> np.ndarray:
    """:func:`distance_to_segments` of one chunk of points, the segments distinct already."""
    best = np.full(len(points), np.inf)
    if len(points) == 0 or not segments:
        return best
    if len(segments) <= 16:
        for seg in segments:
            best = np.minimum(best, _segment_distances(points, seg))
        return best
    pair_point, bounds, h = _candidates(points, segments, grid)
    for k in np.nonzero(bounds[1:] > bounds[:-1])[0]:  # the segments with candidates only
        idx = pair_point[bounds[k]:bounds[k + 1]]
        np.minimum.at(best, idx, _segment_distances(points[idx], segments[k]))
    far = np.nonzero(~(best <= h))[0]
    if far.size:
        exact = np.full(far.size, np.inf)
        for seg in segments:
            exact = np.minimum(exact, _segment_distances(points[far], seg))
        best[far] = exact
    return best


def nearest_segment(points: np.ndarray, segments: List[Any]) -> np.ndarray:
    """Index of the segment nearest each point (ties: the first in path order; a retraced geometry:
    its first pass), in O(points + segments) as :func:`distance_to_segments`."""
    points = np.asarray(points, float).reshape(-1, 2)
    firsts = unique_segments(list(segments))
    uniq = [segments[k] for k in firsts]
    best = np.full(len(points), np.inf)
    which = np.zeros(len(points), dtype=int)
    if len(points) == 0 or not uniq:
        return which
    if len(uniq) <= 16:
        for j, seg in enumerate(uniq):
            d = _segment_distances(points, seg)
            closer = d < best
            best, which = np.where(closer, d, best), np.where(closer, j, which)
        return np.asarray(firsts)[which]
    pair_point, bounds, h = _candidates(points, uniq)
    for j, seg in enumerate(uniq):
        a, b = bounds[j], bounds[j + 1]
        if a < b:
            idx = pair_point[a:b]
            d = _segment_distances(points[idx], seg)
            closer = d < best[idx]  # indices within one segment's candidates are distinct
            best[idx[closer]], which[idx[closer]] = d[closer], j
    far = np.nonzero(~(best <= h))[0]
    for j, seg in enumerate(uniq) if far.size else ():
        d = _segment_distances(points[far], seg)
        closer = d < best[far]
        best[far[closer]], which[far[closer]] = d[closer], j
    return np.asarray(firsts)[which]


def curvature_speed_ratio(points: np.ndarray, segments: List[Any], box: Any, T: float) -> float:
    """Largest (chord / T)^2 over the continuous curvature speed limit r (bx |cos| + by |sin|) of the
    arc normal's angle (``box`` one number or per axis (bx, by)), over every step of ``points``
    that lies on an arc: both ends on it and the
    chord's midpoint inside its circle (so a step on a tangent neighbour through a shared joint is
    not counted). The least value of the limit over the angles the step covers (bx or by at an
    X or Y axis direction inside). Steps that straddle a line-arc joint, and steps on clothoids, are not counted.
    0 with no such step."""
    worst = 0.0
    if len(points) < 2:
        return worst
    speed2 = np.sum(np.diff(points, axis=0) ** 2, axis=1) / T ** 2
    arcs = [seg for seg in (segments[k] for k in unique_segments(list(segments)))
            if seg.radius_m != 0.0 and not _is_clothoid(seg)]
    if not arcs:
        return worst
    # Only the steps whose start lies in a grid cell an arc touches can lie on it: O(steps + arcs).
    pair_point, bounds, _ = _candidates(points[:-1], arcs)
    for j, seg in enumerate(arcs):
        i = np.unique(pair_point[bounds[j]:bounds[j + 1]])
        if i.size == 0:
            continue
        c, r = np.asarray(seg.center, float), float(seg.radius_m)
        sign = 1.0 if seg.sweep_rad > 0 else -1.0
        ends = np.stack([points[i], points[i + 1]])  # (2, steps, 2): both ends of each candidate step
        rel = ends - c
        swept = np.mod((np.arctan2(rel[..., 1], rel[..., 0]) - seg.start_angle_rad) * sign + 1e-9, 2 * np.pi) - 1e-9
        on_arc = (np.abs(np.linalg.norm(rel, axis=-1) - r) < 1e-9) & (swept <= abs(seg.sweep_rad) + 1e-9)
        mid = 0.5 * (ends[0] + ends[1])
        on = on_arc[0] & on_arc[1] & (np.linalg.norm(mid - c, axis=1) < r)
        if not on.any():
            continue
        steps = i[on]
        a0, a1 = swept[0][on], swept[1][on]
        a1 = a1 - 2 * np.pi * np.round((a1 - a0) / (2 * np.pi))  # a full circle's joint is at 0 and 2 pi
        th0 = seg.start_angle_rad + sign * a0
        th1 = seg.start_angle_rad + sign * a1
        bx, by = (float(box), float(box)) if np.isscalar(box) else (float(box[0]), float(box[1]))
        f = least_box_factor(th0, th1, bx, by)
        worst = max(worst, float(np.max(speed2[steps] / (r * f))))
    return worst


def checks(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> List[Check]:
    """Acceleration box on every axis, rest at both ends, relative motion on the path, contributions."""
    return checks_streamed(lambda: iter([columns]), summary)


#: Columns the second pass reads (robot A's share of each step needs the plan's largest coordinate).
SECOND_PASS = ("xa", "ya", "xc", "yc")


def checks_streamed(chunks: Callable[[], Iterable[Mapping[str, Any]]], summary: Mapping[str, Any]) -> List[Check]:
    """:func:`checks` on samples that ``chunks()`` yields in pieces (dicts of COLUMNS, any number of
    rows each; called a second time for SECOND_PASS where the summary states contribution bounds),
    in windows of program.CHUNK_SAMPLES: memory follows the locus and the window, not the plan's length
    (a long plan read whole took about 1 GB). Every figure is a max (or the first or last sample)
    over the same steps as on the whole columns, so the checks, names and bounds are theirs."""
    from .program import _windows

    lim = summary["limits"]
    amax, T, robots = float(lim["amax"]), float(lim["sample_time_s"]), int(lim["robots"])
    # The rounding allowance is this module's: a summary may lower it, never raise it.
    ulps = min(float(lim.get("rounding_ulps", ROUNDING_ULPS)), ROUNDING_ULPS)
    # Without the locus the path could not be checked: refuse rather than report a partial "verified".
    if not isinstance(summary.get("locus"), Mapping) or not isinstance(summary["locus"].get("locus"), str):
        raise InputError("summary.json: no locus spec ('locus': {'locus': ..., 'fillet_m': ...}) to check the path "
                         "against")
    from ..loci import load_locus

    spec = summary["locus"]
    locus = load_locus(spec["locus"], spec.get("fillet_m", 0.0), units=spec.get("units"),
                       fmt=spec.get("format", "auto"))
    segs = list(locus.segments)
    x0 = np.asarray(locus.start, float)
    feeds = lim.get("segment_max_speed_m_s")
    caps = None
    if feeds is not None:
        caps = np.array([np.inf if v is None else float(v) for v in feeds])
    chord_tol = lim.get("chord_tolerance_m")
    box: Any = amax * robots
    if lim.get("curvature_speed_cap") and isinstance(lim.get("robot_a"), Mapping):
        # The relative box of the declared split r: min(aA / r, aB / (1 - r)) per axis.
        r = [float(x) for x in lim["split_a"]]
        aa = [float(a) for a in lim["robot_a"]["amax_m_s2"]]
        ab = [float(a) for a in lim["robot_b"]["amax_m_s2"]] if robots == 2 else [np.inf, np.inf]
        box = tuple(min(aa[k] / r[k] if r[k] > 0 else np.inf, ab[k] / (1 - r[k]) if r[k] < 1 else np.inf)
                    for k in range(2))
    axes = ("xa", "ya", "xb", "yb")
    dev_t, t_abs = -np.inf, 0.0
    first: dict = {}
    last2: dict = {}
    acc = {c: -np.inf for c in axes}
    vel = {c: -np.inf for c in axes}
    third = {c: -np.inf for c in axes}
    lo_of = {c: np.inf for c in axes}
    hi_of = {c: -np.inf for c in axes}
    rel_abs = 0.0
    b_still = 0.0
    mismatch = 0.0
    path_dev = chord_dev = -np.inf
    speed_excess, speed_top = -np.inf, 0.0
    curvature = 0.0
    n = 0
    nonfinite = 0
    frac = np.linspace(0.1, 0.9, 9)
    for w in _windows(chunks(), COLUMNS):
        lo, hi = w.lo, w.hi
        e = hi if w.last else hi + 1  # one sample beyond the window: its last step needs it
        # Counted apart: the running maxima below take max(x, nan) = x, so a NaN past the first window
        # would pass every other check (review).
        nonfinite += sum(int(np.count_nonzero(~np.isfinite(w.get(c, lo, hi)))) for c in COLUMNS)
        if lo == 0:
            first = {c: float(w.get(c, 0, 1)[0]) for c in COLUMNS}
            first_step = {c: float(w.get(c, 1, 2)[0]) - first[c] if e > 1 else 0.0 for c in axes}
        if w.last:
            n = hi
            last2 = {c: w.get(c, max(hi - 2, 0), hi) for c in COLUMNS}
        t = w.get("t", lo, e)
        t_abs = max(t_abs, float(np.max(np.abs(t))))
        if t.size > 1:
            dev_t = max(dev_t, float(np.max(np.abs(np.diff(t) - T))))
        for c in axes:
            x = w.get(c, lo, hi)
            lo_of[c], hi_of[c] = min(lo_of[c], float(x.min())), max(hi_of[c], float(x.max()))
            # Second differences, the samples padded by their first and last (rest outside the plan).
            seg = w.get(c, max(lo - 1, 0), e)
            seg = np.concatenate([seg[:1] if lo == 0 else seg[:0], seg, seg[-1:] if w.last else seg[:0]])
            acc[c] = max(acc[c], float(np.max(np.abs(np.diff(seg, n=2)))) / T ** 2)
            xv = w.get(c, lo, e)
            if xv.size > 1:
                vel[c] = max(vel[c], float(np.max(np.abs(np.diff(xv)))) / T)
            # Third differences, padded by two copies of the first and the last sample.
            col = w.col(c)
            front = np.array([first[c] if i < 0 else float(col[i - w.base]) for i in (lo - 2, lo - 1)])
            back = w.get(c, hi, hi + 1) if not w.last else np.repeat(w.get(c, hi - 1, hi), 2)
            q = np.concatenate([front, x, back])
            third[c] = max(third[c], float(np.max(np.abs(np.diff(q, 3)))))
        if robots == 1:
            b_still = max(b_still, max(float(np.max(np.abs(w.get(c, lo, hi) - first[c]))) for c in ("xb", "yb")))
        rel = np.column_stack([w.get("xc", lo, e), w.get("yc", lo, e)])
        m = hi - lo
        rel_abs = max(rel_abs, float(np.max(np.abs(rel[:m]))))
        pa = np.column_stack([w.get("xa", lo, hi), w.get("ya", lo, hi)])
        pb = np.column_stack([w.get("xb", lo, hi), w.get("yb", lo, hi)])
        expected = x0 + (pa - [first["xa"], first["ya"]]) - (pb - [first["xb"], first["yb"]])
        mismatch = max(mismatch, float(np.max(np.abs(rel[:m] - expected))))
        path_dev = max(path_dev, float(np.max(distance_to_segments(rel[:m], segs))))
        if rel.shape[0] > 1:
            if chord_tol is not None:
                # Nine points inside every chord: the sagitta peaks at the middle on one arc, elsewhere
                # across a joint; distance_to_segments is this module's own geometry.
                # A few thousand steps at a time: nine points a step, and their distances' temporaries.
                for i in range(0, rel.shape[0] - 1, _CHUNK):
                    a, b = rel[i:i + _CHUNK], rel[i + 1:i + 1 + _CHUNK]
                    inner = (a[:b.shape[0], None, :] + frac[None, :, None] * (b - a[:b.shape[0]])[:, None, :])
                    chord_dev = max(chord_dev, float(np.max(distance_to_segments(inner.reshape(-1, 2), segs))))
            if caps is not None:
                if len(caps) != len(segs):
                    raise InputError(f"summary.json: {len(caps)} feed caps for a locus of {len(segs)} segments")
                # The feed cap of the segment nearest each step's midpoint bounds the step's chord speed.
                mid = 0.5 * (rel[1:] + rel[:-1])
                speed = np.linalg.norm(np.diff(rel, axis=0), axis=1) / T
                speed_excess = max(speed_excess, float(np.max(speed - caps[nearest_segment(mid, segs)])))
                speed_top = max(speed_top, float(np.max(speed)))
            if lim.get("curvature_speed_cap"):
                curvature = max(curvature, curvature_speed_ratio(rel, segs, box, T))
    out: List[Check] = [within("sample values that are not finite numbers", float(nonfinite), 0.0)]
    t_ulp = float(np.spacing(t_abs))  # t = k T rounded to its magnitude
    out.append(within("sample period deviation (s)", dev_t if n > 1 else 0.0, 1e-9 * T + 4.0 * t_ulp))
    out.append(within("duration matches the last sample (s)", abs(float(last2["t"][-1]) - first["t"]
                                                                  - float(summary["duration_s"])), 1e-9))
    last_step = {c: float(last2[c][-1]) - float(last2[c][0]) if n > 1 else 0.0 for c in axes}
    for robot in ("a", "b"):
        cs = (f"x{robot}", f"y{robot}")
        scale = max(max(hi_of[c], -lo_of[c]) for c in cs)
        rounding = ulps * np.finfo(float).eps * max(scale, 1e-3) / T ** 2
        jerk_rounding = ulps * np.finfo(float).eps * max(scale, 1e-3) / 8.0  # 2^3 of it per third difference
        per_robot = lim.get(f"robot_{robot}")
        if isinstance(per_robot, Mapping):
            # Per-robot, per-axis limits: second differences within amax_j T^2, first differences
            # within vmax_j T (null: none), every sample within the travel, rest at both ends.
            a_axis = [float(a) for a in per_robot["amax_m_s2"]]
            if per_robot.get("jerk_m_s3") is not None:
                j_axis = [np.inf if j is None else float(j) for j in per_robot["jerk_m_s3"]]
                for k, c in enumerate(cs):
                    if np.isfinite(j_axis[k]):
                        out.extend(third_difference_check(f"{c[0]} of robot {robot.upper()}", third[c], T, j_axis[k],
                                                          jerk_rounding))
            v_axis = [np.inf if v is None else float(v) for v in per_robot["vmax_m_s"]]
            for k, c in enumerate(cs):
                axis = c[0]
                out.append(within(f"max |{axis}''| of robot {robot.upper()} (m/s^2)", acc[c], a_axis[k] + rounding))
                if np.isfinite(v_axis[k]) and n > 1:
                    out.append(within(f"max |{axis}'| of robot {robot.upper()} (m/s)", vel[c],
                                      v_axis[k] + rounding * T))
                travel = per_robot.get("travel_m")
                if travel is not None:
                    lo_t = -np.inf if travel[k][0] is None else float(travel[k][0])
                    hi_t = np.inf if travel[k][1] is None else float(travel[k][1])
                    out.append(within(f"robot {robot.upper()} outside its {axis} travel (m)",
                                      max(lo_t - lo_of[c], hi_of[c] - hi_t), 0.0))
                out.append(within(f"robot {robot.upper()} {axis} speed over the first step, from rest (m/s)",
                                  abs(first_step[c]) / T if n > 1 else 0.0, a_axis[k] * T + rounding * T))
                out.append(within(f"robot {robot.upper()} {axis} speed over the last step, to rest (m/s)",
                                  abs(last_step[c]) / T if n > 1 else 0.0, a_axis[k] * T + rounding * T))
            continue
        for c in cs:
            out.append(within(f"max |{c[0]}''| of robot {robot.upper()} (m/s^2)", acc[c], amax + rounding))
        if lim.get("jerk") is not None and (robots == 2 or robot == "a"):
            for c in cs:
                out.extend(third_difference_check(f"{c[0]} of robot {robot.upper()}", third[c], T, float(lim["jerk"]),
                                                  jerk_rounding))
        out.append(within(f"robot {robot.upper()} speed over the first step, from rest (m/s)",
                          max(abs(first_step[c]) for c in cs) / T if n > 1 else 0.0, amax * T + rounding * T))
        out.append(within(f"robot {robot.upper()} speed over the last step, to rest (m/s)",
                          max(abs(last_step[c]) for c in cs) / T if n > 1 else 0.0, amax * T + rounding * T))
    if robots == 1:
        out.append(within("robot B held still (m)", b_still, 0.0))
    tol = float(lim["path_tolerance_m"])
    out.append(within("xc, yc = x0 + (A - A0) - (B - B0) (m)", mismatch, 1e-12))
    # A jerk-limited plan along the locus with its curvature jumps smoothed lies within that tolerance.
    smoothing = float(lim.get("curvature_tolerance_m") or 0.0)
    out.append(within("relative motion distance from the locus (m)", path_dev, tol + smoothing))
    rel0 = np.array([first["xc"], first["yc"]])
    rel1 = np.array([float(last2["xc"][-1]), float(last2["yc"][-1])])
    out.append(within("starts at the locus start (m)", np.linalg.norm(rel0 - x0), tol))
    out.append(within("ends at the locus end (m)", np.linalg.norm(rel1 - np.asarray(locus.end, float)), tol))
    if chord_tol is not None:
        out.append(within("chord distance from the locus between samples (m)", chord_dev if n > 1 else 0.0,
                          float(chord_tol) * (1 + 1e-9) + smoothing + 1e-15))
    if caps is not None and n > 1:
        out.append(within("step speed over its segment's feed cap (m/s)", speed_excess,
                          1e-9 * max(speed_top, 0.0) + 1e-12))
    if lim.get("curvature_speed_cap"):
        # The chord is shorter than the arc by ~phi^2/24 (phi the step's angle): allow 1e-4 of it.
        out.append(within("(step speed / curvature speed limit)^2 - 1", curvature - 1.0, 1e-4))
    if robots == 2 and lim.get("contribution_min") is not None:
        # (4.15) is a sharing rule, not a physical limit; the share is a ratio of differences of written
        # positions, so allow 1e-6 of it (1e-9 refused the thesis variant at 1.04e-9 over, on the S),
        # plus its rounding: a few ulps of the coordinates over the step (a 1e-14 m step gave 0.0014).
        # Robot A's signed share dA_j / dC_j per axis, as verify/program.py checks it: |dA| / |dC|
        # passed a robot running against the relative motion and a split of (0.2, 0.8) in [0.35, 0.65].
        # The rounding is sized by the plan's largest coordinate: a second pass, once it is known.
        scale = max(max(max(hi_of[c], -lo_of[c]) for c in axes), rel_abs)
        cmin, cmax = float(lim["contribution_min"]), float(lim["contribution_max"])
        below = above = -np.inf
        any_moving = False
        for w in _windows(chunks(), SECOND_PASS):
            e = w.hi if w.last else w.hi + 1
            if e - w.lo < 2:
                continue
            da = np.column_stack([np.diff(w.get("xa", w.lo, e)), np.diff(w.get("ya", w.lo, e))])
            dc = np.column_stack([np.diff(w.get("xc", w.lo, e)), np.diff(w.get("yc", w.lo, e))])
            norm = np.linalg.norm(dc, axis=1)
            moving = norm > 1e-15
            if np.any(moving):
                any_moving = True
                slack = 1e-6 + ulps * np.finfo(float).eps * scale / norm[moving]
                b, a = signed_share_excess(da[moving], dc[moving], cmin, cmax, slack)
                below, above = max(below, b), max(above, a)
        if any_moving:
            out.append(within("robot A's share of each step, below its lower bound (less rounding)", below, 0.0))
            out.append(within("robot A's share of each step, above its upper bound (less rounding)", above, 0.0))
    return out
