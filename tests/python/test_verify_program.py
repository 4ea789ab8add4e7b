"""The verifiers' work grows with the samples, not with samples times moves: the points the program
verifier measures against moves, counted, on the two shapes that took minutes (a G2 P arc of many
turns on one line; a run of thousands of tiny moves that blending merges), and the mintime
verifier's binning of the segments, once for all chunks of points."""

import numpy as np
import pytest
from gcode_corpus import TURNING

from servotraj import cli
from servotraj.verify import program as verify_program


@pytest.fixture
def measured(monkeypatch):
    """Points passed to the verifier's distance function, summed over its calls."""
    count = {"points": 0}
    distance = verify_program._Geometry.distance

    def counting(self, px, py, k):
        count["points"] += int(np.size(px))
        return distance(self, px, py, k)

    monkeypatch.setattr(verify_program._Geometry, "distance", counting)
    return count


def _plan(tmp_path, text):
    src = tmp_path / "p.nc"
    src.write_text(text)
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet"]) == 0
    with open(out / "trajectory.csv") as f:
        return sum(1 for _ in f) - 1


def test_turns_of_a_p_arc_are_measured_once(tmp_path, measured):
    # 60 full turns on line 2: every step's span holds 59 copies of one circle (before: about 60
    # distances a point; one group of identical turns is one distance).
    samples = _plan(tmp_path, "G21 G90 F6000\nG2 X0 Y0 I1 J0 P60\nM30\n")
    assert measured["points"] < 20 * samples, (measured["points"], samples)


def test_a_run_of_tiny_moves_costs_points_not_points_times_moves(tmp_path, measured):
    # 2 000 zigzag moves of 1 um: one merged run (before: two distances a point per move of the run).
    moves = "".join(f"G1 X{(i % 2) * 0.001:.4f} Y{i * 0.0001:.4f}\n" for i in range(2000))
    samples = _plan(tmp_path, "G21 G90 F100\n" + moves + "M30\n")
    assert measured["points"] < 50 * samples, (measured["points"], samples)


def test_mintime_distances_bin_the_segments_once_for_all_chunks_of_points(monkeypatch):
    # A 100 000-point CSV zigzag took minutes: every chunk of 8192 points binned every segment again
    # in a Python loop. The boxes are taken once, and the distances are the same doubles.
    from servotraj import _core
    from servotraj.verify import mintime as verify_mintime

    points = [[1e-4 * i, 1e-4 * (i % 2)] for i in range(400)]
    segments = list(_core.make_polyline(points, 0.0).segments)
    rng = np.random.default_rng(1)
    samples = rng.uniform([0.0, -1e-4], [0.04, 2e-4], size=(3 * verify_mintime._CHUNK, 2))
    expected = np.min(np.stack([verify_mintime._segment_distances(samples, s) for s in segments]), axis=0)
    calls = {"n": 0}
    bbox = verify_mintime._bbox

    def counting(seg):
        calls["n"] += 1
        return bbox(seg)

    monkeypatch.setattr(verify_mintime, "_bbox", counting)
    got = verify_mintime.distance_to_segments(samples, segments)
    assert calls["n"] <= len(segments), calls
    assert np.array_equal(got, expected)


def test_the_reported_worst_distance_is_over_every_move_of_the_run(tmp_path):
    # _inside_runs stops lowering a point's distance once it is within its bound, so the largest
    # distance beyond the bound read from those distances was above the true one (less negative)
    # on a passing plan; _worst_beyond lowers the points it reports over their whole run.
    from servotraj import gcode

    src = tmp_path / "p.nc"
    src.write_text("G21 G90 F100\n" + "".join(f"G1 X{(i % 2) * 0.005:.4f} Y{i * 0.0005:.4f}\n" for i in range(40)))
    moves = [m for m in gcode.read_program(src).moves if m.moves_xy]
    geo = verify_program._Geometry(moves, 1e-5, True)
    rng = np.random.default_rng(3)
    n = 300
    px, py = rng.uniform(-1e-6, 6e-6, n), rng.uniform(0.0, 2e-5, n)
    own = rng.integers(0, len(moves), n)
    d = geo.distance(px, py, own)  # a distance to one move of the run only: above the least
    bound = np.full(n, 1e-5)
    run_lo, run_hi = np.full(n, -1), np.full(n, len(moves))
    every = np.min([geo.distance(px, py, np.full(n, j)) for j in range(len(moves))], axis=0)
    exact = float(np.max(every - bound))
    assert exact < 0 and float(np.max(d - bound)) > exact + 1e-7  # the old figure was off
    mask = np.ones(n, dtype=bool)
    got = verify_program._worst_beyond(geo, px, py, d.copy(), bound, mask, run_lo, run_hi, -np.inf)
    assert got == exact
    # A floor above the exact value (a worse point elsewhere): nothing here beats it.
    assert verify_program._worst_beyond(geo, px, py, d.copy(), bound, mask, run_lo, run_hi, 0.0) <= 0.0


def test_a_dwell_inside_a_run_of_them_counts_only_its_own_periods(tmp_path):
    # Review 3: verify took every stop as (n + 1) T, but only the last of a run of stops and dwells
    # has the next block's repeated first sample: one followed at once by another's sample lasts
    # n T, as the program's certificate counts it. A plan with a 5 ms dwell cut to 2 samples
    # (4 ms at T = 2 ms) inside a run passed.
    src = tmp_path / "p.nc"
    src.write_text("G21 G90\nG1 X10 F600\nG4 P0.005\nG4 P0.005\nG4 P0.005\nG1 X20\nM2\n")
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet"]) == 0
    assert cli.main(["verify", str(out)]) == 0
    path = out / "trajectory.csv"
    rows = path.read_text().splitlines()
    third = [i for i, r in enumerate(rows) if r.rsplit(",", 1)[-1] == "3"]
    assert len(third) == 3
    rows[third[-1]] = rows[third[-1]].rsplit(",", 1)[0] + ",4"  # the first dwell's last sample to the second
    path.write_text("\n".join(rows) + "\n")
    assert cli.main(["verify", str(out)]) == 1


PROGRAM = ("G21 G90 G17\nG0 X0 Y0\nG1 X10 Y0 F3000\nG2 X20 Y0 I5 J0\nG4 P0.1\nG1 X20 Y10\nG0 Z3\nM1\n"
           "G0 X0 Y0\nM2\n")


def _figures(report):
    return [(c.name, c.value, c.bound, c.ok) for c in report.checks]


def _planned(tmp_path, *flags):
    src = tmp_path / "p.nc"
    src.write_text(PROGRAM)
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet", "--force", *flags]) == 0
    return out


@pytest.mark.parametrize("flags", [(), ("--jerk", "50"), ("--robots", "1")])
def test_samples_in_pieces_and_windows_verify_as_the_whole_columns(tmp_path, monkeypatch, flags):
    # A long program is verified a piece at a time (issue 12 item 8: the 13 h outline's 23.5 M
    # samples): neighbouring samples across the windows' edges (differences, steps, line jumps,
    # stops) and the line column's runs carried over, the figures are the whole columns' ones,
    # on the plan and on a copy tampered with on a window's first sample.
    from servotraj.io import read_csv, read_json
    from servotraj.verify import verify_chunks, verify_plan

    out = _planned(tmp_path, *flags)
    summary = read_json(out / "summary.json")
    clean = read_csv(out / "trajectory.csv")
    n = clean["t"].size
    bad = {k: v.copy() for k, v in clean.items()}
    k = n // 2 // 16 * 16  # the first sample of a 16-sample window
    bad["xa"][k] += 1e-4
    bad["xc"][k] += 1e-4
    whole = [_figures(verify_plan(cols, summary)) for cols in (clean, bad)]
    assert all(ok for *_, ok in whole[0]) and not all(ok for *_, ok in whole[1])
    monkeypatch.setattr(verify_program, "CHUNK_SAMPLES", 16)
    for rows in (1, 5, 16, 1000):
        for cols, want in zip((clean, bad), whole):
            def pieces(cols=cols, rows=rows):
                return ({key: v[i:i + rows] for key, v in cols.items()} for i in range(0, n, rows))

            assert _figures(verify_chunks(pieces, summary)) == want, rows


def test_verify_reads_a_long_trajectory_in_pieces_and_catches_a_fault_across_their_edge(tmp_path, monkeypatch):
    # `servotraj verify DIR` parses trajectory.csv a few MB at a time (it refused files above 1 GB,
    # a program of about 4 h): read here 700 bytes at a time, the checks are those of the whole
    # file, and a row broken across a piece's edge is still caught.
    from servotraj import io
    from servotraj.errors import InputError
    from servotraj.verify import verify_dir, verify_plan

    out = _planned(tmp_path)
    whole = _figures(verify_plan(io.read_csv(out / "trajectory.csv"), io.read_json(out / "summary.json")))
    monkeypatch.setattr(io, "_CSV_READ_BYTES", 700)
    monkeypatch.setattr(verify_program, "CHUNK_SAMPLES", 16)
    assert _figures(verify_dir(out)) == whole
    text = (out / "trajectory.csv").read_bytes()
    edge = 7 * 700
    start = text.rfind(b"\n", 0, edge) + 1  # the row that the edge cuts
    end = text.index(b"\n", edge)
    row = text[start:end].split(b",")
    row[1] = repr(float(row[1]) + 1e-4).encode()  # robot A's x off by 0.1 mm: a jump in acceleration
    (out / "trajectory.csv").write_bytes(text[:start] + b",".join(row) + text[end:])
    failed = [c.name for c in verify_dir(out).checks if not c.ok]
    assert "max |x''| of robot A (m/s^2)" in failed
    (out / "trajectory.csv").write_bytes(text[:start] + b",".join(row[:-1]) + text[end:])  # a ragged row
    with pytest.raises(InputError, match="trajectory.csv: not a servotraj trajectory"):
        verify_dir(out)


def test_verify_reads_a_program_trajectory_up_to_its_documented_bound(tmp_path, monkeypatch):
    # The bound on a program's trajectory.csv is io.MAX_STREAMED_PLAN_BYTES (64 GiB), not the
    # 1 GB of a file read whole: a file above it is refused naming the file and the bound.
    from servotraj import io
    from servotraj.errors import InputError
    from servotraj.verify import verify_dir

    out = _planned(tmp_path)
    assert (out / "trajectory.csv").stat().st_size > 2000
    assert io.MAX_STREAMED_PLAN_BYTES == 64 * 2 ** 30
    assert verify_dir(out).ok
    monkeypatch.setattr(io, "MAX_STREAMED_PLAN_BYTES", 2000)
    with pytest.raises(InputError, match=r"trajectory\.csv: CSV file is .* more than the 0 MB servotraj reads"):
        verify_dir(out)


def _uncapped(monkeypatch):
    """The program planner with the curvature speed cap off (the sampled box alone)."""
    import functools

    from servotraj import program

    planner = program._planner()

    @functools.wraps(planner)  # the program reads the planner's parameters (feed caps, split)
    def plan(*args, **kwargs):
        return planner(*args, **dict(kwargs, speed_cap=False))

    monkeypatch.setattr(program, "_planner", lambda: plan)


@pytest.mark.parametrize("robots", ["1", "2"])
@pytest.mark.parametrize("turns", ["", " P3"])
def test_verify_holds_program_arcs_to_their_curvature_speed_limit(tmp_path, monkeypatch, robots, turns):
    # The planner holds every step within the continuous curvature speed limit (speed_cap), because
    # the sampled second differences under-read v^2 / r on a coarsely sampled arc (2 (1 - cos t) / t^2);
    # verify checked that on mintime plans only. Arcs of 1 mm at T = 10 ms (steps of about 0.3 rad;
    # a chord tolerance that does not bind): planned without the cap, their steps run 4-20% above the
    # limit in v^2, which verify now refuses when the summary says the block held it.
    import json

    from servotraj.verify import verify_dir

    src = tmp_path / "p.nc"
    # Regression (review): an arc of P turns is read as several moves of one line (full circles,
    # then the programmed arc), and such a line was left out of the check.
    # That arc is the program's only one here, so that the check fails on it or not at all.
    src.write_text(f"G21 G90 G17\nG1 X5 Y0 F60000\nG3 X5 Y0 I0 J1{turns}\nG1 X10 Y0\nM2\n")
    flags = ["--no-plots", "--quiet", "--force", "--sample-time", "0.01", "--robots", robots,
             "--chord-tolerance", "1e-3"]
    capped = tmp_path / "capped"
    assert cli.main(["program", str(src), "--out", str(capped), *flags]) == 0
    report = verify_dir(capped)
    name = "(step speed / arc's curvature speed limit)^2 - 1"
    assert report.ok and [c.value for c in report.checks if c.name == name], _figures(report)
    _uncapped(monkeypatch)
    free = tmp_path / "free"
    assert cli.main(["program", str(src), "--out", str(free), *flags]) == 0
    summary = json.loads((free / "summary.json").read_text())
    rows = [b for b in summary["program"]["blocks"] if b["kind"] == "contour"]
    assert rows and all(b["curvature_speed_cap"] is False for b in rows)
    assert verify_dir(free).ok  # not claimed: not checked
    for b in rows:
        b["curvature_speed_cap"] = True
    (free / "summary.json").write_text(json.dumps(summary))
    failed = [c for c in verify_dir(free).checks if not c.ok]
    assert [c.name for c in failed] == [name], failed


def _turning_at_8_ms(tmp_path):
    """TURNING (12 lines of 3 mm, 0.2 rad corners) blended within 1 um and planned at T = 8 ms for one
    robot: its source, the flags, and the plan folder."""
    src = tmp_path / "p.nc"
    src.write_text(TURNING)
    flags = ["--no-plots", "--quiet", "--force", "--sample-time", "0.008", "--robots", "1",
             "--corner-tolerance", "1e-6", "--vmax", "0.2"]
    capped = tmp_path / "capped"
    assert cli.main(["program", str(src), "--out", str(capped), *flags]) == 0
    return src, flags, capped


def test_verify_holds_steps_across_blend_arcs_to_their_curvature_speed_limit(tmp_path, monkeypatch):
    # 12 lines of 3 mm with 0.2 rad corners blended within 1 um (40 um arcs of r = 0.2 mm): at
    # T = 8 ms a step of 0.1 mm crosses a whole arc, and the planner holds it to the arc's limit.
    # The blocks' rows now declare their blend arcs, and verify holds every step that reaches one to
    # the limit over the part it covers. Without the cap the steps across the arcs run up to about
    # twice the limit in v^2 (verify checked only the box there), and are refused.
    import json

    from servotraj.verify import verify_dir

    src, flags, capped = _turning_at_8_ms(tmp_path)
    name = "(step speed / blend arc's curvature speed limit)^2 - 1"
    declared = json.loads((capped / "summary.json").read_text())["program"]["blocks"]
    (contour,) = [b for b in declared if b["kind"] == "contour"]
    assert len(contour["blend_arcs"]) == 11
    report = verify_dir(capped)
    assert report.ok and [c.value for c in report.checks if c.name == name], _figures(report)
    _uncapped(monkeypatch)
    free = tmp_path / "free"
    assert cli.main(["program", str(src), "--out", str(free), *flags]) == 0
    summary = json.loads((free / "summary.json").read_text())
    assert verify_dir(free).ok  # not claimed: not checked
    summary["program"]["blocks"] = declared  # the same path, claimed held
    (free / "summary.json").write_text(json.dumps(summary))
    failed = [c for c in verify_dir(free).checks if not c.ok]
    assert [c.name for c in failed] == [name] and failed[0].value > 0.5, failed



@pytest.mark.parametrize("key, value, message", [
    ("curvature_speed_cap", None, r"program\.blocks\[\d+\]\.curvature_speed_cap: None is not true or false"),
    ("curvature_speed_cap", "yes", r"program\.blocks\[\d+\]\.curvature_speed_cap: 'yes' is not true or false"),
    ("blend_arcs", [["x", 0, 0, 1e-4, 0, 1]], r"program\.blocks\[\d+\]\.blend_arcs: \['x', .*\] is not \[line"),
    ("blend_arcs", [[3, 0, 0]], r"program\.blocks\[\d+\]\.blend_arcs: \[3, 0, 0\] is not \[line"),
])
def test_verify_names_a_contour_rows_curvature_keys_when_they_are_malformed(tmp_path, key, value, message):
    # Regression (review): a contour row without a boolean curvature_speed_cap was skipped silently
    # (26 checks instead of 28), and a malformed blend arc failed with int()'s message alone.
    import json

    from servotraj.errors import InputError
    from servotraj.verify import verify_dir

    src = tmp_path / "p.nc"
    src.write_text("G21 G90 G17\nG1 X5 Y0 F3000\nX5 Y5\nX0 Y5\nM2\n")
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet", "--force"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    rows = [b for b in summary["program"]["blocks"] if b["kind"] == "contour"]
    assert rows and all(b["curvature_speed_cap"] is True for b in rows) and verify_dir(out).ok
    for b in rows:
        if value is None:
            b.pop(key)
        else:
            b[key] = value
    (out / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(InputError, match=message):
        verify_dir(out)


def test_verify_refuses_a_blend_arc_declared_larger_than_the_corner_it_rounds(tmp_path):
    # Regression (review): the blend arcs' radii set the steps' curvature limit and come from the
    # planner; a radius edited from 0.27 mm to 0.5 m verified. Each declared arc must lie on the
    # program within its tolerances.
    import json

    from servotraj.verify import verify_dir

    src = tmp_path / "p.nc"
    src.write_text("G21 G90 G17\nG1 X5 Y0 F3000\nX5 Y5\nX0 Y5\nM2\n")
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet", "--force",
                     "--corner-tolerance", "1e-4"]) == 0
    name = "declared blend arc off the program, beyond corner + path + chord tolerance (m)"
    report = verify_dir(out)
    assert report.ok and [c.value for c in report.checks if c.name == name] == [0.0], _figures(report)
    summary = json.loads((out / "summary.json").read_text())
    row = next(b for b in summary["program"]["blocks"] if b.get("blend_arcs"))
    arc = row["blend_arcs"][0]
    assert 1e-4 < arc[3] < 1e-3
    arc[3] = 0.5  # the same centre and angles, a radius 0.5 m
    (out / "summary.json").write_text(json.dumps(summary))
    failed = [c.name for c in verify_dir(out).checks if not c.ok]
    # Its ends, 0.5 m from the corner, are off the program and so are their tangents (the check below).
    assert failed == [name, "declared blend arc's end tangent off the program over its chord, beyond corner + "
                            "chord tolerance (m)"]


def _two_arcs_on_one_line(declared, line):
    """``declared`` (the blocks' rows) with only two blend arcs, both on ``line``: the one that leaves
    it and the one before it (which leaves the line before), in their order along the path."""
    rows = [dict(b) for b in declared]
    (contour,) = [b for b in rows if b["kind"] == "contour"]
    by_line = {int(a[0]): a for a in contour["blend_arcs"]}
    contour["blend_arcs"] = [[line, *by_line[line - 1][1:]], by_line[line]]
    return rows


def test_verify_holds_a_line_with_two_blend_arcs_to_both(tmp_path, monkeypatch):
    # Regression (review): blend arcs were checked one per line; a line with two (a piece re-aimed as
    # two, with a blend between) lost both from the curvature check, and tags.count() made the
    # count quadratic. They are now checked in their order along the line: the same 12-line contour
    # as above, its rows declaring two arcs on line 6 alone. Planned with the cap it verifies;
    # planned without it, its steps across them run above their limit and are refused (before: verified).
    import json

    from servotraj.verify import verify_dir

    src, flags, capped = _turning_at_8_ms(tmp_path)
    name = "(step speed / blend arc's curvature speed limit)^2 - 1"
    summary = json.loads((capped / "summary.json").read_text())
    declared = summary["program"]["blocks"]
    summary["program"]["blocks"] = _two_arcs_on_one_line(declared, 6)
    (capped / "summary.json").write_text(json.dumps(summary))
    report = verify_dir(capped)
    assert report.ok and [c.value for c in report.checks if c.name == name], _figures(report)
    _uncapped(monkeypatch)
    free = tmp_path / "free"
    assert cli.main(["program", str(src), "--out", str(free), *flags]) == 0
    summary = json.loads((free / "summary.json").read_text())
    summary["program"]["blocks"] = _two_arcs_on_one_line(declared, 6)
    (free / "summary.json").write_text(json.dumps(summary))
    failed = [c for c in verify_dir(free).checks if not c.ok]
    assert [c.name for c in failed] == [name] and failed[0].value > 0.2, failed


def test_verify_refuses_a_blend_arc_that_meets_the_program_at_an_angle(tmp_path):
    # Regression (review): verify took a declared blend arc's tangency on trust (its ends and middle
    # near the program were checked). An arc with the planner's ends but three times its radius
    # (flatter: it meets both moves at an angle) lay within the tolerances of the program and
    # verified; its end tangents, held over its chord, now stray beyond corner + chord tolerance.
    import json
    import math

    from servotraj.verify import verify_dir

    src = tmp_path / "p.nc"
    src.write_text("G21 G90 G17\nG1 X5 Y0 F3000\nX5 Y5\nX0 Y5\nM2\n")
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet", "--force",
                     "--corner-tolerance", "1e-4"]) == 0
    tangent = "declared blend arc's end tangent off the program over its chord, beyond corner + chord tolerance (m)"
    off = "declared blend arc off the program, beyond corner + path + chord tolerance (m)"
    report = verify_dir(out)
    assert report.ok and [c.value for c in report.checks if c.name == tangent] == [0.0], _figures(report)
    summary = json.loads((out / "summary.json").read_text())
    row = next(b for b in summary["program"]["blocks"] if b.get("blend_arcs"))
    line, cx, cy, r, a0, sweep = row["blend_arcs"][0]
    sx, sy = cx + r * math.cos(a0), cy + r * math.sin(a0)
    ex, ey = cx + r * math.cos(a0 + sweep), cy + r * math.sin(a0 + sweep)
    chord = math.hypot(ex - sx, ey - sy)
    big = 3 * r  # the same ends, its centre on the same side of the chord
    nx, ny = -(ey - sy) / chord, (ex - sx) / chord
    mx, my = 0.5 * (sx + ex), 0.5 * (sy + ey)
    if (cx - mx) * nx + (cy - my) * ny < 0:
        nx, ny = -nx, -ny
    h = math.sqrt(big * big - 0.25 * chord * chord)
    c2x, c2y = mx + h * nx, my + h * ny
    row["blend_arcs"][0] = [line, c2x, c2y, big, math.atan2(sy - c2y, sx - c2x),
                            math.copysign(2 * math.asin(0.5 * chord / big), sweep)]
    (out / "summary.json").write_text(json.dumps(summary))
    report = verify_dir(out)
    assert [c.value for c in report.checks if c.name == off] == [0.0]  # its distance shows nothing
    assert [c.name for c in report.failures()] == [tangent]
