"""The planning side's per-move and per-segment work done on columns (the core's segment arrays,
numpy tables by line, loops written out): the very values of the move-by-move and segment-by-segment
definitions they replace, on real and made-up contours."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from servotraj import _core, gcode, program, program_budget
from servotraj.blocks import blend_arcs, blocks_of, contour_locus
from servotraj.errors import InputError

REALWORLD = Path(__file__).resolve().parents[2] / ".." / "shared" / "realworld" / "gcode"

# Lines, arcs (both ways, a full circle, P turns, a helix), moves below a Locus piece, Z moves, G64 P
# tolerances, rapids, two feeds: every branch of the caps, the budget and the blend.
MIXED = """G21 G90
G0 X0 Y0 Z1
G1 Z0 F300
G64 P0.05
G1 X10 Y0 F1200
G1 X10.0000004 Y0
G3 X20 Y10 I0 J10
G2 X30 Y0 I10 J0 Z-1
G1 X30 Y-10 F600
G61
G1 X20 Y-10
G64
G2 X20 Y-10 I-5 J0
G3 X10 Y-10 I-5 J0 P3 Z-2
G1 X0 Y0 Z0 F900
G0 X50 Y50
G0 X60 Y40 Z2
M30
"""


def _settings(**top):
    s = program.SCHEMA.defaults()
    s[""].update(top)
    s[""]["plots"] = False
    return s


def _programs(tmp_path):
    p = tmp_path / "mixed.ngc"
    p.write_text(MIXED)
    out = [gcode.read_program(p)]
    for name in ("cncjs_tball-pocket.gcode", "grbl_HSM_test.nc", "lcnc_arcspiral.ngc"):
        if (REALWORLD / name).is_file():
            out.append(gcode.read_program(REALWORLD / name))
    return out


def _locus_move_by_move(moves):
    locus = _core.Locus(list(moves[0].start[:2]))
    for m in moves:
        if m.center is None:
            locus.line_to(list(m.end[:2]), tag=m.line)
        else:
            locus.arc_to(list(m.end[:2]), list(m.center), m.ccw, m.radius_tol_m, tag=m.line)
    return locus


def _segments(locus):
    return [(s.kind, tuple(s.start), tuple(s.end), tuple(s.center), s.radius_m, s.start_angle_rad, s.sweep_rad,
             s.length_m, s.tag, s.blend) for s in locus.segments]


def _contours(progs):
    return [b for prog in progs for b in blocks_of(prog) if b.kind in ("contour", "rapid") and b.moves]


def _blended(block, m):
    locus = contour_locus(block.moves)
    if locus.segment_count == 0 or len(block.moves) < 2:
        return locus
    return _core.blend_corners(locus, program._joint_tolerances(locus, block.moves, m.corner_tolerance_m))


def test_contour_locus_is_the_move_by_move_locus(tmp_path):
    for block in _contours(_programs(tmp_path)):
        assert _segments(contour_locus(block.moves)) == _segments(_locus_move_by_move(block.moves))


def test_a_move_the_core_refuses_is_named_by_its_line():
    bad = gcode.Move(line=7, rapid=False, start=(0.0, 0.0, 0.0), end=(1.0, math.nan, 0.0), feed_m_s=0.01)
    first = gcode.Move(line=6, rapid=False, start=(0.0, 0.0, 0.0), end=(0.0, 0.0, 0.0), feed_m_s=0.01)
    with pytest.raises(InputError, match=r"^line 7: "):
        contour_locus([first, bad])


def test_segment_columns_and_blend_arcs_are_the_segments_own(tmp_path):
    m = program._machine(_settings())
    arcs = 0
    for block in _contours(_programs(tmp_path)):
        locus = _blended(block, m)
        segs = locus.segments
        assert _core.segment_tags(locus).tolist() == [s.tag for s in segs]
        assert _core.segment_blends(locus).tolist() == [s.blend for s in segs]
        lines = program._segment_lines(locus, block.moves)
        expected = [[int(ln), float(s.center[0]), float(s.center[1]), float(s.radius_m), float(s.start_angle_rad),
                     float(s.sweep_rad)] for s, ln in zip(segs, lines) if s.blend and s.kind == _core.SegmentKind.Arc]
        assert blend_arcs(locus, lines) == expected
        arcs += len(expected)
    assert arcs > 0  # the comparison saw blend arcs


def test_joint_tolerances_and_blend_caps_are_the_per_segment_rules(tmp_path):
    m = program._machine(_settings())
    for block in _contours(_programs(tmp_path)):
        moves = block.moves
        plain = contour_locus(moves)
        if plain.segment_count == 0:
            continue
        by_line = {mv.line: (m.corner_tolerance_m if mv.corner_tolerance_m is None else mv.corner_tolerance_m)
                   for mv in moves}
        tags = [s.tag for s in plain.segments]
        assert program._joint_tolerances(plain, moves, m.corner_tolerance_m) == [
            min(by_line.get(tags[j], 0.0), by_line.get(tags[j + 1], 0.0)) for j in range(len(tags) - 1)]
        locus = _blended(block, m)
        caps = program.move_caps_m_s(moves, m)
        cap_by_line = {mv.line: c for mv, c in zip(moves, caps)}
        lines = program._segment_lines(locus, moves)
        seg_caps = [cap_by_line.get(int(ln), math.inf) for ln in lines]
        assert program._by_line(cap_by_line, lines, math.inf).tolist() == seg_caps
        blend = [s.blend for s in locus.segments]
        want = [min(c, (seg_caps[i - 1] if i > 0 else math.inf), (seg_caps[i + 1] if i + 1 < len(seg_caps)
                                                                    else math.inf)) if blend[i] and len(seg_caps) > 1
                else c for i, c in enumerate(seg_caps)]
        assert program._blend_caps(locus, seg_caps) == want


@pytest.mark.parametrize("robots", [1, 2])
def test_move_caps_are_feed_caps_within_the_machine_speed(tmp_path, robots):
    m = program._machine(_settings(robots=robots))
    for block in _contours(_programs(tmp_path)):
        clamped = []
        caps = program.move_caps_m_s(block.moves, m, clamped)
        want = []
        want_clamped = []
        for mv in block.moves:
            cap = program.feed_caps(mv, m.z_vmax)
            machine = program.machine_speed_m_s(mv, m.vmax_a, m.vmax_b, m.robots)
            if not mv.rapid and cap > machine and math.isfinite(cap):
                want_clamped.append(mv.line)
            want.append(min(cap, machine))
        assert caps == want
        assert clamped == want_clamped


def test_move_samples_are_reach_free_over_the_cap(tmp_path):
    m = program._machine(_settings())
    progs = _programs(tmp_path)
    for prog in progs:
        blocks = blocks_of(prog)
        caps = [program.move_caps_m_s(b.moves, m) if b.kind in ("contour", "rapid") else [] for b in blocks]
        lows = []
        program_budget.check_program(prog.path, blocks, m, caps, lows)
        assert len(lows) == len(blocks)
        for b, c, low in zip(blocks, caps, lows):
            if b.kind not in ("contour", "rapid"):
                continue
            tol = program_budget.reach_m(b, m)
            e = tol + program_budget.ABSORBED_M
            want = []
            for mv, v in zip(b.moves, c):
                d = program_budget.reach_free_m(mv, e)
                want.append(0.0 if d <= 0 else (d / (v * m.sample_time_s) if v > 0 else math.inf))
            assert program_budget.move_samples(b.moves, c, tol, m.sample_time_s) == want
            assert low == program_budget.block_samples(b, c, tol, m.sample_time_s)[0]


def test_line_table_is_isin():
    rng = np.random.default_rng(5)
    for lines in (np.array([3.0, 7.0, 8.0, 40000.0]), np.array([], dtype=float), np.array([0.0, 1.0])):
        table = program._line_table(lines)
        samples = rng.integers(-3, 40010, size=5000)
        samples[:4] = [3, 7, 8, 40000]
        assert (program._on_lines(samples, table) == np.isin(samples, lines)).all()


def test_feed_lines_are_the_feed_moves_that_change_xy(tmp_path):
    p = tmp_path / "mixed.ngc"
    p.write_text(MIXED)
    plan = program.plan(dict(_settings(), **{"": dict(_settings()[""], program=str(p))}))
    want = np.unique(np.asarray([mv.line for mv in plan.program.moves if not mv.rapid and mv.moves_xy], dtype=float))
    assert plan._feed_lines().tolist() == want.tolist()
