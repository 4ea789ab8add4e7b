"""Independent checks of a whole-program plan (``planner = "program"``).

Numpy on the written samples, against the program re-read from its source (the file whose
SHA-256 the summary records) with this module's own geometry: no planner code, no Locus.

Checked, for each robot and axis: velocity and acceleration within that robot's limits (rest
before the first and after the last sample); the feed caps (F along the 3-D move, Z's vmax) on
every step of a feed move; every sample, and the middle of every step, within the corner
tolerance (plus the chord tolerance between samples) of the programmed moves of its line and its
neighbours; at rest during every stop and dwell, and long enough (a dwell's P; a Z-only move's
rest-to-rest time under the Z limits); every feed line present, in order, none skipped.
"""
from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping

import numpy as np

from ..errors import InputError
from . import Check, within
from .limits import difference_checks

__all__ = ["checks", "COLUMNS", "POSITIVE_LIMITS", "rest_to_rest_s"]

COLUMNS = ("t", "xa", "ya", "xb", "yb", "xc", "yc", "line")
POSITIVE_LIMITS = ("sample_time_s", "path_tolerance_m")


def rest_to_rest_s(distance: float, vmax: float, amax: float) -> float:
    """Least time of a rest-to-rest move of ``distance`` under vmax and amax (trapezoid or triangle)."""
    d = abs(distance)
    if d == 0:
        return 0.0
    if d >= vmax * vmax / amax:
        return d / vmax + vmax / amax
    return 2.0 * math.sqrt(d / amax)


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
        self.length = np.zeros(n)
        self.rapid = np.array([m.rapid for m in moves], dtype=bool)
        self.tol = np.array([(default_tol if m.corner_tolerance_m is None else m.corner_tolerance_m) if blended else 0.0
                             for m in moves], dtype=float)
        for k, m in enumerate(moves):
            s, e = self.start[k], self.end[k]
            if m.center is None:
                self.length[k] = float(np.hypot(*(e - s)))
                continue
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

    def distance(self, p: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Distance of each point p[i] to move k[i]."""
        s, e = self.start[k], self.end[k]
        v = e - s
        vv = np.einsum("ij,ij->i", v, v)
        u = np.clip(np.einsum("ij,ij->i", p - s, v) / np.where(vv > 0, vv, 1.0), 0.0, 1.0)
        d_line = np.linalg.norm(p - (s + u[:, None] * v), axis=1)
        c = self.center[k]
        rel = p - c
        ang = np.arctan2(rel[:, 1], rel[:, 0])
        sign = np.where(self.sweep[k] >= 0, 1.0, -1.0)
        swept = np.mod((ang - self.a0[k]) * sign, 2 * np.pi)
        inside = swept <= np.abs(self.sweep[k]) + 1e-12
        radial = np.abs(np.linalg.norm(rel, axis=1) - self.radius[k])
        ends = np.minimum(np.linalg.norm(p - s, axis=1), np.linalg.norm(p - e, axis=1))
        d_arc = np.where(inside, radial, ends)
        return np.where(self.arc[k], d_arc, d_line)


def checks(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> List[Check]:
    """Every check of a program plan (see the module doc)."""
    from ..gcode import read_program  # the reader: what the program says, not how it was planned

    lim = summary["limits"]
    T = float(lim["sample_time_s"])
    robots = int(lim["robots"])
    ulps = float(lim.get("rounding_ulps", 64))
    t = np.asarray(columns["t"], float)
    line = np.asarray(columns["line"], float)
    out: List[Check] = []
    out.append(within("sample period deviation (s)", np.max(np.abs(np.diff(t) - T)) if t.size > 1 else 0.0, 1e-9 * T))
    out.append(within("duration matches the last sample (s)", abs(t[-1] - t[0] - float(summary["duration_s"])), 1e-9))
    pos: Dict[str, np.ndarray] = {}
    for robot in ("a", "b"):
        p = np.column_stack([columns[f"x{robot}"], columns[f"y{robot}"]]).astype(float)
        pos[robot] = p
        rl = lim[f"robot_{robot}"]
        amax = [float(v) for v in rl["amax_m_s2"]]
        vmax = [float(v) for v in rl["vmax_m_s"]]
        scale = float(np.max(np.abs(p))) if p.size else 0.0
        rounding = ulps * np.finfo(float).eps * max(scale, 1e-3) / T ** 2
        padded = np.vstack([p[:1], p, p[-1:]])
        acc = np.diff(padded, n=2, axis=0) / T ** 2
        vel = np.diff(p, axis=0) / T
        for k, axis in enumerate("xy"):
            out.append(within(f"max |{axis}''| of robot {robot.upper()} (m/s^2)", np.max(np.abs(acc[:, k])),
                              amax[k] + rounding))
            jerk = (rl.get("jerk_m_s3") or [None, None])[k]
            if jerk is not None:  # the one jerk definition (verify/limits.py), at rest before and after
                out.extend(difference_checks(f"{axis} of robot {robot.upper()}", p[:, k], T, jerk=float(jerk),
                                             rounding=rounding * T ** 2 / 8.0, rest_ends=True))
            if lim.get("velocity_limits") and vel.size:
                out.append(within(f"max |{axis}'| of robot {robot.upper()} (m/s)", np.max(np.abs(vel[:, k])),
                                  vmax[k] * (1 + 1e-9) + rounding * T))
            travel = rl.get("travel_m")
            if travel is not None and p.size:
                lo, hi = (-np.inf if v is None else float(v) for v in travel[k])
                out.append(within(f"robot {robot.upper()} outside its {axis} travel (m)",
                                  max(0.0, lo - float(p[:, k].min()), float(p[:, k].max()) - hi), 0.0))
    if robots == 1:
        out.append(within("robot B held still (m)", np.max(np.abs(pos["b"] - pos["b"][0])), 0.0))
    rel = np.column_stack([columns["xc"], columns["yc"]]).astype(float)
    x0 = np.asarray(lim.get("start_m", [0.0, 0.0]), float)
    expected = x0 + (pos["a"] - pos["a"][0]) - (pos["b"] - pos["b"][0])
    out.append(within("xc, yc = start + (A - A0) - (B - B0) (m)", np.max(np.abs(rel - expected)),
                      1e-12 + ulps * np.finfo(float).eps * max(1.0, float(np.max(np.abs(rel))))))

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
    prog = read_program(src)
    moves = prog.moves
    flat = [m.center is None and math.hypot(m.end[0] - m.start[0], m.end[1] - m.start[1]) <= 1e-12 for m in moves]
    xy = [m for m, f in zip(moves, flat) if not f]
    # Blended corners: each move within its G64 P (or the default) of the program; else exact stops.
    blended = bool(lim.get("corner_blending"))
    geo = _Geometry(xy, float(lim.get("corner_tolerance_m") or 0.0), blended)
    path_tol = float(lim["path_tolerance_m"])
    chord_tol = float(lim.get("chord_tolerance_m") or 0.0)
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
    line_int = np.rint(line).astype(int)
    out.append(within("line column holds whole source line numbers", float(np.max(np.abs(line - line_int))), 0.0))
    # Lines in order, every feed line present: jumps skip only what the step itself covers.
    out.append(within("source lines go backwards (count)", int(np.sum(np.diff(line_int) < 0)), 0))
    order = np.argsort(geo.line, kind="stable")
    lines_sorted = geo.line[order]
    cum = np.concatenate([[0.0], np.cumsum(geo.length[order])])
    stop_lines = np.array(sorted(rest_need), dtype=int)
    step = np.linalg.norm(np.diff(rel, axis=0), axis=1)
    tol_max = float(np.max(geo.tol)) if geo.tol.size else 0.0
    jumps = np.nonzero(np.diff(line_int) > 0)[0]
    if jumps.size:
        l1, l2 = line_int[jumps], line_int[jumps + 1]
        lo = np.searchsorted(lines_sorted, l1, side="right")
        hi = np.searchsorted(lines_sorted, l2, side="left")
        skipped = cum[hi] - cum[lo]
        out.append(within("programmed XY length skipped between two samples, beyond the step (m)",
                          float(np.max(skipped - step[jumps])), 2 * tol_max + 2 * chord_tol + 1e-9))
        stops_skipped = np.searchsorted(stop_lines, l2, side="left") - np.searchsorted(stop_lines, l1, side="right")
        out.append(within("stops or dwells with no sample of their own (count)", int(np.sum(stops_skipped)), 0))
    first, last = int(line_int[0]), int(line_int[-1])
    before = cum[np.searchsorted(lines_sorted, first, side="left")]
    after = cum[-1] - cum[np.searchsorted(lines_sorted, last, side="right")]
    out.append(within("programmed XY length before the first or after the last sample's line (m)",
                      float(max(before, after)), tol_max + 1e-9))
    # Path: each sample on its line's move or a neighbour in program order.
    is_stop = np.isin(line_int, stop_lines) & ~np.isin(line_int, geo.line)
    on_move = np.isin(line_int, geo.line)
    out.append(within("samples whose line is neither a move nor a stop (count)", int(np.sum(~(is_stop | on_move))), 0))
    if geo.line.size:
        # Moves are in program order, so their lines never decrease: first and last move of a line by search.
        lo_i = np.searchsorted(geo.line, line_int, side="left")
        hi_i = np.searchsorted(geo.line, line_int, side="right") - 1
        has = (lo_i <= hi_i)
        k = np.where(has, lo_i, -1)
        kl = np.where(has, hi_i, -1)
        nxt = np.searchsorted(geo.line, line_int, side="right")
        prev = np.clip(np.where(k >= 0, k - 1, nxt - 1), 0, len(xy) - 1)
        nxt = np.clip(np.where(kl >= 0, kl + 1, nxt), 0, len(xy) - 1)
        k = np.where(k >= 0, k, prev)
        kl = np.where(kl >= 0, kl, prev)
        # Moves below a micrometre are no segments of a Locus: a blend may join the moves on either
        # side of them, so the neighbours beyond any run of such moves are candidates too.
        big = np.nonzero(geo.length >= 1e-6)[0]
        if big.size:
            pb = big[np.clip(np.searchsorted(big, k, side="left") - 1, 0, big.size - 1)]
            nb = big[np.clip(np.searchsorted(big, kl, side="right"), 0, big.size - 1)]
        else:
            pb, nb = prev, nxt
        cand = [k, kl, prev, nxt, pb, nb]
        # Folding a sub-micrometre move into its neighbour moves that neighbour's start by its length.
        folded = np.where((nb - pb) > (kl - k) + 2, 1e-6, 0.0)
        d = np.min(np.stack([geo.distance(rel, c) for c in cand]), axis=0)
        bound = np.max(np.stack([geo.tol[c] for c in cand]), axis=0) + path_tol + folded
        moving = on_move
        if moving.any():
            out.append(within("sample distance from its programmed move, beyond the corner tolerance (m)",
                              float(np.max((d - bound)[moving])), 0.0))
        if rel.shape[0] > 1:
            mid = 0.5 * (rel[1:] + rel[:-1])
            cm = [np.minimum(c[1:], c[:-1]) for c in cand] + [np.maximum(c[1:], c[:-1]) for c in cand]
            dm = np.min(np.stack([geo.distance(mid, c) for c in cm]), axis=0)
            bm = (np.max(np.stack([geo.tol[c] for c in cm]), axis=0) + chord_tol * (1 + 1e-9) + path_tol
                  + np.maximum(folded[1:], folded[:-1]))
            mv = (on_move[1:] | on_move[:-1]) & (step > 0)
            if mv.any():
                out.append(within("step midpoint distance from the program, beyond corner + chord tolerance (m)",
                                  float(np.max((dm - bm)[mv])), 0.0))
        if lim.get("feed_caps"):
            cap_of_move = np.array([_cap(m, float(zlim.get("vmax_m_s", math.inf))) for m in xy])
            # A line's cap: the least of its moves' (a line holds one move in practice).
            first = np.searchsorted(geo.line, geo.line, side="left")
            per_line = cap_of_move.copy()
            np.minimum.at(per_line, first, cap_of_move)
            caps = np.where(has, per_line[np.clip(lo_i, 0, len(xy) - 1)], 0.0)
            step_cap = np.maximum(caps[1:], caps[:-1])
            finite = np.isfinite(step_cap)
            if finite.any():
                speed = step / T
                out.append(within("step speed over its feed cap - 1", float(np.max(speed[finite] / np.maximum(
                    step_cap[finite], 1e-300))) - 1.0, 1e-6))
    # At rest during stops and dwells, for long enough.
    if is_stop.any():
        idx = np.nonzero(is_stop)[0]
        idx = idx[idx > 0]
        moved = max(float(np.max(np.abs(pos["a"][idx] - pos["a"][idx - 1]), initial=0.0)),
                    float(np.max(np.abs(pos["b"][idx] - pos["b"][idx - 1]), initial=0.0)))
        out.append(within("motion during a stop or dwell (m)", moved, 0.0))
        present, counts = np.unique(line_int[is_stop], return_counts=True)
        short = max((rest_need[int(ln)] - (n + 1) * T for ln, n in zip(present, counts)), default=0.0)
        out.append(within("stop or dwell shorter than the program asks (s)", short, 1e-9))
    rest_bound = max(max(lim[f"robot_{r}"]["amax_m_s2"]) for r in "ab") * T * (1 + 1e-9)
    first = max(np.max(np.abs(pos[r][1] - pos[r][0])) for r in "ab") / T if t.size > 1 else 0.0
    last = max(np.max(np.abs(pos[r][-1] - pos[r][-2])) for r in "ab") / T if t.size > 1 else 0.0
    out.append(within("robot speed over the first step, from rest (m/s)", first, rest_bound))
    out.append(within("robot speed over the last step, to rest (m/s)", last, rest_bound))
    return out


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
