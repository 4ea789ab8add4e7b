"""Jerk limits in ``servotraj mintime`` (issue 13): the --jerk flag, the [robot_a]/[robot_b] jerk
keys, the certificate jerk_limit_s, verify's third-difference checks and the refusals."""
import json

import numpy as np
import pytest

from servotraj import mintime
from servotraj.errors import InputError
from servotraj.io import read_csv
from servotraj.loci import load_locus, locus_spec
from servotraj.machine import RobotLimits
from servotraj.verify import verify_plan
from servotraj.verify.mintime import third_differences


def _max_third_difference(cols, robot, T):
    p = np.column_stack([cols[f"x{robot}"], cols[f"y{robot}"]])
    return float(np.max(np.abs(third_differences(p, T))))


def test_cli_jerk_flag_plans_verifies_and_certifies(cli, tmp_path):
    out = tmp_path / "s1"
    r = cli("mintime", "--locus", "s", "--robots", "1", "--jerk", "50", "--corner-tolerance", "0", "--no-plots",
            "--out", out)
    assert r.returncode == 0, r.stderr
    assert "jerk-limited" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["limits"]["jerk"] == 50.0 and s["limits"]["relative_jerk_m_s3"] == [50.0, 50.0]
    # limit_s stays the acceleration-only bound; jerk_limit_s is tighter and the gap is against it.
    assert s["limit_s"] < s["jerk_limit_s"] <= s["duration_s"]
    assert s["optimality_gap"] == pytest.approx(s["duration_s"] / s["jerk_limit_s"] - 1)
    cols = read_csv(out / "trajectory.csv")
    assert _max_third_difference(cols, "a", 0.002) <= 50.0 * (1 + 1e-9)
    assert max(v for r in s["max_abs_jerk"].values() for v in r.values()) <= 50.0 * (1 + 1e-9)
    v = cli("verify", out)
    assert v.returncode == 0, v.stdout + v.stderr
    assert "third difference|/T^3 of x of robot A" in v.stdout


def test_two_robots_from_toml_keys_give_twice_the_jerk(cli, tmp_path):
    cfg = tmp_path / "j.toml"
    cfg.write_text('locus = "s"\nplots = false\ncorner_tolerance = 0.0\n'
                   '[robot_a]\njerk = [50.0, 50.0]\n[robot_b]\njerk = [50.0, 50.0]\n')
    out = tmp_path / "s2"
    r = cli("mintime", "--config", cfg, "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["limits"]["relative_jerk_m_s3"] == [100.0, 100.0]
    assert s["limits"]["robot_a"]["jerk_m_s3"] == [50.0, 50.0]
    cols = read_csv(out / "trajectory.csv")
    for robot in "ab":
        assert _max_third_difference(cols, robot, 0.002) <= 50.0 * (1 + 1e-9)
    assert cli("verify", out).returncode == 0


def test_corner_tolerance_smooths_the_curvature_jump_within_it(cli, tmp_path):
    """Issue 13's goal: the S at jerk 200 with 50 um of tolerance at least 5% faster than exact stops."""
    runs = {}
    for tol in ("0", "5e-5"):
        out = tmp_path / f"s{tol}"
        r = cli("mintime", "--locus", "s", "--robots", "1", "--jerk", "200", "--corner-tolerance", tol,
                "--no-plots", "--out", out, "--json")
        assert r.returncode == 0, r.stderr
        runs[tol] = json.loads(r.stdout)
        v = cli("verify", out)
        assert v.returncode == 0, v.stdout + v.stderr
    assert runs["5e-5"]["limits"]["curvature_tolerance_m"] == 5e-5
    assert runs["5e-5"]["max_path_deviation_m"] <= 5e-5
    assert runs["5e-5"]["duration_s"] <= 0.95 * runs["0"]["duration_s"]


def test_no_jerk_keeps_the_summary_as_before():
    locus = load_locus("s", 0.0)
    plain = mintime.plan_along(locus, robots=1)
    zero = mintime.plan_along(locus, robots=1, jerk=0.0)
    assert np.array_equal(plain.s, zero.s)
    a, b = plain.summary(), zero.summary()
    a.pop("planning_time_s"), b.pop("planning_time_s")
    assert a == b
    assert "jerk_limit_s" not in zero.summary() and "jerk" not in zero.summary()["limits"]


def test_verify_refuses_a_plan_over_its_jerk_limit():
    locus = load_locus("s", 0.0)
    p = mintime.plan_along(locus, robots=1, jerk=50.0)
    summary = p.summary(locus_spec("s", 0.0))
    assert verify_plan(p.columns(), summary).ok
    summary["limits"]["jerk"] = 10.0  # the same samples against a lower limit
    report = verify_plan(p.columns(), summary)
    assert not report.ok
    assert any("third difference" in f.line() for f in report.failures())


def test_acceleration_only_plan_breaks_the_jerk_limit():
    """What the issue is about: the bang-bang plan's third differences are about 2 amax / T."""
    locus = load_locus("s", 0.0)
    p = mintime.plan_along(locus, robots=1)
    assert float(np.max(np.abs(third_differences(p.robot_a, p.sample_time_s)))) > 200.0


@pytest.mark.parametrize("args, key", [
    (["--jerk", "-1"], "jerk"),
    (["--jerk", "nan"], "jerk"),
    (["--jerk", "abc"], "jerk"),
    (["--jerk", "50", "--variant", "thesis"], "jerk"),
])
def test_bad_jerk_values_exit_2_naming_the_key(cli, tmp_path, args, key):
    r = cli("mintime", "--locus", "s", "--no-plots", "--out", tmp_path / "x", *args)
    assert r.returncode == 2, r.stdout + r.stderr
    assert key in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x").exists()


def test_bad_robot_jerk_key_exits_2(cli, tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text('locus = "s"\n[robot_a]\njerk = [50.0, 0.0]\n')
    r = cli("mintime", "--config", cfg, "--out", tmp_path / "x")
    assert r.returncode == 2 and "[robot_a] jerk" in r.stderr, r.stderr


def test_robot_limits_jerk_validation():
    with pytest.raises(InputError, match="jerk_m_s3"):
        RobotLimits((1.0, 1.0), jerk_m_s3=(0.0, 1.0))
    assert "jerk_m_s3" not in RobotLimits((1.0, 1.0)).summary()
    assert RobotLimits((1.0, 1.0), jerk_m_s3=(5.0, float("inf"))).summary()["jerk_m_s3"] == [5.0, None]


@pytest.mark.parametrize("spec, amax, jerk, T, robots", [("s", 2.00001, 447.8762708613779, 0.02, 1),
                                                        ("v", 1.5, 271.50612832336054, 0.01, 2),
                                                        ("s", 5.0, 373.45655558644364, 0.02, 1)])
def test_chord_between_coarse_samples_stays_within_tolerance_where_the_speed_peaks_inside_a_period(
        spec, amax, jerk, T, robots):
    """Regression: the speed caps (chord tolerance, feeds) were held at the periods' ends only; where
    s'' changes sign inside a period the speed peaks between them, and the chord reached 1.35e-5 m
    against the 1e-5 m bound (found by the property test)."""
    locus = load_locus(spec)
    p = mintime.plan_along(locus, amax=amax, jerk=jerk, sample_time=T, robots=robots, time_budget=5.0)
    report = verify_plan(p.columns(), p.summary(locus_spec(spec)))
    assert report.ok, [f.line() for f in report.failures()]


def test_speed_between_coarse_samples_stays_within_the_arcs_curvature_speed_limit(tmp_path):
    """Regression: on a 1 mm circle at T = 5 ms a period turns some 0.4 rad, and the planner held
    the acceleration box's curvature speed limit at the samples only; between them the normal passed
    an axis direction, where the limit dips, and the chords ran 0.27% over it (property test)."""
    program = tmp_path / "circle.nc"
    program.write_text("G21 G90 G17\nG0 X0 Y0\nG2 X0.0000 Y0.0000 I0.000 J1.000\n")
    locus = load_locus(str(program), 0.0)
    p = mintime.plan_along(locus, amax=3.0, jerk=325.0, sample_time=0.005, robots=1, time_budget=5.0)
    report = verify_plan(p.columns(), p.summary(locus_spec(str(program), 0.0)))
    assert report.ok, [f.line() for f in report.failures()]


def test_two_robot_s_within_one_percent_of_the_reference_and_verifies():
    """Issue 13's goal: the S, two robots with 1 m/s^2 and 50 m/s^3 each (relative 2 and 100), within
    1% of the NLP optimum 0.7165 s. Regression: the greedy law planned the S's second half (leaving
    rest on an axis-aligned tangent, resting on a diagonal) two periods slower than its mirror-image
    first half, 0.7240 s; the time-reversed plan of the reversed piece is kept where shorter."""
    locus = load_locus("s", 0.0)
    lim = RobotLimits((1.0, 1.0), vmax_m_s=(0.25, 0.25), jerk_m_s3=(50.0, 50.0))
    p = mintime.plan_along(locus, amax=1.0, sample_time=0.002, robots=2, robot_a=lim, robot_b=lim)
    assert p.duration_s <= 0.7237
    report = verify_plan(p.columns(), p.summary(locus_spec("s", 0.0)))
    assert report.ok, [f.line() for f in report.failures()]
