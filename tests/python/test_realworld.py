"""Every real program of ../shared/realworld/gcode/ planned or refused as its README says.

The figures below are the README's (XY feed length, measured by two independent parsers; the
line and feature a correct reader refuses). The folder is not part of the repository: the tests
skip, saying so, where it is missing.
"""
import json
import time
from pathlib import Path

import pytest

from servotraj import program
from servotraj.errors import InputError
from servotraj.gcode import read_program
from servotraj.io import jsonable
from servotraj.verify import verify_plan

REALWORLD = Path(__file__).resolve().parents[2].parent / "shared" / "realworld" / "gcode"
pytestmark = pytest.mark.skipif(not REALWORLD.is_dir(), reason=f"no real G-code programs at {REALWORLD} "
                                                                 "(../shared/realworld/gcode beside the repository)")

# file: (XY feed length in m, what the output must say besides the plan)
TO_PLAN = {
    "cncjs_circle-inch.gcode": (0.0797966, None),
    "lcnc_cap.ngc": (0.238727, "assumed mm"),
    "lcnc_cds.ngc": (4.52257, None),
    "lcnc_arcspiral.ngc": (2.54142, None),
    "grbl_HSM_test.nc": (0.479073, "assumed mm"),
    "grbl_braid_cut2d.nc": (1.06842, None),
    "cncjs_tball-pocket.gcode": (8.85457, None),
    "lcnc_51MeanderAve.ngc": (4.42096, "G28"),
    "pcb2gcode_slots-milldrill-metric.ngc": (0.171518, None),
}
# file: (line, words the one-line message must hold)
TO_REFUSE = {
    "cncjs_full-circle-without-xyz.gcode": (11, ["G2", "no I, J or R"]),
    "lcnc_polar.ngc": (9, ["G81", "canned cycle"]),
    "lcnc_spiral.ngc": (8, ["O-word"]),
    "cncjs_helical-thread-milling.gcode": (5, ["G42"]),
    "cncjs_sample_slic3r.gcode": (12, ["G28", "axis E (line 19"]),
}
# Beyond these sizes the whole-program plan is left to the size test (below) and the benchmark.
SLOW = {"cncjs_tball-pocket.gcode"}


@pytest.mark.parametrize("name", sorted(TO_PLAN))
def test_feed_length_and_warnings_match_the_readme(name):
    prog = read_program(REALWORLD / name)
    length, note = TO_PLAN[name]
    assert prog.feed_length_m() == pytest.approx(length, rel=1e-4)
    if note:
        assert any(note in w for w in prog.warnings), prog.warnings


@pytest.mark.parametrize("name", sorted(TO_REFUSE))
def test_refused_at_the_readme_line_naming_the_feature(name):
    line, words = TO_REFUSE[name]
    with pytest.raises(InputError) as e:
        read_program(REALWORLD / name)
    msg = str(e.value)
    assert msg.startswith(f"{REALWORLD / name}:{line}: "), msg
    for w in words:
        assert w in msg
    assert "\n" not in msg


@pytest.mark.parametrize("name", sorted(TO_REFUSE))
def test_refused_by_the_cli_exit_2_nothing_written(cli, tmp_path, name):
    out = tmp_path / "out"
    r = cli("mintime", "--locus", REALWORLD / name, "--out", out)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert f"{name}:{TO_REFUSE[name][0]}:" in r.stderr
    assert not out.exists()


def _plan(name, **overrides):
    s = program.SCHEMA.load(overrides={"": {"program": str(REALWORLD / name), **overrides}})
    return program.plan(s)


@pytest.mark.parametrize("name", sorted(set(TO_PLAN) - SLOW))
def test_planned_whole_and_verified(name):
    p = _plan(name)
    summary = jsonable(p.summary())
    report = verify_plan(p.columns(), summary)
    assert report.ok, report.text()
    blocks = summary["program"]["blocks"]
    assert blocks[0]["first_line"] <= blocks[-1]["last_line"]
    # The plan covers the whole program: every feed move's line has its samples or lies within a step.
    assert summary["program"]["feed_length_m"] == pytest.approx(TO_PLAN[name][0], rel=1e-4)
    _check_certificate(summary)


def _check_certificate(summary):
    # The certificate is a lower bound for the sampled plan (docs/verify.md), block by block and for
    # the whole program, and the plan stays within the 0.5% of it.
    assert 0.0 <= summary["optimality_gap"] <= 0.005, summary["optimality_gap"]
    assert summary["duration_s"] >= summary["limit_s"]
    below = [(b["kind"], b["first_line"], b["duration_s"], b["limit_s"]) for b in summary["program"]["blocks"]
             if b["duration_s"] < b["limit_s"] - 1e-9]
    assert not below, below


def test_meander_plans_to_line_900_and_says_why_it_stops():
    p = _plan("lcnc_51MeanderAve.ngc")
    assert p.program.ended_at_line == 901
    # Moves up to line 900; the last sample is the program's end (M30 on line 901), at rest.
    assert int(p.line[:-1].max()) <= 900 and p.blocks[-1].kind == "end" and p.blocks[-1].first_line == 901
    assert any("line 901: G28" in w for w in p.warnings)


def test_size_test_tball_pocket(tmp_path):
    # 40 265 G1 lines, 2 013 of them below a micrometre: read, planned whole and verified.
    # The budget bounds the test's time; the 2 s goal itself is measured by bench/program.py.
    start = time.perf_counter()
    p = _plan("cncjs_tball-pocket.gcode", time_budget=120.0)
    elapsed = time.perf_counter() - start
    summary = jsonable(p.summary())
    report = verify_plan(p.columns(), summary)
    assert report.ok, report.text()
    assert summary["program"]["counts"]["feed_moves"] > 40_000
    _check_certificate(summary)
    (tmp_path / "tball.json").write_text(json.dumps({"planning_s": elapsed, "cycle_s": p.duration_s}))
