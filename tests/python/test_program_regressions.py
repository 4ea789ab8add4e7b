"""Programs that the program property tests (test_properties_program.py) found failing, shrunk to
a few lines: each plans, passes the independent servotraj.verify and covers its program."""
import math

import numpy as np
import pytest

from gcode_corpus import TURNING
from servotraj import program
from servotraj.gcode import read_program
from servotraj.io import jsonable
from servotraj.verify import verify_plan


def plan_and_verify(tmp_path, text, tables=None, **overrides):
    path = tmp_path / "part.ngc"
    path.write_text(text)
    p = program.plan(program.SCHEMA.load(overrides={"": {"program": str(path), **overrides}, **(tables or {})}))
    summary = jsonable(p.summary())
    report = verify_plan(p.columns(), summary)
    assert report.ok, report.text()
    c = np.column_stack([p.columns()["xc"], p.columns()["yc"]])
    end = read_program(path).moves[-1].end[:2]
    assert np.allclose(c[-1], end, atol=1e-12, rtol=0)
    return p, summary


def test_arcs_after_an_absorbed_tiny_move_start_where_programmed(tmp_path):
    # A 0.7 um move, radial to the arcs after it, was absorbed and each arc then started at the
    # committed end about its programmed centre: every arc of the chain missed its programmed path
    # by the 0.7 um (verify: 6.99e-07 m beyond a corner tolerance of 0 under G61).
    p, _ = plan_and_verify(tmp_path, """G21 G90 G61
G1 X10 Y0 F600
G1 X10 Y0.0007
G3 X19.9993 Y10 I0 J9.9993
G3 X10 Y19.9993 I-9.9993 J0
G3 X0.0007 Y10 I0 J-9.9993
G1 X0.0007 Y0
M2
""", robots=1)
    # The samples of the second and third arcs lie on their programmed circle (r = 9.9993 mm about (10, 10)).
    cols = p.columns()
    on = np.isin(cols["line"], [5, 6])
    radial = np.abs(np.hypot(cols["xc"][on] - 0.010, cols["yc"][on] - 0.010) - 0.0099993)
    assert on.sum() > 100 and radial.max() <= 1e-9


def test_a_contour_that_starts_with_a_run_of_merged_tiny_moves_verifies(tmp_path):
    # Four moves of 1.5-1.9 um at the start of a blended contour merge into the next line, whose tag
    # the merged line carries: verify looked for a longer move before the run (there is none) and
    # counted the run's 7 um as programmed length before the first sample's line.
    _, summary = plan_and_verify(tmp_path, """G21 G90 G64 P0.001
G1 F1200
G91
G1 X0.0018 Y0
X0.0017 Y0.0001
X0.0015 Y-0.0001
X0.0019 Y0
G90
G1 X10 Y0
Y5
M2
""", robots=2)
    assert summary["limits"]["corner_blending"]


@pytest.mark.parametrize("robots", [1, 2])
def test_a_contour_that_moves_less_than_a_micrometre_is_planned(tmp_path, robots):
    # Two moves of 0.73 and 0.57 um between a plunge and a retract: the Locus holds no piece below
    # 1 um, so the block had no Locus ("locus has zero length"). Now each move is planned on its
    # own, rest to rest, at the sampled clock's least time.
    p, summary = plan_and_verify(tmp_path, """G21 G90
G0 X5 Y5
G1 Z-1 F300
G1 X5.0007 Y5.0002 F600
G1 X5.0003 Y5.0006
G0 Z5
G0 X0 Y0
M2
""", robots=robots)
    block = next(b for b in p.blocks if b.kind == "contour")
    assert block.first_line == 4 and block.last_line == 5
    assert block.limit_s <= block.duration_s
    lines = p.columns()["line"].astype(int)
    assert {4, 5} <= set(lines.tolist())
    assert summary["duration_s"] >= summary["limit_s"]



def test_a_full_circle_of_0_1_um_radius_is_planned_by_points_on_it(tmp_path):
    # A full circle of 0.63 um: no Locus piece, so the block runs straight between points on the circle.
    p, _ = plan_and_verify(tmp_path, "G21 G90\nG0 X5 Y5\nG1 Z-1 F300\nG2 I0.0001 J0 F600\nG0 Z5\nM2\n", robots=2)
    cols = p.columns()
    on = cols["line"] == 4
    radial = np.hypot(cols["xc"][on] - 0.0050001, cols["yc"][on] - 0.005)
    assert on.sum() > 10 and radial.max() <= 1e-7 + 1e-12


def test_a_block_below_a_micrometre_keeps_the_jerk_limit(tmp_path):
    # Regression: a block that moves less than a Locus piece was planned from amax alone, and verify
    # found its third difference twice the jerk limit (200 against 100 m/s^3).
    p, summary = plan_and_verify(tmp_path, "G21 G90\nG1 Z-1 F300\nG1 X0.0008 F600\nG0 Z5\nM2\n", robots=1,
                                 jerk=100.0)
    assert summary["duration_s"] >= summary["limit_s"]


def test_the_certificate_of_a_block_below_a_micrometre_forces_no_stop_at_its_points(tmp_path):
    # Regression: the certificate of a 0.63 um circle (planned by 251 points on it, each rest to rest)
    # counted a stop at every point, so it equalled the plan (gap 0) though no plan must stop there.
    p, _ = plan_and_verify(tmp_path, "G21 G90\nG0 X5 Y5\nG1 Z-1 F300\nG2 I0.0001 J0 F600\nG0 Z5\nM2\n", robots=2)
    circle = [b for b in p.blocks if b.first_line == 4]
    assert circle and circle[0].limit_s < 0.1 * circle[0].duration_s


@pytest.mark.parametrize("d,h,v,j", [(1e-6, 4e-6, 1e-4, 1e-7), (7e-7, 1e-6, 2e-7, 3e-8), (3e-7, 1e-8, 1.0, 1.0),
                                     (5e-7, 2e-6, 1e-3, 1e-9)])
def test_jerk_limited_steps_to_rest_keep_every_bound(d, h, v, j):
    steps = program._steps_to_rest(d, h, v, j)
    held = np.concatenate([[0.0, 0.0], steps, [0.0, 0.0]])  # at rest before and after
    assert abs(steps.sum() - d) <= 1e-12 * d
    assert steps.max() <= v * (1 + 1e-12)
    assert np.abs(np.diff(held)).max() <= h * (1 + 1e-12)
    assert np.abs(np.diff(held, 2)).max() <= j * (1 + 1e-12)


def test_a_circle_after_two_absorbed_moves_verifies(tmp_path):
    # Moves of 0.88 and 1.33 um: the second ends 0.55 um from the start, so both were absorbed and
    # the circle starts at the committed end, 69 nm radially off its programmed circle. Verify took
    # only moves below 1 um for absorbable, and so allowed no folding drift next to the 1.33 um move.
    plan_and_verify(tmp_path, "G21 G90 G61\nG1 X0.0006384 Y-0.000623 F900\nX0.0000686 Y0.0005459\n"
                              "G3 I-10 J0 F18000\nM2\n", robots=2, sample_time=0.001)


def test_a_step_across_many_short_collinear_moves_verifies(tmp_path):
    # 200 moves of 1.9 um on one line at 50 mm/s: a 4 ms step passes about a hundred of them. Verify
    # measured its midpoint against the moves of its two samples' lines only (88 um away).
    text = "G21 G90 G61\nG1 X1 Y0 F3000\nG91\n" + "G1 X0.0019\n" * 200 + "G90\nG1 X5\nM2\n"
    plan_and_verify(tmp_path, text, robots=2, sample_time=0.004)



def test_a_5um_arc_of_3_5_rad_after_an_exact_stop_plans(tmp_path):
    # The time-optimal solver stalled inside the last arc (r = 5 um, 3.5 rad, 17.5 um): its grid
    # gave the arc four intervals of 0.87 rad each, whose bounds are read at their starts only, and
    # the forward pass braked below rest within one ("time-optimal solver stalled at s = 0.009161 m").
    plan_and_verify(tmp_path, "%\nG21\nG90\nG17\nG94\nG1 F300.0\nG91\nG2 X-0.0009194 Y-0.0016829 I-0.002 J0\n"
                              "G1 X-1.8313296 Y-0.5921064\nG1 X2.5843031 Y0.6900753\nG1 X-3.7437278 Y-2.5797603\n"
                              "G2 X-0.0096823 Y0.0017539 I-0.005 J0\nF60.0\nG90\nM0\nM2\n%",
                    robots=1, corner_tolerance=0.0, amax=0.5, vmax=0.05, sample_time=0.001)

def test_a_tiny_circle_after_a_blend_under_unequal_axis_limits_plans(tmp_path):
    # The same stall on a 4 um near-full circle after a blend, with unequal axis limits
    # (amax [0.3, 1.0]): "time-optimal solver stalled at s = 0.048051 m".
    plan_and_verify(tmp_path, "G20 G90 G17\nG0 X-0.05 Y0.63\nG1 F590.5511811\nG3 X-0.0589445 Y-0.6267327 R0.6299215\n"
                              "G3 X-0.0589525 Y-0.6267337 I-0.0000239 J0.0001598\nM2\n",
                    robots=1, corner_tolerance=1e-5, sample_time=0.001,
                    tables={"robot_a": {"amax": [0.3, 1.0], "vmax": [0.5, 0.5]}})


# 52 nearly collinear G91 moves of 0.3 um to 0.9 mm (turns of 1e-5 rad and less), as the property
# test drew them; with a corner tolerance of 1 um each blend runs up to half into the next move.
NEARLY_COLLINEAR = (
    "X0.3265935 Y-0.0000001",
    "X0.0159152 Y0.0000001",
    "X0.7371296 Y0.0000091",
    "X0.0007376 Y0",
    "X0.4387954 Y0.0000056",
    "X0.0003386 Y0",
    "X0.0677791 Y0.0000008",
    "X0.6553692 Y0.0000017",
    "X0.7122854 Y0.0000064",
    "X0.3237182 Y0.000006",
    "X0.6845226 Y0.000016",
    "X0.9187584 Y0.0000175",
    "X0.121569 Y0.0000028",
    "X0.0006181 Y0",
    "X0.1286382 Y0.0000034",
    "X0.9074229 Y0.0000332",
    "X0.4998249 Y0.0000195",
    "X0.0004304 Y0",
    "X0.7665782 Y0.0000333",
    "X0.0004758 Y0",
    "X0.4257059 Y0.0000199",
    "X0.7385088 Y0.0000379",
    "X0.5471211 Y0.0000259",
    "X0.7291515 Y0.0000409",
    "X0.5319777 Y0.0000345",
    "X0.1734419 Y0.0000118",
    "X0.5036642 Y0.0000346",
    "X0.3087664 Y0.0000204",
    "X0.7085061 Y0.0000433",
    "X0.3580865 Y0.0000225",
    "X0.604463 Y0.0000348",
    "X0.4125472 Y0.0000199",
    "X0.0170395 Y0.0000009",
    "X0.0004347 Y0",
    "X0.167866 Y0.0000068",
    "X0.0008397 Y0",
    "X0.7909713 Y0.0000446",
    "X0.0005478 Y0",
    "X0.674624 Y0.000036",
    "X0.0771493 Y0.0000043",
    "X0.0006233 Y0",
    "X0.636704 Y0.0000329",
    "X0.844879 Y0.0000391",
    "X0.7143094 Y0.0000332",
    "X0.492212 Y0.0000213",
    "X0.1997329 Y0.0000081",
    "X0.000916 Y0",
    "X0.5872327 Y0.0000311",
    "X0.0005749 Y0",
    "X0.4898642 Y0.0000223",
    "X0.7980454 Y0.0000334",
    "X0.6063645 Y0.0000298",
)


def test_a_blend_that_reaches_half_into_the_next_move_is_not_a_skipped_line(tmp_path):
    # A blend arc carries the line it leaves and reaches up to half into the next move: a sample
    # under line 39 lay 0.17 mm into line 40 (0.41 mm), the next sample was under line 41, and
    # verify counted line 40 as skipped (0.17 mm beyond the 0.24 mm step).
    text = "%\nG21\nG90\nG17\nG94\nG4 P0\nG1 F15000.0\nG91\n" + "".join(f"G1 {m}\n" for m in NEARLY_COLLINEAR)
    plan_and_verify(tmp_path, text + "G90\nM0\nM2\n%", robots=1, corner_tolerance=1e-6, amax=1.0, vmax=0.2,
                    sample_time=0.002)


def _blocks_at_or_above_their_certificate(p, summary):
    assert all(b.duration_s >= b.limit_s - 1e-9 for b in p.blocks), [(b.kind, b.duration_s, b.limit_s)
                                                                     for b in p.blocks]
    assert summary["duration_s"] >= summary["limit_s"] - 1e-9


# The sampled certificate's side (mintime.cpp, sampled_piece_time): strict, so that a fix shows as XPASS.
_CERT_ONE_STEP_OVER = pytest.mark.xfail(
    strict=True, reason="with blend radii bounded both ways (the corner within the tolerance of the blend, "
    "0.12% smaller here) the certificate counts one step more than the plan takes: 0.594 s against 0.593 s "
    "and 0.430 s against 0.429 s (before: 0.592997 and 0.428975, 3 us under the plan)")


@pytest.mark.parametrize("text", [
    # Found by the property tests: 0.593 s planned against a certificate of 0.594 s. The blend arcs
    # bind (0.045 m/s) and the plan accelerates out of them along the lines: the step across an
    # arc's end sees only part of its curvature and every step after it keeps that half-step lead.
    pytest.param("G21 G90\nG1 X10 Y0 F3000\nX20 Y1\nG1 F7000\nX30 Y0\nM2\n", marks=_CERT_ONE_STEP_OVER),
    # The same at one feed (0.429 s against 0.430 s): not the change of F.
    pytest.param("G21 G90\nG1 X10 Y0 F7000\nX20 Y1\nX30 Y0\nM2\n", marks=_CERT_ONE_STEP_OVER),
    # A rise of F between two collinear lines (0.438 s against 0.439 s while verify held the step
    # across it to the larger cap of its two samples, half a step before the continuous profile's rise).
    "G21 G90\nG1 X10 Y0 F3000\nG1 X20 Y0 F7000\nX21 Y1\nM2\n",
])
def test_the_certificate_of_a_blended_contour_is_a_lower_bound(tmp_path, text):
    p, summary = plan_and_verify(tmp_path, text, robots=1, corner_tolerance=1e-5, sample_time=0.001)
    _blocks_at_or_above_their_certificate(p, summary)


@pytest.mark.parametrize("sample_time", [0.001, 0.002])
def test_tight_blends_plan_at_or_above_their_certificate(tmp_path, sample_time):
    # 0.2 mm blend arcs between the 12 lines, each braked into and accelerated out of: the plan was
    # 0.15% below the certificate (1.013 s against 1.0145 s at T = 1 ms), the lead above at every arc.
    p, summary = plan_and_verify(tmp_path, TURNING, robots=1, corner_tolerance=1e-6, amax=1.0, vmax=0.2,
                                 sample_time=sample_time)
    _blocks_at_or_above_their_certificate(p, summary)
    assert summary["duration_s"] <= summary["limit_s"] * 1.02


def test_tight_blends_at_a_long_period_cross_each_blend_arc_in_steps_the_chord_allows(tmp_path):
    # At T = 8 ms every step across a 40 um blend arc (r = 0.2 mm, 0.2 rad) was held to
    # sqrt(2 r tol) = 63 um by the chord tolerance of 10 um (1.144 s against a certificate of 0.928 s),
    # though a path that turns by 0.2 rad in all stays within (L / 2) tan(0.1) of a chord of length L:
    # 0.2 mm steps keep the tolerance. Now the curvature speed limit sets them (about 0.1 mm).
    p, summary = plan_and_verify(tmp_path, TURNING, robots=1, corner_tolerance=1e-6, amax=1.0, vmax=0.2,
                                 sample_time=0.008)
    cols = p.columns()
    xy = np.column_stack([cols["xc"], cols["yc"]])
    steps = np.hypot(*np.diff(xy, axis=0).T)
    inside = (np.hypot(*(xy[:-1] - xy[0]).T) > 5e-4) & (np.hypot(*(xy[:-1] - xy[-1]).T) > 5e-4)
    assert steps[inside].min() >= 1.5 * math.sqrt(2 * 2e-4 * summary["limits"]["chord_tolerance_m"])
    assert summary["duration_s"] <= 1.06
    _blocks_at_or_above_their_certificate(p, summary)


# The planner's side (mintime_improved.cpp / locus_window.cpp): strict, so that a fix shows as XPASS.
@pytest.mark.xfail(strict=True, reason="at T = 8 ms a step of 0.1 mm or more crosses a whole 40 um blend arc, "
                   "and the sampled box allows about 0.3 mm there (0.2 rad turn: 2 sin(0.1) d <= h), but the planner "
                   "holds such steps to the arc's continuous curvature speed limit (speed_cap) and its braking guide: "
                   "1.024 s (1.144 s before the chord cap by turning) against a sampled certificate of 0.928 s; "
                   "without speed_cap 0.984 s on the bare blended locus, the guide's continuous limit being 1.015 s")
def test_tight_blends_at_a_long_period_plan_within_the_goal_of_their_certificate(tmp_path):
    _, summary = plan_and_verify(tmp_path, TURNING, robots=1, corner_tolerance=1e-6, amax=1.0, vmax=0.2,
                                 sample_time=0.008)
    assert summary["limit_s"] <= summary["duration_s"] <= summary["limit_s"] * 1.005 + 0.008


def test_a_raster_with_10um_steps_blended_within_0_1mm_labels_every_pass(tmp_path):
    # Each 10 um step-over (a rounding below blend.cpp's 10 um) merged into its pass, which then turned
    # back by pi - 2 mrad into the next: the fillet, bounded only by its distance from the two lines
    # (5 um), cut away half of both 10 mm passes and the samples stepped from line 45 to 49 over the
    # pass of line 47. The corner's distance from the blend is bounded too: every pass is traced.
    text = "%\nG21\nG90\nG17\nG94\nG4 P0\nG1 F300.0\nG91\n" + "X10.0\nY0.01\nX-10.0\nY0.01\n" * 10 + "X10.0\nY0.01\n"
    p, _ = plan_and_verify(tmp_path, text + "G90\nM0\nM2\n%", robots=2, corner_tolerance=1e-4, amax=3.0,
                           vmax=0.05, sample_time=0.004)
    cols = p.columns()
    for line in range(9, 9 + 4 * 10 + 1, 2):  # the passes (X moves)
        xs = cols["xc"][cols["line"] == line]
        assert xs.size and xs.min() <= 1e-4 and xs.max() >= 0.01 - 1e-4, line


def _distance_to_polyline(point, xy):
    """Least distance (m) from ``point`` to the polyline through the rows of ``xy``."""
    a, d = xy[:-1], np.diff(xy, axis=0)
    u = np.clip(np.einsum("ij,ij->i", point - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    return float(np.min(np.hypot(*(a + u[:, None] * d - point).T)))


def test_a_zigzag_raster_at_a_0_1mm_pitch_passes_within_the_tolerance_of_every_corner(tmp_path):
    # 10 mm lines turning back by pi - 20 mrad: each fillet, bounded only by its distance from the lines
    # (49.5 um), took half of both lines, and the 110 mm raster planned in 0.416 s with verify's consent.
    text = "G21 G90\nG1 F3000\n" + "".join(f"X{10 if k % 2 else 0} Y{0.1 * k:.1f}\n" for k in range(1, 12)) + "M2\n"
    p, summary = plan_and_verify(tmp_path, text, robots=2, corner_tolerance=1e-4, amax=3.0, vmax=0.05,
                                 sample_time=0.004)
    # Every step with a 1 um reversal arc within its search range was held to that arc's limit
    # (sqrt(h r) = 9.8 um): 12 such steps about each corner, 2.772 s against a certificate of 2.184 s.
    # Only steps that reach the arc are held now (2.272 s).
    _blocks_at_or_above_their_certificate(p, summary)
    assert summary["duration_s"] <= summary["limit_s"] * 1.05
    cols = p.columns()
    xy = np.column_stack([cols["xc"], cols["yc"]])
    chord = summary["limits"]["chord_tolerance_m"] or 0.0
    for k in range(1, 11):
        corner = np.array([0.01 if k % 2 else 0.0, 1e-4 * k])
        assert _distance_to_polyline(corner, xy) <= 1e-4 + chord, k
    # verify checks it too: the samples within 0.5 mm of the first corner held 0.5 mm short of it,
    # still on the passes (within 10 um of them), leave the corner 0.5 mm from the steps.
    cols = {k: v.copy() for k, v in cols.items()}
    near = np.hypot(cols["xc"] - 0.01, cols["yc"] - 1e-4) < 5e-4
    shift = np.minimum(0.0095 - cols["xc"][near], 0.0)
    for c in ("xa", "xc"):
        cols[c][near] += shift
    bad = [c.name for c in verify_plan(cols, summary).failures()]
    assert any("programmed corner distance" in b for b in bad), bad
    assert not any("distance from its programmed move" in b for b in bad), bad


def test_two_arcs_of_a_few_micrometres_are_crossed_in_the_steps_their_window_allows(tmp_path):
    # Found by bench/program_gaps.py: arcs of r = 5.6 and 4.3 um (a helix), blended, at F = 50 mm/s
    # and T = 4 ms. Every step with the tiny arcs within its search range was held to their
    # curvature limit: 7 periods (0.028 s) against a certificate of 0.012 s; now 4 (0.016 s).
    p, summary = plan_and_verify(tmp_path, "%\nG90\nG17\nG94\nG64\nG1 F3000.0\n"
                                           "G3 X-0.0008001 Y-0.0041064 I-0.005459 J-0.0010675\n"
                                           "G2 X-0.0030709 Y-0.0007222 Z-0.05 I0.001962 J0.0037704\nM2\n%\n",
                                 robots=2, corner_tolerance=1e-4, amax=1.0, vmax=0.5, sample_time=0.004)
    _blocks_at_or_above_their_certificate(p, summary)
    contour = next(b for b in p.blocks if b.kind == "contour")
    assert contour.duration_s <= 0.020 + 1e-9


OUT_AND_BACK = """G21 G90 G64 P0.01
G1 F9000
G0 X0 Y0
G1 X3.0500 Y0
G1 X3.1197 Y0.0061
G1 X3.1867 Y0.0266
G1 X3.1877 Y0.0233
G1 X3.1867 Y0.0266
G1 X3.5112 Y0.1577
M2
"""


def test_a_blend_past_an_absorbed_3um_out_and_back_verifies(tmp_path):
    # pcb2gcode's isolation passes hold 3-5 um out-and-back moves (G64 P0.0004 in): both were absorbed,
    # the blend from the 70 um line 6 into line 9 passes the corner at the back move's end within
    # 1 um, but in the step that arrives at line 6's first sample, and verify looked for that corner
    # only from line 6's first sample on (0.65 um beyond the tolerance here, 3.2 um on the board).
    p, summary = plan_and_verify(tmp_path, OUT_AND_BACK, robots=2)
    xy = np.column_stack([p.columns()["xc"], p.columns()["yc"]])
    chord = summary["limits"]["chord_tolerance_m"] or 0.0
    for m in read_program(tmp_path / "part.ngc").moves:
        assert _distance_to_polyline(np.asarray(m.end[:2]), xy) <= 1e-5 + chord, m.line


def test_the_corner_check_takes_the_step_into_a_lines_first_sample():
    # A sample carries the move under way: the step into line 5's first sample (x = 1.10 mm, past its
    # end) runs the rest of line 5, through the corner at x = 1.06 mm that the absorbed out-and-back
    # (lines 6, 7) returns to. The check of line 7's end measured only from line 5's first sample on
    # (40 um); a step that cuts that corner is still measured.
    from servotraj.verify import program as vprog

    class Move:
        def __init__(self, line, start, end):
            self.line, self.start, self.end = line, (*start, 0.0), (*end, 0.0)
            self.center, self.rapid, self.corner_tolerance_m = None, False, None

    pts = [(0.0, 0.0), (1e-3, 0.0), (1.06e-3, 0.0), (1.06e-3, 3e-6), (1.06e-3, 0.0), (2e-3, 0.0)]
    geo = vprog._Geometry([Move(4 + k, pts[k], pts[k + 1]) for k in range(5)], 0.0, False)
    line = np.array([4, 4, 4, 5, 8, 8])
    xc = np.array([0.0, 0.5e-3, 0.98e-3, 1.10e-3, 1.5e-3, 2e-3])
    yc = np.zeros(6)
    assert vprog._corner_reach(geo, xc, yc, line) == pytest.approx(3e-6, abs=1e-12)  # line 6's tip
    yc[3] = 30e-6  # the step from x = 0.98 mm to line 5's first sample cuts the corner by 19.4 um
    assert vprog._corner_reach(geo, xc, yc, line) == pytest.approx(0.08e-3 * 30e-6 / math.hypot(0.12e-3, 30e-6),
                                                                   rel=1e-9)


def test_a_long_program_s_sample_times_are_checked_to_their_own_rounding(tmp_path):
    # A 13 h pcb2gcode board outline failed verify: t = k T near 47 075 s is rounded to 7e-12 s, and
    # the period check allowed only 1e-9 T = 2e-12 s.
    p, summary = plan_and_verify(tmp_path, "G21 G90\nG1 X10 Y0 F3000\nX10 Y5\nM2\n", robots=1)
    cols = {k: np.array(v, dtype=float, copy=True) for k, v in p.columns().items()}
    T = summary["limits"]["sample_time_s"]
    cols["t"] = (np.arange(cols["t"].size) + round(47_075.0 / T)) * T
    summary = dict(summary, duration_s=float(cols["t"][-1] - cols["t"][0]))
    assert not [c.name for c in verify_plan(cols, summary).failures()]
    cols["t"][5] += 1e-9  # a real deviation is still found
    assert any("sample period" in c.name for c in verify_plan(cols, summary).failures())


def _zigzag_at_one_feed(lines, f_mm_min, seed=3):
    rng = np.random.default_rng(seed)
    x = y = 0.0
    out = ["G21 G90 G61"]
    for k in range(lines):
        d = rng.uniform(0.1, 0.4)
        x, y = (x + d, y) if k % 2 == 0 else (x, y + d * (1 if k % 4 == 1 else -1))
        out.append(f"G1 X{x:.4f} Y{y:.4f} F{f_mm_min:g}")
    return "\n".join(out + ["M2", ""])


def test_a_polyline_at_one_low_feed_is_certified_at_its_length_over_f(tmp_path):
    # sampled_line_time let the first and last step of every line be min(h, axes' cap) long even
    # where the neighbouring line has the same F, so lines shorter than 2 (h - F T) cost nothing: 51
    # lines at F = 1 mm/s, T = 4 ms planned 10.28 s against a certificate of 1.2 s (length / F 9.92 s).
    # Only the contour's own ends (whose neighbours lie outside its locus) keep that allowance.
    T, amax, f = 0.004, 3.0, 1e-3
    p, summary = plan_and_verify(tmp_path, _zigzag_at_one_feed(51, 60), sample_time=T, amax=amax, robots=2)
    length = summary["program"]["feed_length_m"]
    h = math.sqrt(2) * 2 * amax * T * T  # the largest step from rest along any direction, two robots
    allowance = 2 * (h - f * T) / f
    assert p.limit_s >= length / f - allowance
    assert p.limit_s <= p.duration_s


def test_a_step_across_a_short_slow_move_is_held_to_its_feed(tmp_path):
    # LinuxCNC's feed-tracking test: a 25 um move at F10 between moves at F1000 (here mm/min, 20 um at
    # F6 between F600). Verify held a step to the larger cap of its two samples' lines, so a plan that
    # crossed the slow move at 10 mm/s passed, and the sampled certificate, a lower bound for what
    # verify accepts, left the slow move out (a 32% gap on the LinuxCNC file). The tool runs at the
    # step's speed along the whole step: a step is held to the least F of the moves it touches.
    fast, slow = tmp_path / "fast.ngc", tmp_path / "slow.ngc"
    fast.write_text("G21 G90 G64 P0.01\nG1 X10 F600\nG1 X10.02 F600\nG1 X20 F600\nM2\n")
    slow.write_text("G21 G90 G64 P0.01\nG1 X10 F600\nG1 X10.02 F6\nG1 X20 F600\nM2\n")
    p = program.plan(program.SCHEMA.load(overrides={"": {"program": str(fast)}}))
    cols = p.columns()
    assert verify_plan(cols, jsonable(p.summary())).ok
    ps = program.plan(program.SCHEMA.load(overrides={"": {"program": str(slow)}}))
    assert verify_plan(ps.columns(), jsonable(ps.summary())).ok
    # The slow program planned honours F6 along the 20 um: it takes at least 20 um / (0.1 mm/s).
    assert ps.duration_s >= p.duration_s + 0.02e-3 / 0.1e-3 - 0.02e-3 / 10e-3
    # The fast plan checked against the slow program: its steps into, across and out of the 20 um run at 10 mm/s.
    summary = jsonable(p.summary())
    summary["program"]["source"] = str(slow)
    summary["program"]["sha256"] = ""
    failures = [c.name for c in verify_plan(cols, summary).failures()]
    assert any("feed cap" in name for name in failures), failures


def test_a_feed_bound_piece_between_exact_stops_is_certified_within_its_feed_steps(tmp_path):
    # A line and a tangent arc at F60 between exact stops: feed_bracket's sampled certificate let the
    # first and the last step of the piece be h = |amax| T^2 long (11 um) instead of F T (2 um),
    # as if verify held them to a neighbour's F: 10.690 s against a plan of 10.718 s (14 periods).
    p, summary = plan_and_verify(tmp_path, "G21 G90 G64 P0\nG1 X5 F60\nG3 X8 Y3 I0 J3\nG1 X9 Y3\nM2\n")
    (contour,) = [b for b in p.blocks if b.kind == "contour"]
    T = p.machine.sample_time_s
    assert contour.limit_s <= contour.duration_s + 1e-9
    assert contour.duration_s - contour.limit_s <= 6 * T + 1e-9


# A slow move shorter than the neighbours' steps (LinuxCNC's feed-tracking test, bug424_long): the
# certificate widened each cap by a step's reach at every change of F (relax_feed_changes,
# sampled_line_time's neighbour allowance), which verify's former larger-cap rule needed, and left
# the slow move out (+32%, +50%); verify holds a step to the least F it touches.
@pytest.mark.parametrize("slow", ["G1 X10.02 F6", "G1 X10.2 Z-3 F600"])
def test_a_short_slow_move_between_fast_ones_is_certified_at_its_feed(tmp_path, slow):
    p, summary = plan_and_verify(tmp_path, f"G21 G90 G64 P0.01\nG1 X10 F600\n{slow}\nG1 X20 F600\nM2\n")
    T = p.machine.sample_time_s
    assert summary["limit_s"] <= summary["duration_s"] <= summary["limit_s"] * 1.005 + 2 * T


# The braking guide's grid (L / 2000: 5 um here) had a node at rest and the next at F, and guide_speed
# interpolated v^2 linearly between them: an acceleration of F^2 / (2 ds) = 0.011 m/s^2, 0.458 s
# against 0.450 s. guide_speed now bounds it below by min(v0^2 + 2 a (s - s0), v1^2 + 2 a (s1 - s)).
def test_a_slow_line_from_rest_reaches_its_feed_at_the_machine_s_acceleration(tmp_path):
    p, _ = plan_and_verify(tmp_path, "G21 G90 G61\nG1 X0.1 F20\nG64\nG1 X10.1 F6000\nM2\n")
    (contour,) = [b for b in p.blocks if b.kind == "contour"]
    assert contour.gap <= 0.005


# A random program of the property tests' generator (wild-gaps' prog8.ngc, lines 14-146), shrunk: an
# arc, a cusp (an exact stop) and a blended polyline of nearly collinear 0.1 mm moves. The program
# certificate rebuilt each rest-to-rest piece by line_to and arc, whose rounded ends put kinks of
# 1e-8 rad (above a corner's 1e-9) at the blend arcs' 2 um lines: a stop at each in the solve, a
# "lower bound" three times the verified plan (0.578 s planned, limit 1.509 s; with equal robots
# 0.554 s against 0.913 s). Not the unequal robots' limits: the relative box is their sum either way.
_SHRUNK_PROG8 = ("%\nG21 G90 G17 G94\nG0 X161.080923 Y71.1117953\nG1 F1200\n"
                 "G3 X161.5374795 Y71.2991573 I0.188893 J0.1896534\nG2 X161.4487823 Y71.1160979 I-0.2332538 J0\n"
                 "G1 F3000\nG91\nG1 X-0.0767871 Y-0.0369323\nG1 X-0.1441359 Y-0.069325\nG1 X-0.1893401 Y-0.0910669\n"
                 "G1 X-0.0950345 Y-0.0457087\nG1 X-0.2437175 Y-0.1172207\nG1 X-0.0788891 Y-0.0379432\n"
                 "G1 X-0.162513 Y-0.0781638\nG1 X-0.2171166 Y-0.1044265\nG90\nM2\n%\n")


@pytest.mark.parametrize("tables", [
    {"robot_a": {"amax": [0.3, 1.0], "vmax": [0.3, 0.05]}, "robot_b": {"amax": [1.0, 2.5], "vmax": [0.3, 0.3]}},
    {},
], ids=["unequal", "equal"])
def test_the_program_certificate_keeps_a_blended_polyline_s_joints_smooth(tmp_path, tables):
    p, summary = plan_and_verify(tmp_path, _SHRUNK_PROG8, tables, robots=2, corner_tolerance=1e-5, amax=3.0,
                                 vmax=0.05, sample_time=0.002)
    _blocks_at_or_above_their_certificate(p, summary)
    (contour,) = [b for b in p.blocks if b.kind == "contour"]
    T = p.machine.sample_time_s
    # F binds nearly everywhere: the plan lies within two periods of the certificate.
    assert contour.duration_s <= contour.limit_s + 2 * T + 1e-9


def _feed_failures(p):
    return [c.name for c in verify_plan(p.columns(), jsonable(p.summary())).failures() if "feed cap" in c.name]


def test_a_short_slow_move_at_a_blended_corner_is_not_merged_away(tmp_path, monkeypatch):
    # A 5.4 um move at F6 between two at F600: blending merged it into its neighbour's line, whose
    # F the merged line carries, and verify exempted merged moves: a plan of 2.006 s crossed the
    # F6 move at 10 mm/s, 100x its F, and verified (at P0.001, not merged, F6 is honoured).
    text = "G21 G90 G64 P0.01\nG1 X10 F600\nG1 X10.005 Y0.002 F6\nG1 X20 F600\nM2\n"
    p, summary = plan_and_verify(tmp_path, text)
    short_um = math.hypot(5.0, 2.0)
    assert summary["duration_s"] >= 2.0 + short_um * 1e-6 / 0.1e-3 - 0.01
    # The merge ignoring F (the old blending) is caught by verify.
    plain = program._core.blend_corners
    monkeypatch.setattr(program._core, "blend_corners", lambda locus, tol, caps=None: plain(locus, tol))
    path = tmp_path / "part.ngc"
    old = program.plan(program.SCHEMA.load(overrides={"": {"program": str(path)}}))
    assert old.duration_s < 2.01
    assert _feed_failures(old)


def test_a_blend_arc_between_two_feeds_is_held_to_the_lower(tmp_path, monkeypatch):
    # The blend arc carried the line and F (10 mm/s) of the move it leaves, also along its second
    # half, beside the next move at F60 (1 mm/s): 11-20 steps at 10 mm/s there, and verify passed.
    text = "G21 G90 G64 P0.1\nG1 X10 F600\nG1 Y10 F60\nM2\n"
    p, _ = plan_and_verify(tmp_path, text)
    cols = p.columns()
    t, x, y, ln = cols["t"], cols["xc"], cols["yc"], cols["line"]
    speed = np.hypot(np.diff(x), np.diff(y)) / np.diff(t)
    beside = (np.abs(x[:-1] - 0.010) < np.abs(y[:-1])) & (ln[:-1] == 2)
    assert beside.sum() >= 3
    assert speed[beside].max() <= 1e-3 * (1 + 1e-6)
    # The arc at the F of the move it leaves (the old caps) is caught by verify.
    monkeypatch.setattr(program, "_blend_caps", lambda locus, caps: caps)
    old = program.plan(program.SCHEMA.load(overrides={"": {"program": str(tmp_path / "part.ngc")}}))
    oc = old.columns()
    old_speed = np.hypot(np.diff(oc["xc"]), np.diff(oc["yc"])) / np.diff(oc["t"])
    assert old_speed.max() > 5e-3
    assert _feed_failures(old)


def test_a_program_with_no_xy_move_verifies(tmp_path):
    # Z moves and a zero-length rapid only (LinuxCNC's violation_checks/circular_tolerance_check):
    # the plan has no XY geometry, and verify's skipped-length check under corner blending indexed
    # the last of no moves (IndexError), so `servotraj program` exited 2 on a valid program.
    p, summary = plan_and_verify(tmp_path, "G20 G90\n\nG0 Z1\nG0 X0 Y0\nG0 Z0\nM2\n")
    assert summary["duration_s"] > 0
    assert summary["program"]["feed_length_m"] == 0


def _random_walk_program(seed, steps):
    # LinuxCNC's performance/random_lines is a 3-D random walk of 1-thousandth steps with no units
    # word (so mm: 1 um steps) after a slow F20 lead-in; this one is seeded, 300 steps.
    rng = np.random.default_rng(seed)
    out = ["G21 G90", "G0 X-0.1 Y0 Z0", "G1 X0 Y0 Z0 F20", "G1 X0.005 F999"]
    p = np.array([0.005, 0.0, 0.0])
    for _ in range(steps):
        d = rng.normal(size=3)
        p = p + 0.001 * d / np.linalg.norm(d)
        out.append(f"G1 X{p[0]:.6f} Y{p[1]:.6f} Z{p[2]:.6f}")
    return "\n".join(out + ["M2"]) + "\n"


def test_a_walk_passing_near_an_earlier_slow_move_is_not_held_to_its_feed(tmp_path):
    # A walk of sub-micrometre XY moves (each at its own XY cap: Z couples into F) passed 0.1 um from
    # the F20 move 100 moves back. Verify's blend-arc rule (a sample nearer to a slower neighbour
    # than to its own moves is held to that neighbour's F) took the F20 move as a neighbour, since
    # every move between is below 2 um: a plan within every move's own cap failed "step speed over
    # its feed cap" by 47%, and `servotraj program` wrote nothing. A blend joins only moves that
    # blending merges (one cap) or the Locus absorbs (below 2 um in all).
    text = _random_walk_program(2, 300)
    prog = read_program(_write(tmp_path, text))
    slow = prog.moves[1]
    assert slow.feed_m_s == pytest.approx(20 / 60000)
    later = [m for m in prog.moves[30:] if abs(m.end[1]) < 0.3e-6 and slow.start[0] < m.end[0] < slow.end[0]]
    assert later  # the walk comes back beside the slow move
    plan_and_verify(tmp_path, text)


def _write(tmp_path, text):
    path = tmp_path / "walk.ngc"
    path.write_text(text)
    return path


def test_a_run_of_z_only_stops_is_certified_in_whole_periods(tmp_path):
    # LinuxCNC's performance/short_segments ends in 1 000 Z-only moves of 0.001 in: each lasts
    # 10.08 ms at [z] amax 1 and so six periods (12 ms), since XY rests from the sample before a
    # stop's first to its last. The certificate took 10.08 ms for every stop inside the run: 18.3%
    # of the program's gap was the clock's rounding of stops, reported as "more than the sampled
    # clock's rounding explains".
    text = "G20 G90\nG1 X0.1 F20\n" + "".join(f"Z{0.001 * (k + 1):.3f}\n" for k in range(20)) + "G1 X0.2\nM2\n"
    p, summary = plan_and_verify(tmp_path, text)
    stops = [b for b in summary["program"]["blocks"] if b["kind"] == "stop"]
    assert len(stops) == 20
    for b in stops[:-1]:
        assert b["duration_s"] == pytest.approx(0.012, abs=1e-12)
        assert b["limit_s"] == pytest.approx(b["duration_s"], abs=1e-12)
    assert summary["optimality_gap"] < 0.005


def test_a_step_leaving_a_blend_arc_after_a_z_ramp_keeps_the_ramp_cap(tmp_path):
    # LinuxCNC's nc_files/cds.ngc (lines 269-270) at --sample-time 0.006: `servotraj program` exits 1,
    # "step speed over its feed cap - 1: 0.00382" (0.38% over the ramp's Z-coupled cap, a step after
    # the blend arc at the next move's F). At 2, 5 and 8 ms it verified; with guide_speed's rise
    # bound (the two tests above) it verifies at 6 ms too.
    plan_and_verify(tmp_path, "G20 G90\nG0 X3.875 Y0.5 Z1.06379\nG1 Y4.0 Z1.37 F16\nG1 X3.75\nM2\n",
                    sample_time=0.006)


@pytest.mark.parametrize("robots", [1, 2])
def test_a_slow_arc_below_a_micrometre_absorbed_at_a_contour_s_end_verifies(tmp_path, robots):
    # A G2 of 80 nm (0.05 rad on r = 1.6 um) at F60 after a 50 um line at F3000 (prog47-50 of a split
    # survey, shrunk): the Locus absorbs it into the line, whose last step (3.7 um at 3.7 mm/s, braking
    # to rest) then ends at the arc's end, 52 nm off the line. Verify's beside rule held that step to
    # the arc's F60, though it exempts such a move (below 2 um: the Locus may absorb it at any F) from
    # the caps of the steps that cross it: exit 1, "step speed over its feed cap - 1: 3.67".
    text = "G21 G90 G61\nG1 X0.05 F3000\nG2 X0.049998 Y-0.00008 I-0.0016 J0 F60\nM2\n"
    p, _ = plan_and_verify(tmp_path, text, robots=robots, amax=3.0, vmax=0.2, sample_time=0.001,
                           corner_tolerance=0.0)
    cols = p.columns()
    speed = np.hypot(np.diff(cols["xc"]), np.diff(cols["yc"])) / np.diff(cols["t"])
    assert speed.max() <= 0.05 * (1 + 1e-9)  # F3000 on the line
    # The same arc 3 um long (above what the Locus may absorb) is a piece of its own, held to F60:
    # its steps within 1 um.
    long_arc = "G21 G90 G61\nG1 X0.05 F3000\nG2 X0.0479207 Y-0.0015265 I-0.0016 J0 F60\nM2\n"
    p, _ = plan_and_verify(tmp_path, long_arc, robots=robots, amax=3.0, vmax=0.2, sample_time=0.001,
                           corner_tolerance=0.0)
    cols = p.columns()
    on_arc = cols["line"][:-1] == 3
    speed = np.hypot(np.diff(cols["xc"]), np.diff(cols["yc"])) / np.diff(cols["t"])
    assert on_arc.sum() >= 3 and speed[on_arc].max() <= 1e-3 * (1 + 1e-9)


@pytest.mark.parametrize("robots", [1, 2])
def test_a_slow_move_beyond_a_short_arc_at_its_own_feed_is_not_beside_the_line_before(tmp_path, robots):
    # A half circle of 6.3 um (r = 2 um) at F60 between a line at F3000 and one at F6 that runs back
    # within 0.6 um of the first line's end, blended within 10 um (found by a sweep of micrometre
    # arcs). Verify's beside rule took the F6 line as a neighbour of the first line's samples (the
    # arc is below the 10 um merge length) and held the blend into the arc, 0.17 um from the F6 line,
    # to F6: "step speed over its feed cap - 1: 8.73". But blending merges a short move only into a
    # line at its own cap, so no blend crosses this arc: the blend into it is held to min(F3000, F60).
    text = "G21 G90\nG1 X0.05 F3000\nG3 X0.046 Y0 I-0.002 J0 F60\nG1 X0.1 Y0.01 F6\nM2\n"
    p, _ = plan_and_verify(tmp_path, text, robots=robots, amax=3.0, vmax=0.2, sample_time=0.001,
                           corner_tolerance=1e-5)
    cols = p.columns()
    speed = np.hypot(np.diff(cols["xc"]), np.diff(cols["yc"])) / np.diff(cols["t"])
    on_arc = cols["line"][:-1] == 3
    assert on_arc.sum() >= 3 and speed[on_arc].max() <= 1e-3 * (1 + 1e-9)
    # The F6 line's 54.9 um take 0.549 s at least.
    assert p.duration_s >= 0.549


@pytest.mark.parametrize("robots", [1, 2])
def test_the_first_step_of_a_line_that_folded_a_tiny_move_is_not_beside_the_slow_arc_before(tmp_path, robots):
    # A 31 um circle at F6, a 0.5 um move at F6, then a line at F300 (exact stops; found by a sweep of
    # micrometre arcs): the Locus absorbs the short move, so the line starts at the circle's end, 0.4 um
    # from its programmed start. The corner sample, at rest there under the line's number, lay 0.4 um
    # from its own line and on the circle: verify's beside rule held the step out of it (3 um from
    # rest, within amax T^2) to F6, "step speed over its feed cap - 1: 29.6". The fold moves the line's
    # ends by up to 1 um, which the path check allows (and now the beside rule too).
    text = ("G21 G90 G61\nG1 X0.05 F3000\nG2 X0.05 Y0 I-0.005 J0 F6\nG1 X0.0500003 Y-0.0004 F6\n"
            "G1 X0.1 Y0.01 F300\nM2\n")
    p, _ = plan_and_verify(tmp_path, text, robots=robots, amax=3.0, vmax=0.2, sample_time=0.001,
                           corner_tolerance=0.0)
    cols = p.columns()
    speed = np.hypot(np.diff(cols["xc"]), np.diff(cols["yc"])) / np.diff(cols["t"])
    on_circle = cols["line"][:-1] == 3
    # The circle at F6 (0.1 mm/s): 31.4 um take 0.314 s at least.
    assert on_circle.sum() >= 314 and speed[on_circle].max() <= 1e-4 * (1 + 1e-9)


# The same cause as the slow line from rest above, at every exact stop of a long block: the guide's
# grid (L / 2000 = 50 um here) crawled off and into each stop at F^2 / (2 ds) = 0.028 m/s^2, 2.334 s
# against 2.018 s (cncjs_tball-pocket.gcode at --corner-tolerance 0: 7065 s against 5291 s).
def test_exact_stops_of_a_long_block_are_left_at_the_machine_s_acceleration(tmp_path):
    # The wild sweep's cncjs_tball-pocket.gcode at corner tolerance 0, shrunk: a zigzag of eight
    # 0.2 mm lines at F100 (an exact stop at each corner) and one 100 mm line at F6000 that makes
    # the block long and so the guide's grid coarse. Only a long block's stops crawl: the same
    # zigzag of 32 lines alone (grid about F T) loses 1.6 ms a stop (3.966 s against 3.914 s).
    zig = "".join(f"G1 X{k * 0.2 * 0.7071:.4f} Y{(k % 2) * 0.2 * 0.7071:.4f}\n" for k in range(1, 9))
    p, _ = plan_and_verify(tmp_path, f"G21 G90\nG0 X0 Y0\nG1 F100\n{zig}G1 X100 Y0 F6000\nM2\n", corner_tolerance=0.0)
    (contour,) = [b for b in p.blocks if b.kind == "contour"]
    T = p.machine.sample_time_s
    assert contour.duration_s <= contour.limit_s * 1.005 + 2 * T


def test_a_polyline_with_out_and_back_spikes_plans_near_its_certificate(tmp_path):
    # pcb2gcode's isolation paths (testing_gerbv_example_*, 1.9-3.7% above their certificates) leave a
    # 3-4 um out-and-back move at many vertices; shrunk to four vertices of a 0.03 in polyline at F360,
    # each with its spike, G64 P0.0004 as pcb2gcode writes it. Each spike merged in two steps and the
    # merge summed its drifts (3.8 um each, over half the 10 um budget for the second): the spike
    # stayed as 1 um blend arcs and the plan crawled over each at sqrt(a r), 0.146 s against 0.130 s.
    # Measured from the replaced vertices, the spike drifts 3.8 um and is dropped: 0.082 s.
    text = ("G20 G90 G64 P0.0004\nG1 F360\nX0.02907 Y0.00742\nX0.02895 Y0.00751\nX0.02907 Y0.00742\n"
            "X0.05873 Y0.01191\nX0.05861 Y0.01200\nX0.05873 Y0.01191\nX0.08636 Y0.02359\nX0.08624 Y0.02368\n"
            "X0.08636 Y0.02359\nX0.11502 Y0.03245\nX0.11490 Y0.03254\nX0.11502 Y0.03245\nM2\n")
    p, summary = plan_and_verify(tmp_path, text)
    _blocks_at_or_above_their_certificate(p, summary)
    (contour,) = [b for b in p.blocks if b.kind == "contour"]
    assert contour.duration_s <= contour.limit_s * 1.005 + p.machine.sample_time_s


def _spiral_pocket(turns, pitch_mm_per_rad, per_turn=100):
    # grbl_HSM_test.nc's pocket, generated: an Archimedean spiral out of its centre in lines of
    # 2 pi / per_turn rad at F15000 (the curvature of its blend arcs binds, not F).
    lines = ["G21 G90", "G0 X0 Y0", "G1 F15000"]
    for k in range(1, per_turn * turns + 1):
        t = 2 * math.pi * k / per_turn
        lines.append(f"X{pitch_mm_per_rad * t * math.cos(t):.5f} Y{pitch_mm_per_rad * t * math.sin(t):.5f}")
    return "\n".join(lines) + "\n"


def test_a_spiral_pocket_s_slow_return_to_rest_keeps_its_certificate_below_the_plan(tmp_path):
    # grbl_HSM_test.nc's contour shrunk: the spiral at F15000, then the return to its centre at F500,
    # one rest-to-rest piece. Its profile's grid (T v_max / 4 = 65 um) is far coarser than the F500
    # line's braking to rest (12 um), and v^2 read linearly from the rest node across that last cell
    # counted 2.0978 s against a verified plan of 2.094 s (sampled_piece_time, "Next to rest").
    p, summary = plan_and_verify(tmp_path, _spiral_pocket(8, 0.087) + "G1 X0 Y0 F500\nM2\n")
    _blocks_at_or_above_their_certificate(p, summary)


# The sampled certificate's side (mintime.cpp, sampled_piece_time): strict, so that a fix shows as XPASS.
@pytest.mark.xfail(strict=True, reason="the profile model's count on a chain of blend arcs shorter than a step: "
                   "the plan's steps cut across the arcs at each dip of the continuous curvature limit and gain "
                   "on it all along the spiral (9.7 ms over 1.2 s at T = 2 ms): 1.191 s planned against 1.1999 s "
                   "(0.74%) at T = 1 ms; at T = 2 ms 1.192 s against 1.1979 s")
def test_a_spiral_pocket_out_of_its_centre_plans_at_or_above_its_certificate(tmp_path):
    p, summary = plan_and_verify(tmp_path, _spiral_pocket(8, 0.05) + "M2\n", sample_time=0.001)
    _blocks_at_or_above_their_certificate(p, summary)
