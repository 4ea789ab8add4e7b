"""Two arms on a specified cooperative trajectory (thesis Chapter 3 with Appendix E): the Python API.

:func:`plan` takes validated settings (see :data:`SCHEMA`), plans in the C++ core and returns a
:class:`CoopResult` whose :meth:`~CoopResult.columns`, :meth:`~CoopResult.knot_columns` and
:meth:`~CoopResult.summary` are what ``servotraj coop`` writes.

Assumptions where the thesis is silent (also in configs/coop.toml):
- placement: robot A's base at the origin, robot B (mirrored) at XBO = 0.50 m, both end effectors
  starting together at (0.25, 0.30) m, both elbows with beta > 0 (docs/assumptions.md);
- servo gains Kp = 30 1/s, Kv = 120 1/s (Kv = 4 Kp: critically damped), and the servo saturates at
  each arm's ``joint_accel_limit`` f ("limited torque conditions");
- the single arm of the equal-time comparison is robot A on the same knots and quartic;
- shortlisting (3.16) is off unless ``[search] allowance`` is given; then a candidate stays when each
  joint acceleration of both arms is within |single-robot acceleration at that knot| + allowance.
"""
from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Optional, Union

import numpy as np

from . import _core
from .config import Key, Schema, Settings
from .errors import InputError
from .io import write_csv
from .loci import locus_spec
from .thesis_tables import TABLE_3_2

if TYPE_CHECKING:
    from .coop_mintime import PairPlan

__all__ = ["SCHEMA", "CoopResult", "plan", "arm_params", "resolve_urdf_arms", "TRAJECTORY_HEADER", "KNOTS_HEADER"]

TRAJECTORY_HEADER = ("t", "alpha_a", "beta_a", "alpha_b", "beta_b", "xa", "ya", "xb", "yb", "xc", "yc")
KNOTS_HEADER = ("t", "alpha_a", "beta_a", "alpha_b", "beta_b", "xc_obj", "yc_obj")

_ELBOWS = ("positive", "negative")


#: The C++ input's defaults (CoopPlanInput and its search): the one place that states them.
_DEFAULT = _core.CoopPlanInput()
_SEARCH = _DEFAULT.search


#: The minimum-time planner's joint bounds (its joint speed default: 1 rad/s).
_JOINT = _core.JointLimits()
#: What [cooperative] objective chooses.
OBJECTIVES = ("time-law", "min-time")


def _positive_pair(v) -> Optional[str]:
    return None if all(x > 0 for x in v) else "both bounds must be > 0"


def _robot(arm: "_core.ArmParams", accel_limit_rad_s2: float):
    return [
        Key("links", "floats", [float(arm.l2_m), float(arm.l3_m)], "m", "link lengths l2, l3", length=2,
            check=lambda v: None if all(x > 0 for x in v) else "link lengths must be > 0"),
        Key("base", "vec2", [float(x) for x in arm.base_m], "m", "base (joint 1) in the common frame"),
        Key("mirrored", "bool", bool(arm.mirrored), "", "x axis along the common -X (3.1)"),
        Key("elbow", "str", "positive" if arm.elbow == _core.Elbow.Positive else "negative", "",
            "IK branch: sign of beta", choices=_ELBOWS),
        Key("joint_accel_limit", "float", float(accel_limit_rad_s2), "rad/s^2", "knot-level joint acceleration bound f",
            positive=True),
        Key("urdf", "str", None, "", "a URDF file whose planar two-link chain gives links and mirrored "
            "(its joint axes' sign); leave links at its default then", path=True),
        Key("joint_accel_max", "floats", None, "rad/s^2", "objective min-time: joint acceleration bounds [a1, a2] "
            "true on the samples; unset: 3 x joint_accel_limit", length=2, check=_positive_pair),
        Key("joint_vel_max", "floats", [float(x) for x in _JOINT.vel_max_rad_s], "rad/s",
            "objective min-time: joint speed bounds [v1, v2] true on the samples (the default task needs 0.44)",
            length=2, check=_positive_pair),
    ]


#: Every key of ``servotraj coop``, its unit and default (the defaults are CoopPlanInput's).
SCHEMA = Schema({
    "robot_a": _robot(_SEARCH.robot_a, _SEARCH.accel_limit_a_rad_s2),
    "robot_b": _robot(_SEARCH.robot_b, _SEARCH.accel_limit_b_rad_s2),
    "cooperative": [
        Key("locus", "str", "s", "", "s, v, or a CSV or G-code file", flag="--locus", path=True),
        Key("fillet", "float", 0.0, "m", "corner fillet radius for CSV polylines", nonnegative=True, flag="--fillet"),
        Key("units", "str", None, "", "length unit of a CSV locus: m, mm or in (unset: m, refusing one over 5 m)",
            choices=("m", "mm", "in"), flag="--units"),
        Key("objective", "str", "time-law", "", "time-law: the thesis's fixed time law (Ch. 3); min-time: the "
            "fastest motion, split and time law chosen together, beside each arm's own optimum", choices=OBJECTIVES),
        Key("vmax", "float", _DEFAULT.vmax_m_s, "m/s", "cooperative speed limit (min-time: 0 = no cap)",
            nonnegative=True, flag="--vmax"),
        Key("amax", "float", _DEFAULT.amax_m_s2, "m/s^2", "cooperative acceleration limit", positive=True,
            flag="--amax"),
        Key("start", "vec2", [float(x) for x in _SEARCH.start_m], "m", "common start point of both end effectors"),
        Key("segment_time", "float", _SEARCH.segment_time_s, "s", "segmentation time T", positive=True),
        Key("sample_time", "float", _DEFAULT.sample_time_s, "s", "sampling time Ts", positive=True),
    ],
    "search": [
        Key("grid", "int", int(_SEARCH.grid), "", "values of k1 and k2 on [-1, 1]", minimum=2, maximum=101),
        Key("allowance", "float", None, "rad/s^2", "shortlisting allowance (3.16); unset: no shortlisting",
            nonnegative=True),
        Key("node_budget", "int", int(_SEARCH.node_budget), "", "most nodes generated before giving up",
            positive=True),
        Key("time_budget", "float", _SEARCH.time_budget_s, "s", "most wall time of the search before giving up",
            positive=True),
    ],
    "servo": [
        Key("kp", "float", _DEFAULT.kp_per_s, "1/s", "position loop gain Kp of (3.9) (assumed)", positive=True),
        Key("kv", "float", _DEFAULT.kv_per_s, "1/s", "velocity loop gain Kv of (3.9) (assumed)", positive=True),
    ],
})


def resolve_urdf_arms(settings: Settings) -> Settings:
    """A copy of ``settings`` in which every robot table with a ``urdf`` has its ``links`` and
    ``mirrored`` read from that file (and the path made absolute, so that a plan folder names it
    from anywhere). InputError when the table also changes ``links``, naming the table."""
    s = copy.deepcopy(settings)
    defaults = SCHEMA.defaults()
    for name in ("robot_a", "robot_b"):
        t = s[name]
        if not t.get("urdf"):
            continue
        if list(t["links"]) != list(defaults[name]["links"]):
            raise InputError(f"[{name}] links: set either links or urdf, not both")
        from .urdf import arm_from_urdf

        elbow = _core.Elbow.Positive if t["elbow"] == "positive" else _core.Elbow.Negative
        arm = arm_from_urdf(t["urdf"], t["base"], None, elbow)
        t["links"] = [float(arm.l2_m), float(arm.l3_m)]
        t["mirrored"] = bool(arm.mirrored)
        t["urdf"] = str(Path(t["urdf"]).resolve())
    return s


def arm_params(table: Dict[str, Any]) -> "_core.ArmParams":
    """The ArmParams of a [robot_a] or [robot_b] table (its urdf already resolved)."""
    elbow = _core.Elbow.Positive if table["elbow"] == "positive" else _core.Elbow.Negative
    l2, l3 = table["links"]
    return _core.ArmParams(float(l2), float(l3), np.asarray(table["base"], float), bool(table["mirrored"]), elbow)


@dataclass
class CoopResult:
    """A cooperative plan with its baselines, as returned by :func:`plan` (a :class:`servotraj.planner.Plan`
    whose folder also holds knots.csv)."""

    settings: Settings  #: the validated settings it was planned with
    raw: "_core.CoopPlan"  #: everything the C++ core returned
    planning_time_s: float  #: wall time of the whole call, baselines included (s)
    locus_start: np.ndarray = field(default_factory=lambda: np.zeros(2))  #: locus start (x0, y0) (m)
    stops_m: list = field(default_factory=list)  #: arc lengths of the sharp corners, passed at rest (m)

    def columns(self) -> Dict[str, np.ndarray]:
        """trajectory.csv columns: t, joint angles (3.12 in each arm's frame), end effectors, relative motion."""
        r = self.raw
        q, pa, pb, pc = r.q, r.pa, r.pb, r.pc
        data = [r.t_s, q[:, 0], q[:, 1], q[:, 2], q[:, 3], pa[:, 0], pa[:, 1], pb[:, 0], pb[:, 1], pc[:, 0],
                pc[:, 1]]
        return dict(zip(TRAJECTORY_HEADER, data))

    def knot_columns(self) -> Dict[str, np.ndarray]:
        """knots.csv columns: segment-level joint positions and the objective at each knot."""
        r = self.raw
        ka, kb, obj = r.search.knots_a, r.search.knots_b, r.search.objective
        t = np.arange(len(ka)) * self.settings["cooperative"]["segment_time"]
        return dict(zip(KNOTS_HEADER, [t, ka[:, 0], ka[:, 1], kb[:, 0], kb[:, 1], obj[:, 0], obj[:, 1]]))

    def extra_files(self) -> Dict[str, Callable[[Path], None]]:
        """knots.csv beside trajectory.csv."""
        def knots(path: Path) -> None:
            k = self.knot_columns()
            write_csv(path, KNOTS_HEADER, [k[h] for h in KNOTS_HEADER])

        return {"knots.csv": knots}

    def write_plots(self, out_dir: Path) -> List[Path]:
        """Figs. 3.9-3.15 as PNG files in ``out_dir``."""
        from .plots_coop import write_plots

        return write_plots(out_dir, self)

    def summary(self) -> Dict[str, Any]:
        """summary.json: durations, robots, sampled accelerations, errors, fairness, search statistics, limits.

        Needs a plan made with ``baselines=True`` (the single-arm figures are part of it)."""
        r, s = self.raw, self.settings
        if not r.has_baselines:
            raise ValueError("CoopResult.summary() needs a plan made with baselines=True")
        acc = r.max_joint_accel
        robots = {k: {"links": s[f"robot_{k}"]["links"], "base": s[f"robot_{k}"]["base"],
                      "mirrored": s[f"robot_{k}"]["mirrored"], "elbow": s[f"robot_{k}"]["elbow"],
                      "joint_accel_limit": s[f"robot_{k}"]["joint_accel_limit"],
                      "urdf": s[f"robot_{k}"]["urdf"]} for k in ("a", "b")}
        ma, mb, th, tp = r.mono_a, r.mono_b, r.thesis_a, r.thesis_a_plain
        fa, fb = s["robot_a"]["joint_accel_limit"], s["robot_b"]["joint_accel_limit"]
        mono_knot = min(ma.knot_rule.duration_s, mb.knot_rule.duration_s)
        mono_sampled = min(ma.sampled_rule.duration_s, mb.sampled_rule.duration_s)
        allowance = s["search"]["allowance"]
        return {
            "planner": "coop",
            "duration_s": r.duration_s,
            "time_law_s": r.time_law_s,
            "mono_duration_s": mono_knot,
            "mono_duration_rule": "knot-level f with the same lead-in and quartic (the thesis's discipline)",
            "mono_duration_sampled_rule_s": mono_sampled,
            "planning_time_s": r.planning_time_s,
            "planning_time_note": "search and fine level; total_time_s adds the baselines and simulations",
            "total_time_s": self.planning_time_s,
            "robots": robots,
            "max_joint_accel": {"a": {"alpha": acc[0], "beta": acc[1]}, "b": {"alpha": acc[2], "beta": acc[3]}},
            "max_knot_accel": {"a": list(r.search.max_knot_accel_a), "b": list(r.search.max_knot_accel_b)},
            "max_err_x_m": {"cooperative": r.coop_err_x_m, "single_arm": r.single_err_x_m},
            "max_err_y_m": {"cooperative": r.coop_err_y_m, "single_arm": r.single_err_y_m},
            "max_objective_err_m": r.max_objective_err_m,
            "max_path_distance_m": r.max_path_distance_m,
            "fairness": {"z_rad_s": r.search.fairness_rad_s, "mean_segment_z_rad_s": r.search.mean_segment_z_rad_s,
                         "max_speed_a_rad_s": r.search.max_speed_a_rad_s,
                         "max_speed_b_rad_s": r.search.max_speed_b_rad_s},
            "search": dict(_search_stats(r.search.stats), hold_segments_used=r.search.hold_segments_used,
                           grid=s["search"]["grid"],
                           shortlisting="off" if allowance is None else f"prune, allowance {allowance} rad/s^2"),
            "hold": {"segments": r.search.hold.segments,
                     "duration_s": r.search.hold.segments * s["cooperative"]["segment_time"],
                     "end_speed_a_rad_s": r.search.hold.end_speed_a_rad_s,
                     "end_speed_b_rad_s": r.search.hold.end_speed_b_rad_s,
                     "stop_speed_a_rad_s": r.search.hold.stop_speed_a_rad_s,
                     "stop_speed_b_rad_s": r.search.hold.stop_speed_b_rad_s,
                     "reason": r.search.hold.reason},
            "single_arm": {
                "a": {"knot_rule_s": ma.knot_rule.duration_s, "sampled_rule_s": ma.sampled_rule.duration_s,
                      "knot_rule_max_sampled_accel": list(ma.knot_rule.max_joint_accel),
                      "sampled_rule_max_sampled_accel": list(ma.sampled_rule.max_joint_accel)},
                "b": {"knot_rule_s": mb.knot_rule.duration_s, "sampled_rule_s": mb.sampled_rule.duration_s,
                      "knot_rule_max_sampled_accel": list(mb.knot_rule.max_joint_accel),
                      "sampled_rule_max_sampled_accel": list(mb.sampled_rule.max_joint_accel)},
                "equal_time_max_sampled_accel_a": list(r.single_max_joint_accel),
                "thesis_bisection_a": {"duration_s": th.trajectory.duration_s,
                                       "fraction_above_limit": th.fraction_above,
                                       "max_ratio_to_limit": th.max_ratio, "limit": 3 * fa,
                                       "reading": "bisection on the accelerating side of each step"},
                "thesis_plain_bisection_a": {"duration_s": tp.trajectory.duration_s,
                                             "fraction_above_limit": tp.fraction_above,
                                             "max_ratio_to_limit": tp.max_ratio, "limit": 3 * fa,
                                             "reading": "plain bisection treating the index as increasing"},
            },
            "table_3_2": {
                "thesis": _thesis_table_3_2(),
                "servotraj": {"mono_knot_rule_s": mono_knot, "mono_sampled_rule_s": mono_sampled,
                              "cooperative_s": r.duration_s,
                              "err_x_mm": [1e3 * r.single_err_x_m, 1e3 * r.coop_err_x_m],
                              "err_y_mm": [1e3 * r.single_err_y_m, 1e3 * r.coop_err_y_m]},
            },
            "servo": {"kp": s["servo"]["kp"], "kv": s["servo"]["kv"], "saturation": "joint_accel_limit f of each arm"},
            "cooperative": dict(s["cooperative"]),
            "limits": {
                "joint_accel_a": 3 * fa, "joint_accel_b": 3 * fb,
                "knot_accel_a": fa, "knot_accel_b": fb,
                "links_a": s["robot_a"]["links"], "links_b": s["robot_b"]["links"],
                "base_a": s["robot_a"]["base"], "base_b": s["robot_b"]["base"],
                "mirrored_a": s["robot_a"]["mirrored"], "mirrored_b": s["robot_b"]["mirrored"],
                # Resolved, so that `servotraj verify DIR` finds the file from any working folder.
                "locus": locus_spec(s["cooperative"]["locus"])["locus"], "locus_start": list(self.locus_start),
                "locus_fillet_m": s["cooperative"].get("fillet", 0.0), "locus_units": s["cooperative"].get("units"),
                "stops_m": list(self.stops_m),
                "vmax": s["cooperative"]["vmax"], "amax": s["cooperative"]["amax"],
                "segment_time": s["cooperative"]["segment_time"], "sample_time": s["cooperative"]["sample_time"],
                "objective_tolerance_m": r.objective_tolerance_m, "fk_tolerance_m": 1e-9,
                "objective_knots": r.search.objective.tolist(),
            },
        }


def _thesis_table_3_2() -> Dict[str, Any]:
    """Table 3.2's figures as summary.json records them (s, and mm as printed)."""
    def mm(key: str) -> float:
        return float(TABLE_3_2.row(key).printed.split()[0])

    return {"mono_s": TABLE_3_2.row("mono_duration_s").value, "cooperative_s": TABLE_3_2.row("duration_s").value,
            "err_x_mm": [mm("mono_max_err_x_m"), mm("max_err_x_m")],
            "err_y_mm": [mm("mono_max_err_y_m"), mm("max_err_y_m")]}


#: CoopSearchStats fields, in the order summary.json lists them.
_STATS_FIELDS = ("nodes_generated", "nodes_deleted", "fold_backs", "expansions", "candidates", "shortlisted_out",
                 "deepest_level", "levels_needed", "search_time_s", "pruned_by_bound", "pruned_as_explored")


def _search_stats(stats: "_core.CoopSearchStats") -> Dict[str, Any]:
    return {name: getattr(stats, name) for name in _STATS_FIELDS}


def _check_times(s: Settings) -> None:
    c = s["cooperative"]
    ratio = c["segment_time"] / c["sample_time"]
    if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        raise InputError(f"[cooperative] segment_time {c['segment_time']} s must be a whole multiple of "
                         f"sample_time {c['sample_time']} s")


def plan(settings: Optional[Settings] = None, progress: Optional[Callable[[int, int, int], None]] = None,
         shortlist: Optional["_core.Shortlist"] = None, baselines: bool = True,
         **core_options: Any) -> Union[CoopResult, "PairPlan"]:
    """Plan with ``settings`` (defaults of :data:`SCHEMA` when None). ``shortlist`` overrides the
    shortlisting mode (e.g. ``Shortlist.Order`` or ``Shortlist.Margin``); ``baselines=False`` skips the
    single-arm baselines and the equal-time comparison (for benchmarks); ``core_options`` set fields of
    :class:`servotraj._core.CoopSearchInput` or :class:`servotraj._core.CoopPlanInput` by name
    (tie_break, braking_check, hold_segments, time_budget_s, margin_weight, saturation_factor).
    Raises InputError or NoSolutionError."""
    from .loci import load_locus

    s = resolve_urdf_arms(settings if settings is not None else SCHEMA.defaults())
    c = s["cooperative"]
    if c.get("objective", "time-law") == "min-time":
        return plan_min_time(s)
    if not c["vmax"] > 0:
        raise InputError(f"[cooperative] vmax must be > 0 with objective time-law, got {c['vmax']}")
    _check_times(s)
    locus = load_locus(c["locus"], c.get("fillet", 0.0), units=c.get("units"))
    allowance = s["search"]["allowance"]
    mode = shortlist if shortlist is not None else (_core.Shortlist.Off if allowance is None else _core.Shortlist.Prune)
    inp = _core.CoopPlanInput()
    se = inp.search
    se.robot_a, se.robot_b = arm_params(s["robot_a"]), arm_params(s["robot_b"])
    se.accel_limit_a_rad_s2 = s["robot_a"]["joint_accel_limit"]
    se.accel_limit_b_rad_s2 = s["robot_b"]["joint_accel_limit"]
    se.start_m = np.asarray(c["start"], float)
    se.segment_time_s = c["segment_time"]
    se.grid = s["search"]["grid"]
    se.shortlist = mode
    se.allowance_rad_s2 = 0.0 if allowance is None else allowance
    se.node_budget = s["search"]["node_budget"]
    se.time_budget_s = s["search"]["time_budget"]
    se.progress = progress
    inp.vmax_m_s, inp.amax_m_s2, inp.sample_time_s = c["vmax"], c["amax"], c["sample_time"]
    inp.kp_per_s, inp.kv_per_s = s["servo"]["kp"], s["servo"]["kv"]
    inp.baselines = baselines
    for name, value in core_options.items():
        target = se if hasattr(se, name) else inp if hasattr(inp, name) else None
        if target is None:
            raise TypeError(f"plan() got an unexpected keyword argument {name!r}")
        setattr(target, name, value)
    t0 = time.perf_counter()
    raw = _core.plan_coop(locus, inp)
    return CoopResult(s, raw, time.perf_counter() - t0, np.asarray(locus.start, float), list(locus.corners()))



def plan_min_time(settings: Settings) -> "PairPlan":
    """``[cooperative] objective = "min-time"``: the pair's fastest motion along the locus and each
    arm's own optimum under the same bounds (:func:`servotraj.coop_mintime.plan_pair`)."""
    from .coop_mintime import plan_pair
    from .loci import load_locus

    s = resolve_urdf_arms(settings)
    c = s["cooperative"]
    bounds = {}
    for r in ("a", "b"):
        t = s[f"robot_{r}"]
        acc = t.get("joint_accel_max")
        bounds[f"joint_accel_max_{r}"] = acc if acc is not None else [3 * t["joint_accel_limit"]] * 2
        bounds[f"joint_vel_max_{r}"] = t.get("joint_vel_max", [float(x) for x in _JOINT.vel_max_rad_s])
    locus = load_locus(c["locus"], c.get("fillet", 0.0), units=c.get("units"))
    plan = plan_pair(locus, arm_params(s["robot_a"]), arm_params(s["robot_b"]),
                     start_m=c["start"], vmax_m_s=c["vmax"], sample_time_s=c["sample_time"],
                     locus_name=locus_spec(c["locus"])["locus"], **bounds)
    plan.extra["cooperative"] = dict(c)
    # How to rebuild this very locus (fillet and units included): verify checks the path against it.
    plan.extra["locus_spec"] = locus_spec(c["locus"], c.get("fillet", 0.0), units=c.get("units"))
    plan.extra["thesis_reading"] = ("the thesis compares knot-level plans (its Table 3.2: 2.80 s for the pair on "
                                    "the fixed time law against 3.60 s for one arm); objective time-law reproduces "
                                    "that reading")
    return plan
