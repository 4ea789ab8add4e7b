"""Figures of a whole-program plan: the path coloured by speed, speed over time against the feed
caps, and where the time goes block by block (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path
from typing import List

import numpy as np

__all__ = ["write_plots"]

_KIND_COLOUR = {"contour": "tab:blue", "rapid": "tab:orange", "dwell": "tab:green", "stop": "tab:red",
                "end": "tab:gray"}
# More segments than this are thinned for drawing only (the files keep every sample).
_MAX_DRAWN = 60_000


def write_plots(plan, out_dir: Path) -> List[Path]:
    """Write program_path.png, program_speed.png and program_blocks.png into ``out_dir``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    out_dir = Path(out_dir)
    files: List[Path] = []
    name = plan.program.path.name
    T = plan.machine.sample_time_s
    c = plan.relative  # m, like every plot and animation
    speed = np.linalg.norm(np.diff(plan.relative, axis=0), axis=1) / T
    stride = max(1, int(np.ceil(len(speed) / _MAX_DRAWN)))

    fig, ax = plt.subplots(figsize=(8, 6.5))
    pts = c[::stride]
    if len(pts) > 1:
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        sp = speed[::stride][: len(segs)]
        lc = LineCollection(segs, cmap="viridis", linewidths=1.0)
        lc.set_array(sp)
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, label="tool speed relative to the workpiece [m/s]")
    ax.autoscale()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_title(f"{name}: path coloured by speed")
    fig.tight_layout()
    files.append(out_dir / "program_path.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(10, 4.5))
    tt = plan.t[1:][::stride]
    ax.plot(tt, speed[::stride], lw=0.7, label="speed (chord / T)")
    cap = plan.cap[1:][::stride]
    finite = np.isfinite(cap)
    ax.plot(tt, np.where(finite, cap, np.nan), lw=0.9, color="r", ls="--", label="feed cap F (XY)")
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Speed [m/s]")
    ax.set_title(f"{name}: speed against the feed caps")
    ax.legend(loc="upper right")
    fig.tight_layout()
    files.append(out_dir / "program_speed.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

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
    fig.tight_layout()
    files.append(out_dir / "program_blocks.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    return files
