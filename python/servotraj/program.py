"""Whole G-code programs, planned in order: every contour, rapid, dwell and stop (issue 12).

The program model (read by :mod:`servotraj.gcode`, the whole file first) is a sequence of blocks:

* ``contour``: consecutive feed moves (G1/G2/G3) that change X or Y, with no stop between them.
  It is planned at minimum time along one Locus (each segment tagged with its source line) by
  :func:`servotraj.mintime.plan_along`, rest to rest, each segment's speed capped by its feed:
  F along the 3-D move, so F·|Δxy|/|Δxyz| in XY where Z changes too (and Z's own vmax likewise).
  Corners are blended within the corner tolerance when the core offers ``blend_corners``
  (``--corner-tolerance``; G64 P and G61 in the program override it from their line on; 0 is an
  exact stop at every corner);
* ``rapid``: consecutive G0 moves that change X or Y, each straight, at the machine's limits
  (exact stops between them);
* a contour or rapid whose whole XY motion stays below a Locus piece (1 um: CAM's jitter between
  a plunge and a retract) has no Locus: each of its moves runs straight (an arc by points on it),
  rest to rest at the sampled clock's least time, with its own certificate (docs/verify.md, a line);
* ``dwell``: G4 P, at rest for P seconds;
* ``stop``: a Z-only move (XY at rest; it lasts a rest-to-rest trapezoid under ``[z] vmax`` and
  ``amax``, and F for a feed move), M0, M1, M6 (tool change: 0 s of planned time; the operator's
  time is not the machine's), and ``end`` at M2/M30.

Between two blocks both robots are at rest: the sample at the end of one block is repeated, one
period later, as the first sample of the next (one period T per joint, as at a corner). A stop or
dwell lasts whole periods, at least its time, counting that repeated sample as its last period
where a motion block follows (so no period is spent twice there). The certificate
(``limit_s``) of the whole program is the sum of the blocks' limits: each motion block's sampled
certificate (``sampled_limit_s`` of :func:`servotraj.mintime.plan_along`: a lower bound for a sampled
rest-to-rest plan, which can end up to a period before the continuous optimum; docs/verify.md), the
period at rest between two motion blocks, and the exact dwell and stop times; the gap reported is
the whole cycle time's over it.

Z is not planned: a feed move that changes Z and XY together is planned in XY, its XY speed
capped so that Z stays within its vmax; Z's acceleration along such a move is not planned (a
warning says how many moves). XY positions are program coordinates (m), the program starts at
(0, 0, 0).
"""
from __future__ import annotations

import hashlib
import inspect
import math
import os
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from . import _core, gcode, mintime, program_budget
from . import split as _split
from .config import Key, Schema
from .errors import InputError, NoSolutionError
from .blocks import Block, blend_arcs, blocks_of, contour_locus
from .gcode import Move, Program
from .interrupt import STOP_WAIT_S
from .machine import RobotLimits
from .spill import Spill

__all__ = ["SCHEMA", "Block", "ProgramPlan", "plan", "plan_program", "settings_from_mintime", "contour_locus",
           "DEFAULT_CORNER_TOLERANCE_M", "GAP_GOAL",
           "DEFAULT_Z_VMAX_M_S", "DEFAULT_Z_AMAX_M_S2", "DEFAULT_VMAX_M_S", "feed_caps"]

#: Corner tolerance when neither the command line nor G64 P sets one (m): grbl's default junction
#: deviation ($11 = 0.010 mm), the figure real machines already cut with, here guaranteed.
DEFAULT_CORNER_TOLERANCE_M = 1e-5
#: The issue's goal for the whole program's optimality gap; above it the summary's warnings say why.
GAP_GOAL = 0.005
#: Z axis defaults: 6 m/min and 1 m/s^2, a small router's Z.
DEFAULT_Z_VMAX_M_S = 0.1
DEFAULT_Z_AMAX_M_S2 = 1.0
#: Per-axis velocity limit of each robot when none is given (m/s): 30 m/min, a fast gantry's rapid.
DEFAULT_VMAX_M_S = 0.5


def _vec2_or_none(name: str, unit: str, help_: str) -> Key:
    return Key(name, "vec2", None, unit, help_, positive=True)


SCHEMA = Schema({
    "": [
        Key("program", "str", None, help="the G-code program", flag="--program"),
        Key("robots", "int", 2, help="2: cooperative (A carries the tool, B the workpiece); 1: B held still",
            choices=(1, 2), flag="--robots"),
        Key("amax", "float", 1.0, "m/s^2", "per-axis acceleration limit of both robots (unless [robot_a]/[robot_b])",
            positive=True, flag="--amax"),
        Key("vmax", "float", DEFAULT_VMAX_M_S, "m/s", "per-axis velocity limit of both robots (unless "
            "[robot_a]/[robot_b])", positive=True, flag="--vmax"),
        Key("jerk", "float", 0.0, "m/s^3", "per-axis jerk limit of both robots (unless [robot_a]/[robot_b] jerk); 0: "
            "none. Set: the jerk-limited planner, exact stops at every curvature jump (docs/jerk.md)",
            nonnegative=True, flag="--jerk"),
        Key("sample_time", "float", 0.002, "s", "segmentation (sampling) time T", positive=True, flag="--sample-time"),
        Key("corner_tolerance", "float", DEFAULT_CORNER_TOLERANCE_M, "m", "corners of a contour blended within this "
            "distance of the programmed path (G64 P / G61 override it); 0: exact stop at every corner",
            nonnegative=True, flag="--corner-tolerance"),
        Key("chord_tolerance", "float", 1e-5, "m", "every step's chord within this distance of the path",
            minimum=0.0, flag="--chord-tolerance"),
        Key("contribution_min", "float", None, help="two robots: lower bound of each robot's share of every step "
            "(4.15), held by the split; unset (and contribution_max unset): the split is free (docs/thesis.md)",
            minimum=0.0, maximum=0.5, flag="--contribution-min"),
        Key("contribution_max", "float", None, help="two robots: upper bound of each robot's share of every step "
            "(4.15), held by the split; unset (and contribution_min unset): the split is free (docs/thesis.md)",
            minimum=0.5, maximum=1.0, flag="--contribution-max"),
        Key("split_a", "vec2", None, help="two robots: robot A's share [x, y] of each axis of the relative motion, "
            "fixed for every block; unset: the planner decides it per block (docs/thesis.md)", minimum=0.0,
            maximum=1.0),
        Key("start_a", "vec2", [0.15, 0.30], "m", "robot A's end-effector start in the common frame"),
        Key("start_b", "vec2", [0.15, 0.30], "m", "robot B's end-effector start in the common frame"),
        Key("time_budget", "float", 600.0, "s", "wall time the whole program may take to plan", positive=True,
            flag="--time-budget"),
        Key("plots", "bool", True, help="write the PNG figures", flag="--plots"),
    ],
    "robot_a": [_vec2_or_none("amax", "m/s^2", "robot A's acceleration limits [ax, ay]"),
                _vec2_or_none("vmax", "m/s", "robot A's velocity limits [vx, vy]"),
                _vec2_or_none("jerk", "m/s^3", "robot A's jerk limits [jx, jy]"),
                Key("travel", "range2", None, "m", "robot A's end-effector travel [[xmin, xmax], [ymin, ymax]] "
                    "in the common frame (the point start_a places); unset: unbounded")],
    "robot_b": [_vec2_or_none("amax", "m/s^2", "robot B's acceleration limits [ax, ay]"),
                _vec2_or_none("vmax", "m/s", "robot B's velocity limits [vx, vy]"),
                _vec2_or_none("jerk", "m/s^3", "robot B's jerk limits [jx, jy]"),
                Key("travel", "range2", None, "m", "robot B's end-effector travel [[xmin, xmax], [ymin, ymax]] "
                    "in the common frame (the point start_b places); unset: unbounded")],
    "z": [Key("vmax", "float", DEFAULT_Z_VMAX_M_S, "m/s", "Z velocity limit (Z-only moves, Z coupled to XY)",
              positive=True),
          Key("amax", "float", DEFAULT_Z_AMAX_M_S2, "m/s^2", "Z acceleration limit (Z-only moves)", positive=True)],
})


#: Samples per piece of column_chunks (a multiple of _TAKE_ROWS: the summary's sums add the same pieces).
CHUNK_ROWS = 1 << 17
#: Steps from which the step lengths are computed in two threads (numpy's loops release the GIL).
_HALVED_STEPS = 1 << 18


def _step_lengths(points: np.ndarray) -> np.ndarray:
    """|p[i + 1] - p[i]| for the rows of ``points`` (n, 2): each step on its own, so a long array's
    two halves go to two threads with the same values."""
    steps = np.empty(max(points.shape[0] - 1, 0))

    def rows(lo: int, hi: int) -> None:  # steps lo .. hi - 1
        out = steps[lo:hi]
        np.subtract(points[lo + 1:hi + 1, 0], points[lo:hi, 0], out=out)
        np.hypot(out, np.diff(points[lo:hi + 1, 1]), out=out)

    n = steps.size
    if n < _HALVED_STEPS:
        rows(0, n)
        return steps
    failed: List[BaseException] = []

    def upper_half() -> None:
        try:
            rows(n // 2, n)
        except BaseException as e:  # noqa: BLE001 -- raised again in the caller's thread
            failed.append(e)

    upper = threading.Thread(target=upper_half)
    upper.start()
    rows(0, n // 2)
    upper.join()
    if failed:
        raise failed[0]
    return steps


def _planner() -> Callable[..., Any]:
    return getattr(mintime, "plan_along", None) or mintime.plan


def _planner_accepts(name: str) -> bool:
    return name in inspect.signature(_planner()).parameters


def machine_speed_m_s(move: Move, vmax_a: Sequence[float], vmax_b: Sequence[float], robots: int) -> float:
    """The highest speed of the relative motion that the robots' velocity limits allow along a move:
    per axis the two robots' limits add (one robot: its own), divided by the move's direction
    cosine on that axis; for an arc the least over its directions (every axis direction, bounded)."""
    two = robots == 2
    vx = vmax_a[0] + (vmax_b[0] if two else 0.0)
    vy = vmax_a[1] + (vmax_b[1] if two else 0.0)
    if move.center is not None:
        return min(vx, vy)
    # Plain floats, no temporaries: a CAM program has tens of thousands of moves.
    start, end = move.start, move.end
    dx, dy = abs(end[0] - start[0]), abs(end[1] - start[1])
    n = max(math.hypot(dx, dy), 1e-300)
    return min(vx * n / dx if dx > 0 else math.inf, vy * n / dy if dy > 0 else math.inf)


def feed_caps(move: Move, z_vmax: float) -> float:
    """The XY speed cap of a feed move from its F and from Z's velocity limit (m/s; inf: none).

    F caps the tool's speed along the 3-D move, so the XY speed is at most F·|Δxy|/|Δxyz|; where
    Z changes, Z's speed is (XY speed)·|Δz|/|Δxy|, so Z's vmax caps XY at vmax·|Δxy|/|Δz|."""
    if move.rapid:
        cap = math.inf
    else:
        cap = move.feed_m_s if move.feed_m_s is not None else math.inf
    dz = abs(move.end[2] - move.start[2])
    if dz > 0:  # the XY length (an arc's: a sweep) only where Z moves: most moves keep Z
        dxy = move.xy_length_m
        if dxy > 0:
            cap = min(cap * dxy / math.hypot(dxy, dz), z_vmax * dxy / dz)
    return cap


def move_caps_m_s(moves: Sequence[Move], m: "_Machine", clamped: Optional[List[int]] = None) -> List[float]:
    """Each move's XY speed cap (m/s; inf: none): its F with Z's coupling (:func:`feed_caps`) within
    the machine's speed along it (:func:`machine_speed_m_s`). The one formula that the planner's
    segment caps and the sample count before planning (program_budget) both take. ``clamped``, when
    given, collects the lines of feed moves whose finite F the machine's speed lowers."""
    # feed_caps and machine_speed_m_s written out in one loop, the same arithmetic in the same order
    # (test_program: equal to them move by move): a CAM program has tens of thousands of moves.
    two = m.robots == 2
    vx = m.vmax_a[0] + (m.vmax_b[0] if two else 0.0)
    vy = m.vmax_a[1] + (m.vmax_b[1] if two else 0.0)
    arc_machine = min(vx, vy)
    z_vmax = m.z_vmax
    inf, hypot, isfinite = math.inf, math.hypot, math.isfinite
    out: List[float] = []
    for mv in moves:
        start, end = mv.start, mv.end
        rapid = mv.rapid
        cap = inf if rapid or mv.feed_m_s is None else mv.feed_m_s
        dz = abs(end[2] - start[2])
        if dz > 0:
            dxy = mv.xy_length_m
            if dxy > 0:
                cap = min(cap * dxy / hypot(dxy, dz), z_vmax * dxy / dz)
        if mv.center is not None:
            machine = arc_machine
        else:
            dx, dy = abs(end[0] - start[0]), abs(end[1] - start[1])
            n = max(hypot(dx, dy), 1e-300)
            machine = min(vx * n / dx if dx > 0 else inf, vy * n / dy if dy > 0 else inf)
        if clamped is not None and not rapid and cap > machine and isfinite(cap):
            clamped.append(mv.line)
        out.append(min(cap, machine))
    return out


@dataclass
class _Machine:
    robots: int
    amax_a: Tuple[float, float]
    amax_b: Tuple[float, float]
    vmax_a: Tuple[float, float]
    vmax_b: Tuple[float, float]
    z_vmax: float
    z_amax: float
    sample_time_s: float
    corner_tolerance_m: float
    chord_tolerance_m: float
    #: (4.15) bounds of robot A's share of every step, held by the split; None: the split is free
    contribution: Optional[Tuple[float, float]]
    start_a: Tuple[float, float]
    start_b: Tuple[float, float]
    time_budget_s: float
    travel_a: Optional[Tuple[Tuple[float, float], Tuple[float, float]]] = None
    travel_b: Optional[Tuple[Tuple[float, float], Tuple[float, float]]] = None
    jerk_a: Tuple[float, float] = (math.inf, math.inf)  #: robot A's jerk limits (m/s^3), inf: none
    jerk_b: Tuple[float, float] = (math.inf, math.inf)  #: robot B's jerk limits (m/s^3), inf: none
    split_a: Optional[Tuple[float, float]] = None  #: robot A's share of each axis, fixed; None: decided per block


def _machine(settings: Dict[str, Any]) -> _Machine:
    cfg = settings[""]
    contribution = _contribution(cfg)

    def pick(table: str, key: str) -> Tuple[float, float]:
        v = settings.get(table, {}).get(key)
        return (float(v[0]), float(v[1])) if v is not None else (float(cfg[key]),) * 2

    def travel(table: str) -> Optional[Tuple[Tuple[float, float], Tuple[float, float]]]:
        v = settings.get(table, {}).get("travel")
        return None if v is None else ((float(v[0][0]), float(v[0][1])), (float(v[1][0]), float(v[1][1])))

    def jerk(table: str) -> Tuple[float, float]:
        v = settings.get(table, {}).get("jerk")
        scalar = float(cfg.get("jerk", 0.0) or 0.0)
        return (float(v[0]), float(v[1])) if v is not None else (scalar if scalar > 0 else math.inf,) * 2

    z = settings.get("z", {})
    return _Machine(int(cfg["robots"]), pick("robot_a", "amax"), pick("robot_b", "amax"), pick("robot_a", "vmax"),
                    pick("robot_b", "vmax"), float(z.get("vmax", DEFAULT_Z_VMAX_M_S)),
                    float(z.get("amax", DEFAULT_Z_AMAX_M_S2)), float(cfg["sample_time"]),
                    float(cfg["corner_tolerance"]), float(cfg["chord_tolerance"]),
                    contribution, tuple(cfg["start_a"]), tuple(cfg["start_b"]), float(cfg["time_budget"]),
                    travel("robot_a"), travel("robot_b"), jerk("robot_a"), jerk("robot_b"),
                    None if cfg.get("split_a") is None else (float(cfg["split_a"][0]), float(cfg["split_a"][1])))


def _contribution(cfg: Dict[str, Any]) -> Optional[Tuple[float, float]]:
    """The (4.15) bounds the split holds: None where neither key is given (the split is free), else
    robot A's share within [max(lo, 1 - hi), min(hi, 1 - lo)], lo and hi the keys (an unset one at 0
    or 1): (4.15) bounds each robot's share, and B's is 1 - A's. A fixed split_a must lie within them."""
    lo, hi = cfg.get("contribution_min"), cfg.get("contribution_max")
    if lo is None and hi is None:
        return None
    lo, hi = 0.0 if lo is None else float(lo), 1.0 if hi is None else float(hi)
    bounds = (max(lo, 1.0 - hi), min(hi, 1.0 - lo))
    fixed = cfg.get("split_a")
    if fixed is not None and any(not bounds[0] <= float(r) <= bounds[1] for r in fixed):
        raise InputError(f"split_a: {[float(r) for r in fixed]} lies outside the contribution bounds "
                         f"[{bounds[0]:g}, {bounds[1]:g}] (contribution_min, contribution_max)")
    return bounds


@dataclass
class ProgramPlan:
    """A whole program's sampled plan, its blocks, certificate and warnings.

    It keeps each block's plan (a motion block's arc lengths), not its samples: ``column_chunks``
    writes them a piece at a time (what the CLI writes and verifies), the column attributes and
    ``columns()`` write them whole on first use and keep them."""

    program: Program  #: what was read
    blocks: List[Block]  #: in program order
    parts: List["_Part"]  #: each block's sample writer, in program order (what the samples are made from)
    machine: _Machine  #: the limits planned under
    warnings: List[str]  #: the reader's and the planner's
    planning_time_s: float  #: wall time of the whole planning (s)
    feed_caps_applied: bool  #: the planner honoured F and vmax per segment
    blending_applied: bool  #: corners were blended (else exact stops)
    #: trajectory.csv digits: all of a double, so the re-read samples pass the same checks
    csv_precision = 17
    #: trajectory.csv's columns, in file order
    COLUMNS = ("t", "xa", "ya", "xb", "yb", "xc", "yc", "line")

    # The samples are written from each block's plan (its arc lengths) when asked for: a piece at a
    # time by column_chunks (trajectory.csv, the verification, the summary's figures and the plots'
    # thinned series: memory that does not grow with the cycle time), or whole, once, by the column
    # attributes below (t, robot_a, ...: for callers that want the arrays; a 13 h program's are 1.7 GB).

    @property
    def t(self) -> np.ndarray:
        """Sample times (s), all in memory (written on first use)."""
        return self._whole()[0]

    @property
    def robot_a(self) -> np.ndarray:
        """Robot A's end effector (n, 2), common frame (m), all in memory."""
        return self._whole()[1]

    @property
    def robot_b(self) -> np.ndarray:
        """Robot B's end effector (n, 2), common frame (m), all in memory."""
        return self._whole()[2]

    @property
    def relative(self) -> np.ndarray:
        """Tool relative to the workpiece (n, 2), program coordinates (m), all in memory."""
        return self._whole()[3]

    @property
    def line(self) -> np.ndarray:
        """Source line of the move under way at each sample, all in memory."""
        return self._whole()[4]

    @property
    def cap(self) -> np.ndarray:
        """Speed cap (F) in force at each sample (m/s, inf: none), all in memory."""
        return self._whole()[5]

    @property
    def samples(self) -> int:
        """How many samples the plan has."""
        return int(sum(part.n for part in self.parts))

    def _whole(self) -> Tuple[np.ndarray, ...]:
        if getattr(self, "_whole_cache", None) is None:
            self._whole_cache = _write_parts(self.parts)
        return self._whole_cache

    def column_chunks(self, rows: int = CHUNK_ROWS) -> Iterator[Dict[str, np.ndarray]]:
        """The trajectory.csv columns (COLUMNS) a piece of at most ``rows`` samples at a time, written
        afresh from the blocks' plans into buffers that the next piece overwrites (copy what you
        keep); the pieces start at multiples of ``rows``. Nothing of the whole is held."""
        for t, a, b, c, line, _cap in _chunks(self.parts, rows):
            yield {"t": t, "xa": a[:, 0], "ya": a[:, 1], "xb": b[:, 0], "yb": b[:, 1], "xc": c[:, 0], "yc": c[:, 1],
                   "line": line.astype(float)}

    @property
    def duration_s(self) -> float:
        """The cycle time (s)."""
        st = self._stats
        return st.t_last - st.t_first if st.samples else 0.0

    @property
    def limit_s(self) -> float:
        """The whole program's time-optimal limit: the sum of the blocks' limits (s)."""
        return float(sum(b.limit_s for b in self.blocks))

    @property
    def optimality_gap(self) -> Optional[float]:
        """duration / limit - 1 for the whole program."""
        lim = self.limit_s
        return self.duration_s / lim - 1.0 if lim > 0 else None

    def columns(self) -> Dict[str, np.ndarray]:
        """The trajectory.csv columns: t, xa, ya, xb, yb, xc, yc, line, all in memory (written once,
        then kept: :meth:`column_chunks` gives them a piece at a time instead)."""
        return {"t": self.t, "xa": self.robot_a[:, 0], "ya": self.robot_a[:, 1], "xb": self.robot_b[:, 0],
                "yb": self.robot_b[:, 1], "xc": self.relative[:, 0], "yc": self.relative[:, 1],
                "line": self.line.astype(float)}

    def on_feed_move(self) -> np.ndarray:
        """Whether each sample's line is a feed move's (not a rapid's, a stop's or a dwell's): a rapid's
        cap column holds the machine's speed, not an F."""
        feed_lines = self._feed_lines()
        out = np.empty(self.line.size, dtype=bool)
        for i in range(0, self.line.size, _TAKE_ROWS):
            out[i:i + _TAKE_ROWS] = np.isin(self.line[i:i + _TAKE_ROWS], feed_lines)
        return out

    def feed_utilisation(self) -> Optional[float]:
        """Distance travelled over the distance F would allow, over the steps of feed moves with an F
        (1: at F throughout; None: no such step). A step's cap is the smaller of its two samples'
        caps where the sample is on a feed move (verify holds it to the least F of every move it
        touches, so this one is never below verify's); rapids, stops and dwells count 0."""
        return self._stats.feed_utilisation

    def _speed_maxima(self) -> Tuple[float, Optional[float]]:
        """The largest step speed (m/s; 0 without steps) and the largest speed over the cap in force
        (None without a finite cap)."""
        return self._stats.top_speed_m_s, self._stats.speed_over_cap

    def plot_series(self) -> "_PlotSeries":
        """What the plots draw: the steps' speeds thinned with every extreme kept (plots_program)."""
        return self._stats.plot

    def _feed_lines(self) -> np.ndarray:
        # The feed moves that change X or Y are the contours' moves (blocks_of): no XY length to measure.
        return np.unique(np.fromiter((mv.line for b in self.blocks if b.kind == "contour" for mv in b.moves),
                                     dtype=float))

    def step_lengths_m(self) -> np.ndarray:
        """The length of every step of the relative motion (m), computed once (summary and plots)."""
        return self._steps()

    def _steps(self) -> np.ndarray:
        """The length of every step of the relative motion (m), computed once."""
        if getattr(self, "_step_cache", None) is None or self._step_cache.size != self.t.size - 1:
            self._step_cache = _step_lengths(self.relative)
        return self._step_cache

    def counts(self) -> Dict[str, int]:
        """How many of each thing the program holds."""
        moves = self.program.moves
        kinds = [b.kind for b in self.blocks]
        return {"lines": self.program.line_count, "moves": len(moves),
                "feed_moves": sum(1 for m in moves if not m.rapid and m.moves_xy),
                "arcs": sum(1 for m in moves if m.is_arc), "rapids": sum(1 for m in moves if m.rapid and m.moves_xy),
                "z_only_moves": sum(1 for m in moves if not m.moves_xy),
                "contours": kinds.count("contour"), "rapid_blocks": kinds.count("rapid"),
                "dwells": kinds.count("dwell"), "stops": kinds.count("stop"),
                "tool_changes": sum(1 for b in self.blocks if b.what.startswith("M6")),
                "skipped_lines": len(self.program.skipped_lines)}

    def summary(self) -> Dict[str, Any]:
        """The summary.json content."""
        m = self.machine
        T = m.sample_time_s
        top_speed, ratio = self._speed_maxima()
        src = self.program.path.resolve()
        return {
            "planner": "program",
            "duration_s": self.duration_s,
            "limit_s": self.limit_s,
            "optimality_gap": self.optimality_gap,
            "planning_time_s": self.planning_time_s,
            "robots": m.robots,
            "sample_time_s": T,
            "samples": self._stats.samples,
            "max_speed_m_s": top_speed,
            "max_speed_over_feed": ratio,
            "feed_utilisation": self.feed_utilisation(),
            "program": {
                "source": str(src),
                "sha256": _sha256(src),
                "units": self.program.units,
                "feed_length_m": self.program.feed_length_m(),
                "rapid_length_m": self.program.rapid_length_m(),
                "counts": self.counts(),
                "ended_at_line": self.program.ended_at_line,
                "early_stop": self.program.early_stop,
                "blocks": [b.row() for b in self.blocks],
                "warnings": list(self.warnings),
            },
            "limits": {
                "sample_time_s": T,
                "robots": m.robots,
                "robot_a": {"amax_m_s2": list(m.amax_a), "vmax_m_s": list(m.vmax_a),
                            "travel_m": None if m.travel_a is None else [list(r) for r in m.travel_a],
                            "jerk_m_s3": [None if math.isinf(j) else j for j in m.jerk_a]},
                "robot_b": {"amax_m_s2": list(m.amax_b), "vmax_m_s": list(m.vmax_b),
                            "travel_m": None if m.travel_b is None else [list(r) for r in m.travel_b],
                            "jerk_m_s3": [None if math.isinf(j) else j for j in m.jerk_b]},
                "z": {"vmax_m_s": m.z_vmax, "amax_m_s2": m.z_amax},
                "corner_tolerance_m": m.corner_tolerance_m,
                "corner_blending": self.blending_applied,
                "chord_tolerance_m": m.chord_tolerance_m,
                "path_tolerance_m": mintime.PATH_TOLERANCE_M,
                "rounding_ulps": mintime.ROUNDING_ULPS,
                # The (4.15) bounds where the split held them (verify checks every step's share), else null.
                "contribution_min": m.contribution[0] if m.robots == 2 and m.contribution is not None else None,
                "contribution_max": m.contribution[1] if m.robots == 2 and m.contribution is not None else None,
                "contribution_applied": m.robots == 2 and m.contribution is not None,
                "feed_caps": self.feed_caps_applied,
                "velocity_limits": self.feed_caps_applied,
                "start_m": [0.0, 0.0],
            },
        }

    def write_plots(self, out_dir: Path) -> List[Path]:
        """The path coloured by speed, speed over time against F, and time per block."""
        from .plots_program import write_plots

        return write_plots(self, Path(out_dir))


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _by_line(values: Dict[int, float], lines: np.ndarray, default: float) -> np.ndarray:
    """values[line] for each of ``lines`` (``default`` where a line has none), through one table
    indexed by line: a contour's segments are tens of thousands."""
    lines = np.asarray(lines, dtype=np.int64)
    top = max(max(values, default=-1), int(lines.max(initial=-1))) + 1
    table = np.full(max(top, 1), default, dtype=float)
    if values:
        table[np.fromiter(values.keys(), dtype=np.int64, count=len(values))] = np.fromiter(
            values.values(), dtype=float, count=len(values))
    out = np.full(lines.shape, default, dtype=float)
    known = lines >= 0
    out[known] = table[lines[known]]
    return out


def _joint_tolerances(locus: "_core.Locus", moves: Sequence[Move], default_m: float) -> List[float]:
    by_line = {m.line: (default_m if m.corner_tolerance_m is None else m.corner_tolerance_m) for m in moves}
    tags = _core.segment_tags(locus)
    if tags.size != len(moves) and (tags < 0).any():
        return [0.0] * max(0, locus.segment_count - 1)
    lines = tags if (tags >= 0).all() else np.fromiter((m.line for m in moves), dtype=np.int64, count=len(moves))
    tol = _by_line(by_line, lines, 0.0)
    return np.minimum(tol[:-1], tol[1:]).tolist()


def _segment_lines(locus: "_core.Locus", moves: Sequence[Move]) -> np.ndarray:
    """The source line of every locus segment: its tag, or by position where the core has no tags."""
    tags = _core.segment_tags(locus)
    if (tags >= 0).all():
        return tags.astype(int)
    if tags.size == len(moves):
        return np.asarray([m.line for m in moves], dtype=int)
    # The core dropped pieces: map each segment by the programmed length up to its middle.
    segs = locus.segments
    cum = np.cumsum([m.xy_length_m for m in moves])
    mids = np.asarray([locus.segment_start(i) + 0.5 * s.length_m for i, s in enumerate(segs)])
    idx = np.minimum(np.searchsorted(cum, mids), len(moves) - 1)
    return np.asarray([moves[i].line for i in idx], dtype=int)


def _blend_caps(locus: "_core.Locus", caps: Sequence[float]) -> List[float]:
    """Each segment's speed cap, a blend arc's the lower of its two neighbours': it carries the line
    (and F) of the move it leaves, but its second half runs beside the next move, whose F caps the
    tool there too (stricter than LinuxCNC, whose blend arc takes the higher request: docs/thesis.md)."""
    blend = np.asarray(_core.segment_blends(locus), dtype=bool)
    c = np.asarray(caps, dtype=float)
    if c.size < 2 or not blend.any():
        return c.tolist()
    side = np.minimum(np.concatenate([[math.inf], c[:-1]]), np.concatenate([c[1:], [math.inf]]))
    return np.where(blend, np.minimum(c, side), c).tolist()


def plan_program(program: Program, settings: Dict[str, Any]) -> ProgramPlan:
    """Plan a read program under ``settings`` (see :data:`SCHEMA`)."""
    try:
        return _plan_program(program, settings)
    except InputError as e:
        msg = str(e)
        if msg.startswith("line "):  # a move the core refuses (blocks.contour_locus): name the file too
            raise InputError(f"{program.path}:{msg[len('line '):]}") from None
        raise


def _plan_program(program: Program, settings: Dict[str, Any]) -> ProgramPlan:
    m = _machine(settings)
    T = m.sample_time_s
    blocks = blocks_of(program)
    # Unaffordable sample counts (F0.000000001, G4 P of days) are refused before anything is allocated.
    # Each motion block's moves' caps, once: for the count here and for the planner's segment caps.
    clamped_in: Dict[int, List[int]] = {id(b): [] for b in blocks}
    caps_of_block = [move_caps_m_s(b.moves, m, clamped_in[id(b)]) if b.kind in ("contour", "rapid") else []
                     for b in blocks]
    caps_by_id = {id(b): c for b, c in zip(blocks, caps_of_block)}
    lows: List[float] = []  # each block's lower bound on its samples, for _BlocksAhead
    over_min_budget = {id(blocks[i]) for i in program_budget.check_program(program.path, blocks, m, caps_of_block,
                                                                            lows)}
    low_by_id = {id(b): n for b, n in zip(blocks, lows)}
    warnings = list(program.warnings)
    t0 = time.perf_counter()
    deadline = t0 + m.time_budget_s
    has_caps = _planner_accepts("segment_max_speed_m_s") and _planner_accepts("robot_a")
    blend = getattr(_core, "blend_corners", None)
    blending = blend is not None
    if not has_caps:
        warnings.append("this build's planner takes no per-segment speed caps or velocity limits: F and vmax "
                        "are not applied (acceleration limits only)")
    if blend is None:
        warnings.append("this build's core has no corner blending: every corner is an exact stop")
    clamped: List[int] = []
    coupled = 0
    a_pos = np.asarray(m.start_a, float)
    b_pos = np.asarray(m.start_b, float)
    c_pos = np.zeros(2)
    # Every block's samples are written once, straight into the program's columns, after the last
    # block is planned (the core keeps only each motion block's arc lengths until then): a long
    # program's samples are held once, not copied from each block's result and joined again.
    parts: List[_Part] = []
    t_end: Optional[float] = None
    amax_scalar = min(min(m.amax_a), min(m.amax_b) if m.robots == 2 else math.inf)
    core_writes = hasattr(_core, "write_mintime_samples") and _planner_accepts("sample_columns")
    # What each motion block's samples are written from (its arc lengths), kept in a temporary file
    # rather than in memory: the plan's memory then follows its blocks, not its cycle time.
    spill = Spill()

    def add(n: int, write: Callable[..., None], a_last: np.ndarray, b_last: np.ndarray, c_last: np.ndarray) -> None:
        """A block of ``n`` samples, its first one period after the last block's last (times as
        ``t - t[0] + offset`` of the block's own ``t = i T``)."""
        nonlocal t_end, a_pos, b_pos, c_pos
        offset = 0.0 if t_end is None else t_end + T

        def write_all(lo: int, hi: int, t: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray, line: np.ndarray,
                      cap: np.ndarray, checked: bool) -> None:
            for i in range(lo, hi, _TAKE_ROWS):  # i T + offset, no full-length temporary
                chunk = t[i - lo:i - lo + _TAKE_ROWS]
                np.multiply(np.arange(i, i + chunk.size, dtype=float), T, out=chunk)
                chunk += offset
            write(lo, hi, a, b, c, line, cap, checked)

        parts.append(_Part(n, write_all))
        t_end = float(np.float64(n - 1) * T + offset)
        a_pos, b_pos, c_pos = a_last, b_last, c_last

    def rest(n: int, line: int) -> None:
        n = max(1, n)
        a0, b0, c0 = a_pos, b_pos, c_pos

        def write(lo: int, hi: int, a: np.ndarray, b: np.ndarray, c: np.ndarray, ln: np.ndarray, cap: np.ndarray,
                  checked: bool) -> None:
            a[:] = a0
            b[:] = b0
            c[:] = c0
            ln[:] = line
            cap[:] = math.inf

        add(n, write, a0, b0, c0)

    # Each motion block's Locus, caps and planner arguments, in program order (the warnings' order).
    def prepare(block: Block) -> _MotionBlock:
        nonlocal coupled
        begun = time.perf_counter()
        moves = block.moves
        locus = contour_locus(moves)
        if locus.segment_count == 0:
            # The whole block moves less than a Locus piece (kMinPiece_m): planned move by move where it
            # is taken (_micro_block), since its samples depend on the start positions.
            return _MotionBlock(block, locus, np.zeros(0, dtype=int), [], {}, time.perf_counter() - begun)
        caps = caps_by_id[id(block)]
        clamped.extend(clamped_in[id(block)])
        cap_by_line: Dict[int, float] = {mv.line: cap for mv, cap in zip(moves, caps)}
        coupled += sum(1 for mv in moves if mv.end[2] != mv.start[2])  # dz_m != 0 (finite coordinates)
        if block.kind == "contour" and blending and any(
                (mv.corner_tolerance_m is None and m.corner_tolerance_m > 0) or (mv.corner_tolerance_m or 0) > 0
                for mv in moves) and len(moves) > 1:
            # The caps go with the tolerances: a short move merges only with a neighbour at its own F.
            in_caps = _by_line(cap_by_line, _segment_lines(locus, moves), math.inf).tolist()
            locus = blend(locus, _joint_tolerances(locus, moves, m.corner_tolerance_m), in_caps)
        seg_lines = _segment_lines(locus, moves)
        seg_caps = _blend_caps(locus, _by_line(cap_by_line, seg_lines, math.inf))
        # The planner's budget of path evaluations grows with the contour (20 M per 100 segments);
        # the wall-time budget of the whole program is the guard.
        budget = int(program_budget.MIN_STEP_BUDGET * max(1.0, locus.segment_count / 100))
        if has_caps and id(block) in over_min_budget:  # refused before the planner allocates its steps
            program_budget.check_block_samples(program.path, block, caps, program_budget.reach_m(block, m), T,
                                               budget)
        kwargs: Dict[str, Any] = dict(amax=amax_scalar, sample_time=T, robots=m.robots, step_budget=budget,
                                      contribution=_split_bounds(m), chord_tolerance=m.chord_tolerance_m)
        if has_caps:
            kwargs["robot_a"] = RobotLimits(amax_m_s2=m.amax_a, vmax_m_s=m.vmax_a, travel_m=m.travel_a,
                                            jerk_m_s3=m.jerk_a)
            kwargs["robot_b"] = RobotLimits(amax_m_s2=m.amax_b, vmax_m_s=m.vmax_b, travel_m=m.travel_b,
                                            jerk_m_s3=m.jerk_b)
            kwargs["segment_max_speed_m_s"] = seg_caps
        if core_writes:
            kwargs["sample_columns"] = False
        if m.split_a is not None and has_caps and _planner_accepts("split_a"):
            kwargs["split_a"] = m.split_a
        if m.contribution is not None and _planner_accepts("split_within_contribution"):
            kwargs["split_within_contribution"] = True
        # program_budget.block_samples(block, caps, reach_m(block, m), T)[0], as check_program counted it.
        return _MotionBlock(block, locus, seg_lines, seg_caps, kwargs, time.perf_counter() - begun,
                            samples_low=low_by_id[id(block)])

    def solve(mb: _MotionBlock, start_a: Sequence[float], start_b: Sequence[float]) -> Any:
        if mb.locus.segment_count == 0:
            return None
        begun = time.perf_counter()
        remaining = deadline - begun
        if remaining <= 0:
            raise NoSolutionError(f"time budget of {m.time_budget_s:g} s used up at line {mb.block.first_line}")
        try:
            if not splits:
                return _planner()(mb.locus, start_a=tuple(start_a), start_b=tuple(start_b), time_budget=remaining,
                                  **mb.kwargs)
            # The split is decided per block (split.py): each block starts and ends at rest, so its
            # own split needs no jump of either robot's velocity or acceleration.
            # A straight block may also take its split per step (split.step_split_plan), where shorter.
            mb.split = _split.plan_split(_planner(), mb.locus, start_a=tuple(start_a), start_b=tuple(start_b),
                                        time_budget=remaining, keep=travel_given, per_step=True, **mb.kwargs)
            return mb.split.plan
        except NoSolutionError as e:
            where = f"{program.path}:{mb.block.first_line}-{mb.block.last_line} ({mb.block.kind})"
            raise NoSolutionError(f"{where}: {e}") from None
        finally:
            mb.solve_s = time.perf_counter() - begun

    # Robots whose acceleration and speed ratios differ: the planner decides each block's split.
    splits = has_caps and _planner_accepts("split_a") and m.split_a is None and _split.searched(
        m.robots, RobotLimits(m.amax_a, vmax_m_s=m.vmax_a), RobotLimits(m.amax_b, vmax_m_s=m.vmax_b), m.contribution)
    # With a travel, which split keeps the robots in it is known only from the block's start positions.
    travel_given = m.travel_a is not None or m.travel_b is not None
    # And a split that keeps one block within it may leave the next no split that does: each block's
    # split is taken only where its end lies where the rest of the program can still be planned
    # within the travel (split.travel_windows, from the last block backwards). None where nothing
    # is decided (one split only) or no travel is given.
    windows = None
    motion = [b for b in blocks if b.kind in ("contour", "rapid") and b.moves]
    extents = {id(b): _split.block_extent(b.moves) for b in motion} if splits and travel_given else {}
    if extents:
        try:
            found = _split.travel_windows([extents[id(b)] for b in motion], m.start_a, m.start_b, m.travel_a,
                                          m.travel_b, m.contribution)
        except NoSolutionError as e:
            raise NoSolutionError(f"{program.path}: {e}") from None
        windows = {id(b): found[k + 1] for k, b in enumerate(motion)}
        travel_d = (np.asarray(m.start_a, float) - np.asarray(m.start_b, float) - extents[id(motion[0])].start)

    # With the samples left to write_mintime_samples, a block's plan (its arc lengths, split and
    # limits) does not depend on where the block starts: then every block is prepared first, in
    # program order, and planned two at a time while the next ones are prepared; the loop below
    # takes them in program order, so the first block that fails raises first, as before.
    ahead = _BlocksAhead(prepare, solve, m.start_a, m.start_b) if core_writes and _independent_blocks(m) else None
    try:
        if ahead is not None:
            ahead.start([(i, b) for i, b in enumerate(blocks) if b.kind in ("contour", "rapid")])
        for index, block in enumerate(blocks):
            started = time.perf_counter()
            before = t_end
            last_rest = index + 1 < len(blocks) and blocks[index + 1].kind in ("contour", "rapid")
            if block.kind in ("contour", "rapid"):
                if ahead is not None:
                    mb, p = ahead.take(index)
                else:
                    mb = prepare(block)
                    p = solve(mb, a_pos, b_pos)
                if p is None:
                    # The whole block moves less than a Locus piece: rest to rest along each move.
                    n, write, a_last, b_last, c_last, cert = _micro_block(block.moves, m, a_pos, b_pos)
                    add(n, write, a_last, b_last, c_last)
                    block.limit_s = cert
                    # Straight pieces from rest to rest (an arc by points on it): no curvature cap held.
                    block.curvature_speed_cap = False
                else:
                    # The wall time of this block's own work (not the wait for a block planned ahead).
                    started = time.perf_counter() - (mb.prepare_s + mb.solve_s)
                    if mb.split is not None and travel_given and np.asarray(p.robot_a).shape[0] != np.asarray(p.s).size:
                        # The samples are written from the arc lengths later, from these start positions:
                        # the split taken is the best one that keeps both robots in their travel.
                        ends = None if windows is None else windows[id(block)]
                        p = _split.within_travel(mb.split, mb.locus, mintime.samples_input, a_pos, b_pos, ends)
                        ok = ends is None or (_split.ends_within(p, mb.locus, a_pos, ends) and _split.keeps_travel(
                            p, mb.locus, mintime.samples_input, a_pos, b_pos))
                        if not ok or (ends is not None and p.duration_s > mb.split.plan.duration_s):
                            # No plan of the search keeps both, or its best is out: also the split nearest
                            # the best that keeps both, taken where p is out or it is shorter.
                            q = _split_within_windows(mb, extents[id(block)], a_pos, b_pos, travel_d, ends, m,
                                                      deadline)
                            if q is not None and (not ok or q.duration_s < p.duration_s - 0.5 * T) and \
                                    _split.keeps_travel(q, mb.locus, mintime.samples_input, a_pos, b_pos):
                                p = q
                        mb.split = None
                    step = _split.step_split_of(p)
                    if step is not None:  # the split of each step is its own: the summary gives the range
                        block.split_a, block.split_a_range = "per step", step.share_range()
                    else:
                        block.split_a = tuple(float(r) for r in p.split_a) if p.robots == 2 else None
                    block.curvature_speed_cap = bool(getattr(p, "speed_cap", False))
                    if block.curvature_speed_cap and block.kind == "contour":
                        block.blend_arcs = blend_arcs(mb.locus, mb.seg_lines)
                    _add_motion(add, p, mb.locus, mb.seg_lines, np.asarray(mb.seg_caps, dtype=float), m, a_pos,
                                b_pos, core_writes,
                                f"{program.path}:{block.first_line}-{block.last_line} ({block.kind})", spill)
                    # The sampled certificate (docs/verify.md): the continuous limit is no lower bound for samples.
                    cert = getattr(p, "sampled_limit_s", None)
                    cert = cert if cert is not None else p.limit_s
                    block.limit_s = float(cert) if cert is not None else 0.0
                    block.gap = p.optimality_gap
                    del p
                    mb.split = None  # its plan holds the block's samples, kept now by the part
                if index > 0 and blocks[index - 1].kind in ("contour", "rapid"):
                    # Rest between two motion blocks is a zero step, which this block's duration counts.
                    block.limit_s += T
            elif block.kind == "stop" and block.moves:
                mv = block.moves[0]
                vz = m.z_vmax if mv.rapid or mv.feed_m_s is None else min(m.z_vmax, mv.feed_m_s)
                block.rest_s = float(_core.trapezoid_duration(abs(mv.dz_m), vz, m.z_amax))
                block.limit_s = _rest_limit_s(block.rest_s, T, t_end is None, last_rest)
                rest(_rest_samples(block.rest_s, T, t_end is None, last_rest), block.first_line)
            else:
                block.limit_s = _rest_limit_s(block.rest_s, T, t_end is None, last_rest)
                rest(_rest_samples(block.rest_s, T, t_end is None, last_rest), block.first_line)
            block.duration_s = float(t_end - (before if before is not None else 0.0)) if t_end is not None else 0.0
            if block.kind in ("contour", "rapid") and before is not None and index > 0 and \
                    blocks[index - 1].kind not in ("contour", "rapid"):
                # The motion block's first period repeats the rest position: the stop's last period.
                blocks[index - 1].duration_s += T
                block.duration_s -= T
            block.planning_time_s = time.perf_counter() - started
    finally:
        if ahead is not None:
            ahead.close()
    if not parts:
        raise InputError(f"{program.path}: nothing to plan")
    if clamped:
        warnings.append(f"F above what the machine can do on {len(clamped)} feed move(s) (first at line {clamped[0]}): "
                        f"clamped to the machine's speed")
    if coupled:
        warnings.append(f"Z changes during {coupled} XY move(s): Z's speed is held within [z] vmax through the XY "
                        f"speed cap, but its acceleration is not planned (Z coupling dropped)")
    out = ProgramPlan(program, blocks, parts, m, warnings, 0.0, has_caps, blending)
    # Every sample written once, a piece at a time, for the summary's figures and the plots' series
    # (and each block's travel checked): none is kept.
    out._stats = _scan(parts, T, out._feed_lines())
    out.planning_time_s = time.perf_counter() - t0
    gap = out.optimality_gap
    if gap is not None and gap > GAP_GOAL:
        # Say why the gap is above the goal: on the sampled clock a rest-to-rest motion block
        # lands on its certificate or up to a period above it (docs/verify.md).
        motion = sum(1 for b in blocks if b.kind in ("contour", "rapid"))
        periods = (out.duration_s - out.limit_s) / T
        why = (f"within the sampled clock's rounding (up to a period for each of its {motion} motion block(s))"
               if periods <= motion + 1e-6 else
               f"more than the sampled clock's rounding explains (up to a period for each of its {motion} motion "
               f"block(s))")
        warnings.append(f"the plan is {100 * gap:.2f}% ({periods:.1f} sample periods) above its certificate, "
                        f"beyond the {100 * GAP_GOAL:g}% goal: {why}")
    if m.robots == 2 and m.contribution is not None and has_caps:
        # Bounds that keep a robot from its own ratio cost the pair time (and raise limit_s): said here.
        bind = _split.bounds_bind(RobotLimits(m.amax_a, vmax_m_s=m.vmax_a), RobotLimits(m.amax_b, vmax_m_s=m.vmax_b),
                                  m.contribution)
        if bind is not None:
            warnings.append(bind)
    use = out.feed_utilisation()
    if use is not None and use < 0.5:
        warnings.append(f"the feed moves run at {100 * use:.0f}% of their F on average: the machine's acceleration "
                        f"and the path's curvature limit them, not F")
    return out


def _split_within_windows(mb: "_MotionBlock", ext: "_split.BlockExtent", a_pos: np.ndarray, b_pos: np.ndarray,
                          d: np.ndarray, ends: Sequence[Tuple[float, float]], m: _Machine, deadline: float) -> Any:
    """The block planned at the split nearest the search's best (per axis) among those that keep
    both robots within their travel on the programmed path and end where the rest of the program
    can still be planned within it (:func:`split.shares_within`, :func:`split.travel_windows`);
    None where there is none (or no time is left)."""
    best = np.asarray(mb.split.plan.split_a, dtype=float)
    shares = []
    for j in range(2):
        lo, hi = _split.shares_within(ext, j, float(a_pos[j]), float(d[j]), m.travel_a, m.travel_b, ends[j],
                                      m.contribution)
        if lo > hi:
            return None
        # A little inside the interval: at its very end a sample on the path's extreme lands on the
        # travel's bound, and its rounding may put it an ulp outside.
        inset = min(0.25 * (hi - lo), 1e-6)
        shares.append(min(max(float(best[j]), lo + inset), hi - inset))
    remaining = deadline - time.perf_counter()
    if remaining <= 0:
        return None
    try:
        chosen = _planner()(mb.locus, start_a=tuple(a_pos), start_b=tuple(b_pos), time_budget=remaining,
                            certificate=False, **dict(mb.kwargs, split_a=tuple(shares)))
    except NoSolutionError:
        return None
    # The certificate is the same for every split within the bounds: the search's.
    return _split.with_certificate(chosen, mb.split.plan)


@dataclass
class _MotionBlock:
    """A contour or rapid block ready for the planner."""

    block: Block
    locus: "_core.Locus"  #: blended where the block's corners are
    seg_lines: np.ndarray  #: source line of every locus segment
    seg_caps: List[float]  #: speed cap of every locus segment (m/s, inf: none)
    kwargs: Dict[str, Any]  #: the planner's arguments but the start positions and the time budget
    prepare_s: float = 0.0  #: wall time of the preparation (s)
    solve_s: float = 0.0  #: wall time of the planner's call (s)
    split: Optional[_split.SplitSearch] = None  #: the split decided, where it was searched
    #: A lower bound on the block's samples (program_budget.block_samples): its weight in _BlocksAhead
    samples_low: float = 0.0


def _independent_blocks(m: _Machine) -> bool:
    """A block's plan is independent of its start positions (the samples written afterwards from
    its arc lengths) unless it is jerk-limited, whose plan holds its own samples; two threads help
    only where there are two hardware threads."""
    return all(math.isinf(j) for j in (*m.jerk_a, *m.jerk_b)) and (os.cpu_count() or 1) > 1


#: Samples that _BlocksAhead lets be planned at once (the lower bounds of the blocks in flight): the
#: core holds about 24 bytes a sample while it plans a block (its arc lengths and positions, in
#: vectors that double as they grow), so two of a long program's largest blocks planned together
#: took its peak above 500 MB; a block above this is planned alone.
IN_FLIGHT_SAMPLES = 2_000_000


class _BlocksAhead:
    """Motion blocks prepared in program order (in the calling thread: the Locus and the caps are
    Python) and planned by two worker threads meanwhile (the core releases the GIL): ``take`` hands
    them back in program order, each with the error its preparation or plan raised, if any. Planned
    from the machine's start positions: with ``sample_columns=False`` nothing planned depends on them.

    The plans start in program order, and one starts beside another only while the lower bounds
    of their samples (program_budget.block_samples) add up to at most IN_FLIGHT_SAMPLES: memory
    that follows the largest block, not two of them. The bound is the length over F; it is close
    where F sets the pace (a long slow program), and below the count where the acceleration or
    the curvature does (there two blocks larger than it says may still be planned together)."""

    WORKERS = 2

    def __init__(self, prepare: Callable[[Block], _MotionBlock], solve: Callable[..., Any],
                 start_a: Sequence[float], start_b: Sequence[float]):
        self._prepare, self._solve = prepare, solve
        self._start_a, self._start_b = tuple(start_a), tuple(start_b)
        self._pool: Optional[ThreadPoolExecutor] = None
        self._ready: Dict[int, Tuple[Optional[_MotionBlock], Optional[Future], Optional[BaseException]]] = {}
        self._gate = threading.Condition()
        self._next = 0  # the turn (in submission order) of the next plan to start
        self._in_flight = 0.0  # the lower bounds of the samples of the plans running
        self._running = 0
        self._closed = False

    def _gated(self, turn: int, mb: _MotionBlock) -> Any:
        weight = min(max(0.0, float(mb.samples_low)), 1e18)  # finite: taking it off again leaves a number
        with self._gate:
            self._gate.wait_for(lambda: self._closed or (self._next == turn and (
                self._running == 0 or self._in_flight + weight <= IN_FLIGHT_SAMPLES)))
            if self._closed:
                raise NoSolutionError("planning stopped")
            self._next += 1
            self._running += 1
            self._in_flight += weight
            self._gate.notify_all()
        try:
            return self._solve(mb, self._start_a, self._start_b)
        finally:
            with self._gate:
                self._running -= 1
                self._in_flight -= weight
                self._gate.notify_all()

    def start(self, blocks: Sequence[Tuple[int, Block]]) -> None:
        """Prepare every block and queue its plan; a block whose preparation fails ends the queue
        (the blocks after it are never reached)."""
        if hasattr(_core, "clear_interrupt"):
            _core.clear_interrupt()
        self._pool = ThreadPoolExecutor(max_workers=self.WORKERS, thread_name_prefix="servotraj-block")
        for turn, (index, block) in enumerate(blocks):
            try:
                mb = self._prepare(block)
            except Exception as e:  # noqa: BLE001 -- raised by take() at this block's turn
                self._ready[index] = (None, None, e)
                return
            self._ready[index] = (mb, self._pool.submit(self._gated, turn, mb), None)

    def take(self, index: int) -> Tuple[_MotionBlock, Any]:
        """Block ``index``'s preparation and plan (waits for it), or the error either raised."""
        mb, future, error = self._ready.pop(index)
        if error is not None:
            raise error
        assert mb is not None and future is not None
        return mb, future.result()

    def close(self) -> None:
        """Wait for the workers; plans still queued or running (an earlier block failed, or Ctrl-C)
        are cancelled or asked to stop, so that none outlives the call."""
        if self._pool is None:
            return
        with self._gate:  # plans waiting for their turn give up
            self._closed = True
            self._gate.notify_all()
        running = [f for _, f, _ in self._ready.values() if f is not None and not f.done() and not f.cancel()]
        if running and hasattr(_core, "request_interrupt"):
            _core.request_interrupt()  # the core stops at its next poll
        left = set(running)
        try:
            left = wait(running, timeout=STOP_WAIT_S).not_done
        finally:
            self._pool.shutdown(wait=not left)
            # A plan still running keeps its stop request (the process may be ending on Ctrl-C).
            if running and not left and hasattr(_core, "clear_interrupt"):
                _core.clear_interrupt()
            self._ready.clear()
            self._pool = None


#: Samples per np.take when a block's segment numbers become its lines (no full-length temporary).
_TAKE_ROWS = 65536


def _add_motion(add: Callable[..., None], p: Any, locus: "_core.Locus", seg_lines: np.ndarray, seg_caps: np.ndarray,
                m: _Machine, a_pos: np.ndarray, b_pos: np.ndarray, core_writes: bool, where: str,
                spill: Optional[Spill] = None) -> None:
    """A planned motion block as a part of the program (``add``): written from its arc lengths by the
    core when it left the samples out (``sample_columns=False``), else copied from its result. With
    ``spill``, the per-sample arrays kept for that are kept in its file, not in memory."""
    keep = spill.keep if spill is not None else (lambda x: x)  # noqa: E731
    s = np.asarray(p.s, dtype=float)
    n = int(s.size)
    step = _split.step_split_of(p)
    if step is not None:
        # A straight block with its split per step: written here, A and B along the line.
        travel = tuple(None if lim is None else lim.travel_m for lim in (p.robot_a_limits, p.robot_b_limits))
        q0 = np.asarray(locus.start, dtype=float)
        ends = [np.empty((1, 2)) for _ in range(3)]
        last = _split.StepSplit(step.direction, step.a_m[-1:], step.b_m[-1:])
        _split.write_step_split(last, q0, a_pos, b_pos, *ends)
        direction, a_m, b_m, T = step.direction, keep(step.a_m), keep(step.b_m), p.sample_time_s

        def positions(lo: int, hi: int, s_part: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray,
                      checked: bool) -> None:
            part = _split.StepSplit(direction, a_m[lo:hi], b_m[lo:hi])
            try:
                _split.write_step_split(part, q0, a_pos, b_pos, a, b, c, travel=travel if checked else (None, None),
                                        sample_time=T)
            except NoSolutionError as e:
                raise NoSolutionError(f"{where}: {e}") from None

        a_last, b_last, c_last = (e[0].copy() for e in ends)
    elif core_writes and np.asarray(p.robot_a).shape[0] != n:
        # The input of the plan's own robots from this block's start; its last sample without the
        # travel (the whole block is checked when it is written).
        inp = mintime.samples_input(p.robots, p.sample_time_s, a_pos, b_pos, p.robot_a_limits, p.robot_b_limits)
        free = mintime.samples_input(p.robots, p.sample_time_s, a_pos, b_pos)
        split = np.asarray(p.split_a, dtype=float)
        ends = [np.empty((1, 2)) for _ in range(3)]
        _core.write_mintime_samples(locus, free, split, s[-1:], *ends)

        def positions(lo: int, hi: int, s_part: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray,
                      checked: bool) -> None:
            try:
                _core.write_mintime_samples(locus, inp if checked else free, split, s_part, a, b, c)
            except NoSolutionError as e:
                raise NoSolutionError(f"{where}: {e}") from None

        a_last, b_last, c_last = (e[0].copy() for e in ends)
    else:
        a_src, b_src, c_src = np.asarray(p.robot_a), np.asarray(p.robot_b), np.asarray(p.relative)
        a_last, b_last, c_last = a_src[-1].copy(), b_src[-1].copy(), c_src[-1].copy()
        a_src, b_src, c_src = keep(a_src), keep(b_src), keep(c_src)

        def positions(lo: int, hi: int, s_part: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray,
                      checked: bool) -> None:
            a[:], b[:], c[:] = a_src[lo:hi], b_src[lo:hi], c_src[lo:hi]

    s = keep(s)

    def write(lo: int, hi: int, a: np.ndarray, b: np.ndarray, c: np.ndarray, line: np.ndarray, cap: np.ndarray,
              checked: bool) -> None:
        s_part = s[lo:hi]
        positions(lo, hi, s_part, a, b, c, checked)
        # A sample at a joint belongs to the move under way: the one it starts, except at the end.
        _core.segments_under_way(locus, s_part, line)
        for i in range(0, hi - lo, _TAKE_ROWS):
            seg = line[i:i + _TAKE_ROWS]
            np.take(seg_caps, seg, out=cap[i:i + _TAKE_ROWS])
            seg[:] = seg_lines[seg]

    add(n, write, a_last, b_last, c_last)


def _steps_to_rest(d: float, h: float, v_step: float, j: float = math.inf) -> np.ndarray:
    """The step lengths of a least-time rest-to-rest move of ``d`` on the sampled clock (docs/verify.md,
    a line's certificate): n steps min(k, n + 1 - k, v_step / h) h with R(n) >= d, scaled to sum to d.
    With ``j`` (the bound on a step's second difference, jerk T^3) finite: steps whose differences
    ramp by at most j up to h and back (_jerk_steps)."""
    if math.isfinite(j):
        return _jerk_steps(d, h, v_step, j)
    n = 1
    while True:
        k = np.arange(1, n + 1, dtype=float)
        prof = np.minimum(np.minimum(k, n + 1 - k) * h, v_step)
        if prof.sum() >= d * (1 - 1e-12):
            return prof * (d / prof.sum())
        n = max(n + 1, int(n * 1.5)) if prof.sum() < 0.25 * d else n + 1


def _jerk_steps(d: float, h: float, v_step: float, j: float) -> np.ndarray:
    """Rest-to-rest steps summing to ``d`` whose first differences (second differences of the
    positions) stay within ``h``, whose second differences (the third) stay within ``j``, from and
    back to rest held before and after, and each at most ``v_step``: the differences rise by j up to
    h and fall again (m of them), the steps then hold (c >= 1 periods, so that the rise's last j and
    the fall's first -j are never adjacent) and fall back the same way. Scaled down to sum to d,
    every bound still holds.

    The search for m and c is linear in m: the steps' largest is the rise's sum P(m) and their sum
    (m + c) P(m) (the rise is symmetric), in closed form; where that lands within 1e-9 of a bound,
    the steps themselves decide, so the result is the same as building them for every m."""
    j = min(j, h, v_step)

    def steps(m: int, c: int) -> np.ndarray:
        k = np.arange(1, m + 1, dtype=float)
        rise = np.minimum(np.minimum(k, m + 1 - k) * j, h)
        return np.cumsum(np.concatenate([rise, np.zeros(c), -rise[::-1]]))[:-1]  # the last is 0: at rest

    p = int(h // j)  # the rises below h: k j <= h exactly for k <= p
    while (p + 1) * j <= h:
        p += 1
    while p > 1 and p * j > h:
        p -= 1

    def peak(m: int) -> float:
        """The largest step, P(m) = sum over k of min(min(k, m + 1 - k) j, h)."""
        q = m // 2
        t = min(q, p)
        return 2.0 * (j * t * (t + 1) / 2.0 + (q - t) * h) + (min((q + 1) * j, h) if m % 2 else 0.0)

    def largest_within(m: int) -> bool:
        """steps(m, 1).max() <= v_step, built only where the closed form is within 1e-9 of v_step."""
        top = peak(m)
        if math.isfinite(v_step) and abs(top - v_step) <= 1e-9 * v_step:
            top = float(steps(m, 1).max())
        return top <= v_step

    def short_of(m: int, c: int, bound: float) -> bool:
        """steps(m, c).sum() < bound, built only where the closed form is within 1e-9 of it."""
        total = (m + c) * peak(m)
        if abs(total - bound) <= 1e-9 * bound:
            total = float(steps(m, c).sum())
        return total < bound

    m = 1
    while largest_within(m + 1) and short_of(m, 1, d):
        m += 1
    c = 1
    while short_of(m, c, d * (1 - 1e-12)):
        c = max(c + 1, int(c * 1.5))
    prof = steps(m, c)
    return prof * (d / prof.sum())


def _split_bounds(m: _Machine) -> Tuple[float, float]:
    """The bounds of robot A's share that the split keeps to: the (4.15) bounds where given, else [0, 1]."""
    return m.contribution if m.contribution is not None else (0.0, 1.0)


def _micro_block(moves: Sequence[Move], m: _Machine, a_pos: np.ndarray, b_pos: np.ndarray):
    """A contour or rapid whose whole XY motion is below a Locus piece (1 um): each move on its own,
    straight (an arc by points on it), rest to rest at the sampled clock's least time (within the
    jerk limits too, where the machine has them), exact stops between. Returns (samples, writer, A,
    B and relative at its end, certificate in s)."""
    T = m.sample_time_s
    two = m.robots == 2
    # Robot A's share of the relative motion: the robots' weakest axes in proportion, within (4.15).
    if two:
        ra, rb = min(m.amax_a), min(m.amax_b)
        lo, hi = _split_bounds(m)
        lam = min(max(ra / (ra + rb), lo), hi)
    else:
        lam = 1.0
    pts: List[np.ndarray] = [np.asarray(moves[0].start[:2], float)]
    lines: List[int] = []
    caps: List[float] = []
    for mv, cap in zip(moves, move_caps_m_s(moves, m)):
        if mv.center is None:
            way = [np.asarray(mv.end[:2], float)]
        else:
            r, sweep = gcode.arc_sweep(mv.start[:2], mv.end[:2], mv.center, mv.ccw)
            c = np.asarray(mv.center, float)
            a0 = math.atan2(mv.start[1] - c[1], mv.start[0] - c[0])
            k = max(2, int(math.ceil(abs(sweep) / 0.05)))
            way = [c + r * np.array([math.cos(a0 + sweep * i / k), math.sin(a0 + sweep * i / k)]) for i in range(1, k)]
            way.append(np.asarray(mv.end[:2], float))
        for q in way:
            if np.hypot(*(q - pts[-1])) > 0:
                pts.append(q)
                lines.append(mv.line)
                caps.append(cap)
    rel = [pts[0]]
    row_line = [lines[0] if lines else moves[0].line]

    def share(limit_a: Sequence[float], limit_b: Sequence[float], u: np.ndarray) -> float:
        """The largest path-level value of a per-axis limit along direction u, by each robot's share."""
        out = math.inf
        for j in range(2):
            if u[j] > 0:
                out = min(out, limit_a[j] / (lam * u[j]) if lam > 0 else math.inf,
                          limit_b[j] / ((1 - lam) * u[j]) if two and lam < 1 else math.inf)
        return out

    for i in range(1, len(pts)):
        delta = pts[i] - pts[i - 1]
        d = float(np.hypot(*delta))
        u = np.abs(delta) / d
        h = share(m.amax_a, m.amax_b, u)  # largest second difference of the step length
        v = min(caps[i - 1], share(m.vmax_a, m.vmax_b, u))
        jerk = share(m.jerk_a, m.jerk_b, u)  # inf without jerk limits
        steps = _steps_to_rest(d, h * T * T, v * T, jerk * T ** 3)
        if i > 1:  # the corner sample held: a zero step, one period (as at a corner of a Locus)
            rel.append(rel[-1])
            row_line.append(lines[i - 1])
        done = np.cumsum(steps)
        done[-1] = d
        for s_ in done:
            rel.append(pts[i - 1] + delta * (s_ / d))
            row_line.append(lines[i - 1])
    rel_arr = np.asarray(rel)
    rel_arr[-1] = pts[-1]
    move = rel_arr - rel_arr[0]
    a_arr = a_pos + lam * move
    b_arr = b_pos - (1 - lam) * move if two else np.tile(b_pos, (len(rel), 1))
    ln_arr = np.asarray(row_line, dtype=np.int64)
    cap_of = {ln: c for ln, c in zip(lines, caps)}
    cap_arr = np.asarray([cap_of.get(int(x), math.inf) for x in ln_arr])
    # The certificate: every plan moves each axis by the block's end-to-end displacement at least,
    # rest to rest, within the relative motion's bounds (both robots' limits add); no stop in
    # between is forced (collinear moves and an arc's points need none), nor is the feed counted.
    cert = 0.0
    for j, dj in enumerate(np.abs(pts[-1] - pts[0])):
        if dj > 0:
            # Under (4.15) bounds, what a share within them allows (split.pair_limit; without, the sum).
            h_rel = (_split.pair_limit(m.amax_a[j], m.amax_b[j], m.contribution) if two else m.amax_a[j]) * T * T
            v_rel = (_split.pair_limit(m.vmax_a[j], m.vmax_b[j], m.contribution) if two else m.vmax_a[j]) * T
            cert = max(cert, T * _steps_to_rest(float(dj), h_rel, v_rel).size)

    def write(lo: int, hi: int, a: np.ndarray, b: np.ndarray, c: np.ndarray, ln: np.ndarray, cap: np.ndarray,
              checked: bool) -> None:
        a[:], b[:], c[:], ln[:], cap[:] = a_arr[lo:hi], b_arr[lo:hi], rel_arr[lo:hi], ln_arr[lo:hi], cap_arr[lo:hi]

    return len(rel), write, a_arr[-1].copy(), b_arr[-1].copy(), rel_arr[-1].copy(), cert


@dataclass
class _Part:
    """One block's samples: ``n`` rows, written by ``write(lo, hi, t, a, b, c, line, cap, checked)``
    for its rows lo .. hi - 1 into arrays of hi - lo rows (each row depends on its own sample
    alone, so any split of the rows writes the same values); ``checked``: raise where a robot
    leaves its travel (the message names the time from the first row written)."""

    n: int  #: the block's samples
    write: Callable[..., None]  #: the writer, as above


def _buffers(n: int) -> Tuple[np.ndarray, ...]:
    return np.empty(n), np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2)), np.empty(n, dtype=np.int64), np.empty(n)


def _write_parts(parts: List[_Part]) -> Tuple[np.ndarray, ...]:
    """The program's columns, allocated once and written block by block: t, A, B, relative, line, cap."""
    cols = _buffers(int(sum(part.n for part in parts)))
    i = 0
    for part in parts:
        part.write(0, part.n, *(c[i:i + part.n] for c in cols), False)
        i += part.n
    return cols


def _chunks(parts: List[_Part], rows: int, checked: bool = False) -> Iterator[Tuple[np.ndarray, ...]]:
    """The program's columns (t, A, B, relative, line, cap) ``rows`` samples at a time (the last
    piece shorter), written into the same buffers each time. With ``checked``, each block's travel
    is checked; where a piece of a block fails it, the whole block is written again (checked) so
    that the message names the time as a whole block's write does."""
    buf = _buffers(rows)
    fill = 0
    for part in parts:
        done = 0
        while done < part.n:
            k = min(part.n - done, rows - fill)
            try:
                part.write(done, done + k, *(c[fill:fill + k] for c in buf), checked)
            except NoSolutionError:
                if checked and k != part.n:
                    part.write(0, part.n, *_buffers(part.n), True)
                raise
            fill += k
            done += k
            if fill == rows:
                yield buf
                fill = 0
    if fill:
        yield tuple(c[:fill] for c in buf)


@dataclass
class _PlotSeries:
    """The steps' speeds thinned for drawing (plots_program.speed_envelope's pieces: each of
    ``stride`` steps, its fastest and slowest kept) and the samples the plots take at the pieces."""

    stride: int  #: steps per piece
    starts: np.ndarray  #: first step of each piece
    fastest: np.ndarray  #: the fastest step of each piece (m/s)
    slowest: np.ndarray  #: the slowest step of each piece (m/s)
    points: np.ndarray  #: the relative motion at each piece's first step, and at the last sample (m)
    t: np.ndarray  #: the time at the end of each piece's first step (s)
    cap: np.ndarray  #: the cap in force there (m/s, inf: none)
    feed: np.ndarray  #: whether that sample is on a feed move


@dataclass
class _Stats:
    """What the summary and the plots take from the samples, found in one pass over them."""

    samples: int
    t_first: float
    t_last: float
    top_speed_m_s: float
    speed_over_cap: Optional[float]
    feed_utilisation: Optional[float]
    plot: _PlotSeries


def _line_table(lines: np.ndarray) -> np.ndarray:
    """A table indexed by source line, True at each of ``lines`` (whole numbers, as source lines are)."""
    idx = np.asarray(lines).astype(np.int64)
    idx = idx[idx >= 0]
    table = np.zeros(int(idx.max(initial=-1)) + 1, dtype=bool)
    table[idx] = True
    return table


def _on_lines(line: np.ndarray, table: np.ndarray) -> np.ndarray:
    """np.isin(line, lines) for the whole-numbered ``line`` (samples' source lines) by the table of
    :func:`_line_table`: one lookup a sample, not a sort of each piece."""
    inside = (line >= 0) & (line < table.size)
    if table.size == 0:
        return inside
    return table[np.where(inside, line, 0)] & inside


def _scan(parts: List[_Part], T: float, feed_lines: np.ndarray) -> _Stats:
    """The summary's figures and the plots' series, from the samples written a piece at a time (each
    block's travel checked on the way). The steps are taken in windows of _TAKE_ROWS from the first,
    as the whole columns' figures were: the same maxima, and the same sums added in the same order."""
    from .plots_program import MAX_DRAWN

    n = int(sum(part.n for part in parts))
    steps_n = max(n - 1, 0)
    stride = max(1, int(np.ceil(steps_n / MAX_DRAWN)))
    starts = np.arange(0, steps_n, stride)
    fastest = np.full(starts.size, -math.inf)
    slowest = np.full(starts.size, math.inf)
    points = np.empty((starts.size + 1, 2)) if steps_n else np.empty((1, 2))
    at_t, at_cap = np.empty(starts.size), np.empty(starts.size)
    at_feed = np.zeros(starts.size, dtype=bool)
    top, ratio = -math.inf, None
    allowed = travelled = 0.0
    any_ok = False
    t_first = t_last = 0.0
    held: Optional[Tuple[np.ndarray, ...]] = None  # the piece before, kept until the next one's first sample
    feed_table = _line_table(feed_lines)
    base = 0  # its first sample

    def steps_of(c: np.ndarray, t: np.ndarray, line: np.ndarray, cap: np.ndarray, first: int, count: int) -> None:
        """Steps first .. first + count - 1, from samples first .. first + count (c etc. from ``first``)."""
        nonlocal top, ratio, allowed, travelled, any_ok
        for i in range(0, count, _TAKE_ROWS):
            j = min(i + _TAKE_ROWS, count)
            steps = _step_lengths(c[i:j + 1])
            speed = steps / T
            top = max(top, float(speed.max()))
            cp = cap[i + 1:j + 1]
            finite = np.isfinite(cp) & (speed > 0)
            if finite.any():
                r = float(np.max(speed[finite] / cp[finite]))
                ratio = r if ratio is None else max(ratio, r)
            feed = _on_lines(line[i:j + 1], feed_table)
            cf = np.where(feed, cap[i:j + 1], np.inf)
            step_cap = np.minimum(cf[1:], cf[:-1])
            ok = np.isfinite(step_cap)
            ok &= step_cap > 0
            if ok.any():
                any_ok = True
                allowed += float(step_cap[ok].sum())
                travelled += float(steps[ok].sum())
            # The plots' pieces: each step's piece by its global index g // stride; a piece starts at the
            # steps with g % stride == 0 (found by arithmetic: the steps are consecutive).
            g0 = first + i
            on = np.arange((-g0) % stride, j - i, stride)
            cut = on if on.size and on[0] == 0 else np.concatenate([[0], on])
            k = (g0 + cut) // stride
            fastest[k] = np.maximum(fastest[k], np.maximum.reduceat(speed, cut))
            slowest[k] = np.minimum(slowest[k], np.minimum.reduceat(speed, cut))
            # The samples at the pieces: the relative motion at a piece's first step, the rest one later.
            if on.size:
                q = (g0 + on) // stride
                points[q] = c[i + on]
                at_t[q], at_cap[q] = t[i + 1 + on], cap[i + 1 + on]
                at_feed[q] = feed[1 + on]

    for piece in _chunks(parts, CHUNK_ROWS, checked=True):
        t, _a, _b, c, line, cap = piece
        if held is None:
            t_first = float(t[0])
        else:
            ht, hc, hl, hcap = held
            steps_of(np.concatenate([hc, c[:1]]), np.concatenate([ht, t[:1]]), np.concatenate([hl, line[:1]]),
                     np.concatenate([hcap, cap[:1]]), base, ht.size)
            base += ht.size
        held = (t.copy(), c.copy(), line.copy(), cap.copy())
    if held is not None:
        ht, hc, hl, hcap = held
        if ht.size > 1:
            steps_of(hc, ht, hl, hcap, base, ht.size - 1)
        t_last = float(ht[-1])
        points[-1] = hc[-1]
    feed_use = travelled / (allowed * T) if any_ok else None
    plot = _PlotSeries(stride, starts, fastest, slowest, points, at_t, at_cap, at_feed)
    return _Stats(n, t_first, t_last, top if steps_n else 0.0, ratio, feed_use, plot)


def _rest_samples(rest_s: float, T: float, first: bool, last: bool) -> int:
    """Samples at rest for a stop or dwell of ``rest_s`` (at least one, so that every stop has a
    sample). XY is at rest from the sample before the stop's first (the previous block's landing,
    or the program's start sample when it is ``first``) to its last; the ``last`` stop of a run of
    stops and dwells (a motion block next) also has the next block's first
    sample, which repeats the rest position one period later. So a stop whose next block moves
    needs one period fewer of its own: a rest of whole periods, at least ``rest_s``, and no period
    spent twice at a join."""
    n = math.ceil(rest_s / T - 1e-9) + (1 if first else 0) - (1 if last else 0)
    return max(1, n)


def _rest_limit_s(rest_s: float, T: float, first: bool, last: bool) -> float:
    """A stop's or dwell's certificate: its time ``rest_s``, or more where the samples force it. Each
    has a sample of its own (one period); the last of a run of stops (``last``: a motion block next)
    spans its n >= 1 samples and the next block's repeated first sample, (n + 1) T >= rest_s
    (verify's rest check): whole periods, at least two. One inside a run (a stop or dwell next) is at
    rest from the sample before its first to its last, n T >= rest_s: whole periods too, at least one
    (as _rest_samples). The program's first block also holds the start sample, which spans no period."""
    if first:
        return rest_s
    if not last:
        return max(1, math.ceil(rest_s / T - 1e-9)) * T
    return max(rest_s, max(2, math.ceil(rest_s / T - 1e-9)) * T)


def settings_from_mintime(mintime_settings: Dict[str, Any]) -> Dict[str, Any]:
    """Program settings from ``servotraj mintime`` settings whose locus is a G-code file: every key
    both commands know is carried over, tables included."""
    settings = SCHEMA.defaults()
    for table, values in mintime_settings.items():
        if table not in settings:
            continue
        for key, value in values.items():
            if key in settings[table] and value is not None:
                settings[table][key] = value
    settings[""]["program"] = mintime_settings[""]["locus"]
    return settings


def plan(settings: Dict[str, Any]) -> ProgramPlan:
    """Read ``settings[""]["program"]`` whole, then plan it (the planner protocol)."""
    path = settings[""].get("program")
    if not path:
        raise InputError("program: no G-code file given (--program FILE)")
    return plan_program(gcode.read_program(path), settings)
