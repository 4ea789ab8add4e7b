"""Numerical robustness: degenerate geometry (collinear points, tiny radii against a large amax,
nearly tangent fillets, very short segments), arms near full extension and near folding, and
mm-scale against metre-scale loci. Each case either plans and passes the independent checks of
servotraj.verify, or is refused with a ServotrajError that says why."""
import math

import numpy as np
import pytest

from servotraj import _core, belt
from servotraj.errors import InputError, ServotrajError
from servotraj.io import jsonable
from servotraj.loci import load_locus
from servotraj.verify import verify_plan


# ---- loci -----------------------------------------------------------------------------------

def _sound(locus):
    segs = locus.segments
    for a, b in zip(segs, segs[1:]):
        assert np.linalg.norm(a.end - b.start) <= 1e-12 * max(1.0, np.abs(a.end).max())
    for s in np.linspace(0, locus.length, 25):
        assert locus.distance_to(locus.position(s)) <= 1e-12 * max(1.0, locus.length)


def test_collinear_points_make_one_straight_line_even_with_a_fillet():
    loc = _core.make_polyline([[0, 0], [0.01, 0], [0.02, 0], [0.03, 0]], 0.005)
    assert loc.segment_count == 1 and loc.length == pytest.approx(0.03, rel=1e-15)
    assert loc.corners() == []


@pytest.mark.parametrize("deflection_rad", [1e-3, 1e-6, 1e-9])
def test_nearly_straight_corner_gets_a_nearly_tangent_fillet(deflection_rad):
    # The fillet's sweep equals the deflection; its tangent lengths r tan(d/2) are tiny.
    pts = [[0, 0], [0.05, 0], [0.05 + 0.05 * math.cos(deflection_rad), 0.05 * math.sin(deflection_rad)]]
    loc = _core.make_polyline(pts, 0.01)
    _sound(loc)
    sharp = _core.make_polyline(pts, 0.0)
    assert loc.length <= sharp.length
    assert sharp.length - loc.length == pytest.approx(0.01 * (2 * math.tan(deflection_rad / 2) - deflection_rad),
                                                      abs=1e-15)
    assert loc.corners() == []


def test_fillet_that_exactly_fits_and_one_that_does_not():
    fits = _core.make_polyline([[0, 0], [0.01, 0], [0.01, 0.01]], 0.01)  # consumes both legs
    assert fits.segment_count == 1 and fits.length == pytest.approx(math.pi / 2 * 0.01, rel=1e-12)
    with pytest.raises(InputError, match="does not fit"):
        _core.make_polyline([[0, 0], [0.01, 0], [0.01, 0.01]], 0.0101)


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_same_shape_at_mm_m_and_km_scale(scale):
    pts = np.array([[0, 0], [1, 0], [1, 1], [2, 1]]) * scale
    loc = _core.make_polyline(pts.tolist(), 0.2 * scale)
    _sound(loc)
    assert loc.length == pytest.approx(scale * (3 - 4 * 0.2 + 2 * (math.pi / 2) * 0.2), rel=1e-12)


def test_very_short_segment_and_tiny_arcs_in_gcode(tmp_path):
    p = tmp_path / "t.nc"
    # A 1 um line, then an arc of radius 1 um, then a 10 mm line.
    p.write_text("G21 G90\nG0 X0 Y0\nG1 X0.001 Y0\nG3 X0.002 Y0.001 I0 J0.001\nG1 X0.002 Y10\n")
    loc = load_locus(str(p))
    _sound(loc)
    assert loc.segment_count == 3
    assert loc.length == pytest.approx(1e-6 + math.pi / 2 * 1e-6 + (10 - 0.001) * 1e-3, rel=1e-9)


# ---- belt: small and large moves ------------------------------------------------------------

@pytest.mark.parametrize("distance, sample_time", [(1e-9, 125e-6), (1e-6, 125e-6), (1e3, 1e-3), (-1e3, 1e-3)])
def test_belt_moves_from_nanoradians_to_a_thousand_radians(distance, sample_time):
    s = belt.SCHEMA.load(overrides={"move": {"distance": distance},
                                    "simulation": {"sample_time": sample_time, "settle_window": 0.5}})
    run = belt.plan(s)
    report = verify_plan(run.columns(), jsonable(run.summary()))
    assert report.ok, report.text()
    assert run.columns()["r"][-1] == pytest.approx(distance, rel=1e-12)


def test_belt_huge_amax_and_tiny_jerk_plan_or_are_refused():
    s = belt.SCHEMA.load(overrides={"move": {"amax": 1e12}})
    run = belt.plan(s)  # a velocity step at sample 0: every sampled second difference is within amax
    assert verify_plan(run.columns(), jsonable(run.summary())).ok
    s = belt.SCHEMA.load(overrides={"move": {"jerk": 1e-12}})  # an S-curve of ~1.5e4 s
    with pytest.raises(InputError, match="more than 20000000"):
        belt.plan(s)


# ---- coop: geometry, reach, folding, units --------------------------------------------------

from servotraj import coop  # noqa: E402


def coop_outcome(tmp_path, csv=None, gcode=None, **tables):
    s = coop.SCHEMA.defaults()
    if csv is not None:
        (tmp_path / "l.csv").write_text(csv)
        s["cooperative"]["locus"] = str(tmp_path / "l.csv")
    if gcode is not None:
        (tmp_path / "l.nc").write_text(gcode)
        s["cooperative"]["locus"] = str(tmp_path / "l.nc")
    for table, values in tables.items():
        s[table].update(values)
    try:
        r = coop.plan(s)
    except ServotrajError as e:
        assert str(e) and "\n" not in str(e)
        return "refused", str(e)
    report = verify_plan(r.columns(), jsonable(r.summary()))
    return ("verified" if report.ok else "violates"), report.text()


def test_coop_collinear_polyline_plans(tmp_path):
    kind, text = coop_outcome(tmp_path, csv="0,0\n0.005,0\n0.01,0\n0.02,0\n")
    assert kind == "verified", text


def test_coop_very_short_segment_between_corners_plans(tmp_path):
    kind, text = coop_outcome(tmp_path, csv="0,0\n0.01,0\n0.01,1e-6\n0.02,1e-6\n")
    assert kind == "verified", text


def test_coop_tiny_arc_between_lines(tmp_path):
    # A 10 um radius corner arc at 0.035 m/s would need 122 m/s^2 centripetal: far beyond amax, so
    # the time law slows down there; the plan must still verify, or be refused with a reason.
    kind, text = coop_outcome(tmp_path, gcode="G21 G90\nG0 X0 Y0\nG1 X9.99 Y0\nG3 X10 Y0.01 I0 J0.01\nG1 X10 Y10\n")
    assert kind in ("verified", "refused"), text
    if kind == "refused":
        assert "cooperative" in text or "curvature" in text, text


@pytest.mark.parametrize("start, expected", [
    # 0.5 mm inside robot A's full reach of 0.50 m: the split moves A inwards, and the plan verifies.
    ([0.35320, 0.35320], "verified"),
    ([0.05, 0.0], "refused"),       # 1 cm outside robot A's folded reach |l2 - l3| = 0.04 m
    ([0.1747, 0.3253], "refused"),  # 5 mm inside robot B's full reach of 0.465 m
    ([0.46, 0.0], "refused"),       # 5 mm outside robot B's folded reach of 0.035 m
])
def test_coop_start_near_full_extension_or_folding(tmp_path, start, expected):
    # The S leaves the start by up to 2 cm: towards the workspace boundary or the singular band.
    kind, text = coop_outcome(tmp_path, cooperative={"start": start})
    assert kind == expected, text
    if kind == "refused":
        assert "outside the workspace" in text or "singularity" in text, text


def test_coop_near_full_extension_but_clear_of_it_plans(tmp_path):
    # 4 cm inside A's full reach: the S stays clear of the singular band, and the plan verifies.
    kind, text = coop_outcome(tmp_path, cooperative={"start": [0.32527, 0.32527]})
    assert kind == "verified", text


def test_coop_mm_scale_locus_plans(tmp_path):
    # An S of 1 mm radius (the thesis's is 1 cm), as G-code in mm.
    # Limits scaled with it (the same 3.5 rad/s and 8 rad/s^2 in the locus parameter, Table 3.1).
    kind, text = coop_outcome(tmp_path, gcode="G21 G90\nG0 X0 Y0\nG3 X-1 Y1 I0 J1\nG2 X-2 Y2 I-1 J0\n",
                              cooperative={"vmax": 0.0035, "amax": 0.008})
    assert kind == "verified", text


def test_coop_metre_scale_locus_is_refused_as_out_of_reach(tmp_path):
    kind, text = coop_outcome(tmp_path, csv="0,0\n1.0,0\n")
    assert kind == "refused" and "outside the workspace" in text, text
