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
``split_within_contribution``), the plan of least duration, every candidate planned by the same
planner (``mintime.plan_along`` with a fixed ``split_a``). The search:

* t = 0 is today's proportional split, planned first with the certificate asked for. Where it lands
  within a period of its sampled certificate (a lower bound on every split's plan: the certificate is
  the summed box, which no split beats), nothing is searched.
* Otherwise t = 1/4, 1/2, 3/4, 1, then a golden-section refinement of
  :data:`REFINEMENTS` steps on the quarter either side of the best. Durations come in whole periods,
  so ties keep the smaller t (the split nearer today's).
* A candidate the planner refuses (NoSolutionError: a budget, or a robot leaving its travel where the
  plan checks it) is not taken; where every candidate is refused, today's error is raised. A
  ``time_budget`` (s) is one for the whole search: once it is used up, the search ends with the
  plans it has.

The plan returned carries the t = 0 plan's certificate (the same bound for every split). Equal
robots, robots whose two ratios agree on both axes (after the clamp), and one robot plan once, as
before, with the core's own split, to the last bit. Inside a block the split stays fixed.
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

__all__ = ["SplitSearch", "REFINEMENTS", "COARSE_T", "ratios", "searched", "split_at", "plan_split",
           "within_travel"]

#: The coarse candidates of t after t = 0 (today's split).
COARSE_T = (0.25, 0.5, 0.75, 1.0)
#: Golden-section steps on the quarter either side of the best coarse t (the bracket ends 0.5 * 0.618^4
#: = 0.073 wide).
REFINEMENTS = 4
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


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


def searched(robots: int, robot_a: Any, robot_b: Any, contribution: Optional[Sequence[float]] = None) -> bool:
    """Whether :func:`plan_split` searches: two robots with per-robot limits whose acceleration and
    speed ratios differ on an axis (after the clamp into ``contribution``, when given)."""
    if robots != 2 or robot_a is None or robot_b is None:
        return False
    ra, rv = ratios(robot_a, robot_b, contribution)
    return bool(np.any(ra != rv))


def split_at(t: float, ra: np.ndarray, rv: np.ndarray) -> np.ndarray:
    """Robot A's share per axis at t in [0, 1]: ra at 0, rv at 1."""
    return np.where(ra == rv, ra, ra + t * (rv - ra))


@dataclass
class SplitSearch:
    """What :func:`plan_split` planned."""

    plan: Any  #: the chosen plan (a MintimePlan), with the certificate of today's split's plan
    t: float  #: where on [0, 1] between the acceleration ratio (0) and the speed ratio (1) it lies
    #: every plan made (the chosen one first, then by duration), with its t; only with ``keep``
    alternatives: List[Tuple[float, Any]] = field(default_factory=list)
    evaluations: int = 0  #: plans made
    baseline_s: float = math.inf  #: today's split's duration (s; inf: refused)


def plan_split(plan: Callable[..., Any], locus: "_core.Locus", *, robot_a: Any, robot_b: Any, robots: int = 2,
               contribution: Sequence[float] = (0.35, 0.65), split_within_contribution: bool = False,
               certificate: bool = True, keep: bool = False, **kwargs: Any) -> SplitSearch:
    """Plan along ``locus`` with ``plan`` (``mintime.plan_along``'s signature; every argument but
    the split passed on as given) at the split this module's docstring decides. ``keep`` also
    returns every plan made (for a caller that checks the travel later, from start positions it
    knows only then: :func:`within_travel`). Raises what today's split's plan raises where every
    candidate is refused."""
    base = dict(kwargs, robot_a=robot_a, robot_b=robot_b, robots=robots, contribution=contribution,
                split_within_contribution=split_within_contribution)
    if not searched(robots, robot_a, robot_b, contribution if split_within_contribution else None):
        return SplitSearch(plan(locus, certificate=certificate, split_a="proportional", **base), 0.0, evaluations=1)
    ra, rv = ratios(robot_a, robot_b, contribution if split_within_contribution else None)
    tried: Dict[float, Tuple[float, Any]] = {}
    error: Optional[NoSolutionError] = None
    # One wall-time budget for the whole search: a candidate gets what is left of it, and once it is
    # used up the search ends with the plans it has (today's split's gets the whole budget).
    budget = base.pop("time_budget", None)
    deadline = None if budget is None else time.perf_counter() + float(budget)

    calls = 0

    def run(t: float, with_certificate: bool) -> float:
        nonlocal error, calls
        if t in tried:
            return tried[t][0]
        split = "proportional" if t == 0.0 else split_at(t, ra, rv)
        left = {} if deadline is None else {"time_budget": budget if t == 0.0 else deadline - time.perf_counter()}
        if left and left["time_budget"] <= 0:
            tried[t] = (math.inf, None)
            return math.inf
        calls += 1
        try:
            p = plan(locus, certificate=with_certificate, split_a=split, **base, **left)
        except NoSolutionError as e:
            if t == 0.0:
                error = e
            tried[t] = (math.inf, None)
            return math.inf
        tried[t] = (float(p.duration_s), p)
        return float(p.duration_s)

    first = run(0.0, certificate)
    p0 = tried[0.0][1]
    T = float(kwargs.get("sample_time", 0.002))
    bound = None
    if p0 is not None:
        bound = p0.sampled_limit_s if p0.sampled_limit_s is not None else p0.limit_s
    # No split beats the certificate: within a period of it (the sampled clock's rounding) there is
    # nothing to win.
    if bound is not None and first <= bound + T * (1 + 1e-9):
        return SplitSearch(p0, 0.0, [(0.0, p0)] if keep else [], 1, first)
    for t in COARSE_T:
        run(t, False)
    best_t = min(tried, key=lambda t: (tried[t][0], t))
    lo, hi = max(0.0, best_t - 0.25), min(1.0, best_t + 0.25)
    # Golden section on [lo, hi] (ties: the smaller t).
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    f1, f2 = run(x1, False), run(x2, False)
    for _ in range(REFINEMENTS - 1):
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - _GOLDEN * (hi - lo)
            f1 = run(x1, False)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + _GOLDEN * (hi - lo)
            f2 = run(x2, False)
    order = sorted((t for t in tried if tried[t][1] is not None), key=lambda t: (tried[t][0], t))
    if not order:
        assert error is not None
        raise error
    best = order[0]
    chosen = tried[best][1]
    if certificate and p0 is None:  # today's split refused: the certificate from the chosen split
        left = {} if deadline is None else {"time_budget": max(deadline - time.perf_counter(), 1e-3)}
        chosen = plan(locus, certificate=True, split_a=split_at(best, ra, rv), **base, **left)
        tried[best] = (float(chosen.duration_s), chosen)
    elif best != 0.0:
        chosen = _with_certificate(chosen, p0)
        tried[best] = (tried[best][0], chosen)
    spent = sum(p.planning_time_s for _, p in tried.values() if p is not None)
    chosen = dataclasses.replace(chosen, planning_time_s=spent)
    # Every plan kept carries the certificate, which is the same for every split.
    source = p0 if p0 is not None else chosen
    alternatives = [(best, chosen)] + [(t, _with_certificate(tried[t][1], source)) for t in order[1:]] if keep else []
    if keep and p0 is not None and best != 0.0:
        # today's split's plan (with its certificate) stays the last resort: its refusal is today's
        alternatives = [(t, p) for t, p in alternatives if t != 0.0] + [(0.0, p0)]
    return SplitSearch(chosen, best, alternatives, calls + (certificate and p0 is None), first)


def _with_certificate(p: Any, p0: Any) -> Any:
    """``p`` with today's split's certificate (the summed box's bound, the same for every split)."""
    if p0 is None:
        return p
    return dataclasses.replace(p, limit_s=p0.limit_s, sampled_limit_s=p0.sampled_limit_s,
                               jerk_limit_s=p0.jerk_limit_s)


def within_travel(search: SplitSearch, locus: "_core.Locus", samples_input: Callable[..., Any],
                  start_a: Sequence[float], start_b: Sequence[float]) -> Any:
    """The first of ``search``'s plans (best first, today's split last) whose samples from these
    start positions keep both robots within their travel (written and checked by the core); where
    none does, today's split's plan (its write then raises today's error). ``samples_input`` is
    ``mintime.samples_input``."""
    plans = [p for _, p in search.alternatives] or [search.plan]
    if len(plans) == 1:
        return plans[0]
    for p in plans:
        inp = samples_input(p.robots, p.sample_time_s, start_a, start_b, p.robot_a_limits, p.robot_b_limits)
        n = int(np.asarray(p.s).size)
        cols = [np.empty((n, 2)) for _ in range(3)]
        try:
            _core.write_mintime_samples(locus, inp, np.asarray(p.split_a, dtype=float), np.asarray(p.s), *cols)
        except NoSolutionError:
            continue
        return p
    return plans[-1]
