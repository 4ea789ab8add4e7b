"""Independent checks of a whole-program plan (``planner = "program"``).

Numpy on the written samples, against the program re-read from its source (the file whose
SHA-256 the summary records) with this module's own geometry: no planner code, no Locus.

Checked, for each robot and axis: velocity and acceleration within that robot's limits (rest
before the first and after the last sample); the feed caps (F along the 3-D move, Z's vmax) on
every step of a feed move, each step held to the least cap of the moves it touches (its two
samples' lines and every move between them that no Locus piece absorbs or merges), as the tool
runs at the step's speed along all of it; every sample, and the middle of every step, within the corner
tolerance (plus the chord tolerance between samples) of the programmed moves of its line and its
neighbours (with blending, the neighbours beyond a run of moves shorter than the merge length too:
a blend across a merged tiny move joins the moves on either side of it), and a step's middle also
of every move between its two samples' lines (a step across a run of short moves); a move below
2 um may be absorbed by the Locus (its committed end lags the programmed position by less than
its 1 um shortest piece), which moves its neighbours by at most 1 um; at rest during every stop
and dwell, and long enough (a dwell's P; a Z-only move's rest-to-rest time under the Z limits);
every feed line present, in order, none skipped (a merged move is covered by the line it was
merged into, and a blend arc, which carries the line it leaves, may reach half into the next move);
and both ways: every programmed corner (each XY move's end) within its corner tolerance, plus the
chord tolerance, of the steps near it: those of its moves' lines, with the step into and out of them
(a blend that cuts a corner away, not only strays from the path). With two robots and a summary
whose ``contribution_applied`` is true, robot A's share of every moving step within its
``contribution_min`` and ``contribution_max`` (4.15). In every block whose row says
``curvature_speed_cap``, every step with both samples on one programmed arc (G2/G3) within the
arc's continuous curvature speed limit r (bx |cos| + by |sin|) of the normal's angle, (bx, by) the
block's relative box (one robot: A's; two: min(aA / r_j, aB / (1 - r_j)) of its split r); and every
step that reaches one of the blend arcs the row declares (``blend_arcs``: the planner's, not the
program's) within that arc's limit over the part of it the step covers, as the planner holds it.
"""
from __future__ import annotations

import hashlib
import math
from collections import Counter
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..errors import InputError
from . import Check, within
from .limits import least_box_factor, signed_share_excess, third_difference_check

__all__ = ["checks", "checks_streamed", "COLUMNS", "POSITIVE_LIMITS", "SECOND_PASS", "rest_to_rest_s"]

COLUMNS = ("t", "xa", "ya", "xb", "yb", "xc", "yc", "line")
SECOND_PASS = ("xc", "yc")  #: the columns the corner check's second pass reads
POSITIVE_LIMITS = ("sample_time_s", "path_tolerance_m")
# Corner blending merges a move shorter than this between two corners into a neighbouring line
# (blend.hpp), within the move's chord and inside the joints' tolerances: a blend arc at the merged
# joint then runs from the move before the tiny one onto the move after it. The rule is the
# blending's documented one, not read from the planner; the distances are still this module's own.
MERGED_MOVE_M = 10e-6
# The Locus absorbs a move below its shortest piece (1 um) from its committed end, which lags the
# programmed position by less than that: a programmed move below this may be absorbed (folded) into
# its neighbour's piece, at any F.
ABSORBED_MOVE_M = 2e-6


def rest_to_rest_s(distance: float, vmax: float, amax: float) -> float:
    """Least time of a rest-to-rest move of ``distance`` under vmax and amax (trapezoid or triangle)."""
    d = abs(distance)
    if d == 0:
        return 0.0
    if d >= vmax * vmax / amax:
        return d / vmax + vmax / amax
    return 2.0 * math.sqrt(d / amax)


#: Samples per chunk of the vectorised checks: the temporaries stay a few MB whatever the program's
#: length (a 2.6 M-sample program once took 2 GB here); every check is a max or a count, so
#: chunking changes no figure.
CHUNK_SAMPLES = 1 << 16


_BLEND_WINDOW = 16  # moves either side of a blend arc's line searched first for its nearest move


def _norm2(v: np.ndarray) -> np.ndarray:
    """Row lengths of an (n, 2) array, as np.linalg.norm(v, axis=1) computes them."""
    return np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1])


def _unique(arrays: List[np.ndarray]) -> List[np.ndarray]:
    """The arrays with exact repeats dropped (a min or max over them is unchanged)."""
    out: List[np.ndarray] = []
    for a in arrays:
        # Every 64th element first: most candidates differ there, at a 64th of the comparison.
        if not any(a.shape == b.shape and np.array_equal(a[::64], b[::64]) and np.array_equal(a, b) for b in out):
            out.append(a)
    return out


class _Geometry:
    """The program's moves as arrays, for vectorised distances."""

    def __init__(self, moves: List[Any], default_tol: float, blended: bool):
        n = len(moves)
        self.line = np.array([m.line for m in moves], dtype=int)
        self.start = np.array([m.start[:2] for m in moves], dtype=float).reshape(n, 2)
        self.end = np.array([m.end[:2] for m in moves], dtype=float).reshape(n, 2)
        self.arc = np.array([m.center is not None for m in moves], dtype=bool)
        self.center = np.zeros((n, 2))
        self.radius = np.zeros(n)
        self.a0 = np.zeros(n)
        self.sweep = np.zeros(n)
        self.length = np.hypot(*(self.end - self.start).T) if n else np.zeros(0)
        self.rapid = np.array([m.rapid for m in moves], dtype=bool)
        self.tol = np.array([(default_tol if m.corner_tolerance_m is None else m.corner_tolerance_m) if blended else 0.0
                             for m in moves], dtype=float)
        for k in np.nonzero(self.arc)[0]:
            m = moves[k]
            s, e = self.start[k], self.end[k]
            c = np.asarray(m.center, float)
            r0 = float(np.hypot(*(s - c)))
            chord = e - s
            full = float(np.hypot(*chord)) <= max(1e-12, 1e-9 * r0)
            if not full:  # both ends on the arc: the centre on the chord's bisector
                mid = 0.5 * (s + e)
                nrm = np.array([-chord[1], chord[0]])
                c = mid + nrm * float(nrm @ (c - mid)) / float(nrm @ nrm)
            r = float(np.hypot(*(s - c)))
            a0 = math.atan2(s[1] - c[1], s[0] - c[0])
            if full:
                sw = 2 * math.pi
            else:
                a1 = math.atan2(e[1] - c[1], e[0] - c[0])
                sw = math.fmod(a1 - a0 if m.ccw else a0 - a1, 2 * math.pi)
                sw = sw + 2 * math.pi if sw <= 0 else sw
            self.center[k], self.radius[k], self.a0[k] = c, r, a0
            self.sweep[k] = sw if m.ccw else -sw
            self.length[k] = r * sw
        # Runs of consecutive moves of one XY geometry (the full turns of a G2/G3 P arc): the distance
        # to each is the same double, so one member stands for its group where distances are taken
        # (a P1000 arc's steps would otherwise be measured against a thousand copies of one circle).
        same = np.zeros(n, dtype=bool)
        if n > 1:
            same[1:] = (np.all(self.start[1:] == self.start[:-1], axis=1)
                        & np.all(self.end[1:] == self.end[:-1], axis=1) & (self.arc[1:] == self.arc[:-1])
                        & np.all(self.center[1:] == self.center[:-1], axis=1)
                        & (self.radius[1:] == self.radius[:-1]) & (self.a0[1:] == self.a0[:-1])
                        & (self.sweep[1:] == self.sweep[:-1]))
        self.group = np.cumsum(~same) - 1  #: each move's group of identical geometry
        self.group_first = np.nonzero(~same)[0]  #: each group's first move

    def distance(self, px: np.ndarray, py: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Distance of each point (px[i], py[i]) to move k[i]."""
        sx, sy = self.start[k, 0], self.start[k, 1]
        vx, vy = self.end[k, 0] - sx, self.end[k, 1] - sy
        vv = vx * vx + vy * vy
        wx, wy = px - sx, py - sy
        u = np.clip((wx * vx + wy * vy) / np.where(vv > 0, vv, 1.0), 0.0, 1.0)
        dx, dy = wx - u * vx, wy - u * vy
        d = np.sqrt(dx * dx + dy * dy)
        on_arc = np.nonzero(self.arc[k])[0]
        if on_arc.size:  # the arc distance only where the move is an arc
            ka, pa = k[on_arc], np.column_stack([px[on_arc], py[on_arc]])
            sa, ea = self.start[ka], self.end[ka]
            rel = pa - self.center[ka]
            ang = np.arctan2(rel[:, 1], rel[:, 0])
            sign = np.where(self.sweep[ka] >= 0, 1.0, -1.0)
            swept = np.mod((ang - self.a0[ka]) * sign, 2 * np.pi)
            inside = swept <= np.abs(self.sweep[ka]) + 1e-12
            radial = np.abs(_norm2(rel) - self.radius[ka])
            ends = np.minimum(_norm2(pa - sa), _norm2(pa - ea))
            d[on_arc] = np.where(inside, radial, ends)
        return d


def _least_distance(geo: _Geometry, px: np.ndarray, py: np.ndarray, cands: List[np.ndarray]) -> np.ndarray:
    """The least distance of each point (px[i], py[i]) to the moves cands[j][i]: each distance
    computed once per point and move (where a candidate repeats an earlier one at a point, the
    least is unchanged without it)."""
    d = geo.distance(px, py, cands[0])
    for j in range(1, len(cands)):
        c = cands[j]
        fresh = c != cands[0]
        for earlier in cands[1:j]:
            fresh &= c != earlier
        idx = np.nonzero(fresh)[0]
        if idx.size:
            d[idx] = np.minimum(d[idx], geo.distance(px[idx], py[idx], c[idx]))
    return d


def _inside_runs(geo: _Geometry, px: np.ndarray, py: np.ndarray, d: np.ndarray, k: np.ndarray, kl: np.ndarray,
                 run_lo: np.ndarray, run_hi: np.ndarray, longest: int, bound: np.ndarray) -> None:
    """Lower d[i] to the distance of point i to the moves strictly between run_lo[i] and run_hi[i]
    beyond k[i] - 1 and kl[i] + 1 (those and the ends are candidates already): the inside of a run
    of tiny moves that blending may have merged into one line. Only the points next to a run of
    two or more moves are evaluated, one offset at a time, and only while they are beyond their
    ``bound``: a point within it passes whatever further moves would lower its distance to, so
    the check decides the same with pairs of points and moves that grow with the points outside
    (a run of 10 000 tiny moves took minutes as points times moves)."""
    pts = np.nonzero(d > bound)[0]
    j = 2
    while pts.size and j <= longest:
        for c in (k[pts] - j, kl[pts] + j):
            sel = (c > run_lo[pts]) & (c < run_hi[pts])
            idx = pts[sel]
            if idx.size:
                d[idx] = np.minimum(d[idx], geo.distance(px[idx], py[idx], c[sel]))
        j += 1
        # Still beyond the bound, with a move of the run left at the next offset on either side.
        pts = pts[(d[pts] > bound[pts]) & ((k[pts] - j > run_lo[pts]) | (kl[pts] + j < run_hi[pts]))]


def _worst_beyond(geo: _Geometry, px: np.ndarray, py: np.ndarray, d: np.ndarray, bound: np.ndarray,
                  mask: np.ndarray, run_lo: Any, run_hi: Any, floor: float) -> float:
    """The largest d[i] - bound[i] over the points in ``mask``, each point's d its least distance to
    every move strictly between run_lo[i] and run_hi[i] too. _inside_runs stops lowering a point's
    d once it is within its bound, so there d may lie above that least distance (the check decides
    the same), and the largest of them would read less negative than it is: points are taken from
    the largest d - bound down, each lowered over its whole run, until no point left can beat the
    largest lowered one (lowering only reduces d) or ``floor`` (a value reached already): the
    result is exact where it is above ``floor``, and at most ``floor`` otherwise."""
    idx = np.nonzero(mask)[0]
    if not idx.size:
        return -math.inf
    val = d[idx] - bound[idx]
    if run_lo is None:
        return float(np.max(val))
    best = -math.inf
    # Only points above ``floor`` can be taken (the loop stops at the first that is not): sorted alone.
    above = val > floor
    idx, val = idx[above], val[above]
    for i in idx[np.argsort(-val, kind="stable")]:
        if not d[i] - bound[i] > max(best, floor):
            break
        c = np.arange(int(run_lo[i]) + 1, int(run_hi[i]))
        if c.size:
            d[i] = min(float(d[i]), float(np.min(geo.distance(np.full(c.size, px[i]), np.full(c.size, py[i]), c))))
        best = max(best, float(d[i] - bound[i]))
    return best


def _spanned(geo: _Geometry, px: np.ndarray, py: np.ndarray, d: np.ndarray, lo_k: np.ndarray,
             hi_k: np.ndarray) -> None:
    """Lower d[i] to the distance of point i to every move strictly between lo_k[i] and hi_k[i]: the
    moves a step passes between its two samples (many, where it crosses a run of short moves). Each
    (point, move) pair once; in program order the spans of consecutive steps barely overlap, so
    the pairs are about as many as the moves."""
    span = hi_k - lo_k - 1
    sel = np.nonzero(span > 0)[0]
    if not sel.size:
        return
    # The groups of identical moves that the span touches, each by its first member (the same distance).
    g_lo = geo.group[lo_k[sel] + 1]
    reps = geo.group[hi_k[sel] - 1] - g_lo + 1
    pt = np.repeat(sel, reps)
    offs = np.arange(int(reps.sum())) - np.repeat(np.cumsum(reps) - reps, reps)
    mk = geo.group_first[np.repeat(g_lo, reps) + offs]
    np.minimum.at(d, pt, geo.distance(px[pt], py[pt], mk))


class _Window:
    """Samples lo .. hi - 1 of a plan read in pieces, with up to two samples before and one after
    (``col(name)`` holds global samples ``base`` onwards); ``last``: hi is the plan's sample count."""

    __slots__ = ("lo", "hi", "last", "base", "_buf")

    def __init__(self, buf: Dict[str, np.ndarray], base: int, lo: int, hi: int, last: bool):
        self._buf, self.base, self.lo, self.hi, self.last = buf, base, lo, hi, last

    def col(self, name: str) -> np.ndarray:
        """The column from global sample ``base`` on (index it with global index - base)."""
        return self._buf[name]

    def get(self, name: str, a: int, b: int) -> np.ndarray:
        """Global samples a .. b - 1 of a column."""
        return self._buf[name][a - self.base:b - self.base]


def _windows(chunks: Iterable[Mapping[str, Any]], names: Sequence[str]) -> Iterator[_Window]:
    """The plan's samples in windows of CHUNK_SAMPLES (the same windows whatever pieces they were
    read in, so every figure is the same double), each with two samples before it and one after."""
    buf: Optional[Dict[str, np.ndarray]] = None
    base = have = lo = 0
    for chunk in chunks:
        piece = {k: np.asarray(chunk[k], dtype=float) for k in names}
        m = piece[names[0]].size
        if not m:
            continue
        if buf is None:
            buf = piece
        else:
            buf = {k: np.concatenate([buf[k], piece[k]]) for k in names}
        have += m
        while lo + CHUNK_SAMPLES < have:  # the window's next sample is here
            yield _Window(buf, base, lo, lo + CHUNK_SAMPLES, False)
            lo += CHUNK_SAMPLES
        keep = max(lo - 2, 0)
        # A copy: a chunk may be its writer's buffer, filled again for the next one.
        buf = {k: v[keep - base:].copy() for k, v in buf.items()}
        base = keep
    while buf is not None and lo < have:
        hi = min(lo + CHUNK_SAMPLES, have)
        yield _Window(buf, base, lo, hi, hi == have)
        lo = hi



class _Runs:
    """The line column run-length encoded (each run's line and first sample), recorded window by
    window: what the searches of a whole line column need, in memory that follows the program (a
    plan's runs are its sampled lines), not its samples. Past ``limit`` runs (more than the
    program has lines: a tampered column) it stops recording and says so (``overflow``)."""

    def __init__(self, limit: int):
        self._val: List[np.ndarray] = []
        self._start: List[np.ndarray] = []
        self._count = 0
        self._last: Any = None
        self._limit = limit
        self.overflow = False
        self.val = self.start = self.length = np.zeros(0, dtype=np.int64)
        self.n = 0

    def add(self, li: np.ndarray, first: int) -> None:
        """Record the lines ``li`` of samples first .. first + len(li) - 1."""
        if self.overflow or not li.size:
            return
        cut = np.nonzero(np.diff(li))[0] + 1
        if self._last is None or li[0] != self._last:
            cut = np.concatenate([[0], cut])
        self._val.append(li[cut].astype(np.int64))
        self._start.append(cut.astype(np.int64) + first)
        self._last = li[-1]
        self._count += cut.size
        if self._count > self._limit:
            self.overflow = True
            self._val, self._start = [], []

    def finish(self, n: int) -> None:
        """All ``n`` samples recorded."""
        self.n = n
        if not self.overflow and self._val:
            self.val, self.start = np.concatenate(self._val), np.concatenate(self._start)
            self.length = np.diff(np.append(self.start, n))
        self._val, self._start = [], []

    @property
    def monotone(self) -> bool:
        """The lines never decrease (every run's line above the one before)."""
        return not self.overflow and bool(np.all(np.diff(self.val) > 0))

    def left(self, v: np.ndarray) -> np.ndarray:
        """np.searchsorted(line_int, v, side="left") of the whole (non-decreasing) line column."""
        i = np.searchsorted(self.val, v, side="left")
        return np.where(i < self.val.size, self.start[np.minimum(i, self.val.size - 1)], self.n)

    def right(self, v: np.ndarray) -> np.ndarray:
        """np.searchsorted(line_int, v, side="right") of the whole (non-decreasing) line column."""
        i = np.searchsorted(self.val, v, side="right")
        return np.where(i < self.val.size, self.start[np.minimum(i, self.val.size - 1)], self.n)

    def at(self, i: np.ndarray) -> np.ndarray:
        """line_int[i]."""
        return self.val[np.searchsorted(self.start, i, side="right") - 1]


class _CornerReach:
    """Largest distance (m), less its corner tolerance (the largest of the three moves'), from a move's
    end to the steps between the samples of the lines of the moves before and after it and of the
    nearest sampled line beyond each (a merged move's or a run's samples carry a neighbour's line,
    a blend's the line it leaves), with the step into the first of those samples and the step out
    of the last. A blend that cuts away the programmed corner, not only strays from the path, shows
    here (a fillet of a near reversal that took half of two 10 mm passes stayed within 5 um of them).

    Each vertex's steps are found from the line column's runs (a first pass over the samples);
    the distances are then taken window by window in a second pass, each vertex keeping the least
    over the windows (the least of the same doubles)."""

    PAIRS = 1 << 18  #: (vertex, step) pairs per temporary (a few MB)

    def __init__(self, geo: _Geometry, runs: _Runs):
        n = runs.n
        self.n = n
        nxt = np.append(geo.line[1:], geo.line[-1:])
        prv = np.append(geo.line[:1], geo.line[:-1])
        lo = runs.left(runs.at(np.maximum(runs.left(prv) - 1, 0)))
        hi = runs.right(runs.at(np.minimum(runs.right(nxt), n - 1)))
        # Also the step into the first of those samples and the step out of the last: a sample carries
        # the move under way, so the step that arrives at a line's first sample has already run part
        # of that move (a blend past an absorbed out-and-back runs the whole of it there).
        lo, hi = np.maximum(lo - 1, 0), np.minimum(hi + 1, n)
        hi = np.minimum(np.maximum(hi, lo + 2), n)
        lo = np.minimum(lo, hi - 2)
        tol = np.maximum.reduce([geo.tol, np.append(geo.tol[1:], geo.tol[-1:]), np.append(geo.tol[:1], geo.tol[:-1])])
        ex, ey = geo.end[:, 0], geo.end[:, 1]
        if lo.size > 1:
            # A vertex that repeats the one before it (end, steps and tolerance: the full turns of a
            # G2/G3 P arc) has the same least distance: measured once (P1000: a thousand times fewer steps).
            dup = np.zeros(lo.size, dtype=bool)
            dup[1:] = ((lo[1:] == lo[:-1]) & (hi[1:] == hi[:-1]) & (ex[1:] == ex[:-1]) & (ey[1:] == ey[:-1])
                       & (tol[1:] == tol[:-1]))
            if dup.any():
                keep = np.nonzero(~dup)[0]
                lo, hi, tol, ex, ey = lo[keep], hi[keep], tol[keep], ex[keep], ey[keep]
        self.lo, self.end, self.tol, self.ex, self.ey = lo, hi - 1, tol, ex, ey  # steps lo .. end - 1
        self.near = np.full(lo.size, math.inf)

    def window(self, w: "_Window") -> None:
        """The steps of window ``w`` (those from its samples lo .. hi - 1, within the plan)."""
        j0, j1 = w.lo, min(w.hi, self.n - 1)
        if j1 <= j0:
            return
        a = int(np.searchsorted(self.end, j0, side="right"))
        b = int(np.searchsorted(self.lo, j1, side="left"))
        if b <= a:
            return
        v = np.arange(a, b)
        first = np.maximum(self.lo[v], j0)
        cnt = np.minimum(self.end[v], j1) - first
        use = cnt > 0
        v, first, cnt = v[use], first[use], cnt[use]
        xc, yc = w.col("xc"), w.col("yc")
        base = w.base
        done = 0
        while done < v.size:
            stop = done + max(1, int(np.searchsorted(np.cumsum(cnt[done:]), self.PAIRS, side="right")))
            c = cnt[done:stop]
            offs = np.concatenate([[0], np.cumsum(c)[:-1]])
            j = np.repeat(first[done:stop] - offs, c) + np.arange(int(c.sum())) - base
            px, py = np.repeat(self.ex[v[done:stop]], c), np.repeat(self.ey[v[done:stop]], c)
            ax, ay, dx, dy = xc[j], yc[j], xc[j + 1] - xc[j], yc[j + 1] - yc[j]
            dd = dx * dx + dy * dy
            u = np.clip(((px - ax) * dx + (py - ay) * dy) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
            d = np.hypot(ax + u * dx - px, ay + u * dy - py)
            k = v[done:stop]
            self.near[k] = np.minimum(self.near[k], np.minimum.reduceat(d, offs))
            done = stop

    def worst(self) -> float:
        """The largest least distance less its tolerance."""
        return float(np.max(self.near - self.tol)) if self.near.size else -math.inf



def _corner_reach(geo: _Geometry, xc: np.ndarray, yc: np.ndarray, line_int: np.ndarray) -> float:
    """:class:`_CornerReach`'s figure on whole columns (the streamed check's, in one piece)."""
    runs = _Runs(int(line_int.size) + 1)
    runs.add(np.asarray(line_int), 0)
    runs.finish(int(line_int.size))
    reach = _CornerReach(geo, runs)
    for w in _windows([{"xc": xc, "yc": yc}], ("xc", "yc")):
        reach.window(w)
    return reach.worst()


def _share_excess(w: "_Window", lo: int, e: int, first: Mapping[str, float], cmin: float, cmax: float,
                  ulps: float) -> Tuple[float, float]:
    """Robot A's signed share dA_j / dC_j of the moving steps lo .. e - 2 on each axis, beyond the
    (4.15) bounds the summary says the split held: (worst below cmin, worst above cmax) in shares of
    the step |dC|, -inf where no step moves. Every split the planner makes (a fixed (rx, ry), or a
    share per step along a line) gives dA_j = r dC_j on each axis, so the sign counts: a robot that
    runs against the relative motion fails, and on an axis C does not move A must not move (its
    |dA_j| is the excess). The allowance is mintime's: 1e-6 of the share (a sharing rule, no
    physical limit), plus a few ulps of the coordinates over the step, sized by the step's own
    samples and the plan's first (xc = start + (A - A0) - (B - B0) carries both): the same figure
    whatever the windows."""
    names = ("xa", "ya", "xb", "yb", "xc", "yc")
    cols = {c: w.get(c, lo, e) for c in names}
    dc_x, dc_y = np.diff(cols["xc"]), np.diff(cols["yc"])
    dc = np.hypot(dc_x, dc_y)
    moving = dc > 1e-15
    if not np.any(moving):
        return -math.inf, -math.inf
    scale = np.full(dc.size, max(1e-3, max(abs(first[c]) for c in names)))
    for c in names:
        x = np.abs(cols[c])
        scale = np.maximum(scale, np.maximum(x[1:], x[:-1]))
    slack = 1e-6 + ulps * np.finfo(float).eps * scale[moving] / dc[moving]
    da = np.column_stack([np.diff(cols["xa"]), np.diff(cols["ya"])])[moving]
    return signed_share_excess(da, np.column_stack([dc_x, dc_y])[moving], cmin, cmax, slack)


def _member(values: np.ndarray, ascending: np.ndarray) -> np.ndarray:
    """np.isin(values, ascending) for a non-decreasing ``ascending``, by search."""
    if not ascending.size:
        return np.zeros(values.shape, dtype=bool)
    return ascending[np.minimum(np.searchsorted(ascending, values), ascending.size - 1)] == values


def _max(values: np.ndarray, initial: float = -math.inf) -> float:
    return float(np.max(values, initial=initial)) if values.size else initial


def checks(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> List[Check]:
    """Every check of a program plan (see the module doc), on its columns held in memory."""
    return checks_streamed(lambda: iter([columns]), summary)


def checks_streamed(chunks: Callable[[], Iterable[Mapping[str, Any]]], summary: Mapping[str, Any]) -> List[Check]:
    """Every check of a program plan whose samples ``chunks()`` yields in pieces (dicts of the
    COLUMNS, any number of rows each; called twice: the corner check needs a second pass). Memory
    follows the program (its moves, its sampled lines) and CHUNK_SAMPLES, not its sample count;
    the figures are those of the whole columns at once (each a max, a min or a count over the same
    windows)."""
    run = _Checker(summary)
    for w in _windows(chunks(), COLUMNS):
        run.window(w)
    run.first_pass_done()
    if run.corner is not None:
        for w in _windows(chunks(), ("xc", "yc")):
            run.corner.window(w)
    return run.result()


class _Checker:
    """The checks of :func:`checks_streamed`: what the program says (read once), the running
    figures of the first pass, and the corner check of the second."""

    def __init__(self, summary: Mapping[str, Any]):
        from ..gcode import read_program  # the reader: what the program says, not how it was planned

        self.summary = summary
        lim = self.lim = summary["limits"]
        self.T = float(lim["sample_time_s"])
        self.robots = int(lim["robots"])
        self.ulps = float(lim.get("rounding_ulps", 64))
        self.duration_s = float(summary["duration_s"])
        self.jerk = {(r, k): (lim[f"robot_{r}"].get("jerk_m_s3") or [None, None])[k] for r in "ab" for k in range(2)}
        info = summary.get("program")
        if not isinstance(info, Mapping) or not isinstance(info.get("source"), str):
            raise InputError("summary.json: no program source ('program': {'source': ...}) to check the plan against")
        src = Path(info["source"])
        try:
            digest = hashlib.sha256(src.read_bytes()).hexdigest()
        except OSError as e:
            raise InputError(f"{src}: cannot read the planned program: {e.strerror or e}") from None
        if info.get("sha256") and digest != info["sha256"]:
            raise InputError(f"{src}: changed since it was planned (SHA-256 differs)")
        prog = read_program(src, feeds_required=False)  # as planned: F checked by the planner's reader
        moves = prog.moves
        flat = [m.center is None and math.hypot(m.end[0] - m.start[0], m.end[1] - m.start[1]) <= 1e-12 for m in moves]
        xy = [m for m, f in zip(moves, flat) if not f]
        # Blended corners: each move within its G64 P (or the default) of the program; else exact stops.
        blended = self.blended = bool(lim.get("corner_blending"))
        geo = self.geo = _Geometry(xy, float(lim.get("corner_tolerance_m") or 0.0), blended)
        self.path_tol = float(lim["path_tolerance_m"])
        self.chord_tol = float(lim.get("chord_tolerance_m") or 0.0)
        # Stops and dwells: lines with a Z-only move or an event, with the rest each needs.
        zlim = lim.get("z", {})
        rest_need: Dict[int, float] = {}
        for m, f in zip(moves, flat):
            if f:
                vz = float(zlim.get("vmax_m_s", math.inf))
                if not m.rapid and m.feed_m_s is not None:
                    vz = min(vz, m.feed_m_s)
                rest_need[m.line] = rest_need.get(m.line, 0.0) + rest_to_rest_s(m.end[2] - m.start[2], vz,
                                                                                 float(zlim.get("amax_m_s2", math.inf)))
        for it in prog.items:
            if not hasattr(it, "rapid"):
                rest_need[it.line] = rest_need.get(it.line, 0.0) + float(it.seconds)
        self.rest_need = rest_need
        order = np.argsort(geo.line, kind="stable")
        self.lines_sorted = geo.line[order]
        self.length_sorted = geo.length[order]
        self.cum = np.concatenate([[0.0], np.cumsum(geo.length[order])])
        # With blending, a move below MERGED_MOVE_M may be merged into a neighbouring line, whose tag the
        # merged line then carries: the samples pass it under that neighbour's line number. Its length is
        # covered by the merged line's steps, so it is not counted as skipped (nor before the first or
        # after the last sample's line).
        merged_len = geo.length[order] * (geo.length[order] < MERGED_MOVE_M * (1 + 1e-6)) if blended else np.zeros(
            len(order))
        self.cum_merged = np.concatenate([[0.0], np.cumsum(merged_len)])
        self.stop_lines = np.array(sorted(rest_need), dtype=int)
        self.tol_max = float(np.max(geo.tol)) if geo.tol.size else 0.0
        self.caps_wanted = bool(lim.get("feed_caps"))
        self.last_move = len(xy) - 1
        if geo.line.size:
            if self.caps_wanted:
                cap_of_move = self.cap_of_move = np.array([_cap(m, float(zlim.get("vmax_m_s", math.inf))) for m in xy])
                # A line's cap: the least of its moves' (a line holds one move in practice).
                first_of_line = np.searchsorted(geo.line, geo.line, side="left")
                self.per_line = cap_of_move.copy()
                np.minimum.at(self.per_line, first_of_line, cap_of_move)
                # For the blend-arc check: XY length and cap changes along the moves, in program order.
                self.cum_len = np.concatenate([[0.0], np.cumsum(geo.length)])
                self.cum_chg = np.concatenate([[0], np.cumsum(cap_of_move[1:] != cap_of_move[:-1])])
                # Which moves a step may cross without their cap: the same for every window.
                self.exempt = _cap_exempt(cap_of_move, geo.length, self.last_move,
                                          MERGED_MOVE_M * (1 + 1e-6) if blended else 2e-6)
            # A Locus absorbs what is below its shortest piece (1 um) from its committed end, which lags the
            # programmed position by less than that: so a move below 2 um may be absorbed (folded).
            big = np.nonzero(geo.length >= 2e-6)[0]
            self.big_b = np.concatenate([[-1], big, [len(xy)]])
            # With blending, moves below MERGED_MOVE_M may be merged away (1 ppm of slack for the
            # length's rounding, here and in the blending).
            unmerged = np.nonzero(geo.length >= MERGED_MOVE_M * (1 + 1e-6))[0] if blended else big
            # The longest run of such moves: a merged line across a run passes near every move in it.
            # Runs at the start or the end of the program (no longer move before or after them) count too:
            # the bounds -1 and len(xy) stand for "none".
            self.bounds = np.concatenate([[-1], unmerged, [len(xy)]])
            self.longest_run = int(np.max(np.diff(self.bounds))) - 1 if blended else 0
            if self.caps_wanted and blended:
                # The beside rule's reach: a blend joins two pieces, and a short move between them merges
                # only into a neighbouring line at its own cap (blend.hpp). One whose F no neighbour shares
                # (nor the machine's speed, which clamps F) stays a piece: no blend across it.
                relative_vmax = min(sum(float(lim[f"robot_{r}"]["vmax_m_s"][j])
                                        for r in ("ab" if self.robots == 2 else "a")) for j in (0, 1))
                self.beside_bounds = np.union1d(self.bounds, _unmergeable(geo, cap_of_move, self.big_b,
                                                                          relative_vmax))
        self._curvature_arcs(summary, xy)
        # The runs of the line column (for the corner check and the stops' lengths): a plan whose lines
        # never decrease has at most one run per line of the program.
        self.runs = _Runs(int(geo.line.size + self.stop_lines.size + 2))
        self.corner: Optional[_CornerReach] = None
        # Running figures of the first pass.
        self.n = 0
        self.first: Dict[str, float] = {}
        self.tail: Dict[str, np.ndarray] = {}
        self.dev = -math.inf
        self.nonfinite = 0  # sample values, over all columns, that are not finite numbers
        self.lo_of = {c: math.inf for c in ("xa", "ya", "xb", "yb", "xc", "yc")}
        self.hi_of = {c: -math.inf for c in ("xa", "ya", "xb", "yb", "xc", "yc")}
        self.acc = {c: -math.inf for c in ("xa", "ya", "xb", "yb")}
        self.vel = {c: -math.inf for c in ("xa", "ya", "xb", "yb")}
        self.third = {c: -math.inf for c in ("xa", "ya", "xb", "yb")}
        self.mismatch = 0.0
        # The (4.15) bounds, where the summary says the split held them.
        self.shares = self.robots == 2 and bool(self.lim.get("contribution_applied"))
        self.share_below = self.share_above = -math.inf
        self.off_whole = -math.inf
        self.backwards = 0
        self.any_jumps = False
        self.skipped_worst = -math.inf
        self.stops_skipped = 0
        self.neither = 0
        self.sample_d = self.mid_d = -math.inf  # worst distance beyond its bound, of samples and of step midpoints
        self.speed_ratio = -math.inf  # worst step speed over its feed cap
        self.curvature_ratio = -math.inf  # worst (chord / T)^2 over an arc's curvature speed limit
        self.blend_ratio = -math.inf  # the same over the blend arcs the summary declares
        self.any_moving = self.any_mid = self.any_capped = False
        self.any_stop = False
        self.moved = 0.0

    def window(self, w: _Window) -> None:
        """The first pass over samples w.lo .. w.hi - 1."""
        T = self.T
        lo, hi = w.lo, w.hi
        e = hi if w.last else hi + 1  # one sample beyond the window: its last step needs it
        names = ("xa", "ya", "xb", "yb", "xc", "yc")
        if lo == 0:
            self.first = {c: float(w.get(c, 0, 1)[0]) for c in COLUMNS}
            self.first_step = {c: abs(float(w.get(c, 1, 2)[0]) - self.first[c]) if e > 1 else 0.0
                               for c in ("xa", "ya", "xb", "yb")}
        if w.last:
            self.n = hi
            self.tail = {c: w.get(c, max(hi - 2, 0), hi) for c in COLUMNS}
        # Counted apart: the running maxima take max(x, nan) = x, so a NaN past the first window would
        # pass every other check (review).
        self.nonfinite += sum(int(np.count_nonzero(~np.isfinite(w.get(c, lo, hi)))) for c in COLUMNS)
        t = w.get("t", lo, e)
        self.dev = max(self.dev, _max(np.abs(np.diff(t) - T)))
        for c in names:
            x = w.get(c, lo, hi)
            self.lo_of[c] = min(self.lo_of[c], float(x.min()))
            self.hi_of[c] = max(self.hi_of[c], float(x.max()))
        for c in ("xa", "ya", "xb", "yb"):
            x = w.col(c)
            # Second differences with the samples padded by their first and last (rest outside the plan).
            seg = w.get(c, max(lo - 1, 0), e)
            seg = np.concatenate([seg[:1] if lo == 0 else seg[:0], seg, seg[-1:] if w.last else seg[:0]])
            self.acc[c] = max(self.acc[c], float(np.max(np.abs(np.diff(seg, n=2) / T ** 2))))
            if hi - lo > 1 or not w.last:
                self.vel[c] = max(self.vel[c], float(np.max(np.abs(np.diff(w.get(c, lo, e)) / T))))
            if self.jerk[(c[1], "xy".index(c[0]))] is not None:
                # Third differences of the samples padded by two copies of their first and last.
                x0 = self.first[c]
                front = np.array([x0 if i < 0 else float(x[i - w.base]) for i in (lo - 2, lo - 1)])
                back = w.get(c, hi, hi + 1) if not w.last else np.repeat(w.get(c, hi - 1, hi), 2)
                seg = np.concatenate([front, w.get(c, lo, hi), back])
                self.third[c] = max(self.third[c], float(np.max(np.abs(np.diff(seg, 3)))))
        x0 = np.asarray(self.lim.get("start_m", [0.0, 0.0]), float)
        for k, axis in enumerate("xy"):
            a, b, c = (w.get(f"{axis}{r}", lo, hi) for r in "abc")
            expected = x0[k] + (a - self.first[f"{axis}a"]) - (b - self.first[f"{axis}b"])
            self.mismatch = max(self.mismatch, float(np.max(np.abs(c - expected))))
        if self.shares and e - lo > 1:
            below, above = _share_excess(w, lo, e, self.first, float(self.lim["contribution_min"]),
                                         float(self.lim["contribution_max"]), self.ulps)
            self.share_below, self.share_above = max(self.share_below, below), max(self.share_above, above)
        line = w.get("line", lo, e)
        line_int = np.rint(line).astype(int)
        m_ = hi - lo
        self.off_whole = max(self.off_whole, float(np.max(np.abs(line[:m_] - line_int[:m_]))))
        self.runs.add(line_int[:m_], lo)
        line_step = np.diff(line_int)
        self.backwards += int(np.count_nonzero(line_step < 0))
        X, Y = w.get("xc", lo, e), w.get("yc", lo, e)
        dx, dy = X[1:] - X[:-1], Y[1:] - Y[:-1]
        ST = np.sqrt(dx * dx + dy * dy)  # steps lo .. e - 2
        geo = self.geo
        jumps = np.nonzero(line_step > 0)[0]
        if jumps.size:
            self.any_jumps = True
            l1, l2 = line_int[jumps], line_int[jumps + 1]
            lo_s = np.searchsorted(self.lines_sorted, l1, side="right")
            hi_s = np.searchsorted(self.lines_sorted, l2, side="left")
            skipped = (self.cum[hi_s] - self.cum[lo_s]) - (self.cum_merged[hi_s] - self.cum_merged[lo_s])
            if self.blended and self.lines_sorted.size:
                # A blend arc carries the line it leaves and reaches at most half into the next move
                # (blend.hpp): a sample under the line it leaves may be up to half of that move on.
                first_skipped = np.minimum(lo_s, self.lines_sorted.size - 1)
                skipped = skipped - np.where(hi_s > lo_s, 0.5 * self.length_sorted[first_skipped], 0.0)
            self.skipped_worst = max(self.skipped_worst, float(np.max(skipped - ST[jumps])))
            stop_lines = self.stop_lines
            self.stops_skipped += int(np.sum(np.searchsorted(stop_lines, l2, side="left")
                                             - np.searchsorted(stop_lines, l1, side="right")))
        # Path: each sample on its line's move or a neighbour in program order.
        # Membership of each sample's line, taken once per run of equal lines.
        first_of_run = np.concatenate([[0], np.flatnonzero(line_int[1:] != line_int[:-1]) + 1])
        run_of = np.repeat(np.arange(first_of_run.size), np.diff(np.append(first_of_run, line_int.size)))
        run_line = line_int[first_of_run]
        OM = _member(run_line, geo.line)[run_of]
        is_stop = (_member(run_line, self.stop_lines)[run_of] & ~OM)[:m_]
        self.neither += int(m_ - np.count_nonzero(is_stop | OM[:m_]))
        if is_stop.any():
            self.any_stop = True
            idx = np.nonzero(is_stop)[0] + lo
            idx = idx[idx > 0]
            if idx.size:
                at = idx - w.base
                self.moved = max(self.moved, max(float(np.max(np.abs(w.col(c)[at] - w.col(c)[at - 1]), initial=0.0))
                                                 for c in ("xa", "ya", "xb", "yb")))
        if geo.line.size:
            self._path(w, lo, hi, e, m_, line_int, X, Y, OM, ST)
        if self.arc_lines.size and e - lo > 1:
            self._curvature(line_int, X, Y, ST)
        if self.blend_lines.size and e - lo > 1:
            self._blend_curvature(line_int, X, Y, ST)

    def _blend_curvature(self, line_int: np.ndarray, X: np.ndarray, Y: np.ndarray, ST: np.ndarray) -> None:
        """Steps that reach a declared blend arc, against its curvature speed limit over the part they
        cover. A blend arc carries the line it leaves (L): a sample whose line is below L lies before
        it, one above L after it, and one on L on the arc (on its circle, within its sweep) or before it.
        A step covers the arc from its first sample's angle (the arc's start from before) to its
        second's (the arc's end from after); nothing where the second lies before it, or where it
        covers less than a nanometre."""
        la, lb = line_int[:-1], line_int[1:]
        lo_i = np.searchsorted(self.blend_lines, la, side="left")
        hi_i = np.searchsorted(self.blend_lines, lb, side="right")
        # A step at rest (between blocks the sample repeats while its line jumps over every arc of
        # the blocks between) cannot exceed a limit: left out, so that the loop runs over a moving
        # step's few arcs only.
        count = np.where(ST > 0.0, hi_i - lo_i, 0)
        for j in range(int(count.max(initial=0))):
            steps = np.nonzero(count > j)[0]
            arc = lo_i[steps] + j
            tag = self.blend_lines[arc]
            cx, cy, r, a0, sweep, bx, by = self.blend_table[arc].T
            sign = np.where(sweep > 0, 1.0, -1.0)
            ang = []
            for k, ln in ((steps, la[steps]), (steps + 1, lb[steps])):
                px, py = X[k] - cx, Y[k] - cy
                on = (ln == tag) & (np.abs(np.hypot(px, py) - r) < 1e-9)
                swept = np.zeros(steps.size)
                at = np.nonzero(on)[0]  # the angle only of the samples on the arc's circle (few)
                swept[at] = np.mod((np.arctan2(py[at], px[at]) - a0[at]) * sign[at] + 1e-9, 2 * np.pi) - 1e-9
                on[at] &= swept[at] <= np.abs(sweep[at]) + 1e-9
                ang.append((on, np.clip(swept, 0.0, np.abs(sweep))))
            (on1, s1), (on2, s2) = ang
            s1 = np.where(on1, s1, 0.0)  # before the arc: from its start
            after = lb[steps] > tag
            # A sample off the arc on its line lies before it where the line has one arc (the arc
            # ends the line). Where it has several, the arc's chord places it: a point on the
            # tangents before the arc lies behind the chord's middle along the chord (the arc turns
            # by at most pi), one on the tangents after it beyond; a point farther from the arc than
            # the step could run (twice its chord, plus the arc's chord) is on neither side of it.
            several = self.blend_count[arc] > 1
            if several.any():
                mx, my, ux, uy, c = self.blend_chord[arc].T
                reach = 2.0 * ST[steps] + c
                side = []
                for k in (steps, steps + 1):
                    qx, qy = X[k] - mx, Y[k] - my
                    near = np.hypot(qx, qy) <= reach
                    side.append((near & (qx * ux + qy * uy < 0.0), near & (qx * ux + qy * uy > 0.0)))
                ahead = several & (la[steps] == tag) & ~on1 & ~side[0][0]
                after = after | (several & (lb[steps] == tag) & ~on2 & side[1][1])
            else:
                ahead = np.zeros(steps.size, dtype=bool)
            s2 = np.where(after, np.abs(sweep), s2)
            # Less than a nanometre of the arc is a sample at its tangent point rounded onto it (the
            # planner reads such a sample on the neighbour: no cap of the arc's).
            covered = (after | on2) & ~ahead & ((s2 - s1) * r > 1e-9)
            if not covered.any():
                continue
            s1, s2, a0, sign, r, bx, by = (v[covered] for v in (s1, s2, a0, sign, r, bx, by))
            th0, th1 = a0 + sign * s1, a0 + sign * s2
            f = least_box_factor(th0, th1, bx, by)
            speed2 = (ST[steps[covered]] / self.T) ** 2
            self.blend_ratio = max(self.blend_ratio, float(np.max(speed2 / (r * f))))

    def _curvature_arcs(self, summary: Mapping[str, Any], xy: List[Any]) -> None:
        """The programmed arcs whose steps the curvature speed check holds: per source line that
        holds one XY move, an arc, in a block whose row says ``curvature_speed_cap``: its circle,
        sweep and the block's relative box (sorted by line)."""
        lim = self.lim
        rows = (summary.get("program") or {}).get("blocks") or []
        aa = [float(a) for a in lim["robot_a"]["amax_m_s2"]]
        ab = [float(a) for a in lim["robot_b"]["amax_m_s2"]]
        spans, boxes = [], []
        blends: List[Tuple[Any, ...]] = []
        for i, row in enumerate(rows):
            if not (isinstance(row, Mapping) and row.get("kind") == "contour"):
                continue
            # Every contour row says whether its plan held the cap: a row without it is not skipped.
            capped = row.get("curvature_speed_cap")
            if not isinstance(capped, bool):
                raise InputError(f"summary.json: program.blocks[{i}].curvature_speed_cap: {capped!r} is not "
                                 "true or false")
            if not capped:
                continue
            if self.robots == 1:
                box = (aa[0], aa[1])
            else:
                r = row.get("split_a")
                if not (isinstance(r, (list, tuple)) and len(r) == 2):
                    continue  # a split per step is a straight block's: no arc
                r = [float(x) for x in r]
                box = tuple(min(aa[k] / r[k] if r[k] > 0 else math.inf, ab[k] / (1 - r[k]) if r[k] < 1 else math.inf)
                            for k in range(2))
            spans.append((int(row["first_line"]), int(row["last_line"])))
            boxes.append(box)
            for arc in row.get("blend_arcs") or []:
                try:
                    if len(arc) != 6:
                        raise ValueError("not 6 numbers")
                    blends.append((int(arc[0]), *(float(x) for x in arc[1:6]), box[0], box[1]))
                except (TypeError, ValueError) as e:
                    raise InputError(f"summary.json: program.blocks[{i}].blend_arcs: {arc!r} is not [line, centre x, "
                                     f"centre y, radius, start angle, sweep] ({e})") from None
        # Lines that hold a straight XY move are no arc's (most of a CAM program's): left out first.
        straight = {m.line for m in xy if m.center is None}
        of_line: Dict[int, List[Any]] = {}
        for m in xy:
            if m.line not in straight:
                of_line.setdefault(m.line, []).append(m)
        starts = np.array([a for a, _ in spans], dtype=int)
        table = []
        for line, moves in of_line.items():
            m = moves[0]
            if not spans or any(k.center is None or k.ccw != m.ccw for k in moves):
                continue
            b = int(np.searchsorted(starts, line, side="right")) - 1
            if b < 0 or line > spans[b][1]:
                continue
            cx, cy = _arc_centre(moves[-1])
            # An arc of P turns is read as full circles and then the programmed arc, all on one
            # circle: one entry of the whole sweep. Moves on other circles leave the line out.
            if any(math.hypot(c[0] - cx, c[1] - cy) > 1e-9 for c in map(_arc_centre, moves)):
                continue
            r, sweep = _arc_sweep(moves[-1].start[:2], moves[-1].end[:2], moves[-1].center, m.ccw)
            sweep += math.copysign(2 * math.pi * (len(moves) - 1), sweep)
            a0 = math.atan2(m.start[1] - cy, m.start[0] - cx)
            table.append((line, cx, cy, r, a0, sweep, boxes[b][0], boxes[b][1]))
        table.sort()
        arr = np.array(table, dtype=float).reshape(-1, 8)
        self.arc_lines = arr[:, 0].astype(int)
        self.arc_table = arr[:, 1:]
        # Blend arcs by line, those of one line in the order declared (the rows list them along the
        # path): a line re-aimed as two pieces has a blend between them and one at its end.
        blends.sort(key=lambda b: b[0])
        arr = np.array(blends, dtype=float).reshape(-1, 8)
        self.blend_lines = arr[:, 0].astype(int)
        self.blend_table = arr[:, 1:]
        per_line = Counter(self.blend_lines.tolist())
        self.blend_count = np.array([per_line[ln] for ln in self.blend_lines.tolist()], dtype=int)
        # Each arc's chord: its middle, unit direction (start to end) and length, which place a
        # sample of a line with several arcs before or after one of them (below).
        cx, cy, r, a0, sweep = arr[:, 1:6].T
        sx, sy = cx + r * np.cos(a0), cy + r * np.sin(a0)
        ex, ey = cx + r * np.cos(a0 + sweep), cy + r * np.sin(a0 + sweep)
        chord = np.hypot(ex - sx, ey - sy)
        unit = np.where(chord > 0, chord, 1.0)
        self.blend_chord = np.column_stack([0.5 * (sx + ex), 0.5 * (sy + ey), (ex - sx) / unit, (ey - sy) / unit,
                                            chord])
        self.blend_off_path = self._blend_arcs_off_path()
        self.blend_untangent = self._blend_arcs_untangent()

    def _blend_arcs_off_path(self) -> float:
        """How far the declared blend arcs (their ends and middle) lie from the programmed moves,
        beyond those moves' corner tolerance plus the path and chord tolerances (m; -inf: none).
        The arcs' radii set the steps' curvature limit, so the planner's word for them is checked:
        an arc declared larger than the one planned strays from the corner it rounds."""
        geo, table = self.geo, self.blend_table
        n_moves = len(geo.line)
        if not len(table) or not n_moves:
            return -math.inf
        cx, cy, r, a0, sweep = table[:, :5].T
        near = np.clip(np.searchsorted(geo.line, self.blend_lines, side="right") - 1, 0, n_moves - 1)
        window = [np.clip(near + o, 0, n_moves - 1) for o in range(-_BLEND_WINDOW, _BLEND_WINDOW + 1)]
        tol = np.max(np.stack([geo.tol[c] for c in window]), axis=0)
        slack = self.path_tol + self.chord_tol * (1 + 1e-9) + 1e-12
        worst = -math.inf
        for ang in (a0, a0 + 0.5 * sweep, a0 + sweep):
            px, py = cx + r * np.cos(ang), cy + r * np.sin(ang)
            excess = _least_distance(geo, px, py, window) - tol - slack
            # A long merged run can put an arc's nearest moves outside the window: those few are
            # measured against every move.
            for i in np.nonzero(excess > 0)[0]:
                every = np.arange(n_moves)
                d = geo.distance(np.full(n_moves, px[i]), np.full(n_moves, py[i]), every)
                excess[i] = float(np.min(d - geo.tol)) - slack
            worst = max(worst, float(np.max(excess)))
        return worst

    def _blend_arcs_untangent(self) -> float:
        """How far the declared blend arcs turn away from the program at their ends, beyond the
        corner and chord tolerances (m; -inf: none). A blend arc is tangent to the pieces it joins,
        and those run within the corner tolerance along the programmed moves: at each end, its
        tangent held over its own chord c strays from the direction of the nearest programmed move
        by c sin(angle) (c where it runs against it), which must stay within the corner tolerance
        (a merged line turns from the moves it replaces by its drift over its length, which is at
        least c) plus the chord tolerance. The least over the moves near the end, each move's
        distance beyond its tolerance added: an arc with the right ends and a larger radius than
        the corner's meets both moves at an angle, which its distance from them need not show."""
        geo, table = self.geo, self.blend_table
        n_moves = len(geo.line)
        if not len(table) or not n_moves:
            return -math.inf
        cx, cy, r, a0, sweep = table[:, :5].T
        chord = self.blend_chord[:, 4]
        near = np.clip(np.searchsorted(geo.line, self.blend_lines, side="right") - 1, 0, n_moves - 1)
        window = [np.clip(near + o, 0, n_moves - 1) for o in range(-_BLEND_WINDOW, _BLEND_WINDOW + 1)]
        tol = np.max(np.stack([geo.tol[c] for c in window]), axis=0)
        slack = self.path_tol + self.chord_tol * (1 + 1e-9) + 1e-12
        sense = np.where(sweep > 0, 1.0, -1.0)
        worst = -math.inf
        for ang in (a0, a0 + sweep):
            px, py = cx + r * np.cos(ang), cy + r * np.sin(ang)
            tx, ty = -sense * np.sin(ang), sense * np.cos(ang)  # the direction of travel at that end
            best = np.full(len(table), math.inf)
            for k in window:
                d = geo.distance(px, py, k)
                vx, vy = geo.end[k, 0] - geo.start[k, 0], geo.end[k, 1] - geo.start[k, 1]
                on_arc = geo.arc[k]
                th = np.arctan2(py - geo.center[k, 1], px - geo.center[k, 0])
                arc_sense = np.where(geo.sweep[k] >= 0, 1.0, -1.0)
                vx = np.where(on_arc, -arc_sense * np.sin(th), vx)
                vy = np.where(on_arc, arc_sense * np.cos(th), vy)
                norm = np.hypot(vx, vy)
                norm = np.where(norm > 0, norm, 1.0)
                cos_t = (tx * vx + ty * vy) / norm
                sin_t = np.abs(tx * vy - ty * vx) / norm
                turn = chord * np.where(cos_t >= 0, sin_t, 1.0)
                best = np.minimum(best, turn + np.maximum(0.0, d - geo.tol[k] - slack))
            worst = max(worst, float(np.max(best - tol - self.chord_tol * (1 + 1e-9) - 1e-12)))
        return worst

    def _curvature(self, line_int: np.ndarray, X: np.ndarray, Y: np.ndarray, ST: np.ndarray) -> None:
        """Steps with both samples on their line's programmed arc (and the chord's midpoint inside its
        circle: not a tangent neighbour through a shared joint), against the arc's curvature speed
        limit: the least of r (bx |cos| + by |sin|) over the normal's angles the step covers (concave on
        each quarter turn: its ends, or bx / by at an axis direction it crosses)."""
        la, lb = line_int[:-1], line_int[1:]
        pos = np.searchsorted(self.arc_lines, la)
        pos_c = np.minimum(pos, self.arc_lines.size - 1)
        cand = np.nonzero((la == lb) & (self.arc_lines[pos_c] == la))[0]
        if not cand.size:
            return
        cx, cy, r, a0, sweep, bx, by = self.arc_table[pos_c[cand]].T
        sign = np.where(sweep > 0, 1.0, -1.0)
        ends = []
        for j in (cand, cand + 1):
            px, py = X[j] - cx, Y[j] - cy
            swept = np.mod((np.arctan2(py, px) - a0) * sign + 1e-9, 2 * np.pi) - 1e-9
            on = (np.abs(np.hypot(px, py) - r) < 1e-9) & (swept <= np.abs(sweep) + 1e-9)
            ends.append((on, swept))
        mx, my = 0.5 * (X[cand] + X[cand + 1]) - cx, 0.5 * (Y[cand] + Y[cand + 1]) - cy
        on = ends[0][0] & ends[1][0] & (np.hypot(mx, my) < r)
        if not on.any():
            return
        s0, s1 = ends[0][1][on], ends[1][1][on]
        s1 = s1 - 2 * np.pi * np.round((s1 - s0) / (2 * np.pi))  # a full circle's joint is at 0 and 2 pi
        a0, sign, r, bx, by = a0[on], sign[on], r[on], bx[on], by[on]
        th0, th1 = a0 + sign * s0, a0 + sign * s1
        f = least_box_factor(th0, th1, bx, by)
        speed2 = (ST[cand[on]] / self.T) ** 2
        self.curvature_ratio = max(self.curvature_ratio, float(np.max(speed2 / (r * f))))

    def _path(self, w: _Window, lo: int, hi: int, e: int, m_: int, line_int: np.ndarray, X: np.ndarray,
              Y: np.ndarray, OM: np.ndarray, ST: np.ndarray) -> None:
        """Every sample, and the middle of every step, near its programmed moves; every step within
        its feed cap (the window's samples lo .. e - 1)."""
        geo, last_move, big_b, blended, T = self.geo, self.last_move, self.big_b, self.blended, self.T
        bounds, longest_run, path_tol, chord_tol = self.bounds, self.longest_run, self.path_tol, self.chord_tol
        caps_wanted = self.caps_wanted
        if caps_wanted:
            per_line, cap_of_move, exempt = self.per_line, self.cap_of_move, self.exempt
            cum_len, cum_chg = self.cum_len, self.cum_chg
            if blended:
                beside_bounds = self.beside_bounds
        sample_d, mid_d, speed_ratio = self.sample_d, self.mid_d, self.speed_ratio
        any_moving, any_mid, any_capped = self.any_moving, self.any_mid, self.any_capped
        # Every index below is a function of the sample's line alone: taken once per run of equal
        # lines (a plan holds a line for many samples), then spread over the run's samples.
        cut = np.flatnonzero(line_int[1:] != line_int[:-1]) + 1
        first_of_run = np.concatenate([[0], cut])
        run_of = np.repeat(np.arange(first_of_run.size), np.diff(np.append(first_of_run, line_int.size)))
        li = line_int[first_of_run]
        # Moves are in program order, so their lines never decrease: first and last move of a line by search.
        lo_i = np.searchsorted(geo.line, li, side="left")
        hi_i = np.searchsorted(geo.line, li, side="right") - 1
        has = lo_i <= hi_i
        k = np.where(has, lo_i, -1)
        kl = np.where(has, hi_i, -1)
        nxt = np.searchsorted(geo.line, li, side="right")
        prev = np.clip(np.where(k >= 0, k - 1, nxt - 1), 0, last_move)
        nxt = np.clip(np.where(kl >= 0, kl + 1, nxt), 0, last_move)
        k = np.where(k >= 0, k, prev)
        kl = np.where(kl >= 0, kl, prev)
        # Moves below 2 um may be absorbed by a Locus: a blend may join the moves on either
        # side of them, so the neighbours beyond any run of such moves are candidates too.
        # (-1 and len(xy) stand for "no such move" before the first and after the last).
        pb = big_b[np.searchsorted(big_b, k, side="left") - 1]
        nb = big_b[np.searchsorted(big_b, kl, side="right")]
        if caps_wanted and blended:
            reach_lo = beside_bounds[np.searchsorted(beside_bounds, k, side="left") - 1][run_of]
            reach_hi = beside_bounds[np.searchsorted(beside_bounds, kl, side="right")][run_of]
        lo_i, hi_i, has, k, kl, prev, nxt, pb, nb = (v[run_of] for v in (lo_i, hi_i, has, k, kl, prev, nxt, pb, nb))
        cand = [k, kl, prev, nxt, np.clip(pb, 0, last_move), np.clip(nb, 0, last_move)]
        # A blend across a merged tiny move: the moves beyond a run of them are candidates too,
        # and (below, where the run has more than one) the moves inside it.
        run_lo = run_hi = None
        if blended:
            run_lo = bounds[np.searchsorted(bounds, k[first_of_run], side="left") - 1][run_of]
            run_hi = bounds[np.searchsorted(bounds, kl[first_of_run], side="right")][run_of]
            cand += [np.clip(run_lo, 0, last_move), np.clip(run_hi, 0, last_move)]
        # Folding such a move into its neighbour moves that neighbour's start, or its end
        # (the Locus re-aims the piece before an absorbed move at the move's end), by its length.
        folded = np.where((nb - pb) > (kl - k) + 2, 1e-6, 0.0)
        m_ = hi - lo
        own = _unique([c[:m_] for c in cand])
        d = _least_distance(geo, X[:m_], Y[:m_], own)
        bound = np.max(np.stack([geo.tol[c] for c in own]), axis=0) + path_tol + folded[:m_]
        if run_lo is not None:
            _inside_runs(geo, X[:m_], Y[:m_], d, k[:m_], kl[:m_], run_lo[:m_], run_hi[:m_], longest_run,
                         bound)
        moving = OM[:m_]
        if moving.any():
            any_moving = True
            sample_d = max(sample_d, _worst_beyond(geo, X[:m_], Y[:m_], d, bound, moving,
                                                   None if run_lo is None else run_lo[:m_],
                                                   None if run_hi is None else run_hi[:m_], sample_d))
        ns = e - lo - 1  # steps lo .. e - 2
        if ns > 0:
            mx, my = 0.5 * (X[1:] + X[:-1]), 0.5 * (Y[1:] + Y[:-1])
            cm = _unique([np.minimum(c[1:], c[:-1]) for c in cand] + [np.maximum(c[1:], c[:-1]) for c in cand])
            dm = _least_distance(geo, mx, my, cm)
            # A step across moves shorter than itself passes every move between its samples' lines.
            _spanned(geo, mx, my, dm, np.minimum(k[1:], k[:-1]), np.maximum(kl[1:], kl[:-1]))
            bm = (np.max(np.stack([geo.tol[c] for c in cm]), axis=0) + chord_tol * (1 + 1e-9) + path_tol
                  + np.maximum(folded[1:], folded[:-1]))
            if run_lo is not None:
                _inside_runs(geo, mx, my, dm, np.minimum(k[1:], k[:-1]), np.maximum(kl[1:], kl[:-1]),
                             np.minimum(run_lo[1:], run_lo[:-1]), np.maximum(run_hi[1:], run_hi[:-1]),
                             longest_run, bm)
            st = ST
            mv = (OM[1:] | OM[:-1]) & (st > 0)
            if mv.any():
                any_mid = True
                mid_d = max(mid_d, _worst_beyond(
                    geo, mx, my, dm, bm, mv, None if run_lo is None else np.minimum(run_lo[1:], run_lo[:-1]),
                    None if run_hi is None else np.maximum(run_hi[1:], run_hi[:-1]), mid_d))
            if caps_wanted:
                step_cap = _step_caps(per_line, cap_of_move, exempt, has, lo_i, hi_i, last_move)
                if blended:
                    # A blend arc carries the line it leaves, but past its middle it runs beside
                    # the next move: a sample nearer to a slower neighbour than to its own line's
                    # moves is held to that neighbour's F too.
                    reach = [np.clip(reach_lo, 0, last_move), np.clip(reach_hi, 0, last_move)]
                    beside = _beside_caps(geo, cap_of_move, X, Y,
                                          np.where(has, per_line[np.clip(lo_i, 0, last_move)], -math.inf),
                                          cand[:6] + reach, path_tol + folded, k[:e - lo], kl[:e - lo],
                                          cum_len, cum_chg)
                    step_cap = np.minimum(step_cap, np.minimum(beside[1:], beside[:-1]))
                finite = np.isfinite(step_cap)
                if finite.any():
                    any_capped = True
                    speed = st / T
                    speed_ratio = max(speed_ratio, float(np.max(speed[finite] / np.maximum(step_cap[finite],
                                                                                           1e-300))))
        self.sample_d, self.mid_d, self.speed_ratio = sample_d, mid_d, speed_ratio
        self.any_moving, self.any_mid, self.any_capped = any_moving, any_mid, any_capped

    def first_pass_done(self) -> None:
        """Every sample seen once: the runs of the line column give each vertex's steps."""
        self.runs.finish(self.n)
        if self.geo.line.size and self.n > 1 and self.runs.monotone:
            self.corner = _CornerReach(self.geo, self.runs)

    def _stop_shortfall(self) -> float:
        """The largest time a stop or dwell is short of what the program asks (s), from the runs of
        the line column. A stop spans its samples and the period before its first. The last of a run
        of stops also has the next block's first sample, which repeats its position: (n + 1) T. One
        followed at once by another stop's sample does not: n T (as the program's certificate counts it)."""
        runs, n = self.runs, self.n
        if runs.overflow:
            return math.nan
        stop_run = _member(runs.val, self.stop_lines) & ~_member(runs.val, self.geo.line)
        present, inv = np.unique(runs.val[stop_run], return_inverse=True)
        counts = np.zeros(present.size, dtype=np.int64)
        np.add.at(counts, inv, runs.length[stop_run])
        last = np.full(present.size, -1, dtype=np.int64)
        np.maximum.at(last, inv, runs.start[stop_run] + runs.length[stop_run] - 1)
        nxt = np.minimum(last + 1, n - 1)
        nxt_line = runs.at(nxt)
        nxt_stop = _member(nxt_line, self.stop_lines) & ~_member(nxt_line, self.geo.line)
        inside = (last + 1 < n) & nxt_stop & (nxt_line != present)
        periods = counts + np.where(inside, 0, 1)
        return max((self.rest_need[int(ln)] - k * self.T for ln, k in zip(present, periods)), default=0.0)

    def result(self) -> List[Check]:
        """The checks, in their order of old."""
        lim, T, n = self.lim, self.T, self.n
        out = [within("sample values that are not finite numbers", float(self.nonfinite), 0.0)]
        t0, t1 = self.first["t"], float(self.tail["t"][-1])
        # t = k T is rounded to its magnitude: a difference of two samples is off by up to an ulp of the
        # largest t (7.7e-12 s at t = 47 075 s, a 13 h board outline, against 1e-9 T = 2e-12).
        t_ulp = float(np.spacing(max(abs(t0), abs(t1))))
        out.append(within("sample period deviation (s)", self.dev if n > 1 else 0.0, 1e-9 * T + 4.0 * t_ulp))
        out.append(within("duration matches the last sample (s)", abs(t1 - t0 - self.duration_s), 1e-9))
        for robot in ("a", "b"):
            rl = lim[f"robot_{robot}"]
            amax = [float(v) for v in rl["amax_m_s2"]]
            vmax = [float(v) for v in rl["vmax_m_s"]]
            scale = max(max(self.hi_of[f"{a}{robot}"], -self.lo_of[f"{a}{robot}"]) for a in "xy")
            rounding = self.ulps * np.finfo(float).eps * max(scale, 1e-3) / T ** 2
            for k, axis in enumerate("xy"):
                c = f"{axis}{robot}"
                out.append(within(f"max |{axis}''| of robot {robot.upper()} (m/s^2)", self.acc[c], amax[k] + rounding))
                jerk = self.jerk[(robot, k)]
                if jerk is not None:  # the one jerk definition (verify/limits.py), at rest before and after
                    out.extend(third_difference_check(f"{axis} of robot {robot.upper()}", self.third[c], T,
                                                      float(jerk), rounding * T ** 2 / 8.0))
                if lim.get("velocity_limits") and n > 1:
                    out.append(within(f"max |{axis}'| of robot {robot.upper()} (m/s)", self.vel[c],
                                      vmax[k] * (1 + 1e-9) + rounding * T))
                travel = rl.get("travel_m")
                if travel is not None:
                    lo_t, hi_t = (-np.inf if v is None else float(v) for v in travel[k])
                    out.append(within(f"robot {robot.upper()} outside its {axis} travel (m)",
                                      max(0.0, lo_t - self.lo_of[c], self.hi_of[c] - hi_t), 0.0))
        if self.robots == 1:
            out.append(within("robot B held still (m)", max(max(self.hi_of[c] - self.first[c],
                                                                 self.first[c] - self.lo_of[c]) for c in ("xb", "yb")),
                              0.0))
        rel_scale = max(0.0, self.hi_of["xc"], -self.lo_of["xc"], self.hi_of["yc"], -self.lo_of["yc"])
        out.append(within("xc, yc = start + (A - A0) - (B - B0) (m)", self.mismatch,
                          1e-12 + self.ulps * np.finfo(float).eps * max(1.0, rel_scale)))
        if self.share_below > -math.inf:
            out.append(within("robot A's share of each step, below contribution_min (less rounding)",
                              self.share_below, 0.0))
            out.append(within("robot A's share of each step, above contribution_max (less rounding)",
                              self.share_above, 0.0))
        out.append(within("line column holds whole source line numbers", self.off_whole, 0.0))
        out.append(within("source lines go backwards (count)", self.backwards, 0))
        if self.any_jumps:
            out.append(within("programmed XY length skipped between two samples, beyond the step (m)",
                              self.skipped_worst, 2 * self.tol_max + 2 * self.chord_tol + 1e-9))
            out.append(within("stops or dwells with no sample of their own (count)", self.stops_skipped, 0))
        first, last = int(np.rint(self.first["line"])), int(np.rint(self.tail["line"][-1]))
        ls, cum, cum_merged = self.lines_sorted, self.cum, self.cum_merged
        i_first = np.searchsorted(ls, first, side="left")
        i_last = np.searchsorted(ls, last, side="right")
        before = cum[i_first] - cum_merged[i_first]
        after = (cum[-1] - cum[i_last]) - (cum_merged[-1] - cum_merged[i_last])
        out.append(within("programmed XY length before the first or after the last sample's line (m)",
                          float(max(before, after)), self.tol_max + 1e-9))
        # Both ways: every programmed corner (each XY move's end) near the steps of its two moves' lines
        # (NaN, which fails, where the line column goes backwards: its runs are no order to search).
        if self.geo.line.size and n > 1:
            reach = self.corner.worst() if self.corner is not None else math.nan
            out.append(within("programmed corner distance from the steps, beyond corner + chord tolerance (m)",
                              reach - self.chord_tol * (1 + 1e-9) - self.path_tol, 0.0))
        out.append(within("samples whose line is neither a move nor a stop (count)", self.neither, 0))
        if self.any_moving:
            out.append(within("sample distance from its programmed move, beyond the corner tolerance (m)",
                              self.sample_d, 0.0))
        if self.any_mid:
            out.append(within("step midpoint distance from the program, beyond corner + chord tolerance (m)",
                              self.mid_d, 0.0))
        if self.any_capped:
            out.append(within("step speed over its feed cap - 1", self.speed_ratio - 1.0, 1e-6))
        if self.curvature_ratio > -math.inf:
            # The chord is shorter than the arc by ~phi^2/24 (phi the step's angle): allow 1e-4 of it.
            out.append(within("(step speed / arc's curvature speed limit)^2 - 1", self.curvature_ratio - 1.0, 1e-4))
        if self.blend_ratio > -math.inf:
            # A step across a whole blend arc has a chord well below its arc: 1e-4 is for rounding.
            out.append(within("(step speed / blend arc's curvature speed limit)^2 - 1", self.blend_ratio - 1.0, 1e-4))
        if self.blend_off_path > -math.inf:
            out.append(within("declared blend arc off the program, beyond corner + path + chord tolerance (m)",
                              max(self.blend_off_path, 0.0), 0.0))
            out.append(within("declared blend arc's end tangent off the program over its chord, beyond corner + "
                              "chord tolerance (m)", max(self.blend_untangent, 0.0), 0.0))
        # At rest during stops and dwells, for long enough.
        if self.any_stop:
            out.append(within("motion during a stop or dwell (m)", self.moved, 0.0))
            out.append(within("stop or dwell shorter than the program asks (s)", self._stop_shortfall(), 1e-9))
        rest_bound = max(max(lim[f"robot_{r}"]["amax_m_s2"]) for r in "ab") * T * (1 + 1e-9)
        ends = ("xa", "ya", "xb", "yb")
        tail = self.tail
        first_v = max(self.first_step[c] for c in ends) / T if n > 1 else 0.0
        last_v = max(abs(float(tail[c][-1]) - float(tail[c][-2])) for c in ends) / T if n > 1 else 0.0
        out.append(within("robot speed over the first step, from rest (m/s)", first_v, rest_bound))
        out.append(within("robot speed over the last step, to rest (m/s)", last_v, rest_bound))
        return out


def _cap_exempt(cap_of_move: np.ndarray, length: np.ndarray, last_move: int, resolved_m: float) -> np.ndarray:
    """The moves a step between other moves' samples may cross without being held to their cap: a
    move shorter than ``resolved_m`` may be merged into or absorbed by a neighbour's piece, whose cap
    the planner then holds. One that blending may merge is exempt only where merging it costs no F:
    at a cap not below the lower of its neighbours' (blending merges only pieces at the same cap),
    so a slow one is checked. One below 2 um may be absorbed by the Locus at any cap."""
    nb_cap = np.minimum(cap_of_move[np.clip(np.arange(last_move + 1) - 1, 0, last_move)],
                        cap_of_move[np.clip(np.arange(last_move + 1) + 1, 0, last_move)])
    return (length < min(resolved_m, 2e-6)) | ((length < resolved_m) & (cap_of_move >= nb_cap))


def _unmergeable(geo: "_Geometry", cap_of_move: np.ndarray, big_b: np.ndarray, relative_vmax: float) -> np.ndarray:
    """The moves of 2 um or more that blending cannot merge (it merges a short piece only into a
    neighbouring line at its own cap, drifting by an arc's reach from its kept end, within half the
    tolerance of the joints it touches: blend.cpp):
    - a cap below the relative motion's least speed limit (so the planner's cap is F itself, not a
      clamp to the machine's speed along a neighbour) that differs from every move's cap between the
      nearest moves of 2 um or more on either side (a Locus may absorb the shorter ones, making those
      its neighbours); equal caps to a relative 1e-9 count as shared (the readers round alike, not
      bit for bit);
    - an arc between moves of 2 um or more (pieces that end where programmed, so the arc starts
      there, and none absorbed after it re-aims its end) whose reach (its chord up to a half turn,
      its diameter beyond) exceeds half the largest tolerance of it and its neighbours."""
    length, c = geo.length, cap_of_move
    n = length.size
    idx = np.arange(n)
    before, after = np.clip(idx - 1, 0, n - 1), np.clip(idx + 1, 0, n - 1)
    shares = np.zeros(n, dtype=bool)
    for nb in (before, after):
        shares |= (nb != idx) & (np.abs(c[nb] - c) <= 1e-9 * c)
    cand = np.nonzero((length >= 2e-6) & (c < relative_vmax) & ~shares)[0]
    j = np.searchsorted(big_b, cand, side="left")  # big_b[j] == cand
    lo, hi = np.maximum(big_b[j - 1], 0), np.minimum(big_b[j + 1], n - 1)
    keep = np.ones(cand.size, dtype=bool)
    for q in np.nonzero(hi - lo > 2)[0]:  # moves below 2 um beside it (rare): their caps and those beyond
        i = cand[q]
        others = np.concatenate([c[lo[q]:i], c[i + 1:hi[q] + 1]])
        keep[q] = not np.any(np.abs(others - c[i]) <= 1e-9 * c[i])
    reach = 2 * geo.radius * np.sin(0.5 * np.minimum(np.abs(geo.sweep), math.pi))
    tol = np.maximum(geo.tol, np.maximum(geo.tol[before], geo.tol[after]))
    wide = (geo.arc & (length >= 2e-6) & ((idx == 0) | (length[before] >= 2e-6))
            & ((idx == n - 1) | (length[after] >= 2e-6)) & (reach > 0.5 * tol * (1 + 1e-6)))
    return np.union1d(cand[keep], np.nonzero(wide)[0])


def _step_caps(per_line: np.ndarray, cap_of_move: np.ndarray, exempt: np.ndarray, has: np.ndarray,
               lo_i: np.ndarray, hi_i: np.ndarray, last_move: int) -> np.ndarray:
    """Each step's feed cap: the least cap of the moves it touches, as the tool runs at the step's
    speed along all of it (the planner holds a step to the least F of the segments it covers). The
    moves of its two samples' lines, and every move between them but the ``exempt`` ones
    (:func:`_cap_exempt`). A sample on no move (a stop) adds no cap."""
    caps = np.where(has, per_line[np.clip(lo_i, 0, last_move)], math.inf)
    step_cap = np.minimum(caps[1:], caps[:-1])
    # Moves strictly between the two samples' lines (rare: a step across a move shorter than itself).
    after_a = np.where(has[:-1], hi_i[:-1], lo_i[:-1] - 1) + 1
    before_b = lo_i[1:] - 1
    for j in np.nonzero(before_b >= after_a)[0]:
        between = np.arange(after_a[j], before_b[j] + 1)
        between = between[(between >= 0) & (between <= last_move)]
        between = between[~exempt[between]]
        if between.size:
            step_cap[j] = min(step_cap[j], float(np.min(cap_of_move[between])))
    return step_cap


def _beside_caps(geo: "_Geometry", cap_of_move: np.ndarray, px: np.ndarray, py: np.ndarray, own_cap: np.ndarray,
                 cands: List[np.ndarray], slack: np.ndarray, own_lo: np.ndarray, own_hi: np.ndarray,
                 cum_len: np.ndarray, cum_chg: np.ndarray) -> np.ndarray:
    """Each sample's cap from the moves it runs beside: the least cap of the candidate moves below
    its own line's cap that lie nearer to it (by more than its slack: the path tolerance, plus the
    1 um by which folding an absorbed neighbour moves its own line's ends) than every candidate at
    or above that cap (its own line's moves among them); inf where there is none, and at a stop's
    samples (own_cap -inf: at rest, their steps are held by their moving neighbours' lines).
    A slower move below ABSORBED_MOVE_M is none of these: the Locus may absorb it into its
    neighbour's piece, whose cap the planner then holds (as :func:`_cap_exempt` exempts it).

    A candidate outside its own line's moves (own_lo .. own_hi) counts only where a blend
    arc can join the two: the moves between merged into either side (at most one cap change from
    the candidate to the own moves: blending merges only pieces at one cap) or absorbed by the
    Locus (below 2 um in all). A move 1 000 sub-micrometre moves back that the path happens to
    pass near is not under way."""
    out = np.full(px.size, math.inf)
    m = px.size
    cs = [np.asarray(c[:m]) for c in cands]
    absorbable = geo.length < ABSORBED_MOVE_M
    any_slower = np.zeros(m, dtype=bool)
    for c in cs:
        any_slower |= (cap_of_move[c] < own_cap[:m]) & ~absorbable[c]
    idx = np.nonzero(any_slower)[0]  # only the samples with a slower candidate (few: F changes)
    if not idx.size:
        return out
    qx, qy, own, sl = px[idx], py[idx], own_cap[idx], np.broadcast_to(slack, (m,))[idx]
    d_own = np.full(idx.size, math.inf)
    slow: List[Any] = []
    lo_o, hi_o = np.asarray(own_lo[:m])[idx], np.asarray(own_hi[:m])[idx]
    for c in cs:
        ci = c[idx]
        d = geo.distance(qx, qy, ci)
        before, after = ci < lo_o, ci > hi_o
        between_m = np.where(before, cum_len[lo_o] - cum_len[np.minimum(ci + 1, lo_o)],
                             np.where(after, cum_len[ci] - cum_len[np.minimum(hi_o + 1, ci)], 0.0))
        changes = np.where(before, cum_chg[lo_o] - cum_chg[ci], np.where(after, cum_chg[ci] - cum_chg[hi_o], 0))
        joined = (changes <= 1) | (between_m <= 2e-6 * (1 + 1e-6))
        slower = cap_of_move[ci] < own
        d_own = np.where(slower, d_own, np.minimum(d_own, d))
        slow.append((ci, slower & joined & ~absorbable[ci], d))
    cap = np.full(idx.size, math.inf)
    for ci, s, d in slow:
        cap = np.where(s & (d + sl < d_own), np.minimum(cap, cap_of_move[ci]), cap)
    out[idx] = cap
    return out


def _arc_sweep(start: Sequence[float], end: Sequence[float], center: Sequence[float], ccw: bool) -> Tuple[float, float]:
    from ..gcode import arc_sweep

    return arc_sweep(start, end, center, ccw)


def _arc_centre(m: Any) -> Tuple[float, float]:
    """The arc's centre as the reader and the Locus place it: on the chord's bisector."""
    fx, fy, tx, ty = float(m.start[0]), float(m.start[1]), float(m.end[0]), float(m.end[1])
    cx, cy = float(m.center[0]), float(m.center[1])
    if math.hypot(tx - fx, ty - fy) <= max(1e-12, 1e-9 * math.hypot(fx - cx, fy - cy)):
        return cx, cy
    mx, my, nx, ny = 0.5 * (fx + tx), 0.5 * (fy + ty), -(ty - fy), tx - fx
    k = (nx * (cx - mx) + ny * (cy - my)) / (nx * nx + ny * ny)
    return mx + k * nx, my + k * ny


def _cap(m: Any, z_vmax: float) -> float:
    """F along the 3-D move as an XY cap, and Z's vmax where Z changes (inf: a rapid or no F)."""
    cap = math.inf if m.rapid or m.feed_m_s is None else float(m.feed_m_s)
    dxy = math.hypot(m.end[0] - m.start[0], m.end[1] - m.start[1]) if m.center is None else None
    dz = abs(m.end[2] - m.start[2])
    if dz > 0:
        if dxy is None:
            from ..gcode import arc_sweep

            r, sw = arc_sweep(m.start[:2], m.end[:2], m.center, m.ccw)
            dxy = r * abs(sw)
        if dxy > 0:
            cap = min(cap * dxy / math.hypot(dxy, dz), z_vmax * dxy / dz)
    return cap
