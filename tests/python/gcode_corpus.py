"""Small hand-written G-code programs, each with what LinuxCNC's G-code reference and grbl's
parser (gcode.c) do with it: the corpus that test_gcode.py reads.

Each accepted program lists its items as :func:`items` prints them, in program order:

* a move: ``"<line> G0|G1|G2|G3 <x> <y> <z>"`` (end point, mm), then ``C<cx>,<cy>`` for an arc's
  centre (mm) and ``F<feed>`` (mm/min) for a feed move;
* an event: ``"<line> dwell <seconds>"``, ``"<line> stop <what>"``, ``"<line> end <what>"``;

and, optionally, words that its warnings must hold (``warn``) and must not (``quiet``). Each
refused program gives the line the one-line message names and words it must hold.
"""
import math
from dataclasses import dataclass, field
from typing import List, Tuple


@dataclass(frozen=True)
class Plan:
    """A program the reader accepts."""

    name: str
    text: str
    items: List[str]
    warn: Tuple[str, ...] = ()  #: each a substring of some warning
    quiet: Tuple[str, ...] = field(default=())  #: no warning holds any of these


@dataclass(frozen=True)
class Refuse:
    """A program the reader refuses at ``line``; the message holds each of ``words``."""

    name: str
    text: str
    line: int
    words: Tuple[str, ...]


PLANNED = [
    # Numbers (LinuxCNC, "Numbers" and "Format of a line": blanks anywhere outside comments).
    Plan("blanks inside words", "G21\nG 1 X 1 . 5 Y - 2 F 1 00\n", ["2 G1 1.5 -2 0 F100"]),
    Plan("plus signs, .5 and 1.", "G21 G90\nG0 X+1. Y.5\nG1 X-.25 F+60.\n",
         ["2 G0 1 0.5 0", "3 G1 -0.25 0.5 0 F60"]),
    Plan("leading zeros", "G21\nG00 X1\nG01 Y2 F0100\nG02 X2 Y1 I0 J-1\n",
         ["2 G0 1 0 0", "3 G1 1 2 0 F100", "4 G2 2 1 0 C1,1 F100"]),
    Plan("G0.0 and G1.0 are G0 and G1", "G21\nG0.0 X1\nG1.0 X2 F10\n", ["2 G0 1 0 0", "3 G1 2 0 0 F10"]),
    Plan("line numbers, decimal and lower case", "N10 G21\nN20.5 G1 X1 F10\nn30 x2\n",
         ["2 G1 1 0 0 F10", "3 G1 2 0 0 F10"]),
    # Several modal groups on one line, executed in LinuxCNC's order (units before motion).
    Plan("units, plane, distance, feed mode and motion on one line", "G17 G21 G90 G94 G0 X1 Y1\n",
         ["1 G0 1 1 0"], quiet=("assumed mm",)),
    Plan("G20 and F on the motion's own line", "G20 G1 X1 F10\n", ["1 G1 25.4 0 0 F254"]),
    Plan("G20 after G64 P on its line still sets P's units", "G64 P0.001 G20\nG1 X1 F10\n", ["2 G1 25.4 0 0 F254"]),
    Plan("dwell before the motion of its line", "G21\nG1 X1 F60\nG4 P0.5 G1 X2\n",
         ["2 G1 1 0 0 F60", "3 dwell 0.5", "3 G1 2 0 0 F60"]),
    Plan("tool change before, stop after the motion of its line", "G21 F100\nT1 M6 G1 X1\nG1 X2 M0\n",
         ["2 stop M6 tool change", "2 G1 1 0 0 F100", "3 G1 2 0 0 F100", "3 stop M0"]),
    # Comments (LinuxCNC, "Comments", "Messages"): between words, after ';', active comments.
    Plan("MSG, DEBUG and PRINT comments", "G21\n(MSG, hello)\n(DEBUG, #1 is %d#1)\n(print,x)\nG1 X1 F10 (see [1] #5)\n",
         ["5 G1 1 0 0 F10"]),
    Plan("comments between words and after ;", "G21 ; metric (really)\nG1 (move) X1 (to 1) F10 ; (fast\n",
         ["2 G1 1 0 0 F10"]),
    Plan("a comment right after a number", "G21\nG01 Z-0.125 F100.0(Penetrate)\n", ["2 G1 0 0 -0.125 F100"]),
    Plan("empty and blank lines", "\n\nG21\n   \n\t\nG1 X1 F10\n\n", ["6 G1 1 0 0 F10"]),
    # % lines and the end of the program.
    Plan("% delimiters; text after the closing % is ignored", "%\nG21\nG1 X1 F10\n  %  \nnot G-code\n",
         ["3 G1 1 0 0 F10"], warn=("text after the end of the program",)),
    Plan("a comment before the opening %", "(header)\n%\nG21 G1 X1 F10\n%\n", ["3 G1 1 0 0 F10"]),
    Plan("M2 then more lines", "G21\nG1 X1 F10\nM2\nG1 X5\n", ["2 G1 1 0 0 F10", "3 end M2"],
         warn=("line 4: text after the end of the program",)),
    # Feeds (LinuxCNC "F", grbl: F is kept from any line, in the units in force).
    Plan("G20 feeds in inches per minute", "G20\nG1 X1 F60\n", ["2 G1 25.4 0 0 F1524"]),
    Plan("F on a G0 line feeds the G1 after it", "G21\nG0 X1 F300\nG1 X2\n", ["2 G0 1 0 0", "3 G1 2 0 0 F300"]),
    Plan("G1 with no axis words moves nothing", "G21\nG1 F100\nG1\nX1\n", ["4 G1 1 0 0 F100"]),
    Plan("inch and mm switched mid-program", "G21 G1 X10 F100\nG20 G1 X1\nG21 G1 X5\n",
         ["1 G1 10 0 0 F100", "2 G1 25.4 0 0 F2540", "3 G1 5 0 0 F100"],
         warn=("line 2: F100 (line 1) was given in mm", "LinuxCNC")),
    # Arcs (LinuxCNC "G2, G3": R sign, P turns, centre formats; grbl's arc checks).
    Plan("R arc, negative R takes the long way", "G21 F60\nG2 X10 Y0 R-5.5\n", ["2 G2 10 0 0 C5,2.29129 F60"]),
    Plan("R arc, positive R the short way", "G21 F60\nG2 X10 Y0 R5.5\n", ["2 G2 10 0 0 C5,-2.29129 F60"]),
    Plan("a centre-format arc back to its start is a full circle", "G21 F60\nG1 X1\nG2 X1 Y0 I-1 J0\n",
         ["2 G1 1 0 0 F60", "3 G2 1 0 0 C0,0 F60"]),
    Plan("G2 P2: one more full turn, Z in proportion", "G21 F60\nG1 X1\nG2 X1 Y0 Z-2 I-1 J0 P2\n",
         ["2 G1 1 0 0 F60", "3 G2 1 0 -1 C0,0 F60", "3 G2 1 0 -2 C0,0 F60"]),
    Plan("G3 P3 half circle: two full turns then the half", "G21 F60\nG1 X1\nG3 X-1 Y0 Z-5 I-1 J0 P3\n",
         ["2 G1 1 0 0 F60", "3 G3 1 0 -2 C0,0 F60", "3 G3 1 0 -4 C0,0 F60", "3 G3 -1 0 -5 C0,0 F60"]),
    Plan("G90.1 absolute centres", "G21 G90.1 F60\nG1 X1\nG3 X-1 Y0 I0 J0\n",
         ["2 G1 1 0 0 F60", "3 G3 -1 0 0 C0,0 F60"]),
    Plan("G91 incremental arcs", "G21 G91 F60\nG1 X1\nG3 X-2 Y0 I-1 J0\n", ["2 G1 1 0 0 F60", "3 G3 -1 0 0 C0,0 F60"]),
    Plan("Z-only moves in G91 keep X and Y", "G21 G91 F60\nG1 X1 Y1\nG1 Z-1\nG1 X1\n",
         ["2 G1 1 1 0 F60", "3 G1 1 1 -1 F60", "4 G1 2 1 -1 F60"]),
    # Modes that change nothing relative to the workpiece.
    Plan("G43.1 Z is an offset, not a move; G49 cancels it", "G21\nG43.1 Z-1.5\nG1 X1 F10\nG49\n",
         ["3 G1 1 0 0 F10"]),
    Plan("tool table: T M6 and G43 H", "G21\nT1 M6\nG0 G43 H1 Z5\nG0 X1\nT2 M6\nG43 H2 Z5 F100\n",
         ["2 stop M6 tool change", "3 G0 0 0 5", "4 G0 1 0 5", "5 stop M6 tool change"]),
    Plan("G92.1 before the first move", "G92.1\nG21 G1 X1 F10\n", ["2 G1 1 0 0 F10"], warn=("G92.1 before the first",)),
    Plan("G8, G97 and G96 (spindle only)", "G8 G97\nG21 G96 D2500 S200\nG1 X1 F10\n", ["3 G1 1 0 0 F10"],
         warn=("G96",)),
    Plan("G64 P Q and G61.1", "G21 G64 P0.01 Q0.005\nG1 X1 F10\nG61.1\nG1 X2\n", ["2 G1 1 0 0 F10", "4 G1 2 0 0 F10"]),
    Plan("M7 and M8 together", "G21 M7 M8\nG1 X1 F10\nM9\n", ["2 G1 1 0 0 F10"], quiet=("M7", "M8", "M9")),
    Plan("I/O codes M62-M68 with their P, E, Q and L", "G21\nM62 P1\nG1 X1 F10\nM63 P1\nM67 E0 Q50\nM68 E1 Q2\n"
         "M64 P2\nM65 P2\nM66 P0 L3 Q5\n",
         ["3 G1 1 0 0 F10", "9 stop M66 wait for input"], quiet=("moves nothing",)),
    Plan("grbl system lines: $H before the first move, $X, settings", "$H\n$X\n$32=1\nG21 G1 X1 F10\n",
         ["4 G1 1 0 0 F10"], warn=("grbl homing ($H) before the first move", "$X (line 2)", "$32=1 (line 3)")),
    # As CAM writes them (shapes of their posts, hand-written).
    Plan("Vectric-style packed words", "T1\nG17\nG21\nG90\nG0Z6.350\nG0X0.000Y0.000S12000M3\nG1Z-1.000F500.0\n"
         "G1X20.0Y10.0F1000.0\nG0Z6.350\nM02\n",
         ["5 G0 0 0 6.35", "7 G1 0 0 -1 F500", "8 G1 20 10 -1 F1000", "9 G0 20 10 6.35", "10 end M2"]),
    Plan("gcodetools-style header and arcs", "%\n(Header)\nM3\n(Header end.)\nG21 (All units in mm)\nG00 Z5.000000\n"
         "G00 X0.000000 Y0.000000\nG01 Z-1.000000 F100.0(Penetrate)\nG02 X10.000000 Y10.000000 Z-1.000000 "
         "I10.000000 J0.000000 F400.000000\nG00 Z5.000000\nM5\nM2\n%\n",
         ["6 G0 0 0 5", "8 G1 0 0 -1 F100", "9 G2 10 10 -1 C10,0 F400", "10 G0 10 10 5", "12 end M2"]),
    Plan("pcb2gcode-style F on a G01 line alone", "G94 ( Millimeters per minute feed rate. )\nG21 ( Units == mm. )\n"
         "G90 ( Absolute coordinates. )\nG01 F600.00000 ( Feedrate. )\nG00 Z1.0\nG00 X1 Y1\nG01 Z-0.1\nG01 X2 Y1\n",
         ["5 G0 0 0 1", "6 G0 1 1 1", "7 G1 1 1 -0.1 F600", "8 G1 2 1 -0.1 F600"]),
    Plan("laser-style S on G1 lines",
         "G00 G17 G40 G21 G54\nG90\nM4\nG0 X10 Y10\nG1 X20 S800 F3000\nG1 Y20 S0\nM5\nM2\n",
         ["4 G0 10 10 0", "5 G1 20 10 0 F3000", "6 G1 20 20 0 F3000", "8 end M2"]),
    # Posts for grbl (FreeCAD, Fusion 360) write K0 on XY arcs: grbl ignores K in G17 (gcode.c clears I, J, K).
    Plan("K0 on an XY arc, as grbl reads it", "G21 G17 F60\nG1 X1\nG3 F30 I-1 J0 K0.000 X1 Y0 Z-0.5\n",
         ["2 G1 1 0 0 F60", "3 G3 1 0 -0.5 C0,0 F30"], warn=("line 3: K0 on G17 (XY) arcs ignored",)),
    # A '%' line with a comment after it is still the delimiter (LinuxCNC drops comments first).
    Plan("a comment on the closing % line", "%\nG21 G1 X1 F10\n%(end of part)\nG1 X5\n", ["2 G1 1 0 0 F10"],
         warn=("text after the end of the program",)),
    # grbl's real-time commands never reach its parser ('?' status report, '~' cycle start).
    Plan("grbl system lines with comments", "$I ; build info\n$G (parser state)\nG21 G1 X1 F10\n", ["3 G1 1 0 0 F10"],
         warn=("$I (line 1), $G (line 2)",), quiet=("BUILD",)),
    Plan("grbl status query and cycle start lines", "G21 ; mm\n?  ; status\nG1 X1 F10\n~\n",
         ["3 G1 1 0 0 F10"], warn=("real-time command(s) '?' (status report) or '~' (cycle start) on 2 line(s) "
                                  "(line 2, 4)",)),
    # LinuxCNC's M70 saves the modal state, M72 restores it (G90, F), M71 drops it.
    Plan("M70 and M72 save and restore G90 and F", "G21 G90 F200\nM70\nG91 F50\nG1 X5\nM72\nG1 X1\nM71\n",
         ["4 G1 5 0 0 F50", "6 G1 1 0 0 F200"]),
    Plan("a G91 beside M72 wins over the restored G90", "G21 G90 F200\nG1 X1\nM70\nM72 G91\nG1 X1\n",
         ["2 G1 1 0 0 F200", "5 G1 2 0 0 F200"]),
    # LinuxCNC PlasmaC posts (SheetCAM's): M52 P1, M50 P0 and a spindle select word on M3/M5.
    Plan("M50-M53 with P and the spindle select $", "G21 F1500\nM52 P1\nM50 P0\nG0 X1\nM03 $0 S1\nG1 X2\n"
         "M05 $0\nM5 $-1\n", ["4 G0 1 0 0", "6 G1 2 0 0 F1500"], quiet=("moves nothing",)),
    Plan("plasma-style pierce dwell", "G21\nG90\nG40\nM5\nG00 X1 Y1\nM03\nG04 P0.5\nG01 X10 F2000\nM05\nG04 P0.3\n",
         ["5 G0 1 1 0", "7 dwell 0.5", "8 G1 10 1 0 F2000", "10 dwell 0.3"]),
]

REFUSED = [
    # Two words of one modal group (LinuxCNC "Repeated Items"; grbl MODAL_GROUP_VIOLATION).
    Refuse("G0 and G1 on one line", "G21\nG0 G1 X1 F10\n", 2, ("G0 and G1", "motion modal group")),
    Refuse("G90 and G91 on one line", "G21\nG90 G91 X1\n", 2, ("G90 and G91", "distance mode")),
    Refuse("G20 and G21 on one line", "G20 G21\n", 1, ("G20 and G21", "units")),
    Refuse("G17 and G18 on one line", "G17 G18\n", 1, ("G17 and G18", "plane")),
    Refuse("G61 and G64 on one line", "G61 G64\n", 1, ("G61 and G64", "path control")),
    Refuse("G54 and G55 on one line", "G54 G55\n", 1, ("G54 and G55", "coordinate system")),
    Refuse("G4 and G53 on one line", "G4 P1 G53 G0 Z1\n", 1, ("G4 and G53", "non-modal")),
    Refuse("M3 and M5 on one line", "G21\nM3 M5\n", 2, ("M3 and M5", "spindle")),
    Refuse("M8 and M9 on one line", "G21\nM8 M9\n", 2, ("M8 and M9", "coolant")),
    Refuse("more than four M words", "G21\nM3 M8 M48 M62 M0 P1\n", 2, ("more than four M words",)),
    Refuse("G0 and G28 on one line", "G21\nG0 G28 Z1\n", 2, ("G0 and G28", "axis words")),
    # Comments (LinuxCNC: nested and unclosed comments are errors; grbl reads the rest as code).
    Refuse("nested comment", "G21 (a (b) c)\n", 1, ("nested",)),
    Refuse("unclosed comment", "G21\nG1 X1 F10 (abc\n", 2, ("not closed",)),
    Refuse("')' with no '('", "G21\nG1 X1 F10)\n", 2, ("')' with no '('",)),
    Refuse("a comment inside a word", "G21\nG1 X(c)1 F10\n", 2, ("cannot read", "inside one")),
    # Feeds: LinuxCNC and grbl refuse a feed move with F unset or zero, and a negative F.
    Refuse("G1 before any F", "G21\nG0 X1\nG1 X2\n", 3, ("G1 with no feed rate", "no F")),
    Refuse("G1 at F0", "G21\nG1 X1 F0\n", 2, ("no feed rate", "F0")),
    Refuse("a bare G1 before any F", "G21\nG1\n", 2, ("no feed rate",)),
    Refuse("G2 before any F", "G21\nG2 X1 Y1 I1\n", 2, ("G2 with no feed rate",)),
    Refuse("negative F", "G21\nG1 X1 F-10\n", 2, ("F-10", "cannot be negative")),
    Refuse("negative S", "G21\nM3 S-100\n", 2, ("S-100", "cannot be negative")),
    # Words that nothing on their line uses (LinuxCNC "I word with no G2 or G3..."; grbl UNUSED_WORDS).
    Refuse("I on a G1 line", "G21 F10\nG1 X1 I1\n", 2, ("I word with no G2 or G3",)),
    Refuse("R on a G1 line", "G21 F10\nG1 X1 R1\n", 2, ("R word with no G2 or G3",)),
    Refuse("I and J alone under modal G2", "G21 F10\nG2 X1 Y1 I1\nI1 J0\n", 3, ("I word with no G2 or G3",)),
    Refuse("P on a G1 line", "G21 F10\nG1 X1 P1\n", 2, ("P word",)),
    Refuse("Q on a G1 line", "G21 F10\nG1 X1 Q1\n", 2, ("Q word",)),
    Refuse("L on a G1 line", "G21 F10\nG1 X1 L2\n", 2, ("L word",)),
    Refuse("D with no G41/G42/G96", "G21 F10\nG1 X1 D1\n", 2, ("D word",)),
    # Numbers that are not codes (LinuxCNC: G times ten and M within 0.0001 of an integer).
    Refuse("G1.04", "G21\nG1.04 X1 F10\n", 2, ("G1.04", "not a G-code")),
    Refuse("M3.5", "G21\nM3.5\n", 2, ("M3.5", "not an M-code")),
    Refuse("G1.5", "G21\nG1.5 X1 F10\n", 2, ("unsupported G-code G1.5",)),
    # Motion modes.
    Refuse("axis words after G80", "G21\nG80\nX1\n", 3, ("without a motion mode",)),
    Refuse("axis words on a G80 line", "G21\nG80 X1\n", 2, ("G80",)),
    Refuse("G2 with neither axis words nor I, J or R", "G21 F10\nG2\n", 2, ("G2 arc with no I, J or R",)),
    Refuse("G2 P0", "G21 F10\nG2 X1 Y1 I1 P0\n", 2, ("P0", "positive integer")),
    Refuse("G2 P1.5", "G21 F10\nG2 X1 Y1 I1 P1.5\n", 2, ("P1.5", "positive integer")),
    # Regression (fuzzer): a mistyped P of 5e18 turns expanded into moves until memory ran out.
    Refuse("G2 P of more turns than one arc takes", "G21 F10\nG2 X0 Y0 I1 P5124095576030431004\n", 2,
           ("P5.12", "more than 1000 turns")),
    Refuse("G90.1 arc with I alone", "G21 G90.1 F10\nG1 X1\nG2 X-1 Y0 I0\n", 3, ("G90.1", "both I and J")),
    Refuse("G53 with G2 in force", "G21 F10\nG2 X1 Y1 I1\nG53 Z1\n", 3, ("G53 needs motion mode G0 or G1",)),
    Refuse("Fanuc dwell G4 X", "G21\nG4 X1\n", 2, ("G4 (dwell) needs P",)),
    # Codes that set offsets or modes the planner cannot follow.
    Refuse("G10 L2", "G21\nG10 L2 P1 X0 Y0\n", 2, ("G10", "coordinate system offsets")),
    Refuse("G10 L20", "G21\nG10 L20 P1 X0 Y0\n", 2, ("G10",)),
    Refuse("G52", "G21\nG52 X1\n", 2, ("G52", "coordinate system offset")),
    Refuse("G92.1 after a move", "G21 F10\nG1 X1\nG92.1\nG1 X2\n", 3, ("G92.1 after a move",)),
    Refuse("G43.1 with X", "G21\nG43.1 X1\n", 2, ("G43.1", "Z offset alone")),
    Refuse("G7 lathe diameter mode", "G7\n", 1, ("G7", "lathe diameter")),
    Refuse("G95 feed per revolution", "G21\nG95 G1 X1 F0.1\n", 2, ("G95",)),
    Refuse("G12", "G21\nG12 I1\n", 2, ("unsupported G-code G12",)),
    Refuse("E without M66-M68", "G21\nG1 X1 E1 F10\n", 2, ("axis E",)),
    # K: LinuxCNC refuses it on any XY arc; a K other than 0 there has no meaning grbl could give it.
    Refuse("K on an XY arc", "G21 G17 F60\nG1 X1\nG2 X-1 Y0 I-1 J0 K2\n", 3, ("K2 on a G17 (XY) arc",)),
    Refuse("K with no arc", "G21 F60\nG1 X1 K0\n", 2, ("K word with no G2 or G3",)),
    Refuse("a G18 arc with K names the plane", "G21 F60\nG1 X1\nG18 G2 X2 Z-1 I0.5 K-0.5\n", 3,
           ("G2 arc in the G18 (ZX) plane",)),
    # A '%' with text after it is not a delimiter (LinuxCNC read_text; a bad character in grbl).
    Refuse("text after a % inside the program", "%\nG21 G1 X1 F10\n% spindle relays on\nG1 X2\n%\n", 3,
           ("'% spindle relays on'", "program delimiter")),
    # Two G28 before the next move (a slicer's "G28 X0 Y0" then "G28 Z0"): the first made the start unknown.
    Refuse("G28 twice, then a move", "G21\nG28 X0 Y0\nG28 Z0\nG1 Z5 F100\n", 2, ("G28", "line 4 moves after it")),
    # Vectric's and others' Mach3 headers write G71 for mm: a lathe cycle in LinuxCNC, unknown to grbl.
    Refuse("Mach3's G71 for mm", "G17 G90 G40\nG71 G91.1\nG0 X1\n", 2, ("G71 is not a units code", "G21")),
    Refuse("M72 with nothing saved", "G21 F10\nM70\nM71\nM72\n", 4, ("M72", "none is saved")),
    # Found in review: M72 restores the feed M70 saved, here none; the message named "no F before it".
    Refuse("M72 restoring no F", "M70\nG21 F10\nM72\nG1 X1\n", 4, ("M72 at line 3 restored", "no F")),
    # grbl clears I, J and K only for centre-format arcs; beside R, K is an unused word in both.
    Refuse("K0 on an R arc", "G21 G17 F60\nG1 X1\nG2 X2 R0.5 K0\n", 3, ("K0 on a G17 (XY) arc given by R",)),
    # LinuxCNC's spindle select serves M3-M5, M19, M51, S, G96/G97, not M50 (interp_check.cc).
    Refuse("a spindle select beside M50", "G21 F10\nM50 $0\nG1 X1\n", 2, ("spindle select",)),
    Refuse("a spindle select with no spindle word", "G21 F10\nG1 X1 $1\n", 2, ("spindle select",)),
    Refuse("G28 X0 then a move", "G21 F60\nG1 X1\nG28 G91 X0\nG90 G1 X2\n", 3, ("G28", "line 4 moves after it")),
    # CAM posts' G28 G91 Z0 (Fusion 360): Z goes to a height stored in the machine, so the Z move's
    # time is not in the program, and issue 12 lists G28 among the refused (it ends the plan if nothing moves after).
    Refuse("G28 G91 Z0 then a move", "G21 G90 F60\nG1 X1\nG28 G91 Z0\nG90\nG0 X2\n", 3,
           ("G28", "line 5 moves after it")),
    Refuse("grbl feed hold in a program", "G21 F10\nG1 X1\n!\nG1 X2\n", 3, ("feed hold",)),
    # grbl system lines that move.
    Refuse("grbl jog", "G21\n$J=G91 X10 F100\n", 2, ("grbl jog", "$J=G91 X10 F100")),
    Refuse("$H after a move, then a move", "G21 F10\nG1 X1\n$H\nG1 X2\n", 3, ("$H (grbl homing)",)),
    # Numbers a double cannot hold (float() reads 400 digits as infinity: G and M raised OverflowError,
    # X reached the core as inf, F was clamped as if finite), and coordinates no machine travels.
    Refuse("G number of 400 digits", "G21 F10\nG1 X1\nG" + "9" * 400 + "\n", 3,
           ("G999999999999... (400 characters)", "beyond a double's range")),
    Refuse("M number of 400 digits", "G21 F10\nG1 X1\nM" + "9" * 400 + "\n", 3, ("M999999999999...",)),
    Refuse("G4 P of 400 digits", "G21 F10\nG1 X1\nG4 P" + "9" * 400 + "\n", 3, ("P999999999999...",)),
    Refuse("F of 400 digits", "G21\nG1 X1 F" + "9" * 400 + "\n", 2, ("F999999999999...",)),
    Refuse("X of 400 digits on a straight block", "G21 F10\nG1 X" + "1" * 400 + "\n", 2, ("X111111111111...",)),
    Refuse("X of 1e300 mm", "G21 F10\nG1 X1" + "0" * 300 + "\n", 2, ("beyond 1e+09 program units",)),
    Refuse("arc radius of 1e12 mm", "G21 F10\nG1 X1\nG2 X2 R1000000000000\n", 3, ("R1000000000000",)),
    Refuse("G91 coordinate of 2e9 inches", "G20 G91 F10\nG1 X2000000000\n", 2, ("X2000000000",)),
]


def _turning_polyline(n, step_mm, turn_rad):
    x = y = h = 0.0
    for i in range(n):
        h += turn_rad * (1 if i % 3 else -1)
        x, y = x + step_mm * math.cos(h), y + step_mm * math.sin(h)
        yield x, y


# 12 lines of 3 mm turning by 0.2 rad at each joint (one turn in three against the others), at F15000.
TURNING = "G21 G90\nG1 F15000\n" + "".join(f"X{x:.4f} Y{y:.4f}\n" for x, y in _turning_polyline(12, 3.0, 0.2)) + "M2\n"
