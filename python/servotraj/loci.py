"""Loci from names and files: the built-in S and V, CSV polylines and a G-code subset.

:func:`load_locus` is what every planner calls with the user's ``--locus`` value. Files are
checked line by line; every complaint names the file and line.

G-code subset: G0/G1/G2/G3 in the XY plane (G17), arcs by I/J centre offsets or by R, G20/G21
(inch/mm, mm by default), G90/G91 (absolute/incremental, absolute by default) and G90.1/G91.1 for
arc centres (incremental by default). The first continuous XY contour is taken: it starts at the
first feed move (G1/G2/G3) that moves in XY and ends at the next rapid (G0) XY move or at the end
of the program. Line numbers (N), feeds (F), spindle, coolant and tool words (S, T, M...), Z moves,
``%`` lines and comments in parentheses or after ``;`` are accepted and do not shape the contour.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from . import _core
from .errors import InputError

__all__ = ["load_locus", "read_csv_points", "read_gcode", "BUILTIN_LOCI", "GCODE_SUFFIXES", "locus_spec"]

#: Built-in loci by name, each with its defaults (docs/assumptions.md, Tables 3.1, 4.1, 4.2).
BUILTIN_LOCI = {
    "s": "the thesis's S locus (4.3), radius 1 cm",
    "v": "a V: 5 cm straight legs, 0.5 cm fillet, pi/3 between the legs",
    "circle": "a full circle of radius 2 cm",
    "rectangle": "a 10 cm x 5 cm rectangle with 1 cm corner radii",
}
#: File endings read as G-code.
GCODE_SUFFIXES = (".gcode", ".nc", ".ngc", ".tap", ".cnc")

_MM = 1e-3
_INCH = 25.4e-3


def load_locus(spec: str, fillet_m: float = 0.0, radius_m: Optional[float] = None) -> "_core.Locus":
    """Resolve ``spec`` (s, v, circle, rectangle, a .csv file or a G-code file) to a Locus.

    ``fillet_m`` rounds the corners of a CSV polyline; ``radius_m`` overrides the S locus radius.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise InputError(f"locus: expected s, v, circle, rectangle or a file, got {spec!r}")
    if not (math.isfinite(fillet_m) and fillet_m >= 0):
        raise InputError(f"fillet: must be finite and >= 0, got {fillet_m!r}")
    name = spec.strip().lower()
    if name in BUILTIN_LOCI:
        if fillet_m > 0:
            raise InputError(f"fillet: applies to CSV polylines only, not to the built-in locus {name}")
        if name == "s":
            return _core.make_s_locus(0.01 if radius_m is None else radius_m)
        if name == "v":
            return _core.make_v_locus()
        if name == "circle":
            return _core.make_circle([0.0, 0.0], 0.02)
        return _core.make_rounded_rectangle(0.10, 0.05, 0.01)
    path = Path(spec)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        points = read_csv_points(path)
        try:
            locus = _core.make_polyline(points.tolist(), fillet_m)
        except InputError as e:
            raise InputError(f"{path}: {e}") from None
    elif suffix in GCODE_SUFFIXES:
        if fillet_m > 0:
            raise InputError(f"fillet: applies to CSV polylines only, not to the G-code file {path}")
        locus = read_gcode(path)
    else:
        known = ", ".join(BUILTIN_LOCI)
        raise InputError(f"locus: unknown locus {spec!r}: expected {known}, a .csv file or a G-code file "
                         f"({', '.join(GCODE_SUFFIXES)})")
    try:
        locus.validate()
    except InputError as e:
        raise InputError(f"{spec}: {e}") from None
    return locus


def locus_spec(spec: str, fillet_m: float = 0.0) -> Dict[str, object]:
    """What a summary.json records so that the same locus can be rebuilt by :func:`load_locus`."""
    name = spec.strip().lower()
    source = name if name in BUILTIN_LOCI else str(Path(spec).resolve())
    return {"locus": source, "fillet_m": float(fillet_m)}


def _read_text(path: Path, what: str) -> List[str]:
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise InputError(f"{path}: cannot read {what}: {e.strerror or e}") from None
    if b"\x00" in raw:
        raise InputError(f"{path}: not a text file (binary data)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        try:
            text = raw.decode("latin-1")
        except UnicodeDecodeError:  # pragma: no cover - latin-1 decodes any bytes
            raise InputError(f"{path}: not a text file") from None
    if not text.strip():
        raise InputError(f"{path}: empty {what}")
    return text.splitlines()


def read_csv_points(path: Path | str) -> np.ndarray:
    """Read x,y points in metres, one per line (comma, semicolon or blank separated).

    A first line that is not numeric is a header; ``#`` starts a comment.
    """
    path = Path(path)
    points: List[Tuple[float, float]] = []
    for number, line in enumerate(_read_text(path, "CSV file"), start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        fields = [f for f in re.split(r"[,;\s]+", text) if f]
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if not points and number == _first_content_line(path):
                continue  # header
            raise InputError(f"{path}:{number}: expected two numbers x,y, got {line.strip()!r}") from None
        if len(values) != 2:
            raise InputError(f"{path}:{number}: expected two numbers x,y, got {len(values)} fields")
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{path}:{number}: coordinates must be finite, got {line.strip()!r}")
        points.append((values[0], values[1]))
    if len(points) < 2:
        raise InputError(f"{path}: a polyline needs at least two points, found {len(points)}")
    return np.asarray(points, dtype=float)


def _first_content_line(path: Path) -> int:
    for number, line in enumerate(_read_text(path, "CSV file"), start=1):
        if line.split("#", 1)[0].strip():
            return number
    return 0


# ---- G-code ---------------------------------------------------------------------------------

_WORD = re.compile(r"([A-Za-z])\s*([-+]?(?:\d+\.?\d*|\.\d+))")
# G-code numbers have no exponent: "X1e2" would otherwise read as X1 followed by a word E2.
_EXPONENT = re.compile(r"(?:\d|\.)[eE]\s*[-+]?\d")
_CANNED = {73, 74, 76, 81, 82, 83, 84, 85, 86, 87, 88, 89}
# G codes accepted as having no effect on the XY contour shape.
_NEUTRAL_G = {4, 40, 43, 49, 54, 55, 56, 57, 58, 59, 61, 64, 80, 93, 94, 95, 98, 99}


@dataclass
class _State:
    motion: Optional[int] = None
    absolute: bool = True
    arc_absolute: bool = False
    unit: float = _MM
    x: float = 0.0
    y: float = 0.0


def _strip_comments(line: str) -> str:
    out, depth = [], 0
    for ch in line:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth = max(0, depth - 1)
        elif ch == ";" and depth == 0:
            break
        elif depth == 0:
            out.append(ch)
    return "".join(out).strip()


def read_gcode(path: Path | str) -> "_core.Locus":
    """Read the first continuous XY contour of a G-code file into a Locus (m)."""
    path = Path(path)
    state = _State()
    locus: Optional[_core.Locus] = None
    done = False
    for number, raw_line in enumerate(_read_text(path, "G-code file"), start=1):
        if done:
            break
        line = _strip_comments(raw_line)
        if not line or line.startswith("%"):
            continue
        where = f"{path}:{number}"
        if _EXPONENT.search(line):
            raise InputError(f"{where}: numbers in exponent notation are not G-code (write X100, not X1e2): "
                             f"{raw_line.strip()!r}")
        rest = _WORD.sub("", line).strip()
        if rest:
            raise InputError(f"{where}: cannot read {rest!r} in {raw_line.strip()!r}")
        words: Dict[str, List[float]] = {}
        for letter, value in _WORD.findall(line):
            words.setdefault(letter.upper(), []).append(float(value))
        for letter, values in words.items():
            if letter != "G" and letter != "M" and len(values) > 1:
                raise InputError(f"{where}: word {letter} given twice")
        for g in words.get("G", []):
            code = round(g, 1)
            if code in (0, 1, 2, 3):
                state.motion = int(code)
            elif code == 17:
                pass
            elif code in (18, 19):
                raise InputError(f"{where}: G{int(code)} selects another plane; only the XY plane (G17) is supported")
            elif code == 20:
                state.unit = _INCH
            elif code == 21:
                state.unit = _MM
            elif code == 90:
                state.absolute = True
            elif code == 91:
                state.absolute = False
            elif code == 90.1:
                state.arc_absolute = True
            elif code == 91.1:
                state.arc_absolute = False
            elif code in (5, 5.1, 5.2, 5.3):
                raise InputError(f"{where}: G{g:g} (spline motion) is not supported; use G1, G2 or G3")
            elif int(code) == code and int(code) in _CANNED:
                raise InputError(f"{where}: G{int(code)} (canned cycle) is not supported")
            elif int(code) == code and int(code) in _NEUTRAL_G:
                pass
            else:
                raise InputError(f"{where}: unsupported G-code G{g:g}")
        has_xy = "X" in words or "Y" in words
        if not has_xy:
            continue
        if state.motion is None:
            raise InputError(f"{where}: coordinates without a motion mode (G0, G1, G2 or G3)")
        unit = state.unit
        start = (state.x, state.y)
        if state.absolute:
            x = words["X"][0] * unit if "X" in words else state.x
            y = words["Y"][0] * unit if "Y" in words else state.y
        else:
            x = state.x + words.get("X", [0.0])[0] * unit
            y = state.y + words.get("Y", [0.0])[0] * unit
        if state.motion == 0:
            if locus is not None and locus.segment_count > 0:
                done = True  # a rapid ends the first contour
            else:
                locus = None
            state.x, state.y = x, y
            continue
        if locus is None:
            locus = _core.Locus(list(start))
        # _arc_center's complaints name the line already; the core's are prefixed below.
        center = _arc_center(where, words, state, start, (x, y)) if state.motion != 1 else None
        try:
            if center is None:
                locus.line_to([x, y])
            else:
                tol = max(2e-6, 1e-3 * math.hypot(start[0] - center[0], start[1] - center[1]))
                locus.arc_to([x, y], list(center), state.motion == 3, tol)
        except InputError as e:
            raise InputError(f"{where}: {e}") from None
        state.x, state.y = x, y
    if locus is None or locus.segment_count == 0:
        raise InputError(f"{path}: no XY contour (no G1, G2 or G3 move in the XY plane)")
    return locus


def _arc_center(where: str, words: Dict[str, List[float]], state: _State, start: Tuple[float, float],
                end: Tuple[float, float]) -> Tuple[float, float]:
    unit = state.unit
    if "R" in words:
        if "I" in words or "J" in words:
            raise InputError(f"{where}: give an arc either by R or by I/J, not both")
        r = words["R"][0] * unit
        dx, dy = end[0] - start[0], end[1] - start[1]
        d = math.hypot(dx, dy)
        if d < 1e-12:
            raise InputError(f"{where}: a full circle cannot be given by R; use I/J")
        if abs(r) < d / 2 * (1 - 1e-9):
            raise InputError(f"{where}: arc radius R{words['R'][0]:g} is shorter than half the chord")
        h = math.sqrt(max(r * r - d * d / 4, 0.0))
        # Positive R takes the short arc: centre right of the chord for G2, left for G3.
        side = (1.0 if state.motion == 3 else -1.0) * (1.0 if r > 0 else -1.0)
        mx, my = (start[0] + end[0]) / 2, (start[1] + end[1]) / 2
        return (mx - side * h * dy / d, my + side * h * dx / d)
    if "I" not in words and "J" not in words:
        raise InputError(f"{where}: G{state.motion} arc needs I/J or R")
    i = words.get("I", [0.0])[0] * unit
    j = words.get("J", [0.0])[0] * unit
    if state.arc_absolute:
        return (i if "I" in words else start[0], j if "J" in words else start[1])
    return (start[0] + i, start[1] + j)
