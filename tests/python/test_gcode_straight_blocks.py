"""gcode's fast path for straight G0/G1 blocks: the very same program as the general reader's."""
from pathlib import Path

import pytest

from servotraj import gcode
from servotraj.errors import InputError

from gcode_corpus import PLANNED, REFUSED

REALWORLD = Path(__file__).resolve().parents[2] / ".." / "shared" / "realworld" / "gcode"

# Every shape the fast path takes and many it must leave to the general reader, in the states that
# change what a straight block means: units, distance mode, motion mode, feed, path control,
# a pending G28, no units word before the first move, zero-length moves.
CORPUS = [
    "G1 X1 Y2 F100\nX3\nY4 Z-1\nZ0\nG0 X0 Y0\nX5Y5\nG1X6Y6F200\nF300\nX7\nG1\nX8 Y8\n",
    "G21 G90\nG0 Z5\nG0 X10 Y0\nG1 Z-1 F300\nG1 X20 F1200\nG3 X20 Y10 I0 J5\nX10 Y20 I-5 J0\nG1 X10\nM30\n",
    "G20\nG91\nG1 X1 Y1 F10\nX-.5 Y+.25\nX0 Y0\nG90\nX1. Y2.\nG00X1Y2\nG01 X3 Y3\nG001 X4\n",
    "N10 G1 X1 F100\nN20 X2\nG64 P0.01\nX3\nG61\nX4\nG64\nX5\n(comment) X6\nX7 ; trailing\ng1 x8 y9\n",
    "G0 X1\nG2 X2 Y0 I0.5 J0\nX3 Y0\n",  # modal G2 with no I/J: refused by the general reader
    "G21\nG1 X1 F100\nG28\nX2\n",  # motion after G28: refused
    "G21\nG1 X1 F100\nM5 G28 M30\n",
    "G1 X1 F100\nX1\nX1.0000\nY0\nZ0\nG0 X1 Y0 Z0\n",  # zero-length moves
    "G1 X1\nG1 X2 F-5\nG1 X3 F0\n",  # no feed first; odd feeds as the reader takes them
    "G21\nG0 X1 F-5\n", "G21\nG1 X1 F0\nG1 X2\n", "G21\nG0 X1\nG1 X2\n",  # feeds refused
    "G21\nG1 X1 F100\nG20\nX2\nG1 X3 F5\nX4\nG21\nX5\n",  # F given in other units
    "G21\nG1 X1 Y1 Z1 F100 S1000\nX2 Y2 M3\nG1 X3 X4\nX1e2\nG1 X5 A1\nG53 Z0\nG1 X6 Y6 Z6\n",
    "%\nO1234\nG21\nG0 X1\nG1 X2 F50\n/G1 X9\nX3\n%\nG1 X100\n",
    "G21\nG1 X1 F100\nG4 P0.5\nX2\nM0\nX3\nM6 T2\nX4\nM2\n",
    # Raw lines as they stand: blanks between words (taken as they are), inside a word, before a
    # comment, around a '%', in lower case, with a number out of range (the general reader's).
    "G21\n  G1  X1   Y2 \t F100 \nG1X2 Y3\nG1 X 3\nG1 X4 (c)\n G1 X5;c\nx6\nG1 X1" + "0" * 12 + "\nG1 X7\x0bY7\n",
    "G21\nG1 X1 F100\n%\nG1 X2\n% \nG1 X3\n",
    "%\nG21\nG0 X1\nG1 X2 F1" + "0" * 400 + "\nG1 X3 F50\n%\n",
]


def read(path, fast: bool, monkeypatch, **kw):
    with monkeypatch.context() as m:
        if not fast:
            m.setattr(gcode, "_read_straight_block", lambda *args: None)
        try:
            return gcode.read_program(path, **kw)
        except InputError as e:
            return f"InputError: {e}"


def same(path, monkeypatch):
    for kw in ({}, {"feeds_required": False}):
        fast, general = read(path, True, monkeypatch, **kw), read(path, False, monkeypatch, **kw)
        assert fast == general, (path, kw)


@pytest.mark.parametrize("k", range(len(CORPUS)))
def test_straight_blocks_read_as_the_general_reader_reads_them(tmp_path, monkeypatch, k):
    path = tmp_path / f"p{k}.ngc"
    path.write_text(CORPUS[k])
    same(path, monkeypatch)


@pytest.mark.parametrize("case", PLANNED + REFUSED, ids=lambda c: c.name)
def test_the_reader_corpus_reads_the_same_with_the_fast_path(tmp_path, monkeypatch, case):
    path = tmp_path / "p.ngc"
    path.write_text(case.text)
    same(path, monkeypatch)


def test_every_realworld_program_reads_the_same_with_the_fast_path(monkeypatch):
    files = sorted(p for p in REALWORLD.glob("*") if p.suffix in gcode.GCODE_SUFFIXES) if REALWORLD.is_dir() else []
    if not files:
        pytest.skip(f"no realworld programs at {REALWORLD.resolve()}")
    taken = []
    fast = gcode._read_straight_block

    def counted(*args):
        out = fast(*args)
        taken.append(out is not None)
        return out

    monkeypatch.setattr(gcode, "_read_straight_block", counted)
    for path in files:
        same(path, monkeypatch)
    # The comparison means something only where the fast path reads many lines (tball: nearly all).
    assert sum(taken) > 0.5 * len(taken)


def test_the_fast_path_takes_the_common_shapes_and_leaves_the_rest(monkeypatch):
    st = gcode._State(motion=1)
    prog = gcode.Program(Path("x.ngc"), [])
    for text in ("G1X1Y2F100", "X1", "G0X1Y2Z3", "Y-.5", "G01X2.Z1.", "G1 X1 Y2 F100", "  X1  Y2\t"):
        assert gcode._read_straight_block(1, text, st, prog) is not None, text
    before = gcode._State(**vars(st))
    for text in ("G1", "F100", "G2X1Y1I1", "X1Y2I1", "Y1X2", "G1X1X2", "N1X1", "G1X1M3", "G17G1X1", "G91X1",
                 "G1 X 1", "G 1 X1", "G1 X1 (c)", "G1 X1;c", "g1 x1", "G1 X1e2", "/G1 X1", "X1\0Y1"):
        assert gcode._read_straight_block(1, text, st, prog) is None, text
        assert vars(st) == vars(before), text  # nothing changed where it declines
    st.home = (3, "G28")
    assert gcode._read_straight_block(4, "X1", st, prog) is None
    # A feed move with no F, a negative F, an F given in other units: the general reader's to judge.
    fresh = gcode._State(motion=1)
    for text in ("X1", "G1X1F-5", "G1X1F0"):
        assert gcode._read_straight_block(1, text, fresh, prog) is None, text
    assert gcode._read_straight_block(1, "G0X1", fresh, prog) is not None
    fresh.feed, fresh.feed_unit, fresh.unit = 100.0, gcode._MM, gcode._INCH
    assert gcode._read_straight_block(2, "G1X1", fresh, prog) is None
    assert gcode._read_straight_block(2, "G1X1F5", fresh, prog) is not None
