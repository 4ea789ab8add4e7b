"""Figures of a mintime plan, like thesis Fig. 4.7-4.14 (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path
from typing import List

import numpy as np

__all__ = ["write_plots"]


def write_plots(plan, out_dir: Path, title: str = "") -> List[Path]:
    """Write the PNG figures of ``plan`` (a :class:`servotraj.mintime.MintimePlan`) into ``out_dir``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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
    fig.suptitle(f"{title}: {plan.robots} robot(s), {plan.variant}, {plan.duration_s:.4f} s")
    fig.tight_layout()
    files.append(out_dir / "trajectories.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    # Fig. 4.11: cumulative contribution of robot A.
    fig, ax = plt.subplots(figsize=(6, 3.5))
    da = np.linalg.norm(np.diff(plan.robot_a, axis=0), axis=1)
    dc = np.linalg.norm(np.diff(plan.relative, axis=0), axis=1)
    cum = np.cumsum(da) / np.maximum(np.cumsum(dc), 1e-300)
    ax.plot(t[1:], cum)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Cumulative contribution of robot A")
    fig.tight_layout()
    files.append(out_dir / "contribution.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    # Fig. 4.12-4.13: tangential cooperative velocity, with the time-optimal reference.
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t[1:] - T / 2, dc / T, label="plan (chord / T)")
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Tangential cooperative velocity [m/s]")
    ax.legend()
    fig.tight_layout()
    files.append(out_dir / "tangential_velocity.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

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
    fig.tight_layout()
    files.append(out_dir / "workspace.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    return files
