"""The two robots' split decided by the planner (servotraj/split.py): per block of a program and
along one locus, between the robots' acceleration and speed ratios, within their travel; equal
robots as before, to the bit."""
import functools
from pathlib import Path

import numpy as np
import pytest

from servotraj import InputError, NoSolutionError, make_s_locus, mintime, program, split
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
    overrides = {"": {"program": str(PROGRAM), "plots": False}, "robot_a": dict(ROBOT_A), "robot_b": dict(ROBOT_B)}
    for table, values in tables.items():
        overrides.setdefault(table, {}).update(values)
    if split_a is not None:
        overrides[""]["split_a"] = list(split_a)
    p = program.plan(program.SCHEMA.load(overrides=overrides))
    summary = jsonable(p.summary())
    report = verify_plan(p.columns(), summary)
    assert report.ok, report.text()
    return p, summary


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
    shares = {b["kind"]: b["split_a"] for b in summary["program"]["blocks"] if "split_a" in b}
    assert shares["rapid"][0] < 0.3 and shares["contour"][0] == pytest.approx(0.8)
    grid = np.linspace(0.2, 0.8, 7)
    best = min(_plan([rx, ry])[0].duration_s for rx in grid for ry in grid)
    # 4.546 s against 5.720 s (bench/split.py, 21 x 21: 20.5% shorter).
    assert decided.duration_s < 0.85 * best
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


def test_where_every_split_leaves_the_travel_the_error_is_todays():
    travel = {"travel": [[0.1, 1.0], [-1.0, 1.0]]}  # even r = 0.8 takes B to x = 0.07
    with pytest.raises(NoSolutionError) as today:
        _plan([0.8, 0.8], robot_b=travel)
    with pytest.raises(NoSolutionError) as decided:
        _plan(robot_b=travel)
    assert "robot B leaves its x travel" in str(decided.value) and str(decided.value) == str(today.value)


def test_the_search_plans_at_most_a_dozen_candidates_and_keeps_to_one_time_budget():
    s = make_s_locus()
    a, b = RobotLimits((2.0, 2.0), vmax_m_s=(0.05, 0.05)), RobotLimits((0.5, 0.5), vmax_m_s=(0.2, 0.2))
    counted, calls = _counting(plan_along)
    got = split.plan_split(counted, s, robot_a=a, robot_b=b, sample_time=0.002)
    assert got.evaluations == len(calls) <= 1 + len(split.COARSE_T) + split.REFINEMENTS + 1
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
