"""mintime on long CAM-like paths: planning time of the call users make (``plan_along`` with its
certificate) against path length, and the 40 000-segment pocket of ../shared/realworld.

    .venv/bin/python bench/mintime_scaling.py [--sizes N ...] [--repeats R]

Random polylines of N segments of 0.05-1.5 mm (a few below a micrometre), a corner at every
joint as CAM writes them, two robots at amax = 1 m/s^2, T = 2 ms. Goal: time linear in length
(the per-metre figure flat), and the pocket (every feed contour of cncjs_tball-pocket.gcode, read
by the small reader here: G0/G1/G2/G3, G20/G21, G90/G91, a contour ends at a rapid or a Z-only
move) planned in at most 2 s. The pocket row says "not measured" where the folder is missing.
"""
from __future__ import annotations

import argparse
import math
import re
import sys
import time
from pathlib import Path
from typing import List

import numpy as np

import servotraj as st
from servotraj.mintime import plan_along

POCKET = Path(__file__).resolve().parent.parent / ".." / "shared" / "realworld" / "gcode" / "cncjs_tball-pocket.gcode"
_WORD = re.compile(r"([A-Za-z])\s*([-+]?\d*\.?\d+)")


def cam_polyline(n: int, seed: int = 1):
    """A random walk of n segments of 0.05-1.5 mm, one in 97 of 0.3 um, turning at every joint."""
    rng = np.random.default_rng(seed)
    steps = rng.uniform(5e-5, 1.5e-3, n)
    steps[::97] = 3e-7
    heading = np.cumsum(rng.uniform(-0.5, 0.5, n))
    moves = np.column_stack([steps * np.cos(heading), steps * np.sin(heading)])
    pts = np.vstack([[0.0, 0.0], np.cumsum(moves, axis=0)])
    return st.make_polyline(pts)


def feed_contours(path: Path) -> List["st.Locus"]:
    """Every XY feed contour of a G-code file (lines and I/J arcs; R arcs end a contour)."""
    x = y = z = 0.0
    motion, scale, absolute = 0, 1e-3, True
    out: List[st.Locus] = []
    cur = None
    for raw in path.read_text(errors="replace").splitlines():
        line = re.sub(r"\(.*?\)|;.*", "", raw).strip()
        if not line or line[0] in "%/":
            continue
        words = {}
        for letter, value in _WORD.findall(line):
            letter = letter.upper()
            if letter == "G":
                g = round(float(value), 1)
                motion = int(g) if g in (0, 1, 2, 3) else motion
                scale = 0.0254 if g == 20 else 1e-3 if g == 21 else scale
                absolute = True if g == 90 else False if g == 91 else absolute
            else:
                words[letter] = float(value)
        if not any(k in words for k in "XYZ"):
            continue
        nx = (words["X"] * scale if absolute else x + words["X"] * scale) if "X" in words else x
        ny = (words["Y"] * scale if absolute else y + words["Y"] * scale) if "Y" in words else y
        nz = (words["Z"] * scale if absolute else z + words["Z"] * scale) if "Z" in words else z
        moves_xy = math.hypot(nx - x, ny - y) > 0
        if motion == 0 or (not moves_xy and nz != z) or (motion in (2, 3) and "R" in words):
            if cur is not None and cur.segment_count:
                out.append(cur)
            cur = None
        elif moves_xy:
            cur = cur if cur is not None else st.Locus([x, y])
            if motion == 1:
                cur.line_to([nx, ny])
            else:
                cur.arc_to([nx, ny], [x + words.get("I", 0.0) * scale, y + words.get("J", 0.0) * scale], motion == 3,
                           1e-5)
        x, y, z = nx, ny, nz
    if cur is not None and cur.segment_count:
        out.append(cur)
    return out


def timed(loci, repeats: int):
    best, plans = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        plans = [plan_along(locus, robots=2, certificate=True) for locus in loci]
        best = min(best, time.perf_counter() - t0)
    return best, plans


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[2500, 5000, 10000, 20000, 40000])
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args(argv)
    print(f"{'path':<34}{'segments':>9}{'length (m)':>11}{'plan+cert (s)':>14}{'s per m':>9}{'gap':>9}")
    for n in args.sizes:
        locus = cam_polyline(n)
        t, (p,) = timed([locus], args.repeats)
        print(f"{'CAM polyline':<34}{n:>9}{locus.length:>11.3f}{t:>14.3f}{t / locus.length:>9.3f}"
              f"{100 * p.optimality_gap:>+8.3f}%")
        sys.stdout.flush()
    if POCKET.is_file():
        loci = feed_contours(POCKET)
        t, plans = timed(loci, args.repeats)
        length = sum(lc.length for lc in loci)
        gap = sum(p.duration_s for p in plans) / sum(p.limit_s for p in plans) - 1.0
        print(f"{'cncjs_tball-pocket (all contours)':<34}{sum(lc.segment_count for lc in loci):>9}{length:>11.3f}"
              f"{t:>14.3f}{t / length:>9.3f}{100 * gap:>+8.3f}%   goal <= 2 s: {'met' if t <= 2.0 else 'NOT met'}")
    else:
        print(f"cncjs_tball-pocket: not measured ({POCKET} missing)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
