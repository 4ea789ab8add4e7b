"""A table of bad inputs, each run through the CLI as a user would.

Every row must end with its exit code (2 bad input, 1 no solution), exactly one line on stderr that
names the problem (no traceback, no progress output), and no output: the --out folder does not
exist afterwards, or is unchanged when it existed before. ``servotraj verify`` rows that find a
violation exit 1 and say so on stdout instead (that is its report, not an error).

Rows for a command that is not registered on this branch are skipped (the planners land one by one).
"""
from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, Sequence, Union

import pytest

from servotraj.cli import COMMANDS

Content = Union[str, bytes, Callable[[bytes], Union[str, bytes]]]

GARBAGE = bytes(range(256)) * 4 + b"\xff\xfe\x00\x01" * 64


@dataclass
class Row:
    """One bad input: command line (``{name}`` is replaced by the path of file ``name``), the files
    to create first, the expected exit code and a fragment the one-line message must contain."""

    id: str
    args: Sequence[str]
    code: int
    fragment: str
    files: Dict[str, Content] = field(default_factory=dict)
    plan: str = ""  #: for verify rows: copy this good plan into {plan} first ("belt", "coop", ...)

    @property
    def command(self) -> str:
        return self.args[0]


def toml(text: str) -> Dict[str, Content]:
    return {"c.toml": text}


def edit_json(**changes) -> Callable[[bytes], str]:
    """A summary.json edit: keys (``limits__amax`` for nested ones) to new values; _DELETE removes."""
    def apply(old: bytes) -> str:
        data = json.loads(old)
        for dotted, value in changes.items():
            *path, last = dotted.split("__")
            node = data
            for p in path:
                node = node[p]
            if value is _DELETE:
                del node[last]
            else:
                node[last] = value
        return json.dumps(data)
    return apply


_DELETE = object()


def edit_csv_cell(row: int, col: int, value: str) -> Callable[[bytes], str]:
    """Replace one cell of trajectory.csv (row 0 is the header)."""
    def apply(old: bytes) -> str:
        lines = old.decode().splitlines()
        cells = lines[row].split(",")
        cells[col] = value
        lines[row] = ",".join(cells)
        return "\n".join(lines) + "\n"
    return apply


BELT = ["belt", "--no-plots"]
BELT_CFG = BELT + ["--config", "{c.toml}"]
COOP_CFG = ["coop", "--config", "{c.toml}"]
SWEEP_CFG = ["coop-sweep", "--config", "{c.toml}"]
#: The small sweep a good coop-sweep folder comes from: the default placement and one B cannot reach.
SWEEP_GRID = ["--base-x", "0.5:0.7:2", "--base-y", "0", "--jobs", "1", "--no-plots"]
MINTIME = ["mintime", "--no-plots"]
CORNER = "x,y\n0,0\n0.01,0\n0.01,0.01\n"  # two 1 cm legs at a right angle


def coop_locus(name: str, content: Content) -> Dict[str, Content]:
    return {name: content, "c.toml": f'[cooperative]\nlocus = "{{{name}}}"\n'}


ROWS = [
    # ---- belt: numbers ------------------------------------------------------------------
    Row("belt-vmax-nan", BELT + ["--vmax", "nan"], 2, "--vmax: must be finite"),
    Row("belt-amax-inf", BELT + ["--amax", "inf"], 2, "--amax: must be finite"),
    Row("belt-vmax-negative", BELT + ["--vmax", "-3"], 2, "--vmax: must be > 0"),
    Row("belt-sample-time-zero", BELT + ["--sample-time", "0"], 2, "--sample-time: must be > 0"),
    Row("belt-distance-huge", BELT + ["--distance", "1e308"], 2, "--distance: must be <= 1e+06"),
    Row("belt-start-huge", BELT_CFG, 2, "[move] start: must be <= 1e+06", toml("[move]\nstart = 1e300\n")),
    Row("belt-vmax-tiny", BELT + ["--vmax", "1e-300"], 2, "more than 2000000"),
    Row("belt-jerk-nan-toml", BELT_CFG, 2, "[move] jerk: must be finite", toml("[move]\njerk = nan\n")),
    Row("belt-sample-time-too-coarse", BELT + ["--sample-time", "2e-3"], 2, "too coarse"),
    Row("belt-stiff-belt-huge", BELT_CFG, 2, "too coarse for the model", toml("[model]\nKL = 1e300\n")),
    Row("belt-window-above-max", BELT_CFG, 2, "[simulation] settle_window: must be <= 100",
        toml("[simulation]\nsettle_window = 1e9\n")),
    # The window after the move is too short for the compensated input to come back to the target:
    # a bad value, named with a window that is enough (it used to surface as the plan failing its
    # own verification on |u[-1] - target|, exit 1).
    Row("belt-window-too-short", BELT_CFG, 2,
        "[simulation] settle_window: 1e-06 s is too short for the compensated command",
        toml("[simulation]\nsettle_window = 1e-6\n")),
    # ---- belt: types, keys, files ---------------------------------------------------------
    Row("belt-string-number", BELT_CFG, 2, "[move] distance: expected a number, got 'abc'",
        toml('[move]\ndistance = "abc"\n')),
    Row("belt-bool-number", BELT_CFG, 2, "[move] vmax: expected a number, got True", toml("[move]\nvmax = true\n")),
    Row("belt-list-number", BELT_CFG, 2, "[move] amax: expected a number", toml("[move]\namax = [1, 2]\n")),
    Row("belt-unknown-key", BELT_CFG, 2, "unknown key [move] speed", toml("[move]\nspeed = 3\n")),
    Row("belt-unknown-table", BELT_CFG, 2, "unknown table motor", toml("[motor]\nJ = 1\n")),
    Row("belt-table-as-key", BELT_CFG, 2, "unknown key move", toml("move = 3\n")),
    Row("belt-shaper-choice", BELT + ["--shaper", "zvdd"], 2, "--shaper: must be one of"),
    Row("belt-toml-garbage", BELT_CFG, 2, "malformed TOML", {"c.toml": GARBAGE}),
    Row("belt-toml-malformed", BELT_CFG, 2, "malformed TOML", toml("[move\nvmax = 3\n")),
    Row("belt-config-missing", BELT + ["--config", "{missing.toml}"], 2, "cannot read config"),
    Row("belt-config-is-folder", BELT + ["--config", "{folder}"], 2, "cannot read config", {"folder/x": "x"}),
    Row("belt-unknown-flag", BELT + ["--speed", "3"], 2, "unrecognized arguments: --speed"),
    # ---- verify ---------------------------------------------------------------------------
    Row("verify-no-folder", ["verify", "{nothing}"], 2, "not found"),
    Row("verify-empty-summary", ["verify", "{plan}"], 2, "summary.json: not valid JSON", {"plan/summary.json": ""},
        plan="belt"),
    Row("verify-garbage-summary", ["verify", "{plan}"], 2, "not valid JSON", {"plan/summary.json": GARBAGE},
        plan="belt"),
    Row("verify-summary-list", ["verify", "{plan}"], 2, "expected a JSON object", {"plan/summary.json": "[1, 2]"},
        plan="belt"),
    Row("verify-unknown-planner", ["verify", "{plan}"], 2, "planner must be one of",
        {"plan/summary.json": edit_json(planner="robot")}, plan="belt"),
    Row("verify-no-limits", ["verify", "{plan}"], 2, "'limits' must be a JSON object",
        {"plan/summary.json": edit_json(limits=_DELETE)}, plan="belt"),
    Row("verify-limit-string", ["verify", "{plan}"], 2, "limits.amax must be a finite number",
        {"plan/summary.json": edit_json(limits__amax="fast")}, plan="belt"),
    Row("verify-limit-zero", ["verify", "{plan}"], 2, "limits.sample_time must be > 0",
        {"plan/summary.json": edit_json(limits__sample_time=0)}, plan="belt"),
    Row("verify-limit-nan", ["verify", "{plan}"], 2, "limits.vmax must be a finite number",
        {"plan/summary.json": edit_json(limits__vmax=float("nan"))}, plan="belt"),
    Row("verify-empty-csv", ["verify", "{plan}"], 2, "not a servotraj trajectory", {"plan/trajectory.csv": ""},
        plan="belt"),
    Row("verify-garbage-csv", ["verify", "{plan}"], 2, "not a servotraj trajectory",
        {"plan/trajectory.csv": GARBAGE}, plan="belt"),
    Row("verify-header-only-csv", ["verify", "{plan}"], 2, "no data rows",
        {"plan/trajectory.csv": "t,r,u,theta_m,theta_l\n"}, plan="belt"),
    Row("verify-missing-column", ["verify", "{plan}"], 2, "no column 'u'", {"plan/trajectory.csv": "t,r\n0,0\n"},
        plan="belt"),
    # A tampered sample (one position moved by 1 rad) and a NaN sample must be found: exit 1.
    Row("verify-tampered-sample", ["verify", "{plan}"], 1, "FAIL max |second difference|/T^2 of r",
        {"plan/trajectory.csv": edit_csv_cell(400, 1, "1.0")}, plan="belt"),
    Row("verify-nan-sample", ["verify", "{plan}"], 1, "FAIL", {"plan/trajectory.csv": edit_csv_cell(3, 1, "nan")},
        plan="belt"),
    Row("verify-mintime-no-locus", ["verify", "{plan}"], 2, "no locus spec",
        {"plan/summary.json": edit_json(locus=_DELETE)}, plan="mintime"),
    Row("verify-mintime-tampered-sample", ["verify", "{plan}"], 1, "FAIL max |x''| of robot A",
        {"plan/trajectory.csv": edit_csv_cell(100, 1, "0.2")}, plan="mintime"),
    Row("verify-mintime-missing-column", ["verify", "{plan}"], 2, "no column 'xc'",
        {"plan/trajectory.csv": "t,xa,ya,xb,yb\n0,0,0,0,0\n"}, plan="mintime"),
    Row("verify-coop-tampered-joint", ["verify", "{plan}"], 1, "FAIL robot a max |alpha''|",
        {"plan/trajectory.csv": edit_csv_cell(200, 1, "0.5")}, plan="coop"),
    Row("verify-coop-limit-negative", ["verify", "{plan}"], 2, "limits.joint_accel_a must be > 0",
        {"plan/summary.json": edit_json(limits__joint_accel_a=-0.9)}, plan="coop"),
    # ---- coop: numbers, types, keys -------------------------------------------------------
    Row("coop-vmax-nan", COOP_CFG, 2, "[cooperative] vmax: must be finite", toml("[cooperative]\nvmax = nan\n")),
    Row("coop-amax-inf", COOP_CFG, 2, "[cooperative] amax: must be finite", toml("[cooperative]\namax = inf\n")),
    Row("coop-negative-link", COOP_CFG, 2, "[robot_a] links", toml("[robot_a]\nlinks = [0.27, -0.23]\n")),
    Row("coop-zero-limit", COOP_CFG, 2, "[robot_b] joint_accel_limit: must be > 0",
        toml("[robot_b]\njoint_accel_limit = 0\n")),
    Row("coop-grid-fraction", COOP_CFG, 2, "[search] grid: expected a whole number", toml("[search]\ngrid = 5.5\n")),
    Row("coop-node-budget-huge", COOP_CFG, 2, "[search] node_budget", toml("[search]\nnode_budget = 1e30\n")),
    Row("coop-mirrored-string", COOP_CFG, 2, "[robot_a] mirrored: expected true or false",
        toml('[robot_a]\nmirrored = "yes"\n')),
    Row("coop-elbow-choice", COOP_CFG, 2, "[robot_b] elbow: must be one of", toml('[robot_b]\nelbow = "up"\n')),
    Row("coop-start-one-number", COOP_CFG, 2, "[cooperative] start: expected 2 numbers",
        toml("[cooperative]\nstart = [0.25]\n")),
    Row("coop-locus-number", COOP_CFG, 2, "[cooperative] locus: expected a string", toml("[cooperative]\nlocus = 3\n")),
    Row("coop-unknown-key", COOP_CFG, 2, "unknown key [search] grd", toml("[search]\ngrd = 5\n")),
    Row("coop-toml-garbage", COOP_CFG, 2, "malformed TOML", {"c.toml": GARBAGE}),
    # ---- coop: times, reach, budgets ------------------------------------------------------
    Row("coop-sample-longer-than-segment", COOP_CFG, 2, "whole multiple",
        toml("[cooperative]\nsample_time = 0.2\n")),
    Row("coop-sample-time-tiny", COOP_CFG, 2, "[cooperative] sample_time 1e-300 s gives",
        toml("[cooperative]\nsample_time = 1e-300\n")),
    Row("coop-segment-time-huge", COOP_CFG, 2, "segment_time 1e+300 s must be a whole multiple",
        toml("[cooperative]\nsegment_time = 1e300\n")),
    Row("coop-start-out-of-reach", COOP_CFG, 2, "outside the workspace", toml("[cooperative]\nstart = [0.25, 0.9]\n")),
    Row("coop-start-singular", COOP_CFG, 2, "singularity", toml("[cooperative]\nstart = [0.26755, 0.40261]\n")),
    Row("coop-node-budget-too-small", COOP_CFG, 1, "node budget of 5 ran out", toml("[search]\nnode_budget = 5\n")),
    # Joint limits too small for any split: the tree is exhausted after many expansions, which used to
    # leave the search's progress counter as an extra line on a piped stderr. (At f = 0.12 the
    # acceleration bound now refuses before the search; 0.15 passes it and runs the tree empty.)
    Row("coop-limits-too-small", COOP_CFG, 1, "the state tree is exhausted",
        toml("[robot_a]\njoint_accel_limit = 0.15\n[robot_b]\njoint_accel_limit = 0.15\n")),
    Row("coop-limits-below-the-bound", COOP_CFG, 1, "no split exists: at knot 5",
        toml("[robot_a]\njoint_accel_limit = 0.12\n[robot_b]\njoint_accel_limit = 0.12\n")),
    # Segments of 0.2 s are too coarse for the quartic to stay within 0.2 mm of the objective:
    # the planner refuses the plan saying where, nothing is written.
    Row("coop-segment-time-too-coarse", COOP_CFG, 1, "more than the 0.2 mm tolerance",
        toml("[cooperative]\nsegment_time = 0.2\n")),
    # vmax 0.05 thrashes for about 3 s of CPU before its tree is empty (0.06 now empties it in ~0.4 s).
    Row("coop-time-budget-too-small", COOP_CFG, 1, "time budget of 0.3 s ran out; deepest level",
        toml("[cooperative]\nvmax = 0.05\n[search]\ntime_budget = 0.3\n")),
    Row("coop-time-budget-zero", COOP_CFG, 2, "[search] time_budget: must be > 0", toml("[search]\ntime_budget = 0\n")),
    Row("coop-vmax-tiny", COOP_CFG, 2, "samples over the 7.85398e+07 s trajectory",
        toml("[cooperative]\nvmax = 1e-9\n")),
    Row("coop-shorter-than-one-sample", COOP_CFG, 1, "cooperative search",
        toml("[cooperative]\nvmax = 1e9\namax = 1e9\n")),
    # ---- loci through coop ----------------------------------------------------------------
    Row("locus-csv-empty", COOP_CFG, 2, "empty CSV file", coop_locus("p.csv", "")),
    Row("locus-csv-garbage", COOP_CFG, 2, "not a text file (binary data)", coop_locus("p.csv", GARBAGE)),
    Row("locus-csv-nan", COOP_CFG, 2, "p.csv:2: coordinates must be finite", coop_locus("p.csv", "0,0\nnan,0.01\n")),
    Row("locus-csv-three-fields", COOP_CFG, 2, "p.csv:1: expected two numbers x,y, got 3 fields",
        coop_locus("p.csv", "0,0,0\n0.01,0,0\n")),
    Row("locus-csv-duplicates-only", COOP_CFG, 2, "at least two distinct points",
        coop_locus("p.csv", "0.01,0.01\n0.01,0.01\n0.01,0.01\n")),
    Row("locus-csv-huge", COOP_CFG, 2, "p.csv", coop_locus("p.csv", "0,0\n1e308,1e308\n-1e308,0\n")),
    Row("locus-missing-file", COOP_CFG, 2, "cannot read", {"c.toml": '[cooperative]\nlocus = "{nowhere.csv}"\n'}),
    Row("locus-gcode-empty", COOP_CFG, 2, "empty G-code file", coop_locus("p.gcode", "\n\n")),
    Row("locus-gcode-garbage", COOP_CFG, 2, "p.gcode", coop_locus("p.gcode", GARBAGE.replace(b"\x00", b""))),
    Row("locus-gcode-zero-length-only", COOP_CFG, 2, "no XY contour",
        coop_locus("p.gcode", "G21 G90\nG0 X0 Y0\nG1 X0 Y0\n")),
    Row("locus-gcode-full-circle-by-r", COOP_CFG, 2, "p.gcode:3: a full circle cannot be given by R",
        coop_locus("p.gcode", "G21 G90\nG0 X0 Y0\nG2 X0 Y0 R5\n")),
    Row("locus-gcode-exponent", COOP_CFG, 2, "exponent notation", coop_locus("p.gcode", "G21\nG1 X1e1 Y0\n")),
    Row("locus-gcode-radii-disagree", COOP_CFG, 2, "arc start and end radii disagree",
        coop_locus("p.gcode", "G21 G90\nG0 X0 Y0\nG2 X10 Y0 I3 J0\n")),
]


ROWS += [
    # ---- mintime -------------------------------------------------------------------------
    Row("mintime-amax-nan", MINTIME + ["--amax", "nan"], 2, "--amax: must be finite"),
    Row("mintime-amax-zero", MINTIME + ["--amax", "0"], 2, "--amax: must be > 0"),
    Row("mintime-sample-time-negative", MINTIME + ["--sample-time", "-0.002"], 2, "--sample-time: must be > 0"),
    Row("program-contribution-min-above-a-half", ["program", "{p.nc}", "--no-plots", "--contribution-min", "0.6"], 2,
        "--contribution-min: must be <= 0.5, got 0.6", {"p.nc": "G21 G90\nG1 X10 F600\nM2\n"}),
    Row("program-contribution-max-below-a-half", ["program", "{p.nc}", "--no-plots", "--contribution-max", "0.4"], 2,
        "--contribution-max: must be >= 0.5, got 0.4", {"p.nc": "G21 G90\nG1 X10 F600\nM2\n"}),
    Row("mintime-robots-three", MINTIME + ["--robots", "3"], 2, "--robots: must be one of"),
    Row("mintime-chord-tolerance-negative", MINTIME + ["--chord-tolerance", "-0.000001"], 2,
        "--chord-tolerance: must be >= 0"),
    Row("mintime-chord-tolerance-nan", MINTIME + ["--chord-tolerance", "nan"], 2, "--chord-tolerance: must be finite"),
    Row("mintime-variant-choice", MINTIME + ["--variant", "fast"], 2, "--variant: must be one of"),
    Row("mintime-unknown-locus", MINTIME + ["--locus", "spiral"], 2, "unknown locus 'spiral'"),
    Row("mintime-fillet-does-not-fit", MINTIME + ["--locus", "{p.csv}", "--fillet", "0.05"], 2, "does not fit",
        {"p.csv": CORNER}),
    Row("mintime-fillet-negative", MINTIME + ["--locus", "{p.csv}", "--fillet", "-0.001"], 2, "--fillet: must be >= 0",
        {"p.csv": CORNER}),
    # Regression: a 1e-12 m fillet was refused as "arc radius must be > 0: centre ... is the start point".
    Row("mintime-fillet-below-resolution", MINTIME + ["--locus", "{p.csv}", "--fillet", "1e-12"], 2,
        "fillet radius 1e-12 m is at or below the locus's resolution", {"p.csv": CORNER}),
    Row("mintime-fillet-on-builtin", MINTIME + ["--locus", "s", "--fillet", "0.001"], 2,
        "applies to CSV polylines only"),
    Row("mintime-fillet-on-gcode", MINTIME + ["--locus", "{p.gcode}", "--fillet", "0.001"], 2,
        "applies to CSV polylines only", {"p.gcode": "G21 G90\nG0 X0 Y0\nG1 X10 Y0\n"}),
    Row("mintime-start-wrong-type", ["mintime", "--config", "{c.toml}"], 2, "start_a: expected a list of numbers",
        toml("start_a = 0.15\n")),
    Row("mintime-unknown-key", ["mintime", "--config", "{c.toml}"], 2, "unknown key radius", toml("radius = 0.01\n")),
    Row("mintime-csv-garbage", MINTIME + ["--locus", "{p.csv}"], 2, "binary data", {"p.csv": GARBAGE}),
    Row("mintime-gcode-empty", MINTIME + ["--locus", "{p.gcode}"], 2, "empty G-code file", {"p.gcode": ""}),
    # ---- robust: valid programs whose samples are unaffordable, numbers a double cannot hold ----------
    Row("program-feed-of-1e-9-mm-per-min", ["program", "{p.nc}", "--no-plots"], 2,
        "p.nc:2: the program (2.87e+13 of them", {"p.nc": "G21 G90\nG1 X1 F0.000000001\nM30\n"}),
    Row("mintime-gcode-dwell-of-ten-days", MINTIME + ["--locus", "{p.nc}"], 2, "p.nc:3: the program (4.32e+08 of them",
        {"p.nc": "G21 G90\nG1 X10 F100\nG4 P864000\nG1 X0\nM30\n"}),
    # Regression (review): one block's G64 P10000 was taken as every block's reach, and the slow one
    # was excused (3 s, 700 MB, then exit 1).
    Row("program-slow-feed-beside-a-block-of-large-tolerance", ["program", "{p.nc}", "--no-plots"], 2,
        "p.nc:2: the program (2.87e+13 of them",
        {"p.nc": "G21 G90\nG1 X1 F0.000000001\nG0 X5\nG64 P10000\nG1 X6 F100\nM30\n"}),
    Row("program-one-move-beyond-the-step-budget", ["program", "{p.nc}", "--no-plots"], 2,
        "p.nc:2: the contour of lines 2-2 needs at least 2.5e+07 samples", {"p.nc": "G21 G90\nG1 X1000 F1.2\nM30\n"}),
    # Regression (cleanup, 2026-12-16): a slow move was counted at its fast neighbours' cap, so it was
    # not refused up front; the planner ran for a minute and exited 1 (budget exhausted).
    Row("program-slow-move-between-fast-moves", ["program", "{p.nc}", "--no-plots"], 2,
        "p.nc:3: the program (2.97e+13 of them",
        {"p.nc": "G21 G90\nG1 X10 F100000\nG1 X1000 F0.000001\nG1 X1010 F100000\nM30\n"}),
    Row("program-slow-move-between-fast-moves-beyond-the-step-budget", ["program", "{p.nc}", "--no-plots"], 2,
        "p.nc:3: the contour of lines 2-4 needs at least 2.47e+07 samples",
        {"p.nc": "G21 G90\nG1 X10 F100000\nG1 X1000 F1.2\nG1 X1010 F100000\nM30\n"}),
    Row("program-full-circles-at-f-0.002", ["program", "{p.nc}", "--no-plots"], 2,
        "p.nc:2: the program (8.8e+07 of them", {"p.nc": "G21 F0.002\nG2 X0 Y0 I0.5 J0 P3\n"}),
    Row("program-x-of-400-digits", ["program", "{p.nc}", "--no-plots"], 2, "p.nc:2: X999999999999... (400 characters)",
        {"p.nc": "G21 F100\nG1 X" + "9" * 400 + "\n"}),
    Row("program-g-of-400-digits", ["program", "{p.nc}", "--no-plots"], 2, "p.nc:3: G999999999999... (400 characters)",
        {"p.nc": "G21 F100\nG1 X1\nG" + "9" * 400 + "\n"}),
    Row("mintime-gcode-dwell-of-400-digits", MINTIME + ["--locus", "{p.nc}"], 2, "beyond a double's range",
        {"p.nc": "G21 F100\nG1 X1\nG4 P" + "9" * 400 + "\n"}),
    Row("program-x-of-1e300-mm", ["program", "{p.nc}", "--no-plots"], 2, "p.nc:2: X100000000000... (301 characters)",
        {"p.nc": "G21 F100\nG1 X1" + "0" * 300 + "\n"}),
    Row("mintime-budget-too-small", MINTIME + ["--budget", "300"], 1, "step budget of 300 path evaluations exhausted"),
    Row("mintime-time-budget-too-small", ["mintime", "--config", "{c.toml}", "--time-budget", "0.3"], 1,
        "time budget of 0.3 s ran out", toml("locus = 'v'\namax = 0.2\nsample_time = 0.004\nvariant = 'thesis'\n"
                                               "contribution_min = 0.1\ncontribution_max = 0.9\nplots = false\n")),
    Row("mintime-time-budget-nan", MINTIME + ["--time-budget", "nan"], 2, "--time-budget: must be finite"),
    # ---- issue 15: units, strict numbers, budgets before planning, export, verify's limits ----------
    Row("mintime-csv-in-mm-at-default-units", MINTIME + ["--locus", "{p.csv}"], 2, "use --units mm",
        {"p.csv": "x,y\n0,0\n60,0\n60,40\n0,40\n0,0\n"}),
    Row("mintime-units-choice", MINTIME + ["--units", "cm"], 2, "--units: must be one of m, mm, in"),
    Row("mintime-csv-first-point-letter-o", MINTIME + ["--locus", "{p.csv}"], 2, "p.csv:1: expected two numbers",
        {"p.csv": "O.1,0\n0.05,0\n0.05,0.03\n"}),
    Row("mintime-csv-first-point-hex", MINTIME + ["--locus", "{p.csv}"], 2, "p.csv:1: expected two numbers",
        {"p.csv": "0x10,0\n0.05,0\n0.05,0.03\n"}),
    Row("mintime-amax-underscore", MINTIME + ["--amax", "1_0"], 2, "--amax: expected a number, got '1_0'"),
    Row("mintime-amax-full-width", MINTIME + ["--amax", "\uff11"], 2, "--amax: expected a number"),
    Row("mintime-robots-fraction", MINTIME + ["--robots", "2.7"], 2, "--robots: expected a whole number"),
    Row("mintime-robots-fraction-toml", ["mintime", "--config", "{c.toml}"], 2, "robots: expected a whole number",
        toml("robots = 2.7\n")),
    Row("mintime-chord-tolerance-1e-15", MINTIME + ["--chord-tolerance", "1e-15"], 2, "more than 2000000"),
    Row("belt-sample-time-1e-7", BELT + ["--sample-time", "1e-7"], 2, "more than 2000000"),
    Row("belt-string-for-jm", BELT_CFG, 2, "[model] JM: expected a number, got '5e-5', a string",
        toml('[model]\nJM = "5e-5"\n')),
    Row("coop-units-choice", ["coop", "--units", "ft"], 2, "--units: must be one of m, mm, in"),
    Row("coop-fillet-string", COOP_CFG, 2, "[cooperative] fillet: expected a number",
        toml('[cooperative]\nfillet = "0.001"\n')),
    Row("coop-vmax-flag-negative", ["coop", "--vmax", "-1"], 2, "--vmax: must be >= 0"),
    Row("export-no-plan", ["export", "{nothing}"], 2, "not found"),
    Row("export-format-choice", ["export", "{plan}", "--format", "gif"], 2, "--format: must be one of csv, pvt, pulses",
        plan="mintime"),
    Row("export-linear-without-lead", ["export", "{plan}", "--format", "pulses"], 2, "lead_m (--lead-m)",
        plan="mintime"),
    Row("export-pulley-on-mintime", ["export", "{plan}", "--pulley-radius", "0.02"], 2,
        "pulley_radius: applies to belt plans", plan="mintime"),
    Row("export-period-negative", ["export", "{plan}", "--period", "-0.001"], 2, "--period: must be > 0",
        plan="belt"),
    Row("export-tampered-plan", ["export", "{plan}"], 1, "fails `servotraj verify`",
        {"plan/trajectory.csv": edit_csv_cell(100, 1, "0.2")}, plan="mintime"),
    Row("verify-machine-missing", ["verify", "{plan}", "--config", "{missing.toml}"], 2, "cannot read config",
        plan="belt"),
    Row("verify-limit-raised-alone", ["verify", "{plan}"], 1, "FAIL summary's limits agree with its inputs (amax)",
        {"plan/summary.json": edit_json(limits__amax=2.0)}, plan="mintime"),
    # ---- coop-sweep: grid, keys, ranges, executor ---------------------------------------------
    Row("coop-sweep-grid-count-zero", ["coop-sweep", "--base-y", "-0.1:0.1:0"], 2, "--base-y: the count N of LO:HI:N"),
    Row("coop-sweep-grid-count-fraction", SWEEP_CFG, 2, "[sweep] base_x: the count N",
        toml("[sweep]\nbase_x = [0.4, 0.6, 2.5]\n")),
    Row("coop-sweep-grid-too-many-cells", ["coop-sweep", "--base-x", "0.3:0.7:200", "--base-y", "-0.1:0.1:200"], 2,
        "40000 cells, more than the 10000"),
    Row("coop-sweep-grid-count-huge", ["coop-sweep", "--base-x", "0.3:0.7:100000"], 2, "from 1 to 200"),
    Row("coop-sweep-unknown-key", SWEEP_CFG, 2, "unknown key [sweep] base_z", toml("[sweep]\nbase_z = 0.1\n")),
    Row("coop-sweep-unknown-table", SWEEP_CFG, 2, "unknown table search", toml("[search]\ngrid = 5\n")),
    Row("coop-sweep-range-reversed", ["coop-sweep", "--base-x", "0.6:0.4:5"], 2, "--base-x: HI 0.4 is below LO 0.6"),
    Row("coop-sweep-range-nan", ["coop-sweep", "--base-x", "nan:0.6:3"], 2, "'nan' is not a finite number"),
    Row("coop-sweep-range-word", SWEEP_CFG, 2, "[sweep] start_y: 'up' is not a number",
        toml('[sweep]\nstart_y = "up"\n')),
    Row("coop-sweep-range-two-parts", ["coop-sweep", "--start-x", "0.2:0.3"], 2, "expected LO:HI:N"),
    Row("coop-sweep-executor-jobs-zero", ["coop-sweep", "--jobs", "0"], 2, "--jobs: must be > 0"),
    Row("coop-sweep-executor-jobs-huge", SWEEP_CFG, 2, "[sweep] jobs", toml("[sweep]\njobs = 100000\n")),
    Row("coop-sweep-executor-jobs-word", SWEEP_CFG, 2, "[sweep] jobs: expected a number, got 'all'",
        toml('[sweep]\njobs = "all"\n')),
    Row("coop-sweep-vmax-negative", SWEEP_CFG, 2, "[cooperative] vmax", toml("[cooperative]\nvmax = -0.01\n")),
    Row("coop-sweep-locus-missing", SWEEP_CFG, 2, "nowhere.csv",
        {"c.toml": '[cooperative]\nlocus = "{nowhere.csv}"\n'}),
    # ---- verify on a coop-sweep folder ----------------------------------------------------------
    Row("verify-sweep-speedup-tampered", ["verify", "{plan}"], 1, "FAIL rows whose speedup_vs_best_single",
        {"plan/sweep.csv": edit_csv_cell(1, 9, "9.5")}, plan="coop-sweep"),
    Row("verify-sweep-count-tampered", ["verify", "{plan}"], 1, "FAIL summary's counts vs the rows (pair_faster)",
        {"plan/summary.json": edit_json(pair_faster=2)}, plan="coop-sweep"),
    Row("verify-sweep-no-plan", ["verify", "{plan}"], 2, "no cell of the sweep has a pair plan: nothing to verify",
        {"plan/sweep.csv": edit_csv_cell(1, 5, "")}, plan="coop-sweep"),
    Row("verify-sweep-cell-not-a-number", ["verify", "{plan}"], 2, "sweep.csv:2: pair_s 'fast' is not a number",
        {"plan/sweep.csv": edit_csv_cell(1, 5, "fast")}, plan="coop-sweep"),
    Row("verify-sweep-with-machine", ["verify", "{plan}", "--config", "{c.toml}"], 2, "leave out --config",
        toml("[robot_a]\njoint_accel_limit = 0.3\n"), plan="coop-sweep"),
    Row("verify-sweep-csv-other-columns", ["verify", "{plan}"], 2, "sweep.csv:1: expected the columns index,",
        {"plan/sweep.csv": "index,pair_s\n0,1.1\n"}, plan="coop-sweep"),
    Row("verify-sweep-csv-short-row", ["verify", "{plan}"], 2, "sweep.csv:3: 3 fields, expected 12",
        {"plan/sweep.csv": lambda old: old.decode().splitlines()[0] + "\n" + old.decode().splitlines()[1]
         + "\n1,0.7,0\n"}, plan="coop-sweep"),
]


def _materialise(row: Row, tmp: Path, good_plans: Callable[[str], Path]) -> list:
    if row.plan:
        shutil.copytree(good_plans(row.plan), tmp / "plan")
    names = {}
    for name in row.files:
        names[name] = tmp / name
    for name, content in row.files.items():
        path = tmp / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if callable(content):
            content = content(path.read_bytes())
        if isinstance(content, str):
            # {other} inside a file (a config naming a locus) is the path of that file.
            for other in list(row.files) + ["nowhere.csv"]:
                content = content.replace("{" + other + "}", str(tmp / other))
            path.write_text(content)
        else:
            path.write_bytes(content)
    args = []
    for a in row.args:
        if a.startswith("{") and a.endswith("}"):
            a = str(tmp / a[1:-1])
        args.append(a)
    return args


@pytest.fixture(scope="module")
def good_plans(tmp_path_factory):
    """Good plans to tamper with, written once per module."""
    from conftest import run_cli

    made: Dict[str, Path] = {}

    def get(planner: str) -> Path:
        if planner not in made:
            out = tmp_path_factory.mktemp("good") / planner
            extra = ["--no-plots"] if planner in ("belt", "mintime") else SWEEP_GRID if planner == "coop-sweep" else []
            r = run_cli(planner, *extra, "--quiet", "--out", out)
            assert r.returncode == 0, r.stderr
            made[planner] = out
        return made[planner]

    return get


@pytest.mark.parametrize("row", ROWS, ids=[r.id for r in ROWS])
def test_bad_input(row, cli, tmp_path, good_plans):
    for needed in (row.command, row.plan or row.command):
        assert needed.replace("-", "_") in COMMANDS, f"the table names a command servotraj does not have: {needed}"
    index = ROWS.index(row)
    args = _materialise(row, tmp_path, good_plans)
    out = tmp_path / "out"
    planning = row.command != "verify"
    if planning:
        if index % 2:  # every other row: an existing --out folder must come through unchanged
            out.mkdir()
            (out / "keep.txt").write_text("from before\n")
        args += ["--out", str(out)]
    before = sorted(p.name for p in tmp_path.iterdir())
    r = cli(*args, timeout=120)
    assert "Traceback" not in r.stderr, r.stderr
    assert r.returncode == row.code, (r.returncode, r.stderr, r.stdout[-2000:])
    if row.command == "verify" and row.code == 1:
        assert r.stderr == ""
        assert "VIOLATES ITS LIMITS" in r.stdout and row.fragment in r.stdout, r.stdout
    else:
        lines = r.stderr.splitlines()
        assert len(lines) == 1, r.stderr
        assert lines[0].startswith(f"servotraj {row.command}: error: ") or lines[0].startswith("servotraj: error: ")
        assert row.fragment in lines[0], lines[0]
        assert r.stdout == ""
    if planning:
        if index % 2:
            assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
            assert (out / "keep.txt").read_text() == "from before\n"
        else:
            assert not out.exists()
    # No staging folder (.out.partial-*) or anything else left behind.
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_table_is_large_enough():
    assert len(ROWS) >= 30
    assert {r.command for r in ROWS} >= {"belt", "coop", "mintime", "verify"}
