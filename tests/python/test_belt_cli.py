"""``servotraj belt`` through the command line: outputs, verification, bad input."""
import json
import math

import numpy as np
import pytest

from servotraj.io import read_csv


def test_defaults_write_trajectory_summary_and_plots(cli, tmp_path):
    out = tmp_path / "belt"
    r = cli("belt", "--out", out)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["load_error.png", "load_tracking.png", "motor.png",
                                                     "summary.json", "trajectory.csv"]
    assert (out / "trajectory.csv").read_text().splitlines()[0] == "t,r,u,theta_m,theta_l"
    s = json.loads((out / "summary.json").read_text())
    assert s["planner"] == "belt"
    assert s["duration_s"] == pytest.approx(math.pi / 24 + 24 / 4314, rel=1e-14)
    assert set(s["params"]) >= {"Kp", "Kv", "KL", "DL", "JM", "JL", "gamma", "vmax", "amax", "sample_time"}
    for name in ("compensated", "uncompensated"):
        assert set(s[name]) >= {"duration_s", "max_tracking_error_rad", "overshoot_rad", "residual_vibration_rad",
                                "settling_time_s", "motor_velocity_spike_rad_s"}
    cols = read_csv(out / "trajectory.csv")
    assert cols["t"][-1] >= s["duration_s"] + 1.0 - 2e-4  # runs past the move to show the settling
    assert abs(cols["theta_l"][-1] - math.pi) < 1e-4
    v = cli("verify", out)
    assert v.returncode == 0 and "verified" in v.stdout


def test_flags_reach_the_plan(cli, tmp_path):
    out = tmp_path / "p"
    r = cli("belt", "--distance", "-0.5", "--vmax", "10", "--amax", "1000", "--gamma", "200",
            "--sample-time", "2.5e-4", "--no-plots", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""
    s = json.loads((out / "summary.json").read_text())
    assert s["duration_s"] == pytest.approx(0.5 / 10 + 10 / 1000, rel=1e-14)
    assert (s["params"]["gamma"], s["params"]["sample_time"]) == (200.0, 2.5e-4)
    cols = read_csv(out / "trajectory.csv")
    assert np.allclose(np.diff(cols["t"]), 2.5e-4)


def test_shaper_and_jerk_flags(cli, tmp_path):
    r = cli("belt", "--shaper", "ei", "--jerk", "3e6", "--no-plots", "--json", "--out", tmp_path / "s")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["input"] == "shaper:ei" and s["profile"] == "scurve" and "shaped" in s
    assert s["duration_s"] == pytest.approx(math.pi / 24 + 24 / 4314 + 4314 / 3e6, rel=1e-14)


def test_config_file_and_zero_distance(cli, tmp_path, repo):
    r = cli("belt", "--config", repo / "configs" / "belt.toml", "--distance", "0", "--no-plots",
            "--out", tmp_path / "z")
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "z" / "summary.json").read_text())
    assert s["duration_s"] == 0.0 and s["compensated"]["settling_time_s"] == 0.0


def test_demo_includes_belt(cli, tmp_path):
    r = cli("demo", "--quiet", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "belt" / "summary.json").read_text())["planner"] == "belt"


BAD_FLAGS = [
    (["--vmax", "0"], "--vmax"),
    (["--vmax", "-3"], "--vmax"),
    (["--amax", "nan"], "--amax"),
    (["--amax", "inf"], "--amax"),
    (["--gamma", "-130"], "--gamma"),
    (["--sample-time", "0"], "--sample-time"),
    (["--sample-time", "2e-3"], "too coarse"),
    (["--distance", "inf"], "--distance"),
    (["--jerk", "-1"], "--jerk"),
    (["--shaper", "zvdd"], "--shaper"),
]


@pytest.mark.parametrize("flags, fragment", BAD_FLAGS)
def test_bad_flags_one_line_exit_2_nothing_written(cli, tmp_path, flags, fragment):
    out = tmp_path / "out"
    r = cli("belt", *flags, "--out", out)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == []


BAD_CONFIGS = [
    ("[model]\nJM = 0\n", "[model] JM: must be > 0"),
    ("[model]\nKp = -15\n", "[model] Kp: must be > 0"),
    ("[model]\nKL = nan\n", "[model] KL: must be finite"),
    ("[model]\nJL = 'heavy'\n", "[model] JL: expected a number"),
    ("[simulation]\nsample_time = 0.01\n", "too coarse"),
    ("[move]\nspeed = 3\n", "unknown key [move] speed"),
    ("[belt]\nx = 1\n", "unknown table belt"),
    ("[move\nvmax = 3\n", "malformed TOML"),
]


@pytest.mark.parametrize("text, fragment", BAD_CONFIGS)
def test_bad_configs_one_line_exit_2_nothing_written(cli, tmp_path, text, fragment):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    out = tmp_path / "out"
    r = cli("belt", "--config", cfg, "--out", out)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]
