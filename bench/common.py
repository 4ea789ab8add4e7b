"""Shared pieces of the benchmarks: rows, sizes, timing, anchor imports.

Every measurement module exposes ``run(size) -> list[dict]``; each dict is one row made by
:func:`row`. A row compares one quantity of servotraj with one anchor measured in the same run.
Timing ratios are always ``speedup = anchor time / servotraj time`` (> 1: servotraj is faster);
absolute times on a shared 2-core machine are noisy, so the ratios are the figures to quote.
"""
from __future__ import annotations

import importlib
import math
import statistics
import time
from typing import Callable, Dict, List, Optional, Sequence

#: The sizes a run can have: the full benchmark, ``make bench-quick`` and the smoke test.
SIZES = ("full", "quick", "tiny")

#: Row statuses.
MEASURED = "measured"
NOT_MEASURED = "not measured"
UNAVAILABLE = "unavailable"

ROW_KEYS = ("section", "case", "quantity", "unit", "servotraj", "anchor", "anchor_value", "ratio", "status", "note")


class Unavailable(Exception):
    """An anchor (or a servotraj planner) that this run cannot measure, with the reason."""


def row(section: str, case: str, quantity: str, *, unit: str = "", servotraj: Optional[float] = None,
        anchor: str = "", anchor_value: Optional[float] = None, ratio: Optional[float] = None,
        status: str = MEASURED, note: str = "") -> Dict[str, object]:
    """One table row; values that are not finite numbers become None (JSON null)."""
    def clean(v):
        if v is None:
            return None
        if isinstance(v, bool):
            return float(v)
        v = float(v)
        return v if math.isfinite(v) else None

    if status not in (MEASURED, NOT_MEASURED, UNAVAILABLE):
        raise ValueError(f"bad status {status!r}")
    return {"section": section, "case": case, "quantity": quantity, "unit": unit,
            "servotraj": clean(servotraj), "anchor": anchor, "anchor_value": clean(anchor_value),
            "ratio": clean(ratio), "status": status, "note": note}


def missing(section: str, case: str, quantity: str, reason: str, anchor: str = "",
            status: str = NOT_MEASURED) -> Dict[str, object]:
    """A row that says plainly what was not measured and why."""
    return row(section, case, quantity, anchor=anchor, status=status, note=reason)


def check_size(size: str) -> str:
    """Validate a size name."""
    if size not in SIZES:
        raise ValueError(f"size must be one of {', '.join(SIZES)}, got {size!r}")
    return size


def import_anchor(name: str):
    """Import an anchor package, or raise Unavailable saying why it is not importable."""
    try:
        return importlib.import_module(name)
    except Exception as e:  # an anchor may fail on import for reasons other than absence
        raise Unavailable(f"{name} not importable here ({type(e).__name__}: {e})") from None


def casadi_missing(section: str) -> Optional[List[Dict[str, object]]]:
    """The one row saying the NLP reference cannot run (CasADi is an optional extra), or None when it can."""
    try:
        import_anchor("casadi")
    except Unavailable as e:
        return [missing(section, "all", "NLP reference", f"{e}; pip install casadi (make bench-deps)",
                        anchor="casadi", status=UNAVAILABLE)]
    return None


def anchor_label(module_name: str, dist_name: Optional[str] = None) -> str:
    """``name version`` of an installed anchor distribution."""
    from importlib import metadata
    dist = dist_name or module_name
    try:
        return f"{dist} {metadata.version(dist)}"
    except metadata.PackageNotFoundError:
        return dist


def best_of(fn: Callable[[], object], repeats: int = 5, min_time_s: float = 0.0,
            max_time_s: float = math.inf) -> float:
    """Best wall time of ``repeats`` calls of fn (s): at least one call, more until min_time_s, and
    no new call once max_time_s has been spent (slow anchors)."""
    best = math.inf
    spent = 0.0
    n = 0
    while (n < repeats or spent < min_time_s) and not (n >= 1 and spent >= max_time_s):
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        best = min(best, dt)
        spent += dt
        n += 1
        if n >= 10 * max(repeats, 1) and spent >= min_time_s:
            break
    return best


def median_of(fn: Callable[[], object], repeats: int = 5) -> float:
    """Median wall time of ``repeats`` calls of fn (s)."""
    times: List[float] = []
    for _ in range(max(repeats, 1)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def speedup(anchor_s: Optional[float], servotraj_s: Optional[float]) -> Optional[float]:
    """anchor time / servotraj time, or None when either is missing."""
    if anchor_s is None or servotraj_s is None or servotraj_s <= 0:
        return None
    return anchor_s / servotraj_s


def fit_exponent(sizes: Sequence[float], times: Sequence[float]) -> float:
    """Least-squares slope of log(time) against log(size): time ~ size^p."""
    import numpy as np
    x = np.log(np.asarray(sizes, dtype=float))
    y = np.log(np.asarray(times, dtype=float))
    return float(np.polyfit(x, y, 1)[0])


def best_wall_and_cpu(fn: Callable[[], object], repeats: int = 3) -> "tuple[float, float]":
    """Best wall time and best CPU time (this process) of ``repeats`` calls of fn (s). On a shared
    machine the CPU time is the figure to compare with another solver's CPU time."""
    best_wall = best_cpu = math.inf
    for _ in range(max(repeats, 1)):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return best_wall, best_cpu
