"""Minimum-time cooperation of two arms (issue 14), against the exact single-arm optimum.

:func:`plan_pair` plans the fastest rest-to-rest motion of tool (robot A) against workpiece
(robot B) along a locus, the split between the arms and the time law chosen together (C++
``plan_coop_min_time``: a searched split, an exact phase-plane time law inside), and the
single-arm optimum of each arm under the same bounds while the other holds still. Every bound is
true on the samples at ``sample_time_s``:

- ``joint_accel_max`` per joint (default 0.9 rad/s^2, three times the thesis's knot-level f),
- ``joint_vel_max`` per joint (default 1.0 rad/s: above what the default task needs, 0.44 rad/s,
  so it binds only when set lower),
- ``vmax_m_s`` on the tool's speed relative to the workpiece (0: no cap),
- the relative motion within ``tolerance_m`` of the locus.

The plan is checked independently by :mod:`servotraj.verify.coop_mintime`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from . import _core
from .errors import InputError, NoSolutionError

__all__ = ["PairPlan", "plan_pair", "plan_cell", "CELL_DEFAULTS", "DEFAULT_JOINT_ACCEL_MAX_RAD_S2",
           "DEFAULT_JOINT_VEL_MAX_RAD_S", "TRAJECTORY_HEADER"]

#: Default joint acceleration bound on the samples: 3 x the knot-level f = 0.3 rad/s^2 of Table 3.1.
DEFAULT_JOINT_ACCEL_MAX_RAD_S2 = (0.9, 0.9)
#: Default joint speed bound: 1 rad/s, above the 0.44 rad/s the default task reaches.
DEFAULT_JOINT_VEL_MAX_RAD_S = (1.0, 1.0)
#: trajectory.csv columns of a min-time cooperative plan.
TRAJECTORY_HEADER = ("t", "s", "alpha_a", "beta_a", "alpha_b", "beta_b", "xa", "ya", "xb", "yb", "xc", "yc")


def _pair2(name: str, value: Sequence[float], allow_inf: bool) -> np.ndarray:
    v = np.asarray(value, float).reshape(-1)
    if v.shape != (2,):
        raise InputError(f"{name} must be two numbers, got {list(v)}")
    for x in v:
        if not (x > 0) or (not allow_inf and not np.isfinite(x)):
            raise InputError(f"{name} must be {'> 0' if allow_inf else 'finite and > 0'}, got {x}")
    return v


def _arm_table(arm: "_core.ArmParams") -> Dict[str, Any]:
    return {"links": [float(arm.l2_m), float(arm.l3_m)], "base": [float(x) for x in arm.base_m],
            "mirrored": bool(arm.mirrored), "elbow": "positive" if arm.elbow == _core.Elbow.Positive else "negative"}


@dataclass
class PairPlan:
    """The pair's minimum-time plan with the single-arm optima beside it."""

    pair: "_core.CoopMinTimePlan"  #: the cooperative plan (both arms)
    single: Dict[str, Optional["_core.CoopMinTimePlan"]]  #: "a" / "b": one arm alone, None when refused
    single_refused: Dict[str, str]  #: why a single arm cannot draw the locus alone
    inputs: "_core.CoopMinTimeInput"  #: what was planned with
    locus: "_core.Locus"  #: the locus
    locus_name: str = "s"  #: the locus spec (s, v, or a file)
    extra: Dict[str, Any] = field(default_factory=dict)  #: more summary entries from the caller

    @property
    def duration_s(self) -> float:
        """The pair's duration (s)."""
        return float(self.pair.duration_s)

    def single_arm_min_s(self) -> Dict[str, Optional[float]]:
        """Each arm's minimum time alone (s), None when it cannot draw the locus alone."""
        return {k: (None if p is None else float(p.duration_s)) for k, p in self.single.items()}

    def speedup_vs_best_single(self) -> Optional[float]:
        """Best single-arm time over the pair's time (> 1: the pair is faster), None without a single arm."""
        times = [t for t in self.single_arm_min_s().values() if t is not None]
        return min(times) / self.duration_s if times else None

    def columns(self) -> Dict[str, np.ndarray]:
        """trajectory.csv columns (TRAJECTORY_HEADER)."""
        p = self.pair
        q, pa, pb, pc = np.asarray(p.q), np.asarray(p.pa), np.asarray(p.pb), np.asarray(p.pc)
        cols = [np.asarray(p.t_s), np.asarray(p.s_m), q[:, 0], q[:, 1], q[:, 2], q[:, 3],
                pa[:, 0], pa[:, 1], pb[:, 0], pb[:, 1], pc[:, 0], pc[:, 1]]
        return dict(zip(TRAJECTORY_HEADER, cols))

    def summary(self) -> Dict[str, Any]:
        """summary.json: the answer (pair, single arms, speed-up), the bounds and the measured figures."""
        p, inp = self.pair, self.inputs
        acc, vel = np.asarray(p.max_joint_accel), np.asarray(p.max_joint_vel)
        singles = {}
        for k, s in self.single.items():
            if s is None:
                singles[k] = {"refused": self.single_refused.get(k, "")}
            else:
                singles[k] = {"duration_s": float(s.duration_s), "planning_time_s": float(s.planning_time_s),
                              "max_joint_accel": [float(x) for x in np.asarray(s.max_joint_accel)],
                              "max_joint_vel": [float(x) for x in np.asarray(s.max_joint_vel)]}
        out = {
            "planner": "coop_mintime",
            "objective": "min-time",
            "duration_s": float(p.duration_s),
            "single_arm_min_s": self.single_arm_min_s(),
            "speedup_vs_best_single": self.speedup_vs_best_single(),
            "planning_time_s": float(p.planning_time_s),
            "samples": int(len(np.asarray(p.t_s))),
            "max_joint_accel": {"a": {"alpha": float(acc[0]), "beta": float(acc[1])},
                                "b": {"alpha": float(acc[2]), "beta": float(acc[3])}},
            "max_joint_vel": {"a": {"alpha": float(vel[0]), "beta": float(vel[1])},
                              "b": {"alpha": float(vel[2]), "beta": float(vel[3])}},
            "max_relative_speed_m_s": float(p.max_relative_speed_m_s),
            "max_locus_distance_m": float(p.max_locus_distance_m),
            "split": {"lambda": float(p.lambda_), "basis": int(inp.basis), "evaluations": int(p.evaluations),
                      "limit_scale": float(p.limit_scale), "polished": bool(p.polished),
                      "polish_iterations": int(p.polish_iterations), "polish_intervals": int(inp.polish_intervals),
                      "searched_time_s": float(p.basis_time_s), "polished_time_s": float(p.polish_time_s),
                      "method": "searched split (BFGS, coarse to fine in basis and grid) with an exact phase-plane "
                      "time law inside" + (", then split and time law polished together by direct transcription "
                                           "(barrier Newton on a quadratic-spline split)" if p.polished else "")},
            "single_arms": singles,
            "limits": {
                "sample_time": float(inp.sample_time_s),
                "joint_accel_max_a": [float(x) for x in np.asarray(inp.limits_a.accel_max_rad_s2)],
                "joint_accel_max_b": [float(x) for x in np.asarray(inp.limits_b.accel_max_rad_s2)],
                "joint_vel_max_a": [float(x) for x in np.asarray(inp.limits_a.vel_max_rad_s)],
                "joint_vel_max_b": [float(x) for x in np.asarray(inp.limits_b.vel_max_rad_s)],
                "vmax": float(inp.vmax_m_s),
                "path_tolerance_m": float(inp.tolerance_m),
                "fk_tolerance_m": 1e-9,
                "locus": self.locus_name,
                "locus_start": [float(x) for x in np.asarray(self.locus.start)],
                "locus_end": [float(x) for x in np.asarray(self.locus.end)],
                "start": [float(x) for x in np.asarray(inp.start_m)],
                **{f"{k}_{r}": v for r, arm in (("a", inp.robot_a), ("b", inp.robot_b))
                   for k, v in _arm_table(arm).items()},
            },
        }
        out.update(self.extra)
        return out

    def write_plots(self, out_dir: Path) -> List[Path]:
        """coop_mintime.png: the relative motion on the locus, both end-effector paths, the joint accelerations."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        c = self.columns()
        t = c["t"]
        fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.5))
        ax0.plot(c["xa"], c["ya"], label="robot A (tool)")
        ax0.plot(c["xb"], c["yb"], label="robot B (workpiece)")
        shift = np.asarray(self.inputs.start_m) - np.asarray(self.locus.start)
        ax0.plot(c["xc"] + shift[0], c["yc"] + shift[1], "k--", lw=0.8, label="relative motion (at the start)")
        ax0.set_aspect("equal")
        ax0.set_xlabel("X (m)")
        ax0.set_ylabel("Y (m)")
        ax0.legend(fontsize=8)
        ts = float(self.inputs.sample_time_s)
        for name in ("alpha_a", "beta_a", "alpha_b", "beta_b"):
            q = np.concatenate([c[name][:1], c[name], c[name][-1:]])
            ax1.plot(t, np.diff(q, 2) / ts ** 2, lw=0.8, label=name)
        bound = max(np.max(self.inputs.limits_a.accel_max_rad_s2), np.max(self.inputs.limits_b.accel_max_rad_s2))
        ax1.axhline(bound, color="r", lw=0.6)
        ax1.axhline(-bound, color="r", lw=0.6)
        ax1.set_xlabel("t (s)")
        ax1.set_ylabel("sampled joint acceleration (rad/s^2)")
        ax1.legend(fontsize=8)
        single = ", ".join(f"{k.upper()} alone {v:.4f} s" for k, v in self.single_arm_min_s().items() if v is not None)
        fig.suptitle(f"minimum-time cooperation: pair {self.duration_s:.4f} s; {single}")
        fig.tight_layout()
        path = Path(out_dir) / "coop_mintime.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return [path]


def plan_pair(locus: "_core.Locus", robot_a: Optional["_core.ArmParams"] = None,
              robot_b: Optional["_core.ArmParams"] = None, *, start_m: Sequence[float] = (0.25, 0.30),
              joint_accel_max_a: Sequence[float] = DEFAULT_JOINT_ACCEL_MAX_RAD_S2,
              joint_accel_max_b: Sequence[float] = DEFAULT_JOINT_ACCEL_MAX_RAD_S2,
              joint_vel_max_a: Sequence[float] = DEFAULT_JOINT_VEL_MAX_RAD_S,
              joint_vel_max_b: Sequence[float] = DEFAULT_JOINT_VEL_MAX_RAD_S,
              vmax_m_s: float = 0.0, sample_time_s: float = 0.002, tolerance_m: float = 1e-6,
              singles: bool = True, locus_name: str = "s", evaluation_budget: Optional[int] = None,
              final_intervals: Optional[int] = None, polish_intervals: Optional[int] = None) -> PairPlan:
    """The pair's minimum-time plan along ``locus`` and (``singles``) each arm's alone.

    Robots default to Table 3.1's (``_core.performer_mk2()``, ``performer_mk3()``). ``evaluation_budget``
    (inner solves of the split's search) and ``final_intervals`` (phase-plane intervals of the final
    plans) and ``polish_intervals`` (grid of the pair's polish, 0: none, the searched split as it is)
    trade accuracy for speed; None keeps CoopMinTimeInput's defaults. InputError for a bad
    bound or a pair that cannot start there; NoSolutionError when no split is feasible.
    """
    inp = _core.CoopMinTimeInput()
    inp.robot_a = robot_a if robot_a is not None else _core.performer_mk2()
    inp.robot_b = robot_b if robot_b is not None else _core.performer_mk3()
    la, lb = _core.JointLimits(), _core.JointLimits()
    la.accel_max_rad_s2 = _pair2("[robot_a] joint_accel_max", joint_accel_max_a, False)
    lb.accel_max_rad_s2 = _pair2("[robot_b] joint_accel_max", joint_accel_max_b, False)
    la.vel_max_rad_s = _pair2("[robot_a] joint_vel_max", joint_vel_max_a, True)
    lb.vel_max_rad_s = _pair2("[robot_b] joint_vel_max", joint_vel_max_b, True)
    inp.limits_a, inp.limits_b = la, lb
    inp.start_m = np.asarray(start_m, float)
    if not (np.isfinite(vmax_m_s) and vmax_m_s >= 0):
        raise InputError(f"[cooperative] vmax must be >= 0 (0: no cap), got {vmax_m_s}")
    inp.vmax_m_s = float(vmax_m_s)
    inp.sample_time_s = float(sample_time_s)
    inp.tolerance_m = float(tolerance_m)
    if evaluation_budget is not None:
        inp.evaluation_budget = int(evaluation_budget)
    if final_intervals is not None:
        inp.final_intervals = int(final_intervals)
    if polish_intervals is not None:
        inp.polish_intervals = int(polish_intervals)
    inp.validate()
    pair = _core.plan_coop_min_time(locus, inp, _core.CoopMovers.Both)
    single: Dict[str, Optional[Any]] = {}
    refused: Dict[str, str] = {}
    if singles:
        for key, movers in (("a", _core.CoopMovers.OnlyA), ("b", _core.CoopMovers.OnlyB)):
            try:
                single[key] = _core.plan_coop_min_time(locus, inp, movers)
            except (InputError, NoSolutionError) as e:
                single[key] = None
                refused[key] = str(e)
    return PairPlan(pair, single, refused, inp, locus, locus_name)



#: What :func:`plan_cell` plans when a task leaves a key out: the default task of issue 14.
CELL_DEFAULTS: Dict[str, Any] = {
    "base_b_m": [0.50, 0.0],
    "base_a_m": [0.0, 0.0],
    "start_m": [0.25, 0.30],
    "locus": "s",
    "joint_accel_max_a": list(DEFAULT_JOINT_ACCEL_MAX_RAD_S2),
    "joint_accel_max_b": list(DEFAULT_JOINT_ACCEL_MAX_RAD_S2),
    "joint_vel_max_a": list(DEFAULT_JOINT_VEL_MAX_RAD_S),
    "joint_vel_max_b": list(DEFAULT_JOINT_VEL_MAX_RAD_S),
    "vmax_m_s": 0.0,
    "sample_time_s": 0.002,
    "singles": True,
    "verify": True,
    "robot_a": None,
    "robot_b": None,
    "evaluation_budget": None,
    "final_intervals": None,
    # A placement study's cells skip the pair's polish (about 0.25 s each): the searched split is within
    # 2.2 % of the optimum on the default task, the polished one within 0.6 %.
    "polish_intervals": 0,
}


def _cell_arm(default: "_core.ArmParams", table: Optional[Mapping[str, Any]],
              base: Sequence[float]) -> "_core.ArmParams":
    t = dict(_arm_table(default))
    t.update(table or {})
    unknown = set(t) - {"links", "base", "mirrored", "elbow"}
    if unknown:
        raise ValueError(f"plan_cell: unknown robot key(s) {sorted(unknown)}")
    elbow = _core.Elbow.Positive if t["elbow"] == "positive" else _core.Elbow.Negative
    l2, l3 = t["links"]
    return _core.ArmParams(float(l2), float(l3), np.asarray(base, float), bool(t["mirrored"]), elbow)


def plan_cell(task: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """One cell of a placement study: the pair's minimum time and each arm's alone for one task.

    ``task`` is a plain dict (picklable, so any executor's ``map`` can run it) with keys of
    :data:`CELL_DEFAULTS`; missing keys take those defaults. The result is a plain dict with
    ``pair_s``, ``a_s``, ``b_s`` (None when refused or not planned), ``speedup`` (best single over
    the pair), ``verified`` (the pair's plan passed :mod:`servotraj.verify`), ``reason`` ("" or one
    line why not), ``reason_a``, ``reason_b``, ``planning_time_s`` and the cell's ``base_b_m`` and
    ``start_m``. A cell without a plan is a result, not an exception; ValueError only for an
    unknown key.
    """
    import time

    task = dict(task or {})
    unknown = set(task) - set(CELL_DEFAULTS)
    if unknown:
        raise ValueError(f"plan_cell: unknown task key(s) {sorted(unknown)}")
    t = {**CELL_DEFAULTS, **task}
    t0 = time.perf_counter()
    out: Dict[str, Any] = {"pair_s": None, "a_s": None, "b_s": None, "speedup": None, "verified": False,
                           "reason": "", "reason_a": "", "reason_b": "", "planning_time_s": 0.0,
                           "base_b_m": [float(x) for x in t["base_b_m"]], "start_m": [float(x) for x in t["start_m"]]}
    try:
        from .loci import load_locus, locus_spec

        locus = load_locus(str(t["locus"]))
        robot_a = _cell_arm(_core.performer_mk2(), t["robot_a"], t["base_a_m"])
        robot_b = _cell_arm(_core.performer_mk3(), t["robot_b"], t["base_b_m"])
        plan = plan_pair(locus, robot_a, robot_b, start_m=t["start_m"], joint_accel_max_a=t["joint_accel_max_a"],
                         joint_accel_max_b=t["joint_accel_max_b"], joint_vel_max_a=t["joint_vel_max_a"],
                         joint_vel_max_b=t["joint_vel_max_b"], vmax_m_s=float(t["vmax_m_s"]),
                         sample_time_s=float(t["sample_time_s"]), singles=bool(t["singles"]),
                         locus_name=locus_spec(str(t["locus"]))["locus"],
                         evaluation_budget=t["evaluation_budget"], final_intervals=t["final_intervals"],
                         polish_intervals=t["polish_intervals"])
    except (InputError, NoSolutionError) as e:
        out["reason"] = str(e)
        out["planning_time_s"] = time.perf_counter() - t0
        return out
    out["pair_s"] = plan.duration_s
    singles = plan.single_arm_min_s()
    out["a_s"], out["b_s"] = singles.get("a"), singles.get("b")
    out["reason_a"], out["reason_b"] = plan.single_refused.get("a", ""), plan.single_refused.get("b", "")
    out["speedup"] = plan.speedup_vs_best_single()
    if t["verify"]:
        from .verify import verify_plan

        report = verify_plan(plan.columns(), plan.summary())
        out["verified"] = bool(report.ok)
        if not report.ok:
            out["reason"] = "verify: " + "; ".join(c.name for c in report.failures())
    else:
        out["reason"] = "not verified (verify False)"
    out["planning_time_s"] = time.perf_counter() - t0
    return out
