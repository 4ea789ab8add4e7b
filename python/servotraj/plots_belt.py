"""Plots of a belt plan, after thesis Figs. 2.10-2.12 (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path
from typing import List

from .plots_common import pyplot, save_figure


__all__ = ["write_plots", "PLOTS"]

#: File names write_plots produces.
PLOTS = ("motor.png", "load_error.png", "load_tracking.png")


def write_plots(out_dir: Path, result) -> List[Path]:
    """Write motor position/velocity/acceleration (Fig. 2.10), load position error near the end (Fig. 2.11)
    and load tracking (Fig. 2.12) for a :class:`servotraj.belt.BeltRun` into out_dir."""
    plt = pyplot()
    out_dir = Path(out_dir)
    s = result.summary()
    t = result.columns()["t"]
    ms = t * 1e3
    v = result.variants
    names = [n for n in ("compensated", "uncompensated", "shaped") if n in v]
    paths = []

    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for n in names:
        ax[0].plot(ms, v[n]["theta_m"], label=f"motor, {n}")
        ax[1].plot(ms, v[n]["omega_m"], label=n)
        ax[2].plot(ms, v[n]["alpha_m"], label=n)
    ax[0].plot(ms, result.columns()["r"], "k--", lw=1, label="reference r")
    ax[0].set_ylabel("motor angle [rad]")
    ax[1].set_ylabel("motor velocity [rad/s]")
    ax[2].set_ylabel("motor acceleration [rad/s²]")
    ax[2].set_xlabel("time [ms]")
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    ax[0].set_title("Motor position, velocity and acceleration (cf. thesis Fig. 2.10)")
    paths.append(save_figure(fig, out_dir / PLOTS[0]))

    fig, ax = plt.subplots(figsize=(8, 4))
    target = s["target_rad"]
    t_end = s["duration_s"]
    window = t >= t_end - 0.02
    for n in names:
        ax.plot(ms[window], (v[n]["theta_l"][window] - target) * 1e3, label=n)
    tol = s["params"]["tolerance"] * 1e3
    ax.axhline(tol, color="gray", lw=0.8, ls=":")
    ax.axhline(-tol, color="gray", lw=0.8, ls=":", label="tolerance")
    ax.axvline(t_end * 1e3, color="k", lw=0.8, ls="--", label="reference ends")
    # Symmetric log scale: linear within the tolerance band, logarithmic beyond, so the lag of the
    # uncompensated move and the settling of the compensated one share one plot.
    ax.set_yscale("symlog", linthresh=tol)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("load position error θL − target [mrad]")
    ax.set_title("Load position error near the end (cf. thesis Fig. 2.11)")
    ax.legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / PLOTS[1]))

    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax[0].plot(ms, result.columns()["r"], "k--", lw=1, label="reference r")
    ax[0].plot(ms, result.columns()["u"], lw=1, label=f"input u ({s['input']})")
    for n in names:
        ax[0].plot(ms, v[n]["theta_l"], label=f"load, {n}")
        ax[1].plot(ms, v[n]["theta_l"] - result.columns()["r"], label=n)
    ax[0].set_ylabel("angle [rad]")
    ax[1].set_ylabel("θL − r [rad]")
    ax[1].set_xlabel("time [ms]")
    ax[0].legend(fontsize=8)
    ax[1].legend(fontsize=8)
    ax[0].set_title("Load tracking (cf. thesis Fig. 2.12)")
    paths.append(save_figure(fig, out_dir / PLOTS[2]))
    return paths
