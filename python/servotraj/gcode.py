"""G-code programs as real controllers read them: the whole file, into moves and events.

:func:`read_program` reads the whole file before anything is planned, so that an error anywhere
is found first. It follows LinuxCNC's G-code reference ("G-code Overview": numbers, comments,
modal groups, order of execution; "G-codes": G2/G3) and grbl's parser (``gcode.c``) for the words
that real programs use; everything else is refused with one line naming the file, the line and
the feature (all refused features of the file are counted after the first). docs/gcode.md lists
each rule with the reference it follows.

Accepted:

* motion G0, G1, G2, G3, modal (a line with only axis words continues the last motion code;
  G80 cancels it); arcs by I/J centre offsets (G91.1, the default) or absolute centres (G90.1,
  both I and J), or by R (negative R: the arc of more than 180 degrees); full circles by I/J
  (no axis words, or the end point on the start); helical arcs (Z changes along an XY arc);
  P turns (``G2 ... P3``: two full circles, then the programmed arc, Z in proportion to the angle);
* numbers as LinuxCNC writes them: ``+`` signs, ``.5``, ``1.``, leading zeros (``G01``), blanks
  anywhere outside comments (``G 1 X 1 . 5``); a G number to one decimal (``G0.0`` is G0), an M
  number an integer;
* ``%`` program delimiters (text after the closing ``%`` is ignored), comments in parentheses
  (between words, not inside one) and after ``;``, active comments (MSG, DEBUG, PRINT: comments
  here), packed words (``G0X0Y0``), lower case, CRLF, very long lines, a missing final newline,
  line numbers ``N``, a Fanuc-style program number ``O1234`` alone on a line before any motion;
* several codes on one line, executed in LinuxCNC's order: F, S, T, M6 (a stop), G4 (a dwell),
  plane, units, distance modes, then the motion, then M0, M1, M2, M30;
* block delete ``/`` at the start of a line: the line is skipped (LinuxCNC's default with the
  block-delete switch on) and a warning says which lines;
* G17, G20/G21 (no units word before the first move: mm is assumed and a warning says so),
  G90/G91, G90.1/G91.1, G40, G43 H, G43.1 Z (an offset, not a move), G49, G80, G94, G54, G98/G99,
  G8, G97, G96 (spindle only; warned), G53 with Z only (machine Z taken as program Z, with a
  warning), G61/G61.1 (exact stop) and G64 with or without P (P sets the corner tolerance from
  that line on, in program units; without P the planner's default; Q is ignored), G92.1-G92.3
  before the first move (warned), G28.1/G30.1 (store a home position: ignored, warned);
* G55-G59.3: the program is planned in program coordinates with a warning (a work offset
  translates the workpiece frame; the tool path relative to the workpiece is unchanged);
* G4 P (dwell, seconds), M0/M1/M60 (stops), M66 (wait for an input: a stop), M6 (tool change: a
  stop), M70/M71/M72 (LinuxCNC's save, invalidate and restore of the modal state: units, plane,
  distance modes, feed, path control), M2/M30 (end of program; the rest of the file is ignored,
  with a warning when it holds more); S, T, F, M3/M4/M5, M7/M8/M9, M48-M53, M61, M62-M65/M67/M68
  (with their P, E, Q, L) and any other M code that moves nothing (warned, except the spindle,
  coolant, override and I/O codes); F is kept from any line, G0 included, and read in the units in
  force at the move (as LinuxCNC does; a warning where a units change falls between F and its
  use);
* grbl system lines (``$X``, ``$32=1``, ...; warned and ignored), ``$H`` before the first move;
  grbl's real-time commands ``?`` (status report) and ``~`` (cycle start), which grbl picks off
  the stream before its parser sees them (warned and ignored);
* ``K0`` on a G17 arc, as grbl posts (FreeCAD, Fusion 360) write it: grbl ignores K in the XY
  plane (warned; LinuxCNC refuses it);
* G28/G30 (or ``$H``) that nothing moves after (say ``M5 G28 M30``): the plan ends before it,
  with a warning (the home position is set in the machine, not in the program).

Refused (LinuxCNC and grbl refuse the first group; the second is beyond a planner in program
coordinates): two G words of one modal group on a line, or two M words of one group (M7 with M8
is allowed), more than four M words, a G0-G3 with G10/G28/G30/G52/G92 on one line; a feed move
(G1, G2, G3) with no F or F0 before it (unless read as a path only); negative F, S or T; a word
that nothing on its line uses (I, J or R with no G2/G3 arc; P with no G4, G64, G2/G3 or M62-M66;
Q, L or D with no user); axis words on a G80 line; G2/G3 with no I, J or R; G2/G3 P that is not a
positive integer; a G90.1 arc without both I and J; G53 without G0/G1; nested or unclosed
comments, a ``)`` with no ``(``, a comment inside a word; a G number with more than one decimal,
an M number that is not an integer; G4 without P; an arc whose end radius differs from its start
radius beyond LinuxCNC's and grbl's tolerance (more than 0.5 mm, or more than 0.005 mm and 0.1% of
the radius; 0.05 in and 0.0005 in under G20); an R arc shorter than half its chord, a full circle
by R; a number beyond a double's range, a coordinate, centre offset or radius beyond 1e9
program units. --- G18/G19 arcs, canned cycles (G73-G89), G41/G42 cutter compensation, O-words
(subroutines, loops), M98/M99, ``#`` parameters and ``[...]`` expressions, polar coordinates (``@``,
``^``), G5.x splines, G7, G10, G28/G30/``$H`` followed by motion, G52, G53 with X or Y, G92 and
G92.1-G92.3 after a move, G43.1 with X or Y, G31, G38.x, G33, G93/G95 feed modes, axes A, B, C, E
(but M66-M68's E), U, V, W, a K word (but K0 on an XY arc), grbl jogs (``$J=``) and
feed holds (``!``).

Coordinates are returned in metres and feeds in m/s. The program starts at X = Y = Z = 0.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple, Union

from .errors import InputError

__all__ = ["Move", "Event", "Program", "read_program", "GCODE_SUFFIXES", "arc_sweep", "arc_center"]

#: File endings read as G-code.
GCODE_SUFFIXES = (".gcode", ".nc", ".ngc", ".tap", ".cnc", ".gco", ".g")

_MM = 1e-3
_INCH = 25.4e-3
# Zero XY displacement, to rounding (the core's same-point rule).
_SAME_POINT_M = 1e-12
# Each extra turn of a G2/G3 P arc becomes a move of its own; the cap keeps a mistyped P from
# expanding one line into millions of moves (helical bores and thread mills use tens to hundreds).
_MAX_ARC_TURNS = 1000
# Largest coordinate, centre offset or radius (program units: 1000 km in mm): no machine travels
# that far, and beyond it the geometry's squares and sums leave a double's range (an X of 400
# digits reads as infinity), so a mistyped number is refused by name, not by a planner overflow.
_MAX_COORDINATE = 1e9
_COORDINATE_WORDS = set("XYZIJKR")

_WORD = re.compile(r"([A-Z])([-+]?(?:\d+\.?\d*|\.\d+))")
_EXPONENT = re.compile(r"(?:\d|\.)[eE]\s*[-+]?\d")
_BLANKS = re.compile(r"\s+")
# What a comment leaves between words (no word spans it; see _strip_comments).
_SEPARATOR = "\0"
_BLANK_CHARS = " \t\r\n\f\v" + _SEPARATOR
_SPECIAL = re.compile(r"[#\[@^]")
_O_WORD = re.compile(r"^O(\d+|<[^>]*>)(.*)$")
_CANNED = {73, 74, 76, 81, 82, 83, 84, 85, 86, 87, 88, 89}
_MOTION = {0: "G0", 1: "G1", 2: "G2", 3: "G3"}
_AXES_REFUSED = set("ABCEUVW")
# M codes that move nothing and need no warning: spindle, coolant, overrides, I/O.
_M_QUIET = {3, 4, 5, 7, 8, 9, 48, 49, 50, 51, 52, 53, 61, 62, 63, 64, 65, 67, 68, 70, 71, 72, 73}
# LinuxCNC's modal groups (G-code overview, "Modal Groups"): two words of one group on a line are
# an error there and in grbl (gcode.c, STATUS_GCODE_MODAL_GROUP_VIOLATION).
_G_GROUPS = {
    0: ("non-modal", (4, 10, 28, 28.1, 30, 30.1, 52, 53, 92, 92.1, 92.2, 92.3)),
    1: ("motion", (0, 1, 2, 3, 33, 33.1, 38.2, 38.3, 38.4, 38.5, 73, 74, 76, 80, 81, 82, 83, 84, 85, 86, 87, 88, 89,
                   5, 5.1, 5.2, 5.3)),
    2: ("plane", (17, 18, 19, 17.1, 18.1, 19.1)),
    3: ("distance mode", (90, 91)),
    4: ("arc distance mode", (90.1, 91.1)),
    5: ("feed rate mode", (93, 94, 95)),
    6: ("units", (20, 21)),
    7: ("cutter compensation", (40, 41, 42, 41.1, 42.1)),
    8: ("tool length offset", (43, 43.1, 43.2, 49)),
    10: ("canned cycle return mode", (98, 99)),
    12: ("coordinate system", (54, 55, 56, 57, 58, 59, 59.1, 59.2, 59.3)),
    13: ("path control mode", (61, 61.1, 64)),
    14: ("spindle speed mode", (96, 97)),
    15: ("lathe diameter mode", (7, 8)),
}
_G_GROUP = {g: k for k, (_, codes) in _G_GROUPS.items() for g in codes}
# M groups (LinuxCNC's "M-code Modal Groups"); M7 and M8 may both be on (coolant is checked apart).
_M_GROUPS = {4: ("stopping", (0, 1, 2, 30, 60)), 5: ("I/O", (62, 63, 64, 65, 66, 67, 68)),
             6: ("tool change", (6, 61)), 7: ("spindle", (3, 4, 5)), 9: ("override", (48, 49, 50, 51, 52, 53))}
_M_GROUP = {m: k for k, (_, codes) in _M_GROUPS.items() for m in codes}
# G-codes that read the axis words of their line as data, not as a motion (LinuxCNC: group 0's
# G10, G28, G30, G52, G92; grbl adds G43.1).
_AXIS_DATA = {10, 28, 30, 52, 92, 43.1}
_SIGNLESS = {"F", "S", "T"}  # words that cannot be negative (LinuxCNC, grbl)
_VALUE_WORDS = {"I", "J", "R", "P", "Q", "L", "D"}  # words that need a user on their line
_PLAIN_WORDS = set("GMNXYZFST")  # words that need no check beyond their value
_PLANES = {17: "G17 (XY)", 18: "G18 (ZX)", 19: "G19 (YZ)"}


@dataclass(frozen=True)
class Move:
    """One programmed move (m, m/s)."""

    line: int  #: source line (1-based)
    rapid: bool  #: G0 (True) or a feed move G1/G2/G3
    start: Tuple[float, float, float]  #: x, y, z at the start (m)
    end: Tuple[float, float, float]  #: x, y, z at the end (m)
    center: Optional[Tuple[float, float]] = None  #: arc centre in XY (m); None: a straight move
    ccw: bool = False  #: G3 (counter-clockwise) for arcs
    feed_m_s: Optional[float] = None  #: F along the move, 3-D (m/s); None: rapid (or no F, read as a path only)
    corner_tolerance_m: Optional[float] = None  #: G64 P / G61 in force (m); None: the planner's default
    radius_tol_m: float = 0.0  #: allowed start/end radius mismatch of an arc (m)

    @property
    def is_arc(self) -> bool:
        """A G2/G3 move."""
        return self.center is not None

    @property
    def xy_length_m(self) -> float:
        """Length of the move's XY projection (m), arcs measured exactly."""
        if self.center is None:
            return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])
        r, sweep = arc_sweep(self.start[:2], self.end[:2], self.center, self.ccw)
        return r * abs(sweep)

    @property
    def dz_m(self) -> float:
        """Z change (m)."""
        return self.end[2] - self.start[2]

    @property
    def moves_xy(self) -> bool:
        """The move changes X or Y (an arc always does: start == end is a full circle)."""
        return self.center is not None or self.xy_length_m > _SAME_POINT_M


@dataclass(frozen=True)
class Event:
    """A block that is not a move: a dwell, a stop or the end of the program."""

    line: int  #: source line (1-based)
    kind: str  #: "dwell", "stop" or "end"
    what: str  #: e.g. "G4 P0.5", "M0", "M6 tool change", "M30"
    seconds: float = 0.0  #: dwell time (s)


Item = Union[Move, Event]


@dataclass
class Program:
    """A whole G-code program: its moves and events in order, and what the reader warned about."""

    path: Path  #: the file read
    items: List[Item]  #: moves and events, in program order
    warnings: List[str] = field(default_factory=list)  #: one line each
    units: str = "mm"  #: the units of the first move ("mm" or "inch")
    units_assumed: bool = False  #: no G20/G21 before the first move
    skipped_lines: List[int] = field(default_factory=list)  #: block-deleted lines
    ended_at_line: Optional[int] = None  #: line of M2/M30, or of the G28/G30 the plan stops before
    early_stop: Optional[str] = None  #: why the plan ends before the file does, if it does
    line_count: int = 0  #: lines in the file

    @property
    def moves(self) -> List[Move]:
        """The moves alone."""
        return [i for i in self.items if isinstance(i, Move)]

    def feed_length_m(self) -> float:
        """Summed XY length of the feed moves (G1, G2, G3), Z ignored."""
        return float(sum(m.xy_length_m for m in self.moves if not m.rapid))

    def rapid_length_m(self) -> float:
        """Summed XY length of the rapids (G0)."""
        return float(sum(m.xy_length_m for m in self.moves if m.rapid))


def arc_center(start: Sequence[float], end: Sequence[float], center: Sequence[float]) -> Tuple[float, float]:
    """The XY arc's centre moved onto the chord's bisector, as the Locus does (:func:`arc_sweep`);
    ``center`` itself where start and end coincide (a full turn)."""
    fx, fy = float(start[0]), float(start[1])
    tx, ty = float(end[0]), float(end[1])
    cx, cy = float(center[0]), float(center[1])
    nx, ny = -(ty - fy), tx - fx
    if nx == 0.0 and ny == 0.0:
        return cx, cy
    mx, my = 0.5 * (fx + tx), 0.5 * (fy + ty)
    k = (nx * (cx - mx) + ny * (cy - my)) / (nx * nx + ny * ny)
    return mx + k * nx, my + k * ny


def arc_sweep(start: Sequence[float], end: Sequence[float], center: Sequence[float], ccw: bool) -> Tuple[float, float]:
    """(radius, signed sweep) of the XY arc from ``start`` to ``end`` about ``center``; start == end
    is a full turn. The centre is first moved onto the chord's bisector, as the Locus does, so that
    both ends lie on the arc (radii that disagree within the tolerance)."""
    fx, fy = float(start[0]), float(start[1])
    tx, ty = float(end[0]), float(end[1])
    cx, cy = float(center[0]), float(center[1])
    r0 = math.hypot(fx - cx, fy - cy)
    chord = math.hypot(tx - fx, ty - fy)
    if chord <= max(_SAME_POINT_M, 1e-9 * r0):
        return r0, (2 * math.pi if ccw else -2 * math.pi)
    cx, cy = arc_center(start, end, center)
    r = math.hypot(fx - cx, fy - cy)
    a0 = math.atan2(fy - cy, fx - cx)
    a1 = math.atan2(ty - cy, tx - cx)
    sweep = math.fmod(a1 - a0 if ccw else a0 - a1, 2 * math.pi)
    if sweep <= 0:
        sweep += 2 * math.pi
    return r, (sweep if ccw else -sweep)


def _read_lines(path: Path) -> List[str]:
    from .io import read_input_bytes

    # A regular file within the size bound: a FIFO or /dev/zero is refused, not read forever.
    raw = read_input_bytes(path, "G-code file")
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise InputError(f"{path}: a UTF-16 text file (save it as UTF-8 or ASCII: G-code is ASCII)")
    if b"\x00" in raw:
        raise InputError(f"{path}: not a text file (binary data)")
    raw = raw.removeprefix(b"\xef\xbb\xbf")  # a byte-order mark (Windows editors write one) is no text
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    if not text.strip():
        raise InputError(f"{path}: empty G-code file")
    return text.splitlines()


def _strip_comments(line: str) -> str:
    """The line without its comments. LinuxCNC's rules: ``(...)`` anywhere, ``;`` to the end of
    the line (not inside parentheses); a comment may stand between words but not inside one, so
    each comment leaves a separator (NUL) that no word can span; a nested ``(``, an unclosed
    ``(`` and a ``)`` with no ``(`` are errors."""
    if "(" not in line and ";" not in line and ")" not in line:
        return line
    out: List[str] = []
    i, n = 0, len(line)
    while i < n:
        semi = line.find(";", i)
        opening = line.find("(", i)
        closing = line.find(")", i)
        stop = min(k for k in (semi, opening, closing, n) if k >= 0)
        out.append(line[i:stop])
        if stop == n or stop == semi:
            break
        if stop == closing:
            raise _Refusal("unbalanced comment", "')' with no '(' before it: not G-code (LinuxCNC and grbl refuse it)")
        end = line.find(")", opening + 1)
        if end < 0:
            raise _Refusal("unclosed comment", "comment '(' not closed on its line (LinuxCNC refuses an unclosed "
                                               "comment)")
        if line.find("(", opening + 1, end) >= 0:
            raise _Refusal("nested comment", "'(' inside a comment: nested comments are refused by LinuxCNC and grbl")
        out.append(_SEPARATOR)
        i = end + 1
    return "".join(out)


class _Refusal(Exception):
    """A feature the reader refuses, at the line being read."""

    def __init__(self, feature: str, message: str, line: Optional[int] = None):
        super().__init__(message)
        self.feature = feature  #: short name, for the summary of further refusals
        self.message = message
        self.line = line  #: the line to name, when not the line being read


@dataclass
class _State:
    motion: Optional[int] = None
    absolute: bool = True
    arc_absolute: bool = False
    unit: float = _MM
    unit_set: bool = False
    plane: int = 17
    plane_line: int = 0
    feed: Optional[float] = None  # program units per minute
    tolerance: Optional[float] = None  # m; None: default; 0: exact stop
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    moved: bool = False
    home: Optional[Tuple[int, str]] = None  # a G28/G30 whose target is unknown: (line, code)
    feed_unit: float = _MM  # the units in force when F was given
    feed_line: int = 0
    feed_unit_warned: bool = False
    notes: List[str] = field(default_factory=list)  # warnings, in program order
    feeds_required: bool = True
    no_feed_line: Optional[int] = None  # the first feed move with no F, where F is not required
    saved: Optional[Dict[str, object]] = None  # the modal state M70 saved (LinuxCNC)
    restored_line: Optional[int] = None  # the last M72, which may have restored "no F"
    k_zero_warned: bool = False


def _gcode(g: float) -> str:
    return f"G{g:g}"


def _has_content(raw: str) -> bool:
    """Text that is not a comment (after the end of the program, where nothing is refused)."""
    try:
        return bool(_strip_comments(raw).strip(_BLANK_CHARS))
    except _Refusal:
        return True


def _grbl_system_line(number: int, line: str, st: _State, system_lines: List[Tuple[int, str]]) -> None:
    """A grbl system command (a line that starts with ``$``; grbl's wiki, "Grbl v1.1 Commands"):
    it configures or queries grbl and moves nothing, except ``$H`` (the homing cycle) and ``$J=``
    (a jog)."""
    word = _BLANKS.sub("", _strip_comments(line)).replace(_SEPARATOR, "").upper()  # grbl drops comments first
    if word.startswith("$J="):
        raise _Refusal("$J jog", f"grbl jog {line!r} is not a program move; use G0 or G1")
    if word.startswith("$H"):
        if st.moved:
            st.home = (number, "$H (grbl homing)")  # it ends where the machine's switches are: as G28
            return
        st.notes.append(f"line {number}: grbl homing ($H) before the first move: the program starts at X=Y=Z=0 "
                        "of its own coordinates")
        return
    system_lines.append((number, word))


def _realtime_commands(number: int, text: str, realtime_lines: List[int]) -> str:
    """A line (its comments gone) without grbl's real-time commands (grbl's wiki, "Real-time
    commands": picked off the stream wherever they stand, never seen by the G-code parser): ``?``
    (status report) and ``~`` (cycle start) move nothing; ``!`` (feed hold) stops the machine at a
    point of the motion that the program does not fix, and is refused. LinuxCNC knows none of them."""
    if "!" in text:
        raise _Refusal("feed hold !", "'!' (grbl feed hold) stops the motion where the stream happens to be, not at "
                                      "a block of the program: use M0 for a programmed stop")
    realtime_lines.append(number)
    return text.replace("?", "").replace("~", "")


def read_program(path: Path | str, *, feeds_required: bool = True) -> Program:
    """Read a whole G-code program (see the module doc for what is accepted and refused).

    ``feeds_required=False`` reads the program as a path only (a locus for ``mintime --locus`` or
    ``coop``, where F plays no part): a feed move with no F before it is then accepted, with no
    feed, and a warning says so; LinuxCNC and grbl refuse it, and so does the default.

    Raises InputError naming the file, the line and the feature of the first refused block.
    """
    path = Path(path)
    lines = _read_lines(path)
    prog = Program(path=path, items=[], line_count=len(lines))
    st = _State(feeds_required=feeds_required)
    refusals: List[Tuple[int, _Refusal]] = []
    percent_open = False
    first_content = True
    other_m: Dict[int, int] = {}
    offsets: Dict[str, int] = {}
    g53_lines: List[int] = []
    system_lines: List[Tuple[int, str]] = []
    realtime_lines: List[int] = []
    ended = False
    trailing: Optional[int] = None
    for number, raw in enumerate(lines, start=1):
        if ended:
            if trailing is None and raw.strip() != "%" and _has_content(raw):
                trailing = number
            continue
        # Most lines of a CAM program are a bare straight move ("G1 X1 Y2"): read as they stand, before
        # the comment, blank and exponent passes, none of which can change them (no comment, '%',
        # '/', '$', real-time command or exponent fits _STRAIGHT; blanks are allowed between words only).
        fast = _read_straight_block(number, raw, st, prog)
        if fast is not None:
            first_content = False
            prog.items.extend(fast[0])
            continue
        stripped = raw.strip()
        if stripped.startswith("/"):
            prog.skipped_lines.append(number)
            continue
        try:
            if stripped.startswith("$"):
                _grbl_system_line(number, stripped, st, system_lines)
                continue
            text = _strip_comments(raw)
            if "?" in text or "~" in text or "!" in text:
                text = _realtime_commands(number, text, realtime_lines)
            if not text.strip(_BLANK_CHARS):
                continue
            if text.strip().startswith("%"):
                if _BLANKS.sub("", text).replace(_SEPARATOR, "") != "%":
                    # LinuxCNC (rs274ngc read_text) takes a line of '%' alone as the delimiter, and
                    # senders drop '%' lines for grbl; a comment beside it (%(end)) is read away as
                    # senders do; text beside it is refused, as both refuse a stray '%'.
                    raise _Refusal("text after %", f"{raw.strip()!r}: a '%' line is a program delimiter and "
                                                   "holds nothing else (LinuxCNC and grbl refuse the text)")
                if first_content:
                    percent_open = True
                    first_content = False
                    continue
                if percent_open:
                    ended = True  # the closing %: LinuxCNC reads nothing after it
                    prog.ended_at_line = prog.ended_at_line or number
                    continue
                continue
            first_content = False
            if _EXPONENT.search(text):
                raise _Refusal("exponent notation", "numbers in exponent notation are not G-code "
                                                    f"(write X100, not X1e2): {raw.strip()!r}")
            compact = _BLANKS.sub("", text).upper()
            if not compact:
                continue  # only blanks that the regex's whitespace has beyond _BLANK_CHARS (\x1c-\x1f)
            fast = _read_straight_block(number, compact, st, prog)
            items, end = fast if fast is not None else _read_block(number, compact, raw, st, prog, other_m,
                                                                   offsets, g53_lines)
            prog.items.extend(items)
            if end:
                ended = True
        except _Refusal as r:
            refusals.append((r.line or number, r))
    if st.home is not None and not refusals:
        line, code = st.home
        prog.early_stop = (f"line {line}: {code} goes to a home position set in the machine, not in the program; "
                           f"the plan ends before it")
        prog.ended_at_line = line
        prog.warnings.append(prog.early_stop)
    if refusals:
        line, first = refusals[0]
        msg = f"{path}:{line}: {first.message}"
        more: Dict[str, Tuple[int, int]] = {}
        for ln, r in refusals[1:]:
            if r.feature == first.feature and ln == line:
                continue
            f0, n = more.get(r.feature, (ln, 0))
            more[r.feature] = (f0, n + 1)
        if more:
            parts = [f"{feat} (line {f0}{'' if n == 1 else f', {n} lines'})" for feat, (f0, n) in
                     sorted(more.items(), key=lambda kv: kv[1][0])]
            msg += f"; also refused: {', '.join(parts[:4])}{', ...' if len(parts) > 4 else ''}"
        raise InputError(msg)
    if not any(isinstance(i, Move) for i in prog.items):
        raise InputError(f"{path}: no move: no XY contour and no Z move "
                         "(no G0, G1, G2 or G3 that changes X, Y or Z)")
    if prog.units_assumed:
        prog.warnings.insert(0, "no units word (G20/G21) before the first move: assumed mm (F in mm/min)")
    if prog.skipped_lines:
        shown = ", ".join(str(n) for n in prog.skipped_lines[:8])
        prog.warnings.append(f"block delete: skipped {len(prog.skipped_lines)} line(s) starting with '/' "
                             f"(line {shown}{', ...' if len(prog.skipped_lines) > 8 else ''})")
    if system_lines:
        shown = ", ".join(f"{t} (line {n})" for n, t in system_lines[:4])
        prog.warnings.append(f"grbl system command(s) {shown}{', ...' if len(system_lines) > 4 else ''}: "
                             "they move nothing here and are ignored")
    if realtime_lines:
        shown = ", ".join(str(n) for n in realtime_lines[:8]) + (", ..." if len(realtime_lines) > 8 else "")
        prog.warnings.append(f"grbl real-time command(s) '?' (status report) or '~' (cycle start) on "
                             f"{len(realtime_lines)} line(s) (line {shown}): they move nothing and are ignored")
    prog.warnings.extend(st.notes)
    for code, line in offsets.items():
        prog.warnings.append(f"line {line}: {code} selects another work offset: planned in program "
                             f"coordinates (the tool path relative to the workpiece is unchanged)")
    if g53_lines:
        prog.warnings.append(f"line {g53_lines[0]}: G53 Z (machine coordinates): machine Z taken as program Z "
                             f"for its duration ({len(g53_lines)} line(s))")
    for code, line in sorted(other_m.items()):
        prog.warnings.append(f"line {line}: M{code} moves nothing here and is ignored")
    if trailing is not None:
        prog.warnings.append(f"line {trailing}: text after the end of the program (line {prog.ended_at_line}) "
                             f"is ignored")
    return prog


def _number(letter: str, text: str) -> float:
    """The value of a word, refused where it does not fit a double (``X`` followed by 400 digits
    reads as infinity) or, for a coordinate, centre offset or radius, beyond :data:`_MAX_COORDINATE`."""
    v = float(text)
    shown = text if len(text) <= 16 else f"{text[:12]}... ({len(text)} characters)"
    if not math.isfinite(v):
        raise _Refusal("number out of range", f"{letter}{shown}: the number is beyond a double's range")
    if letter in _COORDINATE_WORDS and abs(v) > _MAX_COORDINATE:
        raise _Refusal("coordinate out of range", f"{letter}{shown}: beyond {_MAX_COORDINATE:g} program units "
                                                  "(1000 km in mm, 25 400 km in inches): no machine travels that far")
    return v


def _read_block(number: int, compact: str, raw: str, st: _State, prog: Program, other_m: Dict[int, int],
                offsets: Dict[str, int], g53_lines: List[int]) -> Tuple[List[Item], bool]:
    """Read one block (a line without comments, blanks removed, upper case, a NUL where a comment
    was): its items and whether it ends the program."""
    shown = raw.strip()
    first = compact[0] if compact[0] != _SEPARATOR else compact.lstrip(_SEPARATOR)[:1]
    m = _O_WORD.match(compact.replace(_SEPARATOR, "")) if first == "O" else None
    if m:
        if m.group(2) == "" and not st.moved:
            return [], False  # a program number, as Fanuc-style posts write
        raise _Refusal("O-word", f"O-word {shown!r} (subroutines and loops) is not supported")
    special = _SPECIAL.search(compact)
    if special:
        ch = special.group(0)
        feature = {"#": "# parameters", "[": "[...] expressions"}.get(ch, "polar coordinates")
        raise _Refusal(feature, f"{feature} ({ch!r}) are not supported: {shown!r}")
    if "$" in compact and _SPINDLE_SELECT.search(compact):
        compact = _spindle_select(compact, shown)
    rest = _WORD.sub("", compact).replace(_SEPARATOR, "")
    if rest:
        raise _Refusal("unreadable text", f"cannot read {rest!r} in {shown!r} (a word is a letter and a number; "
                                          "a comment may stand between words, not inside one)")
    words: Dict[str, List[float]] = {}
    for letter, value in _WORD.findall(compact):
        words.setdefault(letter, []).append(_number(letter, value))
    for letter, values in words.items():
        if len(values) > 1 and letter not in "GM":
            raise _Refusal("repeated word", f"word {letter} given twice")
    letters = words.keys()
    # LinuxCNC ("Numbers"): a G number times ten and an M number must be within 0.0001 of an integer.
    gs: List[float] = []
    for g in words.get("G", ()):
        if not g.is_integer():
            tenths = round(g * 10)
            if abs(g * 10 - tenths) > 1e-4:
                raise _Refusal("G number", f"G{g:g} is not a G-code (a G number has at most one decimal)")
            g = tenths / 10
        gs.append(g)
    ms: List[float] = []
    for v in words.get("M", ()):
        if not v.is_integer():
            if abs(v - round(v)) > 1e-4:
                raise _Refusal("M number", f"M{v:g} is not an M-code (an M number is an integer)")
            v = float(round(v))
        ms.append(v)
    if len(gs) > 1 or len(ms) > 1:
        _check_modal_groups(gs, ms)
    for letter in (_SIGNLESS & letters) if "-" in compact else ():
        if words[letter][0] < 0:
            raise _Refusal(f"negative {letter}", f"{letter}{words[letter][0]:g}: {letter} cannot be negative "
                                                 "(LinuxCNC and grbl refuse it)")
    # Home-position and coordinate-setting codes first: their axis words are not axis motion.
    for g in gs:
        if g in (92, 52):
            raise _Refusal("G92", f"{_gcode(g)} (coordinate system offset) is not supported")
        if g in (92.1, 92.2, 92.3):
            if st.moved:
                raise _Refusal(_gcode(g), f"{_gcode(g)} after a move changes the program's coordinates by G92 "
                                          "offsets held in the machine: not supported")
            st.notes.append(f"line {number}: {_gcode(g)} before the first move (G92 offsets of the machine): the "
                            "program is planned in its own coordinates")
        elif g == 10:
            raise _Refusal("G10", "G10 (sets coordinate system offsets or tool table data) is not supported")
    rare = letters - _PLAIN_WORDS
    for letter in sorted(_AXES_REFUSED & rare) if rare else ():
        if letter == "E" and any(v in (66, 67, 68) for v in ms):
            continue  # M66-M68's E: an analog input or output number
        raise _Refusal(f"axis {letter}", f"axis {letter} is not supported (XYZ machines only): {shown!r}")
    for v in ms:
        if v in (98, 99):
            raise _Refusal(f"M{v:g}", f"M{v:g} (subprogram call or return) is not supported")
    items: List[Item] = []
    end = False
    motion_word = False
    g53 = False
    g80 = False
    home: Optional[str] = None
    # Modal codes, in LinuxCNC's order of execution: units first (G64 P is in them), then plane,
    # distance modes, path control, whatever their order on the line.
    restored = False
    if 70 in ms or 71 in ms or 72 in ms:
        restored = _modal_state(number, words, ms, st)
    if 20 in gs:
        st.unit, st.unit_set = _INCH, True
    elif 21 in gs:
        st.unit, st.unit_set = _MM, True
    for g in gs:
        if g in (0, 1, 2, 3):
            st.motion = int(g)
            motion_word = True
        elif g == 80:
            st.motion = None  # LinuxCNC and grbl: no motion mode after G80
            g80 = True
        elif g in (17, 18, 19):
            st.plane = int(g)
            st.plane_line = number
        elif g in (20, 21):
            pass
        elif g == 90:
            st.absolute = True
        elif g == 91:
            st.absolute = False
        elif g == 90.1:
            st.arc_absolute = True
        elif g == 91.1:
            st.arc_absolute = False
        elif g in (61, 61.1):
            st.tolerance = 0.0
        elif g == 64:
            if "P" in words and words["P"][0] < 0:
                raise _Refusal("G64 P < 0", f"G64 P{words['P'][0]:g}: the path tolerance cannot be negative")
            st.tolerance = words["P"][0] * st.unit if "P" in words else None
        elif g in (4, 92.1, 92.2, 92.3):
            pass
        elif g in (28.1, 30.1):
            st.notes.append(f"line {number}: {_gcode(g)} stores a home position in the machine: ignored")
        elif g == 43.1:
            if "X" in words or "Y" in words or "Z" not in words:
                raise _Refusal("G43.1", "G43.1 takes a Z offset alone (grbl); an X or Y tool offset would move "
                                        "the tool path")
        elif g in (40, 43, 49, 94, 54, 98, 99, 97, 8):
            pass
        elif g == 96:
            st.notes.append(f"line {number}: G96 (constant surface speed) sets the spindle only: ignored")
        elif g in (55, 56, 57, 58, 59, 59.1, 59.2, 59.3):
            offsets.setdefault(_gcode(g), number)
        elif g == 53:
            g53 = True
        elif g in (28, 30):
            home = _gcode(g)
        elif g == 7:
            raise _Refusal("G7", "G7 (lathe diameter mode) is not supported")
        elif g in (70, 71):
            units = "G20" if g == 70 else "G21"
            raise _Refusal(_gcode(g), f"{_gcode(g)} is not a units code in LinuxCNC (a lathe cycle) or grbl "
                                      f"(unsupported); Mach3's and Fanuc's {_gcode(g)} is {units}")
        elif g in (5, 5.1, 5.2, 5.3):
            raise _Refusal("G5 splines", f"{_gcode(g)} (spline motion) is not supported; use G1, G2 or G3")
        elif g == int(g) and int(g) in _CANNED:
            raise _Refusal("canned cycle", f"{_gcode(g)} (canned cycle) is not supported")
        elif g in (41, 42, 41.1, 42.1):
            raise _Refusal("cutter compensation", f"{_gcode(g)} (cutter radius compensation) is not supported: "
                                                  "the tool path would not be the programmed path")
        elif g in (31,) or 38 <= g < 39:
            raise _Refusal("probing", f"{_gcode(g)} (probing) is not supported")
        elif g in (33, 33.1, 76):
            raise _Refusal("G33", f"{_gcode(g)} (spindle-synchronised motion) is not supported")
        elif g in (93, 95):
            raise _Refusal(_gcode(g), f"{_gcode(g)} (inverse-time or per-revolution feed) is not supported; use G94")
        else:
            raise _Refusal(_gcode(g), f"unsupported G-code {_gcode(g)}")
    if "F" in words and not restored:
        st.feed = words["F"][0]
        st.feed_unit, st.feed_line, st.feed_unit_warned = st.unit, number, False
    if 6 in ms:
        items.append(Event(number, "stop", "M6 tool change"))
    if 4 in gs:
        if "P" not in words:
            raise _Refusal("G4 without P", "G4 (dwell) needs P (seconds)")
        seconds = words["P"][0]
        if seconds < 0:
            raise _Refusal("G4 P < 0", f"G4 P{seconds:g}: a dwell cannot be negative")
        items.append(Event(number, "dwell", f"G4 P{seconds:g}", seconds))
    has_axes = any(a in words for a in "XYZ") and 43.1 not in gs
    if home is not None:
        # G28/G30 go to a position stored in the machine: nothing after them has a known start.
        st.home = st.home or (number, home)  # a second G28 before any move: the first made the start unknown
        has_axes = False
    elif has_axes and st.home is not None:
        line, code = st.home
        st.home = None
        raise _Refusal(code.split()[0], f"{code} goes to a home position set in the machine, and line {number} "
                                        f"moves after it from that unknown position", line)
    if g53 and ("X" in words or "Y" in words):
        raise _Refusal("G53 X/Y", "G53 with X or Y (a move in machine coordinates) is not supported; G53 Z alone is")
    if g53 and has_axes:
        if st.motion not in (0, 1):
            raise _Refusal("G53 without G0/G1", "G53 needs motion mode G0 or G1 (LinuxCNC and grbl)")
        g53_lines.append(number)
    if g80 and has_axes:
        raise _Refusal("axis words with G80", "axis words on a G80 line: G80 cancels the motion mode (LinuxCNC and "
                                              "grbl refuse them)")
    arc = st.motion in (2, 3)
    moves = has_axes or (motion_word and arc)
    if rare and _VALUE_WORDS & rare:
        _check_word_users(words, gs, ms, moves and arc)
    if "K" in words:
        _k_word(number, words["K"][0], st, moves and arc, "R" in words)
    if moves:
        if st.motion in (1, 2, 3) and not st.feed:
            code = _MOTION[st.motion]
            if st.feeds_required:
                raise _Refusal("no feed rate", f"{code} with no feed rate ({_no_feed_cause(st)}): LinuxCNC and grbl "
                                               "refuse a feed move without F")
            if st.no_feed_line is None:
                st.no_feed_line = number
                st.notes.append(f"line {number}: a feed move with no F before it, read as a path only (LinuxCNC and "
                                "grbl refuse it)")
        new = _move(number, words, st, g53)
        if new:
            _first_motion(st, prog)
            items.extend(new)
    elif motion_word and st.motion == 1 and not st.feed and st.feeds_required:
        raise _Refusal("no feed rate", f"G1 with no feed rate ({_no_feed_cause(st)}): LinuxCNC and grbl refuse it")
    for v in ms:
        if v in (0, 1, 60):
            items.append(Event(number, "stop", f"M{v:g}"))
        elif v == 66:
            items.append(Event(number, "stop", "M66 wait for input"))
        elif v in (2, 30):
            items.append(Event(number, "end", f"M{v:g}"))
            prog.ended_at_line = number
            end = True
        elif v == 6:
            pass
        elif v not in _M_QUIET:
            other_m.setdefault(int(v), number)
    return items, end


# The modal state that LinuxCNC's M70 saves and M72 restores, as far as it moves the tool: units,
# plane, distance modes, feed, path control (coordinate system, spindle and coolant move nothing here).
_SAVED_STATE = ("unit", "unit_set", "plane", "plane_line", "absolute", "arc_absolute", "feed", "feed_unit",
                "feed_line", "tolerance")


def _no_feed_cause(st: _State) -> str:
    """Why there is no feed: F0, no F at all, or an M72 that restored the state M70 saved before any F."""
    if st.feed == 0:
        return "F0 before it"
    if st.restored_line is not None:
        return f"M72 at line {st.restored_line} restored the state M70 saved, which had no F"
    return "no F before it"


def _modal_state(number: int, words: Dict[str, List[float]], ms: Sequence[float], st: _State) -> bool:
    """LinuxCNC's M70 (save the modal state), M71 (invalidate it) and M72 (restore it), executed as
    LinuxCNC orders them: after F, before the units, plane and distance modes of their line (so a
    G91 beside M72 wins over the restored G90). True where M72 restored the feed of the line."""
    if 70 in ms:
        st.saved = {k: getattr(st, k) for k in _SAVED_STATE}
        if "F" in words:
            st.saved.update(feed=words["F"][0], feed_unit=st.unit, feed_line=number)
    if 71 in ms:
        st.saved = None
    if 72 in ms:
        if st.saved is None:
            raise _Refusal("M72 with nothing saved", "M72 restores the modal state that M70 saved, and none is saved "
                                                     "(LinuxCNC refuses it)")
        for k, v in st.saved.items():
            setattr(st, k, v)
        st.restored_line = number
        return True
    return False


_SPINDLE_SELECT = re.compile(r"\$([-+]?\d+)")
_SPINDLE_WORDS = re.compile(r"M0*[345](?!\d)|M0*19(?!\d)|M0*51(?!\d)|S|G0*9[67](?!\d)")


def _spindle_select(compact: str, shown: str) -> str:
    """The block without LinuxCNC's spindle-select words (``M3 $0 S1``, ``M5 $-1``: which spindle
    the spindle words of the line address), which move nothing; one on a line without a spindle
    word has nothing to select, and is refused."""
    bare = _SPINDLE_SELECT.sub(_SEPARATOR, compact)
    if not _SPINDLE_WORDS.search(bare.replace(_SEPARATOR, "")):
        raise _Refusal("$ spindle select unused", f"spindle select '$' with no M3, M4, M5, M19, M51, S, G96 or "
                                                  f"G97 to use it: {shown!r}")
    return bare


def _check_modal_groups(gs: Sequence[float], ms: Sequence[float]) -> None:
    """Two G words of one modal group, or two M words of one group, on one line: an error in
    LinuxCNC (G-code overview, "Repeated Items") and in grbl. M7 and M8 may go together."""
    seen: Dict[int, float] = {}
    for g in gs:
        group = _G_GROUP.get(g)
        if group is None:
            continue  # refused by name below
        if group in seen:
            raise _Refusal("modal group conflict", f"{_gcode(seen[group])} and {_gcode(g)} on one line: both are in "
                                                   f"the {_G_GROUPS[group][0]} modal group (LinuxCNC and grbl "
                                                   "refuse it)")
        seen[group] = g
    motion_codes = [g for g in gs if g in (0, 1, 2, 3) or 38 <= g < 39]
    data_codes = [g for g in gs if g in _AXIS_DATA]
    if motion_codes and data_codes:
        raise _Refusal("axis word conflict", f"{_gcode(motion_codes[0])} and {_gcode(data_codes[0])} on one line: "
                                             "both use the axis words (LinuxCNC and grbl refuse it)")
    if len(ms) > 4:
        raise _Refusal("more than four M words", "more than four M words on one line (LinuxCNC refuses it)")
    mseen: Dict[int, float] = {}
    for v in ms:
        group = _M_GROUP.get(v)
        if group is None:
            continue
        if group in mseen:
            raise _Refusal("modal group conflict", f"M{mseen[group]:g} and M{v:g} on one line: both are in the "
                                                   f"{_M_GROUPS[group][0]} modal group (LinuxCNC and grbl refuse it)")
        mseen[group] = v
    coolant = [v for v in ms if v in (7, 8)]
    if 9 in ms and coolant:
        raise _Refusal("modal group conflict", f"M{coolant[0]:g} and M9 on one line: coolant on and off (LinuxCNC "
                                               "and grbl refuse it)")


def _k_word(number: int, k: float, st: _State, arc: bool, radius_format: bool) -> None:
    """K, the centre offset along Z. On an arc of the G18/G19 planes, the arc itself is refused
    (by _move, naming its plane). On an XY (G17) arc in centre format, grbl ignores K (gcode.c
    clears I, J and K alike) and LinuxCNC refuses it ("K word given for arc in xy plane"): CAM posts
    for grbl (FreeCAD, Fusion 360) write ``K0`` there, so K0 is accepted with a warning, and any
    other K, whose intent is unknown, refused. Beside R both refuse it (grbl clears only R there)."""
    if not arc:
        raise _Refusal("K word without an arc", "K word with no G2 or G3 arc to use it (LinuxCNC and grbl refuse "
                                                "unused words)")
    if st.plane != 17:
        return
    if radius_format:
        raise _Refusal("K word on an R arc", f"K{k:g} on a G17 (XY) arc given by R: nothing uses K there (LinuxCNC "
                                              "and grbl refuse it)")
    if k != 0:
        raise _Refusal("K word on an XY arc", f"K{k:g} on a G17 (XY) arc: K is a centre offset along Z, which an XY "
                                              "arc does not have (LinuxCNC refuses any K there; grbl ignores it)")
    if not st.k_zero_warned:
        st.k_zero_warned = True
        st.notes.append(f"line {number}: K0 on G17 (XY) arcs ignored, as grbl does (LinuxCNC refuses K in the XY "
                        "plane)")


def _check_word_users(words: Dict[str, List[float]], gs: Sequence[float], ms: Sequence[float], arc: bool) -> None:
    """A value word that nothing on its line uses: an error in LinuxCNC ("I word with no G2 or G3
    to use it", ...) and in grbl (STATUS_GCODE_UNUSED_WORDS)."""
    user_m = [v for v in ms if 100 <= v <= 199]
    for letter in "IJR":
        if letter in words and not arc:
            raise _Refusal(f"{letter} word without an arc", f"{letter} word with no G2 or G3 arc to use it "
                                                            "(LinuxCNC and grbl refuse unused words)")
    # M50-M53 take P (LinuxCNC: feed and spindle override, adaptive feed, feed stop: M52 P1).
    if "P" in words and not (arc or 4 in gs or 64 in gs or any(50 <= v <= 53 or 62 <= v <= 66 for v in ms)
                             or user_m):
        raise _Refusal("P word unused", "P word with no G4, G64, G2/G3, M50-M53 or M62-M66 to use it (LinuxCNC and "
                                        "grbl refuse unused words)")
    if "Q" in words and not (64 in gs or any(66 <= v <= 68 for v in ms) or 61 in ms or user_m):
        raise _Refusal("Q word unused", "Q word with no G64, M61 or M66-M68 to use it (LinuxCNC and grbl refuse "
                                        "unused words)")
    if "L" in words and 66 not in ms:
        raise _Refusal("L word unused", "L word with no M66 to use it (LinuxCNC and grbl refuse unused words)")
    if "D" in words and 96 not in gs:
        raise _Refusal("D word unused", "D word with no G41, G42 or G96 to use it (LinuxCNC refuses it)")


# The common block of a CAM program, "[G0|G1]X..Y..Z..F.." (each word optional, in this order,
# blanks between words allowed): a straight move read without the general reader's word table and
# checks (a 40 000-line pocket reads in about a fifth of the time). Where such a block could do more
# than move (a pending G28/G30, no motion mode or an arc mode, a negative F, a feed move with no F, a
# feed given in other units, a number out of range) or has any other shape, nothing is changed and
# _read_block reads it, so the items and the state are _read_block's own; the move is _move's, the
# same arithmetic in the same order.
_NUMBER = r"([-+]?(?:\d+\.?\d*|\.\d+))"
_STRAIGHT = re.compile(rf"\s*(?:G0*([01])\s*)?(?:X{_NUMBER}\s*)?(?:Y{_NUMBER}\s*)?(?:Z{_NUMBER}\s*)?"
                       rf"(?:F{_NUMBER}\s*)?")
_new_object = object.__new__


def _straight_move(line: int, rapid: bool, start: Tuple[float, float, float], end: Tuple[float, float, float],
                   feed: Optional[float], tolerance: Optional[float]) -> Move:
    """Move(line, rapid, start, end, None, False, feed, tolerance) without the frozen dataclass's
    __init__ (one object.__setattr__ a field: most of the time of a straight block): the same
    fields, values and order, so the Move is equal to (and hashes as) the constructed one."""
    mv = _new_object(Move)
    mv.__dict__.update(line=line, rapid=rapid, start=start, end=end, center=None, ccw=False, feed_m_s=feed,
                       corner_tolerance_m=tolerance, radius_tol_m=0.0)
    return mv


def _read_straight_block(number: int, text: str, st: _State, prog: Program) -> Optional[Tuple[List[Item], bool]]:
    """A straight G0/G1 block (a raw line or a compacted one) as _read_block reads it (its items,
    False), or None (nothing changed) where the block is not of that one shape or the state asks for
    the general reader."""
    m = _STRAIGHT.fullmatch(text)
    if m is None or st.home is not None:
        return None
    g, x, y, z, f = m.groups()
    if x is None and y is None and z is None:
        return None
    motion = st.motion if g is None else (1 if g == "1" else 0)
    if motion != 0 and motion != 1:
        return None
    # Out-of-range numbers are _read_block's to refuse, by name (_number).
    vx = vy = vz = 0.0
    if x is not None:
        vx = float(x)
        if not abs(vx) <= _MAX_COORDINATE:
            return None
    if y is not None:
        vy = float(y)
        if not abs(vy) <= _MAX_COORDINATE:
            return None
    if z is not None:
        vz = float(z)
        if not abs(vz) <= _MAX_COORDINATE:
            return None
    if f is None:
        feed = st.feed
        if motion == 1 and (not feed or st.feed_unit != st.unit):
            return None
    else:
        feed = float(f)
        if not math.isfinite(feed) or feed < 0 or (motion == 1 and not feed):
            return None
        st.feed = feed
        st.feed_unit, st.feed_line, st.feed_unit_warned = st.unit, number, False
    st.motion = motion
    # _move's straight branch: here st.feed_unit == st.unit wherever F is used, so it warns of nothing.
    u = st.unit
    sx, sy, sz = st.x, st.y, st.z
    if st.absolute:
        ex = sx if x is None else vx * u
        ey = sy if y is None else vy * u
        ez = sz if z is None else vz * u
    else:
        ex = sx if x is None else sx + vx * u
        ey = sy if y is None else sy + vy * u
        ez = sz if z is None else sz + vz * u
    st.x, st.y, st.z = ex, ey, ez
    if math.hypot(ex - sx, ey - sy) <= _SAME_POINT_M and abs(ez - sz) <= _SAME_POINT_M:
        return [], False  # a zero-length move: nothing to do
    _first_motion(st, prog)
    move_feed = feed * u / 60.0 if motion != 0 and feed else None
    return [_straight_move(number, motion == 0, (sx, sy, sz), (ex, ey, ez), move_feed, st.tolerance)], False


def _first_motion(st: _State, prog: Program) -> None:
    """A block moved: the program's units are those in force at its first move (assumed mm when
    no units word came before it)."""
    if not st.moved:
        prog.units_assumed = not st.unit_set
        prog.units = "inch" if st.unit == _INCH else "mm"
    st.moved = True


def _move(number: int, words: Dict[str, List[float]], st: _State, g53: bool) -> List[Move]:
    """The moves of a block that moves: one, or several for an arc of P turns (none for a
    zero-length straight move)."""
    if st.motion is None:
        raise _Refusal("no motion mode", "coordinates without a motion mode (G0, G1, G2 or G3)")
    u = st.unit
    start = (st.x, st.y, st.z)

    def axis(letter: str, current: float) -> float:
        if letter not in words:
            return current
        value = words[letter][0] * u
        return value if (st.absolute or g53) else current + value

    end = (axis("X", st.x), axis("Y", st.y), axis("Z", st.z))
    feed = None
    if st.motion != 0 and st.feed:
        feed = st.feed * u / 60.0
        if st.feed_unit != u and not st.feed_unit_warned:
            st.feed_unit_warned = True
            st.notes.append(f"line {number}: F{st.feed:g} (line {st.feed_line}) was given in "
                            f"{'mm' if st.feed_unit == _MM else 'inches'} and is used after a units change: read "
                            f"as {st.feed:g} {'in' if u == _INCH else 'mm'}/min, as LinuxCNC does (grbl keeps "
                            "the feed it was given)")
    if st.motion in (0, 1):
        st.x, st.y, st.z = end
        flat = math.hypot(end[0] - start[0], end[1] - start[1]) <= _SAME_POINT_M
        if flat and abs(end[2] - start[2]) <= _SAME_POINT_M:
            return []  # a zero-length move: nothing to do
        return [Move(number, st.motion == 0, start, end, None, False, feed, st.tolerance)]
    code = _MOTION[st.motion]
    if st.plane != 17:
        raise _Refusal(f"{_PLANES[st.plane][:3]} arc", f"{code} arc in the {_PLANES[st.plane]} plane (selected at "
                                                      f"line {st.plane_line}) is not supported; only XY (G17) arcs are")
    turns = 1
    if "P" in words:
        p = words["P"][0]
        if abs(p - round(p)) > 1e-4 or round(p) < 1:
            raise _Refusal("arc P turns", f"{code} P{p:g}: the number of turns must be a positive integer")
        if p > _MAX_ARC_TURNS:
            raise _Refusal("arc P turns",
                           f"{code} P{p:g}: more than {_MAX_ARC_TURNS} turns in one arc is not supported")
        turns = int(round(p))
    center, tol = _arc_center(code, words, st, start[:2], end[:2])
    st.x, st.y, st.z = end
    ccw = st.motion == 3
    if turns == 1:
        return [Move(number, False, start, end, center, ccw, feed, st.tolerance, tol)]
    # LinuxCNC (G2/G3, P): each turn above one adds a full circle before the programmed arc; Z
    # (a helix) moves in proportion to the angle turned.
    _, sweep = arc_sweep(start[:2], end[:2], center, ccw)
    total = abs(sweep) + 2 * math.pi * (turns - 1)
    out: List[Move] = []
    z = start[2]
    for k in range(1, turns):
        z_next = start[2] + (end[2] - start[2]) * (2 * math.pi * k / total)
        out.append(Move(number, False, (start[0], start[1], z), (start[0], start[1], z_next), center, ccw, feed,
                        st.tolerance, tol))
        z = z_next
    out.append(Move(number, False, (start[0], start[1], z), end, center, ccw, feed, st.tolerance, tol))
    return out


def _arc_center(code: str, words: Dict[str, List[float]], st: _State, start: Tuple[float, float],
                end: Tuple[float, float]) -> Tuple[Tuple[float, float], float]:
    unit = st.unit
    dx, dy = end[0] - start[0], end[1] - start[1]
    d = math.hypot(dx, dy)
    if "R" in words:
        if "I" in words or "J" in words:
            raise _Refusal("arc by R and I/J", "give an arc either by R or by I/J, not both")
        r = words["R"][0] * unit
        if d <= _SAME_POINT_M:
            raise _Refusal("full circle by R", "a full circle cannot be given by R; use I/J")
        if abs(r) < d / 2 * (1 - 1e-9):
            raise _Refusal("R shorter than the chord", f"arc radius R{words['R'][0]:g} is shorter than half the chord")
        h = math.sqrt(max(r * r - d * d / 4, 0.0))
        # Positive R takes the short arc: centre right of the chord for G2, left for G3.
        side = (1.0 if code == "G3" else -1.0) * (1.0 if r > 0 else -1.0)
        mx, my = (start[0] + end[0]) / 2, (start[1] + end[1]) / 2
        return (mx - side * h * dy / d, my + side * h * dx / d), 1e-9 * abs(r) + _SAME_POINT_M
    if "I" not in words and "J" not in words:
        raise _Refusal(f"{code} with no I, J or R", f"{code} arc with no I, J or R (motion mode {code} is in force "
                                                    "and this block moves): LinuxCNC and grbl refuse it")
    i = words.get("I", [0.0])[0] * unit
    j = words.get("J", [0.0])[0] * unit
    if st.arc_absolute:
        if "I" not in words or "J" not in words:
            raise _Refusal("G90.1 arc without I and J", f"{code} under G90.1 (absolute arc centres) needs both I and "
                                                        "J (LinuxCNC)")
        center = (i, j)
    else:
        center = (start[0] + i, start[1] + j)
    r0 = math.hypot(start[0] - center[0], start[1] - center[1])
    r1 = math.hypot(end[0] - center[0], end[1] - center[1])
    if r0 <= _SAME_POINT_M:
        raise _Refusal("zero arc radius", f"{code} arc of zero radius (the centre is the start point)")
    # LinuxCNC (G2/G3 centre format) and grbl (gcode.c): an error when the radii differ by more
    # than 0.5 mm (0.05 in), or by more than 0.005 mm (0.0005 in) and 0.1% of the radius.
    inch = unit == _INCH
    big, small = (0.05 * _INCH, 0.0005 * _INCH) if inch else (0.5 * _MM, 0.005 * _MM)
    delta = abs(r1 - r0)
    if delta > big or (delta > small and delta > 1e-3 * r0):
        def shown(v: float) -> str:
            return f"{v / unit:.6g} {'in' if inch else 'mm'}"

        raise _Refusal("arc radius mismatch", f"arc start and end radii disagree: {shown(r0)} and {shown(r1)}, "
                                              f"beyond LinuxCNC's and grbl's tolerance ({shown(big)}, or "
                                              f"{shown(small)} and 0.1% of the radius)")
    return center, delta * (1 + 1e-9) + _SAME_POINT_M
