"""Part 5: how planning time grows with the path, for mintime and coop.

mintime: the S locus chained k = 1, 4, 16 times (each copy starts where the last ends, with the
same tangent, so the path stays smooth), two robots at a = 1 m/s^2, T = 2 ms.
coop: a circle of radius 1 cm traced k = 1, 4, 16 times (a chained S would leave the arms'
workspace), given to ``servotraj coop`` as a G-code file with the default arms and time law.
toppra on the same chained S (box 2 m/s^2, the two-robot problem) with gridpoints in proportion to
the length (path_timing's headline grid per copy) stands beside mintime.
The growth exponent p is the least-squares slope of log(time) against log(k): time ~ k^p.
"""
from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Dict, List

import adapters
from common import Unavailable, best_of, check_size, fit_exponent, missing, row

SECTION = "scaling"
FACTORS = {"full": (1, 4, 16), "quick": (1, 4, 16), "tiny": (1, 2)}
REPEATS = {"full": 3, "quick": 1, "tiny": 1}


def chained_s(copies: int, radius_m: float = 0.01):
    """The S locus (4.3) repeated ``copies`` times end to end (tangent-continuous)."""
    import servotraj as st
    s = st.make_s_locus(radius_m)
    offset = s.end - s.start
    seg1, seg2 = s.segments
    locus = st.Locus(s.start)
    for k in range(copies):
        locus.arc(seg1.center + k * offset, seg1.sweep_rad)
        locus.arc(seg2.center + k * offset, seg2.sweep_rad)
    return locus


def circle_gcode(turns: int, folder: Path, radius_mm: float = 10.0) -> Path:
    """A G-code file tracing a circle of radius_mm ``turns`` times, counter-clockwise from its bottom."""
    lines = ["G21 G90 G17", "G1 X0 Y0"]
    lines += [f"G3 X0 Y0 I0 J{radius_mm:g}" for _ in range(turns)]
    path = folder / f"circle_x{turns}.gcode"
    path.write_text("\n".join(lines) + "\n")
    return path


def _mintime_note(result) -> str:
    _, p = result
    return f"plan lasts {p.duration_s:.4g} s, {p.stats['fold_backs']} fold-backs"


def _coop_note(result) -> str:
    st = result.raw.search.stats
    return (f"plan lasts {result.raw.duration_s:.4g} s, {st.nodes_generated} nodes, "
            f"{st.fold_backs} fold-backs")


def _toppra_note(result) -> str:
    duration, _ = result
    return f"toppra's plan lasts {duration:.4g} s"


def _series(name: str, case_of, plan_of, factors, reps, describe, anchor: str = "") -> List[Dict[str, object]]:
    rows: List[Dict[str, object]] = []
    times = []
    for k in factors:
        case = case_of(k)
        try:
            plan = plan_of(k)
            note = describe(plan())
            t = best_of(plan, reps, min_time_s=0.3, max_time_s=20.0)
        except Unavailable as e:
            rows.append(missing(SECTION, case, f"{name} planning time", str(e), anchor=anchor,
                                status="unavailable" if anchor else "not measured"))
            return rows
        times.append(t)
        value = {"anchor": anchor, "anchor_value": t * 1e3} if anchor else {"servotraj": t * 1e3}
        rows.append(row(SECTION, case, f"{name} planning time", unit="ms", ratio=t / times[0],
                        note=f"ratio column = time / time at x1; {note}", **value))
    if len(times) >= 2:
        p = fit_exponent(factors[:len(times)], times)
        value = {"anchor": anchor, "anchor_value": p} if anchor else {"servotraj": p}
        rows.append(row(SECTION, f"{name}, path x{factors[0]}..x{factors[-1]}",
                        "fitted growth exponent p (time ~ length^p)", unit="1", note="least squares on log-log",
                        **value))
    return rows


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of part 5."""
    check_size(size)
    factors, reps = FACTORS[size], REPEATS[size]
    rows = _series("mintime", lambda k: f"mintime: S chained x{k}, 2 robots, a=1, T=2 ms",
                   lambda k: (lambda locus=chained_s(k): adapters.mintime_plan(locus, 1.0, 2, 0.002)),  # noqa: B008
                   factors, reps, _mintime_note)
    try:
        from common import anchor_label, import_anchor
        from path_timing import HEADLINE_GRID, toppra_solve
        import_anchor("toppra")
        rows += _series(f"toppra ({HEADLINE_GRID} gridpoints per S)",
                        lambda k: f"toppra: S chained x{k}, box 2 m/s^2",
                        lambda k: (lambda locus=chained_s(k): toppra_solve(locus, 2.0, HEADLINE_GRID * k)),  # noqa: B008
                        factors, reps, _toppra_note, anchor=anchor_label("toppra"))
    except Unavailable as e:
        rows.append(missing(SECTION, "toppra: S chained", "toppra planning time", str(e), anchor="toppra",
                            status="unavailable"))
    with tempfile.TemporaryDirectory() as tmp:
        rows += _series("coop", lambda k: f"coop: circle r=1cm traced x{k}, default arms",
                        lambda k: (lambda f=circle_gcode(k, Path(tmp)): adapters.coop_plan(str(f))),  # noqa: B008
                        factors, reps, _coop_note)
    return rows
