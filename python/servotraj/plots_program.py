"""Figures of a whole-program plan: the path coloured by speed, speed over time against the feed
caps, and where the time goes block by block (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path
from typing import List, Tuple

import numpy as np

from .plots_common import pyplot, save_figure

__all__ = ["write_plots", "speed_envelope", "MAX_DRAWN"]

_KIND_COLOUR = {"contour": "tab:blue", "rapid": "tab:orange", "dwell": "tab:green", "stop": "tab:red",
                "end": "tab:gray"}
# More segments than this are thinned for drawing only (the files keep every sample).
_MAX_DRAWN = 60_000
#: The same, public: the program's plot series are thinned to it as the plan is scanned (program._scan).
MAX_DRAWN = _MAX_DRAWN
#: Shades of the speed colour map (matplotlib's viridis has 256).
_SHADES = 256


def speed_envelope(speed: np.ndarray, max_drawn: int = _MAX_DRAWN) -> Tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Steps' speeds thinned for drawing only, honestly: (stride, first step of each piece, the
    fastest and the slowest step of each piece), each piece standing for ``stride`` steps so that
    at most ``max_drawn`` are drawn and no peak is drawn away (sampling every stride-th step did)."""
    stride = max(1, int(np.ceil(len(speed) / max_drawn)))
    starts = np.arange(0, len(speed), stride)
    if not speed.size:
        return stride, starts, speed, speed
    return stride, starts, np.maximum.reduceat(speed, starts), np.minimum.reduceat(speed, starts)


def write_plots(plan, out_dir: Path) -> List[Path]:
    """Write program_path.png, program_speed.png and program_blocks.png into ``out_dir``."""
    plt = pyplot()
    from matplotlib.collections import LineCollection

    out_dir = Path(out_dir)
    files: List[Path] = []
    name = plan.program.path.name
    # The series thinned as the plan was scanned (speed_envelope's pieces: every extreme kept), not
    # the samples: a long program's are millions.
    series = plan.plot_series()
    stride, fastest, slowest = series.stride, series.fastest, series.slowest
    pts = series.points  # m, like every plot and animation

    fig, ax = plt.subplots(figsize=(8, 6.5))
    if len(pts) > 1:
        # One polyline per run of pieces in the same one of the colour map's 256 colours: the picture
        # of one LineCollection segment per piece (the colour map has no finer shades), drawn as tens
        # of paths instead of tens of thousands.
        lo, hi = float(fastest.min()), float(fastest.max())
        width = (hi - lo) / _SHADES if hi > lo else 1.0
        shade = np.clip(((fastest - lo) / width).astype(int), 0, _SHADES - 1)
        cuts = np.concatenate([[0], np.nonzero(np.diff(shade))[0] + 1, [len(shade)]])
        runs = [pts[a:b + 1] for a, b in zip(cuts[:-1], cuts[1:])]
        lc = LineCollection(runs, cmap="viridis", linewidths=1.0)
        lc.set_array(lo + (shade[cuts[:-1]] + 0.5) * width)
        lc.set_clim(lo, hi if hi > lo else lo + 1e-12)
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, label="tool speed relative to the workpiece [m/s]")
    ax.autoscale()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_title(f"{name}: path coloured by speed")
    files.append(save_figure(fig, out_dir / "program_path.png"))

    fig, ax = plt.subplots(figsize=(10, 4.5))
    tt = series.t
    if stride > 1:
        line, = ax.plot(tt, fastest, lw=0.7, label=f"speed (chord / T): fastest and slowest of each {stride} steps")
        ax.plot(tt, slowest, lw=0.7, color=line.get_color())
    else:
        ax.plot(tt, fastest, lw=0.7, label="speed (chord / T)")
    cap = series.cap
    feed = series.feed
    finite = np.isfinite(cap)
    # A rapid's cap is the machine's speed limit along it, not an F: labelled apart.
    ax.plot(tt, np.where(finite & feed, cap, np.nan), lw=0.9, color="r", ls="--", label="feed cap F (XY)")
    if (finite & ~feed).any():
        ax.plot(tt, np.where(finite & ~feed, cap, np.nan), lw=0.9, color="0.4", ls=":",
                label="machine's speed limit (rapids)")
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Speed [m/s]")
    ax.set_title(f"{name}: speed against the feed caps")
    ax.legend(loc="upper right")
    files.append(save_figure(fig, out_dir / "program_speed.png"))

    fig, ax = plt.subplots(figsize=(10, 4.5))
    blocks = plan.blocks
    x = np.arange(len(blocks))
    ax.bar(x, [b.duration_s for b in blocks], color=[_KIND_COLOUR.get(b.kind, "k") for b in blocks], width=0.85)
    ax.plot(x, [b.limit_s for b in blocks], "k_", ms=8, label="limit")
    for kind, colour in _KIND_COLOUR.items():
        total = sum(b.duration_s for b in blocks if b.kind == kind)
        if total > 0:
            ax.bar([], [], color=colour, label=f"{kind}: {total:.3g} s")
    ax.set_xlabel("block (program order)")
    ax.set_ylabel("time [s]")
    ax.set_title(f"{name}: where the time goes ({plan.duration_s:.4g} s, limit {plan.limit_s:.4g} s)")
    ax.legend(loc="upper right", fontsize=8)
    files.append(save_figure(fig, out_dir / "program_blocks.png"))
    return files
