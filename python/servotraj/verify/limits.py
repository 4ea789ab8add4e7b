"""One definition of velocity, acceleration and jerk on sampled positions, shared by every checker.

A servo sees its samples x[k] only: its velocity is the first difference over T, its acceleration
the second difference over T^2 and its jerk the third difference over T^3. A plan respects vmax,
amax and jerk when those differences stay within vmax T, amax T^2 and jerk T^3, up to the rounding
of the written samples (each sample off by at most ``rounding``, so a k-th difference by at most
2^k rounding). The belt's S-curve (``servotraj belt --jerk``) and mintime's jerk-limited plans are
checked by this same function, so "jerk" means the same in both.
"""
from __future__ import annotations

from typing import List, Optional, Tuple

import numpy as np

from . import Check, within

__all__ = ["difference_checks", "third_difference_check", "signed_share_excess", "RELATIVE_SLACK"]

#: Relative slack on every bound: the planners' own floating-point arithmetic on the limits.
RELATIVE_SLACK = 1e-9

_ORDINALS = ("first", "second", "third")


def difference_checks(name: str, x: np.ndarray, T: float, vmax: Optional[float] = None,
                      amax: Optional[float] = None, jerk: Optional[float] = None, rounding: float = 0.0,
                      unit: str = "m", rest_ends: bool = False) -> List[Check]:
    """Checks that the first, second and third differences of the samples ``x`` (one axis) stay
    within vmax T, amax T^2 and jerk T^3 (each bound times 1 + RELATIVE_SLACK, plus 2^k ``rounding``
    for the k-th difference). A limit that is None, 0 or infinite is not checked (0 means unlimited,
    as ``--jerk 0`` does). With ``rest_ends`` the samples are padded by two copies of the first and
    of the last, so the differences also cover leaving rest and arriving at rest (zero velocity and
    acceleration outside the plan). Check names read "max |first difference|/T of NAME (UNIT/s)"."""
    x = np.asarray(x, dtype=float).ravel()
    if rest_ends and x.size:
        x = np.concatenate([np.repeat(x[:1], 2), x, np.repeat(x[-1:], 2)])
    out: List[Check] = []
    for order, limit in enumerate((vmax, amax, jerk), start=1):
        if limit is None or not np.isfinite(limit) or limit == 0 or x.size <= order:
            continue
        diff = np.max(np.abs(np.diff(x, order))) / T ** order
        power = "" if order == 1 else f"^{order}"
        bound = float(limit) * (1 + RELATIVE_SLACK) + 2 ** order * rounding / T ** order
        out.append(within(f"max |{_ORDINALS[order - 1]} difference|/T{power} of {name} ({unit}/s{power})", diff,
                          bound))
    return out


def third_difference_check(name: str, largest: float, T: float, jerk: Optional[float], rounding: float = 0.0,
                           unit: str = "m") -> List[Check]:
    """:func:`difference_checks` with ``jerk`` alone, from ``largest``: the largest |third difference|
    of the samples padded as ``rest_ends`` pads them, found by the caller a piece at a time (a long
    plan's samples are never held whole). The same Check, name and bound."""
    if jerk is None or not np.isfinite(jerk) or jerk == 0:
        return []
    bound = float(jerk) * (1 + RELATIVE_SLACK) + 2 ** 3 * rounding / T ** 3
    return [within(f"max |third difference|/T^3 of {name} ({unit}/s^3)", largest / T ** 3, bound)]


def signed_share_excess(da: np.ndarray, dc: np.ndarray, cmin: float, cmax: float,
                        slack: np.ndarray) -> Tuple[float, float]:
    """Robot A's signed share dA_j / dC_j of moving steps on each axis beyond the (4.15) bounds
    [cmin, cmax]: (worst below cmin, worst above cmax), in shares of the step's |dC| less ``slack``
    (one per step). ``da`` and ``dc`` are (m, 2) steps of robot A and of the relative motion. Every
    split the planners make (a fixed share per axis, or one share per step along a line) gives
    dA_j = r dC_j with r within the bounds, so the sign counts: a robot that runs against the
    relative motion fails, and on an axis C does not move A must not move (|dA_j| is the excess).
    |dA| / |dC| would pass both, and with two shares it lies between them whatever they are."""
    da, dc = np.asarray(da, dtype=float), np.asarray(dc, dtype=float)
    if not dc.shape[0]:
        return -np.inf, -np.inf
    norm = np.hypot(dc[:, 0], dc[:, 1])
    below = above = -np.inf
    for j in range(2):
        sign = np.where(dc[:, j] != 0.0, np.sign(dc[:, j]), np.sign(da[:, j]))
        along, size = sign * da[:, j], np.abs(dc[:, j])  # A's motion along C's on this axis, and C's
        below = max(below, float(np.max((cmin * size - along) / norm - slack)))
        above = max(above, float(np.max((along - cmax * size) / norm - slack)))
    return below, above


def least_box_factor(th0: np.ndarray, th1: np.ndarray, bx, by) -> np.ndarray:
    """The least of bx |cos th| + by |sin th| over th between th0 and th1 (elementwise): the
    curvature speed limit's box factor, v^2 <= r f, of a step whose normal turns from th0 to th1.
    Within a quarter turn it is concave in th, so its least is at an end or at an axis direction the
    step crosses: bx where the normal lies along X (an even multiple of pi / 2), by along Y; not
    min(bx, by), which under unequal axes failed steps ending at an arc's X-axis end (+22% on the
    rounded rectangle, box (2.5, 1.5))."""
    f = np.minimum(bx * np.abs(np.cos(th0)) + by * np.abs(np.sin(th0)),
                   bx * np.abs(np.cos(th1)) + by * np.abs(np.sin(th1)))
    quarter = 0.5 * np.pi
    q0, q1 = np.floor(np.minimum(th0, th1) / quarter), np.floor(np.maximum(th0, th1) / quarter)
    axis = np.where(np.mod(q1, 2) == 0, bx, by)  # the one axis direction crossed, when one is
    f = np.where(q1 - q0 == 1, np.minimum(f, axis), f)
    return np.where(q1 - q0 >= 2, np.minimum(f, np.minimum(bx, by)), f)
