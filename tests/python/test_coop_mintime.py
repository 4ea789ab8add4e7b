"""servotraj.coop_mintime: the pair's minimum time against the single arms, on the default task,
pinned to the independent direct-transcription references of issue 14, and verified independently."""
import numpy as np
import pytest

from servotraj import _core
from servotraj.coop_mintime import plan_pair
from servotraj.errors import InputError
from servotraj.verify import verify_plan


@pytest.fixture(scope="module")
def default_plan():
    return plan_pair(_core.make_s_locus())


@pytest.fixture(scope="module")
def capped_plan():
    return plan_pair(_core.make_s_locus(), vmax_m_s=0.035, singles=True)


def test_single_arms_meet_the_references(default_plan):
    t = default_plan.single_arm_min_s()
    assert t["a"] == pytest.approx(1.9946, rel=0.005)
    assert t["b"] == pytest.approx(2.3713, rel=0.005)


def test_the_pair_is_verified_and_faster_than_the_best_single_arm(default_plan):
    s = default_plan.summary()
    report = verify_plan(default_plan.columns(), s)
    assert report.ok, report.text()
    # Reference 1.1097 s (direct transcription); issue 14's goal: within 1 % (1.116 s with the polish;
    # the searched split alone 1.134 s), never below it beyond the NLP's own 1 %.
    assert 1.1097 * 0.99 <= s["duration_s"] <= 1.1208
    assert s["split"]["polished"] and s["split"]["polished_time_s"] < s["split"]["searched_time_s"]
    assert s["speedup_vs_best_single"] == pytest.approx(min(s["single_arm_min_s"].values()) / s["duration_s"])
    assert s["speedup_vs_best_single"] > 1.65
    assert s["objective"] == "min-time"


def test_with_the_speed_cap_the_references_hold(capped_plan):
    s = capped_plan.summary()
    assert s["duration_s"] == pytest.approx(2.293, rel=0.01)
    assert s["single_arm_min_s"]["a"] == pytest.approx(2.351, rel=0.005)
    assert s["max_relative_speed_m_s"] <= 0.035
    assert verify_plan(capped_plan.columns(), s).ok


def test_verify_finds_a_sample_off_its_bounds_and_off_the_locus(default_plan):
    s = default_plan.summary()
    cols = {k: np.array(v, copy=True) for k, v in default_plan.columns().items()}
    cols["alpha_a"][len(cols["alpha_a"]) // 2] += 1e-5  # 1e-5 rad / Ts^2 = 2.5 rad/s^2 of extra acceleration
    failed = {c.name for c in verify_plan(cols, s).failures()}
    assert "robot a max |alpha''| on the samples (rad/s^2)" in failed
    assert "own FK of robot A vs written xa, ya (m)" in failed
    cols = {k: np.array(v, copy=True) for k, v in default_plan.columns().items()}
    cols["xa"] += 1e-4
    cols["xc"] += 1e-4
    failed = {c.name for c in verify_plan(cols, s).failures()}
    assert "own FK of robot A vs written xa, ya (m)" in failed
    s2 = dict(s, limits=dict(s["limits"], joint_vel_max_b=[0.05, 0.05]))
    failed = {c.name for c in verify_plan(default_plan.columns(), s2).failures()}
    assert "robot b max |alpha'| on the samples (rad/s)" in failed


def test_split_time_gradient_matches_differences_and_the_plan_uses_it():
    inp = _core.CoopMinTimeInput()
    locus = _core.make_s_locus()
    c = np.zeros((3, 2))
    c[1] = (0.003, -0.002)
    t, g = _core.coop_split_time(locus, inp, 0.5, c, 200)
    assert np.isfinite(t) and g.shape == (7,)
    h = 1e-6
    fd = (_core.coop_split_time(locus, inp, 0.5 + h, c, 200)[0] - _core.coop_split_time(locus, inp, 0.5 - h, c, 200)[0])
    assert g[0] == pytest.approx(fd / (2 * h), rel=2e-3, abs=1e-6)
    with pytest.raises(InputError, match="coefficients"):
        _core.coop_split_time(locus, inp, 0.5, np.zeros((inp.basis + inp.local_basis + 1, 2)), 200)


def test_the_polish_is_what_reaches_the_goal(default_plan):
    searched = plan_pair(_core.make_s_locus(), singles=False, polish_intervals=0)
    assert not searched.pair.polished and searched.pair.polish_iterations == 0
    assert searched.duration_s > 1.1208 > default_plan.duration_s
    assert default_plan.pair.polish_iterations > 0
    assert verify_plan(searched.columns(), searched.summary()).ok
    with pytest.raises(InputError, match="polish_intervals"):
        plan_pair(_core.make_s_locus(), singles=False, polish_intervals=5)


def test_planning_is_deterministic(default_plan):
    again = plan_pair(_core.make_s_locus(), singles=False)
    assert again.duration_s == default_plan.duration_s
    np.testing.assert_array_equal(np.asarray(again.pair.q), np.asarray(default_plan.pair.q))


@pytest.mark.parametrize("kw, key", [
    ({"joint_accel_max_a": (0.9, -1.0)}, "[robot_a] joint_accel_max"),
    ({"joint_vel_max_b": (1.0,)}, "[robot_b] joint_vel_max"),
    ({"vmax_m_s": -0.01}, "[cooperative] vmax"),
])
def test_bad_bounds_name_their_key(kw, key):
    with pytest.raises(InputError, match=key.replace("[", r"\[").replace("]", r"\]")):
        plan_pair(_core.make_s_locus(), **kw)


def test_a_start_neither_arm_reaches_is_refused_with_a_reason():
    from servotraj.errors import NoSolutionError

    with pytest.raises(NoSolutionError, match="no split tried is feasible"):
        plan_pair(_core.make_s_locus(), start_m=(0.9, 0.9))


def test_servotraj_coop_with_objective_min_time_writes_a_verified_plan(cli, tmp_path):
    import json

    cfg = tmp_path / "c.toml"
    cfg.write_text('[cooperative]\nobjective = "min-time"\nvmax = 0.0\n[robot_b]\njoint_accel_limit = 0.3\n')
    out = tmp_path / "mt"
    r = cli("coop", "--config", cfg, "--out", out)
    assert r.returncode == 0, r.stderr
    assert "coop (min-time): pair" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["planner"] == "coop_mintime" and s["objective"] == "min-time"
    assert set(s["single_arm_min_s"]) == {"a", "b"}
    assert s["speedup_vs_best_single"] == pytest.approx(min(s["single_arm_min_s"].values()) / s["duration_s"])
    assert s["limits"]["joint_accel_max_a"] == pytest.approx([0.9, 0.9])  # unset: 3 x joint_accel_limit
    assert (out / "coop_mintime.png").is_file()
    v = cli("verify", out)
    assert v.returncode == 0, v.stdout + v.stderr


def test_time_law_refuses_vmax_0_naming_the_key():
    from servotraj import coop

    s = coop.SCHEMA.defaults()
    s["cooperative"]["vmax"] = 0.0
    with pytest.raises(InputError, match=r"\[cooperative\] vmax"):
        coop.plan(s)


def test_unset_joint_accel_max_is_three_times_f():
    from servotraj import coop

    s = coop.SCHEMA.defaults()
    s["cooperative"]["objective"] = "min-time"
    s["robot_a"]["joint_accel_limit"] = 0.2
    s["robot_b"]["joint_accel_max"] = [0.8, 0.7]
    p = coop.plan(s)
    lim = p.summary()["limits"]
    assert lim["joint_accel_max_a"] == pytest.approx([0.6, 0.6])
    assert lim["joint_accel_max_b"] == [0.8, 0.7]
    assert p.pair.max_joint_accel[0] <= 0.6 and p.pair.max_joint_accel[3] <= 0.7


def test_plan_cell_on_the_default_task_matches_plan_pair(default_plan):
    import pickle

    from servotraj.coop_mintime import CELL_DEFAULTS, plan_cell

    # A sweep's cells skip the polish unless asked (None: the planner's own default, as plan_pair).
    assert CELL_DEFAULTS["polish_intervals"] == 0
    r = plan_cell({"polish_intervals": None})
    assert set(r) == {"pair_s", "a_s", "b_s", "speedup", "verified", "reason", "reason_a", "reason_b",
                      "planning_time_s", "base_b_m", "start_m"}
    assert r["verified"] and r["reason"] == ""
    assert r["pair_s"] == default_plan.duration_s
    assert (r["a_s"], r["b_s"]) == (default_plan.single_arm_min_s()["a"], default_plan.single_arm_min_s()["b"])
    assert r["speedup"] == pytest.approx(min(r["a_s"], r["b_s"]) / r["pair_s"])
    assert r["base_b_m"] == CELL_DEFAULTS["base_b_m"]
    assert pickle.loads(pickle.dumps(plan_cell)) is plan_cell and pickle.loads(pickle.dumps(r)) == r


def test_plan_cell_with_a_cheaper_budget_stays_verified_and_close():
    from servotraj.coop_mintime import plan_cell

    r = plan_cell({"evaluation_budget": 400, "final_intervals": 6000, "base_b_m": [0.5, 0.0]})
    assert r["verified"], r["reason"]
    assert 1.1097 * 0.99 <= r["pair_s"] <= 1.1097 * 1.06
    assert r["a_s"] == pytest.approx(1.9946, rel=0.005) and r["b_s"] == pytest.approx(2.3713, rel=0.005)


def test_plan_cell_without_a_plan_is_a_result_with_a_reason():
    from servotraj.coop_mintime import plan_cell

    r = plan_cell({"base_b_m": [0.9, 0.9], "singles": False})
    assert r["pair_s"] is None and r["speedup"] is None and not r["verified"]
    assert "robot B cannot reach it" in r["reason"]
    with pytest.raises(ValueError, match="base_c_m"):
        plan_cell({"base_c_m": [0, 0]})


def test_min_time_coop_on_a_filleted_csv_in_mm_verifies_against_that_locus(cli, tmp_path):
    """Regression: the summary recorded the CSV's name only, so verify rebuilt it without its fillet
    and units and a good plan failed its own check (0.57 mm off "the locus")."""
    (tmp_path / "sq.csv").write_text("0,0\n20,0\n20,20\n0,20\n0,0\n")
    cfg = tmp_path / "c.toml"
    cfg.write_text('[cooperative]\nobjective = "min-time"\nlocus = "sq.csv"\nunits = "mm"\nfillet = 0.002\n')
    out = tmp_path / "sq"
    r = cli("coop", "--config", cfg, "--no-plots", "--out", out)
    assert r.returncode == 0, r.stderr
    (tmp_path / "sq.csv").unlink()  # the folder stands alone: verify uses its own copy
    v = cli("verify", out)
    assert v.returncode == 0, v.stdout + v.stderr
