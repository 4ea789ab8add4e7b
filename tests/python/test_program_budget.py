"""program_budget: the sample count before planning is a lower bound on the plan's, move by move at
each move's own cap (docs/verify.md, "Sixth stop: budget and review leftovers")."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from servotraj import gcode, program, program_budget
from servotraj.blocks import blocks_of


def _read(tmp_path: Path, text: str):
    p = tmp_path / "p.nc"
    p.write_text(text)
    return gcode.read_program(p)


def _settings(**top):
    s = program.SCHEMA.defaults()
    s[""].update(top)
    s[""]["plots"] = False
    return s


def _motion(blocks):
    return [b for b in blocks if b.kind in ("contour", "rapid")]


def test_a_slow_move_between_fast_ones_counts_at_its_own_cap(tmp_path):
    # Regression: the middle move was counted at its neighbours' F100000 (clamped to the machine's
    # speed), about 600 samples, so a program that needs 2.5e7 of them was not refused up front.
    prog = _read(tmp_path, "G21 G90\nG1 X10 F100000\nG1 X1000 F1.2\nG1 X1010 F100000\nM30\n")
    m = program._machine(_settings())
    (block,) = _motion(blocks_of(prog))
    caps = program.move_caps_m_s(block.moves, m)
    assert caps[1] == pytest.approx(1.2e-3 / 60)
    e = program_budget.reach_m(block, m) + program_budget.ABSORBED_M
    per = program_budget.move_samples(block.moves, caps, program_budget.reach_m(block, m), m.sample_time_s)
    assert per[1] == pytest.approx((0.99 - 2 * e) / (caps[1] * m.sample_time_s), rel=1e-12)
    assert per[0] < 1e4 and per[2] < 1e4
    n, line = program_budget.block_samples(block, caps, program_budget.reach_m(block, m), m.sample_time_s)
    assert n > 2.4e7 and line == 3


def test_an_arc_counts_four_r_sin_a_quarter_of_its_sweep(tmp_path):
    # A full circle of r = 5 mm, a quarter of it, and an arc below the merge length (its chord).
    prog = _read(tmp_path, "G21 G90 F100\nG0 X5 Y0\nG2 X5 Y0 I-5 J0\nG3 X0 Y5 I-5 J0\nG3 X-0.000006 Y5 I0 J-5\n")
    arcs = [mv for mv in prog.moves if mv.center is not None]
    full, quarter, short = arcs
    r = 5e-3
    assert program_budget.reach_free_m(full, 0.0) == pytest.approx(4 * r, rel=1e-12)
    q = program_budget.reach_free_m(quarter, 0.0)
    assert q == pytest.approx(4 * r * math.sin(math.pi / 8), rel=1e-12)
    assert math.hypot(r, r) < q < quarter.xy_length_m  # above the chord, below the length
    assert program_budget.reach_free_m(full, 1e-4) == pytest.approx(4 * r - 2e-4, rel=1e-12)
    assert short.xy_length_m < program_budget.SHORT_PIECE_M
    chord = math.hypot(short.end[0] - short.start[0], short.end[1] - short.start[1])
    assert program_budget.reach_free_m(short, 0.0) == pytest.approx(chord, rel=1e-12)
    assert program_budget.reach_free_m(short, 1e-5) == 0.0


# Programs whose moves' caps differ from their neighbours', blended within large tolerances
# (G64 P cuts corners by up to a millimetre) and small ones: arcs, a full circle, a near reversal.
PROGRAMS = {
    "slow-between-fast": ("G21 G90\nG64 P0.5\nG1 X10 F3000\nG1 X12 Y1 F30\nG1 X22 Y1 F3000\nG1 X24 F40\n"
                          "G1 X30 Y8 F2000\nM30\n"),
    "arcs-and-circle": ("G21 G90\nG64 P0.2\nG1 X10 F2500\nG2 X20 Y0 I5 J0 F60\nG1 X20 Y-5 F2500\nG3 X20 Y-5 I0 J2 F50\n"
                        "G1 X0 Y-5 F2500\nG2 X0 Y5 I0 J5 F45\nM30\n"),
    "zigzag-exact-and-blended": ("G21 G90\nG61\nG1 X5 Y1 F1000\nG1 X10 Y0 F20\nG64 P1\nG1 X15 Y1 F1000\n"
                                 "G1 X20 Y0 F25\nG1 X10 Y0.05 F1000\nG1 X30 Y0.1 F35\nM30\n"),
}


@pytest.mark.parametrize("name", sorted(PROGRAMS))
def test_the_count_is_below_every_planned_block(tmp_path, name):
    settings = _settings(sample_time=0.004)
    prog = _read(tmp_path, PROGRAMS[name])
    m = program._machine(settings)
    plan = program.plan_program(prog, settings)
    blocks = _motion(plan.blocks)
    assert blocks
    for b in blocks:
        caps = program.move_caps_m_s(b.moves, m)
        n, _ = program_budget.block_samples(b, caps, program_budget.reach_m(b, m), m.sample_time_s)
        assert n > 50  # the bound is not trivially 0
        # The block's motion takes n periods at least (its duration adds the period into it).
        assert n * m.sample_time_s <= b.duration_s * (1 + 1e-6), (b.first_line, n, b.duration_s / m.sample_time_s)
