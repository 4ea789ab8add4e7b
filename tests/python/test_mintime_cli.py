"""``servotraj mintime`` through the CLI, as a user runs it."""
import json

import numpy as np

from servotraj.io import read_csv


def test_writes_verified_plan_with_summary_and_plots(cli, tmp_path):
    out = tmp_path / "s2"
    r = cli("mintime", "--locus", "s", "--robots", "2", "--amax", "1", "--sample-time", "0.002", "--out", out)
    assert r.returncode == 0, r.stderr
    assert (out / "trajectory.csv").read_text().splitlines()[0] == "t,xa,ya,xb,yb,xc,yc"
    # No contribution.png: the default's 50/50 split is a flat line (issue 15), plotted only where it varies.
    assert not (tmp_path / "s2" / "contribution.png").exists()
    for png in ("trajectories.png", "tangential_velocity.png", "workspace.png"):
        assert (out / png).stat().st_size > 1000
    s = json.loads((out / "summary.json").read_text())
    for key in ("duration_s", "planning_time_s", "robots", "amax", "sample_time_s", "max_abs_accel",
                "contribution_min", "contribution_max", "max_path_deviation_m", "fold_backs", "limit_s",
                "optimality_gap", "planner", "limits"):
        assert key in s, key
    assert s["planner"] == "mintime" and s["robots"] == 2
    assert abs(s["optimality_gap"]) < 0.005
    assert s["optimality_gap"] == s["duration_s"] / s["limit_s"] - 1
    assert max(v for r in s["max_abs_accel"].values() for v in r.values()) <= 1.0 + 1e-9
    cols = read_csv(out / "trajectory.csv")
    assert cols["t"][-1] == s["duration_s"]
    v = cli("verify", out)
    assert v.returncode == 0, v.stdout + v.stderr


def test_single_robot_thesis_variant_from_a_config_file(cli, tmp_path):
    cfg = tmp_path / "v.toml"
    cfg.write_text('locus = "v"\namax = 0.5\nrobots = 1\nvariant = "thesis"\nplots = false\n')
    out = tmp_path / "v1"
    r = cli("mintime", "--config", cfg, "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["variant"] == "thesis" and s["robots"] == 1 and s["amax"] == 0.5
    cols = read_csv(out / "trajectory.csv")
    assert np.ptp(cols["xb"]) == 0 and np.ptp(cols["yb"]) == 0


def _refused(r, out, code=2):
    assert r.returncode == code, (r.stdout, r.stderr)
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()


def test_bad_inputs_exit_2_one_line_no_outputs(cli, tmp_path):
    out = tmp_path / "bad"
    for args in (["--amax", "0"], ["--amax", "-1"], ["--amax", "nan"], ["--sample-time", "inf"],
                 ["--sample-time", "0"], ["--locus", "nosuch"], ["--robots", "3"], ["--variant", "literal"]):
        r = cli("mintime", *args, "--out", out)
        _refused(r, out)
    bad_csv = tmp_path / "bad.csv"
    bad_csv.write_text("x,y\n0,0\n0.01,abc\n")
    r = cli("mintime", "--locus", bad_csv, "--out", out)
    _refused(r, out)
    assert "bad.csv" in r.stderr
    bad_gcode = tmp_path / "bad.nc"
    bad_gcode.write_text("G17 G21 G90\nG1 X0 Y0\nG5 X1 Y1 I0 J1 P1 Q1\n")
    r = cli("mintime", "--locus", bad_gcode, "--out", out)
    _refused(r, out)
    cfg = tmp_path / "c.toml"
    cfg.write_text("amax_typo = 1\n")
    r = cli("mintime", "--config", cfg, "--out", out)
    _refused(r, out)
    assert "amax_typo" in r.stderr


def test_budget_exhausted_exit_1_says_how_far(cli, tmp_path):
    out = tmp_path / "budget"
    r = cli("mintime", "--budget", "300", "--out", out)
    _refused(r, out, code=1)
    assert "got to s =" in r.stderr


def test_csv_polyline_with_fillet(cli, tmp_path):
    pts = tmp_path / "l.csv"
    pts.write_text("x,y\n0,0\n0.03,0\n0.03,0.02\n")
    out = tmp_path / "l"
    r = cli("mintime", "--locus", pts, "--fillet", "0.005", "--out", out, "--no-plots")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["stats"]["corner_stops"] == 0
    r = cli("mintime", "--locus", pts, "--out", tmp_path / "sharp", "--no-plots", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["stats"]["corner_stops"] == 1


def test_regression_rounded_gcode_arc_plans_and_verifies(cli, tmp_path):
    # End coordinates rounded to 0.1 um leave the arc's radii 2e-8 m apart; the arc used to end that far
    # from the next segment's start, and the plan failed its own check "ends at the locus end" (exit 1).
    p = tmp_path / "arc.nc"
    p.write_text("G21 G90 G17\nG0 X0 Y0\nG2 X0.8415 Y0.4597 I0.000 J1.000\n")
    out = tmp_path / "plan"
    r = cli("mintime", "--locus", p, "--robots", "1", "--sample-time", "0.004", "--no-plots", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    assert cli("verify", out).returncode == 0


def test_coarse_sample_time_keeps_every_chord_within_the_tolerance(cli, tmp_path):
    # Regression: at a coarse --sample-time the samples were on the S but the motion between them
    # cut across it (0.7 mm at T = 50 ms), and the plan still verified.
    out = tmp_path / "coarse"
    r = cli("mintime", "--locus", "s", "--sample-time", "0.05", "--no-plots", "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["chord_tolerance_m"] == 1e-5 and s["limits"]["chord_tolerance_m"] == 1e-5
    assert s["max_chord_deviation_m"] <= 1e-5 * (1 + 1e-9)
    v = cli("verify", out)
    assert v.returncode == 0, v.stdout + v.stderr
    assert "chord distance from the locus between samples" in v.stdout

    loose = tmp_path / "loose"
    r = cli("mintime", "--locus", "s", "--sample-time", "0.05", "--chord-tolerance", "0", "--no-plots",
            "--out", loose, "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["chord_tolerance_m"] is None and s["max_chord_deviation_m"] > 1e-4
    # The same check refuses the unbounded plan once its summary claims the tolerance.
    summary = json.loads((loose / "summary.json").read_text())
    summary["limits"]["chord_tolerance_m"] = 1e-5
    (loose / "summary.json").write_text(json.dumps(summary))
    v = cli("verify", loose)
    assert v.returncode == 1
    assert "FAIL chord distance from the locus between samples" in v.stdout
