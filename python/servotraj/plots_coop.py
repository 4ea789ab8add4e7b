"""PNG figures of a cooperative plan, after thesis Figs. 3.9-3.15 (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path
from typing import List

import numpy as np

from .plots_common import pyplot, save_figure

__all__ = ["write_plots"]


def write_plots(out_dir: Path, result) -> List[Path]:
    """Write coop_joints.png (Figs. 3.9-3.10), coop_accel.png (3.12), coop_locus.png (3.13),
    coop_mono.png (3.14: the single-arm baselines) and coop_errors.png (3.15) into ``out_dir``."""
    plt = pyplot()

    out_dir = Path(out_dir)
    files: List[Path] = []
    r, s = result.raw, result.settings
    T, ts = s["cooperative"]["segment_time"], s["cooperative"]["sample_time"]
    t, q = r.t_s, r.q
    tk = np.arange(len(r.search.knots_a)) * T
    knots = np.column_stack([r.search.knots_a, r.search.knots_b])
    names = ["alpha_A", "beta_A", "alpha_B", "beta_B"]

    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for j, ax in enumerate(axes.flat):
        ax.plot(t, q[:, j], label="fine level (quartic, Ts)")
        ax.plot(tk, knots[:, j], "o", ms=3, label="knots (T)")
        ax.set_title(names[j])
        ax.set_ylabel("rad")
    axes[1, 0].set_xlabel("t (s)")
    axes[1, 1].set_xlabel("t (s)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Joint trajectories, coarse and fine level (Figs. 3.9, 3.10)")
    files.append(save_figure(fig, out_dir / "coop_joints.png"))

    acc = np.diff(np.concatenate([q[:1], q, q[-1:]]), 2, axis=0) / ts ** 2
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    lims = [s["robot_a"]["joint_accel_limit"]] * 2 + [s["robot_b"]["joint_accel_limit"]] * 2
    for j, ax in enumerate(axes.flat):
        ax.plot(t, acc[:, j], lw=0.8)
        for m, style in ((1, ":"), (3, "--")):
            ax.axhline(m * lims[j], color="r", ls=style, lw=0.8)
            ax.axhline(-m * lims[j], color="r", ls=style, lw=0.8)
        ax.set_title(f"{names[j]}'' (f dotted, 3f dashed)")
        ax.set_ylabel("rad/s^2")
    fig.suptitle("Sampled joint accelerations (Fig. 3.12)")
    files.append(save_figure(fig, out_dir / "coop_accel.png"))

    obj, sim, single = r.objective, r.pc_sim, r.single_p_sim
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.8))
    axes[0].plot(t, obj[:, 0], "k", label="objective X")
    axes[0].plot(t, sim[:, 0], "--", label="cooperative, simulated X")
    axes[0].plot(t, obj[:, 1], "k", label="objective Y")
    axes[0].plot(t, sim[:, 1], "--", label="cooperative, simulated Y")
    axes[0].set_xlabel("t (s)")
    axes[0].set_ylabel("position (m)")
    # Legends below the axes: inside, they covered the S and the axis labels.
    below = dict(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False)
    axes[0].legend(ncol=2, **below)
    for ax, (data, label) in zip(axes[1:], ((sim, "cooperative"), (single, "single arm A, equal time"))):
        ax.plot(obj[:, 0], obj[:, 1], "k", label="objective")
        ax.plot(data[:, 0], data[:, 1], "--", label=f"{label}, simulated")
        ax.set_aspect("equal")
        ax.set_xlabel("X (m)")
        ax.set_ylabel("Y (m)")
        ax.legend(**below)
    fig.suptitle("Objective and simulated cooperative trajectories (Fig. 3.13)")
    files.append(save_figure(fig, out_dir / "coop_locus.png"))

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for k, ax in enumerate(axes):
        ax.plot(t, (sim[:, k] - obj[:, k]) * 1e3, label="cooperative")
        ax.plot(t, (single[:, k] - obj[:, k]) * 1e3, label="single arm A")
        ax.set_ylabel(f"error in {'XY'[k]} (mm)")
        ax.legend(fontsize=8)
    axes[1].set_xlabel("t (s)")
    fig.suptitle("Simulated error, single arm against cooperative, equal time (Fig. 3.15)")
    files.append(save_figure(fig, out_dir / "coop_errors.png"))

    if r.has_baselines:
        fa = s["robot_a"]["joint_accel_limit"]
        fig, axes = plt.subplots(2, 1, figsize=(10, 7))
        for label, tr in (("knot-level f + quartic", r.mono_a.knot_rule),
                          ("3f on the samples", r.mono_a.sampled_rule),
                          ("Appendix E literal", r.thesis_a.trajectory)):
            qq = tr.q
            axes[0].plot(tr.t_s, qq[:, 0], label=f"alpha, {label} ({tr.duration_s:.2f} s)")
            a = np.diff(np.concatenate([qq[:1], qq, qq[-1:]]), 2, axis=0) / ts ** 2
            axes[1].plot(tr.t_s, np.abs(a).max(axis=1), lw=0.7, label=label)
        axes[1].axhline(3 * fa, color="r", ls="--", lw=0.8, label="3f")
        axes[1].set_ylim(0, 6 * fa)
        axes[0].set_ylabel("rad")
        axes[1].set_ylabel("max |joint acc| (rad/s^2)")
        axes[1].set_xlabel("t (s)")
        axes[0].legend(fontsize=7)
        axes[1].legend(fontsize=7)
        fig.suptitle("Single arm (robot A) at minimum time (Fig. 3.14, App. E)")
        files.append(save_figure(fig, out_dir / "coop_mono.png"))
    return files
