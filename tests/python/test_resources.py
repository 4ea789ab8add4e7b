"""Bounded resources, through the CLI: the planners stop at their node, step and time budgets with a
message saying how far they got (exit 1, nothing written), and memory stays bounded on a path 100
times as long as the thesis's S (100 S copies chained forth and back in one G-code file).

Peak RSS is measured on a grandchild: a fresh Python runs the CLI and reports
resource.getrusage(RUSAGE_CHILDREN).ru_maxrss, so no earlier test's subprocess counts.
"""
import json
import re
import subprocess
import sys

import pytest

from servotraj import _core

#: Peak RSS bounds (MiB) for the 100x S runs. Measured on the development machine: coop 463 MiB
#: (73 MiB of which is the cooperative plan itself; the rest is the single-arm baselines and
#: plots over 134 000 samples), see the report of issue 6.
COOP_RSS_BOUND_MIB = 800
MINTIME_RSS_BOUND_MIB = 600


def s_chain_gcode(copies: int, radius_m: float = 0.01) -> str:
    """G-code (mm) of ``copies`` S loci (4.3) drawn forth and back: a path ``copies`` times as long
    as one S, that stays where one S is (each reversal is a sharp corner, passed at rest)."""
    segs = _core.make_s_locus(radius_m).segments
    lines = ["G21 G90 G17", f"G0 X{segs[0].start[0] * 1e3:.6f} Y{segs[0].start[1] * 1e3:.6f}"]
    for k in range(copies):
        forward = k % 2 == 0
        for sg in (segs if forward else list(reversed(segs))):
            a, b = (sg.start, sg.end) if forward else (sg.end, sg.start)
            ccw = (sg.sweep_rad > 0) == forward
            i, j = (sg.center[0] - a[0]) * 1e3, (sg.center[1] - a[1]) * 1e3
            lines.append(f"{'G3' if ccw else 'G2'} X{b[0] * 1e3:.6f} Y{b[1] * 1e3:.6f} I{i:.6f} J{j:.6f}")
    return "\n".join(lines) + "\n"


def peak_rss_mib(args, cwd) -> tuple:
    """Run ``python -m servotraj ARGS`` in a fresh interpreter; (returncode, stderr, peak RSS in MiB)."""
    probe = ("import json, resource, subprocess, sys\n"
             "r = subprocess.run([sys.executable, '-m', 'servotraj', *sys.argv[1:]], capture_output=True, text=True)\n"
             "print(json.dumps([r.returncode, r.stderr, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss]))\n")
    out = subprocess.run([sys.executable, "-c", probe, *map(str, args)], capture_output=True, text=True, cwd=cwd,
                         timeout=600)
    code, err, kib = json.loads(out.stdout)
    return code, err, kib / 1024.0


def test_s_chain_is_100_times_as_long(tmp_path):
    from servotraj.loci import load_locus

    p = tmp_path / "s100.nc"
    p.write_text(s_chain_gcode(100))
    locus = load_locus(str(p))
    assert locus.length == pytest.approx(100 * _core.make_s_locus(0.01).length, rel=1e-6)
    assert len(locus.corners()) == 99


def _one_line(r):
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    return lines[0]


def test_coop_node_budget_stops_and_says_how_far(cli, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[search]\nnode_budget = 300\n")
    r = cli("coop", "--config", cfg, "--out", tmp_path / "o")
    assert r.returncode == 1
    line = _one_line(r)
    assert re.search(r"node budget of 300 ran out; deepest level \d+ of 27 \(t = [0-9.]+ s of the cooperative "
                     r"trajectory\), \d+ nodes generated, \d+ fold-backs", line), line
    assert not (tmp_path / "o").exists()


def test_coop_time_budget_stops_and_says_how_far(cli, tmp_path):
    # A speed the arms cannot share on the S's bends (no split, but within the acceleration bound at
    # the start): the search thrashes until its time budget ends (about 3 s of CPU to exhaust the
    # tree at 0.05 m/s; at 0.06 the faster dead-state screen empties it in under 0.5 s).
    cfg = tmp_path / "c.toml"
    cfg.write_text("[cooperative]\nvmax = 0.05\n[search]\ntime_budget = 0.5\n")
    r = cli("coop", "--config", cfg, "--out", tmp_path / "o")
    assert r.returncode == 1
    line = _one_line(r)
    assert re.search(r"time budget of 0\.5 s ran out; deepest level \d+ of 22 .*\d+ nodes generated, \d+ fold-backs",
                     line), line
    assert not (tmp_path / "o").exists()


def test_coop_memory_stays_bounded_on_a_100x_longer_s(tmp_path):
    (tmp_path / "s100.nc").write_text(s_chain_gcode(100))
    (tmp_path / "c.toml").write_text('[cooperative]\nlocus = "s100.nc"\n')
    code, err, mib = peak_rss_mib(["coop", "--config", "c.toml", "--out", "plan", "--quiet"], tmp_path)
    assert code == 0, err
    print(f"coop, 100 S copies (7.85 m of path, 268 s): peak RSS {mib:.0f} MiB")
    assert mib < COOP_RSS_BOUND_MIB
    s = json.loads((tmp_path / "plan" / "summary.json").read_text())
    assert s["duration_s"] > 100 * 2.68


def test_mintime_budget_stops_and_says_how_far(cli, tmp_path):
    r = cli("mintime", "--budget", "300", "--no-plots", "--out", tmp_path / "o")
    assert r.returncode == 1
    line = _one_line(r)
    assert "budget" in line and re.search(r"\d", line), line
    assert not (tmp_path / "o").exists()


def test_mintime_time_budget_stops_and_says_how_far(cli, tmp_path):
    # The literal thesis variant with wide contribution bounds thrashes on the V (millions of fold-backs).
    cfg = tmp_path / "m.toml"
    cfg.write_text("locus = 'v'\namax = 0.2\nsample_time = 0.004\nvariant = 'thesis'\n"
                   "contribution_min = 0.1\ncontribution_max = 0.9\n")
    r = cli("mintime", "--config", cfg, "--time-budget", "0.5", "--no-plots", "--out", tmp_path / "o")
    assert r.returncode == 1
    line = _one_line(r)
    assert re.search(r"time budget of 0\.5 s ran out after \d+ path evaluations and \d+ fold-backs; got to "
                     r"s = [0-9.e-]+ m of 0\.110472 m \([0-9.]+%\)", line), line
    assert not (tmp_path / "o").exists()


def test_mintime_memory_stays_bounded_on_a_100x_longer_s(tmp_path):
    (tmp_path / "s100.nc").write_text(s_chain_gcode(100))
    code, err, mib = peak_rss_mib(["mintime", "--locus", "s100.nc", "--no-plots", "--out", "plan", "--quiet"],
                                  tmp_path)
    assert code == 0, err
    print(f"mintime, 100 S copies (7.85 m of path): peak RSS {mib:.0f} MiB")
    assert mib < MINTIME_RSS_BOUND_MIB
