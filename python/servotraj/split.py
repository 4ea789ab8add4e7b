"""The two robots' split of the relative motion, a decision of the planner (issue 12 item 4).

Robot A takes the share ``r_j`` of axis j of every step of the relative motion and robot B
``1 - r_j``, so the pair's relative limits on that axis are ``min(aA_j / r_j, aB_j / (1 - r_j))``
(acceleration, largest at the acceleration ratio ``aA_j / (aA_j + aB_j)``) and ``min(vA_j / r_j,
vB_j / (1 - r_j))`` (speed, largest at the speed ratio ``vA_j / (vA_j + vB_j)``). Where the two
ratios differ, no fixed split gives both sums: between them one limit falls as the other rises, and
outside them both fall. So the best split of a motion lies between the two ratios, and which one is
best depends on the motion: a long rapid at top speed wants the speed ratio, a short curvy feed that
never reaches it the acceleration ratio.

The split may change wherever both robots are at rest without any jump of velocity or acceleration,
that is between the blocks of a program (each starts and ends at rest). :func:`plan_split` plans a
block (or a whole locus) at the split it decides: on ``r_j(t) = ra_j + t (rv_j - ra_j)``, t in
[0, 1] (``ra``, ``rv`` the acceleration and speed ratios, both clamped into the (4.15) bounds with
``split_within_contribution``, so that every candidate, and a split per step, keeps robot A's share
of every step within them), the plan of least duration, every candidate planned by the same
planner (``mintime.plan_along`` with a fixed ``split_a``). The search:

* t = 0 is today's proportional split, planned first with the certificate asked for. Where it lands
  less than a period above its sampled certificate (a lower bound on every split's plan: the
  certificate is the summed box, which no split beats; durations come in whole periods), nothing is
  searched, unless the travel is checked later (``keep``): that plan may leave it where another
  split does not.
* Otherwise t = 1/4, 1/2, 3/4, 1, then a golden-section refinement of
  :data:`REFINEMENTS` + 1 evaluations on the quarter either side of the best. Durations come in whole periods,
  so ties keep the smaller t (the split nearer today's).
* Then, where both axes have two ratios and the best is still a period or more above the
  certificate, one pass per axis (x, then y) moves that axis's own t_j with the other held: two
  probes a quarter either side of it, and only where one is a period shorter t_j = 0, 1/2, 1 and
  :data:`AXIS_REFINEMENTS` golden-section steps on the quarter either side of the best (at most
  :data:`AXIS_PLANS` more plans, 4 where no axis gains); a new t_j is taken only where it is a
  period shorter. An L-shaped path (a long x leg that wants the speed ratio, a short y leg that
  wants the acceleration ratio) gains there what one t for both axes cannot.
* A candidate the planner refuses (NoSolutionError: a budget, or a robot leaving its travel where the
  plan checks it) is not taken; where every candidate is refused, today's error is raised. A
  ``time_budget`` (s) is one for the whole search: once it is used up, the search ends with the
  plans it has.

The plan returned carries the t = 0 plan's certificate (the same bound for every split within the
bounds: under (4.15) bounds the core's box is :func:`pair_limit`'s, and :func:`reach_bound_s` takes
them per step). A program with a travel also asks of each block's split that robot A ends where
the rest of the program can still be planned within both travels (:func:`travel_windows`, from the
last block backwards; :func:`shares_within` where no candidate does), and refuses before planning
where no split does. Equal
robots, robots whose two ratios agree on both axes to 1e-12 (after the clamp), and one robot plan once, as
before, with the core's own split, to the last bit.

A straight block (one line, ``per_step=True``: a program's rapid or one-line block) may also take a
split **per step** (:func:`step_split_plan`): both robots move along the line, each on its own
sampled rest-to-rest profile at its own along-line limits, so that the pair accelerates at the
summed accelerations and cruises at the summed speeds, which no split fixed in the block does. It
is taken where it is strictly shorter than the search's plan (and, with a travel, where it keeps
both robots in it: :func:`within_travel`).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core
from .errors import NoSolutionError

__all__ = ["SplitSearch", "StepSplit", "REFINEMENTS", "COARSE_T", "AXIS_REFINEMENTS", "AXIS_PLANS", "ratios",
           "searched", "split_at", "plan_split",
           "within_travel", "step_split_plan", "write_step_split", "sampled_reach", "pair_limit", "reach_bound_s",
           "bounds_bind", "block_extent", "travel_windows", "shares_within", "ends_within", "end_of_a",
           "keeps_travel", "with_certificate"]

#: The coarse candidates of t after t = 0 (today's split).
COARSE_T = (0.25, 0.5, 0.75, 1.0)
#: Golden-section evaluations on the quarter either side of the best coarse t (two, then one per
#: step: the bracket ends 0.5 * 0.618^3 = 0.118 wide).
REFINEMENTS = 4
#: Golden-section evaluations of the per-axis pass, per axis (after its probes and t = 0, 1/2, 1).
AXIS_REFINEMENTS = 2
#: Most plans the per-axis pass adds: per axis two probes, t = 0, 1/2, 1 and the golden section.
AXIS_PLANS = 2 * (2 + 3 + AXIS_REFINEMENTS)
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
_SAME_RATIO = 1e-12  # two shares in [0, 1] closer than this are one ratio


def _ratio(a: float, b: float) -> float:
    """a / (a + b), with an infinite limit taking the whole share (inf / inf: no preference, NaN)."""
    if math.isinf(a) and math.isinf(b):
        return math.nan
    if math.isinf(a):
        return 1.0
    if math.isinf(b):
        return 0.0
    return a / (a + b)


def ratios(robot_a: Any, robot_b: Any, contribution: Optional[Sequence[float]] = None) -> Tuple[np.ndarray, np.ndarray]:
    """Robot A's acceleration ratio and speed ratio per axis (``RobotLimits``), each clamped into
    ``contribution`` = (min, max) when given (4.15). An axis without speed limits takes the
    acceleration ratio for both. The acceleration ratio is computed as the core's choose_split does."""
    ra = np.array([a / (a + b) for a, b in zip(robot_a.amax_m_s2, robot_b.amax_m_s2)], dtype=float)
    rv = np.array([_ratio(a, b) for a, b in zip(robot_a.vmax_m_s, robot_b.vmax_m_s)], dtype=float)
    rv = np.where(np.isnan(rv), ra, rv)
    if contribution is not None:
        lo, hi = (float(c) for c in contribution)
        ra, rv = np.clip(ra, lo, hi), np.clip(rv, lo, hi)
    return ra, rv


def bounds_bind(robot_a: Any, robot_b: Any, contribution: Sequence[float]) -> Optional[str]:
    """The warning where the (4.15) bounds ``contribution`` = (lo, hi) on robot A's share bind: an
    axis whose acceleration or speed ratio lies outside them, so that no split within them gives
    the pair the summed limit there (:func:`pair_limit`); None where they bind nowhere."""
    ra, rv = ratios(robot_a, robot_b)
    lo, hi = (float(c) for c in contribution)
    said = []
    for j, axis in enumerate("xy"):
        out = [f"{name} ratio {r:.3g}" for name, r in (("acceleration", ra[j]), ("speed", rv[j]))
               if not lo - _SAME_RATIO <= r <= hi + _SAME_RATIO]
        if not out:
            continue
        a = (float(robot_a.amax_m_s2[j]), float(robot_b.amax_m_s2[j]))
        v = (float(robot_a.vmax_m_s[j]), float(robot_b.vmax_m_s[j]))
        said.append(f"on {axis} robot A's {' and '.join(out)} lie outside them, which lowers the pair's relative "
                    f"limits there to {pair_limit(*a, contribution):.4g} m/s^2 and {pair_limit(*v, contribution):.4g} "
                    f"m/s (free split: {sum(a):.4g} m/s^2 and {sum(v):.4g} m/s)")
    if not said:
        return None
    return (f"the (4.15) contribution bounds [{lo:g}, {hi:g}] bind: " + "; ".join(said)
            + "; limit_s is the bound under them")


def searched(robots: int, robot_a: Any, robot_b: Any, contribution: Optional[Sequence[float]] = None) -> bool:
    """Whether :func:`plan_split` searches: two robots with per-robot limits whose acceleration and
    speed ratios differ on an axis (after the clamp into ``contribution``, when given)."""
    if robots != 2 or robot_a is None or robot_b is None:
        return False
    ra, rv = ratios(robot_a, robot_b, contribution)
    # Ratios equal to rounding (0.3 / 0.8 against 1.5 / 4) are proportional robots: nothing to search.
    return bool(np.any(np.abs(ra - rv) > _SAME_RATIO))


def split_at(t: Any, ra: np.ndarray, rv: np.ndarray) -> np.ndarray:
    """Robot A's share per axis at t in [0, 1] (one t, or one per axis): ra at 0, rv at 1."""
    return np.where(ra == rv, ra, ra + t * (rv - ra))


@dataclass
class SplitSearch:
    """What :func:`plan_split` planned."""

    plan: Any  #: the chosen plan (a MintimePlan), with the certificate of today's split's plan
    t: float  #: the best t of the search with one t for both axes (0: acceleration ratio, 1: speed ratio)
    #: every plan made (the chosen one first, then by duration), with its (t_x, t_y); only with ``keep``
    alternatives: List[Tuple[Tuple[float, float], Any]] = field(default_factory=list)
    evaluations: int = 0  #: plans made
    baseline_s: float = math.inf  #: today's split's duration (s; inf: refused)
    per_step: bool = False  #: the plan is the straight block's split per step (:func:`step_split_of`)
    #: the chosen plan's place per axis (t_x, t_y): both ``t`` unless the per-axis pass moved one
    t_axes: Tuple[float, float] = (0.0, 0.0)


def plan_split(plan: Callable[..., Any], locus: "_core.Locus", *, robot_a: Any, robot_b: Any, robots: int = 2,
               contribution: Sequence[float] = (0.35, 0.65), split_within_contribution: bool = False,
               certificate: bool = True, keep: bool = False, per_step: bool = False, per_axis: bool = True,
               **kwargs: Any) -> SplitSearch:
    """Plan along ``locus`` with ``plan`` (``mintime.plan_along``'s signature; every argument but
    the split passed on as given) at the split this module's docstring decides. ``keep`` also
    returns every plan made (for a caller that checks the travel later, from start positions it
    knows only then: :func:`within_travel`). ``per_step``: a straight locus may also take the split
    per step (:func:`step_split_plan`; its samples are written with :func:`write_step_split`), where
    it is shorter. ``per_axis=False`` leaves out the per-axis pass (one t for both axes: the search
    before it, for comparisons). Raises what today's split's plan raises where every candidate is refused."""
    base = dict(kwargs, robot_a=robot_a, robot_b=robot_b, robots=robots, contribution=contribution,
                split_within_contribution=split_within_contribution)
    if not searched(robots, robot_a, robot_b, contribution if split_within_contribution else None):
        return SplitSearch(plan(locus, certificate=certificate, split_a="proportional", **base), 0.0, evaluations=1)
    found = _plan_split(plan, locus, robot_a, robot_b, contribution, split_within_contribution, certificate, keep,
                        base, kwargs, per_axis)
    if not per_step:
        return found
    T = float(kwargs.get("sample_time", 0.002))
    caps = kwargs.get("segment_max_speed_m_s")
    cap = float(caps[0]) if caps is not None and len(caps) else math.inf
    within = contribution if split_within_contribution else None
    top = max((float(c) for c in caps), default=math.inf) if caps is not None else math.inf
    found = _with_reach_bound(found, locus, robot_a, robot_b, T, within, top)
    step = step_split_plan(found.plan, locus, robot_a, robot_b, T, cap, within)
    # Durations are whole periods: strictly shorter means at least one period fewer.
    if step is None or not step.duration_s < found.plan.duration_s - 0.5 * T:
        return found
    alternatives = [((math.nan, math.nan), step)] + found.alternatives if keep else []
    return SplitSearch(step, found.t, alternatives, found.evaluations, found.baseline_s, per_step=True,
                       t_axes=found.t_axes)


def _plan_split(plan: Callable[..., Any], locus: "_core.Locus", robot_a: Any, robot_b: Any,
                contribution: Sequence[float], split_within_contribution: bool, certificate: bool, keep: bool,
                base: Dict[str, Any], kwargs: Dict[str, Any], per_axis: bool = True) -> SplitSearch:
    """The search of fixed splits (the module's docstring) of :func:`plan_split`."""
    ra, rv = ratios(robot_a, robot_b, contribution if split_within_contribution else None)
    #: (t_x, t_y) -> (duration, plan); the phase of each key (0: one t for both axes, 1: per axis)
    tried: Dict[Tuple[float, float], Tuple[float, Any]] = {}
    phase: Dict[Tuple[float, float], int] = {}
    error: Optional[NoSolutionError] = None
    # One wall-time budget for the whole search: a candidate gets what is left of it, and once it is
    # used up the search ends with the plans it has (today's split's gets the whole budget).
    budget = base.pop("time_budget", None)
    deadline = None if budget is None else time.perf_counter() + float(budget)
    today = (0.0, 0.0)
    calls = 0
    stage = 0

    def run(key: Tuple[float, float], with_certificate: bool = False) -> float:
        nonlocal error, calls
        if key in tried:
            return tried[key][0]
        phase[key] = stage
        split = "proportional" if key == today else split_at(np.asarray(key), ra, rv)
        left = {} if deadline is None else {"time_budget": budget if key == today else deadline - time.perf_counter()}
        if left and left["time_budget"] <= 0:
            tried[key] = (math.inf, None)
            return math.inf
        calls += 1
        try:
            p = plan(locus, certificate=with_certificate, split_a=split, **base, **left)
        except NoSolutionError as e:
            if key == today:
                error = e
            tried[key] = (math.inf, None)
            return math.inf
        tried[key] = (float(p.duration_s), p)
        return float(p.duration_s)

    first = run(today, certificate)
    p0 = tried[today][1]
    T = float(kwargs.get("sample_time", 0.002))
    bound = None
    if p0 is not None:
        bound = p0.sampled_limit_s if p0.sampled_limit_s is not None else p0.limit_s
    # No split beats the certificate, and durations come in whole periods: below one period above it
    # no other split can be shorter. Where the travel is checked later (keep), the search still runs:
    # this plan may leave the travel where another split stays within it.
    if not keep and bound is not None and first < bound + T * (1 - 1e-9):
        return SplitSearch(p0, 0.0, [], 1, first, t_axes=today)
    best_t = _line_search(lambda t: run((t, t)), (0.0, *COARSE_T), 0.25, REFINEMENTS + 1, 0.0)
    # Where both axes have two ratios, each axis may sit at its own place between them (an L-shaped
    # path: its long x leg wants the speed ratio, its short y leg the acceleration ratio): one pass
    # per axis from the joint best, only while the best lies a period or more above the certificate.
    stage = 1
    cur = [best_t, best_t]
    if per_axis and bool(np.all(np.abs(ra - rv) > _SAME_RATIO)):
        for j in (0, 1):
            if bound is not None and min(d for d, _ in tried.values()) < bound + T * (1 - 1e-9):
                break

            def along(u: float, j: int = j) -> float:
                key = [cur[0], cur[1]]
                key[j] = u
                return run((key[0], key[1]))

            # Two probes a quarter either side first: an axis that gains nothing there costs two plans.
            here = cur[j]
            probes = sorted({max(0.0, here - 0.25), min(1.0, here + 0.25)} - {here})
            now = along(here)
            if not any(along(u) < now - 0.5 * T for u in probes):
                continue
            cur[j] = _line_search(along, sorted({0.0, 0.5, 1.0, here, *probes}), 0.25, AXIS_REFINEMENTS, here,
                                  strictly=T * 0.5)
    order = sorted((k for k in tried if tried[k][1] is not None),
                   key=lambda k: (tried[k][0], phase[k], k[0] + k[1], k[0]))
    if not order:
        assert error is not None
        raise error
    best = order[0]
    chosen = tried[best][1]
    if certificate and p0 is None:  # today's split refused: the certificate from the chosen split
        # The search's budget may be spent: this plan gets the whole budget, as today's split's did.
        left = {} if budget is None else {"time_budget": budget}
        chosen = plan(locus, certificate=True, split_a=split_at(np.asarray(best), ra, rv), **base, **left)
        tried[best] = (float(chosen.duration_s), chosen)
    elif best != today:
        chosen = _with_certificate(chosen, p0)
        tried[best] = (tried[best][0], chosen)
    spent = sum(p.planning_time_s for _, p in tried.values() if p is not None)
    chosen = dataclasses.replace(chosen, planning_time_s=spent)
    # Every plan kept carries the certificate, which is the same for every split.
    source = p0 if p0 is not None else chosen
    alternatives = [(best, chosen)] + [(k, _with_certificate(tried[k][1], source)) for k in order[1:]] if keep else []
    return SplitSearch(chosen, best_t, alternatives, calls + (certificate and p0 is None), first, t_axes=best)


def _line_search(f: Callable[[float], float], points: Sequence[float], width: float, evaluations: int,
                 prefer: float, strictly: float = 0.0) -> float:
    """The t in [0, 1] of least f found: f at ``points``, then ``evaluations`` golden-section steps on
    [best - width, best + width] (two, then one per step). Ties (and, with ``strictly``, anything not
    at least that much shorter than f(prefer)) keep the t nearest ``prefer``."""
    seen = {t: f(t) for t in points}

    def pick() -> float:
        best = min(seen, key=lambda t: (seen[t], abs(t - prefer)))
        if prefer in seen and not seen[best] < seen[prefer] - strictly:
            return prefer
        return best

    if evaluations <= 0:
        return pick()
    centre = pick()
    lo, hi = max(0.0, centre - width), min(1.0, centre + width)
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    f1, f2 = f(x1), f(x2)
    seen[x1], seen[x2] = f1, f2
    for _ in range(evaluations - 2):
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - _GOLDEN * (hi - lo)
            f1 = seen[x1] = f(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + _GOLDEN * (hi - lo)
            f2 = seen[x2] = f(x2)
    return pick()


def pair_limit(x_a: float, x_b: float, contribution: Optional[Sequence[float]] = None) -> float:
    """The largest limit of the relative motion on one axis that two robots with the limits x_a and
    x_b (both accelerations, or both speeds) give with robot A's share r of it within
    ``contribution`` = (lo, hi) (4.15; None: [0, 1]): max over r of min(x_a / r, x_b / (1 - r)).
    It rises up to r0 = x_a / (x_a + x_b), where it is x_a + x_b, and falls beyond, so it is
    x_a + x_b with r0 within the bounds, else the value at the nearer bound: x_b / (1 - hi) above
    them, x_a / lo below. No split within the bounds, fixed or a share per step, moves the relative
    motion faster than the speeds' pair_limit in a step."""
    if contribution is None:
        return x_a + x_b
    lo, hi = (float(c) for c in contribution)
    r0 = _ratio(x_a, x_b)
    if math.isnan(r0) or lo <= r0 <= hi:
        return x_a + x_b
    return x_b / (1.0 - hi) if r0 > hi else x_a / lo


def reach_bound_s(locus: "_core.Locus", robot_a: Any, robot_b: Any, sample_time: float,
                  contribution: Optional[Sequence[float]] = None, cap_m_s: float = math.inf) -> float:
    """A lower bound on the duration of every sampled rest-to-rest plan along ``locus`` by two robots
    (s): its relative motion moves axis j by the end-to-end |D_j| at least. From rest, robot A's step
    k on axis j is at most p_Ak = min(k h_A, (N + 1 - k) h_A, v_A T) (second differences within h_A =
    aA_j T^2, steps within v_A T; rest padded before the first sample and after the last), B's p_Bk
    likewise, so the relative step is at most p_Ak + p_Bk, and N steps cover at most R_Aj(N) +
    R_Bj(N) (:func:`sampled_reach`). With ``contribution`` = (lo, hi), robot A's signed share r of
    every step within them (4.15): the relative step is dA / r and dB / (1 - r), so at most
    min(p_Ak + p_Bk, p_Ak / lo, p_Bk / (1 - hi)) (:func:`pair_limit` of the two steps), whatever r
    each step takes. ``cap_m_s``, the largest feed cap of the locus (m/s), bounds every step by
    cap T (on a line, axis j by cap T |u_j|). The bound is N T with the least N whose sum reaches
    |D_j| on every axis. The summed box's certificate has the pair accelerate at aA + aB up to vA +
    vB; where the robots' ratios differ, neither robot is at both limits at once, and this bound is
    the tighter one."""
    T = float(sample_time)
    start, end = np.asarray(locus.start, dtype=float), np.asarray(locus.end, dtype=float)
    d = end - start
    line = locus.segment_count == 1 and locus.segments[0].kind == _core.SegmentKind.Line
    length = float(np.hypot(*d))
    worst = 0
    for j, dj in enumerate(np.abs(d)):
        target = float(dj) * (1.0 - 1e-9)  # verify's rounding allowance, as mintime.cpp's sampled_steps
        if not target > 0:
            continue
        lim = [(a.amax_m_s2[j] * T * T, a.vmax_m_s[j] * T) for a in (robot_a, robot_b)]
        cap = float(cap_m_s) * T * (float(dj) / length if line and length > 0 else 1.0)
        lo, hi = (0.0, 1.0) if contribution is None else (float(c) for c in contribution)

        def reach(n: int, lim: Sequence[Tuple[float, float]] = lim, lo: float = lo, hi: float = hi,
                  cap: float = cap) -> float:
            if lo == 0.0 and hi == 1.0 and not math.isfinite(cap):
                return sum(sampled_reach(n, h, v) for h, v in lim)
            return _bounded_reach(n, lim, lo, hi, cap)

        worst = max(worst, _least_steps(reach, target))
    return worst * T


def _bounded_reach(n: int, lim: Sequence[Tuple[float, float]], lo: float, hi: float, cap: float) -> float:
    """The sum over the n steps of :func:`_bounded_steps` of the two robots' step bounds, each
    within ``cap`` (:func:`reach_bound_s`)."""
    (h_a, v_a), (h_b, v_b) = lim
    p_a, p_b = _profile(n, h_a, v_a), _profile(n, h_b, v_b)
    step = np.minimum(p_a + p_b, cap)
    if lo > 0:
        step = np.minimum(step, p_a / lo)
    if hi < 1:
        step = np.minimum(step, p_b / (1.0 - hi))
    return float(step.sum())


def _with_reach_bound(found: SplitSearch, locus: "_core.Locus", robot_a: Any, robot_b: Any,
                      sample_time: float, contribution: Optional[Sequence[float]] = None,
                      cap_m_s: float = math.inf) -> SplitSearch:
    """``found`` with its plans' sampled certificate raised to :func:`reach_bound_s` where that is higher."""
    bound = reach_bound_s(locus, robot_a, robot_b, sample_time, contribution, cap_m_s)
    have = found.plan.sampled_limit_s
    if have is None or not bound > have:
        return found

    def raised(p: Any) -> Any:
        return dataclasses.replace(p, sampled_limit_s=bound)

    return dataclasses.replace(found, plan=raised(found.plan),
                               alternatives=[(t, raised(p)) for t, p in found.alternatives])


def _with_certificate(p: Any, p0: Any) -> Any:
    """``p`` with today's split's certificate (the summed box's bound, the same for every split)."""
    if p0 is None:
        return p
    return dataclasses.replace(p, limit_s=p0.limit_s, sampled_limit_s=p0.sampled_limit_s,
                               jerk_limit_s=p0.jerk_limit_s)


def end_of_a(p: Any, locus: "_core.Locus", start_a: Sequence[float]) -> np.ndarray:
    """Robot A's position at the end of plan ``p`` along ``locus`` from ``start_a`` (m)."""
    step = step_split_of(p)
    if step is not None:
        return np.asarray(start_a, dtype=float) + step.a_m[-1] * step.direction
    move = np.asarray(locus.end, dtype=float) - np.asarray(locus.start, dtype=float)
    return np.asarray(start_a, dtype=float) + np.asarray(p.split_a, dtype=float) * move


def ends_within(p: Any, locus: "_core.Locus", start_a: Sequence[float],
                ends: Optional[Sequence[Tuple[float, float]]]) -> bool:
    """Whether plan ``p`` takes robot A to an end within ``ends`` (per axis, :func:`travel_windows`)."""
    if ends is None:
        return True
    end = end_of_a(p, locus, start_a)
    return all(lo - 1e-9 <= float(end[j]) <= hi + 1e-9 for j, (lo, hi) in enumerate(ends))


def with_certificate(p: Any, source: Any) -> Any:
    """``p`` with the certificate of ``source``, a plan of the same block within the same bounds."""
    return _with_certificate(p, source)


def within_travel(search: SplitSearch, locus: "_core.Locus", samples_input: Callable[..., Any],
                  start_a: Sequence[float], start_b: Sequence[float],
                  ends: Optional[Sequence[Tuple[float, float]]] = None) -> Any:
    """The first of ``search``'s plans (shortest first) whose samples from these start positions
    keep both robots within their travel (written and checked by the core, or by
    :func:`write_step_split` for a split per step) and, with ``ends`` (per axis, from
    :func:`travel_windows`), whose end leaves robot A where the rest of the program can still be
    planned within it; where none does, today's split's plan (its write then raises today's error).
    ``samples_input`` is ``mintime.samples_input``."""
    plans = [p for _, p in search.alternatives] or [search.plan]
    if len(plans) == 1:
        return plans[0]
    for p in plans:
        if ends_within(p, locus, start_a, ends) and keeps_travel(p, locus, samples_input, start_a, start_b):
            return p
    today = [p for t, p in search.alternatives if t == (0.0, 0.0)]
    return today[0] if today else plans[-1]


def keeps_travel(p: Any, locus: "_core.Locus", samples_input: Callable[..., Any], start_a: Sequence[float],
                 start_b: Sequence[float]) -> bool:
    """Whether plan ``p``'s samples from these start positions keep both robots within their travel
    (written and checked by the core, or by :func:`write_step_split` for a split per step)."""
    n = int(np.asarray(p.s).size)
    cols = [np.empty((n, 2)) for _ in range(3)]
    step = step_split_of(p)
    try:
        if step is not None:
            travel = tuple(None if lim is None else lim.travel_m for lim in (p.robot_a_limits, p.robot_b_limits))
            write_step_split(step, np.asarray(locus.start), start_a, start_b, *cols, travel=travel,
                             sample_time=p.sample_time_s)
        else:
            inp = samples_input(p.robots, p.sample_time_s, start_a, start_b, p.robot_a_limits, p.robot_b_limits)
            _core.write_mintime_samples(locus, inp, np.asarray(p.split_a, dtype=float), np.asarray(p.s), *cols)
    except NoSolutionError:
        return False
    return True


@dataclass(frozen=True)
class StepSplit:
    """A straight block's split per step: robot A moves ``a_m`` along ``direction`` from its start,
    robot B ``b_m`` against it (the split convention: B moves opposite to the relative motion), and
    the relative motion ``a_m + b_m`` along it, at every sample."""

    direction: np.ndarray  #: the line's unit direction (common frame)
    a_m: np.ndarray  #: robot A's distance along the line from the block's start, per sample (m)
    b_m: np.ndarray  #: robot B's distance against the line from the block's start, per sample (m)

    def share_range(self) -> Tuple[float, float]:
        """Least and largest share of robot A in a step of the relative motion."""
        da, db = np.diff(self.a_m), np.diff(self.b_m)
        moving = (da + db) > 0
        share = da[moving] / (da[moving] + db[moving])
        return (float(share.min()), float(share.max())) if share.size else (0.5, 0.5)


def step_split_of(p: Any) -> Optional[StepSplit]:
    """The split per step of a plan made by :func:`step_split_plan`, else None."""
    return getattr(p, "step_split", None)


def sampled_reach(n: int, h: float, v: float) -> float:
    """R(n) = sum_k min(k h, (n + 1 - k) h, v) of n steps: the farthest a sampled rest-to-rest move
    goes in n steps with second differences within h and steps within v (rest padded before the
    first sample and after the last: verify's convention). The core's (``_core.sampled_reach``, the
    sampled certificate's own), so the two cannot drift apart."""
    return float(_core.sampled_reach(float(n), float(h), float(v)))


def _least_steps(reach: Callable[[int], float], target: float) -> int:
    """The least n >= 1 with reach(n) >= target, for a reach that grows with n (doubling, then
    bisection, as mintime.cpp's sampled_steps)."""
    lo, hi = 0, 1
    while reach(hi) < target:
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        (lo, hi) = (mid, hi) if reach(mid) < target else (lo, mid)
    return hi


def _along(limits: Sequence[float], u: np.ndarray) -> float:
    """A per-axis limit along the unit direction u (absolute components): min_j limit_j / u_j."""
    return min((float(lim) / float(c) for lim, c in zip(limits, u) if c > 0), default=math.inf)


def _profile(n: int, h: float, v: float) -> np.ndarray:
    k = np.arange(1, n + 1, dtype=float)
    return np.minimum(np.minimum(k, n + 1 - k) * h, v)


def _within_shares(x_a: float, x_b: float, contribution: Sequence[float]) -> Tuple[float, float]:
    """Robot A's and B's along-line limits (both accelerations, or both speeds), each lowered where
    needed so that x_a / (x_a + x_b) lies within ``contribution`` = (lo, hi): x_a <= hi / (1 - hi) x_b
    and x_b <= (1 - lo) / lo x_a. A step of the split per step is min(k h_A, (n + 1 - k) h_A, v_A) +
    the same of B, scaled by one factor, and min(p, q) / min(p', q') lies between p / p' and q / q':
    with both ratios within [lo / (1 - lo), hi / (1 - hi)], every step's share is within [lo, hi]
    (4.15). Lowering only lowers a limit, so both robots stay within their own."""
    lo, hi = (float(c) for c in contribution)
    if hi < 1.0:
        x_a = min(x_a, hi / (1.0 - hi) * x_b)
    if lo > 0.0:
        x_b = min(x_b, (1.0 - lo) / lo * x_a)
    return x_a, x_b


def step_split_plan(base: Any, locus: "_core.Locus", robot_a: Any, robot_b: Any, sample_time: float,
                    cap_m_s: float = math.inf, contribution: Optional[Sequence[float]] = None) -> Optional[Any]:
    """The least-time plan of a straight rest-to-rest ``locus`` (one line) with the split chosen per
    step, or None where it does not apply (not one line, jerk limits). Along the line's direction d
    robot i has the limits ``a_i = min_j amax_ij / |d_j|`` and ``v_i = min_j vmax_ij / |d_j|``; its
    sampled reach in N steps is R_i(N)
    (:func:`sampled_reach`, h_i = a_i T^2). The plan takes the least N with R_A(N) + R_B(N) >= L and
    the steps ``(L / (R_A + R_B)) (p_A,k + p_B,k)``, each robot's own profile p_i scaled by the same
    factor (<= 1: steps and second differences stay within each robot's limits); A makes the scaled
    p_A,k, B the scaled p_B,k. A fixed split with the same share on both axes reaches r R_rel <= R_A
    and (1 - r) R_rel <= R_B, so it never goes farther. A feed cap C (m/s) holds the summed cruise to
    C T: each robot's cruise is then its share of C in the proportion of the accelerations (clamped
    to its own speed), so both reach it at once. With ``contribution`` = (lo, hi) (4.15) the robots'
    along-line limits are first brought into the ratios that keep every step's share of robot A
    within [lo, hi] (:func:`_within_shares`). ``base`` (the block's plan at a fixed split) gives
    the certificate and the rest of the plan's fields; the plan returned carries the StepSplit
    (:func:`step_split_of`), its ``split_a`` is robot A's share of the whole block."""
    begun = time.perf_counter()
    segments = locus.segments
    if len(segments) != 1 or segments[0].kind != _core.SegmentKind.Line or base is None:
        return None
    if any(math.isfinite(j) for j in (*robot_a.jerk_m_s3, *robot_b.jerk_m_s3)) or getattr(base, "jerk", 0.0) > 0:
        return None
    T = float(sample_time)
    start, end = np.asarray(locus.start, dtype=float), np.asarray(locus.end, dtype=float)
    L = float(locus.length)
    if not L > 0:
        return None
    d = (end - start) / L
    u = np.abs(d)
    hA, hB = _along(robot_a.amax_m_s2, u) * T * T, _along(robot_b.amax_m_s2, u) * T * T
    vA, vB = _along(robot_a.vmax_m_s, u) * T, _along(robot_b.vmax_m_s, u) * T
    if contribution is not None:
        hA, hB = _within_shares(hA, hB, contribution)
        vA, vB = _within_shares(vA, vB, contribution)
    C = float(cap_m_s) * T
    if vA + vB > C:
        # The cap is shared after the bounds: shared first, the bounds then lowered one robot's part
        # of it on its own and the pair cruised below C where a split within them reaches C.
        lo, hi = (0.0, 1.0) if contribution is None else (float(c) for c in contribution)
        vA = min(max(C * hA / (hA + hB), C - vB, lo * C), vA, hi * C)
        vB = C - vA
    n = _least_steps(lambda k: sampled_reach(k, hA, vA) + sampled_reach(k, hB, vB), L)
    while True:  # the profiles' own sum decides (the closed form's rounding)
        pA, pB = _profile(n, hA, vA), _profile(n, hB, vB)
        reach = float(pA.sum() + pB.sum())
        if reach >= L:
            break
        n += 1
    scale = L / reach
    a_m = np.concatenate([[0.0], np.cumsum(pA * scale)])
    b_m = np.concatenate([[0.0], np.cumsum(pB * scale)])
    # The block ends at the line's end: the sums' rounding (a few ulps a step) spread evenly over the
    # steps, where it shifts no second difference (one put on the last step alone did, by 1e-8 m/s^2).
    b_m += (L - (a_m[-1] + b_m[-1])) * np.arange(n + 1) / n
    step = StepSplit(d, a_m, b_m)
    if contribution is not None:
        low, high = step.share_range()
        # The limits' ratios bound every step's (_within_shares); this guards the rounding only.
        if low < float(contribution[0]) - 1e-9 or high > float(contribution[1]) + 1e-9:
            return None
    s = a_m + b_m
    share = float(a_m[-1] / s[-1])
    # Every field describes this plan, not base's: its counters (n steps, no fold-back or trial),
    # its relative acceleration limit per axis (the two along-line profiles' sum, (hA + hB) |d_j| /
    # T^2; an axis the line does not move keeps the pair's limit on it) and its planning time
    # (base's, the search's, and this). split_a is robot A's share of the whole block.
    within = None if contribution is None else tuple(float(c) for c in contribution)
    rel_amax = tuple(float((hA + hB) / (T * T) * u[j]) if u[j] > 0 else
                     pair_limit(float(robot_a.amax_m_s2[j]), float(robot_b.amax_m_s2[j]), within) for j in range(2))
    stats = {k: 0 for k in base.stats}
    stats["steps"] = int(n)
    plan = dataclasses.replace(base, s=s, duration_s=float(n) * T, split_a=(share, share), stats=stats,
                               relative_amax_m_s2=rel_amax,
                               planning_time_s=float(base.planning_time_s) + time.perf_counter() - begun)
    if np.asarray(base.robot_a).shape[0] == np.asarray(base.s).size:  # the plan holds its samples
        a, b, c = (np.empty((s.size, 2)) for _ in range(3))
        write_step_split(step, start, np.asarray(base.robot_a[0]), np.asarray(base.robot_b[0]), a, b, c)
        da, dc = np.diff(a, axis=0), np.diff(c, axis=0)
        moving = np.abs(dc) > 0
        # Robot A's signed share per axis, as the core reports it (NaN: the axis does not move).
        plan = dataclasses.replace(plan, t=np.arange(s.size) * T, robot_a=a, robot_b=b, relative=c,
                                   contribution_a=np.where(moving, da / np.where(moving, dc, 1.0), np.nan))
    plan.step_split = step  # a plain attribute: dataclasses.replace would drop it, so it is set last
    return plan


def write_step_split(step: StepSplit, q0: np.ndarray, start_a: Sequence[float], start_b: Sequence[float],
                     robot_a: np.ndarray, robot_b: np.ndarray, relative: np.ndarray,
                     travel: Tuple[Optional[Any], Optional[Any]] = (None, None), sample_time: float = 0.0) -> None:
    """A straight block's samples with its split per step, into the (n, 2) rows given: robot A at
    ``start_a + a_m d``, B at ``start_b - b_m d``, the relative motion at ``q0 + (a_m + b_m) d`` (the
    core's convention: relative = q0 + A's offset - B's offset). Raises NoSolutionError where a robot
    leaves its ``travel`` (``((xmin, xmax), (ymin, ymax))`` of robot A and robot B, None: none),
    naming the time (``sample_time`` T, s) as the core's write does."""
    d = step.direction
    robot_a[:] = np.asarray(start_a, dtype=float) + np.outer(step.a_m, d)
    robot_b[:] = np.asarray(start_b, dtype=float) - np.outer(step.b_m, d)
    relative[:] = np.asarray(q0, dtype=float) + np.outer(step.a_m + step.b_m, d)
    for name, rows, limits in (("robot A", robot_a, travel[0]), ("robot B", robot_b, travel[1])):
        if limits is None:
            continue
        for j, axis in enumerate("xy"):
            lo, hi = (float(x) for x in limits[j])
            out = np.flatnonzero((rows[:, j] < lo) | (rows[:, j] > hi))
            if out.size:
                i = int(out[0])
                raise NoSolutionError(f"{name} leaves its {axis} travel [{lo:.6g}, {hi:.6g}] m at t = "
                                      f"{i * sample_time:.6g} s ({rows[i, j]:.6g} m)")


# The travel over a whole program. Per axis j everything is linear and the axes are independent:
# with robot A's share r of axis j fixed in a block (or a share per step along a line, which moves
# each robot monotonically along it, so its extremes are the ends of the fixed split of its overall
# share), robot A is at P + r delta during the block and robot B at Q - (1 - r) delta, delta the
# relative motion's offset from the block's start, and A ends at P + r Delta. A - B - C is the
# same at every sample (the relative motion C = q0 + (A - A0) - (B - B0)), so Q = P - C_k - D.
# Each travel bound is then P + r alpha within [L, H] at delta's least and largest value, and the
# set of (P, r) that keeps a block within both travels is a convex polygon: the positions at a
# block's start from which the rest of the program can be planned within them form an interval,
# found from the last block backwards (:func:`travel_windows`).

_BIG = 1e6  # m: a position bound where a robot has no travel on an axis (keeps the polygons bounded)


@dataclass(frozen=True)
class BlockExtent:
    """One motion block's relative motion per axis, from its start: least and largest offset along
    the programmed path (arcs' extremes included) and the end's (m); ``start`` its start (m)."""

    start: np.ndarray
    low: np.ndarray
    high: np.ndarray
    delta: np.ndarray


def block_extent(moves: Sequence[Any]) -> BlockExtent:
    """The :class:`BlockExtent` of a block's moves (``gcode.Move``: start, end, centre, ccw; m)."""
    from .gcode import arc_center, arc_sweep

    q0 = np.asarray(moves[0].start[:2], dtype=float)
    pts = [q0]
    for mv in moves:
        pts.append(np.asarray(mv.end[:2], dtype=float))
        if mv.center is None:
            continue
        r, sweep = arc_sweep(mv.start[:2], mv.end[:2], mv.center, mv.ccw)
        c = np.asarray(arc_center(mv.start[:2], mv.end[:2], mv.center), dtype=float)  # the Locus's centre
        a0 = math.atan2(mv.start[1] - c[1], mv.start[0] - c[0])
        for k in range(4):  # the axis extremes the arc passes
            theta = k * math.pi / 2
            turn = (theta - a0) % (2 * math.pi) if sweep > 0 else (a0 - theta) % (2 * math.pi)
            if turn <= abs(sweep):
                pts.append(c + r * np.array([math.cos(theta), math.sin(theta)]))
    off = np.asarray(pts) - q0
    return BlockExtent(q0, off.min(axis=0), off.max(axis=0), np.asarray(moves[-1].end[:2], dtype=float) - q0)


def _rows(ext: BlockExtent, j: int, travel_a: Optional[Any], travel_b: Optional[Any],
          d_j: float) -> List[Tuple[float, float, float]]:
    """The travel bounds of block ``ext`` on axis j as rows (alpha, L, H): P + r alpha within [L, H]."""
    rows = []
    for delta in (float(ext.low[j]), float(ext.high[j])):
        if travel_a is not None:
            rows.append((delta, float(travel_a[j][0]), float(travel_a[j][1])))
        if travel_b is not None:  # B = P - C_k - D - delta + r delta
            shift = float(ext.start[j]) + d_j + delta
            rows.append((delta, float(travel_b[j][0]) + shift, float(travel_b[j][1]) + shift))
    return rows


def _vertices(rows: Sequence[Tuple[float, float, float]], lo: float, hi: float) -> List[Tuple[float, float]]:
    """The corners (P, r) of {P + r alpha in [L, H] for every row, r in [lo, hi], |P| <= _BIG}."""
    lines = [(1.0, a, v) for a, L, H in rows for v in (L, H)]  # P + r a = v
    lines += [(0.0, 1.0, lo), (0.0, 1.0, hi), (1.0, 0.0, -_BIG), (1.0, 0.0, _BIG)]
    tol = 1e-12

    def inside(P: float, r: float) -> bool:
        return lo - tol <= r <= hi + tol and all(L - tol <= P + r * a <= H + tol for a, L, H in rows) and \
            abs(P) <= _BIG * (1 + 1e-12)

    out = []
    for i in range(len(lines)):
        for k in range(i + 1, len(lines)):
            (p1, r1, v1), (p2, r2, v2) = lines[i], lines[k]
            det = p1 * r2 - p2 * r1
            if det == 0:
                continue
            P, r = (v1 * r2 - v2 * r1) / det, (p1 * v2 - p2 * v1) / det
            if inside(P, r):
                out.append((P, r))
    return out


def travel_windows(extents: Sequence[BlockExtent], start_a: Sequence[float], start_b: Sequence[float],
                   travel_a: Optional[Any], travel_b: Optional[Any],
                   contribution: Optional[Sequence[float]] = None) -> List[List[Tuple[float, float]]]:
    """For each motion block k (in program order) and axis j, the interval of robot A's position
    at the block's start from which blocks k, k + 1, ... can all be planned within both robots'
    travel (``((xmin, xmax), (ymin, ymax))`` or None) with robot A's share of each axis within
    ``contribution`` (None: [0, 1]) fixed per block, on the programmed path; one more entry (the
    whole line) after the last. Raises NoSolutionError, naming the axis and the first block that no
    split gets through, where robot A's start lies outside the first block's interval."""
    lo, hi = (0.0, 1.0) if contribution is None else (float(c) for c in contribution)
    n = len(extents)
    out: List[List[Tuple[float, float]]] = [[(-math.inf, math.inf)] * 2 for _ in range(n + 1)]
    if not n:
        return out
    d = np.asarray(start_a, dtype=float) - np.asarray(start_b, dtype=float) - extents[0].start
    for j in range(2):
        for k in range(n - 1, -1, -1):
            ext = extents[k]
            rows = _rows(ext, j, travel_a, travel_b, float(d[j]))
            g_lo, g_hi = out[k + 1][j]
            if math.isfinite(g_lo) or math.isfinite(g_hi):
                rows.append((float(ext.delta[j]), max(g_lo, -_BIG), min(g_hi, _BIG)))
            corners = _vertices(rows, lo, hi)
            out[k][j] = (min(P for P, _ in corners), max(P for P, _ in corners)) if corners else (math.inf, -math.inf)
        p0 = float(start_a[j])
        w_lo, w_hi = out[0][j]
        if not w_lo - 1e-12 <= p0 <= w_hi + 1e-12:
            raise NoSolutionError(_travel_refusal(extents, start_a, j, travel_a, travel_b, float(d[j]), lo, hi))
    return out


def _travel_refusal(extents: Sequence[BlockExtent], start_a: Sequence[float], j: int, travel_a: Optional[Any],
                    travel_b: Optional[Any], d_j: float, lo: float, hi: float) -> str:
    """The reason no split gets through: the first block k after which no position is reachable
    from robot A's start within the travel (the forward pass), on axis j."""
    reach = (float(start_a[j]), float(start_a[j]))
    axis = "xy"[j]
    for k, ext in enumerate(extents):
        rows = _rows(ext, j, travel_a, travel_b, d_j) + [(0.0, reach[0], reach[1])]
        corners = _vertices(rows, lo, hi)
        if not corners:
            return (f"no split of robot A's share within [{lo:g}, {hi:g}] keeps both robots within their "
                    f"{axis} travel through motion block {k + 1} (from x = {ext.start[0]:.6g}, y = "
                    f"{ext.start[1]:.6g} m), from robot A's start at {start_a[j]:.6g} m")
        ends = [P + r * float(ext.delta[j]) for P, r in corners]
        reach = (min(ends), max(ends))
    return (f"no split of robot A's share within [{lo:g}, {hi:g}] keeps both robots within their {axis} "
            f"travel over the program")


def shares_within(ext: BlockExtent, j: int, position_a: float, d_j: float, travel_a: Optional[Any],
                  travel_b: Optional[Any], window: Tuple[float, float],
                  contribution: Optional[Sequence[float]] = None) -> Tuple[float, float]:
    """The shares r of axis j that take robot A from ``position_a`` through block ``ext`` within
    both travels and to an end within ``window`` (:func:`travel_windows`' next entry), within
    ``contribution``: an interval (empty: lo > hi)."""
    lo, hi = (0.0, 1.0) if contribution is None else (float(c) for c in contribution)
    rows = _rows(ext, j, travel_a, travel_b, d_j)
    if math.isfinite(window[0]) or math.isfinite(window[1]):
        rows.append((float(ext.delta[j]), window[0], window[1]))
    for a, L, H in rows:
        if a == 0.0:
            if not L - 1e-12 <= position_a <= H + 1e-12:
                return (1.0, 0.0)
            continue
        r1, r2 = (L - position_a) / a, (H - position_a) / a
        lo, hi = max(lo, min(r1, r2)), min(hi, max(r1, r2))
    return lo, hi
