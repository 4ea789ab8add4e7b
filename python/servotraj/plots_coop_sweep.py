"""heatmap.png of ``servotraj coop-sweep``: the speed-up and the pair's time over robot B's base."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np

from .plots_common import pyplot, save_figure

# The result is servotraj.coop_sweep.SweepResult; not imported here, so that the two modules do not
# import each other (coop_sweep imports this one to draw).
SweepResult = Any

__all__ = ["write_heatmap", "grid_arrays"]


def _edges(centres: List[float]) -> np.ndarray:
    c = np.asarray(centres, float)
    if len(c) == 1:
        return np.array([c[0] - 0.005, c[0] + 0.005])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def grid_arrays(result: SweepResult) -> Dict[str, np.ndarray]:
    """Per base cell (rows: base Y, columns: base X): the best speed-up over the start points, the
    pair's time there, and whether any start point has a plan / every plan verified."""
    sw = result.settings["sweep"]
    xs, ys = sw["base_x"].values(), sw["base_y"].values()
    speed = np.full((len(ys), len(xs)), np.nan)
    pair = np.full_like(speed, np.nan)
    planned = np.zeros(speed.shape, bool)
    unverified = np.zeros(speed.shape, bool)
    per_start = len(xs) * len(ys)
    for c in result.cells:
        k = c["index"] % per_start
        i, j = divmod(k, len(xs))
        if c["pair_s"] is not None:
            planned[i, j] = True
            su = c["speedup_vs_best_single"]
            if su is not None and not (su <= speed[i, j]):
                speed[i, j], pair[i, j] = su, c["pair_s"]
            elif np.isnan(pair[i, j]):
                pair[i, j] = c["pair_s"]
        if not c["verified"]:
            unverified[i, j] = True
    return {"x": np.asarray(xs), "y": np.asarray(ys), "speedup": speed, "pair_s": pair, "planned": planned,
            "unverified": unverified & planned}


def write_heatmap(path: Path, result: SweepResult) -> Path:
    """Two maps over B's base: speed-up (best single arm / pair) and the pair's minimum time; cells
    without a pair plan are grey with an x, cells with a plan that not every check passed a red square,
    and the reference placement ([robot_b] base) a star; on grids up to 12 x 12 each cell's value too."""
    plt = pyplot()

    g = grid_arrays(result)
    ex, ey = _edges(list(g["x"])), _edges(list(g["y"]))
    starts = len(result.start_points())
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5))
    panels: Tuple[Tuple[str, str, str], ...] = (
        ("speedup", "speed-up: best single arm / pair" + (f" (best of {starts} starts)" if starts > 1 else ""),
         "RdYlGn"),
        ("pair_s", "the pair's minimum time (s)", "viridis_r"))
    base = result.settings["robot_b"]["base"]
    for ax, (key, title, cmap) in zip(axes, panels):
        ax.set_facecolor("0.85")
        values = np.ma.masked_invalid(g[key])
        kwargs = {}
        if key == "speedup" and values.count():
            lo, hi = float(values.min()), float(values.max())
            if lo < 1 < hi:  # some cells each way: 1 (no gain) at the middle of a diverging map
                span = max(1 - lo, hi - 1)
                kwargs = {"vmin": 1 - span, "vmax": 1 + span}
            else:  # one side only: its own range, so that the differences show
                cmap = "Greens" if lo >= 1 else "Reds_r"
        mesh = ax.pcolormesh(ex, ey, values, cmap=cmap, shading="flat", **kwargs)
        fig.colorbar(mesh, ax=ax, shrink=0.85)
        if len(g["x"]) <= 12 and len(g["y"]) <= 12:  # few cells: their values too
            fmt = "{:.2f}" if key == "speedup" else "{:.3f}"
            dy = 0.3 * (ey[1] - ey[0])
            for i, y in enumerate(g["y"]):
                for j, x in enumerate(g["x"]):
                    if np.isfinite(g[key][i, j]):
                        under_star = abs(x - base[0]) < 1e-9 and abs(y - base[1]) < 1e-9
                        ax.text(x, y - (dy if under_star else 0.0), fmt.format(g[key][i, j]), ha="center",
                                va="center", fontsize=7,
                                bbox={"facecolor": "white", "alpha": 0.6, "lw": 0, "pad": 1})
        yy, xx = np.nonzero(~g["planned"])
        if len(xx):
            ax.plot(g["x"][xx], g["y"][yy], "x", color="0.35", ms=6, label="no pair plan")
        yy, xx = np.nonzero(g["unverified"])
        if len(xx):
            ax.plot(g["x"][xx], g["y"][yy], "s", mfc="none", mec="r", mew=1.5, ms=16, label="a plan failed its check")
        ax.plot([base[0]], [base[1]], "*", color="w", mec="k", ms=14, label="reference placement")
        ax.set_xlim(ex[0], ex[-1])
        ax.set_ylim(ey[0], ey[-1])
        ax.set_aspect("equal")
        ax.set_xlabel("robot B base X (m)")
        ax.set_ylabel("robot B base Y (m)")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, frameon=False)
    s = result.summary()
    fig.suptitle(f"coop-sweep: {s['planned']} of {s['cells']} cells planned, {s['pair_faster']} with the pair "
                 f"faster than the best single arm", fontsize=11)
    return save_figure(fig, path, dpi=100, bbox_inches="tight")  # "tight": the legends below the maps too
