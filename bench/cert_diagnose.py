"""Where a plan beats the sampled certificate's profile model (docs/verify.md "Where the model fails").

The model (`sampled_piece_time`, cpp/src/mintime.cpp) counts steps under one rule per step: a step
from x of arc length l obeys l <= T v(x + l / 2) (v the piece's continuous profile, read with the two
leads next to arcs and the rest cells), or l <= T max(v(x), v(x + l / 2)) where it reaches an arc from
the segment after x's. The greedy count is a lower bound only if every step of every plan verify
accepts obeys that rule. This script replays each plan's steps against it (a Python copy of the rule,
on a profile solved as the model solves it, without relax_unresolved_caps) and prints, per piece of
each contour block, the plan's steps, the model's count, and the steps that break the rule, by where
they lie: within a line, on a line next to an arc (the leads' domain), within one arc, across a
line-arc joint, across two or more joints.

    .venv/bin/python bench/cert_diagnose.py FILE [[TABLE.]KEY=VALUE ...] [--worst N]
"""
from __future__ import annotations

import argparse
import bisect
import collections
import json
import math

import numpy as np

from cone_certificate import _relative, overrides_of, recorded_plans
from servotraj import _core


class _Model:
    def __init__(self, piece, caps, amax, vmax, T):
        lim = _core.PathLimits()
        lim.amax_m_s2 = np.asarray(amax, float)
        lim.vmax_m_s = np.asarray(vmax, float)
        if caps is not None:
            lim.segment_max_speed_m_s = list(caps)
        L = piece.length
        prof = _core.solve_time_optimal(piece, lim, L / 2000.0)
        need = T * float(np.max(prof.speed_m_s)) / 4.0
        if need < prof.grid_step_m:
            prof = _core.solve_time_optimal(piece, lim, max(need, L / 50000.0))
        self.g, self.v = np.asarray(prof.s_m), np.asarray(prof.speed_m_s)
        self.piece, self.T, self.L = piece, T, L
        self.amax = np.asarray(amax, float)
        self.h = float(np.linalg.norm(self.amax)) * T * T
        self.starts = [piece.segment_start(k) for k in range(piece.segment_count)]
        self.line = [sg.kind == _core.SegmentKind.Line for sg in piece.segments]
        n = self.g.size
        self.two_a_first, self.two_a_last = 2 * self._rest_a(1), 2 * self._rest_a(n - 1)

    def _rest_a(self, k):
        a = float(np.linalg.norm(self.amax))
        for j in range(2):
            t = max(abs(self.piece.tangent(self.g[k - 1])[j]), abs(self.piece.tangent(self.g[k])[j]))
            if t > 1e-14:
                a = min(a, self.amax[j] / t)
        return a

    def seg(self, s):
        return max(0, min(bisect.bisect_right(self.starts, s) - 1, len(self.starts) - 1))

    def speed(self, x):
        g, v, n = self.g, self.v, self.g.size
        k = min(max(bisect.bisect_right(g, x), 1), n - 1)
        cell = g[k] - g[k - 1]
        u = min(max((x - g[k - 1]) / max(cell, 1e-300), 0.0), 1.0)
        x0, x1 = v[k - 1] ** 2, v[k] ** 2
        x2 = x0 + u * (x1 - x0)
        two_a = self.two_a_first if k == 1 else self.two_a_last if k == n - 1 else 2 * self.h / self.T ** 2
        if x0 == 0 and x1 > 0:
            x2 = max(x2, min(x1, two_a * u * cell))
        if x1 == 0 and x0 > 0:
            x2 = max(x2, min(x0, two_a * (1 - u) * cell))
        return math.sqrt(max(0.0, x2))

    def speed_near(self, m):
        k = self.seg(min(max(m, 0.0), self.L))
        w = self.speed(m)
        if not self.line[k]:
            return w
        if k > 0 and not self.line[k - 1]:
            w = max(w, self.speed(m + 0.5 * (self.T * self.speed(self.starts[k]) + self.h)))
        if k + 1 < len(self.line) and not self.line[k + 1]:
            w = max(w, self.speed(m - 0.5 * (self.T * self.speed(self.starts[k + 1]) + self.h)))
        return w

    def arc_from(self, k0):
        if k0 + 1 >= len(self.line):
            return math.inf
        if not self.line[k0]:
            return self.starts[k0 + 1]
        for k in range(k0 + 1, len(self.line)):
            if not self.line[k]:
                return self.starts[k]
        return math.inf

    def allowed(self, x, step):
        """The longest step the rule allows from x for a step of length `step` (T times its speed)."""
        vm = self.speed_near(x + 0.5 * step)
        if min(self.L, x + step) >= self.arc_from(self.seg(x)):
            vm = max(vm, self.speed(x))
        return self.T * vm

    def kind(self, x, step):
        k0, k1 = self.seg(x), self.seg(min(x + step, self.L * (1 - 1e-15)))
        if k0 == k1:
            if not self.line[k0]:
                return "within an arc"
            near = (k0 > 0 and not self.line[k0 - 1]) or (k0 + 1 < len(self.line) and not self.line[k0 + 1])
            return "on a line next to an arc" if near else "within a line"
        if k1 - k0 == 1:
            return "across a line-arc joint" if self.line[k0] != self.line[k1] else "across a joint"
        return "across two or more joints"


def _sub_locus(segs, first, last):
    piece = _core.Locus(segs[first].start)
    for j in range(first, last + 1):
        piece.append_segment(segs[j])
    return piece


def diagnose(locus, kw, plan, worst=3):
    T = kw["sample_time"]
    caps = kw.get("segment_max_speed_m_s")
    s = np.asarray(plan.s)
    box, vmax = _relative(kw, plan)
    cuts = [0.0] + list(locus.corners()) + [locus.length]
    out = []
    segs = locus.segments
    for a, b in zip(cuts[:-1], cuts[1:]):
        first = locus.segment_at(a + 1e-12)
        last = first
        while last + 1 < locus.segment_count and locus.segment_start(last + 1) < b - 1e-12:
            last += 1
        if first == last and segs[first].kind == _core.SegmentKind.Line:
            continue
        piece = _sub_locus(segs, first, last)
        m = _Model(piece, None if caps is None else caps[first:last + 1], box, vmax, T)
        x = s[(s >= a - 1e-12) & (s <= b + 1e-12)] - a
        x = np.unique(np.clip(x, 0.0, m.L))
        steps = np.diff(x)
        over = collections.Counter()
        ex = []
        for x0, st in zip(x[:-1], steps):
            lim = m.allowed(x0, st)
            if st > lim * (1 + 1e-9):
                kd = m.kind(x0, st)
                over[kd] += 1
                ex.append((st / lim - 1, kd, float(x0 + a), float(st)))
        # the model's own greedy count (Python, bisection on the rule)
        count, xx = 0, 0.0
        lmax = T * float(np.max(m.v))
        while True:
            lo, hi = 0.0, lmax
            if m.allowed(xx, hi) >= hi:
                lo = hi
            else:
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    lo, hi = (mid, hi) if m.allowed(xx, mid) >= mid else (lo, mid)
            count += 1
            if lo >= (m.L - xx) * (1 - 1e-9) or lo <= 0:
                break
            xx += lo
        ex.sort(reverse=True)
        out.append({"piece_m": [float(a), float(b)], "segments": last - first + 1, "plan_steps": int(steps.size),
                    "model_steps": count, "over": dict(over),
                    "worst": [{"by": round(e[0], 4), "kind": e[1], "s_m": round(e[2], 6), "step_m": e[3]}
                              for e in ex[:worst]]})
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("set", nargs="*", metavar="KEY=VALUE")
    ap.add_argument("--worst", type=int, default=3)
    a = ap.parse_args()
    got = recorded_plans(overrides_of(a.file, a.set))
    for locus, kw, p in got:
        if locus.segment_count == 1 and locus.segments[0].kind == _core.SegmentKind.Line:
            continue
        rows = diagnose(locus, kw, p, a.worst)
        print(json.dumps({"plan_s": p.duration_s, "certificate_s": p.sampled_limit_s, "pieces": rows}))


if __name__ == "__main__":
    main()
