"""A derived lower bound on a sampled rest-to-rest piece under the curvature speed cap (a prototype in
Python, measured against plans; docs/verify.md "A cone bound under the speed cap").

The problem it bounds: samples on the locus at t = kT, rest padded at both ends, every axis's second
difference within A_j T^2 (the relative box), every step's chord within T times the least cap of what
it covers: each segment's feed cap, and on an arc the continuous curvature speed limit
sqrt(r (A_x |cos| + A_y |sin|)) of the normal's angles the step covers (the planner's speed_cap).

With c_k the chords, m_k the steps' arc-length midpoints and l_k their arc lengths:
- |c_{k+1} - c_k| <= |g_k| <= h_k, g_k the second difference (a norm's change is at most the norm of
  the change): h_k = a T^2 with a = |A| in general, and a = min_j A_j / |u_j| when the three samples
  lie on one line of direction u (g_k is then along u);
- so c_k^2 - c_j^2 <= sum h_i (c_i + c_{i+1}) <= 2 T^2 |integral of a from m_j to m_k| (the chords'
  midpoints advance by (c_i + c_{i+1}) / 2 <= (l_i + l_{i+1}) / 2), with a(s) the line's own where
  s lies a longest step D or more from the line's joints with other segments (the piece's ends are
  rest on it), |A| elsewhere;
- every point s0 of the piece lies in some step j, c_j <= T V(s0) and |m_j - s0| <= l_j / 2, so for
  every step k: (c_k / T)^2 <= V(s0)^2 + a lam T V(s0) + 2 |integral of a from s0 to m_k| (lam >= l / c
  over a step), and the zero steps at both ends give (c_k / T)^2 <= 2 integral of a from the end;
- U(m)^2, the least of these over every s0, bounds the chord speed of a step with midpoint m; every
  step also obeys c <= T min over what it covers of V. Steps tile the piece in arc length with
  l <= lam c: the least number of steps is at least the greedy count taking each step as long as
  those allow (a longer reach from a farther start: the caps over a shorter extent are not lower, and
  U^2 moves by at most 2 a per metre; exact from rest on a line: steps h, 2h, ...).
Nothing of the continuous profile is used: a relaxation of the sampled problem plus the cap. Not
proven here: each step's reach is found by bisection (the allowed lengths taken as an interval), and
a step that turns by more than 0.58 rad (half that one way) is taken as no longer than D.

    .venv/bin/python bench/cone_certificate.py FILE [[TABLE.]KEY=VALUE ...] [--speed-cap-off]

plans the program (its own settings and KEY=VALUE top-level overrides) and prints, per motion block,
the plan's duration, the C++ sampled certificate, this bound, this bound with the blend arcs held
to their feed only (verify does not check the curvature limit there), and `cone_support_s`: the bound
with three terms sharpened (support_growth; docs/verify.md "Where the certificate's model fails"):
the lead of each cap read over the covering step's own window, growth from the box's support along
the chords (not its diagonal) with the lines' reach refined from the last pass's bound, and, deep
inside an arc, the growth coupled to the chords' turn (a linear programme in the plane)."""
from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

__all__ = ["cone_piece_steps", "cone_locus_time"]


def _arc_f_min(th0: float, th1: float, bx: float, by: float) -> float:
    """Least of bx |cos| + by |sin| over the angles from th0 to th1 (concave on each quarter turn)."""
    lo, hi = min(th0, th1), max(th0, th1)
    f = min(bx * abs(math.cos(lo)) + by * abs(math.sin(lo)), bx * abs(math.cos(hi)) + by * abs(math.sin(hi)))
    q0, q1 = math.floor(lo / (0.5 * math.pi)), math.floor(hi / (0.5 * math.pi))
    for q in range(q0 + 1, q1 + 1):
        f = min(f, bx if q % 2 == 0 else by)
    return f


class _Piece:
    def __init__(self, segs: Sequence, caps: Sequence[float], T: float, box: Tuple[float, float],
                 vmax: Tuple[float, float], blend_cap: bool = True, support_growth: bool = False):
        self.segs, self.T, self.box = list(segs), T, box
        self.support_growth = support_growth
        # blend_cap False: blend arcs (seg.blend) are held to their feed only, as verify holds them.
        self.capped = [s.radius_m != 0.0 and (blend_cap or not s.blend) for s in self.segs]
        self.start = np.concatenate([[0.0], np.cumsum([s.length_m for s in self.segs])])
        self.L = float(self.start[-1])
        bx, by = box
        self.a_all = math.hypot(bx, by)
        self.is_arc = [s.radius_m != 0.0 for s in self.segs]
        self.cap = []  # constant cap of each segment (feed, and along a line the axes' speed)
        self.a_line = []
        for s, c in zip(self.segs, caps):
            c = math.inf if c is None else float(c)
            if s.radius_m == 0.0:
                d = np.asarray(s.end) - np.asarray(s.start)
                u = np.abs(d) / max(np.linalg.norm(d), 1e-300)
                vl = min(vmax[j] / u[j] if u[j] > 0 else math.inf for j in range(2))
                al = min(box[j] / u[j] if u[j] > 0 else math.inf for j in range(2))
                self.cap.append(min(c, vl))
                self.a_line.append(al)
            else:
                self.cap.append(c)
                self.a_line.append(self.a_all)
        # The fastest any step can be: the axes' speeds, the rest cone (c / T)^2 <= a L at mid-piece,
        # and the largest cap where every segment has one.
        top = min(math.hypot(*vmax), math.sqrt(self.a_all * self.L))
        if all(math.isfinite(c) for c in self.cap):
            top = min(top, max(self.cap + [math.sqrt(s.radius_m * max(box) * 2.0) for s in self.segs
                                            if s.radius_m != 0.0]))
        # Turning: the chord of a stretch of arc length l whose tangents stay within theta < pi / 2 of its
        # first one is at least l cos(theta), so l <= c / cos(theta) (lam); joints inside a piece are tangent.
        # One way (every tangent within theta / 2 of the bisector of the first and last): l cos(theta / 2).
        self.turn = np.concatenate([[0.0], np.cumsum([abs(s.sweep_rad) if s.radius_m != 0.0 else 0.0
                                                      for s in self.segs])])
        self.turn_signed = np.concatenate([[0.0], np.cumsum([s.sweep_rad if s.radius_m != 0.0 else 0.0
                                                             for s in self.segs])])
        self.D = 1.25 * 1.2 * T * top  # longer than any step (lam <= 1.2 where a step's length is read)
        self._grid()

    def theta(self, a: float, b: float) -> float:
        """Absolute turning of the path over [a, b] (rad)."""
        return float(np.interp(b, self.start, self.turn) - np.interp(a, self.start, self.turn))

    def support_over(self, a: float, b: float) -> float:
        """Largest support A_x |cos| + A_y |sin| of the box over the path's tangents on [a, b]."""
        a, b = max(a, 0.0), min(b, self.L)
        k0 = max(int(np.searchsorted(self.start, a, side="right")) - 1, 0)
        k1 = max(min(int(np.searchsorted(self.start, b, side="left")) - 1, len(self.segs) - 1), k0)
        bx, by = self.box
        star = math.atan2(by, bx)  # the support's maximum in the first quadrant
        best = 0.0
        for kk in range(k0, k1 + 1):
            s = self.segs[kk]
            if not self.is_arc[kk]:
                d = np.asarray(s.end) - np.asarray(s.start)
                u = np.abs(d) / max(np.linalg.norm(d), 1e-300)
                best = max(best, bx * u[0] + by * u[1])
                continue
            sg = 1.0 if s.sweep_rad > 0 else -1.0
            ua = min(max(a - self.start[kk], 0.0), s.length_m)
            ub = min(max(b - self.start[kk], 0.0), s.length_m)
            t0 = s.start_angle_rad + sg * (ua / s.radius_m + 0.5 * math.pi)  # tangent angles
            t1 = s.start_angle_rad + sg * (ub / s.radius_m + 0.5 * math.pi)
            lo, hi = min(t0, t1), max(t0, t1)
            for th in (lo, hi):
                best = max(best, bx * abs(math.cos(th)) + by * abs(math.sin(th)))
            for base in (star, math.pi - star):
                q = math.ceil((lo - base) / math.pi)
                if base + q * math.pi <= hi:
                    best = max(best, math.hypot(bx, by))
        return best

    def lam_over(self, a: float, b: float) -> float:
        """Arc over chord of any stretch within [a, b]: 1 / cos of its turning, of half of it where it turns
        one way (inf from 0.58 rad)."""
        t = self.theta(a, b)
        signed = abs(float(np.interp(b, self.start, self.turn_signed) - np.interp(a, self.start, self.turn_signed)))
        if signed >= t * (1 - 1e-12):
            t = 0.5 * t
        return 1.0 / math.cos(t) if t < 0.58 else math.inf

    def v_over(self, a: float, b: float, step: bool = False) -> float:
        """Least cap over [a, b] (arc length): feeds, line speeds, arcs' curvature limits. For a step
        (`step`, with support_growth) a programmed arc's limit counts only when the step lies on it:
        verify checks it on steps with both samples on one programmed arc."""
        k0 = max(int(np.searchsorted(self.start, a, side="right")) - 1, 0)
        k1 = min(int(np.searchsorted(self.start, b, side="left")) - 1, len(self.segs) - 1)
        k1 = max(k1, k0)
        v = math.inf
        bx, by = self.box
        for k in range(k0, k1 + 1):
            s = self.segs[k]
            v = min(v, self.cap[k])
            if self.capped[k] and step and self.support_growth and not s.blend and (
                    a < self.start[k] or b > self.start[k + 1]):
                continue
            if self.capped[k]:
                r = s.radius_m
                ua = min(max(a - self.start[k], 0.0), s.length_m)
                ub = min(max(b - self.start[k], 0.0), s.length_m)
                sg = 1.0 if s.sweep_rad > 0 else -1.0
                f = _arc_f_min(s.start_angle_rad + sg * ua / r, s.start_angle_rad + sg * ub / r, bx, by)
                v = min(v, math.sqrt(r * f))
        return v

    def v_feed_over(self, a: float, b: float) -> float:
        """Least feed and line-speed cap over [a, b], without the arcs' curvature limits."""
        k0 = max(int(np.searchsorted(self.start, a, side="right")) - 1, 0)
        k1 = max(min(int(np.searchsorted(self.start, b, side="left")) - 1, len(self.segs) - 1), k0)
        return min(self.cap[k0:k1 + 1])

    def _grid(self) -> None:
        """Nodes of the cone bound W (m^2/s^2) and the growth a of each cell between them."""
        L, D = self.L, self.D
        n = max(int(math.ceil(L / (D / 8))), 8)
        # Arcs in sub-arcs of at most r / 200 (a source's least cap is then within 1% of its every
        # point's), each a node; and nodes 5% farther apart each within D of each arc, where steps cross it.
        self.parts: List[List[Tuple[float, float]]] = []
        extra_nodes = []
        for kk, sg in enumerate(self.segs):
            a0, a1 = self.start[kk], self.start[kk + 1]
            if not self.is_arc[kk]:
                self.parts.append([(a0, a1)])
                continue
            piece = min(D / 8, sg.radius_m / 200.0)
            m = max(1, int(math.ceil((a1 - a0) / piece)))
            self.parts.append([(a0 + (a1 - a0) * i / m, a0 + (a1 - a0) * (i + 1) / m) for i in range(m)])
            extra_nodes.append(np.linspace(a0, a1, m + 1))
            near = piece * np.cumsum(1.05 ** np.arange(int(math.ceil(math.log(max(D / piece, 2.0)) / math.log(1.05)))))
            extra_nodes.append(np.clip(a0 - near, 0.0, L))
            extra_nodes.append(np.clip(a1 + near, 0.0, L))
        g = np.linspace(0.0, L, n + 1)
        g = np.unique(np.concatenate([g, self.start] + extra_nodes))
        self.g = g
        mids = 0.5 * (g[1:] + g[:-1])
        k = np.clip(np.searchsorted(self.start, mids, side="right") - 1, 0, len(self.segs) - 1)
        T = self.T
        W0 = np.full(g.size, math.inf)
        W0[0] = W0[-1] = 0.0
        # Sources: every segment (arcs in their sub-arcs), their least cap V, placed over
        # their extent: a node inside sees V^2 + lead + 2 |A| len (the least cap's point within len).
        for kk in range(len(self.segs)):
            for p0, p1 in self.parts[kk]:
                v = self.v_over(p0, p1)
                if not math.isfinite(v):
                    continue
                extra = 0.0 if not self.is_arc[kk] else 2.0 * self.a_all * (p1 - p0)
                lam0 = self.lam_over(p0 - D, p1 + D)
                if self.support_growth and self.is_arc[kk] and not self.segs[kk].blend:
                    # verify holds to a programmed arc's curvature limit only the steps with both samples
                    # on it: a sub-arc within a covering step's length of its ends is no source.
                    reach = 1.2 * T * v
                    if p0 < self.start[kk] + reach or p1 > self.start[kk + 1] - reach:
                        v = min(self.cap[kk], self.v_feed_over(p0, p1))
                        if not math.isfinite(v):
                            continue
                if self.support_growth:
                    # The step that covers the least cap's point has c <= T v and, if its arc length is
                    # within l1 = 1.2 T v, its arc over chord within that of the window l1 around the source.
                    l1 = 1.2 * T * v
                    lam1 = self.lam_over(p0 - l1, p1 + l1)
                    if lam1 * T * v <= l1:
                        lam0 = lam1
                c = v * v + self.a_all * min(lam0 * T * v, D) + extra
                i0 = int(np.searchsorted(g, p0, side="right")) - 1
                i1 = int(np.searchsorted(g, p1, side="left"))
                i0, i1 = max(i0, 0), min(i1, g.size - 1)
                for i in range(i0, i1 + 1):
                    dist = max(p0 - g[i], g[i] - p1, 0.0)
                    W0[i] = min(W0[i], c + 2.0 * self.a_all * dist)
        # The reach D of a step next to each cell: first the piece's longest step; then, where asked
        # (support_growth), 1.9 T times the fastest the last pass's bound allows within twice that
        # reach (every step that reaches the cell's window has its midpoint there), three times.
        # A pair of steps whose midpoints bracket s has its samples within 1.5 longest steps of s: the
        # reach is 1.5 * 1.2 T v and more (last stop's 1.25 * 1.2 T v is kept without support_growth).
        Dc = np.full(mids.size, D * (1.9 / 1.5 if self.support_growth else 1.0))
        for _ in range(3 if self.support_growth else 1):
            a = self._cell_growth(g, mids, k, Dc)
            W = self._passes(W0.copy(), g, a)
            if not self.support_growth:
                break
            top = np.sqrt(np.maximum(np.maximum(W[1:], W[:-1]), 0.0))
            new_dc = Dc.copy()
            for i in range(mids.size):
                lo = int(np.searchsorted(g, g[i] - 2.0 * Dc[i], side="left"))
                hi = int(np.searchsorted(g, g[i + 1] + 2.0 * Dc[i], side="right"))
                v = float(np.max(top[max(lo - 1, 0):min(hi, mids.size)]))
                new_dc[i] = min(Dc[i], 1.9 * T * v)
            Dc = new_dc
        self.a_cell = a
        self.W = W

    def _cell_growth(self, g, mids, k, Dc):
        a = np.full(mids.size, self.a_all)
        if self.support_growth:
            # c' - c <= g . u' (c' = d' . u' = d . u' + g . u'), u' the later chord's direction: the box's
            # support h(u') = A_x |u'_x| + A_y |u'_y|, a norm, so h of the chord's mean tangent is at most
            # lam times the largest h(t) of the tangents it spans (likewise c - c' <= -g . u).
            for i in range(mids.size):
                lo, hi = g[i] - Dc[i], g[i + 1] + Dc[i]
                lam = self.lam_over(lo, hi)
                if math.isfinite(lam):
                    a[i] = min(self.a_all, lam * self.support_over(lo, hi))
        for i, kk in enumerate(k):
            # The piece's own ends are rest on the line: only a joint with another segment needs D.
            lo_ok = kk == 0 or g[i] >= self.start[kk] + Dc[i]
            hi_ok = kk == len(self.segs) - 1 or g[i + 1] <= self.start[kk + 1] - Dc[i]
            if not self.is_arc[kk] and lo_ok and hi_ok:
                a[i] = self.a_line[kk]
        self.coupled = {}  # cell -> (forward a(w), backward a(w)) where the turn couples to the growth
        if self.support_growth:
            self._couple(g, mids, k)
        return a

    def _passes(self, W, g, a):
        for i in range(1, g.size):  # forward and backward passes: the cone from every source
            if i - 1 in self.coupled:
                W[i] = min(W[i], self._phi(self.coupled[i - 1][0], W[i - 1], g[i] - g[i - 1]))
            else:
                W[i] = min(W[i], W[i - 1] + 2.0 * a[i - 1] * (g[i] - g[i - 1]))
        for i in range(g.size - 2, -1, -1):
            if i in self.coupled:
                W[i] = min(W[i], self._phi(self.coupled[i][1], W[i + 1], g[i + 1] - g[i]))
            else:
                W[i] = min(W[i], W[i + 1] + 2.0 * a[i] * (g[i + 1] - g[i]))
        return W

    @staticmethod
    def _phi(a_of_w, W: float, dm: float, n: int = 32) -> float:
        """max over w <= W of w + 2 a(w) dm, a decreasing: at most w_{j+1} + 2 a(w_j) dm on each interval."""
        if not math.isfinite(W):
            return W
        ws = np.linspace(0.0, W, n + 1)
        return max(float(ws[j + 1]) + 2.0 * dm * a_of_w(float(ws[j])) for j in range(n))

    def _lp(self, tau, nu, nmin: float) -> float:
        """max x . tau over the box |x_j| <= A_j with x . nu >= nmin; -inf when empty."""
        bx, by = self.box
        best = -math.inf
        for x in ((bx, by), (bx, -by), (-bx, by), (-bx, -by)):
            if x[0] * nu[0] + x[1] * nu[1] >= nmin:
                best = max(best, x[0] * tau[0] + x[1] * tau[1])
        for j, (b0, b1) in enumerate(((bx, by), (by, bx))):  # edges x_j = +-b0, the other coordinate free
            for e in (b0, -b0):
                nj, no = (nu[0], nu[1]) if j == 0 else (nu[1], nu[0])
                if abs(no) < 1e-300:
                    continue
                o = (nmin - nj * e) / no
                if abs(o) <= b1:
                    x = (e, o) if j == 0 else (o, e)
                    best = max(best, x[0] * tau[0] + x[1] * tau[1])
        return best

    def _couple(self, g, mids, k) -> None:
        """Cells deep inside an arc, where every pair of consecutive steps with a midpoint in the cell has its
        three samples on the arc: there the chords' turn psi = (alpha + alpha') / 2 >= (c + c') / (2 r), so the
        second difference's component toward the centre is (c + c') sin(psi / 2) >= 2 M sin(M / (2 r)),
        M = (c + c') / 2 >= the smaller chord, and along the bisector (c' - c) cos(psi / 2): the growth is the
        box's largest component along the tangent given that normal one (an LP), over the cell's tangents."""
        T, A = self.T, self.a_all
        if getattr(self, "_coupled_cache", None) is not None:
            self.coupled = self._coupled_cache
            return
        for i, kk in enumerate(k):
            if not self.is_arc[kk]:
                continue
            s = self.segs[kk]
            r = s.radius_m
            vcap = self.v_over(self.start[kk], self.start[kk + 1])
            vtop = math.sqrt(r * (self.box[0] + self.box[1]))  # the largest curvature cap anywhere on it
            if math.isfinite(vcap):
                vtop = max(vcap, min(vtop, max(self.cap[kk], vcap)))
            lmax = 1.05 * T * vtop
            if lmax > 0.3 * r:
                continue
            if not (g[i] >= self.start[kk] + 2.5 * lmax and g[i + 1] <= self.start[kk + 1] - 2.5 * lmax):
                continue
            sg = 1.0 if s.sweep_rad > 0 else -1.0
            phi = s.start_angle_rad + sg * (mids[i] - self.start[kk]) / r  # position angle about the centre
            # The bisector of a pair's chords is the tangent at its middle sample, within half a step of
            # either midpoint: within delta of the cell's middle tangent. Read at five angles across
            # that spread, each within delta / 4 of every angle it stands for (x . tau and x . nu move by
            # at most |A| delta / 4 there).
            delta = 0.5 * ((g[i + 1] - g[i]) + lmax) / r
            cosh = math.cos(lmax / (2.0 * r))
            frames = []
            for j in (-2, -1, 0, 1, 2):
                ph = phi + sg * 0.5 * j * delta
                frames.append(((-sg * math.sin(ph), sg * math.cos(ph)), (-math.cos(ph), -math.sin(ph))))
            margin = 0.25 * A * delta

            # a(w) on a table of w (decreasing in w: read at the table's node at or below w).
            w_hi = 1.5 * vtop * vtop
            w_tab = np.linspace(0.0, w_hi, 65)

            def table(sign, frames=frames, margin=margin, cosh=cosh, r=r, w_tab=w_tab):
                out = [A]
                for w in w_tab[1:]:
                    c = T * math.sqrt(w)
                    nmin = 2.0 * c * math.sin(c / (2.0 * r)) / (T * T)
                    v = max(self._lp((sign * tf[0], sign * tf[1]), nf, nmin - margin) for tf, nf in frames)
                    out.append(0.0 if v == -math.inf else max(0.0, min(A, (v + margin) / cosh)))
                return np.asarray(out)

            def make(sign, lmax=lmax, w_tab=w_tab, w_hi=w_hi):
                tab = table(sign)

                def a_raw(w):
                    if w >= w_hi:
                        return float(tab[-1])
                    return float(tab[min(max(int(w / w_hi * 64.0), 0), 64)])

                def a_of_w(w):
                    # The left state of an increment lies within eps of any point of it (eps = 2 a D):
                    # a is read there, iterated down from eps = 2 A D.
                    eps = 2.0 * A * lmax
                    for _ in range(4):
                        eps = 2.0 * a_raw(max(w - eps, 0.0)) * lmax
                    return a_raw(max(w - eps, 0.0))
                return a_of_w
            self.coupled[i] = (make(1.0), make(-1.0))
        self._coupled_cache = self.coupled


    def u2(self, m: float) -> float:
        """The cone bound on (c / T)^2 of a step whose midpoint is m."""
        g = self.g
        i = min(max(int(np.searchsorted(g, m, side="right")) - 1, 0), g.size - 2)
        a = self.a_cell[i]
        return min(self.W[i] + 2.0 * a * (m - g[i]), self.W[i + 1] + 2.0 * a * (g[i + 1] - m))

    def allowed(self, S: float, ln: float) -> bool:
        lam = min(self.lam_over(S, S + ln), 1.2)
        if lam >= 1.2:
            return ln <= self.D  # a step that turns this much: only its reach bounds it
        lim = lam * self.T * min(self.v_over(S, min(S + ln, self.L), step=True),
                                 math.sqrt(max(self.u2(S + 0.5 * ln), 0.0)))
        return ln <= lim

    def steps(self) -> int:
        """The greedy count, each step taken at the upper end of the bisection's last bracket."""
        S, n, T = 0.0, 0, self.T
        while S < self.L * (1 - 1e-12) - 1e-12:
            # l^2 <= lam^2 T^2 (U(S)^2 + a l): U^2 moves by at most 2 a per metre, the midpoint l / 2 on.
            q, u = (1.2 * T) ** 2, max(self.u2(S), 0.0)
            hi = 0.5 * (q * self.a_all + math.sqrt((q * self.a_all) ** 2 + 4.0 * q * u)) + 1e-15
            hi = min(hi, 1.2 * T * (self.v_feed_over(S, S) if self.support_growth else self.v_over(S, S)), self.D)
            res = max(hi * 1e-6, self.a_all * T * T / 1024.0)
            if self.allowed(S, hi):
                step = hi
            else:  # bisection for the edge of the allowed lengths (they form an interval in practice)
                lo_l, hi_l = 0.0, hi
                while hi_l - lo_l > res:
                    mid = 0.5 * (lo_l + hi_l)
                    lo_l, hi_l = (mid, hi_l) if self.allowed(S, mid) else (lo_l, mid)
                step = hi_l
            S += step
            n += 1
        return n


def cone_piece_steps(segs, caps, T, box, vmax, blend_cap: bool = True, support_growth: bool = False) -> int:
    return _Piece(segs, caps, T, box, vmax, blend_cap=blend_cap, support_growth=support_growth).steps()


def cone_locus_time(locus, caps: Optional[Sequence[float]], T: float, box: Tuple[float, float],
                    vmax: Tuple[float, float], corners: Sequence[int] = (), blend_cap: bool = True,
                    support_growth: bool = False) -> float:
    """The bound (s) over a locus cut at the given corner segment indices (a joint passed at rest:
    one period each, the rest sample)."""
    segs = list(locus.segments)
    caps = list(caps) if caps is not None else [math.inf] * len(segs)
    cuts = [0] + sorted(corners) + [len(segs)]
    total = 0
    for a, b in zip(cuts[:-1], cuts[1:]):
        if b > a:
            total += cone_piece_steps(segs[a:b], caps[a:b], T, box, vmax, blend_cap, support_growth)
    return T * (total + len(corners))


def _relative(kw, plan) -> Tuple[Tuple[float, float], Tuple[float, float]]:
    """The relative box and speed limits of a block planned with ``kw`` and its split."""
    r = plan.split_a if plan.robots == 2 else (1.0, 1.0)
    ra, rb = kw.get("robot_a"), kw.get("robot_b")
    aa, ab = (ra.amax_m_s2, rb.amax_m_s2) if ra is not None else ((kw["amax"],) * 2, (kw["amax"],) * 2)
    va, vb = (ra.vmax_m_s, rb.vmax_m_s) if ra is not None else ((math.inf,) * 2, (math.inf,) * 2)

    def rel(x, y, j):
        own = x[j] / r[j] if r[j] > 0 else math.inf
        return min(own, y[j] / (1 - r[j]) if r[j] < 1 else math.inf) if plan.robots == 2 else own
    return tuple(rel(aa, ab, j) for j in range(2)), tuple(rel(va, vb, j) for j in range(2))


def overrides_of(file: str, sets: Sequence[str]) -> Dict[str, Dict[str, Any]]:
    """The program's settings overrides: KEY=VALUE at the top level, TABLE.KEY=VALUE in a table
    (robot_a.amax=[1, 1]), each VALUE read as JSON."""
    import json

    overrides: Dict[str, Dict[str, Any]] = {"": {"program": file}}
    for kv in sets:
        k, v = kv.split("=", 1)
        table, _, key = k.rpartition(".")
        overrides.setdefault(table, {})[key] = json.loads(v)
    return overrides


def recorded_plans(overrides: Dict[str, Dict[str, Any]], speed_cap_off: bool = False) -> List[Tuple[Any, dict, Any]]:
    """(locus, planner arguments, plan) of every block ``program.plan`` plans under ``overrides``,
    in order; with ``speed_cap_off`` the planner runs without its curvature cap."""
    import functools

    from servotraj import program

    got: List[Tuple[Any, dict, Any]] = []
    planner = program._planner()

    @functools.wraps(planner)  # the program reads the planner's parameters (feed caps, split)
    def plan(locus, **kw):
        p = planner(locus, **(dict(kw, speed_cap=False) if speed_cap_off else kw))
        got.append((locus, kw, p))
        return p

    saved = program._planner
    program._planner = lambda: plan
    try:
        program.plan(program.SCHEMA.load(overrides=overrides))
    finally:
        program._planner = saved
    return got


def main() -> None:
    import argparse
    import json

    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("set", nargs="*", metavar="KEY=VALUE")
    ap.add_argument("--speed-cap-off", action="store_true", help="plan with the planner's curvature cap off")
    a = ap.parse_args()
    got = recorded_plans(overrides_of(a.file, a.set), a.speed_cap_off)
    for locus, kw, p in got:
        box, vmax = _relative(kw, p)
        corners = [int(locus.segment_at(c)) for c in locus.corners()]
        caps, T = kw.get("segment_max_speed_m_s"), kw["sample_time"]
        print(json.dumps({"plan_s": p.duration_s, "certificate_s": p.sampled_limit_s,
                          "cone_s": cone_locus_time(locus, caps, T, box, vmax, corners),
                          "cone_blends_uncapped_s": cone_locus_time(locus, caps, T, box, vmax, corners, False),
                          "cone_support_s": cone_locus_time(locus, caps, T, box, vmax, corners, support_growth=True),
                          "segments": locus.segment_count, "planner_speed_cap": p.speed_cap}))


if __name__ == "__main__":
    main()
