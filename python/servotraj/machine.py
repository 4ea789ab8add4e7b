"""Machine limits of one Cartesian robot, per axis, in the common frame (SI units).

:class:`RobotLimits` is what :func:`servotraj.mintime.plan_along` takes as ``robot_a`` and
``robot_b``. The travel range bounds the robot's end effector, the point whose positions the plan
writes as ``xa, ya`` (``xb, yb``), in the common frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, Optional, Tuple

from .errors import InputError

__all__ = ["RobotLimits"]

_INF = math.inf


def _pair(name: str, value: Any, *, positive: bool) -> Tuple[float, float]:
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected two numbers [x, y], got {value!r}") from None
    for v in (x, y):
        if math.isnan(v) or (positive and not v > 0) or v == -_INF:
            raise InputError(f"{name}: must be > 0 per axis (inf for none), got {value!r}")
    return x, y


@dataclass(frozen=True)
class RobotLimits:
    """One robot's limits per axis: acceleration (m/s^2), speed (m/s, inf: none), optionally the
    travel of its end effector ``((xmin, xmax), (ymin, ymax))`` (m, common frame), and jerk
    (m/s^3, inf: none). Two robots split each axis of the relative motion in the shares r and
    1 - r of their accelerations, so the relative jerk limit is ``min(jA / r, jB / (1 - r))``:
    two equal robots limited to J give their relative motion 2J per axis."""

    amax_m_s2: Tuple[float, float]  #: acceleration limit per axis (m/s^2)
    vmax_m_s: Tuple[float, float] = (_INF, _INF)  #: speed limit per axis (m/s), inf for none
    travel_m: Optional[Tuple[Tuple[float, float], Tuple[float, float]]] = None  #: end-effector travel (m)
    jerk_m_s3: Tuple[float, float] = (_INF, _INF)  #: jerk limit per axis (m/s^3), inf for none

    def __post_init__(self) -> None:
        amax = _pair("amax_m_s2", self.amax_m_s2, positive=True)
        if not all(math.isfinite(a) for a in amax):
            raise InputError(f"amax_m_s2: must be finite per axis, got {self.amax_m_s2!r}")
        object.__setattr__(self, "amax_m_s2", amax)
        object.__setattr__(self, "vmax_m_s", _pair("vmax_m_s", self.vmax_m_s, positive=True))
        object.__setattr__(self, "jerk_m_s3", _pair("jerk_m_s3", self.jerk_m_s3, positive=True))
        if self.travel_m is not None:
            try:
                rows = tuple(_pair("travel_m", row, positive=False) for row in self.travel_m)
            except InputError:
                raise InputError(f"travel_m: expected [[xmin, xmax], [ymin, ymax]] (m), "
                                 f"got {self.travel_m!r}") from None
            if len(rows) != 2 or any(lo > hi for lo, hi in rows):
                raise InputError(f"travel_m: expected [[xmin, xmax], [ymin, ymax]] with min <= max, got "
                                 f"{self.travel_m!r}")
            object.__setattr__(self, "travel_m", rows)

    @classmethod
    def scalar(cls, amax_m_s2: float) -> "RobotLimits":
        """The same acceleration limit on both axes, no speed limit, no travel limit."""
        return cls((amax_m_s2, amax_m_s2))

    def to_core(self) -> Any:
        """The C++ RobotAxisLimits."""
        from . import _core

        r = _core.RobotAxisLimits()
        r.amax_m_s2 = list(self.amax_m_s2)
        r.vmax_m_s = list(self.vmax_m_s)
        r.jerk_m_s3 = list(self.jerk_m_s3)
        if self.travel_m is not None:
            r.travel_m = [list(row) for row in self.travel_m]
        return r

    @property
    def jerk_limited(self) -> bool:
        """True when some axis has a jerk limit."""
        return any(math.isfinite(j) for j in self.jerk_m_s3)

    def summary(self) -> Dict[str, Any]:
        """For summary.json: inf written as null (no limit); ``jerk_m_s3`` only when jerk-limited."""
        def num(v: float) -> Optional[float]:
            return None if math.isinf(v) else float(v)

        out = {"amax_m_s2": [float(a) for a in self.amax_m_s2], "vmax_m_s": [num(v) for v in self.vmax_m_s],
               "travel_m": None if self.travel_m is None else [[num(v) for v in row] for row in self.travel_m]}
        if self.jerk_limited:
            out["jerk_m_s3"] = [num(j) for j in self.jerk_m_s3]
        return out
