"""The reliability probe's defects (issue 15, D1-D16) and the day-to-day items, each through the CLI,
each test named by the symptom it guards against."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from servotraj.io import MANIFEST


def _names(folder: Path):
    return sorted(p.name for p in folder.iterdir())


def _one_error_line(r, command, fragment):
    assert "Traceback" not in r.stderr, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"servotraj {command}: error: ") and fragment in lines[0], lines[0]


RECT_MM = "x,y\n0,0\n60,0\n60,40\n0,40\n0,0\n"


# ---- item 4, D1, D8, D9, D15: the output folder ----------------------------------------------

def test_stale_plots_of_an_earlier_plan_do_not_survive_a_rerun(cli, tmp_path):
    out = tmp_path / "plan"
    assert cli("mintime", "--locus", "s", "--quiet", "--out", out).returncode == 0
    assert any(n.endswith(".png") for n in _names(out))
    r = cli("mintime", "--locus", "v", "--amax", "0.5", "--no-plots", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    assert _names(out) == [MANIFEST, "summary.json", "trajectory.csv"]
    assert json.loads((out / "summary.json").read_text())["locus"]["locus"] == "v"
    assert _names(tmp_path) == ["plan"]  # no staging or old folder beside it


def test_out_holding_user_files_is_refused_unless_force(cli, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    r = cli("belt", "--no-plots", "--out", out)
    assert r.returncode == 2
    _one_error_line(r, "belt", "holds files servotraj did not write (notes.txt)")
    assert _names(out) == ["notes.txt"]
    r = cli("belt", "--no-plots", "--quiet", "--force", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "notes.txt" not in _names(out) and (out / "summary.json").is_file()


def test_out_dot_does_not_delete_a_user_folder_named_summary_json(cli, tmp_path):
    (tmp_path / "summary.json").mkdir()
    (tmp_path / "summary.json" / "keep.txt").write_text("x")
    r = cli("belt", "--no-plots", "--out", ".", cwd=tmp_path)
    assert r.returncode == 2
    _one_error_line(r, "belt", "current folder")
    assert (tmp_path / "summary.json" / "keep.txt").read_text() == "x"


def test_empty_out_is_refused_instead_of_writing_into_the_current_folder(cli, tmp_path):
    r = cli("belt", "--no-plots", "--out", "", cwd=tmp_path)
    assert r.returncode == 2
    _one_error_line(r, "belt", "--out: empty")
    assert _names(tmp_path) == []


def test_a_250_character_out_name_works(cli, tmp_path):
    out = tmp_path / ("p" * 250)
    r = cli("belt", "--no-plots", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    assert (out / "trajectory.csv").is_file() and _names(tmp_path) == [out.name]


@pytest.mark.parametrize("kind", ["dangling", "loop"])
def test_symlink_out_is_one_line_not_a_traceback(cli, tmp_path, kind):
    link = tmp_path / "out"
    link.symlink_to(tmp_path / "nowhere" if kind == "dangling" else link)
    r = cli("belt", "--no-plots", "--out", link)
    assert r.returncode == 2
    _one_error_line(r, "belt", "symbolic link")


def test_concurrent_writers_leave_one_whole_plan_that_verifies(cli, tmp_path):
    out = tmp_path / "plan"
    env = dict(os.environ)
    procs = [subprocess.Popen([sys.executable, "-m", "servotraj", "belt", "--no-plots", "--quiet", "--distance", d,
                               "--out", str(out)], stderr=subprocess.PIPE, text=True, env=env)
             for d in ("1", "2", "3")]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    r = cli("verify", out)
    assert r.returncode == 0, r.stdout
    assert _names(tmp_path) == ["plan"]


def test_sigterm_while_planning_leaves_no_staging_folder(tmp_path):
    out = tmp_path / "plan"
    # About 1.6 million samples: seconds of planning, verifying and writing.
    p = subprocess.Popen([sys.executable, "-m", "servotraj", "mintime", "--chord-tolerance", "3e-14",
                          "--out", str(out)], stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    time.sleep(1.5)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 143, err
    assert "Traceback" not in err and err.strip().splitlines()[-1] == "servotraj mintime: terminated"
    assert _names(tmp_path) == []


def test_ctrl_c_during_the_core_acts_at_once_with_one_line_and_exit_130(tmp_path):
    # About 1.6 million samples: seconds of planning in the core, then as long again verifying.
    p = subprocess.Popen([sys.executable, "-m", "servotraj", "mintime", "--no-plots", "--chord-tolerance", "3e-14",
                          "--out", str(tmp_path / "plan")], stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    time.sleep(1.5)
    p.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    _, err = p.communicate(timeout=300)
    waited = time.monotonic() - t0
    assert p.returncode == 130 and err.strip() == "servotraj mintime: interrupted", err
    assert waited < 3.0, waited  # not when the core returns
    assert _names(tmp_path) == []


def test_ctrl_c_while_the_core_plans_coop_in_the_main_thread_exits_130_at_once(tmp_path):
    """D4 for a core call made from the main thread: the core's own interrupt poll runs the handler."""
    cfg = tmp_path / "long.toml"
    cfg.write_text("[cooperative]\nsample_time = 0.0002\n[search]\ngrid = 101\nnode_budget = 100000000\n"
                   "time_budget = 600.0\n")  # some 10 s of core work: search, samples, baselines
    p = subprocess.Popen([sys.executable, "-m", "servotraj", "coop", "--no-plots", "--config", str(cfg),
                          "--out", str(tmp_path / "plan")], stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    time.sleep(2.0)
    assert p.poll() is None, "the plan ended before the interrupt: make it longer"
    p.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    _, err = p.communicate(timeout=300)
    waited = time.monotonic() - t0
    assert p.returncode == 130 and err.strip() == "servotraj coop: interrupted", err
    assert waited < 3.0, waited
    assert _names(tmp_path) == ["long.toml"]


# ---- D3, D16: budgets before planning --------------------------------------------------------

def test_chord_tolerance_1e_15_is_refused_before_planning(cli, tmp_path):
    t0 = time.monotonic()
    r = cli("mintime", "--chord-tolerance", "1e-15", "--out", tmp_path / "p")
    assert r.returncode == 2 and time.monotonic() - t0 < 60
    _one_error_line(r, "mintime", "more than 2000000")


def test_belt_sample_time_1e_7_is_refused_before_simulating(cli, tmp_path):
    r = cli("belt", "--sample-time", "1e-7", "--out", tmp_path / "p")
    assert r.returncode == 2
    _one_error_line(r, "belt", "more than 2000000")


def test_a_time_budget_of_0_0001_s_is_not_met_silently(cli, tmp_path):
    r = cli("mintime", "--time-budget", "0.0001", "--no-plots", "--out", tmp_path / "p")
    assert r.returncode == 1
    _one_error_line(r, "mintime", "more than time_budget")


# ---- D5: reads -------------------------------------------------------------------------------

def test_fifo_locus_is_refused_without_hanging(cli, tmp_path):
    fifo = tmp_path / "locus.csv"
    os.mkfifo(fifo)
    r = cli("mintime", "--locus", fifo, "--out", tmp_path / "p", timeout=60)
    assert r.returncode == 2
    _one_error_line(r, "mintime", "not a regular file")


def test_fifo_config_is_refused_without_hanging(cli, tmp_path):
    fifo = tmp_path / "c.toml"
    os.mkfifo(fifo)
    r = cli("belt", "--config", fifo, "--out", tmp_path / "p", timeout=60)
    assert r.returncode == 2
    _one_error_line(r, "belt", "not a regular file")


def test_dev_zero_behind_a_csv_symlink_is_refused(cli, tmp_path):
    (tmp_path / "zero.csv").symlink_to("/dev/zero")
    r = cli("mintime", "--locus", tmp_path / "zero.csv", "--out", tmp_path / "p", timeout=60)
    assert r.returncode == 2
    _one_error_line(r, "mintime", "not a regular file")


def test_a_200_mb_csv_is_refused_unread(cli, tmp_path):
    big = tmp_path / "big.csv"
    with open(big, "wb") as f:
        f.truncate(200 * 2 ** 20)  # sparse: the size is what is checked
    t0 = time.monotonic()
    r = cli("mintime", "--locus", big, "--out", tmp_path / "p", timeout=60)
    assert r.returncode == 2 and time.monotonic() - t0 < 30
    _one_error_line(r, "mintime", "more than the 32 MB")


# ---- D11, D12: nesting and I/O errors --------------------------------------------------------

def test_deeply_nested_toml_is_one_line_not_a_recursion_error(cli, tmp_path):
    (tmp_path / "c.toml").write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    r = cli("belt", "--config", tmp_path / "c.toml", "--out", tmp_path / "p")
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and len(r.stderr.splitlines()) == 1, r.stderr


def test_deeply_nested_summary_is_one_line_not_a_recursion_error(cli, tmp_path):
    out = tmp_path / "p"
    assert cli("belt", "--no-plots", "--quiet", "--out", out).returncode == 0
    (out / "summary.json").write_text("[" * 100000 + "]" * 100000)
    r = cli("verify", out)
    assert r.returncode == 2
    _one_error_line(r, "verify", "nested too deeply")


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize("args", [["verify", "{plan}"], ["verify", "{plan}", "--json"],
                                  ["belt", "--no-plots", "--json", "--out", "{other}"]])
def test_output_to_dev_full_is_an_io_error_not_a_violation(tmp_path, args):
    plan = tmp_path / "plan"
    subprocess.run([sys.executable, "-m", "servotraj", "belt", "--no-plots", "--quiet", "--out", str(plan)], check=True)
    argv = [a.replace("{plan}", str(plan)).replace("{other}", str(tmp_path / "other")) for a in args]
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "servotraj", *argv], stdout=full, stderr=subprocess.PIPE, text=True)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    errors = [line for line in r.stderr.splitlines() if ": error: " in line]  # the belt also warns about u
    assert len(errors) == 1 and "cannot write (standard output): No space left on device" in errors[0], r.stderr


# ---- D13, item 7: numbers --------------------------------------------------------------------

@pytest.mark.parametrize("value", ["1_0", "\uff11", "0x10", "1,5"])
def test_lax_number_on_the_command_line_is_refused(cli, tmp_path, value):
    r = cli("belt", "--amax", value, "--out", tmp_path / "p")
    assert r.returncode == 2
    _one_error_line(r, "belt", "--amax: expected a number")


@pytest.mark.parametrize("text, fragment", [
    ('[model]\nJM = "5e-5"\n', "[model] JM: expected a number, got '5e-5', a string"),
    ('[move]\nvmax = "11"\n', "[move] vmax: expected a number, got '11', a string"),
])
def test_string_for_a_number_in_toml_is_refused(cli, tmp_path, text, fragment):
    (tmp_path / "c.toml").write_text(text)
    r = cli("belt", "--config", tmp_path / "c.toml", "--out", tmp_path / "p")
    assert r.returncode == 2
    _one_error_line(r, "belt", fragment)


@pytest.mark.parametrize("how", ["flag", "toml"])
def test_robots_2_7_is_refused_not_truncated(cli, tmp_path, how):
    if how == "flag":
        r = cli("mintime", "--robots", "2.7", "--out", tmp_path / "p")
    else:
        (tmp_path / "c.toml").write_text("robots = 2.7\n")
        r = cli("mintime", "--config", tmp_path / "c.toml", "--out", tmp_path / "p")
    assert r.returncode == 2
    _one_error_line(r, "mintime", "expected a whole number")


# ---- D14, item 2: CSV loci -------------------------------------------------------------------

@pytest.mark.parametrize("first", ["O.1,0", "0x10,0"])
def test_mistyped_first_csv_point_is_not_dropped_as_a_header(cli, tmp_path, first):
    (tmp_path / "p.csv").write_text(f"{first}\n0.05,0\n0.05,0.03\n")
    r = cli("mintime", "--locus", tmp_path / "p.csv", "--out", tmp_path / "p")
    assert r.returncode == 2
    _one_error_line(r, "mintime", "p.csv:1: expected two numbers")


def test_a_csv_in_mm_read_as_metres_is_refused_with_the_hint(cli, tmp_path):
    (tmp_path / "rect.csv").write_text(RECT_MM)
    r = cli("mintime", "--locus", tmp_path / "rect.csv", "--out", tmp_path / "p")
    assert r.returncode == 2
    _one_error_line(r, "mintime", "use --units mm")
    assert not (tmp_path / "p").exists()


@pytest.mark.parametrize("how", ["flag", "toml"])
def test_units_mm_plans_the_60_by_40_mm_rectangle_at_its_size(cli, tmp_path, how):
    (tmp_path / "rect.csv").write_text(RECT_MM)
    if how == "flag":
        r = cli("mintime", "--locus", tmp_path / "rect.csv", "--units", "mm", "--no-plots", "--json", "--out",
                tmp_path / "p")
    else:
        (tmp_path / "c.toml").write_text('locus = "rect.csv"\nunits = "mm"\nplots = false\n')
        r = cli("mintime", "--config", tmp_path / "c.toml", "--json", "--out", tmp_path / "p")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["path_length_m"] == pytest.approx(0.2)
    assert cli("verify", tmp_path / "p").returncode == 0


def test_coop_takes_units_and_fillet_on_the_command_line(cli, tmp_path):
    (tmp_path / "line.csv").write_text("0,0\n20,0\n")
    r = cli("coop", "--locus", tmp_path / "line.csv", "--units", "mm", "--fillet", "0.002", "--vmax", "0.03",
            "--amax", "0.07", "--no-plots", "--json", "--out", tmp_path / "p")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["cooperative"]["vmax"] == 0.03 and s["cooperative"]["amax"] == 0.07
    assert s["cooperative"]["fillet"] == 0.002 and s["cooperative"]["units"] == "mm"
    assert not any(n.endswith(".png") for n in _names(tmp_path / "p"))
    assert cli("verify", tmp_path / "p").returncode == 0
    r = cli("coop", "--locus", "s", "--fillet", "0.001", "--out", tmp_path / "q")
    assert r.returncode == 2
    _one_error_line(r, "coop", "fillet: applies to CSV polylines only")


# ---- item 3: plan folders that stand alone ---------------------------------------------------

def test_verify_after_the_locus_file_moved_or_changed_uses_the_plans_copy(cli, tmp_path):
    (tmp_path / "rect.csv").write_text(RECT_MM)
    out = tmp_path / "p"
    assert cli("mintime", "--locus", tmp_path / "rect.csv", "--units", "mm", "--no-plots", "--quiet",
               "--out", out).returncode == 0
    assert (out / "locus_source.csv").read_text() == RECT_MM
    s = json.loads((out / "summary.json").read_text())
    assert s["source"]["copy"] == "locus_source.csv" and len(s["source"]["sha256"]) == 64
    (tmp_path / "rect.csv").write_text("x,y\n0,0\n10,0\n")  # edited
    r = cli("verify", out)
    assert r.returncode == 0, r.stdout
    (tmp_path / "rect.csv").unlink()  # moved away
    moved = tmp_path / "elsewhere"
    os.rename(out, moved)
    assert cli("verify", moved).returncode == 0


def test_verify_refuses_a_plan_whose_locus_copy_was_edited(cli, tmp_path):
    (tmp_path / "rect.csv").write_text(RECT_MM)
    out = tmp_path / "p"
    assert cli("mintime", "--locus", tmp_path / "rect.csv", "--units", "mm", "--no-plots", "--quiet",
               "--out", out).returncode == 0
    (out / "locus_source.csv").write_text(RECT_MM.replace("60", "61"))
    r = cli("verify", out)
    assert r.returncode == 2
    _one_error_line(r, "verify", "has changed since planning")


def test_a_locus_path_in_a_toml_resolves_against_the_tomls_folder(cli, tmp_path):
    cfg = tmp_path / "job"
    cfg.mkdir()
    (cfg / "rect.csv").write_text(RECT_MM)
    (cfg / "c.toml").write_text('locus = "rect.csv"\nunits = "mm"\nplots = false\n')
    elsewhere = tmp_path / "run"
    elsewhere.mkdir()
    r = cli("mintime", "--config", cfg / "c.toml", "--quiet", "--out", tmp_path / "p", cwd=elsewhere)
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert s["source"]["locus"] == str((cfg / "rect.csv").resolve())


# ---- item 5: the belt's command --------------------------------------------------------------

def test_belt_command_beyond_the_drives_limits_is_warned_not_silent(cli, tmp_path):
    r = cli("belt", "--distance", "1", "--no-plots", "--out", tmp_path / "p")
    assert r.returncode == 0
    assert "servotraj belt: warning: the command u peaks at" in r.stderr
    s = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert s["warnings"] and s["command"]["within_limits"] is False
    assert s["command"]["peak_velocity_rad_s"] > 24


def test_fit_command_keeps_u_within_vmax_and_amax_and_reports_the_cost(cli, tmp_path):
    r = cli("belt", "--distance", "1", "--fit-command", "--no-plots", "--out", tmp_path / "p")
    assert r.returncode == 0, r.stderr
    assert "warning" not in r.stderr and "fit-command: reference slowed" in r.stdout
    s = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert s["command"]["within_limits"] is True and s["warnings"] == []
    assert s["command"]["peak_velocity_rad_s"] <= 24 and s["command"]["peak_acceleration_rad_s2"] <= 4314
    assert s["fit_command"]["cost_s"] > 0
    assert s["duration_s"] == pytest.approx(s["fit_command"]["unfitted_duration_s"] + s["fit_command"]["cost_s"])
    v = cli("verify", tmp_path / "p")
    assert v.returncode == 0 and "of u" in v.stdout  # verify checks u against the motor's limits


# ---- item 6 and 9: one CLI shape, small things -----------------------------------------------

@pytest.mark.parametrize("command", ["belt", "mintime", "coop"])
def test_every_planner_takes_the_same_output_flags(cli, command):
    r = cli(command, "--help")
    for flag in ("--config", "--out", "--quiet", "--json", "--plots", "--no-plots", "--force"):
        assert flag in r.stdout, (command, flag)


def test_one_robot_is_not_written_robot_s(cli, tmp_path):
    r = cli("mintime", "--robots", "1", "--no-plots", "--out", tmp_path / "p")
    assert r.returncode == 0 and "1 robot:" in r.stdout and "robot(s)" not in r.stdout


def test_verify_names_the_rest_check_as_the_first_step(cli, tmp_path):
    assert cli("mintime", "--no-plots", "--quiet", "--out", tmp_path / "p").returncode == 0
    out = cli("verify", tmp_path / "p").stdout
    assert "speed at start" not in out and "speed over the first step, from rest" in out


def test_verify_names_every_rest_check_as_the_first_or_last_step(cli, tmp_path):
    """Issue 15 item 9: with per-robot limits (a machine file) and for the arms, verify still said
    "speed at start 0.004 (bound 0.004)" for what is a check of the first step from rest."""
    part = tmp_path / "part.nc"
    part.write_text("G21 G90 G17\nG0 X0 Y0\nG1 X20 Y0 F600\nG1 X20 Y10\nM2\n")
    r = cli("program", part, "--vmax", "0.5", "--amax", "1", "--no-plots", "--quiet", "--out", tmp_path / "m")
    assert r.returncode == 0, r.stderr
    assert cli("coop", "--no-plots", "--quiet", "--out", tmp_path / "c").returncode == 0
    for plan in ("m", "c"):
        out = cli("verify", tmp_path / plan).stdout
        assert "speed at start" not in out and "speed at the start" not in out, out
        assert "speed at end" not in out and "speed at the end" not in out, out
        assert "over the first step, from rest" in out and "over the last step, to rest" in out, out


# ---- D2: verify does not trust the summary's own bounds ----------------------------------------

def _edit_summary(plan: Path, **changes):
    s = json.loads((plan / "summary.json").read_text())
    for dotted, value in changes.items():
        node = s
        *path, last = dotted.split("__")
        for p in path:
            node = node[p]
        node[last] = value
    (plan / "summary.json").write_text(json.dumps(s))


@pytest.mark.parametrize("change", [{"limits__amax": 5.0}, {"limits__curvature_speed_cap": False},
                                    {"limits__chord_tolerance_m": None}])
def test_raising_or_unsetting_a_limit_in_summary_json_alone_fails_verify(cli, tmp_path, change):
    plan = tmp_path / "p"
    assert cli("mintime", "--no-plots", "--quiet", "--out", plan).returncode == 0
    _edit_summary(plan, **change)
    r = cli("verify", plan)
    assert r.returncode == 1 and "FAIL summary's limits agree with its inputs" in r.stdout, r.stdout


def test_raised_rounding_ulps_does_not_hide_a_tampered_sample(cli, tmp_path):
    plan = tmp_path / "p"
    assert cli("mintime", "--no-plots", "--quiet", "--out", plan).returncode == 0
    lines = (plan / "trajectory.csv").read_text().splitlines()
    cells = lines[100].split(",")
    cells[1] = repr(float(cells[1]) + 1e-7)  # 25 m/s^2 of second difference at T = 2 ms
    lines[100] = ",".join(cells)
    (plan / "trajectory.csv").write_text("\n".join(lines) + "\n")
    _edit_summary(plan, limits__rounding_ulps=1e12)
    r = cli("verify", plan)
    assert r.returncode == 1 and "FAIL max |x''| of robot A" in r.stdout


def test_verify_against_the_users_machine_file(cli, tmp_path):
    plan = tmp_path / "p"
    assert cli("mintime", "--no-plots", "--quiet", "--out", plan).returncode == 0
    (tmp_path / "machine.toml").write_text("amax = 0.5\n")
    r = cli("verify", plan, "--config", tmp_path / "machine.toml")
    assert r.returncode == 1 and "limits from" in r.stdout and "machine.toml" in r.stdout
    (tmp_path / "machine.toml").write_text("amax = 1.0\n")
    r = cli("verify", plan, "--config", tmp_path / "machine.toml")
    assert r.returncode == 0, r.stdout
    assert "limits from the plan's own summary.json" in cli("verify", plan).stdout


def test_verify_of_the_belt_against_the_machine_checks_the_command(cli, tmp_path):
    plan = tmp_path / "p"
    assert cli("belt", "--no-plots", "--quiet", "--out", plan).returncode == 0
    (tmp_path / "machine.toml").write_text("[move]\nvmax = 24.0\namax = 4314.0\n")
    r = cli("verify", plan, "--config", tmp_path / "machine.toml")
    assert r.returncode == 1 and "FAIL max |first difference|/T of u" in r.stdout


# ---- D6, D7: long polylines --------------------------------------------------------------------

def _zigzag(path: Path, n: int) -> None:
    path.write_text("".join(f"{0.001 * i:.6f},{0.001 * (i % 2):.6f}\n" for i in range(n)))


def test_verify_of_a_1500_point_zigzag_takes_seconds_not_minutes(cli, tmp_path):
    _zigzag(tmp_path / "zig.csv", 1500)
    plan = tmp_path / "p"
    t0 = time.monotonic()
    r = cli("mintime", "--locus", tmp_path / "zig.csv", "--no-plots", "--quiet", "--out", plan, timeout=120)
    assert r.returncode == 0, r.stderr
    r = cli("verify", plan, timeout=120)  # was 91 s: samples x segments
    assert r.returncode == 0
    assert time.monotonic() - t0 < 120


def test_verify_of_a_path_retracing_the_same_segments_1500_times_takes_seconds_not_minutes(tmp_path):
    """D6 on a path that goes back and forth over the same two segments: every grid cell then held
    every pass (last measured 42 s); each distinct geometry is now measured once."""
    import numpy as np

    from servotraj.verify.mintime import distance_to_segments, nearest_segment, unique_segments

    from servotraj.loci import load_locus

    path = tmp_path / "retrace.csv"
    path.write_text("".join(f"{0.002 * (i % 2):.6f},{0.001 * ((i // 2) % 2):.6f}\n" for i in range(1500)))
    locus = load_locus(str(path))
    segments = list(locus.segments)
    assert len(segments) > 1000 and len(unique_segments(segments)) <= 4
    s = np.linspace(0.0, locus.length, 200_000)
    points = np.asarray(locus.positions(s)) + 1e-7
    t0 = time.monotonic()
    d = distance_to_segments(points, segments)
    k = nearest_segment(points, segments)
    assert time.monotonic() - t0 < 10.0
    assert d.max() < 2e-7
    # The nearest segment is the first pass of its geometry, as the plain scan over all segments says.
    some = points[::997]
    plain = np.argmin(np.stack([distance_to_segments(some, [seg]) for seg in segments]), axis=0)
    assert np.array_equal(k[::997], plain)


def test_a_2000_point_grid_polyline_is_planned_not_refused_as_no_solution(cli, tmp_path):
    pts = []
    for i in range(40):
        row = [(j * 0.0025, i * 0.0025) for j in range(50)]
        pts += row if i % 2 == 0 else row[::-1]
    (tmp_path / "grid.csv").write_text("".join(f"{x:.6f},{y:.6f}\n" for x, y in pts))
    r = cli("mintime", "--locus", tmp_path / "grid.csv", "--no-plots", "--quiet", "--out", tmp_path / "p", timeout=300)
    assert r.returncode == 0, r.stderr
    assert cli("verify", tmp_path / "p", timeout=300).returncode == 0


# ---- D9, D10: animate paths ----------------------------------------------------------------------

@pytest.fixture(scope="module")
def mintime_plan(tmp_path_factory):
    from conftest import run_cli

    plan = tmp_path_factory.mktemp("anim") / "plan"
    assert run_cli("mintime", "--no-plots", "--quiet", "--out", plan).returncode == 0
    return plan


def test_animate_into_a_path_below_a_file_is_one_line(cli, tmp_path, mintime_plan):
    (tmp_path / "afile").write_text("x")
    r = cli("animate", mintime_plan, "--out", tmp_path / "afile" / "x.gif")
    assert r.returncode == 2
    _one_error_line(r, "animate", "is not a folder")


def test_animate_onto_a_folder_named_gif_is_one_line(cli, tmp_path, mintime_plan):
    (tmp_path / "dir.gif").mkdir()
    r = cli("animate", mintime_plan, "--out", tmp_path / "dir.gif")
    assert r.returncode == 2
    _one_error_line(r, "animate", "is a folder")


def test_two_concurrent_animations_both_finish_and_leave_no_partial_file(tmp_path, mintime_plan):
    out = tmp_path / "a.gif"
    procs = [subprocess.Popen([sys.executable, "-m", "servotraj", "animate", str(mintime_plan), "--out", str(out),
                               "--quiet", "--max-frames", "20"], stderr=subprocess.PIPE, text=True) for _ in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    assert _names(tmp_path) == ["a.gif"]


def test_ctrl_c_in_animate_leaves_no_partial_gif(tmp_path, mintime_plan):
    out = tmp_path / "a.gif"
    p = subprocess.Popen([sys.executable, "-m", "servotraj", "animate", str(mintime_plan), "--out", str(out)],
                         stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130 and "Traceback" not in err, err
    assert _names(tmp_path) == []


def test_an_animation_in_the_plan_folder_does_not_block_the_next_plan(cli, tmp_path):
    plan = tmp_path / "p"
    assert cli("mintime", "--no-plots", "--quiet", "--out", plan).returncode == 0
    assert cli("animate", plan, "--quiet", "--max-frames", "10").returncode == 0
    assert (plan / "animation.gif").is_file()
    r = cli("mintime", "--locus", "v", "--amax", "0.5", "--no-plots", "--quiet", "--out", plan)
    assert r.returncode == 0, r.stderr
    assert not (plan / "animation.gif").exists()  # the S's animation is gone with the S
