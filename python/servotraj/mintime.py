"""Minimum-time cooperative planning for two Cartesian robots along a locus (thesis Ch. 4).

:func:`plan` takes validated settings (:data:`SCHEMA`, what ``servotraj mintime`` reads), builds
the locus and calls :func:`plan_along`, which runs the C++ planner along a given locus. Both
return a :class:`MintimePlan` (a :class:`servotraj.planner.Plan`) with numpy arrays, the
summary that ``servotraj mintime`` writes, and the optimality certificate: ``limit_s`` from the
exact time-optimal reference solver (one robot: the per-axis box ``amax``; two robots: ``2 amax``,
since two robots each limited to ``amax`` give their relative motion at most ``2 amax`` per axis)
and ``optimality_gap = duration / limit - 1``.

Stated tolerances of a plan (checked independently by :mod:`servotraj.verify.mintime`):

* every axis of every robot has second differences within ``amax T^2``, to rounding
  (``ROUNDING_ULPS`` units in the last place of the largest coordinate);
* every sample of the relative motion lies on the locus within ``PATH_TOLERANCE_M``; between
  samples the relative motion follows the chord, whose largest distance from the path is reported
  as ``max_chord_deviation_m`` (the sagitta, about ``(v T)^2 / (8 r)``);
* it starts and ends at rest, and passes every unfilleted corner at rest.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core
from .config import Key, Schema, Settings
from .errors import InputError

__all__ = ["SCHEMA", "MintimePlan", "plan", "plan_along", "limit", "plan_timed", "VARIANTS", "PATH_TOLERANCE_M",
           "ROUNDING_ULPS"]

#: Planner rule sets: the default closes the gap to the limit; "thesis" is steps a-w read literally.
VARIANTS = ("improved", "thesis")
#: Largest distance of a sample of the relative motion from the locus (m).
PATH_TOLERANCE_M = 1e-9
#: Rounding allowance of the acceleration check, in units in the last place of the largest coordinate.
ROUNDING_ULPS = 64

_VARIANT = {"improved": _core.MintimeVariant.Improved, "thesis": _core.MintimeVariant.Thesis}
#: The C++ input's defaults (MintimeInput): the one place that states them; SCHEMA and plan_along read them.
_DEFAULT = _core.MintimeInput()
_DEFAULT_VARIANT = next(name for name, v in _VARIANT.items() if v == _DEFAULT.variant)

#: Every setting of ``servotraj mintime``; the planner's defaults are MintimeInput's. Robot start
#: positions are not given by the thesis: (0.15, 0.30) m is where Fig. 4.7 shows robot A; both end
#: effectors start at the same point, as in 4.1.3.
SCHEMA = Schema({"": [
    Key("locus", "str", "s", help="s, v, circle, rectangle, a .csv polyline or a G-code file", flag="--locus"),
    Key("fillet", "float", 0.0, "m", "corner fillet radius for CSV polylines", nonnegative=True, flag="--fillet"),
    Key("robots", "int", int(_DEFAULT.robots), help="2: cooperative; 1: robot B held still", choices=(1, 2),
        flag="--robots"),
    Key("amax", "float", _DEFAULT.amax_m_s2, "m/s^2", "per-axis acceleration limit of each robot", positive=True,
        flag="--amax"),
    Key("sample_time", "float", _DEFAULT.sample_time_s, "s", "segmentation (sampling) time T", positive=True,
        flag="--sample-time"),
    Key("variant", "str", _DEFAULT_VARIANT, help="improved (default) or thesis (steps a-w literally)",
        choices=VARIANTS, flag="--variant"),
    Key("contribution_min", "float", _DEFAULT.contribution_min,
        help="lower bound of each robot's share of a step (4.15)", minimum=0.0, maximum=0.5),
    Key("contribution_max", "float", _DEFAULT.contribution_max,
        help="upper bound of each robot's share of a step (4.15)", minimum=0.5, maximum=1.0),
    Key("start_a", "vec2", [float(x) for x in _DEFAULT.start_a_m], "m",
        "robot A's end-effector start in the common frame"),
    Key("start_b", "vec2", [float(x) for x in _DEFAULT.start_b_m], "m",
        "robot B's end-effector start in the common frame"),
    Key("step_budget", "int", int(_DEFAULT.step_budget), help="budget of path evaluations before giving up",
        positive=True, flag="--budget"),
    Key("time_budget", "float", _DEFAULT.time_budget_s, "s", "wall time the planner may take before giving up",
        positive=True, flag="--time-budget"),
    Key("braking_guide", "bool", bool(_DEFAULT.braking_guide), help="improved variant: guide steps and fold-backs "
        "by the exact braking curve (same durations, far fewer fold-backs)", flag="--braking-guide"),
    Key("speed_cap", "bool", bool(_DEFAULT.speed_cap), help="improved variant with the braking guide: hold each "
        "step's path speed within the continuous curvature speed limit (no step enters an arc faster than it "
        "allows)", flag="--speed-cap"),
    Key("chord_tolerance", "float", _DEFAULT.chord_tolerance_m, "m", "improved variant with the braking guide: "
        "every step's chord (the motion between two samples) within this distance of the path; 0: unbounded",
        minimum=0.0, flag="--chord-tolerance"),
    Key("plots", "bool", True, help="write the PNG figures", flag="--plots"),
]})



def _positive(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"{name}: must be finite and > 0, got {value!r}")
    return v


def limit(locus: "_core.Locus", amax: float, robots: int) -> float:
    """The time-optimal limit (s): the per-axis box ``amax`` for one robot, ``2 amax`` for two."""
    amax = _positive("amax", amax)
    if robots not in (1, 2):
        raise InputError(f"robots: must be 1 or 2, got {robots!r}")
    return float(_core.time_optimal_limit(locus, amax * robots).limit_s)


@dataclass
class MintimePlan:
    """A sampled minimum-time plan, with its certificate and statistics."""

    t: np.ndarray  #: sample times (s)
    s: np.ndarray  #: arc length of the relative motion at each sample (m)
    robot_a: np.ndarray  #: robot A's end effector, shape (n, 2), common frame (m)
    robot_b: np.ndarray  #: robot B's end effector, shape (n, 2), common frame (m)
    relative: np.ndarray  #: relative motion in the locus frame, shape (n, 2) (m)
    contribution_a: np.ndarray  #: robot A's share of each step (NaN for zero steps)
    duration_s: float  #: plan duration (s)
    planning_time_s: float  #: wall time of the C++ planner (s)
    limit_s: Optional[float]  #: time-optimal limit (s), None when not computed
    robots: int  #: 1 or 2
    amax: float  #: per-axis acceleration limit of each robot (m/s^2)
    sample_time_s: float  #: T (s)
    variant: str  #: "improved" or "thesis"
    contribution_bounds: Tuple[float, float]  #: (4.15) bounds
    stats: Dict[str, int]  #: planner counters (fold_backs, steps, ...)
    speed_cap: bool  #: steps held within the continuous curvature speed limit (improved variant with the guide)
    chord_tolerance_m: Optional[float]  #: bound on every step's chord distance from the path (m); None: unbounded
    locus: "_core.Locus" = field(repr=False)  #: the path planned along
    locus_spec: Optional[Dict[str, Any]] = None  #: how the locus was given (summary.json "locus"), if known
    title: str = ""  #: the figures' title

    #: trajectory.csv keeps every digit: the acceleration check takes second differences of it.
    csv_precision = 17

    @property
    def optimality_gap(self) -> Optional[float]:
        """duration / limit - 1 (negative by up to about one sample: the sampled problem is shorter)."""
        return None if self.limit_s is None else self.duration_s / self.limit_s - 1.0

    def columns(self) -> Dict[str, np.ndarray]:
        """The trajectory.csv columns: t, xa, ya, xb, yb, xc, yc (s, m)."""
        a0, b0 = self.robot_a[0], self.robot_b[0]
        x0 = np.asarray(self.locus.start)
        rel = x0 + (self.robot_a - a0) - (self.robot_b - b0)
        return {"t": self.t, "xa": self.robot_a[:, 0], "ya": self.robot_a[:, 1], "xb": self.robot_b[:, 0],
                "yb": self.robot_b[:, 1], "xc": rel[:, 0], "yc": rel[:, 1]}

    def accelerations(self) -> Dict[str, np.ndarray]:
        """Second differences / T^2 of every axis, the plan padded with rest before and after (m/s^2)."""
        out = {}
        for name, p in (("a", self.robot_a), ("b", self.robot_b)):
            padded = np.vstack([p[:1], p, p[-1:]])
            out[name] = np.diff(padded, n=2, axis=0) / self.sample_time_s ** 2
        return out

    def max_chord_deviation_m(self) -> float:
        """Largest distance from the locus of the midpoint of any step's chord (m)."""
        mid = 0.5 * (self.relative[1:] + self.relative[:-1])
        return float(max((self.locus.distance_to(p) for p in mid), default=0.0))

    def write_plots(self, out_dir: Path) -> List[Path]:
        """The PNG figures (Fig. 4.7-4.14) into ``out_dir``."""
        from .plots_mintime import write_plots

        return write_plots(self, out_dir, self.title)

    def summary(self, locus_spec: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
        """The summary.json content: figures, certificate, statistics and the limits to re-check.
        ``locus_spec`` (default: the one the plan was made with) is recorded as ``locus``."""
        if locus_spec is None:
            locus_spec = self.locus_spec
        acc = self.accelerations()
        finite = self.contribution_a[np.isfinite(self.contribution_a)]
        if self.robots == 1:
            cmin = cmax = 1.0
        else:
            cmin = float(finite.min()) if finite.size else 0.5
            cmax = float(finite.max()) if finite.size else 0.5
        dev = float(max((self.locus.distance_to(p) for p in self.relative), default=0.0))
        out: Dict[str, Any] = {
            "planner": "mintime",
            "variant": self.variant,
            "duration_s": self.duration_s,
            "planning_time_s": self.planning_time_s,
            "robots": self.robots,
            "amax": self.amax,
            "sample_time_s": self.sample_time_s,
            "samples": int(self.t.size),
            "path_length_m": float(self.locus.length),
            "max_abs_accel": {r: {"x": float(np.abs(acc[r][:, 0]).max()), "y": float(np.abs(acc[r][:, 1]).max())}
                              for r in ("a", "b")},
            "contribution_min": cmin,
            "contribution_max": cmax,
            "max_path_deviation_m": dev,
            "max_chord_deviation_m": self.max_chord_deviation_m(),
            "fold_backs": int(self.stats["fold_backs"]),
            "speed_cap": self.speed_cap,
            "chord_tolerance_m": self.chord_tolerance_m,
            "limit_s": self.limit_s,
            "optimality_gap": self.optimality_gap,
            "stats": dict(self.stats),
            "limits": {
                "amax": self.amax,
                "sample_time_s": self.sample_time_s,
                "robots": self.robots,
                "contribution_min": self.contribution_bounds[0] if self.robots == 2 else None,
                "contribution_max": self.contribution_bounds[1] if self.robots == 2 else None,
                "path_tolerance_m": PATH_TOLERANCE_M,
                "curvature_speed_cap": self.speed_cap,
                "chord_tolerance_m": self.chord_tolerance_m,
                "rounding_ulps": ROUNDING_ULPS,
            },
        }
        if locus_spec is not None:
            out["locus"] = dict(locus_spec)
        return out


def plan(settings: Optional[Settings] = None) -> MintimePlan:
    """Plan the case of validated ``settings`` (:data:`SCHEMA`; its defaults when None): load the
    locus, then :func:`plan_along`. Raises InputError or NoSolutionError."""
    from .loci import load_locus, locus_spec

    cfg = (settings if settings is not None else SCHEMA.defaults())[""]
    if cfg["contribution_min"] > cfg["contribution_max"]:
        raise InputError("contribution_min: must not exceed contribution_max")
    locus = load_locus(cfg["locus"], cfg["fillet"])
    p = plan_along(locus, amax=cfg["amax"], sample_time=cfg["sample_time"], robots=cfg["robots"],
                   variant=cfg["variant"], contribution=(cfg["contribution_min"], cfg["contribution_max"]),
                   start_a=cfg["start_a"], start_b=cfg["start_b"], step_budget=cfg["step_budget"],
                   braking_guide=cfg["braking_guide"], time_budget=cfg["time_budget"], speed_cap=cfg["speed_cap"],
                   chord_tolerance=cfg["chord_tolerance"])
    p.locus_spec = locus_spec(cfg["locus"], cfg["fillet"])
    p.title = cfg["locus"]
    return p


def plan_along(locus: "_core.Locus", amax: float = _DEFAULT.amax_m_s2, sample_time: float = _DEFAULT.sample_time_s,
               robots: int = int(_DEFAULT.robots), variant: str = _DEFAULT_VARIANT,
               contribution: Sequence[float] = (_DEFAULT.contribution_min, _DEFAULT.contribution_max),
               start_a: Sequence[float] = tuple(float(x) for x in _DEFAULT.start_a_m),
               start_b: Sequence[float] = tuple(float(x) for x in _DEFAULT.start_b_m),
               step_budget: int = int(_DEFAULT.step_budget), certificate: bool = True,
               braking_guide: bool = bool(_DEFAULT.braking_guide), time_budget: float = _DEFAULT.time_budget_s,
               speed_cap: bool = bool(_DEFAULT.speed_cap),
               chord_tolerance: float = _DEFAULT.chord_tolerance_m) -> MintimePlan:
    """Plan the minimum-time rest-to-rest motion along ``locus``.

    ``amax`` is each robot's per-axis acceleration limit (m/s^2), ``sample_time`` the period T (s),
    ``robots`` 2 (cooperative) or 1 (robot B held still), ``variant`` "improved" or "thesis",
    ``contribution`` the (4.15) bounds, ``start_a``/``start_b`` the end effectors' common start
    (m). ``certificate`` also computes the time-optimal limit. ``braking_guide`` (improved variant)
    guides progressive steps and fold-backs by the exact braking curve: same durations, far fewer
    fold-backs. ``speed_cap`` (improved variant, with the guide) also holds each step's path speed
    within the continuous curvature speed limit over the step, so that no step that straddles a
    line-arc joint enters the arc faster than the arc allows. ``chord_tolerance`` (m, improved
    variant with the guide; 0: unbounded) keeps the chord of every step, the motion between two
    samples, within that distance of the path. Raises InputError for bad values
    and NoSolutionError when the step budget or the ``time_budget`` (s of wall time) runs out, saying
    how far it got.
    """
    if variant not in _VARIANT:
        raise InputError(f"variant: must be one of {', '.join(VARIANTS)}, got {variant!r}")
    if robots not in (1, 2):
        raise InputError(f"robots: must be 1 or 2, got {robots!r}")
    inp = _core.MintimeInput()
    inp.amax_m_s2 = _positive("amax", amax)
    inp.sample_time_s = _positive("sample_time", sample_time)
    inp.robots = int(robots)
    inp.variant = _VARIANT[variant]
    inp.contribution_min, inp.contribution_max = (float(c) for c in contribution)
    inp.start_a_m = np.asarray(start_a, dtype=float)
    inp.start_b_m = np.asarray(start_b, dtype=float)
    inp.step_budget = int(step_budget)
    inp.time_budget_s = _positive("time_budget", time_budget)
    inp.braking_guide = bool(braking_guide)
    inp.speed_cap = bool(speed_cap)
    inp.chord_tolerance_m = float(chord_tolerance)
    guided = variant == "improved" and bool(braking_guide)  # the caps need the braking guide
    t0 = time.perf_counter()
    res = _core.plan_mintime(locus, inp)
    planning = time.perf_counter() - t0
    st = res.stats
    stats = {"fold_backs": st.fold_backs, "steps": st.steps, "rollout_steps": st.rollout_steps,
             "max_step_back": st.max_step_back, "total_step_back": st.total_step_back,
             "corner_stops": st.corner_stops}
    lim = limit(locus, amax, robots) if certificate else None
    return MintimePlan(t=np.asarray(res.t_s), s=np.asarray(res.s_m), robot_a=np.asarray(res.robot_a_m),
                       robot_b=np.asarray(res.robot_b_m), relative=np.asarray(res.relative_m),
                       contribution_a=np.asarray(res.contribution_a), duration_s=float(res.duration_s),
                       planning_time_s=planning, limit_s=lim, robots=int(robots), amax=float(amax),
                       sample_time_s=float(sample_time), variant=variant,
                       contribution_bounds=(inp.contribution_min, inp.contribution_max), stats=stats,
                       speed_cap=guided and bool(speed_cap),
                       chord_tolerance_m=inp.chord_tolerance_m if guided and inp.chord_tolerance_m > 0 else None,
                       locus=locus)


def plan_timed(locus: "_core.Locus", amax: float, robots: int, variant: str = "improved",
               sample_time: float = 0.002, repeats: int = 3, braking_guide: bool = True) -> Dict[str, Any]:
    """For benchmarks: the best planning time of ``repeats`` runs, the duration and the gap."""
    best = math.inf
    p = None
    for _ in range(max(1, int(repeats))):
        p = plan_along(locus, amax=amax, sample_time=sample_time, robots=robots, variant=variant,
                       certificate=False, braking_guide=braking_guide)
        best = min(best, p.planning_time_s)
    assert p is not None
    lim = limit(locus, amax, robots)
    return {"variant": variant, "robots": robots, "amax": amax, "sample_time_s": sample_time,
            "planning_time_s": best, "duration_s": p.duration_s, "limit_s": lim,
            "optimality_gap": p.duration_s / lim - 1.0, "fold_backs": p.stats["fold_backs"],
            "steps": p.stats["steps"], "braking_guide": braking_guide}
