"""Numbers as the report prints them: significant figures with the unit, durations, percentages."""
from __future__ import annotations

import math
from typing import Any, Optional

__all__ = ["belt_limit_s", "num", "fmt", "seconds", "percent"]


def belt_limit_s(distance: float, vmax: float, amax: float) -> float:
    """Minimum rest-to-rest time under vmax and amax: triangle 2 sqrt(d/a), else trapezoid d/v + v/a."""
    d = abs(float(distance))
    if d <= vmax * vmax / amax:
        return 2.0 * math.sqrt(d / amax)
    return d / vmax + vmax / amax


def num(x: Any) -> Optional[float]:
    """``x`` as a finite float, or None (missing, not a number, or not finite)."""
    if isinstance(x, bool) or x is None:
        return None
    if isinstance(x, (int, float)):
        return float(x) if math.isfinite(float(x)) else None
    return None


def fmt(x: Any, unit: str = "", digits: int = 4) -> str:
    """A number for the page: ``digits`` significant figures and its unit; "-" when missing."""
    v = num(x)
    if v is None:
        if isinstance(x, (list, tuple)) and x and all(num(e) is not None for e in x):
            return "(" + ", ".join(f"{float(e):.{digits}g}" for e in x) + ")" + (f" {unit}" if unit else "")
        if isinstance(x, str):
            return x
        return "-"
    s = f"{v:.{digits}g}"
    return f"{s} {unit}".strip()


def seconds(x: Any) -> str:
    """A duration to the sample (four decimals, as the plans are sampled at 2 ms or finer)."""
    v = num(x)
    return "-" if v is None else f"{v:.4f} s"


def percent(x: Optional[float]) -> str:
    """A ratio minus one as a signed percentage; "-" when missing."""
    return "-" if x is None else f"{100 * x:+.2f}%"
