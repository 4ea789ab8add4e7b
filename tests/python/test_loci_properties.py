"""Property tests of the locus library: random polylines and G-code either build a sound locus
or are refused with InputError; never another exception."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from servotraj import _core
from servotraj.errors import InputError
from servotraj.loci import read_gcode

coords = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False, allow_infinity=False)
points = st.lists(st.tuples(coords, coords), min_size=0, max_size=8)
fillets = st.one_of(st.just(0.0), st.floats(min_value=1e-4, max_value=0.3))


@settings(max_examples=300, deadline=None)
@given(points, fillets)
def test_polyline_is_sound_or_refused(pts, fillet):
    try:
        loc = _core.make_polyline([list(p) for p in pts], fillet)
    except InputError:
        return
    sharp = _core.make_polyline([list(p) for p in pts], 0.0)
    assert loc.length <= sharp.length * (1 + 1e-12) + 1e-15
    segs = loc.segments
    for a, b in zip(segs, segs[1:]):
        assert np.linalg.norm(a.end - b.start) < 1e-12
        if fillet > 0:
            assert np.linalg.norm(a.tangent(a.length_m) - b.tangent(0.0)) < 1e-9
    if fillet > 0:
        assert loc.corners() == []
    # Every sampled point lies on the path.
    for s in np.linspace(0, loc.length, 11):
        assert loc.distance_to(loc.position(s)) < 1e-12


@st.composite
def gcode_programs(draw):
    """A random contour of G1/G2/G3 moves, written in mm, with its expected length in m, the
    farthest its points get from the start (m) and the length of its lines below 1 um (m)."""
    x = y = 0.0
    lines = ["G21 G90 G17", "G0 X0 Y0"]
    length = reach = absorbed = 0.0
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["G1", "G2", "G3"]))
        if kind == "G1":
            nx, ny = draw(coords) * 100, draw(coords) * 100
            nx, ny = round(nx, 4), round(ny, 4)
            step = math.hypot(nx - x, ny - y) * 1e-3
            length += step
            if step < 1e-6:
                absorbed += step
            lines.append(f"G1 X{nx:.4f} Y{ny:.4f} F500")
            x, y = nx, ny
            reach = max(reach, math.hypot(x, y) * 1e-3)
        else:
            r = draw(st.floats(1.0, 50.0))
            a0 = draw(st.floats(0, 2 * math.pi))
            sweep = draw(st.floats(0.1, 2 * math.pi - 0.1))
            cx, cy = x - r * math.cos(a0), y - r * math.sin(a0)
            a1 = a0 + (sweep if kind == "G3" else -sweep)
            nx, ny = cx + r * math.cos(a1), cy + r * math.sin(a1)
            lines.append(f"{kind} X{nx:.9f} Y{ny:.9f} I{cx - x:.9f} J{cy - y:.9f}")
            length += r * sweep * 1e-3
            x, y = nx, ny
            reach = max(reach, 2.0 * r * 1e-3 * min(1.0, sweep))  # an arc of r >= 1 mm always goes somewhere
    lines.append("M30")
    return "\n".join(lines) + "\n", length, reach, absorbed


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(gcode_programs())
# Found by hypothesis: a 0.1 um move after a 1 mm line back to the start. The Locus absorbs it by
# moving the line's end, so the length may differ by up to the absorbed move's own length.
@example(("G21 G90 G17\nG0 X0 Y0\nG2 X-0.459697694 Y-0.841470985 I-1.000000000 J0.000000000\n"
          "G1 X0.0000 Y0.0000 F500\nG1 X0.0000 Y0.0000 F500\nG1 X0.0000 Y0.0001 F500\nM30\n",
          0.001958951077208406, 0.002, 1e-7))
def test_gcode_contours_have_the_written_length(tmp_path, program):
    text, length, reach, absorbed = program
    f = tmp_path / "p.nc"
    f.write_text(text)
    # Motion that stays within kMinPiece_m (1 um) of the start makes no segment (hypothesis found
    # G1 X0.0000 Y0.0001); between one and two of them the reader may keep or drop it.
    if reach < 1e-6:
        with pytest.raises(InputError, match="no XY contour"):
            read_gcode(f)
        return
    if reach < 2e-6:
        return
    loc = read_gcode(f)
    # A line below 1 um is absorbed into its neighbour (kMinPiece_m), which moves that one's end.
    assert math.isclose(loc.length, length, rel_tol=1e-6, abs_tol=1e-9 + absorbed)
