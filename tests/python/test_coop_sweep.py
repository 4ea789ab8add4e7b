"""``servotraj coop-sweep``: the grid through the CLI, its files, bad ranges, determinism, other executors
and Ctrl-C."""
import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from servotraj import coop_sweep
from servotraj.errors import InputError

# B's base at 0.50 m (the default placement: the pair plans) and at 0.70 m (B cannot reach the start).
GRID = ("--base-x", "0.5:0.7:2", "--base-y", "0")


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    from conftest import run_cli

    out = tmp_path_factory.mktemp("sweep") / "s"
    r = run_cli("coop-sweep", *GRID, "--jobs", "2", "--out", out)
    assert r.returncode == 0, r.stderr
    return out, r


def _rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_cli_writes_csv_heatmap_and_summary(swept):
    out, r = swept
    assert sorted(p.name for p in out.iterdir()) == [".servotraj", "heatmap.png", "summary.json", "sweep.csv"]
    assert (out / "heatmap.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(out / "sweep.csv", encoding="utf-8") as f:
        assert f.readline().strip() == ",".join(coop_sweep.CSV_HEADER)
    rows = _rows(out / "sweep.csv")
    assert [(float(x["base_b_x_m"]), float(x["base_b_y_m"])) for x in rows] == [(0.5, 0.0), (0.7, 0.0)]
    planned, refused = rows
    # The default placement: the pair well ahead of the better arm alone (issue 14: 1.1097 against 1.9946 s).
    pair, a, b = float(planned["pair_s"]), float(planned["a_alone_s"]), float(planned["b_alone_s"])
    assert pair < a < b
    assert float(planned["best_single_s"]) == a
    assert float(planned["speedup_vs_best_single"]) == pytest.approx(a / pair, rel=1e-9)
    assert planned["verified"] == "yes" and planned["reason"] == ""
    assert refused["pair_s"] == "" and refused["speedup_vs_best_single"] == "" and refused["verified"] == "no"
    assert refused["reason"].startswith("pair: ") and "reach" in refused["reason"]
    s = json.loads((out / "summary.json").read_text())
    assert s["planner"] == "coop_sweep"
    assert (s["cells"], s["planned"], s["verified"], s["pair_faster"]) == (2, 1, 1, 1)
    assert s["reference"]["pair_s"] == pytest.approx(pair)  # [robot_b] base 0.50 m is a cell of the grid
    assert s["best_speedup"]["base_b_x_m"] == 0.5
    assert s["grid"]["base_x_m"] == [0.5, 0.7] and s["jobs"] == 2
    assert s["settings"]["sweep"]["base_x"] == "0.5:0.7:2"
    assert "coop-sweep: 1 of 2 cells planned" in r.stdout and "-> " in r.stdout


def test_one_job_and_two_jobs_write_the_same_csv(swept, cli, tmp_path):
    out, _ = swept
    again = tmp_path / "one"
    r = cli("coop-sweep", *GRID, "--jobs", "1", "--no-plots", "--quiet", "--json", "--out", again)
    assert r.returncode == 0, r.stderr
    assert r.stderr == "" and json.loads(r.stdout)["planner"] == "coop_sweep"  # --quiet: no progress either
    assert (again / "sweep.csv").read_bytes() == (out / "sweep.csv").read_bytes()
    assert not (again / "heatmap.png").exists()


def test_no_cell_with_a_plan_exits_1_writing_nothing(cli, tmp_path):
    out = tmp_path / "j"
    # Every cell out of B's reach, the reference placement too (so no cell takes planning time).
    cfg = tmp_path / "far.toml"
    cfg.write_text("[robot_b]\nbase = [0.7, 0.0]\n[sweep]\nbase_x = \"0.7:0.75:2\"\nbase_y = 0.0\n")
    r = cli("coop-sweep", "--config", cfg, "--jobs", "1", "--json", "--out", out)
    assert r.returncode == 1, r.stderr
    assert r.stdout == ""
    assert r.stderr.strip().count("\n") == 0 and "no cell of the sweep" in r.stderr and "reach" in r.stderr
    assert not out.exists()


@pytest.mark.parametrize("flag, value, needle", [
    ("--base-x", "0.6:0.4:5", "below LO"),
    ("--base-x", "0.4:0.6:x", "count N"),
    ("--base-y", "-0.1:0.1:0", "count N"),
    ("--base-y", "a:b:3", "not a number"),
    ("--start-x", "0.2:0.3", "LO:HI:N"),
    ("--base-x", "0.4:0.4:3", "equal ends"),
    ("--jobs", "0", "> 0"),
])
def test_bad_range_exits_2_naming_the_flag(cli, tmp_path, flag, value, needle):
    out = tmp_path / "never"
    r = cli("coop-sweep", flag, value, "--out", out)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"servotraj coop-sweep: error: {flag}:") and needle in lines[0], lines[0]
    assert "Traceback" not in r.stderr and not out.exists()


def test_bad_range_in_a_config_file_names_the_key_and_file(cli, tmp_path):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text('[sweep]\nbase_x = [0.4, 0.6, 2.5]\n')
    r = cli("coop-sweep", "--config", cfg, "--out", tmp_path / "never")
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and str(cfg) in r.stderr and "[sweep] base_x" in r.stderr


def test_a_foreign_out_folder_is_refused_before_any_cell_is_planned(cli, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep\n")
    r = cli("coop-sweep", "--base-x", "0.4:0.6:20", "--out", out)
    # One line: refused before the sweep, which would have printed its progress first.
    assert r.returncode == 2 and "servotraj did not write" in r.stderr and r.stderr.count("\n") == 1
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_too_many_cells_are_refused_before_planning(cli, tmp_path):
    r = cli("coop-sweep", "--base-x", "0.3:0.7:200", "--base-y", "-0.1:0.1:200", "--out", tmp_path / "never")
    assert r.returncode == 2 and "cells" in r.stderr and r.stderr.count("\n") == 1


def test_ranges_read_from_text_lists_and_numbers():
    assert coop_sweep.parse_range("x", "0.4:0.6:3").values() == pytest.approx([0.4, 0.5, 0.6])
    assert coop_sweep.parse_range("x", [0.4, 0.6, 3]) == coop_sweep.GridRange(0.4, 0.6, 3)
    assert coop_sweep.parse_range("x", 0.5).values() == [0.5]
    assert coop_sweep.parse_range("x", "-0.1").values() == [-0.1]
    with pytest.raises(InputError, match="x: expected LO:HI:N"):
        coop_sweep.parse_range("x", True)


def test_tasks_are_plain_dicts_in_grid_order():
    import pickle

    s = coop_sweep.SCHEMA.load(overrides={"sweep": {"base_x": "0.45:0.55:3", "base_y": "-0.1:0.1:2",
                                                    "start_x": "0.24:0.26:2"}})
    tasks = coop_sweep.tasks(s)
    assert len(tasks) == 3 * 2 * 2
    assert [t["index"] for t in tasks] == list(range(12))
    assert pickle.loads(pickle.dumps(tasks)) == tasks
    # base X fastest, then base Y, start points outermost; an unset start_y is [cooperative] start's.
    assert [t["robot_b"]["base"] for t in tasks[:4]] == [[0.45, -0.1], [0.5, -0.1], [0.55, -0.1], [0.45, 0.1]]
    assert tasks[0]["start_m"] == [0.24, 0.3] and tasks[6]["start_m"] == [0.26, 0.3]
    # The planner's effort: its defaults unless [sweep] sets them.
    assert (tasks[0]["evaluation_budget"], tasks[0]["final_intervals"]) == (None, None)
    s["sweep"].update(evaluation_budget=300, final_intervals=2000)
    assert {(t["evaluation_budget"], t["final_intervals"]) for t in coop_sweep.tasks(s)} == {(300, 2000)}


class _ReversingExecutor:
    """An executor whose map hands results back in reverse order (as a distributed one may)."""

    def __init__(self):
        self.calls = 0

    def map(self, fn, iterable):
        items = list(iterable)
        self.calls += len(items)
        return [fn(t) for t in items][::-1]


def test_any_executor_with_map_runs_the_same_tasks_and_order_is_kept(swept):
    out, _ = swept
    s = coop_sweep.SCHEMA.load(overrides={"sweep": {"base_x": "0.5:0.7:2", "base_y": "0"}})
    ex = _ReversingExecutor()
    result = coop_sweep.sweep(s, executor=ex)
    assert ex.calls == 2  # the reference placement is a cell of the grid: planned once
    assert [c["index"] for c in result.cells] == [0, 1]
    assert result.executor == "_ReversingExecutor" and result.jobs is None
    written = _rows(out / "sweep.csv")
    # sweep.csv holds 12 significant digits.
    assert [float(c["pair_s"]) if c["pair_s"] else None for c in written] == [
        None if c["pair_s"] is None else pytest.approx(c["pair_s"], rel=1e-11) for c in result.cells]


def test_ctrl_c_stops_the_pool_cleanly(tmp_path):
    out = tmp_path / "never"
    env = dict(os.environ)
    p = subprocess.Popen([sys.executable, "-m", "servotraj", "coop-sweep", "--base-x", "0.40:0.60:40", "--base-y",
                          "0", "--jobs", "2", "--quiet", "--out", str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env, start_new_session=True)
    time.sleep(2.0)  # the workers are planning by now (40 cells take well over 2 s)
    os.killpg(p.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 130, stderr
    assert stderr.strip() == "servotraj coop-sweep: interrupted"
    assert stdout == "" and not out.exists()
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".st-")]
    time.sleep(0.5)
    with pytest.raises(ProcessLookupError):  # no worker left behind
        os.killpg(p.pid, 0)


def test_demo_plans_the_min_time_answer_before_the_thesis_reading():
    from servotraj.commands import coop as coop_cmd
    from servotraj.commands import demo as demo_cmd

    names = [name for name, _ in demo_cmd.CASES]
    assert names.index("coop_mintime") < names.index("coop")
    module, _, function = dict(demo_cmd.CASES)["coop_mintime"].partition(":")
    assert (module, function) == ("servotraj.commands.coop", "demo_min_time")
    assert coop_cmd.THESIS_READING == "the thesis's reading: 2.80 s against 3.60 s at knot level"
    assert [vmax for _, vmax in coop_cmd.MIN_TIME_CASES] == [0.0, 0.035]
    # A small placement study too, around the default placement (so the report has its heat map).
    from servotraj.commands import coop_sweep as sweep_cmd

    assert dict(demo_cmd.CASES)["coop_sweep"] == "servotraj.commands.coop_sweep"
    tasks = coop_sweep.tasks(coop_sweep.SCHEMA.load(overrides={"sweep": sweep_cmd.DEMO_GRID}))
    assert len(tasks) == 9 and [0.5, 0.0] in [t["robot_b"]["base"] for t in tasks]


def test_report_leads_the_coop_card_with_the_answer_and_shows_the_heat_map(swept, tmp_path, capsys):
    import shutil

    from servotraj.commands import coop as coop_cmd
    from servotraj.report import write_report

    root = tmp_path / "demo"
    coop_cmd.demo_min_time(root / "coop_mintime", quiet=False)
    coop_cmd.demo(root / "coop", quiet=True)
    printed = capsys.readouterr().out
    assert "coop min-time, no speed cap:" in printed and "coop min-time, vmax 0.035 m/s:" in printed
    shutil.copytree(swept[0], root / "sweep")
    data = write_report(root, tmp_path / "report", animations=False)
    page = data.page.read_text(encoding="utf-8")
    free = json.loads((root / "coop_mintime" / "summary.json").read_text())
    capped = json.loads((root / "coop_mintime_vmax0.035" / "summary.json").read_text())
    assert free["limits"]["vmax"] == 0 and capped["limits"]["vmax"] == 0.035
    assert [p.verified for p in data.plans["coop_mintime"]] == [True, True]
    card = page[page.index("do two arms beat one?"):]
    # The pair's minimum time is the card's big number; the thesis's time-law reading comes after it.
    assert card.index(f"{free['duration_s']:.4g} s") < card.index("the thesis&#x27;s reading")
    assert f"A alone {free['single_arm_min_s']['a']:.4g} s" in card
    answer = page[page.index('id="coop-answer"'):]
    assert "(ref. 1.1097)" in answer and "(ref. 2.293)" in answer
    assert 'alt="coop-sweep heat map"' in answer and "Placement study" in answer
    assert page.index('id="coop-answer"') < page.index('id="tables"')


def test_a_file_locus_reaches_the_tasks_by_its_absolute_path(tmp_path, monkeypatch):
    (tmp_path / "l.csv").write_text("x,y\n0,0\n0.01,0\n")
    monkeypatch.chdir(tmp_path)
    s = coop_sweep.SCHEMA.load(overrides={"cooperative": {"locus": "l.csv"}, "sweep": {"base_x": "0.5", "base_y": "0"}})
    assert [t["locus"] for t in coop_sweep.tasks(s)] == [str(tmp_path / "l.csv")]  # a remote worker finds it too
    s["cooperative"]["locus"] = "missing.csv"
    with pytest.raises(InputError, match="missing.csv"):
        coop_sweep.tasks(s)


def test_verify_rechecks_a_sweep_folder(swept, cli):
    out, _ = swept
    r = cli("verify", out)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("coop_sweep: verified") and "speedup_vs_best_single is not best_single_s / pair_s" \
        in r.stdout


def test_verify_finds_a_speedup_that_is_not_the_rows_ratio(swept, cli, tmp_path):
    import shutil

    out, _ = swept
    copy = tmp_path / "s"
    shutil.copytree(out, copy)
    rows = (copy / "sweep.csv").read_text().splitlines()
    cells = rows[1].split(",")
    cells[9] = str(float(cells[9]) * 1.001)  # a speed-up 0.1% above best_single_s / pair_s
    rows[1] = ",".join(cells)
    (copy / "sweep.csv").write_text("\n".join(rows) + "\n")
    r = cli("verify", copy)
    assert r.returncode == 1 and "FAIL rows whose speedup_vs_best_single" in r.stdout, r.stdout


def test_an_executor_without_map_is_refused_naming_it():
    with pytest.raises(InputError, match="executor: object has no map"):
        coop_sweep.sweep(executor=object())
