"""Figures of a mintime plan, like thesis Fig. 4.7-4.14 (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from .plots_common import DPI, pyplot, save_figure

__all__ = ["write_plots", "split_varies", "limit_curves", "DPI"]

#: A cumulative contribution that moves less than this is a flat line, and is not plotted.
FLAT_SPLIT = 1e-6


def split_varies(cumulative: np.ndarray) -> bool:
    """Whether robot A's cumulative contribution moves (the default planner's 50/50 split does not)."""
    c = np.asarray(cumulative, float)
    c = c[np.isfinite(c)]
    return c.size > 1 and float(np.ptp(c)) > FLAT_SPLIT


def limit_curves(plan) -> Optional[Dict[str, np.ndarray]]:
    """The relative motion's speed limit along the path and the exact time-optimal profile.

    Under the bounds the plan's relative motion was planned with (per-axis relative acceleration,
    the robots' summed vmax, the feed caps): ``s_m`` and ``max_speed_m_s`` (the limit curve),
    ``t_s`` and ``speed_m_s`` (the time-optimal profile against its own time). None when the solver
    refuses the path (the plot then shows the plan alone)."""
    from . import _core
    from .errors import ServotrajError

    lim = _core.PathLimits()
    rel = [float(a) for a in plan.relative_amax_m_s2]
    lim.amax_m_s2 = rel if all(a > 0 for a in rel) else [plan.amax * plan.robots] * 2
    given = [r for r in (plan.robot_a_limits, plan.robot_b_limits if plan.robots == 2 else None) if r is not None]
    if given:
        lim.vmax_m_s = [sum(float(r.vmax_m_s[k]) for r in given) for k in range(2)]
    if plan.segment_max_speed_m_s is not None:
        lim.segment_max_speed_m_s = [float(v) for v in plan.segment_max_speed_m_s]
    try:
        prof = _core.solve_time_optimal(plan.locus, lim, float(plan.locus.length) / 4000.0)
    except ServotrajError:
        return None
    s_m, v = np.asarray(prof.s_m, float), np.asarray(prof.speed_m_s, float)
    vsum = v[1:] + v[:-1]
    dt = np.divide(2.0 * np.diff(s_m), vsum, out=np.zeros_like(vsum), where=vsum > 0)
    return {"s_m": s_m, "max_speed_m_s": np.asarray(prof.max_speed_m_s, float),
            "t_s": np.concatenate([[0.0], np.cumsum(dt)]), "speed_m_s": v}


def write_plots(plan, out_dir: Path, title: str = "") -> List[Path]:
    """Write the PNG figures of ``plan`` (a :class:`servotraj.mintime.MintimePlan`) into ``out_dir``."""
    plt = pyplot()

    out_dir = Path(out_dir)
    files: List[Path] = []
    t, T = plan.t, plan.sample_time_s
    acc = plan.accelerations()

    # Fig. 4.7-4.10: position, velocity and acceleration per robot and axis.
    robots = [("A", plan.robot_a, acc["a"])] + ([("B", plan.robot_b, acc["b"])] if plan.robots == 2 else [])
    fig, axes = plt.subplots(3, 2 * len(robots), figsize=(4 * len(robots) * 2 * 0.75, 7), sharex=True, squeeze=False)
    col = 0
    for name, p, a in robots:
        v = np.diff(p, axis=0, prepend=p[:1]) / T
        for k, axis in enumerate("XY"):
            axes[0, col].plot(t, p[:, k])
            axes[0, col].set_title(f"Robot {name} - {axis}")
            axes[1, col].plot(t, v[:, k])
            axes[2, col].plot(t, a[:, k], lw=0.8)
            axes[2, col].axhline(plan.amax, color="r", lw=0.6, ls="--")
            axes[2, col].axhline(-plan.amax, color="r", lw=0.6, ls="--")
            axes[2, col].set_xlabel("Time [s]")
            col += 1
    axes[0, 0].set_ylabel("Position [m]")
    axes[1, 0].set_ylabel("Velocity [m/s]")
    axes[2, 0].set_ylabel("Acceleration [m/s$^2$]")
    robots_text = f"{plan.robots} robot{'s' if plan.robots != 1 else ''}"
    fig.suptitle(f"{title}: {robots_text}, {plan.variant}, {plan.duration_s:.4f} s")
    files.append(save_figure(fig, out_dir / "trajectories.png"))

    # Fig. 4.11: cumulative contribution of robot A, only where the split varies: a flat line (the
    # default's 50/50 split, or robot B held still) says nothing the summary does not.
    da = np.linalg.norm(np.diff(plan.robot_a, axis=0), axis=1)
    dc = np.linalg.norm(np.diff(plan.relative, axis=0), axis=1)
    cum = np.cumsum(da) / np.maximum(np.cumsum(dc), 1e-300)
    if split_varies(cum):
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(t[1:], cum)
        lo, hi = plan.contribution_bounds
        ax.axhline(lo, color="r", lw=0.6, ls="--", label="contribution bounds (4.15)")
        ax.axhline(hi, color="r", lw=0.6, ls="--")
        ax.set_ylim(0, 1.05)
        ax.set_xlabel("Time [s]")
        ax.set_ylabel("Cumulative contribution of robot A")
        ax.legend(fontsize=8)
        files.append(save_figure(fig, out_dir / "contribution.png"))

    # Fig. 4.12-4.13: tangential cooperative velocity, with the limit curves at each sample's arc
    # length and the exact time-optimal profile under the same relative bounds.
    fig, ax = plt.subplots(figsize=(6, 3.5))
    t_mid = t[1:] - T / 2
    ax.plot(t_mid, dc / T, label="plan (chord / T)")
    curves = limit_curves(plan)
    if curves is not None:
        s_mid = 0.5 * (plan.s[1:] + plan.s[:-1])
        limit = np.interp(s_mid, curves["s_m"], curves["max_speed_m_s"])
        ax.plot(t_mid, np.where(np.isfinite(limit), limit, np.nan), "r:", lw=1.0,
                label="speed limit (curvature, axis vmax, feed)")
        ax.plot(curves["t_s"], curves["speed_m_s"], "k--", lw=0.7, label="exact time-optimal profile")
        top = float(np.nanmax(np.concatenate([dc / T, curves["speed_m_s"]]))) if len(dc) else 0.0
        if top > 0:
            ax.set_ylim(0, 1.25 * top)
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Tangential cooperative velocity [m/s]")
    ax.legend(fontsize=8)
    files.append(save_figure(fig, out_dir / "tangential_velocity.png"))

    # Fig. 4.14: the locus in the work space, and both robots' paths.
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot(plan.robot_a[:, 0], plan.robot_a[:, 1], label="robot A")
    if plan.robots == 2:
        ax.plot(plan.robot_b[:, 0], plan.robot_b[:, 1], label="robot B")
    rel = plan.robot_a - plan.robot_b + plan.robot_b[0]
    ax.plot(rel[:, 0], rel[:, 1], "k--", lw=0.8, label="relative motion (from B's start)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.legend(fontsize=8)
    files.append(save_figure(fig, out_dir / "workspace.png"))
    return files
