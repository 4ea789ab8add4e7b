"""The two robots' split decided by the planner (servotraj/split.py): per block of a program and
along one locus, between the robots' acceleration and speed ratios, within their travel; equal
robots as before, to the bit."""
import functools
from pathlib import Path

import numpy as np
import pytest

from servotraj import InputError, _core, NoSolutionError, make_s_locus, mintime, program, split
from servotraj.io import jsonable
from servotraj.loci import locus_spec
from servotraj.machine import RobotLimits
from servotraj.mintime import plan_along
from servotraj.verify import verify_plan

#: A long rapid (velocity-bound) and a curvy feed (acceleration-bound), bench/split.py's program.
PROGRAM = Path(__file__).resolve().parents[2] / "bench" / "split_program.ngc"
#: A accelerates 4x harder, B is 4x faster: the acceleration ratio 0.8, the speed ratio 0.2.
ROBOT_A = {"amax": [2.0, 2.0], "vmax": [0.1, 0.1]}
ROBOT_B = {"amax": [0.5, 0.5], "vmax": [0.4, 0.4]}
A = RobotLimits((2.0, 2.0), vmax_m_s=(0.1, 0.1))
B = RobotLimits((0.5, 0.5), vmax_m_s=(0.4, 0.4))


def _plan(split_a=None, **tables):
    """bench/split.py's program under ROBOT_A/ROBOT_B, each table updated by ``tables``; verified."""
    assert set(tables) <= {"robot_a", "robot_b"}
    robots = {name: dict(limits, **tables.get(name, {})) for name, limits in (("robot_a", ROBOT_A),
                                                                               ("robot_b", ROBOT_B))}
    return _plan_file(PROGRAM, split_a, **robots)


def _counting(planner):
    calls = []

    @functools.wraps(planner)
    def counted(*args, **kwargs):
        calls.append(kwargs.get("split_a"))
        return planner(*args, **kwargs)

    return counted, calls


def test_ratios_and_when_the_split_is_searched():
    ra, rv = split.ratios(A, B)
    assert list(ra) == [0.8, 0.8] and list(rv) == pytest.approx([0.2, 0.2])
    assert split.searched(2, A, B)
    assert not split.searched(1, A, B)
    assert not split.searched(2, A, A)
    # Speed limits in the proportion of the accelerations: one ratio, nothing to decide.
    assert not split.searched(2, RobotLimits((2.0, 1.0), vmax_m_s=(0.2, 0.1)),
                              RobotLimits((1.0, 0.5), vmax_m_s=(0.1, 0.05)))
    # No speed limits: the acceleration ratio on both ends.
    assert not split.searched(2, RobotLimits((2.0, 1.0)), RobotLimits((1.0, 3.0)))
    # Both ratios clamped onto the same (4.15) bound: nothing to decide either.
    assert not split.searched(2, RobotLimits((0.1, 0.1), vmax_m_s=(0.01, 0.01)), RobotLimits((1.0, 1.0)), (0.35, 0.65))
    assert list(split.split_at(0.5, ra, rv)) == pytest.approx([0.5, 0.5])


def test_equal_robots_plan_once_with_the_proportional_split_to_the_last_bit():
    s = make_s_locus()
    same = RobotLimits((1.0, 1.0), vmax_m_s=(0.3, 0.3))
    counted, calls = _counting(plan_along)
    got = split.plan_split(counted, s, robot_a=same, robot_b=same, sample_time=0.002)
    assert calls == ["proportional"] and got.evaluations == 1
    base = plan_along(s, robot_a=same, robot_b=same, split_a="proportional")
    default = plan_along(s, robot_a=same, robot_b=same)
    for p in (got.plan, default):
        assert np.array_equal(p.robot_a, base.robot_a) and np.array_equal(p.robot_b, base.robot_b)
        assert p.split_a == (0.5, 0.5) and p.limit_s == base.limit_s


def test_a_program_under_equal_robots_plans_each_block_once(monkeypatch):
    counted, calls = _counting(mintime.plan_along)
    monkeypatch.setattr(mintime, "plan_along", counted)
    same = {"amax": [1.0, 1.0], "vmax": [0.3, 0.3]}
    p, summary = _plan(robot_a=same, robot_b=same)
    motion = [b for b in summary["program"]["blocks"] if b["kind"] in ("contour", "rapid")]
    assert len(calls) == len(motion) == 3 and all(c is None for c in calls)
    assert all(b["split_a"] == [0.5, 0.5] for b in motion)


def test_unequal_robots_along_a_locus_beat_the_proportional_split_and_verify():
    s = make_s_locus()
    a, b = RobotLimits((2.0, 2.0), vmax_m_s=(0.05, 0.05)), RobotLimits((0.5, 0.5), vmax_m_s=(0.2, 0.2))
    before = plan_along(s, robot_a=a, robot_b=b, split_a="proportional")
    p = plan_along(s, robot_a=a, robot_b=b)
    assert before.split_a == pytest.approx((0.8, 0.8))
    assert p.duration_s < 0.9 * before.duration_s
    assert 0.2 <= min(p.split_a) and max(p.split_a) < 0.8
    # The certificate is the robots' summed box, whatever the split.
    assert p.limit_s == before.limit_s and p.sampled_limit_s == before.sampled_limit_s
    assert p.duration_s >= p.sampled_limit_s
    report = verify_plan(p.columns(), p.summary(locus_spec("s")))
    assert report.ok, report.text()


def test_the_split_stays_within_the_contribution_bounds_when_asked():
    s = make_s_locus()
    a, b = RobotLimits((2.0, 2.0), vmax_m_s=(0.05, 0.05)), RobotLimits((0.5, 0.5), vmax_m_s=(0.2, 0.2))
    p = plan_along(s, robot_a=a, robot_b=b, split_within_contribution=True, contribution=(0.35, 0.65))
    assert all(0.35 <= r <= 0.65 for r in p.split_a)
    assert p.duration_s < plan_along(s, robot_a=a, robot_b=b, split_a="proportional",
                                     split_within_contribution=True).duration_s
    report = verify_plan(p.columns(), p.summary(locus_spec("s")))
    assert report.ok, report.text()


def test_split_a_of_plan_along_refuses_bad_values_naming_the_key():
    s = make_s_locus()
    for bad in ("half", (0.5,), (0.5, 1.5), (-0.1, 0.5), ("x", 0.5)):
        with pytest.raises(InputError, match="split_a"):
            plan_along(s, robot_a=A, robot_b=B, split_a=bad)
    fixed = plan_along(s, robot_a=A, robot_b=B, split_a=(0.3, 0.6))
    assert fixed.split_a == pytest.approx((0.3, 0.6))


def test_the_split_decided_per_block_beats_the_best_fixed_split_of_the_program():
    # Issue 12's Done-when: a program under two unequal robots. The rapid wants the speed ratio, the
    # curvy feed the acceleration ratio; no split fixed for the whole program gives both.
    decided, summary = _plan()
    blocks = [b for b in summary["program"]["blocks"] if "split_a" in b]
    # The straight rapids take their split per step (from the acceleration ratio 0.8 to near the
    # speed ratio 0.2 and back), the arcs the acceleration ratio.
    assert [b["kind"] for b in blocks] == ["rapid", "contour", "rapid"]
    for rapid in (blocks[0], blocks[2]):
        assert rapid["split_a"] == "per step"
        assert rapid["split_a_range"][0] < 0.3 and rapid["split_a_range"][1] == pytest.approx(0.8)
    assert blocks[1]["split_a"][0] == pytest.approx(0.8) and "split_a_range" not in blocks[1]
    grid = np.linspace(0.2, 0.8, 7)
    best = min(_plan([rx, ry])[0].duration_s for rx in grid for ry in grid)
    # 4.252 s against 5.720 s (bench/split.py, 21 x 21: 25.7% shorter).
    assert decided.duration_s < 0.8 * best
    assert decided.duration_s >= decided.limit_s


def test_a_fixed_split_a_setting_plans_every_block_at_it():
    p, summary = _plan([0.25, 0.35])
    assert all(b["split_a"] == [0.25, 0.35] for b in summary["program"]["blocks"] if "split_a" in b)
    with pytest.raises(InputError, match="split_a"):
        program.SCHEMA.load(overrides={"": {"program": str(PROGRAM), "split_a": [1.5, 0.5]}})


def test_a_split_that_leaves_the_travel_is_not_taken():
    # B starts at x = 0.15 and moves -(1 - r) 0.4 m in x along the first rapid: with its travel from
    # x = 0 it must take at most 0.375 of it, r >= 0.625, where the rapid alone would take r = 0.22.
    travel = {"travel": [[0.0, 1.0], [-1.0, 1.0]]}
    p, summary = _plan(robot_b=travel)
    rapid = next(b for b in summary["program"]["blocks"] if b["kind"] == "rapid")
    assert 0.625 <= rapid["split_a"][0] < 0.8
    assert p.robot_b[:, 0].min() >= 0.0
    free, free_summary = _plan()
    proportional, _ = _plan([0.8, 0.8], robot_b=travel)
    assert free.duration_s < p.duration_s < proportional.duration_s
    # The split taken is not the search's best, yet it carries the certificate (the same for every
    # split): a regression, it had none (limit_s 0).
    assert [b["limit_s"] for b in summary["program"]["blocks"]] == [b["limit_s"] for b in
                                                                    free_summary["program"]["blocks"]]
    assert summary["limit_s"] == free_summary["limit_s"]


def test_a_travel_that_only_a_split_outside_the_ratios_keeps_is_planned():
    # Even r = 0.8 takes B to x = 0.07 on the first rapid, below its travel from 0.1: the search's
    # candidates (between the ratios 0.2 and 0.8) all leave it, and this was refused (exit 1). The
    # split is free (no bounds): r >= 0.875 keeps B within it, and the travel windows find it.
    travel = {"travel": [[0.1, 1.0], [-1.0, 1.0]]}
    with pytest.raises(NoSolutionError, match="robot B leaves its x travel"):
        _plan([0.8, 0.8], robot_b=travel)
    p, summary = _plan(robot_b=travel)
    rapid = next(b for b in summary["program"]["blocks"] if b["kind"] == "rapid")
    assert rapid["split_a"][0] >= 0.875 - 1e-9 and p.robot_b[:, 0].min() >= 0.1


def test_where_no_split_keeps_the_travel_the_program_is_refused_naming_it():
    travel = {"travel": [[0.149, 1.0], [-1.0, 1.0]]}  # B may move 1 mm in -x; the rapid needs r >= 0.9975
    travel_a = {"travel": [[0.0, 0.3], [-1.0, 1.0]]}  # and A may move 0.15 m in +x: r <= 0.375
    with pytest.raises(NoSolutionError, match=r"no split of robot A's share within \[0, 1\] keeps both robots "
                                              r"within their x travel through motion block 1"):
        _plan(robot_a=travel_a, robot_b=travel)


def test_the_search_plans_at_most_twenty_four_candidates_and_keeps_to_one_time_budget():
    s = make_s_locus()
    a, b = RobotLimits((2.0, 2.0), vmax_m_s=(0.05, 0.05)), RobotLimits((0.5, 0.5), vmax_m_s=(0.2, 0.2))
    counted, calls = _counting(plan_along)
    got = split.plan_split(counted, s, robot_a=a, robot_b=b, sample_time=0.002)
    # One t for both axes (at most 10 plans), then one pass per axis (at most 14 plans more).
    assert got.evaluations == len(calls) <= 1 + len(split.COARSE_T) + split.REFINEMENTS + 1 + split.AXIS_PLANS
    assert calls[0] == "proportional" and got.t > 0
    # A budget used up by today's split's plan: nothing more is planned, that plan is returned.
    slow, slow_calls = _counting(plan_along)

    def spend(*args, **kwargs):
        p = slow(*args, **kwargs)
        import time
        time.sleep(0.05)
        return p

    spent = split.plan_split(functools.wraps(plan_along)(spend), s, robot_a=a, robot_b=b, sample_time=0.002,
                             time_budget=0.04)
    assert slow_calls == ["proportional"] and spent.t == 0.0
    assert spent.plan.split_a == pytest.approx((0.8, 0.8))


def _rapid_program(tmp_path, text="G21 G90\nG0 X400 Y300\nM2\n"):
    path = tmp_path / "rapid.ngc"
    path.write_text(text)
    return path


def _plan_file(path, split_a=None, robot_a=ROBOT_A, robot_b=ROBOT_B):
    """The program at ``path`` under these robots (and ``split_a`` if given), planned and verified."""
    overrides = {"": {"program": str(path), "plots": False}, "robot_a": dict(robot_a), "robot_b": dict(robot_b)}
    if split_a is not None:
        overrides[""]["split_a"] = list(split_a)
    p = program.plan(program.SCHEMA.load(overrides=overrides))
    summary = jsonable(p.summary())
    report = verify_plan(p.columns(), summary)
    assert report.ok, report.text()
    return p, summary


def test_a_straight_rapid_with_its_split_per_step_beats_every_fixed_split_and_verifies(tmp_path):
    # One 500 mm rapid under unequal robots: A accelerates fast and cruises slowly, B the reverse. Each
    # robot on its own profile along the line (the split of each step is the planner's), the pair
    # goes R_A + R_B in N steps; a fixed split goes at most that.
    path = _rapid_program(tmp_path)
    p, summary = _plan_file(path)
    rapid = next(b for b in summary["program"]["blocks"] if b["kind"] == "rapid")
    assert rapid["split_a"] == "per step"
    grid = np.linspace(0.2, 0.8, 13)
    fixed = [_plan_file(path, [rx, ry])[0].duration_s for rx in grid for ry in grid]
    assert p.duration_s < min(fixed) - 0.05  # 1.442 s against 1.588 s for the per-block search
    # And it is the least time: at the robots' own reach bound on x (split.reach_bound_s), which
    # every fixed split's plan respects too; the summed box's certificate (0.998 s) is below both.
    line = _core.Locus((0.0, 0.0)).line_to((0.4, 0.3))
    bound = split.reach_bound_s(line, A, B, 0.002)
    assert rapid["limit_s"] == pytest.approx(bound) and rapid["duration_s"] == pytest.approx(bound)
    assert min(fixed) >= p.limit_s and p.duration_s == pytest.approx(p.limit_s)
    assert plan_along(line, robot_a=A, robot_b=B, split_a="proportional").sampled_limit_s < 0.9 * bound
    # Robot A's share of a step: the acceleration ratio at both ends, less at cruise.
    da = np.linalg.norm(np.diff(p.robot_a, axis=0), axis=1)
    dc = np.linalg.norm(np.diff(p.relative, axis=0), axis=1)
    share = da[dc > 1e-12] / dc[dc > 1e-12]
    assert share.max() == pytest.approx(0.8) and share.min() < 0.3
    assert share.min() == pytest.approx(rapid["split_a_range"][0])
    # Both robots move along the line, in opposite directions, and the relative motion is the rapid.
    assert np.allclose(p.relative[-1], [0.4, 0.3], atol=1e-12)
    assert np.all(np.diff(p.robot_a[:, 0]) >= 0) and np.all(np.diff(p.robot_b[:, 0]) <= 0)
    assert p.duration_s >= p.limit_s


def test_the_split_per_step_is_exact_on_a_line_and_gives_equal_robots_nothing():
    line = _core.Locus((0.0, 0.0)).line_to((0.4, 0.3))
    T = 0.002
    fixed = plan_along(line, robot_a=A, robot_b=B, split_a="proportional", sample_time=T)
    step = split.step_split_plan(fixed, line, A, B, T)
    # A along d = (0.8, 0.6): 2.5 m/s^2 and 0.125 m/s, B 0.625 m/s^2 and 0.5 m/s: the least N whose
    # summed sampled reach covers the 0.5 m.
    hA, vA, hB, vB = 2.5 * T * T, 0.125 * T, 0.625 * T * T, 0.5 * T
    n = round(step.duration_s / T)
    assert split.sampled_reach(n, hA, vA) + split.sampled_reach(n, hB, vB) >= 0.5
    assert split.sampled_reach(n - 1, hA, vA) + split.sampled_reach(n - 1, hB, vB) < 0.5
    st = split.step_split_of(step)
    assert st.a_m[-1] + st.b_m[-1] == pytest.approx(0.5, abs=1e-15) and step.s.size == n + 1
    # Equal robots: the proportional split already reaches R_A + R_B, nothing to win (and
    # plan_split never gets there: searched() is False).
    same = RobotLimits((1.0, 1.0), vmax_m_s=(0.3, 0.3))
    base = plan_along(line, robot_a=same, robot_b=same, split_a="proportional", sample_time=T)
    assert split.step_split_plan(base, line, same, same, T).duration_s == base.duration_s
    assert not split.searched(2, same, same)
    # Not one line: not planned per step.
    assert split.step_split_plan(fixed, make_s_locus(), A, B, T) is None


def test_a_split_per_step_that_leaves_the_travel_is_not_taken(tmp_path):
    # B starts at x = 0.15 (the default start) and would move 0.26 m in -x per step: its travel from
    # x = 0 leaves it the fixed splits only; a wide travel keeps the split per step.
    path = _rapid_program(tmp_path)
    tight = dict(ROBOT_B, travel=[[0.0, 1.0], [-1.0, 1.0]])
    p, summary = _plan_file(path, robot_b=tight)
    rapid = next(b for b in summary["program"]["blocks"] if b["kind"] == "rapid")
    assert rapid["split_a"] != "per step" and p.robot_b[:, 0].min() >= 0.0
    wide = dict(ROBOT_B, travel=[[-1.0, 1.0], [-1.0, 1.0]])
    q, q_summary = _plan_file(path, robot_b=wide)
    assert next(b for b in q_summary["program"]["blocks"] if b["kind"] == "rapid")["split_a"] == "per step"
    assert q.duration_s < p.duration_s


@pytest.mark.parametrize("feed", [3000, 30000])
def test_a_one_line_feed_block_per_step_keeps_its_feed_and_verifies(tmp_path, feed):
    # A regression: at F3000 the split per step's end was put on its last step alone and robot B's x''
    # went 1e-8 m/s^2 over its limit. At F30000 the feed caps the summed cruise below vA + vB.
    path = _rapid_program(tmp_path, f"G21 G90\nG1 X400 Y300 F{feed}\nM2\n")
    p, summary = _plan_file(path)
    block = summary["program"]["blocks"][0]
    assert block["split_a"] == "per step"
    speed = np.linalg.norm(np.diff(p.relative, axis=0), axis=1) / 0.002
    assert speed.max() <= feed / 60000 * (1 + 1e-9)
    fixed, _ = _plan_file(path, [0.8, 0.8])
    assert p.duration_s < fixed.duration_s


@pytest.mark.parametrize("text", ["G21 G90\nG0 X-5\nM2\n", "G21 G90\nG2 X-4 Y0 I-2 J0 F6000\nM2\n"])
def test_a_travel_is_searched_even_where_the_first_split_lands_on_its_certificate(tmp_path, text):
    # Review 3: the acceleration ratio's plan lay within a period of its certificate, so the search
    # stopped there; with a travel checked later that one plan took robot A out of it (x >= 0.148)
    # and the program exited 1, where other splits stay within the travel.
    path = _rapid_program(tmp_path, text)
    tight = dict(ROBOT_A, travel=[[0.148, 1.0], [-1.0, 1.0]])
    p, _ = _plan_file(path, robot_a=tight)
    assert p.robot_a[:, 0].min() >= 0.148


def test_robots_whose_ratios_agree_to_rounding_are_not_searched():
    # Review 3: 0.3 / 0.8 is 0.37499999999999994 and 1.5 / 4 is 0.375: proportional robots, whose
    # exact comparison searched ten splits for one answer.
    a = RobotLimits((1.5, 1.5), vmax_m_s=(0.3, 0.3))
    b = RobotLimits((2.5, 2.5), vmax_m_s=(0.5, 0.5))
    ra, rv = split.ratios(a, b)
    assert np.any(ra != rv)
    assert not split.searched(2, a, b)


def _shares(p):
    """Robot A's share |dA| / |dC| of every moving step of a plan's samples."""
    da = np.linalg.norm(np.diff(p.robot_a, axis=0), axis=1)
    dc = np.linalg.norm(np.diff(p.relative, axis=0), axis=1)
    return da[dc > 1e-12] / dc[dc > 1e-12]


def _bounded(lo=0.35, hi=0.65, path=PROGRAM):
    overrides = {"": {"program": str(path), "plots": False, "contribution_min": lo, "contribution_max": hi},
                 "robot_a": dict(ROBOT_A), "robot_b": dict(ROBOT_B)}
    p = program.plan(program.SCHEMA.load(overrides=overrides))
    return p, jsonable(p.summary())


def test_given_contribution_bounds_hold_on_every_step_of_a_program_and_verify_checks_them():
    # Issue 12 item 4: the split within the (4.15) bounds when they are given. Before, the summary
    # stated 0.35 / 0.65 while the rapids' split per step took A's share from 0.217 to 0.800.
    p, summary = _bounded()
    assert summary["limits"]["contribution_applied"] is True
    assert (summary["limits"]["contribution_min"], summary["limits"]["contribution_max"]) == (0.35, 0.65)
    share = _shares(p)
    assert share.min() >= 0.35 - 1e-9 and share.max() <= 0.65 + 1e-9
    blocks = [b for b in summary["program"]["blocks"] if "split_a" in b]
    for b in blocks:
        low, high = b["split_a_range"] if b["split_a"] == "per step" else (min(b["split_a"]), max(b["split_a"]))
        assert 0.35 - 1e-9 <= low <= high <= 0.65 + 1e-9, b
    # The rapids still take their split per step, from one bound to the other.
    assert [b["split_a"] for b in blocks if b["kind"] == "rapid"] == ["per step"] * 2
    report = verify_plan(p.columns(), summary)
    assert report.ok, report.text()
    assert any("contribution_max" in c.name for c in report.checks)
    # The free split is shorter with these robots (their ratios 0.2 and 0.8 lie outside the bounds).
    free, _ = _plan()
    assert free.duration_s < p.duration_s


def test_without_bounds_the_split_is_free_and_the_summary_says_so():
    p, summary = _plan()
    lim = summary["limits"]
    assert lim["contribution_applied"] is False and lim["contribution_min"] is None and lim["contribution_max"] is None
    assert _shares(p).min() < 0.3  # the per-step rapids, outside what (4.15)'s defaults would allow
    # One bound alone: the other is 0 or 1, and (4.15) bounds both robots' shares (B's is 1 - A's), so
    # contribution_max = 0.7 holds A within [0.3, 0.7] (review: A's share fell to 0.207, B's rose to 0.793).
    one, one_summary = _bounded(lo=None, hi=0.7)
    assert (one_summary["limits"]["contribution_min"], one_summary["limits"]["contribution_max"]) == (
        pytest.approx(0.3), 0.7)
    assert _shares(one).min() >= 0.3 - 1e-9 and _shares(one).max() <= 0.7 + 1e-9


def test_a_fixed_split_a_outside_given_bounds_is_refused_naming_the_key():
    overrides = {"": {"program": str(PROGRAM), "plots": False, "contribution_min": 0.35, "split_a": [0.2, 0.5]},
                 "robot_a": dict(ROBOT_A), "robot_b": dict(ROBOT_B)}
    with pytest.raises(InputError, match=r"split_a: .* outside the contribution bounds \[0.35, 0.65\]"):
        program.plan(program.SCHEMA.load(overrides=overrides))


def _bounded_rapid_cli(tmp_path):
    """The rapid program planned by the CLI under unequal robots within 0.35 / 0.65: (its source, the
    machine file, the output folder)."""
    from servotraj import cli

    src = _rapid_program(tmp_path)
    cfg = tmp_path / "m.toml"
    cfg.write_text("[robot_a]\namax = [2.0, 2.0]\nvmax = [0.1, 0.1]\n[robot_b]\namax = [0.5, 0.5]\nvmax = [0.4, 0.4]\n")
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--config", str(cfg), "--contribution-min", "0.35", "--contribution-max",
                     "0.65", "--out", str(out), "--no-plots", "--quiet"]) == 0
    return src, cfg, out


def test_verify_refuses_a_csv_whose_shares_break_the_bounds_its_summary_states(tmp_path, capsys):
    import json

    from servotraj import cli
    from servotraj.io import read_csv, write_csv

    src, cfg, out = _bounded_rapid_cli(tmp_path)
    assert cli.main(["verify", str(out)]) == 0
    cols = read_csv(out / "trajectory.csv")
    names = list(cols)
    # Both robots moved by one smooth g(t) along the line: the relative motion is unchanged, robot A's
    # share of a step grows by g' / |dC| (up to about 0.1 at cruise).
    t = np.asarray(cols["t"], float)
    g = 0.02 * (1 - np.cos(2 * np.pi * (t - t[0]) / (t[-1] - t[0]))) / 2
    for axis, d in (("x", 0.8), ("y", 0.6)):
        cols[f"{axis}a"] = np.asarray(cols[f"{axis}a"], float) + g * d
        cols[f"{axis}b"] = np.asarray(cols[f"{axis}b"], float) + g * d
    write_csv(out / "trajectory.csv", names, [cols[n] for n in names])
    capsys.readouterr()
    assert cli.main(["verify", str(out)]) == 1
    failed = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip() and not ln.strip().startswith("ok")]
    assert any("contribution_m" in ln for ln in failed), failed
    # The free split's plan under a summary that states the bounds (main's summary did): the share
    # checks alone fail.
    free = tmp_path / "free"
    assert cli.main(["program", str(src), "--config", str(cfg), "--out", str(free), "--no-plots", "--quiet"]) == 0
    assert cli.main(["verify", str(free)]) == 0
    summary = json.loads((free / "summary.json").read_text())
    summary["limits"].update(contribution_min=0.35, contribution_max=0.65, contribution_applied=True)
    (free / "summary.json").write_text(json.dumps(summary))
    capsys.readouterr()
    assert cli.main(["verify", str(free)]) == 1
    failed = [ln for ln in capsys.readouterr().out.splitlines()[1:] if ln.strip() and not ln.strip().startswith("ok")]
    assert failed and all("contribution_m" in ln for ln in failed), failed


def test_verify_refuses_a_robot_that_runs_against_the_relative_motion(tmp_path, capsys):
    # Review: the share was |dA| / |dC|, which drops the sign. A rewritten as A0 - (A - A0) and B as
    # B - 2 (A - A0) leave xc, yc as they were and |dA| too, with A's signed share -0.35..-0.65: it
    # verified (B's limits raised tenfold in the summary so that only the shares can fail).
    import json

    from servotraj import cli
    from servotraj.io import read_csv, write_csv

    *_, out = _bounded_rapid_cli(tmp_path)
    cols = read_csv(out / "trajectory.csv")
    names = list(cols)
    for axis in "xy":
        a, b = np.asarray(cols[f"{axis}a"], float), np.asarray(cols[f"{axis}b"], float)
        cols[f"{axis}a"], cols[f"{axis}b"] = a[0] - (a - a[0]), b - 2 * (a - a[0])
    write_csv(out / "trajectory.csv", names, [cols[n] for n in names])
    summary = json.loads((out / "summary.json").read_text())
    rb = summary["limits"]["robot_b"]
    rb.update(amax_m_s2=[10 * v for v in rb["amax_m_s2"]], vmax_m_s=[10 * v for v in rb["vmax_m_s"]])
    (out / "summary.json").write_text(json.dumps(summary))
    capsys.readouterr()
    assert cli.main(["verify", str(out)]) == 1
    failed = [ln for ln in capsys.readouterr().out.splitlines()[1:] if ln.strip() and not ln.strip().startswith("ok")]
    assert failed and all("contribution_m" in ln for ln in failed), failed

def test_sampled_reach_sums_the_steps():
    rng = np.random.default_rng(3)
    for _ in range(200):
        n = int(rng.integers(0, 400))
        h = float(rng.uniform(1e-7, 1e-5))
        v = float(rng.choice([np.inf, rng.uniform(h, 200 * h)]))
        k = np.arange(1, n + 1)
        brute = float(np.minimum(np.minimum(k, n + 1 - k) * h, v).sum())
        assert split.sampled_reach(n, h, v) == pytest.approx(brute, rel=1e-12, abs=0.0)


def _csv_locus(tmp_path, points):
    """A polyline locus from a CSV file (m), and the spec a summary records to rebuild it."""
    from servotraj.loci import load_locus

    path = tmp_path / "locus.csv"
    path.write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in points))
    return load_locus(str(path)), locus_spec(str(path))


def test_each_axis_takes_its_own_place_between_its_ratios_where_that_is_shorter(tmp_path):
    # A long x leg (speed-bound: wants the speed ratio on x) and a short y leg (acceleration-bound:
    # wants the acceleration ratio on y), an exact stop between.
    line, spec = _csv_locus(tmp_path, [(0.0, 0.0), (0.4, 0.0), (0.4, 0.01)])
    counted, calls = _counting(plan_along)
    got = split.plan_split(counted, line, robot_a=A, robot_b=B, sample_time=0.002)
    tx, ty = got.t_axes
    assert tx != ty and tx > ty  # x towards the speed ratio, y towards the acceleration ratio
    joint = [plan_along(line, robot_a=A, robot_b=B, split_a=split.split_at(t, *split.ratios(A, B)))
             for t in np.linspace(0, 1, 21)]
    assert got.plan.duration_s < min(p.duration_s for p in joint) - 0.01
    # The extra plans are bounded: per axis two probes, three coarse and AXIS_REFINEMENTS golden steps.
    assert got.evaluations == len(calls) <= 1 + len(split.COARSE_T) + split.REFINEMENTS + 1 + split.AXIS_PLANS
    p = plan_along(line, robot_a=A, robot_b=B)
    assert p.split_a == pytest.approx(tuple(split.split_at(np.asarray(got.t_axes), *split.ratios(A, B))))
    report = verify_plan(p.columns(), p.summary(spec))
    assert report.ok, report.text()


def test_plan_along_takes_the_split_per_step_on_one_line(tmp_path):
    line, spec = _csv_locus(tmp_path, [(0.0, 0.0), (0.4, 0.3)])
    p = plan_along(line, robot_a=A, robot_b=B)
    fixed = plan_along(line, robot_a=A, robot_b=B, split_a="proportional")
    assert split.step_split_of(p) is not None
    assert p.duration_s == pytest.approx(split.reach_bound_s(line, A, B, 0.002))
    assert p.duration_s < fixed.duration_s - 0.1  # 1.442 s against 1.588 s for the per-block search
    assert p.sampled_limit_s == pytest.approx(p.duration_s)
    assert np.allclose(p.relative[-1], [0.4, 0.3], atol=1e-12) and p.t.size == p.s.size
    # Within given bounds, the same rules as a program's block.
    q = plan_along(line, robot_a=A, robot_b=B, split_within_contribution=True, contribution=(0.35, 0.65))
    assert split.step_split_of(q) is not None
    assert 0.35 - 1e-9 <= _shares(q).min() and _shares(q).max() <= 0.65 + 1e-9
    for plan in (p, q):
        report = verify_plan(plan.columns(), plan.summary(spec))
        assert report.ok, report.text()
    # Written from s by the caller (sample_columns=False): the fixed splits only.
    r = plan_along(line, robot_a=A, robot_b=B, sample_columns=False)
    assert split.step_split_of(r) is None


# --- Eighth stop: travel and (4.15) bounds together, the per-step split under a cap, the summary of
# --- a per-step plan, the bounds in the warnings, the signed share in mintime's check, the certificate
# --- under the bounds.

def _settings(path, lo=None, hi=None, split_a=None, robot_a=ROBOT_A, robot_b=ROBOT_B):
    overrides = {"": {"program": str(path), "plots": False}, "robot_a": dict(robot_a), "robot_b": dict(robot_b)}
    if lo is not None:
        overrides[""].update(contribution_min=lo, contribution_max=hi)
    if split_a is not None:
        overrides[""]["split_a"] = list(split_a)
    return program.SCHEMA.load(overrides=overrides)


def _verified(settings):
    p = program.plan(settings)
    summary = jsonable(p.summary())
    report = verify_plan(p.columns(), summary)
    assert report.ok, report.text()
    return p, summary


def _hull(p, margin=1e-6):
    """Each robot's travel: the box of its samples in plan ``p``, ``margin`` wider."""
    def box(x):
        return {"travel": [[float(x[:, j].min()) - margin, float(x[:, j].max()) + margin] for j in (0, 1)]}

    return box(p.robot_a), box(p.robot_b)


TWO_RAPIDS = "G21 G90\nG0 X400\nG4 P0.1\nG0 X800\nM2\n"


def test_travel_and_bounds_together_plan_what_a_split_per_program_allows(tmp_path):
    # Two 400 mm rapids in +x, bounds [0.35, 0.65], robot B's travel what the split 0.55 on both
    # needs (B moves (1 - r) 0.4 m in -x each time). The greedy search took the first rapid's
    # fastest split, 0.35 (B moves 0.26 m), and left the second no split within the bounds
    # (r >= 0.75): exit 1 for a program a split of 0.55 for both plans.
    path = _rapid_program(tmp_path, TWO_RAPIDS)
    fixed, _ = _verified(_settings(path, 0.35, 0.65, split_a=[0.55, 0.55]))
    _, travel_b = _hull(fixed)
    p, summary = _verified(_settings(path, 0.35, 0.65, robot_b=dict(ROBOT_B, **travel_b)))
    assert p.robot_b[:, 0].min() >= travel_b["travel"][0][0]
    # The windows make each block's split one the rest can follow, not the best split over all the
    # blocks together: here within 1% of the split 0.55 for both (4.852 s against 4.826 s).
    assert p.duration_s < 1.01 * fixed.duration_s
    assert all(0.35 - 1e-9 <= s <= 0.65 + 1e-9 for s in _shares(p))


def test_travel_no_split_within_the_bounds_allows_is_refused_before_planning(tmp_path, monkeypatch):
    # Two 0.4 m rapids in +x: robot B moves at least (1 - 0.65) 0.4 = 0.14 m in -x along each, 0.28 m
    # in all, and its travel leaves it 0.25 m: no split within the bounds plans the second rapid,
    # whatever the first took. Refused, naming the axis, the bounds and the block, before any plan.
    path = _rapid_program(tmp_path, TWO_RAPIDS)
    start_b = program.SCHEMA.load(overrides={"": {"program": str(path)}})[""]["start_b"]
    travel = {"travel": [[start_b[0] - 0.25, 1.0], [-1.0, 1.0]]}
    counted, calls = _counting(plan_along)
    monkeypatch.setattr(mintime, "plan_along", counted)
    with pytest.raises(NoSolutionError, match=r"no split of robot A's share within \[0.35, 0.65\] keeps both "
                                              r"robots within their x travel through motion block 2"):
        program.plan(_settings(path, 0.35, 0.65, robot_b=dict(ROBOT_B, **travel)))
    assert not calls


@pytest.mark.parametrize("seed", range(6))
def test_travel_and_bounds_random_programs_with_a_feasible_split_always_plan(tmp_path, seed):
    # Random programs of rapids, lines and arcs; a random fixed split within the bounds planned
    # first, and both robots' travel set to the box its samples fill: that split keeps both within
    # it, so the planner must find a plan (before, the greedy search refused some: exit 1).
    rng = np.random.default_rng(seed)
    lines = ["G21 G90"]
    x, y = 0.0, 0.0
    for _ in range(int(rng.integers(3, 7))):
        kind = rng.choice(["G0", "G1", "G2"])
        nx, ny = x + float(rng.uniform(-150, 150)), y + float(rng.uniform(-150, 150))
        if kind == "G2":
            lines.append(f"G2 X{nx:.3f} Y{ny:.3f} I{(nx - x) / 2:.3f} J{(ny - y) / 2:.3f} F6000")
        else:
            lines.append(f"{kind} X{nx:.3f} Y{ny:.3f}" + (" F6000" if kind == "G1" else ""))
        lines.append("G4 P0.01")
        x, y = nx, ny
    path = _rapid_program(tmp_path, "\n".join(lines) + "\nM2\n")
    lo, hi = 0.35, 0.65
    r = [float(v) for v in rng.uniform(lo, hi, 2)]
    fixed, _ = _verified(_settings(path, lo, hi, split_a=r))
    travel_a, travel_b = _hull(fixed)
    p, _ = _verified(_settings(path, lo, hi, robot_a=dict(ROBOT_A, **travel_a), robot_b=dict(ROBOT_B, **travel_b)))
    for robot, travel in ((p.robot_a, travel_a), (p.robot_b, travel_b)):
        for j in (0, 1):
            assert travel["travel"][j][0] <= robot[:, j].min() and robot[:, j].max() <= travel["travel"][j][1]


def test_the_split_per_step_under_a_feed_and_bounds_reaches_its_bound(tmp_path):
    # One G1 at F6000 (0.1 m/s) within [0.35, 0.65]: the cap was shared in the proportion of the
    # unbounded accelerations (A 0.08, B 0.02 of the 0.1 m/s) and the bounds then lowered A's part
    # alone (to 0.037): the pair cruised at 0.057 m/s where a split within the bounds reaches 0.1.
    line = _core.Locus((0.0, 0.0)).line_to((0.4133, 0.0))  # 0.4 m (k C T) is reached to an ulp: a tie
    T, within, cap = 0.002, (0.35, 0.65), 0.1
    base = plan_along(line, robot_a=A, robot_b=B, split_a=(0.65, 0.65), sample_time=T,
                      segment_max_speed_m_s=[cap], split_within_contribution=True, contribution=within)
    step = split.step_split_plan(base, line, A, B, T, cap, within)
    speed = np.diff(step.s) / T
    assert 0.99 * cap < speed.max() <= cap * (1 + 1e-9)  # 0.057 m/s before
    # Least time: on the bound no plan within the bounds and the cap beats (split.reach_bound_s).
    assert step.duration_s == pytest.approx(split.reach_bound_s(line, A, B, T, within, cap))
    assert step.duration_s <= base.duration_s


def test_a_plan_per_step_says_what_it_is_not_what_its_fixed_split_was(tmp_path):
    # plan_along's plan per step copied the fixed split's counters and relative limits: its relative
    # motion accelerated beyond the relative_amax_m_s2 it declared, with the fixed plan's fold-backs.
    line, spec = _csv_locus(tmp_path, [(0.0, 0.0), (0.4, 0.3)])
    p = plan_along(line, robot_a=A, robot_b=B)
    assert split.step_split_of(p) is not None
    acc = np.abs(np.diff(np.vstack([p.relative[:1], p.relative, p.relative[-1:]]), n=2, axis=0)) / 0.002 ** 2
    assert np.all(acc.max(axis=0) <= np.asarray(p.relative_amax_m_s2) * (1 + 1e-9))
    assert p.stats["steps"] == p.s.size - 1 and p.stats["fold_backs"] == 0 and p.stats["trials"] == 0
    summary = p.summary(spec)
    assert summary["fold_backs"] == 0 and summary["limits"]["relative_amax_m_s2"] == list(p.relative_amax_m_s2)


def test_the_warnings_name_the_bounds_where_they_bind(tmp_path):
    path = _rapid_program(tmp_path, TWO_RAPIDS)
    p = program.plan(_settings(path, 0.35, 0.65))
    bind = [w for w in p.warnings if "contribution bounds" in w]
    assert len(bind) == 1 and "[0.35, 0.65] bind" in bind[0] and "acceleration ratio 0.8" in bind[0]
    assert "speed ratio 0.2" in bind[0] and "limit_s is the bound under them" in bind[0]
    # Ratios within the bounds: nothing to say.
    wide = program.plan(_settings(path, 0.1, 0.9))
    assert not [w for w in wide.warnings if "contribution bounds" in w]


def test_mintime_verify_checks_the_signed_share_of_each_axis(tmp_path):
    # A split of (0.2, 0.8) along a diagonal: |dA| / |dC| = 0.583 lies within [0.35, 0.65], the
    # shares of x and y do not. mintime's check read |dA| / |dC| and passed it.
    line, spec = _csv_locus(tmp_path, [(0.0, 0.0), (0.3, 0.3)])
    p = plan_along(line, robot_a=A, robot_b=B, split_a=(0.2, 0.8), split_within_contribution=True,
                   contribution=(0.35, 0.65))
    assert 0.35 < _shares(p).min() and _shares(p).max() < 0.65
    summary = p.summary(spec)
    assert summary["contribution_min"] == pytest.approx(0.2) and summary["contribution_max"] == pytest.approx(0.8)
    report = verify_plan(p.columns(), summary)
    assert not report.ok and "robot A's share of each step" in report.text()
    ok = plan_along(line, robot_a=A, robot_b=B, split_a=(0.4, 0.6), split_within_contribution=True,
                    contribution=(0.35, 0.65))
    assert verify_plan(ok.columns(), ok.summary(spec)).ok


def test_the_certificate_under_the_bounds_is_theirs_and_no_plan_beats_it(tmp_path):
    # bench/split.py's program within [0.35, 0.65]: limit_s was the free split's (the gap showed the
    # bounds' cost as the planner's); now the bound under the bounds, still below every plan.
    free, _ = _verified(_settings(PROGRAM))
    bounded, _ = _verified(_settings(PROGRAM, 0.35, 0.65))
    assert bounded.limit_s > 1.1 * free.limit_s and abs(bounded.optimality_gap) < 0.01  # 22% before
    # One period of slack: the contour's sampled certificate counts one step more than its plan, as
    # it does for equal robots whose box is the planner's (the strict xfail below), not the bounds.
    T = 0.002
    assert bounded.duration_s >= bounded.limit_s - T
    for r in ([0.35, 0.35], [0.5, 0.5], [0.65, 0.65], [0.35, 0.65], [0.65, 0.35]):
        fixed, _ = _verified(_settings(PROGRAM, 0.35, 0.65, split_a=r))
        # A fixed split's own certificate is the bounds' box alone (no reach bound): never above.
        assert fixed.duration_s >= bounded.limit_s - T and fixed.limit_s <= bounded.limit_s + 1e-12


@pytest.mark.xfail(strict=True, reason="the sampled certificate (mintime.cpp) of bench/split_program.ngc's "
                   "blended contour counts one step more than its plan, also for equal robots whose box is the "
                   "planner's: 1.690 s planned against 1.6916 s (the _CERT_ONE_STEP_OVER class of "
                   "test_program_regressions.py)")
def test_the_contour_of_the_split_program_plans_at_or_above_its_certificate(tmp_path):
    text = PROGRAM.read_text().splitlines()
    path = _rapid_program(tmp_path, "\n".join(["G21 G90 G64 P0.01", "G0 X400 Y300", *text[4:25], "M2"]) + "\n")
    same = {"amax": [1.0 / 1.4, 1.0 / 1.4], "vmax": [1.0 / 7.0, 1.0 / 7.0]}  # the box 1.43 m/s^2, 0.286 m/s
    p, _ = _verified(_settings(path, robot_a=same, robot_b=same))
    contour = next(b for b in p.blocks if b.kind == "contour")
    assert contour.duration_s >= contour.limit_s - 1e-9


@pytest.mark.parametrize("seed", range(8))
def test_the_certificate_under_the_bounds_stays_below_every_plan_on_random_cases(seed):
    rng = np.random.default_rng(100 + seed)
    T = 0.002
    ra = RobotLimits(tuple(rng.choice([0.3, 1.0, 2.5], 2)), vmax_m_s=tuple(rng.choice([0.05, 0.1, 0.4], 2)))
    rb = RobotLimits(tuple(rng.choice([0.3, 1.0, 2.5], 2)), vmax_m_s=tuple(rng.choice([0.05, 0.1, 0.4], 2)))
    lo = float(rng.choice([0.2, 0.35, 0.45]))
    within = (lo, 1.0 - lo)
    end = rng.uniform(-0.3, 0.3, 2)
    loci = [_core.Locus((0.0, 0.0)).line_to(tuple(end)), make_s_locus()]
    caps = [None, [float(rng.choice([0.05, 0.2]))]]
    for locus, cap in zip(loci, caps):
        kw = dict(robot_a=ra, robot_b=rb, sample_time=T, split_within_contribution=True, contribution=within)
        if cap is not None:
            kw["segment_max_speed_m_s"] = cap * locus.segment_count
        decided = plan_along(locus, **kw)
        bound = decided.sampled_limit_s
        assert decided.duration_s >= bound - 1e-12
        for rx in np.linspace(lo, 1 - lo, 3):
            for ry in np.linspace(lo, 1 - lo, 3):
                p = plan_along(locus, split_a=(rx, ry), **kw)
                assert p.duration_s >= bound - 1e-12
