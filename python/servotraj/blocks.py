"""The program model: a read G-code program as blocks, and the Locus of a contour.

A program (:func:`servotraj.gcode.read_program`) is a sequence of blocks, in order:

* ``contour``: consecutive feed moves (G1/G2/G3) that change X or Y, with nothing between them
  that stops the XY motion (S, F, M3/M5, G64 and the like do not);
* ``rapid``: consecutive G0 moves that change X or Y;
* ``dwell``: G4 P;
* ``stop``: a Z-only move (XY at rest), M0, M1, M6 (tool change);
* ``end``: M2 or M30.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from itertools import chain
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .gcode import Move, Program

__all__ = ["Block", "blend_arcs", "blocks_of", "contour_locus"]


@dataclass
class Block:
    """One block of the program and its share of the plan."""

    kind: str  #: "contour", "rapid", "dwell", "stop" or "end"
    first_line: int  #: first source line
    last_line: int  #: last source line
    moves: List[Move] = field(default_factory=list)  #: the moves of a contour, rapid or Z-only stop
    what: str = ""  #: for stops and dwells: "M0", "G4 P0.5", "Z-only move", ...
    rest_s: float = 0.0  #: for dwells and stops: the time at rest (s)
    duration_s: float = 0.0  #: time from the end of the previous block to the end of this one (s)
    limit_s: float = 0.0  #: this block's time-optimal limit (s)
    planning_time_s: float = 0.0  #: wall time spent planning it (s)
    gap: Optional[float] = None  #: duration / limit - 1 of the block's own motion
    #: contours and rapids of two robots: robot A's share of each axis of the relative motion (split.py)
    #: ("per step": a straight block whose split is chosen per step, split.step_split_plan)
    split_a: Union[None, str, Tuple[float, float]] = None
    #: with split_a "per step": robot A's least and largest share of a step
    split_a_range: Optional[Tuple[float, float]] = None
    #: its plan held every step within the continuous curvature speed limit (the planner's speed_cap)
    curvature_speed_cap: Optional[bool] = None
    #: the blend arcs of its path, [line it leaves, centre x, centre y, radius, start angle, sweep]
    #: (m, rad): where the path curves besides the programmed arcs, for verify's curvature check
    blend_arcs: Optional[List[List[float]]] = None

    def row(self) -> Dict[str, Any]:
        """The summary's entry."""
        out: Dict[str, Any] = {"kind": self.kind, "first_line": self.first_line, "last_line": self.last_line,
                               "duration_s": self.duration_s, "limit_s": self.limit_s}
        if self.what:
            out["what"] = self.what
        if self.moves and self.kind in ("contour", "rapid"):
            out["moves"] = len(self.moves)
            out["xy_length_m"] = float(sum(m.xy_length_m for m in self.moves))
        if self.split_a is not None:
            out["split_a"] = self.split_a if isinstance(self.split_a, str) else list(self.split_a)
        if self.split_a_range is not None:
            out["split_a_range"] = list(self.split_a_range)
        if self.curvature_speed_cap is not None:
            out["curvature_speed_cap"] = self.curvature_speed_cap
        if self.blend_arcs is not None:
            out["blend_arcs"] = self.blend_arcs
        return out


def blend_arcs(locus: Any, seg_lines: Sequence[int]) -> List[List[float]]:
    """The blend arcs of a planned locus (segments that blending inserted), each as [the source line
    of the segment it carries (the one it leaves), centre x, centre y, radius, start angle, sweep]."""
    rows = _core.locus_blend_arcs(locus)  # one row each, from the core: a contour has tens of thousands
    if rows.shape[0] == 0:
        return []
    lines = np.asarray(seg_lines)[rows[:, 0].astype(np.intp)]
    return [[int(line), *row] for line, row in zip(lines.tolist(), rows[:, 1:].tolist())]


def blocks_of(program: Program) -> List[Block]:
    """Split a program into its blocks, in order."""
    out: List[Block] = []
    run: List[Move] = []
    run_kind = ""

    def flush() -> None:
        nonlocal run, run_kind
        if run:
            out.append(Block(run_kind, run[0].line, run[-1].line, list(run)))
        run, run_kind = [], ""

    for item in program.items:
        if isinstance(item, Move):
            if not item.moves_xy:
                flush()
                out.append(Block("stop", item.line, item.line, [item], "Z-only move"))
                continue
            kind = "rapid" if item.rapid else "contour"
            if kind != run_kind:
                flush()
                run_kind = kind
            run.append(item)
        else:
            flush()
            if item.kind == "dwell":
                out.append(Block("dwell", item.line, item.line, what=item.what, rest_s=item.seconds))
            elif item.kind == "stop":
                out.append(Block("stop", item.line, item.line, what=item.what))
            else:
                out.append(Block("end", item.line, item.line, what=item.what))
    flush()
    return out


def contour_locus(moves: Sequence[Move]) -> "_core.Locus":
    """The XY Locus of consecutive moves (m), each segment tagged with its source line: appended in one
    core call (``_core.append_moves``, as ``line_to`` / ``arc_to`` move by move); a move the core refuses
    raises InputError "line N: ..."."""
    locus = _core.Locus(list(moves[0].start[:2]))
    n = len(moves)
    flat = chain.from_iterable
    ends = np.fromiter(flat(m.end for m in moves), dtype=float, count=3 * n).reshape(n, 3)[:, :2]
    kinds = np.fromiter((0 if m.center is None else (2 if m.ccw else 1) for m in moves), dtype=np.int32, count=n)
    centers = np.fromiter(flat((0.0, 0.0) if m.center is None else m.center for m in moves), dtype=float,
                          count=2 * n).reshape(n, 2)
    tol = np.fromiter((m.radius_tol_m for m in moves), dtype=float, count=n)
    tags = np.fromiter((m.line for m in moves), dtype=np.int32, count=n)
    _core.append_moves(locus, ends, kinds, centers, tol, tags)
    return locus
