"""Animated GIFs of a written plan: the machines moving and the relative path being traced.

- A ``coop`` plan (thesis Ch. 3): both planar arms with their links, drawn from the joint angles
  and link lengths in the plan, their end effectors, and the S locus traced by their relative
  motion.
- A ``mintime`` plan (thesis Ch. 4): two Cartesian robots, robot A carrying the tool and robot B
  carrying the workpiece. The ink the tool leaves on the moving workpiece is the relative path.

- A ``program`` plan (``servotraj program``, a whole G-code program): drawn as a mintime plan.

Everything is read back from the plan folder (trajectory.csv and summary.json), so an animation
shows what was written, not what the planner held in memory. Frames are spread evenly in time
and capped (120 by default) so a GIF takes seconds to write; the title gives the playback speed.

trajectory.csv is read a few MB at a time (:func:`decimated_columns`), up to
io.MAX_STREAMED_PLAN_BYTES, and at most :data:`MAX_ANIMATED_SAMPLES` of its rows are kept: every
k-th, k the least power of two that keeps that few, and the last. A plan within that count is
drawn from all its samples; a longer one (a whole program of hours) from those rows, so its frames
fall on kept rows (within k samples of the evenly spaced times) and its paths are drawn through
every k-th sample (a 13 h program's 23.5 M samples at T = 2 ms: k = 512, one point each 1.02 s of motion).
"""
from __future__ import annotations

import contextlib
import os
import signal
import threading

from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import numpy as np

from .errors import InputError

__all__ = ["animate_dir", "animate_coop", "animate_mintime", "frame_indices", "arm_elbows", "decimated_columns",
           "DEFAULT_FPS", "DEFAULT_MAX_FRAMES", "ANIMATED_PLANNERS", "MAX_ANIMATED_SAMPLES"]

#: Frames per second of the GIF when none is given.
DEFAULT_FPS = 20
#: Upper bound on the number of frames when none is given.
DEFAULT_MAX_FRAMES = 120
#: Planners whose plan folders can be animated.
ANIMATED_PLANNERS = ("coop", "mintime", "program")
#: Most rows of trajectory.csv kept for an animation (the others are skipped as they are read).
MAX_ANIMATED_SAMPLES = 1 << 16

_COOP_COLUMNS = ("t", "alpha_a", "beta_a", "alpha_b", "beta_b", "xa", "ya", "xb", "yb", "xc", "yc")
_MINTIME_COLUMNS = ("t", "xa", "ya", "xb", "yb", "xc", "yc")
_COLOR_A, _COLOR_B, _COLOR_PATH = "#1f77b4", "#d62728", "#2ca02c"


def frame_indices(t: np.ndarray, fps: int, max_frames: int, min_frames: int = 40) -> np.ndarray:
    """Sample indices for the frames: evenly spaced in time, first and last sample included.

    Real time would need ``duration * fps`` frames; the count is clamped to
    ``[min_frames, max_frames]`` (and to the number of samples), so short moves play slowed down
    and long ones sped up.
    """
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        raise InputError("trajectory.csv: no samples to animate")
    if fps <= 0 or max_frames < 2:
        raise InputError(f"animation: need fps > 0 and at least 2 frames, got fps={fps}, frames={max_frames}")
    duration = float(t[-1] - t[0])
    n = int(round(duration * fps)) + 1
    n = max(min(n, max_frames), min(min_frames, max_frames))
    n = min(n, t.size)
    times = np.linspace(t[0], t[-1], n)
    idx = np.searchsorted(t, times, side="left")
    idx = np.clip(idx, 0, t.size - 1)
    return np.unique(idx)


def arm_elbows(base: Sequence[float], links: Sequence[float], mirrored: bool, alpha: np.ndarray,
               ee_x: np.ndarray, ee_y: np.ndarray) -> np.ndarray:
    """Elbow positions (n x 2, common frame) of a planar two-link arm whose end effector is at ee.

    The elbow is where the circle of radius l2 about the base meets the circle of radius l3 about
    the end effector, on the side that the shoulder angle alpha (3.12: measured from the arm's +y
    axis, x mirrored for a mirrored arm) points to. The drawn links therefore end exactly at the
    written end-effector positions.
    """
    bx, by = float(base[0]), float(base[1])
    l2, l3 = float(links[0]), float(links[1])
    sx = -1.0 if mirrored else 1.0
    guess = np.column_stack([bx + sx * l2 * np.sin(alpha), by + l2 * np.cos(alpha)])
    dx, dy = np.asarray(ee_x) - bx, np.asarray(ee_y) - by
    d = np.hypot(dx, dy)
    d_safe = np.where(d > 1e-12, d, 1e-12)
    along = (l2 ** 2 - l3 ** 2 + d ** 2) / (2 * d_safe)
    h = np.sqrt(np.clip(l2 ** 2 - along ** 2, 0.0, None))
    ux, uy = dx / d_safe, dy / d_safe
    px, py = bx + along * ux, by + along * uy
    cand1 = np.column_stack([px - h * uy, py + h * ux])
    cand2 = np.column_stack([px + h * uy, py - h * ux])
    pick1 = np.sum((cand1 - guess) ** 2, axis=1) <= np.sum((cand2 - guess) ** 2, axis=1)
    return np.where(pick1[:, None], cand1, cand2)


def _require(columns: Mapping[str, np.ndarray], names: Sequence[str], planner: str) -> None:
    missing = [n for n in names if n not in columns]
    if missing:
        raise InputError(f"trajectory.csv: a {planner} plan needs the columns {', '.join(missing)}")


def _robot(summary: Mapping[str, Any], name: str) -> Dict[str, Any]:
    try:
        robot = summary["robots"][name]
        links = [float(v) for v in robot["links"]]
        base = [float(v) for v in robot["base"]]
        mirrored = bool(robot.get("mirrored", False))
    except (KeyError, TypeError, ValueError, IndexError):
        raise InputError(f"summary.json: robots.{name} needs links, base and mirrored to draw the arm") from None
    if len(links) != 2 or len(base) != 2:
        raise InputError(f"summary.json: robots.{name}: expected 2 links and a 2-D base")
    return {"links": links, "base": base, "mirrored": mirrored}


def _save(fig: Any, update: Callable[[int], Sequence[Any]], n_frames: int, out: Path, fps: int,
          quiet: bool) -> Path:
    from matplotlib import animation

    from .progress import progress

    class _CanvasPillowWriter(animation.PillowWriter):
        """The pillow writer, taking each frame from the canvas that FuncAnimation has just drawn.

        The stock writer draws every frame a second time through savefig; this halves the work.
        """

        def grab_frame(self, **savefig_kwargs):
            canvas = self.fig.canvas
            from PIL import Image

            size = canvas.get_width_height()
            self._frames.append(Image.frombuffer("RGBA", size, canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
                                .convert("RGB"))

    partial = _partial_beside(out)
    anim = animation.FuncAnimation(fig, update, frames=n_frames, blit=False, repeat=False)

    try:
        with progress(n_frames, f"animate {out.name}", quiet=quiet, unit="frame") as bar, \
                _signals_between_frames() as deliver:
            def frame_done(i: int, n: int) -> None:
                deliver()
                bar(i + 1, n)

            anim.save(str(partial), writer=_CanvasPillowWriter(fps=fps), progress_callback=frame_done)
            deliver()
        os.replace(partial, out)
    except OSError as e:
        raise InputError(f"--out {out}: cannot write: {e.strerror or e}") from None
    finally:
        partial.unlink(missing_ok=True)  # also on Ctrl-C and SIGTERM
    return out


@contextlib.contextmanager
def _signals_between_frames():
    """Hold Ctrl-C and SIGTERM while matplotlib draws a frame and deliver them between frames: raised
    inside its drawing, the interrupt surfaced as an unrelated error ("ValueError: Invalid bounding
    box") and a traceback instead of exit 130. Yields the function that delivers a held signal."""
    if threading.current_thread() is not threading.main_thread():
        yield lambda: None
        return
    held: List[int] = []
    previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}

    def restore() -> None:
        for sig, handler in previous.items():
            signal.signal(sig, handler)

    def deliver() -> None:
        if not held:
            return
        restore()
        handler = previous[held[0]]
        if callable(handler):
            handler(held[0], None)  # Python's SIGINT handler or the CLI's SIGTERM one: they raise
        if held[0] == signal.SIGINT:
            raise KeyboardInterrupt
        os.kill(os.getpid(), held[0])  # default action

    for sig in previous:
        signal.signal(sig, lambda sig, frame: held.append(sig))
    try:
        yield deliver
    finally:
        restore()


def _partial_beside(out: Path) -> Path:
    """A fresh, short-named file beside ``out`` to render into (two runs never share one), after
    checking that ``out`` can be a file there; InputError otherwise."""
    import tempfile

    if out.is_dir():
        raise InputError(f"--out {out}: is a folder; give a file name ending in .gif")
    if out.parent.exists() and not out.parent.is_dir():
        raise InputError(f"--out {out}: {out.parent} is not a folder")
    if len(out.name.encode()) > 255:
        raise InputError(f"--out {out}: the name is longer than 255 bytes")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".st-partial-{os.getpid()}-", suffix=".gif", dir=out.parent)
    except OSError as e:
        raise InputError(f"--out {out}: cannot write there: {e.strerror or e}") from None
    os.close(fd)
    return Path(name)


def _figure():
    # A bare Agg figure, not pyplot: no global backend switch and nothing to close.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.0, 4.2), dpi=80)
    FigureCanvasAgg(fig)
    ax_ws, ax_rel = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.35, 1.0]})
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.12, top=0.84, wspace=0.25)
    return fig, ax_ws, ax_rel


def _relative_axes(ax: Any, xc: np.ndarray, yc: np.ndarray, title: str):
    ax.plot(xc, yc, color="0.82", lw=3, zorder=1, label="whole path")
    (traced,) = ax.plot([], [], color=_COLOR_PATH, lw=2, zorder=2, label="traced so far")
    (head,) = ax.plot([], [], "o", color=_COLOR_PATH, ms=6, zorder=3)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("xc [m]")
    ax.set_ylabel("yc [m]")
    ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    return traced, head


def _speed_note(t: np.ndarray, n_frames: int, fps: int) -> float:
    playback = n_frames / fps
    duration = float(t[-1] - t[0])
    return duration / playback if playback > 0 else 1.0


def animate_coop(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any], out: Path | str,
                 fps: int = DEFAULT_FPS, max_frames: int = DEFAULT_MAX_FRAMES, quiet: bool = True) -> Path:
    """Write a GIF of two arms drawing the locus of a coop plan (columns as in trajectory.csv)."""
    _require(columns, _COOP_COLUMNS, "coop")
    ra, rb = _robot(summary, "a"), _robot(summary, "b")
    t = np.asarray(columns["t"], dtype=float)
    idx = frame_indices(t, fps, max_frames)
    ea = arm_elbows(ra["base"], ra["links"], ra["mirrored"], columns["alpha_a"], columns["xa"], columns["ya"])
    eb = arm_elbows(rb["base"], rb["links"], rb["mirrored"], columns["alpha_b"], columns["xb"], columns["yb"])
    xa, ya, xb, yb = (np.asarray(columns[k], dtype=float) for k in ("xa", "ya", "xb", "yb"))
    xc, yc = np.asarray(columns["xc"], dtype=float), np.asarray(columns["yc"], dtype=float)

    fig, ax, ax_rel = _figure()
    pts_x = np.concatenate([xa, xb, ea[:, 0], eb[:, 0], [ra["base"][0], rb["base"][0]]])
    pts_y = np.concatenate([ya, yb, ea[:, 1], eb[:, 1], [ra["base"][1], rb["base"][1]]])
    pad = 0.05 * max(np.ptp(pts_x), np.ptp(pts_y), 1e-3)
    ax.set_xlim(pts_x.min() - pad, pts_x.max() + pad)
    ax.set_ylim(min(pts_y.min(), 0.0) - pad, pts_y.max() + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m] (common frame)")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.4, alpha=0.6)
    for r, c, name in ((ra, _COLOR_A, "A"), (rb, _COLOR_B, "B")):
        ax.plot([r["base"][0]], [r["base"][1]], "s", color=c, ms=9)
        ax.annotate(f"robot {name}", (r["base"][0], r["base"][1]), textcoords="offset points", xytext=(0, -14),
                    ha="center", fontsize=8, color=c)
    (arm_a,) = ax.plot([], [], "-o", color=_COLOR_A, lw=3, ms=4)
    (arm_b,) = ax.plot([], [], "-o", color=_COLOR_B, lw=3, ms=4)
    (trail_a,) = ax.plot([], [], color=_COLOR_A, lw=1, alpha=0.6)
    (trail_b,) = ax.plot([], [], color=_COLOR_B, lw=1, alpha=0.6)
    traced, head = _relative_axes(ax_rel, xc, yc, "relative path of the end effectors")
    speed = _speed_note(t, len(idx), fps)
    title = fig.suptitle("", fontsize=10)

    def update(i: int):
        k = idx[i]
        arm_a.set_data([ra["base"][0], ea[k, 0], xa[k]], [ra["base"][1], ea[k, 1], ya[k]])
        arm_b.set_data([rb["base"][0], eb[k, 0], xb[k]], [rb["base"][1], eb[k, 1], yb[k]])
        trail_a.set_data(xa[:k + 1], ya[:k + 1])
        trail_b.set_data(xb[:k + 1], yb[:k + 1])
        traced.set_data(xc[:k + 1], yc[:k + 1])
        head.set_data([xc[k]], [yc[k]])
        title.set_text(f"two arms (thesis Ch. 3): t = {t[k]:.2f} s of {t[-1]:.2f} s, played at {speed:.2g}x")
        return arm_a, arm_b, trail_a, trail_b, traced, head, title

    return _save(fig, update, len(idx), Path(out), fps, quiet)


def animate_mintime(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any], out: Path | str,
                    fps: int = DEFAULT_FPS, max_frames: int = DEFAULT_MAX_FRAMES, quiet: bool = True) -> Path:
    """Write a GIF of the tool (robot A) drawing on the workpiece (robot B) for a mintime plan."""
    _require(columns, _MINTIME_COLUMNS, "mintime")
    import matplotlib.patches as patches

    t = np.asarray(columns["t"], dtype=float)
    idx = frame_indices(t, fps, max_frames)
    xa, ya, xb, yb, xc, yc = (np.asarray(columns[k], dtype=float) for k in _MINTIME_COLUMNS[1:])
    # The point of the workpiece under the tool, in the frame of the workpiece at its start.
    ux, uy = xa - (xb - xb[0]), ya - (yb - yb[0])
    fig, ax, ax_rel = _figure()
    span = max(np.ptp(ux), np.ptp(uy), 1e-3)  # m, like every plot
    pad = 0.15 * span
    plate0 = (ux.min() - pad, uy.min() - pad, np.ptp(ux) + 2 * pad, np.ptp(uy) + 2 * pad)
    all_x = np.concatenate([xa, plate0[0] + (xb - xb[0]), plate0[0] + plate0[2] + (xb - xb[0])])
    all_y = np.concatenate([ya, plate0[1] + (yb - yb[0]), plate0[1] + plate0[3] + (yb - yb[0])])
    margin = 0.08 * max(np.ptp(all_x), np.ptp(all_y), 1e-3)
    ax.set_xlim(all_x.min() - margin, all_x.max() + margin)
    ax.set_ylim(all_y.min() - margin, all_y.max() + margin)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m] (common frame)")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.4, alpha=0.6)
    plate = patches.Rectangle(plate0[:2], plate0[2], plate0[3], facecolor="#f3e6c8", edgecolor=_COLOR_B, lw=1.5,
                              zorder=1, label="workpiece (robot B)")
    ax.add_patch(plate)
    (ink,) = ax.plot([], [], color=_COLOR_PATH, lw=2, zorder=2, label="ink on the workpiece")
    (rail_x,) = ax.plot([], [], color=_COLOR_A, lw=0.8, ls="--", zorder=3)
    (rail_y,) = ax.plot([], [], color=_COLOR_A, lw=0.8, ls="--", zorder=3)
    (tool,) = ax.plot([], [], "v", color=_COLOR_A, ms=10, zorder=4, label="tool (robot A)")
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, fontsize=7, frameon=False,
              handlelength=1.5, columnspacing=1.0)
    traced, head = _relative_axes(ax_rel, xc, yc, "relative path: tool on workpiece")
    speed = _speed_note(t, len(idx), fps)
    robots = summary.get("robots", 2)
    locus = summary.get("locus", "")
    if isinstance(locus, Mapping):  # loci.locus_spec: {"locus": ..., "fillet_m": ...}
        locus = locus.get("locus", "")
    locus = Path(str(locus or "")).name.upper() if len(str(locus or "")) > 1 else str(locus or "").upper()
    title = fig.suptitle("", fontsize=10)
    x_lo, x_hi = ax.get_xlim()
    y_lo, y_hi = ax.get_ylim()

    def update(i: int):
        k = idx[i]
        sx, sy = xb[k] - xb[0], yb[k] - yb[0]
        plate.set_xy((plate0[0] + sx, plate0[1] + sy))
        ink.set_data(ux[:k + 1] + sx, uy[:k + 1] + sy)
        tool.set_data([xa[k]], [ya[k]])
        rail_x.set_data([x_lo, x_hi], [ya[k], ya[k]])
        rail_y.set_data([xa[k], xa[k]], [y_lo, y_hi])
        traced.set_data(xc[:k + 1], yc[:k + 1])
        head.set_data([xc[k]], [yc[k]])
        title.set_text(f"{robots} Cartesian robot{'s' if robots != 1 else ''} (thesis Ch. 4) {locus}: "
                       f"t = {t[k]:.3f} s of {t[-1]:.3f} s, played at {speed:.2g}x")
        return plate, ink, tool, rail_x, rail_y, traced, head, title

    return _save(fig, update, len(idx), Path(out), fps, quiet)


def decimated_columns(path: Path | str, max_rows: int = MAX_ANIMATED_SAMPLES) -> Dict[str, np.ndarray]:
    """trajectory.csv read a piece at a time (io.read_csv_chunks), keeping the rows whose index is a
    multiple of k, k the least power of two that keeps at most ``max_rows`` of them, and the last
    row: all of them when there are at most ``max_rows``. The rows kept depend on the row count
    alone, not on how the file is cut into pieces."""
    from .io import read_csv_chunks

    if max_rows < 2:
        raise ValueError("max_rows must be at least 2")
    k = 1
    kept: List[Dict[str, np.ndarray]] = []
    last: Optional[Dict[str, np.ndarray]] = None
    first = 0  # index of the first row of the piece
    count = 0  # rows kept
    for chunk in read_csv_chunks(path):
        rows = next(iter(chunk.values())).size
        take = np.arange((-first) % k, rows, k)
        kept.append({name: col[take].copy() for name, col in chunk.items()})
        count += take.size
        last = {name: col[-1:].copy() for name, col in chunk.items()}
        first += rows
        while count > max_rows:  # keep every other kept row: those at multiples of 2 k
            k *= 2
            kept = _halved(kept)
            count = sum(next(iter(p.values())).size for p in kept)
    if last is None:
        raise InputError(f"{path}: not a servotraj trajectory: no data rows")
    names = list(last)
    out = {n: np.concatenate([p[n] for p in kept]) for n in names}
    if (first - 1) % k:  # the last row, where it is not a multiple of k
        out = {n: np.concatenate([out[n], last[n]]) for n in names}
    return out


def _halved(kept: List[Dict[str, np.ndarray]]) -> List[Dict[str, np.ndarray]]:
    """Pieces of the rows at multiples of k (in order from row 0) thinned to those at multiples of 2 k."""
    out, seen = [], 0
    for part in kept:
        size = next(iter(part.values())).size
        take = np.arange(seen % 2, size, 2)  # the kept rows are 0, k/2, k, ...: every other one from row 0
        out.append({name: col[take] for name, col in part.items()})
        seen += size
    return out


def _read_summary(plan_dir: Path) -> Any:
    from .io import read_json

    summary_path, traj_path = plan_dir / "summary.json", plan_dir / "trajectory.csv"
    for p in (summary_path, traj_path):
        if not p.is_file():
            raise InputError(f"{p}: not found (is {plan_dir} a plan folder?)")
    try:
        return read_json(summary_path)
    except (ValueError, UnicodeDecodeError) as e:
        raise InputError(f"{summary_path}: not valid JSON: {e}") from None


def animate_dir(plan_dir: Path | str, out: Optional[Path | str] = None, fps: int = DEFAULT_FPS,
                max_frames: int = DEFAULT_MAX_FRAMES, quiet: bool = True) -> Path:
    """Animate the coop or mintime plan in ``plan_dir``; writes ``out`` (default PLAN_DIR/animation.gif)."""
    plan_dir = Path(plan_dir)
    summary = _read_summary(plan_dir)
    planner = summary.get("planner") if isinstance(summary, dict) else None
    if planner not in ANIMATED_PLANNERS:
        raise InputError(f"{plan_dir / 'summary.json'}: planner {planner!r} cannot be animated "
                         f"(only {' and '.join(ANIMATED_PLANNERS)} plans)")
    if int(fps) != fps or fps <= 0:
        raise InputError(f"--fps: must be a whole number > 0, got {fps!r}")
    target = Path(out) if out is not None else plan_dir / "animation.gif"
    if target.suffix.lower() != ".gif":
        raise InputError(f"--out {target}: the animation is a GIF; give a file name ending in .gif")
    columns = decimated_columns(plan_dir / "trajectory.csv")
    make = animate_coop if planner == "coop" else animate_mintime
    path = make(columns, summary, target, fps=int(fps), max_frames=int(max_frames), quiet=quiet)
    if path.resolve().parent == plan_dir.resolve():
        from .io import record_written

        record_written(plan_dir, path.name)  # the plan folder knows its animation is servotraj's
    return path
