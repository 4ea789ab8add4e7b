"""How many samples a program needs, bounded from below before anything is planned.

A feed of ``F0.000000001`` or a ``G4 P`` of days is a valid program that no planner can sample:
one period T per sample, so a move of length d at most at speed v needs at least d / (v T)
samples, and a dwell of s seconds s / T. :func:`check_program_samples` refuses a program whose
samples are unaffordable (more than :data:`MAX_PROGRAM_SAMPLES` in all, about 4 GB of columns),
and :func:`check_block_samples` a motion block that needs more samples than the planner's budget
of path evaluations (one evaluation per sample at least), each with one line naming the file,
the line and the count, before anything is allocated.

Each move counts at its own XY speed cap (F with Z's coupling, within the machine's speed along
it), never at a neighbour's: a slow move between fast ones needs its own samples. Why that holds
for a blended path (docs/verify.md, "Sixth stop: budget and review leftovers"): a blend arc's cap
is the lower of its two neighbours' (program._blend_caps) and blending merges only pieces at the
same cap (blend.hpp), so every piece of the planned path beside move k is held to k's cap or below;
the path passes within ``e`` of each of k's ends (e = the corner tolerance in force plus the
chord tolerance, :func:`reach_m`, plus :data:`ABSORBED_M` for what a Locus absorbs), so between
its nearest points to them it runs at least :func:`reach_free_m` of the move, at k's cap at most,
and these stretches of consecutive moves do not overlap.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, List, Optional, Sequence, Tuple

from .blocks import Block
from .errors import InputError
from .gcode import Move

__all__ = ["MAX_PROGRAM_SAMPLES", "ABSORBED_M", "SHORT_PIECE_M", "reach_free_m", "move_samples", "block_samples",
           "check_program_samples", "check_block_samples", "check_program", "reach_m", "z_stop_time_s",
           "MIN_STEP_BUDGET"]

#: Most samples a whole program may need (about 136 B a sample while planned and verified: about
#: 4 GB; 17 h of motion at T = 2 ms; the longest real program seen, a 13 h outline, needs 23.5 M).
MAX_PROGRAM_SAMPLES = 30_000_000


#: How far a Locus may move a programmed end (m): it absorbs a move below its shortest piece
#: (kMinPiece_m, 1 um) into the next piece, whose ends then lie within about 2 kMinPiece_m of the
#: programmed ones (locus.hpp).
ABSORBED_M = 2e-6

#: Blending merges a piece shorter than this into a neighbouring line (blend.cpp's kShortPiece_m):
#: an arc that short may be run along its chord.
SHORT_PIECE_M = 10e-6


def _chord_m(move: Move) -> float:
    return math.hypot(move.end[0] - move.start[0], move.end[1] - move.start[1])


def reach_free_m(move: Move, reach_m_: float) -> float:
    """A lower bound on the length of the path a plan runs beside ``move`` (m), between its nearest
    points to the move's two ends, when it passes within ``reach_m_`` of each (0 where none).

    A line: its chord less ``2 reach``. An arc of radius r and sweep theta: a blend takes at most
    half of it from either end (its tangent points lie within half of each neighbour, blend.hpp),
    so the path runs from within ``reach`` of the start to a point at arc length a <= r theta / 2 on
    it, along the arc, and from a point b <= r theta / 2 before the end to within ``reach`` of it:
    at least chord(a) + (r theta - a - b) + chord(b) - 2 reach, least at a = b = r theta / 2 (chord(u)
    - u decreases), i.e. 4 r sin(theta / 4) - 2 reach: at least the chord, 2 / pi of the arc's
    length for a full circle. An arc below :data:`SHORT_PIECE_M` may be merged into a line: its
    chord."""
    if move.center is None or move.xy_length_m < SHORT_PIECE_M:
        d = _chord_m(move)
    else:
        from .gcode import arc_sweep

        r, sweep = arc_sweep(move.start[:2], move.end[:2], move.center, move.ccw)
        d = 4.0 * r * math.sin(min(abs(sweep), 2.0 * math.pi) / 4.0)
    return max(0.0, d - 2.0 * reach_m_)


def move_samples(moves: Sequence[Move], caps_m_s: Sequence[float], tol_m: float, sample_time_s: float) -> List[float]:
    """A lower bound on the samples each move of a contour or rapid needs: the length the plan runs
    beside it (:func:`reach_free_m`, with ``tol_m`` + :data:`ABSORBED_M`) over its own XY speed cap
    (m/s), over T."""
    out: List[float] = []
    e = tol_m + ABSORBED_M
    hypot = math.hypot
    for mv, v in zip(moves, caps_m_s):
        if mv.center is None:  # reach_free_m of a line, written out (tens of thousands of moves)
            start, end = mv.start, mv.end
            d = max(0.0, hypot(end[0] - start[0], end[1] - start[1]) - 2.0 * e)
        else:
            d = reach_free_m(mv, e)
        if d <= 0:
            out.append(0.0)
            continue
        out.append(d / (v * sample_time_s) if v > 0 else math.inf)
    return out


def block_samples(block: Block, caps_m_s: Sequence[float], tol_m: float, sample_time_s: float) -> Tuple[float, int]:
    """(a lower bound on the block's samples, the line of its largest share)."""
    if block.kind in ("contour", "rapid") and block.moves:
        per = move_samples(block.moves, caps_m_s, tol_m, sample_time_s)
        k = max(range(len(per)), key=per.__getitem__)
        return float(sum(per)), block.moves[k].line
    return block.rest_s / sample_time_s, block.first_line


def _unaffordable(path: Path, line: int, need: float, what: str, bound: str, sample_time_s: float) -> InputError:
    return InputError(f"{path}:{line}: {what} needs at least {need:.3g} samples at sample_time {sample_time_s:g} s "
                      f"({need * sample_time_s:.3g} s of motion and rest), more than {bound}; check the F, P or "
                      f"coordinate words there, or use a longer sample time")


def check_program_samples(path: Path, blocks: Sequence[Block], caps: Sequence[Sequence[float]],
                          tol_m: Sequence[float], sample_time_s: float, z_time_s: Sequence[float]) -> List[float]:
    """InputError naming the line of the largest share when the whole program needs more than
    :data:`MAX_PROGRAM_SAMPLES` samples. ``caps[i]`` are block i's moves' XY speed caps (m/s),
    ``tol_m[i]`` how far its plan may pass from a move's end (:func:`reach_m`) and ``z_time_s[i]``
    a lower bound on the time of its Z-only move (0 for the others). Returns each block's lower
    bound."""
    total = 0.0
    worst = (-1.0, 0)
    out: List[float] = []
    for block, cap, tol, z_s in zip(blocks, caps, tol_m, z_time_s):
        n, line = block_samples(block, cap, tol, sample_time_s)
        n += z_s / sample_time_s
        out.append(n)
        total += n
        if n > worst[0]:
            worst = (n, line)
    if not total <= MAX_PROGRAM_SAMPLES:
        raise _unaffordable(path, worst[1], total, f"the program ({worst[0]:.3g} of them for the block of this line)",
                            f"the {MAX_PROGRAM_SAMPLES} a plan may have (about 4 GB)", sample_time_s)
    return out


def check_block_samples(path: Path, block: Block, caps_m_s: Sequence[float], tol_m: float, sample_time_s: float,
                        step_budget: int) -> None:
    """InputError naming the line of the largest share when a motion block needs more samples than
    the planner's ``step_budget`` of path evaluations allows (one evaluation per sample at least)."""
    n, line = block_samples(block, caps_m_s, tol_m, sample_time_s)
    if not n <= step_budget:
        raise _unaffordable(path, line, n, f"the {block.kind} of lines {block.first_line}-{block.last_line}",
                            f"the planner's budget of {step_budget} path evaluations", sample_time_s)


def z_stop_time_s(block: Block, z_vmax_m_s: float) -> float:
    """A lower bound on the time of a Z-only stop (s): its Z travel at its speed cap."""
    if block.kind != "stop" or not block.moves:
        return 0.0
    mv = block.moves[0]
    vz = z_vmax_m_s if mv.rapid or mv.feed_m_s is None else min(z_vmax_m_s, mv.feed_m_s)
    return abs(mv.dz_m) / vz if vz > 0 else math.inf


def reach_m(block: Block, m: Any) -> float:
    """How far the plan may pass from a move's end (m): the largest corner tolerance in force on
    the block's moves (G64 P, or the default) and the chord tolerance."""
    tol = max((m.corner_tolerance_m if mv.corner_tolerance_m is None else mv.corner_tolerance_m
               for mv in block.moves), default=0.0)
    return max(tol, m.corner_tolerance_m) + m.chord_tolerance_m


#: The least budget of path evaluations a motion block has (program.py: 20 M, more per 100 segments).
MIN_STEP_BUDGET = 20_000_000


def check_program(path: Path, blocks: Sequence[Block], m: Any, caps_m_s: Sequence[Sequence[float]],
                  lows: Optional[List[float]] = None) -> List[int]:
    """:func:`check_program_samples` on a program's blocks under the machine ``m`` (program.py's
    _Machine: sample_time_s, z_vmax, corner and chord tolerances), ``caps_m_s[i]`` block i's moves'
    XY speed caps (program.move_caps_m_s; empty for a stop or dwell). Returns the indices of the
    motion blocks that need more than :data:`MIN_STEP_BUDGET` samples: only these can exceed their
    own budget (:func:`check_block_samples`). ``lows``, when given, receives each block's lower bound
    on its samples (a motion block's is its :func:`block_samples` count)."""
    # Each block its own reach: one large G64 P elsewhere must not excuse every other block.
    reach = [reach_m(b, m) if b.kind in ("contour", "rapid") else 0.0 for b in blocks]
    need = check_program_samples(path, blocks, caps_m_s, reach, m.sample_time_s,
                                 [z_stop_time_s(b, m.z_vmax) for b in blocks])
    if lows is not None:
        lows.extend(need)
    return [i for i, (b, n) in enumerate(zip(blocks, need)) if b.kind in ("contour", "rapid") and n > MIN_STEP_BUDGET]
