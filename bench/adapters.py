"""servotraj's side of every benchmark, in one place.

Each function calls servotraj's public Python API. When the planner it needs is not in this
build (it has not landed on main yet), it raises :class:`common.Unavailable` with that reason,
and the benchmark writes a "not measured" row instead of a number.
"""
from __future__ import annotations

import math
from typing import Dict

import numpy as np

from common import Unavailable

import servotraj


def _need(*names: str, what: str):
    """Return the named attributes of servotraj, or raise Unavailable naming the missing ones."""
    found = []
    for name in names:
        obj = servotraj
        for part in name.split("."):
            obj = getattr(obj, part, None)
            if obj is None:
                break
        if obj is None:
            raise Unavailable(f"{what} is not in this servotraj build (no servotraj.{name})")
        found.append(obj)
    return found[0] if len(found) == 1 else found


# ---- 1-D profiles -----------------------------------------------------------------------------

def trapezoid_single(start: float, distance: float, vmax: float, amax: float) -> float:
    """Duration (s) of one rest-to-rest profile planned by one Python call."""
    plan = _need("plan_trapezoid", what="the belt profile (plan_trapezoid)")
    return plan(start, distance, vmax, amax).duration_s


def trapezoid_single_fn():
    """The single-call planner itself, so that the timing loop has no adapter overhead."""
    return _need("plan_trapezoid", what="the belt profile (plan_trapezoid)")


def trapezoid_batch(distance: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> np.ndarray:
    """Durations (s) of many profiles through servotraj's vectorised API."""
    batch = _need("trapezoid_durations", what="the vectorised profile API (trapezoid_durations)")
    return np.asarray(batch(distance, vmax, amax), dtype=float)


# ---- belt model -------------------------------------------------------------------------------

def belt_state_space(KL_scale: float = 1.0):
    """(A, B, C, D) of servotraj's 4th-order belt model with its default parameters."""
    BeltParams, belt_model = _need("BeltParams", "belt_model", what="the belt model (belt_model)")
    p = BeltParams()
    p.KL = p.KL * KL_scale
    m = belt_model(p)
    return (np.asarray(m.A, dtype=float), np.asarray(m.B, dtype=float),
            np.asarray(m.C, dtype=float), np.asarray(m.D, dtype=float))


def belt_simulate_fn(sample_time_s: float):
    """A function u -> outputs (N x p) that discretises and simulates in servotraj's C++ core."""
    BeltParams, belt_model, discretize_zoh, simulate = _need(
        "BeltParams", "belt_model", "discretize_zoh", "simulate", what="the belt simulation (simulate)")
    model = belt_model(BeltParams())
    n = model.A.shape[0]

    def run(u: np.ndarray) -> np.ndarray:
        disc = discretize_zoh(model, sample_time_s)
        return np.asarray(simulate(disc, u, np.zeros(n)))

    return run


# ---- minimum time along a path ----------------------------------------------------------------

def mintime_plan(locus, amax: float, robots: int, sample_time_s: float = 0.002, variant: str = "improved",
                 certificate: bool = False):
    """servotraj's Ch. 4 plan through its Python API (with ``certificate``: and its time-optimal
    limit, the call the CLI makes): returns (duration_s, plan)."""
    try:
        from servotraj import mintime
    except ImportError as e:
        raise Unavailable(f"the mintime planner (servotraj.mintime) is not in this servotraj build ({e})") from None
    p = mintime.plan_along(locus, amax=amax, sample_time=sample_time_s, robots=robots, variant=variant,
                           certificate=certificate)
    return float(p.duration_s), p


def mintime_plan_settings(locus_name: str, amax: float, robots: int, sample_time_s: float = 0.002):
    """``servotraj mintime``'s own call, ``mintime.plan`` on settings naming the locus (load, sample-count
    guard, plan and certificate): returns (duration_s, plan)."""
    try:
        from servotraj import mintime
    except ImportError as e:
        raise Unavailable(f"the mintime planner (servotraj.mintime) is not in this servotraj build ({e})") from None
    settings = mintime.SCHEMA.defaults()
    settings[""].update(locus=locus_name, amax=amax, robots=robots, sample_time=sample_time_s)
    p = mintime.plan(settings)
    return float(p.duration_s), p


def time_optimal_limit(locus, box_amax: float) -> Dict[str, float]:
    """servotraj's exact reference: the minimum time along locus in a per-axis box (s)."""
    fn = _need("time_optimal_limit", what="the time-optimal reference solver (time_optimal_limit)")
    lim = fn(locus, box_amax)
    return {"limit_s": float(lim.limit_s), "finest_s": float(lim.finest_s), "grid_step_m": float(lim.grid_step_m)}


# ---- dual arm ---------------------------------------------------------------------------------

def coop_plan(locus_spec: str):
    """servotraj's Ch. 3 cooperative plan with the default arms and time law along ``locus_spec``
    (a name or a CSV/G-code file, as ``servotraj coop`` takes it), without the single-arm baselines."""
    try:
        from servotraj import coop
    except ImportError as e:
        raise Unavailable(f"the dual-arm planner (servotraj.coop) is not in this servotraj build ({e})") from None
    settings = coop.SCHEMA.defaults()
    settings["cooperative"]["locus"] = locus_spec
    return coop.plan(settings, baselines=False)


# ---- belt planner ------------------------------------------------------------------------------

def belt_run_default():
    """servotraj.belt's whole pipeline on its default move (plan, compensate, simulate, figures)."""
    try:
        from servotraj import belt
    except ImportError as e:
        raise Unavailable(f"the belt planner (servotraj.belt) is not in this servotraj build ({e})") from None
    return belt.plan(belt.SCHEMA.defaults())


def servotraj_version() -> str:
    """Version string of the servotraj build being measured."""
    return str(getattr(servotraj, "__version__", "?"))


def finite(x) -> bool:
    """True for a finite float."""
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


# ---- jerk-limited minimum time (issue 13) --------------------------------------------------------

def mintime_jerk_plan(locus, amax: float, jerk: float, robots: int, sample_time_s: float = 0.002):
    """servotraj's jerk-limited plan through the call users make (``mintime.plan_along`` with its
    certificate and a per-robot, per-axis jerk limit): returns (duration_s, plan). Unavailable while
    this build's planner takes no jerk limit."""
    import inspect
    try:
        from servotraj import mintime
    except ImportError as e:
        raise Unavailable(f"the mintime planner (servotraj.mintime) is not in this servotraj build ({e})") from None
    if "jerk" not in inspect.signature(mintime.plan_along).parameters:
        raise Unavailable("servotraj's jerk-limited planner is not in this build (mintime.plan_along takes no jerk)")
    p = mintime.plan_along(locus, amax=amax, sample_time=sample_time_s, robots=robots, jerk=jerk, certificate=True)
    return float(p.duration_s), p
