"""Independent reference for issue 13: minimum time along a path under per-axis vmax, amax and jerk,
by direct transcription (CasADi Opti + IPOPT). No servotraj code is used: the circle and the S are
built here from the thesis's formulas (S: (4.3), two arcs of 5 pi/4 about (r, 3r) and (r, r)).

    .venv/bin/python bench/nlp_jerk.py [--grids 400 800 1600 3200] [--case NAME ...]

Formulation. The path parameter s(t) (arc length) is a triple integrator with piecewise-constant
path jerk s''' on N intervals of one free length h = T / N, integrated exactly. The axis motion is
x(s) exact on each arc (x = c + R (cos phi, sin phi), phi = phi0 + sigma s / R), so along the path

    x'   = x_s s'
    x''  = x_s s'' + x_ss s'^2
    x''' = x_s s''' + 3 x_ss s' s'' + x_sss s'^3

and |x'| <= vmax, |x''| <= amax hold per axis at every node, |x'''| <= jerk at both ends of every
interval (with that interval's s'''), s' >= 0. Rest to rest: s' = s'' = 0 at both ends. Where the
curvature jumps (the S's inflection) the normal acceleration x_ss s'^2 jumps unless s' = 0, so the
"exact path" stops there: the S is two phases, each rest to rest, whose times add.
Without a jerk limit (the acceleration-only limits) s is a double integrator with piecewise-constant
s'' and the phases are joined with a continuous s' (no stop needed).

The constraints hold at the nodes, so the optimum converges from below or above as N grows; the
table reports every grid, the finest and a Richardson extrapolation from the last three (the
observed order, used only when the differences shrink monotonically).
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np


@dataclass(frozen=True)
class Arc:
    """A circular arc parameterised by arc length: x = c + R (cos phi, sin phi), phi = phi0 + sigma s / R."""

    center: Tuple[float, float]  #: centre (m)
    radius_m: float  #: radius (m)
    phi0_rad: float  #: angle at s = 0 (rad)
    sigma: float  #: +1 counter-clockwise, -1 clockwise
    sweep_rad: float  #: |swept angle| (rad)

    @property
    def length_m(self) -> float:
        """Arc length (m)."""
        return self.radius_m * self.sweep_rad

    def derivatives(self, s):
        """(x, x_s, x_ss, x_sss) at arc length s, each a pair (x, y) of expressions or arrays."""
        if type(s).__module__.startswith("casadi"):
            import casadi as ca
            cos, sin = ca.cos, ca.sin
        else:
            cos, sin = np.cos, np.sin
        R, g = self.radius_m, self.sigma
        phi = self.phi0_rad + g * s / R
        c, sn = cos(phi), sin(phi)
        x = (self.center[0] + R * c, self.center[1] + R * sn)
        xs = (-g * sn, g * c)
        xss = (-c / R, -sn / R)
        xsss = (g * sn / R ** 2, -g * c / R ** 2)
        return x, xs, xss, xsss


def circle(radius_m: float = 0.02) -> List[Arc]:
    """A full circle about the origin from (r, 0), counter-clockwise (issue 13's circle case)."""
    return [Arc((0.0, 0.0), radius_m, 0.0, 1.0, 2 * math.pi)]


def s_locus(radius_m: float = 0.01) -> List[Arc]:
    """The thesis's S (4.3): lambda in [pi/4, 3 pi/2] about (r, 3r), then [pi/2, -3 pi/4] about (r, r)."""
    r = radius_m
    return [Arc((r, 3 * r), r, math.pi / 4, 1.0, 5 * math.pi / 4), Arc((r, r), r, math.pi / 2, -1.0, 5 * math.pi / 4)]


@dataclass
class Limits:
    """Per-axis bounds on the relative motion."""

    amax: float  #: |x''| per axis (m/s^2)
    jerk: Optional[float]  #: |x'''| per axis (m/s^3), None: no jerk limit
    vmax: float = 0.5  #: |x'| per axis (m/s)


@dataclass
class Solve:
    """One grid's optimum."""

    n: int  #: intervals per phase
    time_s: float  #: minimum time (s)
    solve_s: float  #: wall time of the IPOPT call(s) (s)
    iterations: int  #: IPOPT iterations
    ok: bool  #: IPOPT reported success
    status: str  #: IPOPT's return status
    cpu_s: float = 0.0  #: CPU time of the IPOPT call(s) (s): the figure that a loaded machine does not inflate


@dataclass
class Reference:
    """A converged reference: every grid, the finest, and the extrapolation."""

    name: str
    solves: List[Solve] = field(default_factory=list)
    extrapolated_s: Optional[float] = None  #: Richardson estimate, None when the grids do not support one
    order: Optional[float] = None  #: observed convergence order

    @property
    def converged(self) -> List[Solve]:
        """The grids IPOPT solved to its tolerance (all grids when none did, so that a figure prints)."""
        return [s for s in self.solves if s.ok] or self.solves

    @property
    def finest_s(self) -> float:
        """Time on the finest grid that IPOPT solved (s)."""
        return self.converged[-1].time_s

    @property
    def best_s(self) -> float:
        """The extrapolated time when there is one, else the finest (s)."""
        return self.extrapolated_s if self.extrapolated_s is not None else self.finest_s

    @property
    def solve_s(self) -> float:
        """IPOPT wall time on the finest solved grid (s)."""
        return self.converged[-1].solve_s

    @property
    def cpu_s(self) -> float:
        """IPOPT CPU time on the finest solved grid (s)."""
        return self.converged[-1].cpu_s

    @property
    def finest_n(self) -> int:
        """Intervals per phase of the finest solved grid."""
        return self.converged[-1].n

    def extrapolate(self) -> None:
        """Set extrapolated_s and order from the solved grids (see :func:`richardson`)."""
        ok = self.converged
        self.extrapolated_s, self.order = richardson([s.n for s in ok], [s.time_s for s in ok])

    @property
    def total_solve_s(self) -> float:
        """IPOPT wall time over all grids (s)."""
        return sum(s.solve_s for s in self.solves)

    @property
    def ok(self) -> bool:
        """Every grid solved to IPOPT's tolerance."""
        return all(s.ok for s in self.solves)


#: Observed orders outside this range make the extrapolation untrustworthy: the finest grid is quoted.
MIN_ORDER, MAX_ORDER = 0.5, 4.0


def richardson(ns: Sequence[int], ts: Sequence[float]) -> Tuple[Optional[float], Optional[float]]:
    """(extrapolated value, order) from the last three of grids that double; None when the differences
    do not shrink monotonically at an order in [MIN_ORDER, MAX_ORDER] (then quote the finest grid)."""
    if len(ts) < 3:
        return None, None
    (n1, n2, n3), (t1, t2, t3) = ns[-3:], ts[-3:]
    if not (n2 == 2 * n1 and n3 == 2 * n2):
        return None, None
    d1, d2 = t1 - t2, t2 - t3
    if d1 == 0 or d2 == 0 or d1 * d2 < 0 or abs(d2) >= abs(d1):
        return None, None
    p = math.log2(d1 / d2)
    if not MIN_ORDER <= p <= MAX_ORDER:  # differences that barely shrink (or collapse) are noise, not a rate
        return None, None
    return t3 - d2 / (2 ** p - 1), p


#: The grids (intervals per phase) on which issue 13 computed its reference optima before extrapolating.
ISSUE_GRIDS = (400, 800, 1600, 3200)
#: The IPOPT options every solve runs with (besides output), as the tables state them.
IPOPT_SUMMARY = "tol 1e-10, acceptable_tol 1e-8, mu_strategy adaptive, max_iter 3000, expand"


def casadi_version() -> str:
    """CasADi's version, or "not installed"."""
    try:
        import casadi
    except ImportError:
        return "not installed"
    return str(casadi.__version__)


def _ipopt_options(verbose: bool) -> Dict[str, object]:
    return {"expand": True, "ipopt.print_level": 5 if verbose else 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": 1e-10, "ipopt.acceptable_tol": 1e-8, "ipopt.max_iter": 3000,
            "ipopt.mu_strategy": "adaptive"}


def _axis_rows(opti, values, bound):
    for v in values:
        opti.subject_to(opti.bounded(-bound, v, bound))


def _guess_time(arcs: Sequence[Arc], lim: Limits) -> float:
    """A rough feasible-looking duration: cruising at the speed the normal acceleration allows."""
    t = 0.0
    for a in arcs:
        v = min(lim.vmax, math.sqrt(lim.amax * a.radius_m))
        t += a.length_m / v + 2 * v / lim.amax
        if lim.jerk:
            t += 2 * lim.amax / lim.jerk
    return 1.2 * t


def _smooth(tau: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A septic rest-to-rest shape on [0, 1] with zero first three derivatives at both ends: f, f', f''."""
    f = 35 * tau ** 4 - 84 * tau ** 5 + 70 * tau ** 6 - 20 * tau ** 7
    f1 = 140 * tau ** 3 - 420 * tau ** 4 + 420 * tau ** 5 - 140 * tau ** 6
    f2 = 420 * tau ** 2 - 1680 * tau ** 3 + 2100 * tau ** 4 - 840 * tau ** 5
    return f, f1, f2


def _solve_jerk_phase(arc: Arc, lim: Limits, n: int, guess, verbose: bool):
    """One rest-to-rest phase along one arc with the jerk limit; returns (T, solve s, iters, ok, status, sol)."""
    import casadi as ca
    opti = ca.Opti()
    T = opti.variable()
    X = opti.variable(3, n + 1)  # s, s', s''
    U = opti.variable(1, n)  # s'''
    h = T / n
    s, v, a = X[0, :], X[1, :], X[2, :]
    j = U
    opti.subject_to(X[0, 1:] == s[:-1] + h * v[:-1] + h ** 2 / 2 * a[:-1] + h ** 3 / 6 * j)
    opti.subject_to(X[1, 1:] == v[:-1] + h * a[:-1] + h ** 2 / 2 * j)
    opti.subject_to(X[2, 1:] == a[:-1] + h * j)
    opti.subject_to(X[:, 0] == 0)
    opti.subject_to(X[0, n] == arc.length_m)
    opti.subject_to(X[1:, n] == 0)
    opti.subject_to(v >= 0)
    opti.subject_to(T >= 1e-3)
    _, xs, xss, xsss = arc.derivatives(s)
    for ax in range(2):
        _axis_rows(opti, [xs[ax] * v], lim.vmax)
        _axis_rows(opti, [xs[ax] * a + xss[ax] * v ** 2], lim.amax)
        jerk_at = xs[ax] * ca.horzcat(j, j[-1]) + 3 * xss[ax] * v * a + xsss[ax] * v ** 3
        jerk_next = xs[ax] * ca.horzcat(j[0], j) + 3 * xss[ax] * v * a + xsss[ax] * v ** 3
        # at nodes 0..n-1 with the interval's own s''', at nodes 1..n with the interval before
        _axis_rows(opti, [jerk_at[:, :-1], jerk_next[:, 1:]], lim.jerk)
    opti.minimize(T)
    T0, S0, U0 = guess(n)
    opti.set_initial(T, T0)
    opti.set_initial(X, S0)
    opti.set_initial(U, U0)
    opti.solver("ipopt", _ipopt_options(verbose))
    return _run(opti, T, X, U)


def timed_solve(opti):
    """opti.solve() timed: (solution or the last iterate, converged, wall s, CPU s, IPOPT stats)."""
    w0, c0 = time.perf_counter(), time.process_time()
    try:
        sol = opti.solve()
        ok = True
    except RuntimeError:
        sol = opti.debug
        ok = False
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    stats = opti.stats()
    return sol, ok and bool(stats.get("success", False)), wall, cpu, stats


def _run(opti, T, X, U):
    sol, ok, wall, cpu, stats = timed_solve(opti)
    return (float(sol.value(T)), (wall, cpu), int(stats.get("iter_count", -1)), ok,
            str(stats.get("return_status", "?")),
            (float(sol.value(T)), np.atleast_2d(sol.value(X)), np.atleast_2d(sol.value(U))))


def _jerk_guess(arc: Arc, lim: Limits, previous):
    """Initial guess on n intervals: the previous grid's solution interpolated in normalised time, or a
    smooth rest-to-rest profile."""
    def make(n: int):
        tau = np.linspace(0.0, 1.0, n + 1)
        if previous is not None:
            T0, X0, U0 = previous
            tp = np.linspace(0.0, 1.0, X0.shape[1])
            X = np.vstack([np.interp(tau, tp, X0[i]) for i in range(X0.shape[0])])
            tu = (np.arange(U0.shape[1]) + 0.5) / U0.shape[1]
            U = np.interp((np.arange(n) + 0.5) / n, tu, U0.reshape(-1))[None, :]
            return T0, X, U
        T0 = _guess_time([arc], lim)
        f, f1, f2 = _smooth(tau)
        L = arc.length_m
        X = np.vstack([L * f, L * f1 / T0, L * f2 / T0 ** 2])
        U = np.diff(X[2]) / (T0 / n)
        return T0, X, U[None, :]
    return make


def _solve_accel_path(arcs: Sequence[Arc], lim: Limits, n: int, previous, verbose: bool):
    """All arcs in one NLP without a jerk limit: s a double integrator per phase (piecewise-constant
    s''), phases joined with continuous s and s'; returns like _run with per-phase solutions."""
    import casadi as ca
    opti = ca.Opti()
    Ts, Xs, Us = [], [], []
    for k, arc in enumerate(arcs):
        T = opti.variable()
        X = opti.variable(2, n + 1)  # s, s'
        U = opti.variable(1, n)  # s''
        h = T / n
        s, v = X[0, :], X[1, :]
        opti.subject_to(X[0, 1:] == s[:-1] + h * v[:-1] + h ** 2 / 2 * U)
        opti.subject_to(X[1, 1:] == v[:-1] + h * U)
        opti.subject_to(X[0, 0] == 0)
        opti.subject_to(X[0, n] == arc.length_m)
        opti.subject_to(v >= 0)
        opti.subject_to(T >= 1e-3)
        if k == 0:
            opti.subject_to(X[1, 0] == 0)
        else:
            opti.subject_to(X[1, 0] == Xs[-1][1, n])
        _, xs, xss, _ = arc.derivatives(s)
        for ax in range(2):
            _axis_rows(opti, [xs[ax] * v], lim.vmax)
            a_at = xs[ax][:, :-1] * U + xss[ax][:, :-1] * v[:-1] ** 2
            a_next = xs[ax][:, 1:] * U + xss[ax][:, 1:] * v[1:] ** 2
            _axis_rows(opti, [a_at, a_next], lim.amax)
        Ts.append(T)
        Xs.append(X)
        Us.append(U)
    opti.subject_to(Xs[-1][1, n] == 0)
    opti.minimize(sum(Ts))
    tau = np.linspace(0.0, 1.0, n + 1)
    for k, arc in enumerate(arcs):
        if previous is not None:
            T0, X0, U0 = previous[k]
            tp = np.linspace(0.0, 1.0, X0.shape[1])
            X = np.vstack([np.interp(tau, tp, X0[i]) for i in range(2)])
            U = np.interp((np.arange(n) + 0.5) / n, (np.arange(U0.shape[1]) + 0.5) / U0.shape[1], U0.reshape(-1))
        else:
            v = min(lim.vmax, math.sqrt(lim.amax * arc.radius_m))
            T0 = arc.length_m / v + (v / lim.amax if k in (0, len(arcs) - 1) else 0.0)
            X = np.vstack([arc.length_m * tau, np.full(n + 1, v)])
            if k == 0:
                X[1, 0] = 0.0
            if k == len(arcs) - 1:
                X[1, -1] = 0.0
            U = np.diff(X[1]) / (T0 / n)
        opti.set_initial(Ts[k], T0)
        opti.set_initial(Xs[k], X)
        opti.set_initial(Us[k], U.reshape(1, -1))
    opti.solver("ipopt", _ipopt_options(verbose))
    sol, ok, wall, cpu, stats = timed_solve(opti)
    per = [(float(sol.value(Ts[k])), np.atleast_2d(sol.value(Xs[k])), np.atleast_2d(sol.value(Us[k])))
           for k in range(len(arcs))]
    total = sum(p[0] for p in per)
    return total, (wall, cpu), int(stats.get("iter_count", -1)), ok, str(stats.get("return_status", "?")), per


def reference(name: str, arcs: Sequence[Arc], lim: Limits, grids: Sequence[int], verbose: bool = False) -> Reference:
    """The minimum time along ``arcs`` on every grid (intervals per phase), warm-started grid to grid.

    With a jerk limit every arc is its own rest-to-rest phase (exact stops at the curvature jumps
    between arcs); without one the arcs are joined at speed."""
    ref = Reference(name)
    if lim.jerk is None:
        prev = None
        for n in grids:
            total, (wall, cpu), it, ok, status, prev = _solve_accel_path(arcs, lim, n, prev, verbose)
            ref.solves.append(Solve(n, total, wall, it, ok, status, cpu))
    else:
        prevs: List[Optional[tuple]] = [None] * len(arcs)
        for n in grids:
            total = wall_all = cpu_all = 0.0
            iters, all_ok, statuses = 0, True, []
            for k, arc in enumerate(arcs):
                T, (wall, cpu), it, ok, status, prevs[k] = _solve_jerk_phase(arc, lim, n,
                                                                            _jerk_guess(arc, lim, prevs[k]), verbose)
                total += T
                wall_all += wall
                cpu_all += cpu
                iters += it
                all_ok &= ok
                statuses.append(status)
            ref.solves.append(Solve(n, total, wall_all, iters, all_ok, "/".join(sorted(set(statuses))), cpu_all))
    ref.extrapolate()
    return ref


@dataclass(frozen=True)
class Case:
    """One row of issue 13's goals table."""

    name: str  #: label
    arcs: Tuple[Arc, ...]  #: the path
    limits: Limits  #: per-axis bounds of the relative motion
    issue_s: float  #: the issue's reference optimum (s)
    robots: int = 1  #: robots sharing the relative motion (each gets limits / robots)


def cases() -> List[Case]:
    """Issue 13's table: per-axis amax 1 (two robots: relative 2), vmax 0.5 per robot, rest to rest."""
    c, s = tuple(circle(0.02)), tuple(s_locus(0.01))
    out = [Case(f"circle r=2cm, jerk {j:g}", c, Limits(1.0, j), ref) for j, ref in ((10, 1.1416), (50, 1.0300),
                                                                                      (200, 1.0152))]
    out += [Case(f"S exact, jerk {j:g}", s, Limits(1.0, j), ref) for j, ref in ((50, 0.9960), (200, 0.9660))]
    out.append(Case("S exact, two robots, relative amax 2, jerk 100", s, Limits(2.0, 100.0, 1.0), 0.7165, 2))
    out += [Case("circle r=2cm, acceleration only", c, Limits(1.0, None), 1.0102),
            Case("S, acceleration only", s, Limits(1.0, None), 0.8540),
            Case("S, two robots, relative amax 2, acceleration only", s, Limits(2.0, None, 1.0), 0.6039, 2)]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", type=int, nargs="+", default=list(ISSUE_GRIDS),
                    help="intervals per phase (default: the issue's ladder)")
    ap.add_argument("--case", nargs="*", default=None, help="substrings of the case names to run")
    ap.add_argument("--verbose", action="store_true", help="IPOPT's own output")
    args = ap.parse_args(argv)
    try:
        import casadi
    except ImportError:
        print("nlp_jerk: casadi is not installed (pip install casadi, or make bench-deps)", file=sys.stderr)
        return 2
    print(f"casadi {casadi.__version__}, IPOPT; grids {args.grids} intervals per phase")
    print(f"{'case':<52}{'issue (s)':>10}{'finest (s)':>12}{'extrap (s)':>12}{'vs issue':>10}"
          f"{'order':>7}{'wall (s)':>10}{'CPU (s)':>9}{'all (s)':>9}  per grid")
    for c in cases():
        if args.case and not any(k in c.name for k in args.case):
            continue
        ref = reference(c.name, c.arcs, c.limits, args.grids, args.verbose)
        ex = "" if ref.extrapolated_s is None else f"{ref.extrapolated_s:.5f}"
        order = "" if ref.order is None else f"{ref.order:.2f}"
        print(f"{c.name:<52}{c.issue_s:>10.4f}{ref.finest_s:>12.5f}{ex:>12}{100 * (ref.best_s / c.issue_s - 1):>+9.2f}%"
              f"{order:>7}{ref.solve_s:>10.2f}{ref.cpu_s:>9.2f}{ref.total_solve_s:>9.2f}  "
              + ", ".join(f"N={s.n}: {s.time_s:.5f} ({s.iterations} it{'' if s.ok else ', ' + s.status})"
                          for s in ref.solves))
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
