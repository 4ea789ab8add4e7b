"""report/jerk_figure.py: acceleration and jerk against time for two mintime plan folders."""
import numpy as np
from PIL import Image

from servotraj import cli
from servotraj.io import read_plan
from servotraj.report.jerk_figure import jerk_figure, jerk_limit_of, sampled_derivatives


def _plan(tmp_path, name, amax):
    cfg = tmp_path / f"{name}.toml"
    cfg.write_text(f'locus = "s"\namax = {amax}\nrobots = 1\nplots = false\n')
    out = tmp_path / name
    assert cli.main(["mintime", "--config", str(cfg), "--out", str(out), "--quiet"]) == 0
    return read_plan(out)


def test_figure_of_two_plan_folders_is_written(tmp_path):
    first, second = _plan(tmp_path, "fast", 1.0), _plan(tmp_path, "slow", 0.5)
    png = jerk_figure(first, second, tmp_path / "fig" / "jerk.png")
    assert png.is_file()
    with Image.open(png) as im:
        assert im.size[0] > 600 and im.size[1] > 400
    # The bang-bang plan's acceleration flips within a sample: jerk needles of about 2 amax / T.
    summary, cols = first
    T = summary["limits"]["sample_time_s"]
    a, j = sampled_derivatives(np.asarray(cols["xa"], float), T)
    assert np.max(np.abs(a)) <= 1.0 + 1e-6
    assert np.max(np.abs(j)) > 0.5 / T


def test_sampled_derivatives_are_the_differences_at_rest_outside():
    T = 0.1
    x = np.array([0.0, 0.0, 0.01, 0.04, 0.09])
    a, j = sampled_derivatives(x, T)
    assert len(a) == len(j) == len(x)
    assert np.allclose(a, [0.0, 1.0, 2.0, 2.0, -5.0])
    assert np.allclose(j, np.diff(np.concatenate([[0.0], a])) / T)


def test_jerk_limit_is_read_from_the_robot_or_the_limits():
    assert jerk_limit_of({"limits": {"robot_a": {"jerk_m_s3": [200.0, 150.0]}}}) == 200.0
    assert jerk_limit_of({"limits": {"jerk": 50}}) == 50.0
    assert jerk_limit_of({"limits": {"jerk": 0}}) is None
    assert jerk_limit_of({"limits": {}}) is None
