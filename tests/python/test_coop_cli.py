"""``servotraj coop`` through the CLI: outputs, independent re-verification, and bad input."""
import json

import pytest

from servotraj.io import read_csv

HEADER = "t,alpha_a,beta_a,alpha_b,beta_b,xa,ya,xb,yb,xc,yc"


def test_default_run_writes_verified_outputs(cli, tmp_path):
    out = tmp_path / "coop"
    r = cli("coop", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert r.stdout == "" and r.stderr == ""  # --quiet also turns the progress bar off
    assert (out / "trajectory.csv").read_text().splitlines()[0] == HEADER
    for name in ("knots.csv", "summary.json", "coop_locus.png", "coop_errors.png", "coop_joints.png", "coop_accel.png",
                 "coop_mono.png"):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    for key in ("duration_s", "mono_duration_s", "planning_time_s", "robots", "max_joint_accel", "max_err_x_m",
                "max_err_y_m", "fairness", "search", "limits"):
        assert key in s, key
    assert s["planner"] == "coop"
    assert set(s["robots"]["a"]) >= {"links", "base", "mirrored", "joint_accel_limit"}
    for k in ("nodes_generated", "nodes_deleted", "fold_backs", "deepest_level"):
        assert k in s["search"]
    c = read_csv(out / "trajectory.csv")
    assert len(c["t"]) == round(s["duration_s"] / 0.002) + 1
    v = cli("verify", out)
    assert v.returncode == 0, v.stdout + v.stderr


def _bad(cli, tmp_path, toml, code, *needles):
    cfg = tmp_path / "c.toml"
    cfg.write_text(toml)
    out = tmp_path / "never"
    r = cli("coop", "--config", cfg, "--out", out, "--quiet")
    assert r.returncode == code, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for n in needles:
        assert n in lines[0], lines[0]
    assert not out.exists()
    return lines[0]


@pytest.mark.parametrize("toml,needles", [
    ("[robot_a\nlinks = 1", ("malformed TOML",)),
    ("[search]\ngrd = 5\n", ("unknown key [search] grd",)),
    ("[wrist]\nx = 1\n", ("unknown table wrist",)),
    ("[robot_b]\njoint_accel_limit = -0.3\n", ("[robot_b] joint_accel_limit", "> 0")),
    ("[cooperative]\nvmax = 0\n", ("[cooperative] vmax",)),
    ("[servo]\nkp = -1\n", ("[servo] kp",)),
    ("[robot_a]\nlinks = [0.27, 0.0]\n", ("[robot_a] links",)),
    ("[cooperative]\nsample_time = 0.003\n", ("whole multiple",)),
    ("[cooperative]\nstart = [0.25, 0.9]\n", ("outside the workspace",)),
    ("[cooperative]\nstart = [0.26755, 0.40261]\n", ("singularity",)),
    ("[cooperative]\nlocus = \"nope.csv\"\n", ("nope.csv",)),
])
def test_bad_input_is_one_line_exit_2(cli, tmp_path, toml, needles):
    _bad(cli, tmp_path, toml, 2, *needles)


def test_locus_beyond_a_workspace_is_bad_input(cli, tmp_path):
    pts = tmp_path / "big.csv"
    pts.write_text("x,y\n0,0\n0.3,0\n")
    _bad(cli, tmp_path, f'[cooperative]\nlocus = "{pts}"\n', 2, "outside the workspace")


def test_infeasible_limits_exit_1_saying_how_far(cli, tmp_path):
    line = _bad(cli, tmp_path, "[cooperative]\nvmax = 0.08\namax = 0.08\n", 1, "exhausted", "deepest level")
    assert "fold-backs" in line


def test_limits_below_what_the_locus_needs_exit_1_saying_where(cli, tmp_path):
    # Caught by the acceleration bound before the search: the S needs more than both arms give at f = 0.12.
    _bad(cli, tmp_path, "[robot_a]\njoint_accel_limit = 0.12\n[robot_b]\njoint_accel_limit = 0.12\n", 1,
         "no split exists: at knot", "m/s^2", "raise joint_accel_limit")


@pytest.mark.parametrize("vmax,amax", [(0.06, 0.16), (0.08, 0.16)])
def test_regression_split_that_does_not_exist_is_refused_at_once(cli, tmp_path, vmax, amax):
    # Issue 14: "state tree exhausted" at level 3 after the search; now the bound says where and why.
    _bad(cli, tmp_path, f"[cooperative]\nvmax = {vmax}\namax = {amax}\n[search]\nnode_budget = 1\n", 1,
         "no split exists: at knot 6", "lower vmax or amax")


@pytest.mark.parametrize("vmax", [0.06, 0.08])
def test_regression_thrashing_search_ends_with_an_exhausted_tree_not_a_spent_budget(cli, tmp_path, vmax):
    # Issue 14: vmax 0.06 or 0.08 at amax 0.08 spent the whole 20 s budget (1.4 million nodes); the
    # tree now cuts states it has already found dead, and runs empty with the reason.
    line = _bad(cli, tmp_path, f"[cooperative]\nvmax = {vmax}\namax = 0.08\n", 1, "state tree is exhausted",
                "deepest level", "dropped for")
    assert "budget" not in line


def test_regression_fine_level_beyond_its_tolerance_says_why(cli, tmp_path):
    # Issue 14: vmax 0.045 failed its own check ("relative motion vs objective 0.258 mm, bound 0.2 mm").
    _bad(cli, tmp_path, "[cooperative]\nvmax = 0.045\n", 1, "strays 0.258 mm from the objective",
         "0.2 mm tolerance", "lower vmax")


def test_regression_hold_segments_are_reported_with_why(cli, tmp_path):
    # Issue 14: amax 0.16 at vmax 0.035 takes 3.1 s, longer than at amax 0.08, because of 5 hold segments.
    out, s = _plan_from_config(cli, tmp_path, "[cooperative]\namax = 0.16\n")
    assert s["duration_s"] == pytest.approx(3.1)
    assert s["hold"]["segments"] == s["search"]["hold_segments_used"] == 5
    assert s["hold"]["duration_s"] == pytest.approx(0.5)
    assert max(s["hold"]["end_speed_a_rad_s"], s["hold"]["end_speed_b_rad_s"]) > s["hold"]["stop_speed_a_rad_s"]
    assert "hold the relative end point for 5 segments" in s["hold"]["reason"]


def _plan_from_config(cli, tmp_path, toml_text):
    """Run ``servotraj coop --config`` on ``toml_text``; the plan folder and its summary."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(toml_text)
    out = tmp_path / "o"
    r = cli("coop", "--config", cfg, "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    return out, json.loads((out / "summary.json").read_text())


def test_sharp_corner_csv_locus_is_passed_at_rest_and_verifies(cli, tmp_path):
    pts = tmp_path / "corner.csv"
    pts.write_text("x,y\n0,0\n0.02,0\n0.02,0.02\n")
    out, s = _plan_from_config(cli, tmp_path, f'[cooperative]\nlocus = "{pts}"\n')
    assert s["limits"]["stops_m"] == pytest.approx([0.02])
    # Two 2 cm trapezoids: 2 (0.02 / 0.035 + 0.035 / 0.08) = 2.018 s, plus lead-in, on whole segments.
    assert s["time_law_s"] == pytest.approx(2 * (0.02 / 0.035 + 0.035 / 0.08))
    assert cli("verify", out).returncode == 0


def test_json_flag_prints_the_summary_and_progress_goes_to_stderr(cli, tmp_path):
    r = cli("coop", "--out", tmp_path / "j", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["planner"] == "coop" and s["search"]["deepest_level"] == s["search"]["levels_needed"]
    levels = s["search"]["levels_needed"]
    assert f"coop search: {levels}/{levels} levels done" in r.stderr  # servotraj.progress's plain counter


def test_regression_relative_locus_path_verifies_from_another_folder(cli, tmp_path):
    # summary.json used to record the locus as given ("seg.csv"), so `servotraj verify DIR` run from
    # another folder could not find it and refused a good plan.
    work = tmp_path / "work"
    work.mkdir()
    (work / "l.csv").write_text("x,y\n0,0\n0.01,0\n")
    (work / "c.toml").write_text('[cooperative]\nlocus = "l.csv"\n')
    r = cli("coop", "--config", "c.toml", "--out", "plan", "--quiet", cwd=work)
    assert r.returncode == 0, r.stderr
    v = cli("verify", work / "plan", cwd=tmp_path)
    assert v.returncode == 0, v.stdout + v.stderr
    assert "coop: verified" in v.stdout


def _planar_urdf(l2, l3, axis="0 0 -1"):
    """A planar two-link chain along +y at zero angles; -z axes turn clockwise (robot A of (3.1))."""
    return f"""<robot name="arm"><link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0"/><axis xyz="{axis}"/></joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 {l2} 0"/><axis xyz="{axis}"/></joint>
<joint name="tcp" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0 {l3} 0"/></joint></robot>"""  # noqa: E501


def test_urdf_arms_from_the_config_file(cli, tmp_path):
    (tmp_path / "a.urdf").write_text(_planar_urdf(0.28, 0.22))
    (tmp_path / "b.urdf").write_text(_planar_urdf(0.25, 0.215, axis="0 0 1"))
    out, s = _plan_from_config(cli, tmp_path,
                               f'[robot_a]\nurdf = "{tmp_path / "a.urdf"}"\n'
                               f'[robot_b]\nurdf = "{tmp_path / "b.urdf"}"\n')
    assert s["robots"]["a"]["links"] == pytest.approx([0.28, 0.22]) and s["robots"]["a"]["mirrored"] is False
    assert s["robots"]["b"]["links"] == pytest.approx([0.25, 0.215]) and s["robots"]["b"]["mirrored"] is True
    assert s["robots"]["a"]["urdf"] == str((tmp_path / "a.urdf").resolve())
    assert s["limits"]["links_a"] == pytest.approx([0.28, 0.22])
    v = cli("verify", out)
    assert v.returncode == 0, v.stdout + v.stderr


@pytest.mark.parametrize("text, fragment", [
    ('[robot_a]\nurdf = "{missing}"\n', "cannot read URDF"),
    ('[robot_a]\nurdf = "{a}"\nlinks = [0.3, 0.2]\n', "[robot_a] links: set either links or urdf, not both"),
    ('[robot_a]\nurdf = "{bad}"\n', "non-planar"),
])
def test_urdf_bad_input_is_one_line_and_exit_2(cli, tmp_path, text, fragment):
    (tmp_path / "a.urdf").write_text(_planar_urdf(0.27, 0.23))
    (tmp_path / "bad.urdf").write_text(_planar_urdf(0.27, 0.23, axis="1 0 0"))
    cfg = tmp_path / "c.toml"
    cfg.write_text(text.format(missing=tmp_path / "none.urdf", a=tmp_path / "a.urdf", bad=tmp_path / "bad.urdf"))
    out = tmp_path / "coop"
    r = cli("coop", "--config", cfg, "--out", out, "--quiet")
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.splitlines()) == 1 and fragment in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and not out.exists()
