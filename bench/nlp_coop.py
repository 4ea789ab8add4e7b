"""Independent reference for issue 14: minimum-time cooperation of the thesis's two 2-link arms along
the S, and each arm alone, by direct transcription (CasADi Opti + IPOPT). No servotraj planner code
is used: the arms follow (3.1, 3.12) written out here with servotraj's default placement, and the S
comes from bench/nlp_jerk.py's own (4.3).

    .venv/bin/python bench/nlp_coop.py [--grids 100 200 400] [--cap 0 0.035]

Setting (servotraj's coop defaults, cpp/src/arm.cpp and python/servotraj/coop_mintime.py): robot A
(tool, Performer MK2) links 0.27 / 0.23 m, base (0, 0); robot B (workpiece, MK3) links 0.25 /
0.215 m, base (0.50, 0) m, x axis mirrored; angles from each arm's +y axis (3.12); both elbows
beta > 0; both end effectors start at (0.25, 0.30) m. The tool's motion relative to the workpiece
(translation only) is the locus: FK_A(q_a) - FK_B(q_b) = S(s) - S(0).

Formulation. Two phases (the S's two arcs), each with its own free duration split into N equal
intervals. States at the nodes: every moving joint's angle and rate, and the arc length s of the
relative motion; controls: joint accelerations, piecewise constant per interval, integrated exactly
(so |q''| <= 0.9 rad/s^2 holds everywhere, not only at nodes). At every node the relative motion is
on the locus at s, s never decreases, |q'| <= 1 rad/s (servotraj's default, not binding), and with
a cap, |J_A q_a' - J_B q_b'| <= cap. The phases join with continuous angles and rates (the pair
need not stop at the inflection: only the joint accelerations, which may jump, are bounded).
Rest to rest. A alone: B's joints are constants (B holds the workpiece still), and the other way.
Between nodes the relative motion leaves the locus by O(h^2): that is the transcription's error,
which the grid ladder shows converging.
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from nlp_jerk import Arc, Reference, Solve, s_locus, timed_solve


@dataclass(frozen=True)
class ArmGeometry:
    """A planar two-link arm (3.12): x = l2 sin(a) + l3 sin(a + b), y = l2 cos(a) + l3 cos(a + b) in its
    own frame; common frame = base + (mirrored ? (-x, y) : (x, y)) (3.1)."""

    l2_m: float
    l3_m: float
    base_m: Tuple[float, float]
    mirrored: bool

    def fk(self, alpha, beta, trig=np):
        """End effector in the common frame (m)."""
        x = self.l2_m * trig.sin(alpha) + self.l3_m * trig.sin(alpha + beta)
        y = self.l2_m * trig.cos(alpha) + self.l3_m * trig.cos(alpha + beta)
        return (self.base_m[0] + (-x if self.mirrored else x), self.base_m[1] + y)

    def velocity(self, alpha, beta, da, db, trig=np):
        """d/dt of fk for joint rates (da, db) (m/s)."""
        vx = self.l2_m * trig.cos(alpha) * da + self.l3_m * trig.cos(alpha + beta) * (da + db)
        vy = -self.l2_m * trig.sin(alpha) * da - self.l3_m * trig.sin(alpha + beta) * (da + db)
        return (-vx if self.mirrored else vx, vy)

    def ik(self, p: np.ndarray) -> np.ndarray:
        """Joint angles (alpha, beta) with beta > 0 reaching the points p (k x 2), by (3.14) with atan2."""
        p = np.atleast_2d(p)
        dx = p[:, 0] - self.base_m[0]
        x = -dx if self.mirrored else dx
        y = p[:, 1] - self.base_m[1]
        c = (x ** 2 + y ** 2 - self.l2_m ** 2 - self.l3_m ** 2) / (2 * self.l2_m * self.l3_m)
        if np.any(np.abs(c) > 1):
            raise ValueError("a point is outside the arm's workspace")
        s = np.sqrt(1 - c ** 2)
        beta = np.arctan2(s, c)
        alpha = np.arctan2(x, y) - np.arctan2(self.l3_m * s, self.l2_m + self.l3_m * c)
        return np.column_stack([alpha, beta])


#: Table 3.1's arms at servotraj's default placement.
ROBOT_A = ArmGeometry(0.27, 0.23, (0.0, 0.0), False)
ROBOT_B = ArmGeometry(0.25, 0.215, (0.50, 0.0), True)
START_M = (0.25, 0.30)
JOINT_ACCEL_MAX = 0.9
JOINT_VEL_MAX = 1.0

MOVERS = ("pair", "A alone", "B alone")
#: Weight (s^3/rad^2) of the pair's tie-break, the integral of |q''|^2.
REGULARISATION = 1e-6


def _displacement(arcs: Sequence[Arc], k: int, s, trig):
    """S(s) - S(0) on arc k at the arc's own arc length s."""
    R, g, a = arcs[k].radius_m, arcs[k].sigma, arcs[k]
    phi = a.phi0_rad + g * s / R
    x0 = arcs[0].center[0] + arcs[0].radius_m * math.cos(arcs[0].phi0_rad)
    y0 = arcs[0].center[1] + arcs[0].radius_m * math.sin(arcs[0].phi0_rad)
    return (a.center[0] + R * trig.cos(phi) - x0, a.center[1] + R * trig.sin(phi) - y0)


def _guess(arcs: Sequence[Arc], movers: str, n: int, total_s: float):
    """Per phase (T, s nodes, q nodes 4 x (n+1), q' nodes, q'' intervals): a smooth time law, the split
    half and half for the pair, IK for the joints, finite differences for the rates."""
    from nlp_jerk import _smooth
    L = sum(a.length_m for a in arcs)
    start = np.asarray(START_M)
    out = []
    s_before = 0.0
    share_b = {"pair": 0.5, "A alone": 0.0, "B alone": 1.0}[movers]
    # the global smooth law maps time fraction tau to length fraction f(tau); find each phase's tau range
    taus = np.linspace(0, 1, 20001)
    f = _smooth(taus)[0]
    for k, arc in enumerate(arcs):
        t_lo = float(np.interp(s_before / L, f, taus))
        t_hi = float(np.interp((s_before + arc.length_m) / L, f, taus))
        tau = np.linspace(t_lo, t_hi, n + 1)
        s_glob = L * _smooth(tau)[0]
        s_loc = np.clip(s_glob - s_before, 0.0, arc.length_m)
        dx, dy = _displacement(arcs, k, s_loc, np)
        d = np.column_stack([dx, dy])
        pa, pb = start + (1 - share_b) * d, start - share_b * d
        q = np.hstack([ROBOT_A.ik(pa), ROBOT_B.ik(pb)]).T
        T = total_s * (t_hi - t_lo)
        h = T / n
        v = np.gradient(q, h, axis=1)
        v[:, 0] = 0.0 if k == 0 else v[:, 0]
        v[:, -1] = 0.0 if k == len(arcs) - 1 else v[:, -1]
        u = np.diff(v, axis=1) / h
        out.append((T, s_loc, q, v, u))
        s_before += arc.length_m
    return out


def _interp_previous(prev, n: int):
    out = []
    for T, s, q, v, u in prev:
        tp = np.linspace(0, 1, s.shape[0])
        tau = np.linspace(0, 1, n + 1)
        tu = (np.arange(u.shape[1]) + 0.5) / u.shape[1]
        tm = (np.arange(n) + 0.5) / n
        out.append((T, np.interp(tau, tp, s), np.vstack([np.interp(tau, tp, r) for r in q]),
                    np.vstack([np.interp(tau, tp, r) for r in v]), np.vstack([np.interp(tm, tu, r) for r in u])))
    return out


def solve(arcs: Sequence[Arc], movers: str, n: int, cap_m_s: float = 0.0, previous=None, verbose: bool = False):
    """One grid: (total time s, (wall, cpu), iterations, ok, status, per-phase solution for warm starts,
    largest |q'| rad/s)."""
    import casadi as ca
    opti = ca.Opti()
    q_start = np.concatenate([ROBOT_A.ik(np.asarray(START_M))[0], ROBOT_B.ik(np.asarray(START_M))[0]])
    moving = {"pair": [0, 1, 2, 3], "A alone": [0, 1], "B alone": [2, 3]}[movers]
    # a cold start: 2 s, or slow enough that the guess's peak speed (2.19 L / T) keeps within the cap
    cold_s = max(2.0, 2.2 * sum(a.length_m for a in arcs) / cap_m_s) if cap_m_s > 0 else 2.0
    guess = _interp_previous(previous, n) if previous is not None else _guess(arcs, movers, n, cold_s)
    phases = []
    last_q = last_v = None
    for k, arc in enumerate(arcs):
        T = opti.variable()
        S = opti.variable(1, n + 1)
        Qm = opti.variable(len(moving), n + 1)
        Vm = opti.variable(len(moving), n + 1)
        Um = opti.variable(len(moving), n)
        h = T / n
        rows_q, rows_v = [], []
        for j in range(4):
            if j in moving:
                i = moving.index(j)
                rows_q.append(Qm[i, :])
                rows_v.append(Vm[i, :])
            else:
                rows_q.append(ca.DM.ones(1, n + 1) * q_start[j])
                rows_v.append(ca.DM.zeros(1, n + 1))
        Q, V = ca.vertcat(*rows_q), ca.vertcat(*rows_v)
        opti.subject_to(Qm[:, 1:] == Qm[:, :-1] + h * Vm[:, :-1] + h ** 2 / 2 * Um)
        opti.subject_to(Vm[:, 1:] == Vm[:, :-1] + h * Um)
        opti.subject_to(opti.bounded(-JOINT_ACCEL_MAX, ca.vec(Um), JOINT_ACCEL_MAX))
        opti.subject_to(opti.bounded(-JOINT_VEL_MAX, ca.vec(Vm), JOINT_VEL_MAX))
        opti.subject_to(S[0, 1:] >= S[0, :-1])
        opti.subject_to(S[0, 0] == 0)
        opti.subject_to(S[0, n] == arc.length_m)
        opti.subject_to(T >= 1e-2)
        pa = ROBOT_A.fk(Q[0, :], Q[1, :], ca)
        pb = ROBOT_B.fk(Q[2, :], Q[3, :], ca)
        d = _displacement(arcs, k, S, ca)
        # a phase's first node is fixed below (the common start, or the previous phase's last node, which
        # is on the locus already): constraining it again would make the Jacobian rank-deficient
        for ax in range(2):
            opti.subject_to(pa[ax][:, 1:] - pb[ax][:, 1:] == d[ax][:, 1:])
        if cap_m_s > 0:
            va = ROBOT_A.velocity(Q[0, :], Q[1, :], V[0, :], V[1, :], ca)
            vb = ROBOT_B.velocity(Q[2, :], Q[3, :], V[2, :], V[3, :], ca)
            opti.subject_to((va[0] - vb[0]) ** 2 + (va[1] - vb[1]) ** 2 <= cap_m_s ** 2)
        if k == 0:
            opti.subject_to(Qm[:, 0] == q_start[moving])
            opti.subject_to(Vm[:, 0] == 0)
        else:
            opti.subject_to(Qm[:, 0] == last_q)
            opti.subject_to(Vm[:, 0] == last_v)
        last_q, last_v = Qm[:, n], Vm[:, n]
        T0, s0, q0, v0, u0 = guess[k]
        opti.set_initial(T, T0)
        opti.set_initial(S, s0.reshape(1, -1))
        opti.set_initial(Qm, q0[moving])
        opti.set_initial(Vm, v0[moving])
        opti.set_initial(Um, u0[moving])
        phases.append((T, S, Q, V, Um, moving))
    opti.subject_to(last_v == 0)
    total_time = sum(p[0] for p in phases)
    if movers == "pair":
        # The pair's split has directions that leave the time unchanged, so the KKT matrix is singular
        # without a tie-break; REGULARISATION * integral of |q''|^2 (about 3 rad^2/s^3 here) moves the
        # optimum by far less than the grid error.
        total_time = total_time + REGULARISATION * sum(p[0] / n * ca.sumsqr(p[4]) for p in phases)
    opti.minimize(total_time)
    opti.solver("ipopt", {"expand": True, "ipopt.print_level": 5 if verbose else 0, "print_time": False,
                          "ipopt.sb": "yes", "ipopt.tol": 1e-10, "ipopt.acceptable_tol": 1e-8,
                          "ipopt.max_iter": 3000, "ipopt.mu_strategy": "adaptive"})
    sol, ok, wall, cpu, stats = timed_solve(opti)
    per = []
    vmax = 0.0
    for T, S, Q, V, Um, mv in phases:
        q, v = np.atleast_2d(sol.value(Q)), np.atleast_2d(sol.value(V))
        u = np.zeros((4, n))
        u[mv] = np.atleast_2d(sol.value(Um))
        per.append((float(sol.value(T)), np.asarray(sol.value(S)).reshape(-1), q, v, u))
        vmax = max(vmax, float(np.abs(v).max()))
    total = sum(p[0] for p in per)  # the time alone, without the tie-break
    return total, (wall, cpu), int(stats.get("iter_count", -1)), ok, str(stats.get("return_status", "?")), per, vmax


@dataclass
class CoopReference(Reference):
    """A converged coop reference, with the largest joint rate of the finest grid."""

    max_joint_vel_rad_s: float = 0.0
    extras: Dict[str, float] = field(default_factory=dict)


def reference(movers: str, cap_m_s: float, grids: Sequence[int], verbose: bool = False) -> CoopReference:
    """The minimum time of ``movers`` along the S on every grid (intervals per phase), warm-started."""
    arcs = s_locus(0.01)
    ref = CoopReference(f"{movers}, cap {cap_m_s:g} m/s" if cap_m_s else f"{movers}, no cap")
    prev = None
    for n in grids:
        total, (wall, cpu), it, ok, status, prev, vmax = solve(arcs, movers, n, cap_m_s, prev, verbose)
        ref.solves.append(Solve(n, total, wall, it, ok, status, cpu))
        ref.max_joint_vel_rad_s = vmax
    ref.extrapolate()
    return ref


#: Issue 14's references: (movers, cap m/s) -> minimum time (s).
ISSUE: Dict[Tuple[str, float], Optional[float]] = {
    ("pair", 0.0): 1.1097, ("A alone", 0.0): 1.9946, ("B alone", 0.0): 2.3713,
    ("pair", 0.035): 2.293, ("A alone", 0.035): 2.351, ("B alone", 0.035): None}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", type=int, nargs="+", default=[100, 200, 400], help="intervals per phase")
    ap.add_argument("--cap", type=float, nargs="+", default=[0.0, 0.035], help="relative speed caps (m/s), 0: none")
    ap.add_argument("--movers", nargs="+", default=list(MOVERS), choices=MOVERS)
    ap.add_argument("--verbose", action="store_true")
    args = ap.parse_args(argv)
    try:
        import casadi
    except ImportError:
        print("nlp_coop: casadi is not installed (pip install casadi, or make bench-deps)", file=sys.stderr)
        return 2
    print(f"casadi {casadi.__version__}, IPOPT; grids {args.grids} intervals per phase")
    print(f"{'case':<26}{'issue (s)':>10}{'finest (s)':>12}{'extrap (s)':>12}{'vs issue':>10}{'order':>7}"
          f"{'max |qd|':>10}{'wall (s)':>10}{'CPU (s)':>9}  per grid")
    for cap in args.cap:
        for movers in args.movers:
            ref = reference(movers, cap, args.grids, args.verbose)
            issue = ISSUE.get((movers, cap))
            ex = "" if ref.extrapolated_s is None else f"{ref.extrapolated_s:.5f}"
            vs = "" if issue is None else f"{100 * (ref.best_s / issue - 1):+.2f}%"
            order = "" if ref.order is None else f"{ref.order:.2f}"
            print(f"{ref.name:<26}{issue if issue else '':>10}{ref.finest_s:>12.5f}{ex:>12}{vs:>10}{order:>7}"
                  f"{ref.max_joint_vel_rad_s:>10.3f}{ref.solve_s:>10.2f}{ref.cpu_s:>9.2f}  "
                  + ", ".join(f"N={s.n}: {s.time_s:.5f} ({s.iterations} it{'' if s.ok else ', ' + s.status})"
                              for s in ref.solves))
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
