"""Random locus files for the property tests: CSV polylines and short G-code paths of lines and
I/J arcs, written into a folder. Shared by the coop and mintime property tests."""
import itertools
import math
from pathlib import Path

from hypothesis import strategies as st

_NAMES = itertools.count()


@st.composite
def csv_polyline(draw, folder: Path, coordinate, max_points: int, header: bool) -> str:
    """A CSV file of 2..max_points points drawn from ``coordinate`` (m); its path."""
    pts = draw(st.lists(st.tuples(coordinate, coordinate), min_size=2, max_size=max_points))
    path = folder / f"p{next(_NAMES)}.csv"
    path.write_text(("x,y\n" if header else "") + "".join(f"{x!r},{y!r}\n" for x, y in pts))
    return str(path)


@st.composite
def gcode_path(draw, folder: Path, coordinate, max_moves: int, offset_mm: float, turn_rad: float) -> str:
    """A G-code file (mm) of 1..max_moves G1 lines to points from ``coordinate`` (m) and G2/G3 arcs
    with centre offsets I, J within +-offset_mm, ending on their circle up to +-turn_rad away (a
    full circle when the end is the start); its path."""
    lines, x, y = ["G21 G90 G17", "G0 X0 Y0"], 0.0, 0.0
    for _ in range(draw(st.integers(1, max_moves))):
        if draw(st.booleans()):
            x, y = round(draw(coordinate) * 1e3, 3), round(draw(coordinate) * 1e3, 3)
            lines.append(f"G1 X{x:.3f} Y{y:.3f}")
        else:
            i, j = round(draw(st.floats(-offset_mm, offset_mm)), 3), round(draw(st.floats(-offset_mm, offset_mm)), 3)
            r = math.hypot(i, j)
            a = math.atan2(-j, -i) + draw(st.floats(-turn_rad, turn_rad))
            nx, ny = round(x + i + r * math.cos(a), 4), round(y + j + r * math.sin(a), 4)
            lines.append(f"{draw(st.sampled_from(['G2', 'G3']))} X{nx:.4f} Y{ny:.4f} I{i:.3f} J{j:.3f}")
            x, y = nx, ny
    path = folder / f"p{next(_NAMES)}.nc"
    path.write_text("\n".join(lines) + "\n")
    return str(path)
