"""The program model and the whole-program planner, on small programs written here."""
import json
import math

import numpy as np
import pytest

from servotraj import _core, program
from servotraj.blocks import blocks_of
from servotraj.errors import InputError
from servotraj.gcode import read_program
from servotraj.io import jsonable, read_csv
from servotraj.verify import verify_plan
from servotraj.verify.program import rest_to_rest_s

# A rapid, a plunge, a contour of lines and a tangent arc, a dwell, an optional stop, a retract,
# a rapid home and the end: every kind of block.
PART = """%
G21 G90 G17 G94
G0 Z5
G0 X10 Y0
G1 Z-1 F300
G1 X20 F1200
G3 X20 Y10 I0 J5
S2000
G1 X10
G4 P0.25
M1
G0 Z5
G0 X0 Y0
M30
%
"""


def write(tmp_path, text, name="part.ngc"):
    p = tmp_path / name
    p.write_text(text)
    return p


def plan(tmp_path, text=PART, **overrides):
    s = program.SCHEMA.load(overrides={"": {"program": str(write(tmp_path, text)), **overrides}})
    return program.plan(s)


def test_blocks_in_program_order(tmp_path):
    blocks = blocks_of(read_program(write(tmp_path, PART)))
    assert [(b.kind, b.first_line, b.last_line) for b in blocks] == [
        ("stop", 3, 3), ("rapid", 4, 4), ("stop", 5, 5), ("contour", 6, 9), ("dwell", 10, 10), ("stop", 11, 11),
        ("stop", 12, 12), ("rapid", 13, 13), ("end", 14, 14)]
    assert [b.what for b in blocks if b.kind == "stop"] == ["Z-only move", "Z-only move", "M1", "Z-only move"]


def test_s_and_f_words_between_moves_do_not_break_a_contour(tmp_path):
    blocks = blocks_of(read_program(write(tmp_path, "G21\nG1 X1 F100\nS100\nX2 F200\nM3\nY1\n")))
    assert [b.kind for b in blocks] == ["contour"]
    assert len(blocks[0].moves) == 3


def test_whole_program_plan_verifies_and_covers_every_block(tmp_path):
    p = plan(tmp_path)
    cols = p.columns()
    assert list(cols) == ["t", "xa", "ya", "xb", "yb", "xc", "yc", "line"]
    report = verify_plan(cols, jsonable(p.summary()))
    assert report.ok, report.text()
    # Every block's duration adds up to the cycle time, every limit to the program's limit.
    assert sum(b.duration_s for b in p.blocks) == pytest.approx(p.duration_s, abs=1e-12)
    assert sum(b.limit_s for b in p.blocks) == pytest.approx(p.limit_s, abs=1e-12)
    assert p.duration_s >= p.limit_s * (1 - 0.01)
    # The tool is where the program says at the ends of the contour and home at the end.
    lines = cols["line"].astype(int)
    c = np.column_stack([cols["xc"], cols["yc"]])
    assert np.allclose(c[lines == 10], [0.010, 0.010], atol=1e-9)  # the dwell, after G1 X10 at Y10
    assert np.allclose(c[-1], [0, 0], atol=1e-9)
    assert set(lines) == {3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14}


def test_dwell_and_z_only_moves_take_their_time_at_rest(tmp_path):
    p = plan(tmp_path)
    T = p.machine.sample_time_s
    dwell = next(b for b in p.blocks if b.kind == "dwell")
    assert dwell.limit_s == 0.25 and dwell.duration_s >= 0.25 - 1e-12
    plunge = next(b for b in p.blocks if b.first_line == 5)
    # 6 mm at [z] vmax 0.1 m/s capped by F300 = 5 mm/s, amax 1 m/s^2: a trapezoid.
    expected = rest_to_rest_s(6e-3, 5e-3, program.DEFAULT_Z_AMAX_M_S2)
    assert expected == pytest.approx(float(_core.trapezoid_duration(6e-3, 5e-3, 1.0)), rel=1e-12)
    # Its certificate: the last stop before a move rests whole periods (docs/verify.md), so its time
    # rounded up to one.
    assert plunge.limit_s == pytest.approx(math.ceil(expected / T - 1e-9) * T, abs=1e-12)
    assert plunge.limit_s >= expected
    assert plunge.duration_s == pytest.approx(math.ceil(expected / T - 1e-9) * T, abs=1e-12)
    cols = p.columns()
    at_dwell = cols["line"] == 10
    assert np.ptp(cols["xa"][at_dwell]) == 0 and np.ptp(cols["xb"][at_dwell]) == 0


def _rest_after(cols, i0):
    """Time from sample i0 (at rest) to the last sample before the position first changes (s)."""
    pos = np.column_stack([cols["xa"], cols["ya"], cols["xb"], cols["yb"]])
    moved = np.nonzero(np.any(pos[i0:] != pos[i0], axis=1))[0]
    return float(cols["t"][i0 + moved[0] - 1] - cols["t"][i0])


def test_a_stop_before_a_motion_block_rests_whole_periods_and_spends_none_twice(tmp_path):
    # Regression (issue 12 item 3): the stop's own samples and the next block's repeated first
    # sample each took a period, so every stop before a move cost one period more than its time.
    p = plan(tmp_path)
    T = p.machine.sample_time_s
    cols = p.columns()
    lines = cols["line"].astype(int)
    plunge = next(b for b in p.blocks if b.first_line == 5)
    landed = int(np.nonzero(lines == 4)[0][-1])  # the rapid's last sample, at rest
    rest = _rest_after(cols, landed)
    assert plunge.limit_s <= rest + 1e-12 < plunge.limit_s + T
    assert plunge.duration_s == pytest.approx(rest, abs=1e-12)
    # A run of stops (dwell, M1, retract) rests at least their sum, and each verifies on its own.
    chain = [b for b in p.blocks if b.first_line in (10, 11, 12)]
    rest = _rest_after(cols, int(np.nonzero(lines == 9)[0][-1]))
    assert sum(b.limit_s for b in chain) <= rest + 1e-12 < sum(b.limit_s for b in chain) + len(chain) * T
    assert verify_plan(cols, jsonable(p.summary())).ok


def test_summary_program_section(tmp_path):
    s = jsonable(plan(tmp_path).summary())
    prog = s["program"]
    assert s["planner"] == "program"
    assert prog["feed_length_m"] == pytest.approx(0.020 + math.pi * 0.005)
    assert prog["rapid_length_m"] == pytest.approx(0.010 + math.hypot(0.010, 0.010))
    assert prog["counts"]["contours"] == 1 and prog["counts"]["dwells"] == 1 and prog["counts"]["arcs"] == 1
    assert [b["kind"] for b in prog["blocks"]][:4] == ["stop", "rapid", "stop", "contour"]
    for b in prog["blocks"]:
        assert set(b) >= {"kind", "first_line", "last_line", "duration_s", "limit_s"}
    assert s["optimality_gap"] == pytest.approx(s["duration_s"] / s["limit_s"] - 1)


def test_robots_start_each_block_where_the_last_one_ended(tmp_path):
    p = plan(tmp_path)
    for robot in (p.robot_a, p.robot_b):
        steps = np.linalg.norm(np.diff(robot, axis=0), axis=1)
        # No jump anywhere: every step within what amax allows from the step before.
        assert steps.max() < 0.5 * p.machine.sample_time_s * 1.0 + 1e-9


def test_one_robot_holds_b_still(tmp_path):
    p = plan(tmp_path, robots=1)
    assert np.ptp(p.robot_b, axis=0).max() == 0
    assert verify_plan(p.columns(), jsonable(p.summary())).ok


@pytest.mark.skipif(not program._planner_accepts("segment_max_speed_m_s"),
                    reason="this build's mintime.plan_along takes no segment_max_speed_m_s (program-core not merged)")
def test_feed_caps_the_speed_along_feed_moves(tmp_path):
    p = plan(tmp_path, amax=50.0)
    cols = p.columns()
    T = p.machine.sample_time_s
    speed = np.linalg.norm(np.diff(np.column_stack([cols["xc"], cols["yc"]]), axis=0), axis=1) / T
    feed = np.isin(cols["line"][1:], [6, 7, 9]) & np.isin(cols["line"][:-1], [6, 7, 9])
    assert speed[feed].max() <= 0.02 * (1 + 1e-6)  # F1200 = 20 mm/s
    assert speed[feed].max() >= 0.02 * 0.99  # and reaches it at 50 m/s^2 on 10 mm
    s = jsonable(p.summary())
    assert s["limits"]["feed_caps"] and s["max_speed_over_feed"] <= 1 + 1e-6


def test_feed_above_the_machine_is_clamped_with_a_warning(tmp_path):
    p = plan(tmp_path, text="G21\nG1 X100 F600000\n", vmax=0.5)
    assert any("clamped" in w and "line 2" in w for w in p.warnings)


def test_a_refused_program_is_refused_before_anything_is_planned(tmp_path):
    with pytest.raises(InputError, match=r"part\.ngc:5: G41"):
        plan(tmp_path, text="G21\nG1 X1 F100\nG1 X2\nG0 X5\nG41 D1\nG1 X6\n")


def test_verify_finds_a_motion_during_a_dwell(tmp_path):
    p = plan(tmp_path)
    cols = {k: v.copy() for k, v in p.columns().items()}
    s = jsonable(p.summary())
    k = np.nonzero(cols["line"] == 10)[0][3]
    cols["xa"][k:] += 1e-7
    cols["xc"][k:] += 1e-7
    bad = [c.name for c in verify_plan(cols, s).failures()]
    assert "motion during a stop or dwell (m)" in bad


def test_verify_finds_a_skipped_feed_line(tmp_path):
    p = plan(tmp_path)
    cols = {k: v.copy() for k, v in p.columns().items()}
    cols["line"][cols["line"] == 7] = 6  # the arc's samples claim the line before
    bad = [c.name for c in verify_plan(cols, jsonable(p.summary())).failures()]
    assert bad, "relabelled samples must fail"


def test_verify_finds_a_path_off_the_program(tmp_path):
    p = plan(tmp_path)
    cols = {k: v.copy() for k, v in p.columns().items()}
    on_arc = np.nonzero(cols["line"] == 7)[0]
    k = on_arc[len(on_arc) // 2]  # the arc's middle, at (25, 5) mm: X is radial there
    for c in ("xa", "xc"):
        cols[c][k] += 1e-4
    bad = [c.name for c in verify_plan(cols, jsonable(p.summary())).failures()]
    assert any("distance from its programmed move" in b for b in bad)


def test_cli_program_and_mintime_plan_the_whole_file(cli, tmp_path):
    src = write(tmp_path, PART)
    r = cli("program", src, "--out", tmp_path / "a", "--no-plots")
    assert r.returncode == 0, r.stderr
    r2 = cli("mintime", "--locus", src, "--out", tmp_path / "b", "--no-plots", "--json")
    assert r2.returncode == 0, r2.stderr
    s = json.loads(r2.stdout)
    assert s["planner"] == "program" and s["program"]["counts"]["contours"] == 1
    cols = read_csv(tmp_path / "b" / "trajectory.csv")
    assert list(cols) == ["t", "xa", "ya", "xb", "yb", "xc", "yc", "line"]
    assert cli("verify", tmp_path / "a").returncode == 0
    assert cli("verify", tmp_path / "b").returncode == 0


def test_cli_writes_the_three_program_plots(cli, tmp_path):
    r = cli("program", write(tmp_path, PART), "--out", tmp_path / "p", "--quiet")
    assert r.returncode == 0, r.stderr
    for name in ("program_path.png", "program_speed.png", "program_blocks.png"):
        assert (tmp_path / "p" / name).stat().st_size > 1000


def test_cli_warnings_go_to_stderr_and_the_summary(cli, tmp_path):
    src = write(tmp_path, "G90\n/M6 T2\nG1 X1 F100\n")
    r = cli("program", src, "--out", tmp_path / "w", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert "assumed mm" in r.stderr and "block delete" in r.stderr
    s = json.loads((tmp_path / "w" / "summary.json").read_text())
    assert any("assumed mm" in w for w in s["program"]["warnings"])


def test_cli_refusal_exits_2_with_one_line_and_writes_nothing(cli, tmp_path):
    src = write(tmp_path, "G21\nG1 X1 F100\nG1 X2\nG0 X5\nG1 X6\nG19\nG2 Y1 Z1 J0.5\n")
    out = tmp_path / "never"
    for cmd in (["program", src], ["mintime", "--locus", src]):
        r = cli(*cmd, "--out", out)
        assert r.returncode == 2
        assert r.stderr.count("\n") == 1 and "part.ngc:7:" in r.stderr and "G19" in r.stderr
        assert "Traceback" not in r.stderr
        assert not out.exists()


def test_cli_format_forces_the_reader(cli, tmp_path):
    src = write(tmp_path, "G21\nG1 X1 F100\n", name="part.txt")
    r = cli("mintime", "--locus", src, "--format", "gcode", "--out", tmp_path / "g", "--no-plots", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["planner"] == "program"
    csv = write(tmp_path, "0,0\n0.01,0\n", name="pts.nc")
    r = cli("mintime", "--locus", csv, "--format", "csv", "--out", tmp_path / "c", "--no-plots", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["planner"] == "mintime"


def test_cli_verify_refuses_a_changed_program(cli, tmp_path):
    src = write(tmp_path, PART)
    assert cli("program", src, "--out", tmp_path / "p", "--no-plots").returncode == 0
    src.write_text(PART.replace("X20", "X21"))
    r = cli("verify", tmp_path / "p")
    assert r.returncode == 2 and "changed since it was planned" in r.stderr


def test_thesis_loci_through_mintime_are_unchanged(cli, tmp_path):
    r = cli("mintime", "--locus", "s", "--out", tmp_path / "s", "--no-plots", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["planner"] == "mintime"
    assert s["duration_s"] == pytest.approx(0.584, abs=0.02)


def test_gco_and_g_suffixes_are_g_code(tmp_path):
    from servotraj.loci import is_gcode, load_locus

    for name in ("part.gco", "part.g", "PART.NGC"):
        src = write(tmp_path, "G21\nG1 X1 F100\nG1 Y1\n", name=name)
        assert is_gcode(str(src))
        assert load_locus(str(src)).segment_count == 2
    assert not is_gcode("s") and not is_gcode("pts.csv") and is_gcode("pts.csv", "gcode")


def test_load_locus_of_a_program_is_its_first_contour_after_reading_it_all(tmp_path):
    from servotraj.loci import load_locus

    src = write(tmp_path, "G21\nG0 X1\nG1 X2 F100\nG1 Y1\nG0 Z5\nG1 X9\nG91 G81 Z-1 R1\n")
    with pytest.raises(InputError, match=r"part\.ngc:7: G81"):
        load_locus(str(src))
    src = write(tmp_path, "G21\nG0 X1\nG1 X2 F100\nG1 Y1\nG0 Z5\nG1 X9\n")
    loc = load_locus(str(src))
    assert loc.length == pytest.approx(2e-3)


@pytest.mark.skipif(getattr(_core, "blend_corners", None) is None, reason="this build's core has no blend_corners")
def test_corner_tolerance_blends_corners_and_g61_g64_override_it(tmp_path):
    square = "G21\nG1 X10 F6000\nG1 Y10\nG1 X0\nG1 Y0\n"
    exact = plan(tmp_path, text=square, corner_tolerance=0.0)
    blended = plan(tmp_path, text=square, corner_tolerance=1e-4)
    assert blended.duration_s < exact.duration_s
    for p in (exact, blended):
        assert verify_plan(p.columns(), jsonable(p.summary())).ok
    # G64 P in the program blends even when the command line says 0; G61 stops again.
    by_program = plan(tmp_path, text="G21 G64 P0.1\n" + square[4:], corner_tolerance=0.0)
    assert by_program.duration_s < exact.duration_s
    assert verify_plan(by_program.columns(), jsonable(by_program.summary())).ok
    stopped = plan(tmp_path, text="G21 G61\n" + square[4:], corner_tolerance=1e-4)
    assert stopped.duration_s == pytest.approx(exact.duration_s, abs=2 * exact.machine.sample_time_s)
    # The blended corner keeps within its tolerance: the verifier's bound, tightened, fails.
    s = jsonable(blended.summary())
    s["limits"]["corner_tolerance_m"] = 1e-7
    assert not verify_plan(blended.columns(), s).ok


def test_program_with_a_jerk_limit_is_verified_on_its_third_differences(cli, tmp_path):
    """`servotraj program --jerk` planned jerk-limited blocks, but verify did not check the jerk: a
    limit the plan claimed went unverified. Now every robot's axes are checked, rapids included."""
    nc = tmp_path / "part.nc"
    nc.write_text("G21 G90 G17\nG0 X0 Y0\nG1 X10 Y0 F3000\nG2 X20 Y0 I5 J0\nG1 X20 Y10\nG0 X0 Y0\nM2\n")
    out = tmp_path / "p"
    r = cli("program", nc, "--jerk", "50", "--no-plots", "--out", out)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["limits"]["robot_a"]["jerk_m_s3"] == [50.0, 50.0]
    v = cli("verify", out)
    assert v.returncode == 0, v.stdout + v.stderr
    assert v.stdout.count("third difference|/T^3") == 4
    cols = read_csv(out / "trajectory.csv")
    x = np.concatenate([[cols["xa"][0]] * 2, cols["xa"], [cols["xa"][-1]] * 2])
    assert np.max(np.abs(np.diff(x, 3))) / 0.002 ** 3 <= 50.0 * (1 + 1e-6)
    s["limits"]["robot_a"]["jerk_m_s3"] = [10.0, 10.0]  # the same samples against a lower limit
    (out / "summary.json").write_text(json.dumps(s))
    assert cli("verify", out).returncode == 1


def test_verify_figures_do_not_depend_on_the_chunk_size(tmp_path, monkeypatch):
    # The checks reduce the samples a chunk at a time (a long program's temporaries stay small):
    # chunks of a few samples must give every figure of whole-array checks, on a plan and on a
    # tampered one whose fault sits on a chunk boundary.
    import servotraj.verify.program as vp

    p = plan(tmp_path)
    s = jsonable(p.summary())
    clean = p.columns()
    bad = {k: v.copy() for k, v in clean.items()}
    k = np.nonzero(bad["line"] == 7)[0]
    k = k[len(k) // 2] // 7 * 7  # first sample of a 7-sample chunk
    for c in ("xa", "xc"):
        bad[c][k] += 1e-4
    whole = [[(c.name, c.value, c.ok) for c in verify_plan(cols, s).checks] for cols in (clean, bad)]
    assert all(ok for _, _, ok in whole[0]) and not all(ok for _, _, ok in whole[1])
    for size in (7, 64):
        monkeypatch.setattr(vp, "CHUNK_SAMPLES", size)
        assert [[(c.name, c.value, c.ok) for c in verify_plan(cols, s).checks] for cols in (clean, bad)] == whole


def test_segments_under_way_is_the_search_it_replaces():
    rng = np.random.default_rng(5)
    for trial in range(200):
        m = int(rng.integers(1, 12))
        lengths = rng.random(m) + 0.01
        if m > 2 and trial % 3 == 0:
            lengths[1] = 1e-9  # a segment far shorter than the samples' spacing
        locus = _core.Locus([0.0, 0.0])
        for k, x_end in enumerate(np.cumsum(lengths)):  # a zigzag: no two lines in a row are one
            locus.line_to([float(x_end), 0.1 * (k % 2)])
        m = int(locus.segment_count)
        x = float(locus.length)
        starts = np.asarray([locus.segment_start(i) for i in range(m)])
        s = np.sort(rng.random(int(rng.integers(1, 40))) * x)
        if trial % 4 == 0:
            s[0] = starts[-1]  # a sample exactly at a joint
            s.sort()
        if trial % 5 == 0:
            s = np.concatenate([s, s[-1:]])  # a hold
        if trial % 7 == 0 and s.size > 2:
            s[1] = s[0] - 0.1  # arc lengths that go back: the search itself
        if trial % 11 == 0:
            s[-1] = x + 1.0  # beyond the end: the last segment
        expected = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, m - 1)
        got = np.full(s.size, -1, dtype=np.int64)
        _core.segments_under_way(locus, s, got)
        assert np.array_equal(got, expected)


def test_program_columns_written_by_the_core_equal_the_copied_results(tmp_path, monkeypatch):
    # Each block's samples are written by the core from its arc lengths into the program's columns
    # (sample_columns=False); copied from each block's full result they were the same, bit for bit.
    new = plan(tmp_path, robots=2, **{"contribution_min": 0.35})
    accepts = program._planner_accepts
    monkeypatch.setattr(program, "_planner_accepts", lambda name: name != "sample_columns" and accepts(name))
    old = plan(tmp_path, robots=2)
    assert new.t.size == old.t.size > 100
    for k, v in old.columns().items():
        assert np.array_equal(new.columns()[k], v), k
    assert np.array_equal(new.cap, old.cap) and new.limit_s == old.limit_s
    assert [b.row() for b in new.blocks] == [b.row() for b in old.blocks]


def test_samples_written_from_arc_lengths_are_the_planners_own(tmp_path):
    p = plan(tmp_path)
    moves = [b for b in p.blocks if b.kind == "contour"][0].moves
    locus = program.contour_locus(moves)
    locus = _core.blend_corners(locus, program._joint_tolerances(locus, moves, program.DEFAULT_CORNER_TOLERANCE_M))
    from servotraj import mintime
    from servotraj.machine import RobotLimits

    kw = dict(amax=1.0, robot_a=RobotLimits.scalar(1.0), robot_b=RobotLimits((2.0, 1.5), travel_m=((-1, 1), (-1, 1))),
              start_a=(0.1, 0.2), start_b=(0.3, -0.1))
    own = mintime.plan_along(locus, **kw)
    s_only = mintime.plan_along(locus, sample_columns=False, **kw)
    assert s_only.robot_a.shape[0] == 0 and np.array_equal(s_only.s, own.s)
    n = own.s.size
    cols = [np.full((n, 2), np.nan, order=order) for order in "CFC"]
    inp = _core.MintimeInput()
    inp.start_a_m, inp.start_b_m = [0.1, 0.2], [0.3, -0.1]
    _core.write_mintime_samples(locus, inp, list(own.split_a), own.s, *cols)
    assert own.split_a[0] != 0.5
    for got, want in zip(cols, (own.robot_a, own.robot_b, own.relative)):
        assert np.array_equal(got, want)
    # Rows of a program-length buffer, and the travel checked as the planner checks it.
    buf = [np.zeros((n + 5, 2), order=order) for order in "CFC"]
    _core.write_mintime_samples(locus, inp, list(own.split_a), own.s, *(b[3:3 + n] for b in buf))
    assert np.array_equal(buf[0][3:3 + n], own.robot_a) and not buf[0][:3].any() and not buf[0][3 + n:].any()
    inp.per_robot_limits = True
    inp.robot_b = RobotLimits((2.0, 1.5), travel_m=((-1, 1), (-0.103, 0))).to_core()
    with pytest.raises(_core.NoSolutionError, match="robot B leaves its y travel"):
        _core.write_mintime_samples(locus, inp, list(own.split_a), own.s, *cols)
    frozen = [np.zeros((n, 2)) for _ in range(3)]
    frozen[2].flags.writeable = False
    with pytest.raises(TypeError):  # a read-only buffer would be a copy: refused, not written in vain
        _core.write_mintime_samples(locus, inp, list(own.split_a), own.s, *frozen)


def test_a_block_leaving_the_travel_is_no_solution_naming_its_lines(tmp_path):
    # The travel is checked where the core writes the block's samples into the program's columns.
    from servotraj.errors import NoSolutionError

    path = write(tmp_path, PART)
    settings = program.SCHEMA.load(overrides={"": {"program": str(path)},
                                              "robot_a": {"travel": [[0.0, 0.155], [0.0, 1.0]]}})
    with pytest.raises(NoSolutionError, match=r"part\.ngc:\d+-\d+ \((contour|rapid)\): robot A leaves its x travel"):
        program.plan(settings)
    settings["robot_a"]["travel"] = [[0.0, 0.2], [0.0, 1.0]]
    assert program.plan(settings).robot_a[:, 0].max() <= 0.2


# Nearly collinear moves with a 6.3 um move between them (cncjs_tball-pocket.gcode lines 24295-24299):
# blending merges the tiny move (line 5) into a neighbour, and the blend across it runs from line 4
# well onto line 6, while its samples still carry line 4.
MERGED = """G21 G90
G0 X35.4948 Y-78.0831
G1 X35.6962 Y-77.5929 F1200
G1 X35.9037 Y-77.0935
G1 X35.9062 Y-77.0877
G1 X36.2542 Y-76.2624
G1 X36.4361 Y-75.8362
"""


def _distance_to_segment(p, a, b):
    a, b = np.asarray(a) * 1e-3, np.asarray(b) * 1e-3
    u = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.hypot(*(p - a - u * (b - a))))


def _unit_normal(a, b):
    """The unit normal of the move from a to b (the direction a sample is shifted off it)."""
    d = np.subtract(b, a)
    return np.array([-d[1], d[0]]) / np.hypot(*d)


def test_a_blend_across_a_merged_tiny_move_verifies_and_an_off_path_sample_on_it_fails(tmp_path):
    p = plan(tmp_path, text=MERGED, corner_tolerance=1e-5)
    cols = {k: v.copy() for k, v in p.columns().items()}
    s = jsonable(p.summary())
    assert verify_plan(cols, s).ok
    # The blend labelled line 4 reaches line 6: some of its samples are far from lines 4 and 5.
    on4 = np.nonzero(cols["line"] == 4)[0]
    far = [k for k in on4 if min(_distance_to_segment(np.array([cols["xc"][k], cols["yc"][k]]), a, b)
                                 for a, b in (((35.6962, -77.5929), (35.9037, -77.0935)),
                                              ((35.9037, -77.0935), (35.9062, -77.0877)))) > 1e-4]
    assert far, "no sample of line 4 beyond the merged move: the merge did not happen"
    assert all(_distance_to_segment(np.array([cols["xc"][k], cols["yc"][k]]), (35.9062, -77.0877),
                                    (36.2542, -76.2624)) <= 1e-5 * (1 + 1e-6) for k in far)
    # A sample on that blend moved 30 um across line 6 is off the path, whichever neighbour it is taken for.
    k = far[len(far) // 2]
    n = _unit_normal((35.9062, -77.0877), (36.2542, -76.2624))
    for c, j in (("xa", 0), ("ya", 1), ("xc", 0), ("yc", 1)):
        cols[c][k] += 3e-5 * n[j]
    bad = [c.name for c in verify_plan(cols, s).failures()]
    assert any("distance from its programmed move" in b for b in bad), bad


# Two tiny moves in a row (4.4 um and 5.8 um, cncjs_tball-pocket.gcode lines 36109-36114): blending
# may merge both into one line, so a sample carrying line 4 may lie beside line 6, inside the run.
RUN = """G21 G90
G0 X61.6984 Y-126.5925
G1 X61.6834 Y-126.5905 F1200
G1 X61.4310 Y-126.5608
G1 X61.4266 Y-126.5603
G1 X61.4208 Y-126.5598
G1 X61.2486 Y-126.5389
"""


def test_a_sample_beside_a_tiny_move_inside_a_merged_run_is_on_the_path_and_one_beyond_it_is_not(tmp_path):
    p = plan(tmp_path, text=RUN, corner_tolerance=2e-6)
    s = jsonable(p.summary())
    name = "sample distance from its programmed move, beyond the corner tolerance (m)"
    k = np.nonzero(p.columns()["line"] == 4)[0][-1]
    mid = 0.5e-3 * np.array([61.4266 + 61.4208, -126.5603 - 126.5598])  # line 6's middle: 2.9 um from lines 5 and 7
    n = _unit_normal((61.4266, -126.5603), (61.4208, -126.5598))
    for offset, ok in ((0.0, True), (1.5e-6, True), (4e-6, False)):
        cols = {c: v.copy() for c, v in p.columns().items()}
        cols["xc"][k], cols["yc"][k] = mid + offset * n
        (check,) = [c for c in verify_plan(cols, s).checks if c.name == name]
        assert check.ok == ok, (offset, check)


def test_step_lengths_in_two_threads_are_the_one_thread_ones():
    # A long program's step lengths are halved over two threads: the same bytes as one pass.
    rng = np.random.default_rng(7)
    n = program._HALVED_STEPS + 12345
    points = np.cumsum(rng.normal(scale=1e-5, size=(n, 2)), axis=0)
    one = np.diff(points[:, 0])
    np.hypot(one, np.diff(points[:, 1]), out=one)
    two = program._step_lengths(points)
    assert two.shape == one.shape
    assert two.tobytes() == one.tobytes()
    assert program._step_lengths(points[:3]).tobytes() == one[:2].tobytes()
    assert program._step_lengths(points[:1]).size == 0


def _jerk_steps_built_for_every_m(d, h, v_step, j):
    """_jerk_steps as it was: the steps built and summed for every m tried (quadratic in m)."""
    j = min(j, h, v_step)

    def steps(m, c):
        k = np.arange(1, m + 1, dtype=float)
        rise = np.minimum(np.minimum(k, m + 1 - k) * j, h)
        return np.cumsum(np.concatenate([rise, np.zeros(c), -rise[::-1]]))[:-1]

    m = 1
    while steps(m + 1, 1).max() <= v_step and steps(m, 1).sum() < d:
        m += 1
    c = 1
    while steps(m, c).sum() < d * (1 - 1e-12):
        c = max(c + 1, int(c * 1.5))
    prof = steps(m, c)
    return prof * (d / prof.sum())


def test_jerk_steps_found_in_linear_time_are_the_steps_built_for_every_m():
    # Random moves, and moves whose length or step cap is exactly a sum or largest step of the
    # built steps (where the closed form's rounding could tip a comparison): the same bytes.
    rng = np.random.default_rng(12)
    T = 0.001
    cases = []
    for _ in range(400):
        v = math.inf if rng.random() < 0.3 else 10 ** rng.uniform(-3, 0) * T
        cases.append((10 ** rng.uniform(-7, -2), 10 ** rng.uniform(-1, 1) * T * T, v, 10 ** rng.uniform(0, 4) * T ** 3))
    for _ in range(60):
        h, j = 10 ** rng.uniform(-1, 1) * T * T, 10 ** rng.uniform(0, 3) * T ** 3
        m = int(rng.integers(2, 60))
        k = np.arange(1, m + 1, dtype=float)
        rise = np.minimum(np.minimum(k, m + 1 - k) * min(j, h), h)
        built = np.cumsum(np.concatenate([rise, np.zeros(1), -rise[::-1]]))[:-1]
        total, top = float(built.sum()), float(built.max())
        cases += [(total, h, math.inf, j), (3 * total, h, top, j), (total, h, top, j)]
    for d, h, v, j in cases:
        assert program._jerk_steps(d, h, v, j).tobytes() == _jerk_steps_built_for_every_m(d, h, v, j).tobytes(), \
            (d, h, v, j)


def test_machine_speed_along_a_move():
    # Per axis the robots' limits add (one robot: its own) over the direction cosine; an arc: the least.
    from servotraj.gcode import Move

    line = Move(line=1, rapid=False, start=(0.0, 0.0, 0.0), end=(0.03, 0.04, 0.0))
    assert program.machine_speed_m_s(line, (0.3, 0.2), (0.1, 0.4), 2) == min(0.4 * 0.05 / 0.03, 0.6 * 0.05 / 0.04)
    assert program.machine_speed_m_s(line, (0.3, 0.2), (0.1, 0.4), 1) == min(0.3 * 0.05 / 0.03, 0.2 * 0.05 / 0.04)
    along_x = Move(line=2, rapid=False, start=(0.0, 0.0, 0.0), end=(0.03, 0.0, 0.01))
    assert program.machine_speed_m_s(along_x, (0.3, 0.2), (0.1, 0.4), 1) == 0.3
    arc = Move(line=3, rapid=False, start=(0.01, 0.0, 0.0), end=(0.0, 0.01, 0.0), center=(0.0, 0.0), ccw=True)
    assert program.machine_speed_m_s(arc, (0.3, 0.2), (0.1, 0.4), 2) == 0.4
    still = Move(line=4, rapid=False, start=(0.0, 0.0, 0.0), end=(0.0, 0.0, 0.01))
    assert program.machine_speed_m_s(still, (0.3, 0.2), (0.1, 0.4), 1) == math.inf


# Three contours between stops and rapids, of different lengths, so that two plan at once.
BLOCKS = """G21 G90
G0 X5 Y5
G1 Z-1 F600
G1 X30 Y5 F1500
G2 X35 Y10 I0 J5
G1 X35 Y30
G1 X20 Y32 F900
G0 Z5
G0 X0 Y40
G1 Z-1 F300
G1 X10 Y40 F1200
G1 X10 Y50
G1 X0 Y50
G1 X0 Y40
M0
G1 X3 Y43 F400
G3 X7 Y43 I2 J0
G1 X3 Y47 F2000
G0 X0 Y0
M30
"""


def test_blocks_planned_two_at_a_time_equal_the_blocks_planned_in_turn(tmp_path, monkeypatch):
    # With the samples written from the arc lengths, a block's plan does not depend on where it
    # starts: planned ahead from the machine's start positions, the program is the same to the bit.
    ahead = plan(tmp_path, BLOCKS, robots=2, contribution_min=0.35)
    assert sum(b.kind in ("contour", "rapid") for b in ahead.blocks) >= 5
    monkeypatch.setattr(program, "_independent_blocks", lambda m: False)
    in_turn = plan(tmp_path, BLOCKS, robots=2, contribution_min=0.35)
    assert ahead.t.size == in_turn.t.size > 1000
    for k, v in in_turn.columns().items():
        assert np.array_equal(ahead.columns()[k], v), k
    assert np.array_equal(ahead.cap, in_turn.cap) and ahead.limit_s == in_turn.limit_s
    assert [b.row() for b in ahead.blocks] == [b.row() for b in in_turn.blocks]
    assert [b.gap for b in ahead.blocks] == [b.gap for b in in_turn.blocks]
    assert ahead.warnings == in_turn.warnings
    assert ahead.feed_utilisation() == pytest.approx(in_turn.feed_utilisation(), rel=1e-15)


@pytest.mark.parametrize("independent", [True, False])
@pytest.mark.parametrize("locus_line, plan_line, error", [(16, 11, "NoSolutionError"), (11, 16, "InputError")])
def test_blocks_planned_ahead_fail_in_program_order(tmp_path, monkeypatch, independent, locus_line, plan_line, error):
    # Every block runs out of a budget of 1 ns; the error names the first, as when planned in turn.
    monkeypatch.setattr(program, "_independent_blocks", lambda m: independent)
    with pytest.raises(program.NoSolutionError, match=r"used up at line 2$"):
        plan(tmp_path, BLOCKS, time_budget=1e-9)
    # One block's Locus cannot be built, another's plan fails: the earlier block's error is raised.
    import functools

    from servotraj import mintime

    locus, planner = program.contour_locus, mintime.plan_along

    def bad_locus(moves):
        if moves[0].line == locus_line:
            raise InputError(f"line {locus_line}: no Locus")
        return locus(moves)

    @functools.wraps(planner)
    def bad_plan(loc, **kw):
        if kw["segment_max_speed_m_s"][0] == pytest.approx({11: 1200, 16: 400}[plan_line] / 60000):
            raise program.NoSolutionError("stalled")
        return planner(loc, **kw)

    monkeypatch.setattr(program, "contour_locus", bad_locus)
    monkeypatch.setattr(mintime, "plan_along", bad_plan)
    with pytest.raises((InputError, program.NoSolutionError)) as e:
        plan(tmp_path, BLOCKS)
    assert type(e.value).__name__ == error
    # A move the core refuses names the file and its line (plan_program prefixes the path).
    assert (f"part.ngc:{locus_line}: no Locus" if error == "InputError" else f":{plan_line}-") in str(e.value)
    import threading

    # No block's plan outlives the call that failed.
    assert not [t for t in threading.enumerate() if t.name.startswith("servotraj-block")]


def test_corner_reach_of_a_move_spanning_millions_of_steps_is_taken_in_chunks():
    """Regression (issue 12 item 8): a slow feed's move whose lines span more steps than a chunk
    made _corner_reach build a dozen temporaries of all its steps (684 MB for a FreeCAD engrave at
    F1.67); split into chunks, its figure is still the least distance from each corner."""
    from types import SimpleNamespace

    from servotraj.verify import program as vp

    def mv(line, start, end):
        return SimpleNamespace(line=line, start=start, end=end, center=None, rapid=False, corner_tolerance_m=None,
                               ccw=False)

    moves = [mv(1, (0.0, 0.0), (1.0, 0.0)), mv(2, (1.0, 0.0), (1.0, 1e-3))]
    geo = vp._Geometry(moves, 1e-5, True)
    n = 3 * (1 << 18) + 7  # one line's samples: more than a chunk of steps
    xc = np.linspace(0.0, 1.0 - 2e-6, n)
    yc = np.full(n, 3e-7)
    xc = np.append(xc, [1.0 - 1e-6, 1.0])
    yc = np.append(yc, [1e-4, 1e-3])
    line_int = np.append(np.ones(n, dtype=int), [2, 2])
    got = vp._corner_reach(geo, xc, yc, line_int)
    # brute force: every vertex's least distance to every step of the whole plan (both lines are neighbours)
    ax, ay, dx, dy = xc[:-1], yc[:-1], np.diff(xc), np.diff(yc)
    worst = -np.inf
    for (ex, ey), tol in zip(geo.end, geo.tol):
        u = np.clip(((ex - ax) * dx + (ey - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        worst = max(worst, float(np.min(np.hypot(ax + u * dx - ex, ay + u * dy - ey))) - tol)
    assert got == pytest.approx(worst, abs=1e-15)


def test_feed_utilisation_counts_feed_moves_only(tmp_path):
    # A rapid's cap column holds the machine's speed: counting its steps said a laser file whose every
    # feed line runs at F ran at 22 % of F. The feed line here runs at F but for its ends.
    text = "G21 G90\nG0 X200 Y0\nG1 X260 F600\nG0 X0 Y0\nM2\n"
    p = plan(tmp_path, text)
    use = p.feed_utilisation()
    assert use is not None and 0.97 < use <= 1.0 + 1e-6
    assert not any("of their F on average" in w for w in p.warnings)
    on = p.on_feed_move()
    assert on.any() and not on.all()
    assert set(np.unique(p.line[on]).astype(int)) == {3}


def test_a_move_the_core_refuses_names_the_file_when_the_program_is_read_as_a_locus(tmp_path, monkeypatch):
    # Regression (review): `servotraj mintime --locus FILE.nc` calls plan_program, not program.plan,
    # and only program.plan put the file's name before the core's "line N: ...".
    path = tmp_path / "part.ngc"
    path.write_text("G21 G90\nG1 X10 F600\nG1 X20 Y5\nM2\n")

    def refused(*_args, **_kw):
        raise InputError("line 3: no Locus (refused by the core)")

    monkeypatch.setattr(program, "contour_locus", refused)
    settings = program.SCHEMA.load(overrides={"": {"program": str(path)}})
    with pytest.raises(InputError, match=r"part\.ngc:3: no Locus") as e:
        program.plan_program(read_program(path, feeds_required=False), settings)
    assert str(e.value).startswith(str(path) + ":3:")


def _joined(p, rows):
    pieces = [{k: v.copy() for k, v in piece.items()} for piece in p.column_chunks(rows)]
    return {k: np.concatenate([piece[k] for piece in pieces]) for k in p.COLUMNS}, [len(x["t"]) for x in pieces]


def test_column_chunks_join_to_the_columns_whatever_the_piece_size(tmp_path):
    # trajectory.csv is written a piece at a time from the blocks' plans (issue 12 item 8: a 13 h
    # program's columns were 1.7 GB): any split of a block's rows writes the same doubles.
    p = plan(tmp_path)
    whole = p.columns()
    for rows in (1, 7, 1000):
        joined, sizes = _joined(p, rows)
        assert all(s == rows for s in sizes[:-1]) and sum(sizes) == p.samples == whole["t"].size
        for k in p.COLUMNS:
            assert np.array_equal(joined[k], whole[k]), (rows, k)


def test_summary_figures_and_plot_series_from_pieces_are_the_whole_columns(tmp_path, monkeypatch):
    # The summary's maxima and sums and the plots' thinned series come from one pass over pieces
    # of the samples (never held whole); pieces of 128 samples and windows of 64 steps give the
    # figures of the whole columns summed over the same windows.
    from servotraj.plots_program import speed_envelope

    monkeypatch.setattr(program, "CHUNK_ROWS", 128)
    monkeypatch.setattr(program, "_TAKE_ROWS", 64)
    monkeypatch.setattr("servotraj.plots_program.MAX_DRAWN", 50)
    p = plan(tmp_path)
    c = p.columns()
    T = p.machine.sample_time_s
    steps = np.hypot(np.diff(c["xc"]), np.diff(c["yc"]))
    speed = steps / T
    cap = p.cap
    finite = np.isfinite(cap[1:]) & (speed > 0)
    s = p.summary()
    assert s["max_speed_m_s"] == float(speed.max())
    assert s["max_speed_over_feed"] == float(np.max(speed[finite] / cap[1:][finite]))
    feed = np.isin(p.line, [mv.line for mv in p.program.moves if not mv.rapid and mv.moves_xy])
    cf = np.where(feed, cap, np.inf)
    step_cap = np.minimum(cf[1:], cf[:-1])
    ok = np.isfinite(step_cap) & (step_cap > 0)
    allowed = travelled = 0.0
    for i in range(0, steps.size, 64):
        o = ok[i:i + 64]
        allowed += float(step_cap[i:i + 64][o].sum())
        travelled += float(steps[i:i + 64][o].sum())
    assert s["feed_utilisation"] == travelled / (allowed * T)
    assert s["samples"] == c["t"].size and s["duration_s"] == c["t"][-1] - c["t"][0]
    stride, starts, fastest, slowest = speed_envelope(speed, max_drawn=50)
    got = p.plot_series()
    assert stride > 1 and got.stride == stride and np.array_equal(got.starts, starts)
    assert np.array_equal(got.fastest, fastest) and np.array_equal(got.slowest, slowest)
    assert np.array_equal(got.points, p.relative[np.append(starts, c["t"].size - 1)])
    assert np.array_equal(got.t, c["t"][1:][starts]) and np.array_equal(got.cap, cap[1:][starts])
    assert np.array_equal(got.feed, feed[1:][starts])


def test_a_block_leaving_its_travel_in_a_later_piece_is_named_as_a_whole_block(tmp_path, monkeypatch):
    # The travel is checked as the samples are written a piece at a time: a block that leaves it in
    # a piece other than its first still names the time from the block's start, as a whole block's
    # write does.
    from servotraj.errors import NoSolutionError

    settings = program.SCHEMA.load(overrides={"": {"program": str(write(tmp_path, PART))},
                                              "robot_a": {"travel": [[0.0, 0.155], [0.0, 1.0]]}})
    with pytest.raises(NoSolutionError) as whole:
        program.plan(settings)
    monkeypatch.setattr(program, "CHUNK_ROWS", 5)
    with pytest.raises(NoSolutionError) as pieces:
        program.plan(settings)
    assert "robot A leaves its x travel" in str(whole.value) and str(pieces.value) == str(whole.value)


def test_a_plan_failing_its_verification_writes_nothing(tmp_path, monkeypatch):
    # The streamed write verifies the samples before trajectory.csv is written: a plan that fails
    # (here: its summary claims a lower acceleration limit than it was planned under) leaves no
    # folder and nothing staged beside it.
    from servotraj.errors import NoSolutionError
    from servotraj.planner import write_verified

    p = plan(tmp_path)
    real = program.ProgramPlan.summary

    def tighter(self):
        s = real(self)
        s["limits"]["robot_a"]["amax_m_s2"] = [0.1, 0.1]
        return s

    monkeypatch.setattr(program.ProgramPlan, "summary", tighter)
    out = tmp_path / "out" / "plan"
    with pytest.raises(NoSolutionError, match="fails its independent verification, nothing written"):
        write_verified(out, p, plots=False)
    assert not out.exists() and (not out.parent.exists() or not list(out.parent.iterdir()))


def test_arc_lengths_kept_in_the_temporary_file_write_the_same_samples(tmp_path, monkeypatch):
    # A long program's arc lengths (one double a sample) are kept in a temporary file, not in memory
    # (issue 12 item 8): with every per-sample array spilled, the columns are the same doubles.
    from servotraj import spill

    whole = plan(tmp_path).columns()
    monkeypatch.setattr(spill, "SPILL_MIN_ITEMS", 1)
    p = plan(tmp_path)
    joined, _ = _joined(p, 7)
    for k in p.COLUMNS:
        assert np.array_equal(joined[k], whole[k]), k


def test_spilled_arrays_read_back_any_range():
    from servotraj.spill import Spill

    s = Spill()
    a = np.arange(300_000, dtype=float) * 0.5
    b = np.arange(200_000, dtype=float).reshape(-1, 2)
    ka, kb = s.keep(a), s.keep(b)
    small = s.keep(np.arange(10.0))
    assert isinstance(small, np.ndarray)
    for lo, hi in ((0, 1), (17, 99_999), (299_990, 300_000), (5, 5)):
        assert np.array_equal(ka[lo:hi], a[lo:hi])
    assert np.array_equal(ka[-1:], a[-1:]) and ka.size == a.size
    assert np.array_equal(kb[3:70_000], b[3:70_000])
    s.close()


def test_blocks_ahead_plans_two_large_blocks_one_after_the_other(monkeypatch):
    # Two blocks whose lower bounds of samples add up to more than IN_FLIGHT_SAMPLES are never
    # planned at once (the 13 h outline's two 5.7 M-sample contours took the peak over 500 MB);
    # small ones are, two at a time; every plan starts in program order.
    import threading
    import time

    from servotraj.blocks import Block

    monkeypatch.setattr(program, "IN_FLIGHT_SAMPLES", 100)
    lows = [10, 80, 80, 10, 10, 150, 5, 5]
    running, overlaps, started = [], [], []
    lock = threading.Lock()

    def prepare(block):
        return program._MotionBlock(block, None, np.zeros(0, dtype=int), [], {}, samples_low=lows[block.first_line])

    def solve(mb, a, b):
        with lock:
            started.append(mb.block.first_line)
            overlaps.append(tuple(sorted(running + [mb.block.first_line])))
            running.append(mb.block.first_line)
        time.sleep(0.05)
        with lock:
            running.remove(mb.block.first_line)
        return mb.block.first_line

    blocks = [Block("contour", i, i) for i in range(len(lows))]
    ahead = program._BlocksAhead(prepare, solve, (0.0, 0.0), (0.0, 0.0))
    try:
        ahead.start(list(enumerate(blocks)))
        assert [ahead.take(i)[1] for i in range(len(lows))] == list(range(len(lows)))
    finally:
        ahead.close()
    assert started == list(range(len(lows)))
    together = [o for o in overlaps if len(o) > 1]
    for o in together:
        assert sum(lows[i] for i in o) <= 100, o
    assert together, "small blocks are planned two at a time"
