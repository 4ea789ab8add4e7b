"""The report's acceleration and jerk figure: one mintime case planned without and with a jerk
limit, acceleration and jerk of robot A per axis against time (beside the thesis's Fig. 4.7-4.14).

Acceleration and jerk are the second and third differences of the written samples over T^2 and
T^3, with rest before the first and after the last sample: the same definition that
``servotraj.verify.limits.difference_checks`` checks. Without a jerk limit, the bang-bang
acceleration flips within one sample, so its jerk shows as needles of about 2 amax / T.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Optional, Tuple

import numpy as np

from ..plots_common import pyplot, save_figure

from ..errors import InputError
from .collect import find_key

__all__ = ["jerk_figure", "sampled_derivatives", "jerk_limit_of"]

#: A loaded plan folder, as servotraj.io.read_plan returns it: (summary, trajectory columns).
LoadedPlan = Tuple[Mapping[str, Any], Mapping[str, np.ndarray]]


def sampled_derivatives(x: np.ndarray, T: float) -> Tuple[np.ndarray, np.ndarray]:
    """Acceleration (second difference / T^2, centred on each sample) and jerk (its difference / T,
    the third difference / T^3) of samples x, at rest outside them; both as long as x."""
    x = np.asarray(x, float)
    padded = np.concatenate([np.repeat(x[:1], 2), x, x[-1:]])
    acc = np.diff(padded, 2) / T ** 2  # acc[k + 1] centred on sample k, acc[0] = 0 before the start
    return acc[1:], np.diff(acc) / T


def jerk_limit_of(summary: Mapping[str, Any]) -> Optional[float]:
    """Robot A's x jerk limit (m/s^3) from a summary's limits, None when the plan had none."""
    lim = summary.get("limits", {}) if isinstance(summary, Mapping) else {}
    robot = lim.get("robot_a") if isinstance(lim.get("robot_a"), Mapping) else {}
    value = find_key(robot, ("jerk_m_s3", "jerk"), skip_none=True) if robot else None
    if value is None:
        value = find_key(lim, ("jerk_m_s3", "jerk"), skip_none=True)
    if isinstance(value, (list, tuple)):
        value = value[0]
    if value is None or not np.isfinite(float(value)) or float(value) <= 0:
        return None
    return float(value)


def _amax_of(summary: Mapping[str, Any]) -> Optional[float]:
    lim = summary.get("limits", {})
    robot = lim.get("robot_a")
    value = robot.get("amax_m_s2") if isinstance(robot, Mapping) else lim.get("amax")
    if isinstance(value, (list, tuple)):
        value = value[0]
    return None if value is None else float(value)


def _columns(plan: LoadedPlan, which: str) -> Tuple[np.ndarray, np.ndarray, float]:
    summary, columns = plan
    for key in ("t", "xa", "ya"):
        if key not in columns:
            raise InputError(f"{which} plan: trajectory has no column {key!r} (is it a mintime plan?)")
    lim = summary.get("limits", {}) if isinstance(summary, Mapping) else {}
    if "sample_time_s" not in lim:
        raise InputError(f"{which} plan: summary.json limits have no sample_time_s (is it a mintime plan?)")
    t = np.asarray(columns["t"], float)
    p = np.column_stack([columns["xa"], columns["ya"]]).astype(float)
    return t, p, float(lim["sample_time_s"])


def jerk_figure(unlimited: LoadedPlan, limited: LoadedPlan, out_png: Path | str) -> Path:
    """Write the figure for two loaded plan folders of one case (``unlimited``: no jerk limit;
    ``limited``: with one) to ``out_png`` and return its path: acceleration (top) and jerk (bottom)
    of robot A's x and y against time, both plans overlaid, the limits dashed."""
    plt = pyplot()

    out_png = Path(out_png)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True, squeeze=False)
    styles = (("without jerk limit", unlimited, dict(color="0.55", lw=0.7)),
              ("with jerk limit", limited, dict(color="tab:blue", lw=1.1)))
    jerk = jerk_limit_of(limited[0])
    amax = _amax_of(limited[0]) or _amax_of(unlimited[0])
    for label, plan, style in styles:
        t, p, T = _columns(plan, label)
        duration = t[-1] - t[0] if t.size else 0.0
        for k in range(2):
            a, j = sampled_derivatives(p[:, k], T)
            axes[0, k].plot(t, a, label=f"{label} ({duration:.4f} s)", **style)
            axes[1, k].plot(t, j, label=label, **style)
    for k, axis in enumerate("xy"):
        axes[0, k].set_title(f"Robot A - {axis}")
        axes[1, k].set_xlabel("Time [s]")
        if amax:
            for sign in (1, -1):
                axes[0, k].axhline(sign * amax, color="r", lw=0.6, ls="--")
        if jerk:
            for sign in (1, -1):
                axes[1, k].axhline(sign * jerk, color="r", lw=0.6, ls="--")
            # The unlimited plan's needles reach ~2 amax / T: show the limited range, clipped.
            axes[1, k].set_ylim(-4 * jerk, 4 * jerk)
    axes[0, 0].set_ylabel("Acceleration [m/s^2]")
    axes[1, 0].set_ylabel("Jerk [m/s^3]")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle("Acceleration and jerk (sample differences), without and with a jerk limit"
                 + (f" of {jerk:g} m/s^3" if jerk else ""))
    out_png.parent.mkdir(parents=True, exist_ok=True)
    return save_figure(fig, out_png)
