"""Minimum-time cooperative planning for two Cartesian robots along a locus (thesis Ch. 4).

:func:`plan` takes validated settings (:data:`SCHEMA`, what ``servotraj mintime`` reads), builds
the locus and calls :func:`plan_along`, which runs the C++ planner along a given locus. Both
return a :class:`MintimePlan` (a :class:`servotraj.planner.Plan`) with numpy arrays, the
summary that ``servotraj mintime`` writes, and the optimality certificate: ``limit_s``, a lower
bound on the continuous time-optimal limit (along a locus without corners proven on one grid and
within 0.05% of the limit, docs/verify.md; otherwise the refined reference solver) (one robot:
the per-axis box ``amax``; two robots: ``2 amax``,
since two robots each limited to ``amax`` give their relative motion at most ``2 amax`` per axis)
and ``optimality_gap = duration / limit - 1``.

Machine limits (``robot_a``/``robot_b`` as :class:`servotraj.machine.RobotLimits`, and
``segment_max_speed_m_s``, the feed cap of the relative motion along each locus segment):

* The split is a planner decision (:mod:`servotraj.split`; docs/thesis.md, "The two robots' split").
  Robot A takes the share ``r_j`` of axis j of every step of the relative motion and robot B ``1 -
  r_j`` (opposite sign), fixed along the locus. Robot A's second difference on axis j is then
  ``r_j`` times the relative one and robot B's ``1 - r_j`` times it, so the relative motion may
  accelerate at ``min(aA_j / r_j, aB_j / (1 - r_j))`` per axis, which is the sum ``aA_j + aB_j`` at
  the acceleration ratio ``r_j = aA_j / (aA_j + aB_j)``, and move at ``min(vA_j / r_j, vB_j / (1 -
  r_j))``, the sum ``vA_j + vB_j`` at the speed ratio ``vA_j / (vA_j + vB_j)``. Where the two ratios
  agree (equal robots: ``r = 1/2``) that split is planned, once, to the last bit as before. Where
  they differ, no fixed split gives both sums, and :func:`plan_along` (``split_a`` None) plans
  several fixed splits between the two ratios (clamped into the (4.15) bounds with
  ``split_within_contribution``) and returns the fastest plan; ``split_a="proportional"`` plans the
  acceleration ratio alone (the split before the decision), two numbers a given split. A program
  decides it per block (each block starts and ends at rest, so the split may change between blocks
  without any jump). Every robot's per-axis ``vmax`` (first differences) and ``amax`` (second
  differences) hold on its samples, and its travel is checked (NoSolutionError when left; a split
  that leaves it is not taken).
* The certificate ``limit_s`` is the exact time-optimal limit of the relative motion under the
  bounds that the two robots together allow whatever their split: on axis j the relative
  acceleration is ``dA_j'' - dB_j''``, so ``|.| <= aA_j + aB_j``; likewise the relative speed is at
  most ``vA_j + vB_j``; and the relative path speed on segment i at most
  ``segment_max_speed_m_s[i]``. With ``split_within_contribution`` robot A's share r of every step
  lies within the (4.15) bounds, and the box is ``max_r min(xA_j / r, xB_j / (1 - r))`` over them
  (:func:`servotraj.split.pair_limit`; the sum where the robots' ratio lies within the bounds).
  No split, fixed or varying, beats it, so it is a lower bound on
  every plan; a plan under robots whose ``v / a`` differ may stay above it by what a split fixed
  along the locus gives up (it cannot accelerate at the acceleration ratio and cruise at the speed
  ratio). One robot: its own limits.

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
import struct
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from . import split as _split
from .config import Key, Schema, Settings
from .errors import InputError, NoSolutionError
from .interrupt import run_interruptible
from .machine import RobotLimits

__all__ = ["SCHEMA", "MintimePlan", "plan", "plan_along", "limit", "relative_limit", "plan_timed", "VARIANTS",
           "PATH_TOLERANCE_M", "ROUNDING_ULPS"]

#: Planner rule sets: the default closes the gap to the limit; "thesis" is steps a-w read literally.
VARIANTS = ("improved", "thesis")
#: Largest distance of a sample of the relative motion from the locus (m).
PATH_TOLERANCE_M = 1e-9
#: Rounding allowance of the acceleration check, in units in the last place of the largest coordinate.
ROUNDING_ULPS = 64

#: Above this many segments the summary's deviations use the arc lengths (linear) instead of a
#: nearest-point search per sample (samples x segments).
_EXACT_DISTANCE_SEGMENTS = 200

_VARIANT = {"improved": _core.MintimeVariant.Improved, "thesis": _core.MintimeVariant.Thesis}
#: The C++ input's defaults (MintimeInput): the one place that states them; SCHEMA and plan_along read them.
_DEFAULT = _core.MintimeInput()
_DEFAULT_VARIANT = next(name for name, v in _VARIANT.items() if v == _DEFAULT.variant)
#: plan_along's core inputs of scalar limits by their values (read-only once made), at most _INPUTS_KEPT.
_INPUTS: Dict[Any, "_core.MintimeInput"] = {}
_INPUTS_KEPT = 64
_FLOATS = struct.Struct("<12d")

#: Every setting of ``servotraj mintime``; the planner's defaults are MintimeInput's. Robot start
#: positions are not given by the thesis: (0.15, 0.30) m is where Fig. 4.7 shows robot A; both end
#: effectors start at the same point, as in 4.1.3.
SCHEMA = Schema({"": [
    Key("locus", "str", "s", help="s, v, circle, rectangle, a .csv polyline or a G-code file (a G-code file is "
        "planned whole, as `servotraj program` does)", flag="--locus", path=True),
    Key("units", "str", None, help="length unit of a CSV locus: m, mm or in (unset: m, refusing one over 5 m)",
        choices=("m", "mm", "in"), flag="--units"),
    Key("format", "str", "auto", help="reader of the locus file: auto (by suffix), gcode or csv",
        choices=("auto", "gcode", "csv"), flag="--format"),
    Key("corner_tolerance", "float", 1e-5, "m", "G-code programs: corners blended within this distance of the "
        "programmed path (G64 P / G61 override it); 0: exact stop at every corner. With a jerk limit: every "
        "curvature jump smoothed by clothoids within it; 0: exact stop at every curvature jump", nonnegative=True,
        flag="--corner-tolerance"),
    Key("fillet", "float", 0.0, "m", "corner fillet radius for CSV polylines", nonnegative=True, flag="--fillet"),
    Key("robots", "int", int(_DEFAULT.robots), help="2: cooperative; 1: robot B held still", choices=(1, 2),
        flag="--robots"),
    Key("amax", "float", _DEFAULT.amax_m_s2, "m/s^2", "per-axis acceleration limit of each robot", positive=True,
        flag="--amax"),
    Key("vmax", "float", None, "m/s", "per-axis velocity limit of each robot (unset: none along a locus or CSV; "
        "a G-code program: 0.5)", positive=True, flag="--vmax"),
    Key("jerk", "float", _DEFAULT.jerk_m_s3, "m/s^3", "per-axis jerk limit of each robot (both robots, unless "
        "[robot_a]/[robot_b] jerk); 0: none. Set: curvature jumps become clothoids within corner_tolerance "
        "(0: exact stops), docs/jerk.md",
        nonnegative=True, flag="--jerk"),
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
], "robot_a": [Key("jerk", "vec2", None, "m/s^3", "robot A's jerk limits [jx, jy] (overrides jerk)", positive=True)],
   "robot_b": [Key("jerk", "vec2", None, "m/s^3", "robot B's jerk limits [jx, jy] (overrides jerk)", positive=True)],
   "z": [Key("vmax", "float", 0.1, "m/s", "G-code programs: Z velocity limit", positive=True),
         Key("amax", "float", 1.0, "m/s^2", "G-code programs: Z acceleration limit", positive=True)]})



def _positive(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"{name}: must be finite and > 0, got {value!r}")
    return v


def _nonnegative(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number, got {value!r}") from None
    if not (math.isfinite(v) and v >= 0):
        raise InputError(f"{name}: must be finite and >= 0 (0 for none), got {value!r}")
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
    contribution_a: np.ndarray  #: robot A's signed share dA_j / dC_j per step and axis, (n - 1, 2) (NaN: no motion)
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
    robot_a_limits: Optional[RobotLimits] = None  #: robot A's per-axis limits, when given
    robot_b_limits: Optional[RobotLimits] = None  #: robot B's per-axis limits, when given
    split_a: Tuple[float, float] = (0.5, 0.5)  #: robot A's share of each axis of the relative motion
    relative_amax_m_s2: Tuple[float, float] = (0.0, 0.0)  #: relative acceleration limit per axis planned with
    segment_max_speed_m_s: Optional[List[float]] = None  #: feed cap of the relative motion per segment (m/s)
    contribution_applied: bool = True  #: the (4.15) bounds hold (False: per-robot limits split freely)
    jerk: float = 0.0  #: per-axis jerk limit of each robot (m/s^3); 0: none (or per robot, see the limits)
    relative_jerk_m_s3: Optional[Tuple[float, float]] = None  #: relative jerk limit per axis; None: no jerk limit
    jerk_limit_s: Optional[float] = None  #: jerk-limited plans: the tighter lower bound (docs/jerk.md)
    curvature_tolerance_m: float = 0.0  #: jerk-limited plans: curvature jumps smoothed within it (m); 0: exact stops
    #: the certificate for the sampled plan (s), a lower bound on duration_s below limit_s by up to about
    #: a period per dip of the speed profile (docs/verify.md); None when not computed or jerk-limited
    sampled_limit_s: Optional[float] = None

    #: trajectory.csv keeps every digit: the acceleration check takes second differences of it.
    csv_precision = 17

    @property
    def optimality_gap(self) -> Optional[float]:
        """duration / limit - 1 (negative by up to about one sample: the sampled problem is shorter);
        against ``jerk_limit_s`` for a jerk-limited plan."""
        if self.relative_jerk_m_s3 is not None:
            return None if self.jerk_limit_s is None else self.duration_s / self.jerk_limit_s - 1.0
        return None if self.limit_s is None else self.duration_s / self.limit_s - 1.0

    def jerks(self) -> Dict[str, np.ndarray]:
        """Third differences / T^3 of every axis, the plan padded with two rest samples before and
        after (at rest with zero acceleration) (m/s^3)."""
        out = {}
        for name, p in (("a", self.robot_a), ("b", self.robot_b)):
            padded = np.vstack([p[:1], p[:1], p, p[-1:], p[-1:]])
            out[name] = np.diff(padded, n=3, axis=0) / self.sample_time_s ** 3
        return out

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
        """Largest distance from the locus of the midpoint of any step's chord (m). On a locus of
        more than ``_EXACT_DISTANCE_SEGMENTS`` segments (a CAM program), the distance to the path's
        point at the step's middle arc length instead: an upper bound (exact within one arc), and
        linear in the samples where the nearest-point search is not."""
        mid = 0.5 * (self.relative[1:] + self.relative[:-1])
        if self.locus.segment_count > _EXACT_DISTANCE_SEGMENTS:
            s_mid = 0.5 * (self.s[1:] + self.s[:-1])
            return float(np.max(np.linalg.norm(mid - self.locus.positions(s_mid), axis=1), initial=0.0))
        return float(max((self.locus.distance_to(p) for p in mid), default=0.0))

    def max_path_deviation_m(self) -> float:
        """Largest distance of a sample of the relative motion from the locus (m); on a long locus
        (see max_chord_deviation_m) the distance to the path's point at the sample's arc length."""
        if self.locus.segment_count > _EXACT_DISTANCE_SEGMENTS:
            return float(np.max(np.linalg.norm(self.relative - self.locus.positions(self.s), axis=1), initial=0.0))
        return float(max((self.locus.distance_to(p) for p in self.relative), default=0.0))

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
        dev = self.max_path_deviation_m()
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
            "sampled_limit_s": self.sampled_limit_s,
            "optimality_gap": self.optimality_gap,
            "stats": dict(self.stats),
            "limits": {
                "amax": self.amax,
                "sample_time_s": self.sample_time_s,
                "robots": self.robots,
                "contribution_min": self.contribution_bounds[0] if self.robots == 2 and self.contribution_applied
                else None,
                "contribution_max": self.contribution_bounds[1] if self.robots == 2 and self.contribution_applied
                else None,
                "path_tolerance_m": PATH_TOLERANCE_M,
                "curvature_speed_cap": self.speed_cap,
                "chord_tolerance_m": self.chord_tolerance_m,
                "rounding_ulps": ROUNDING_ULPS,
            },
        }
        if self.robot_a_limits is not None:
            lim = out["limits"]
            lim["robot_a"] = self.robot_a_limits.summary()
            lim["robot_b"] = self.robot_b_limits.summary() if self.robot_b_limits is not None else None
            lim["split_a"] = [float(r) for r in self.split_a]
            lim["relative_amax_m_s2"] = [float(a) for a in self.relative_amax_m_s2]
        if self.relative_jerk_m_s3 is not None:
            jerk = self.jerks()
            out["jerk_limit_s"] = self.jerk_limit_s
            out["max_abs_jerk"] = {r: {"x": float(np.abs(jerk[r][:, 0]).max()), "y": float(np.abs(jerk[r][:, 1]).max())}
                                   for r in ("a", "b")}
            out["limits"]["jerk"] = self.jerk if self.jerk > 0 else None
            out["limits"]["relative_jerk_m_s3"] = [float(j) for j in self.relative_jerk_m_s3]
            # The smoothed path lies within this of the locus: verify checks the samples against it.
            out["limits"]["curvature_tolerance_m"] = self.curvature_tolerance_m
        if self.segment_max_speed_m_s is not None:
            out["limits"]["segment_max_speed_m_s"] = [None if math.isinf(v) else float(v)
                                                     for v in self.segment_max_speed_m_s]
        if locus_spec is not None:
            out["locus"] = dict(locus_spec)
        return out


#: Most samples a plan's settings may imply (checked before planning: memory and time guard).
MAX_SAMPLES = 2_000_000


#: The sample-count guard refines the limit only when one coarse solve puts the samples above this
#: share of :data:`MAX_SAMPLES`: the coarse time is within a few 1e-3 of the limit on any locus its
#: grid resolves (two intervals per segment at least), so far from the bound it cannot decide wrongly.
_GUARD_COARSE_SHARE = 0.5
#: Intervals of the guard's coarse solve over the locus length (the braking guide's grid).
_GUARD_COARSE_INTERVALS = 2000


def implied_samples(locus: "_core.Locus", cfg: Mapping[str, Any], exact: bool = True) -> float:
    """A lower bound on the number of samples the settings imply: the time-optimal limit over T, and,
    with a chord tolerance, every arc's length over the longest chord it allows, sqrt(8 r tol).
    ``exact=False`` takes the time of one coarse solve (L / 2000) instead of the refined limit: an
    estimate, a few 1e-3 above it, for deciding far from a bound."""
    T = float(cfg["sample_time"])
    if exact:
        n = limit(locus, cfg["amax"], cfg["robots"]) / T
    else:
        box = _positive("amax", cfg["amax"]) * int(cfg["robots"])
        n = float(_core.solve_time_optimal(locus, box, locus.length / _GUARD_COARSE_INTERVALS).duration_s) / T
    return n + _chord_samples(locus, cfg)


#: Loci of at most this many segments first try the guard's closed-form upper bound (one pass over
#: the segments); longer ones go straight to the coarse solve.
_GUARD_BOUND_SEGMENTS = 256


def feasible_time_s(locus: "_core.Locus", box_m_s2: float) -> float:
    """An upper bound on the time-optimal limit (s) in the per-axis box ``box_m_s2``, in closed form:
    the time of a plan that is feasible by construction. It stops at every segment joint and runs each
    segment as a rest-to-rest trapezoid with path acceleration ``a = box / sqrt(2)``, capped on an arc
    of radius r (a clothoid: its tightest radius) at ``v = sqrt(r a)``. Its tangential and centripetal
    accelerations are then each within ``a``, so the acceleration vector is within ``box`` in length
    and every axis within the box. The optimum is no slower than any feasible plan."""
    # In the core (a few operations per segment, the same doubles as this formula in Python): it is
    # read on every plan_along call (_short_plan), where a Python loop over the segments cost 10-20 us.
    return _core.feasible_time_s(locus, float(box_m_s2))


def _chord_samples(locus: "_core.Locus", cfg: Mapping[str, Any]) -> float:
    """Samples the chord tolerance alone implies: every arc's length over the longest chord it allows."""
    tol = float(cfg["chord_tolerance"])
    if tol > 0 and cfg["variant"] == "improved" and cfg["braking_guide"]:
        # In the core: the same sum in the same order, without a Python loop over copied segments
        # (3-15 us on the thesis's loci, read twice per mintime.plan: the guard and _short_plan).
        return float(_core.chord_samples(locus, tol))
    return 0.0


def check_sample_count(locus: "_core.Locus", cfg: Mapping[str, Any]) -> None:
    """InputError naming the settings when they imply more than :data:`MAX_SAMPLES` samples."""
    # Far below the bound a closed-form upper bound on the limit decides (no solve): the samples
    # then are below it too, as the coarse solve or the refined limit would have found.
    if locus.segment_count <= _GUARD_BOUND_SEGMENTS:
        box = _positive("amax", cfg["amax"]) * int(cfg["robots"])
        upper = feasible_time_s(locus, box) / float(cfg["sample_time"]) + _chord_samples(locus, cfg)
        if upper <= _GUARD_COARSE_SHARE * MAX_SAMPLES:
            return
    # The refined limit (the certificate's own problem, several finer grids) only near the bound.
    n = implied_samples(locus, cfg, exact=False)
    if not n <= _GUARD_COARSE_SHARE * MAX_SAMPLES:
        n = implied_samples(locus, cfg)
    if not n <= MAX_SAMPLES:
        raise InputError(f"sample_time {cfg['sample_time']:g} s with chord_tolerance {cfg['chord_tolerance']:g} m "
                         f"imply at least {n:.3g} samples, more than {MAX_SAMPLES}; use a longer sample time or a "
                         f"larger chord tolerance")


def plan(settings: Optional[Settings] = None) -> MintimePlan:
    """Plan the case of validated ``settings`` (:data:`SCHEMA`; its defaults when None): load the
    locus, then :func:`plan_along` (of a G-code file, its first contour: ``servotraj mintime`` hands
    G-code files to :func:`servotraj.program.plan`, which plans them whole). Raises InputError or
    NoSolutionError."""
    from .loci import load_locus, locus_spec

    settings = settings if settings is not None else SCHEMA.defaults()
    cfg = settings[""]
    if cfg["contribution_min"] > cfg["contribution_max"]:
        raise InputError("contribution_min: must not exceed contribution_max")
    locus = load_locus(cfg["locus"], cfg["fillet"], units=cfg["units"], fmt=cfg.get("format", "auto"))
    check_sample_count(locus, cfg)
    # --vmax (both axes of both robots, as --amax) and [robot_a]/[robot_b] jerk take the per-robot path.
    robots = _robot_limits(settings, cfg["amax"], cfg.get("vmax"))
    p = plan_along(locus, amax=cfg["amax"], sample_time=cfg["sample_time"], robots=cfg["robots"],
                   variant=cfg["variant"], contribution=(cfg["contribution_min"], cfg["contribution_max"]),
                   start_a=cfg["start_a"], start_b=cfg["start_b"], step_budget=cfg["step_budget"],
                   braking_guide=cfg["braking_guide"], time_budget=cfg["time_budget"], speed_cap=cfg["speed_cap"],
                   chord_tolerance=cfg["chord_tolerance"], jerk=cfg["jerk"], **robots,
                   curvature_tolerance=cfg["corner_tolerance"] if _jerk_limited(cfg, robots) else 0.0)
    if p.planning_time_s > cfg["time_budget"]:
        raise NoSolutionError(f"the planner took {p.planning_time_s:.3g} s, more than time_budget "
                              f"(--time-budget) {cfg['time_budget']:g} s")
    p.locus_spec = locus_spec(cfg["locus"], cfg["fillet"], cfg["units"], cfg.get("format", "auto"))
    p.title = cfg["locus"]
    return p


def _jerk_limited(cfg: Mapping[str, Any], robots: Mapping[str, RobotLimits]) -> bool:
    return cfg["jerk"] > 0 or any(math.isfinite(j) for r in robots.values() for j in r.jerk_m_s3)


def _robot_limits(settings: Settings, amax: float, vmax: Optional[float]) -> Dict[str, RobotLimits]:
    """robot_a/robot_b for plan_along when --vmax or a [robot_a]/[robot_b] jerk is given (a robot
    without its own jerk takes the scalar one, or none), else nothing: the scalar limits."""
    cfg = settings[""]
    given = {r: settings.get(r, {}).get("jerk") for r in ("robot_a", "robot_b")}
    if vmax is None and all(v is None for v in given.values()):
        return {}
    scalar = float(cfg["jerk"]) if cfg["jerk"] > 0 else math.inf
    speed = (float(vmax),) * 2 if vmax is not None else (math.inf, math.inf)
    return {r: RobotLimits((amax, amax), speed, jerk_m_s3=tuple(v) if v is not None else (scalar, scalar))
            for r, v in given.items()}


def samples_input(robots: int, sample_time: float, start_a: Sequence[float], start_b: Sequence[float],
                  robot_a: Optional[RobotLimits] = None, robot_b: Optional[RobotLimits] = None,
                  into: Optional["_core.MintimeInput"] = None) -> "_core.MintimeInput":
    """The robots' part of a core input (``into``, else a fresh one; returned): their number, the
    period T (s), the end effectors' starts (m) and, with ``robot_a`` and ``robot_b`` (both or
    neither), their per-axis limits and travel. plan_along builds on it; it is all that
    ``_core.write_mintime_samples`` reads (it checks the travel where the limits are given)."""
    inp = _core.MintimeInput() if into is None else into
    inp.sample_time_s = float(sample_time)
    inp.robots = int(robots)
    inp.start_a_m = np.asarray(start_a, dtype=float)
    inp.start_b_m = np.asarray(start_b, dtype=float)
    if (robot_a is None) != (robot_b is None):
        raise ValueError("samples_input: robot_a and robot_b go together")
    if robot_a is not None and robot_b is not None:
        inp.per_robot_limits = True
        inp.robot_a = robot_a.to_core()
        inp.robot_b = robot_b.to_core()
    return inp


def plan_along(locus: "_core.Locus", amax: float = _DEFAULT.amax_m_s2, sample_time: float = _DEFAULT.sample_time_s,
               robots: int = int(_DEFAULT.robots), variant: str = _DEFAULT_VARIANT,
               contribution: Sequence[float] = (_DEFAULT.contribution_min, _DEFAULT.contribution_max),
               start_a: Sequence[float] = tuple(float(x) for x in _DEFAULT.start_a_m),
               start_b: Sequence[float] = tuple(float(x) for x in _DEFAULT.start_b_m),
               step_budget: int = int(_DEFAULT.step_budget), certificate: bool = True,
               braking_guide: bool = bool(_DEFAULT.braking_guide), time_budget: float = _DEFAULT.time_budget_s,
               speed_cap: bool = bool(_DEFAULT.speed_cap),
               chord_tolerance: float = _DEFAULT.chord_tolerance_m, robot_a: Optional[RobotLimits] = None,
               robot_b: Optional[RobotLimits] = None, segment_max_speed_m_s: Optional[Sequence[float]] = None,
               split_within_contribution: bool = False, jerk: float = 0.0,
               curvature_tolerance: float = 0.0, certificate_beside_plan: bool = True,
               sample_columns: bool = True, split_a: Union[None, str, Sequence[float]] = None) -> MintimePlan:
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
    samples, within that distance of the path.

    ``robot_a``/``robot_b`` (:class:`servotraj.machine.RobotLimits`; one given, the other defaults
    to the scalar ``amax``) replace ``amax`` per robot and per axis, with speed limits and travel;
    the robots may differ (improved variant). ``segment_max_speed_m_s[i]`` caps the speed of the
    relative motion along locus segment i (m/s, inf: none), e.g. a feed F. With
    ``split_within_contribution`` the planner's split stays within the ``contribution`` bounds
    (4.15). ``jerk`` (m/s^3, 0: none) is each robot's per-axis jerk limit (or ``RobotLimits.jerk_m_s3``):
    the jerk-limited planner then plans (third differences within jerk T^3, exact stops at every
    curvature jump, certificate ``jerk_limit_s``; docs/jerk.md). ``curvature_tolerance`` (m, jerk-limited
    plans): 0 stops at every curvature jump; above 0 the plan follows the locus with every jump replaced
    by clothoids within that distance (the samples then lie within it of ``locus``).
    ``certificate_beside_plan`` (default) computes a certificate that comes from the braking guide (a
    locus without corners) in a second thread while the planner steps: the same numbers, sooner on a
    machine of two or more hardware threads; False: one thread.
    ``sample_columns=False`` (improved variant, not jerk-limited; else ignored) leaves ``t``,
    ``robot_a``, ``robot_b``, ``relative`` and ``contribution_a`` empty and the travel unchecked: the
    caller writes the samples from ``s`` with ``_core.write_mintime_samples`` (a whole program's
    blocks into one buffer), which checks the travel.
    ``split_a`` (improved variant, two robots): None (default), the planner decides it
    (:func:`servotraj.split.plan_split`: robots whose acceleration and speed ratios differ are
    planned at several fixed splits between the two, and the fastest plan is returned; otherwise the
    proportional split, planned once; a locus of one line, with ``sample_columns``, may take its
    split per step, :func:`servotraj.split.step_split_plan`, where that is shorter); "proportional":
    robot A's share of each axis is
    ``aA_j / (aA_j + aB_j)`` (clamped into the (4.15) bounds with ``split_within_contribution``),
    the split before the decision; two numbers in [0, 1]: that share of x and y, fixed (not clamped).
    See the module docstring for the split and the certificate. Raises InputError for bad
    values and NoSolutionError when the step budget or the ``time_budget`` (s of wall time) runs out,
    saying how far it got, or a robot leaves its travel.
    """
    if variant not in _VARIANT:
        raise InputError(f"variant: must be one of {', '.join(VARIANTS)}, got {variant!r}")
    if robots not in (1, 2):
        raise InputError(f"robots: must be 1 or 2, got {robots!r}")
    if split_a is None and (robot_a is not None or robot_b is not None) and variant == "improved":
        args = dict(locals())  # the parameters, as given
        pair = _robot("robot_a", robot_a, _positive("amax", amax)), _robot("robot_b", robot_b, float(amax))
        if _split.searched(int(robots), *pair, contribution if split_within_contribution else None):
            del args["locus"], args["split_a"]
            args["robot_a"], args["robot_b"] = pair
            # One straight line may take its split per step, as a program's straight block does (its
            # samples are written with the plan: not where the caller writes them from s).
            per_step = bool(sample_columns) and int(locus.segment_count) == 1 and \
                locus.segments[0].kind == _core.SegmentKind.Line
            return _split.plan_split(plan_along, locus, per_step=per_step, **args).plan
    amax_f = _positive("amax", amax)
    jerk_f = _nonnegative("jerk", jerk)
    curvature_f = _nonnegative("curvature_tolerance", curvature_tolerance)
    period = _positive("sample_time", sample_time)
    c_min, c_max = (float(c) for c in contribution)
    budget = int(step_budget)
    time_budget_f = _positive("time_budget", time_budget)
    chord_f = float(chord_tolerance)
    guided = variant == "improved" and bool(braking_guide)  # the caps need the braking guide
    per_robot = robot_a is not None or robot_b is not None
    if per_robot:
        robot_a = _robot("robot_a", robot_a, amax_f)
        robot_b = _robot("robot_b", robot_b, amax_f)
    fixed_split = split_a is not None and not (isinstance(split_a, str) and split_a == "proportional")
    # Scalar limits (nearly every call: the CLI's, a program's blocks, the benchmarks) reuse the core input
    # made before for the same values, which the core only reads: some 25 attribute sets less (20 us a call).
    key = None
    if not per_robot and segment_max_speed_m_s is None and not fixed_split:
        try:
            sa, sb = [float(x) for x in start_a], [float(x) for x in start_b]
        except (TypeError, ValueError):  # refused below, as before
            sa = sb = []
        if len(sa) == 2 and len(sb) == 2:
            # The floats by their bits: 0.0 and -0.0 make other keys.
            key = (_FLOATS.pack(amax_f, jerk_f, curvature_f, period, c_min, c_max, time_budget_f, chord_f, *sa, *sb),
                   variant, budget, bool(braking_guide), bool(speed_cap), int(robots), bool(split_within_contribution),
                   bool(certificate), bool(certificate_beside_plan), bool(sample_columns))
    inp = _INPUTS.get(key) if key is not None else None
    caps: Optional[List[float]] = None
    if inp is None:
        inp = _core.MintimeInput()
        inp.amax_m_s2 = amax_f
        inp.jerk_m_s3 = jerk_f
        inp.jerk_curvature_tolerance_m = curvature_f
        inp.variant = _VARIANT[variant]
        inp.contribution_min, inp.contribution_max = c_min, c_max
        inp.step_budget = budget
        inp.time_budget_s = time_budget_f
        inp.braking_guide = bool(braking_guide)
        inp.speed_cap = bool(speed_cap)
        inp.chord_tolerance_m = chord_f
        samples_input(int(robots), period, start_a, start_b, robot_a if per_robot else None,
                      robot_b if per_robot else None, into=inp)
        inp.contribution_bounds = bool(split_within_contribution)
        if fixed_split:
            inp.split_a = _split_a(split_a)
        if segment_max_speed_m_s is not None:
            caps = _feed_caps(segment_max_speed_m_s, int(locus.segment_count))
            inp.segment_max_speed_m_s = caps
        # The certificate comes with the plan: where the braking guide solved the certificate's very
        # problem, its profile is reused (one more solve on a grid twice as fine).
        inp.certificate = bool(certificate)
        inp.certificate_beside_plan = bool(certificate_beside_plan)
        inp.sample_columns = bool(sample_columns)
        if key is not None:
            if len(_INPUTS) >= _INPUTS_KEPT:
                _INPUTS.clear()
            _INPUTS[key] = inp
    direct = not per_robot and caps is None and jerk_f == 0.0 and \
        _short_plan(locus, amax_f * int(robots), period, chord_f, guided)
    t0 = time.perf_counter()
    # Ctrl-C acts at once, not when the core returns: a long call runs in the worker thread; a short
    # one in this thread, where the core's own poll (every 20 ms) runs the handlers.
    if direct:
        _core.clear_interrupt()  # as run_interruptible does: a flag left by an earlier Ctrl-C is not this call's
        res = _core.plan_mintime(locus, inp)
    else:
        res = run_interruptible(_core.plan_mintime, locus, inp)
    planning = time.perf_counter() - t0
    st = res.stats
    stats = {"fold_backs": st.fold_backs, "steps": st.steps, "rollout_steps": st.rollout_steps, "trials": st.trials,
             "max_step_back": st.max_step_back, "total_step_back": st.total_step_back,
             "corner_stops": st.corner_stops}
    lim = float(res.limit_s) if certificate else None
    # Eigen vectors come as numpy arrays: tolist() gives their Python floats in one call (the float of
    # each numpy scalar, the same values; a generator over the array cost 3-4 us a vector).
    rel_jerk = res.relative_jerk_m_s3.tolist()
    jerk_limited = rel_jerk[0] > 0 or rel_jerk[1] > 0
    return MintimePlan(t=np.asarray(res.t_s), s=np.asarray(res.s_m), robot_a=np.asarray(res.robot_a_m),
                       robot_b=np.asarray(res.robot_b_m), relative=np.asarray(res.relative_m),
                       contribution_a=np.asarray(res.contribution_a), duration_s=float(res.duration_s),
                       planning_time_s=planning, limit_s=lim, robots=int(robots), amax=float(amax),
                       sample_time_s=float(sample_time), variant=variant,
                       contribution_bounds=(c_min, c_max), stats=stats,
                       # A smoothed jerk plan follows clothoids, not the programmed arcs, near each joint:
                       # the arcs' continuous speed limit is not its bound there (its samples' are).
                       speed_cap=guided and bool(speed_cap) and not (jerk_limited and curvature_tolerance > 0),
                       chord_tolerance_m=chord_f if guided and chord_f > 0 else None,
                       locus=locus, robot_a_limits=robot_a if per_robot else None,
                       robot_b_limits=robot_b if per_robot else None,
                       split_a=tuple(res.split_a.tolist()),
                       relative_amax_m_s2=tuple(res.relative_amax_m_s2.tolist()),
                       segment_max_speed_m_s=caps,
                       contribution_applied=not per_robot or bool(split_within_contribution),
                       jerk=jerk_f,
                       relative_jerk_m_s3=tuple(rel_jerk) if jerk_limited else None,
                       jerk_limit_s=float(res.jerk_limit_s) if jerk_limited and certificate else None,
                       curvature_tolerance_m=curvature_f if jerk_limited else 0.0,
                       sampled_limit_s=float(res.sampled_limit_s)
                       if certificate and math.isfinite(res.sampled_limit_s) else None)


#: A plan bounded by at most this many samples (see :func:`_short_plan`) is made in the calling thread:
#: tens of milliseconds of core work at most, so the worker thread's hand-off (two thread wake-ups,
#: 0.01-0.15 ms, as much as a tenth of a millisecond plan) buys no faster Ctrl-C worth having.
DIRECT_CALL_SAMPLES = 20_000
#: _short_plan reads every segment (about 1 us each); above this many it does not try (the worker then),
#: so that the test costs less than the hand-off it saves.
_DIRECT_CALL_SEGMENTS = 16


def _short_plan(locus: "_core.Locus", box_m_s2: float, sample_time_s: float, chord_tolerance_m: float,
                guided: bool) -> bool:
    """Whether the improved planner's plan along ``locus`` (one box for the relative motion, no speed
    limits, feeds or jerk) has at most about :data:`DIRECT_CALL_SAMPLES` samples: the closed-form
    upper bound :func:`feasible_time_s` on its limit over T, plus the samples a chord tolerance adds
    (as the sample-count guard reckons them). Only which thread plans depends on it."""
    if not guided or locus.segment_count > _DIRECT_CALL_SEGMENTS:
        return False
    n = feasible_time_s(locus, box_m_s2) / sample_time_s
    if chord_tolerance_m > 0:
        n += _chord_samples(locus, {"chord_tolerance": chord_tolerance_m, "variant": "improved",
                                    "braking_guide": True})
    return n <= DIRECT_CALL_SAMPLES


def _split_a(split_a: Union[str, Sequence[float]]) -> np.ndarray:
    if isinstance(split_a, str):
        raise InputError(f"split_a: expected 'proportional' or two shares (x, y) in [0, 1], got {split_a!r}")
    try:
        r = np.asarray([float(x) for x in split_a], dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"split_a: expected two shares (x, y) in [0, 1], got {split_a!r}") from None
    if r.shape != (2,) or not np.all((r >= 0) & (r <= 1)):
        raise InputError(f"split_a: expected two shares (x, y) in [0, 1], got {split_a!r}")
    return r


def _robot(name: str, given: Optional[RobotLimits], amax: float) -> RobotLimits:
    if given is None:
        return RobotLimits.scalar(amax)
    if not isinstance(given, RobotLimits):
        raise InputError(f"{name}: expected a servotraj.machine.RobotLimits, got {type(given).__name__}")
    return given


def _feed_caps(caps: Sequence[float], segments: int) -> List[float]:
    try:
        out = [float(v) for v in caps]
    except (TypeError, ValueError):
        raise InputError(f"segment_max_speed_m_s: expected numbers (m/s), got {caps!r}") from None
    if len(out) != segments:
        raise InputError(f"segment_max_speed_m_s: one cap per locus segment needed, got {len(out)} for {segments}")
    bad = next((i for i, v in enumerate(out) if not v > 0), None)
    if bad is not None:
        raise InputError(f"segment_max_speed_m_s[{bad}]: must be > 0 (inf for none), got {out[bad]!r}")
    return out


def relative_limit(locus: "_core.Locus", robot_a: RobotLimits, robot_b: RobotLimits, robots: int,
                   segment_max_speed_m_s: Optional[Sequence[float]] = None) -> float:
    """The time-optimal limit (s) of the relative motion under the bounds the robots together allow:
    per axis the sum of their ``amax`` and of their ``vmax`` (robot A's alone with one robot), and
    the per-segment speed caps (see the module docstring)."""
    lim = _core.PathLimits()
    if robots == 2:
        lim.amax_m_s2 = [a + b for a, b in zip(robot_a.amax_m_s2, robot_b.amax_m_s2)]
        lim.vmax_m_s = [a + b for a, b in zip(robot_a.vmax_m_s, robot_b.vmax_m_s)]
    else:
        lim.amax_m_s2 = list(robot_a.amax_m_s2)
        lim.vmax_m_s = list(robot_a.vmax_m_s)
    if segment_max_speed_m_s is not None:
        lim.segment_max_speed_m_s = [float(v) for v in segment_max_speed_m_s]
    return float(_core.time_optimal_limit(locus, lim).limit_s)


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
