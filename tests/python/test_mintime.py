"""mintime Python API: durations against the certificate, limits re-checked on the samples with
numpy here (independent of the planner), contributions, and bad inputs."""
import math

import numpy as np
import pytest

from servotraj import InputError, NoSolutionError, _core, make_polyline, make_s_locus, make_v_locus
from servotraj.loci import locus_spec
from servotraj.mintime import limit
from servotraj.mintime import plan_along as plan
from servotraj.verify import verify_plan
from servotraj.verify.mintime import distance_to_segments

CASES = [("s", 1.0, 1), ("s", 1.0, 2), ("v", 0.5, 1), ("v", 0.5, 2)]
LOCI = {"s": make_s_locus, "v": make_v_locus}


def _second_differences(p):
    padded = np.vstack([p[:1], p, p[-1:]])
    return np.diff(padded, n=2, axis=0)


def _check_samples(p):
    T, a = p.sample_time_s, p.amax
    for robot in (p.robot_a, p.robot_b):
        scale = np.abs(robot).max()
        assert np.abs(_second_differences(robot)).max() <= a * T * T + 64 * np.finfo(float).eps * scale
    dev = distance_to_segments(p.relative, list(p.locus.segments))
    assert dev.max() < 1e-12
    assert np.allclose(p.relative[0], p.locus.start, atol=1e-15)
    assert np.allclose(p.relative[-1], p.locus.end, atol=1e-12)


@pytest.mark.parametrize("name,amax,robots", CASES)
def test_improved_within_half_percent_of_the_limit(name, amax, robots):
    p = plan(LOCI[name](), amax=amax, robots=robots)
    # Reference limits of docs/assumptions.md (S: 0.85397 / 0.60385 s; V: 1.2106 / 0.85605 s).
    reference = {("s", 1): 0.85397, ("s", 2): 0.60385, ("v", 1): 1.2106, ("v", 2): 0.85605}[(name, robots)]
    assert p.limit_s == pytest.approx(reference, rel=5e-4)
    assert p.optimality_gap <= 0.005
    assert p.duration_s >= p.limit_s - 1.5 * p.sample_time_s
    # The sampled certificate is a lower bound (the continuous limit is not: S with two robots beats it).
    assert p.sampled_limit_s <= p.duration_s <= p.sampled_limit_s * 1.005
    _check_samples(p)
    report = verify_plan(p.columns(), p.summary(locus_spec(name)))
    assert report.ok, report.text()


@pytest.mark.parametrize("robots", [1, 2])
def test_the_rounded_rectangle_at_a_long_period_is_not_held_by_the_chord_cap_at_its_joints(robots):
    # At T = 8 ms the steps across each line-arc joint were held to sqrt(2 r tol) by the chord
    # tolerance (10 um): 2.376 s on one robot, 1.880 s on two, against limits of 2.061 s and 1.457 s.
    # A rounding of the joint's tangent counted as a turn the other way and lost the one-way bound
    # of the chord by the path's turning over the step (locus_window.hpp, turning_chord_cap).
    from servotraj import make_rounded_rectangle
    p = plan(make_rounded_rectangle(0.10, 0.05, 0.01), amax=1.0, robots=robots, sample_time=0.008)
    assert p.sampled_limit_s <= p.duration_s
    assert p.max_chord_deviation_m() <= p.chord_tolerance_m * (1 + 1e-9)
    if robots == 1:
        assert p.duration_s <= p.limit_s * 1.005 + p.sample_time_s
    else:
        # Two robots (1.648 s) are held on the arcs themselves: a chord of 2 r acos(1 - tol / r) =
        # 0.894 mm per step, 0.112 m/s against the arcs' 0.141 m/s.
        steps = np.hypot(*np.diff(p.relative, axis=0).T)
        chord_step = 2 * 0.01 * math.acos(1 - p.chord_tolerance_m / 0.01)
        assert p.duration_s <= 1.70 and np.sum(np.abs(steps - chord_step) <= 1e-3 * chord_step) >= 20
    _check_samples(p)


@pytest.mark.parametrize("name,amax,robots", CASES)
def test_thesis_variant_meets_its_limits_and_reports_its_figures(name, amax, robots):
    p = plan(LOCI[name](), amax=amax, robots=robots, variant="thesis")
    print(f"thesis variant {name} {robots} robot(s): {p.duration_s:.4f} s, gap {100 * p.optimality_gap:+.2f}%")
    assert p.duration_s >= p.limit_s - 1.5 * p.sample_time_s
    assert p.stats["fold_backs"] > 0
    _check_samples(p)
    if robots == 2:
        share = p.contribution_a[np.isfinite(p.contribution_a)]
        assert share.min() >= 0.35 - 1e-9 and share.max() <= 0.65 + 1e-9
    assert verify_plan(p.columns(), p.summary(locus_spec(name))).ok


def test_braking_guide_off_gives_the_same_duration():
    v = make_v_locus()
    a = plan(v, amax=0.5, certificate=False)
    b = plan(v, amax=0.5, certificate=False, braking_guide=False)
    assert abs(a.duration_s - b.duration_s) <= 1.5 * a.sample_time_s
    assert a.stats["fold_backs"] < b.stats["fold_backs"]
    _check_samples(b)


def test_two_robots_take_about_one_over_sqrt2_of_one_robot():
    s = make_s_locus()
    one, two = plan(s, robots=1, certificate=False), plan(s, robots=2, certificate=False)
    assert two.duration_s / one.duration_s == pytest.approx(1 / math.sqrt(2), rel=0.01)
    # Robot B stays still with one robot; with two the split is 50/50.
    assert np.ptp(one.robot_b, axis=0).max() == 0.0
    share = two.contribution_a[np.isfinite(two.contribution_a)]
    assert np.allclose(share, 0.5)


def test_gap_closes_as_the_sample_time_shrinks():
    s = make_s_locus()
    gaps = [abs(plan(s, robots=2, sample_time=T).optimality_gap) for T in (0.002, 0.001)]
    assert gaps[1] < gaps[0] < 0.005


def test_corner_without_fillet_is_passed_at_rest():
    corner_path = make_polyline([[0, 0], [0.02, 0], [0.02, 0.02]], 0.0)
    p = plan(corner_path)
    corner = np.flatnonzero(np.all(np.abs(p.relative - [0.02, 0.0]) < 1e-15, axis=1))
    assert len(corner) == 2 and corner[1] == corner[0] + 1  # held for one sample: zero velocity
    _check_samples(p)


def test_verifier_catches_a_plan_that_breaks_the_limit():
    p = plan(make_s_locus(), robots=1)
    cols = p.columns()
    summary = p.summary(locus_spec("s"))
    summary["limits"]["amax"] = 0.99 * p.amax
    assert not verify_plan(cols, summary).ok
    summary = p.summary(locus_spec("s"))
    cols["xc"] = cols["xc"] + 1e-6
    assert not verify_plan(cols, summary).ok


def test_bad_inputs():
    s = make_s_locus()
    for kw in ({"amax": 0.0}, {"amax": float("nan")}, {"sample_time": -1e-3}, {"sample_time": float("inf")},
               {"robots": 3}, {"variant": "literal"}):
        with pytest.raises(InputError):
            plan(s, **kw)
    with pytest.raises(InputError):
        limit(s, -1.0, 1)


def test_budget_exhausted_says_how_far_it_got():
    with pytest.raises(NoSolutionError, match=r"got to s = .* m of .* m"):
        plan(make_s_locus(), step_budget=300, certificate=False)



def test_regression_contribution_bound_tolerance_is_not_below_rounding():
    # Found by the long property run: the thesis variant on the S with these bounds exceeds the upper
    # contribution bound by 1.04e-9, which the checker's 1e-9 tolerance refused (exit 1, no plan).
    from servotraj.loci import load_locus, locus_spec
    from servotraj.mintime import plan_along as mplan
    from servotraj.verify import verify_plan as vp

    p = mplan(load_locus("s"), amax=0.2, sample_time=0.004, robots=2, variant="thesis",
              contribution=(0.375, 0.6333189475960748), start_a=[0.0, 0.0], start_b=[0.0, 0.0234375],
              certificate=False)
    report = vp(p.columns(), p.summary(locus_spec("s")))
    assert report.ok, report.text()
    assert p.summary(locus_spec("s"))["contribution_max"] <= 0.6333189475960748 + 1e-6


def test_speed_cap_holds_the_continuous_curvature_limit_and_verify_checks_it():
    # Regression: the sampled (4.13) alone let the rounded rectangle's steps run its arcs 4-5%
    # over the curvature limit in v^2, and the plan ended 0.5-0.6% below the continuous limit.
    from servotraj import make_rounded_rectangle
    from servotraj.verify.mintime import curvature_speed_ratio

    rr = make_rounded_rectangle(0.10, 0.05, 0.01)
    spec = locus_spec("rectangle")
    for robots in (1, 2):
        capped = plan(rr, amax=1.0, robots=robots)
        free = plan(rr, amax=1.0, robots=robots, speed_cap=False, certificate=False)
        box = 1.0 * robots
        assert curvature_speed_ratio(capped.relative, list(rr.segments), box, 0.002) <= 1.0 + 1e-9
        assert curvature_speed_ratio(free.relative, list(rr.segments), box, 0.002) > 1.02
        assert abs(capped.optimality_gap) <= 0.005
        # Against the converged limit: limit_s is a proven bound up to 5e-4 below it.
        assert capped.limit_s <= limit(rr, 1.0, robots) * (1 + 1e-6)
        assert free.duration_s < limit(rr, 1.0, robots) * 0.995
        summary = capped.summary(spec)
        assert summary["speed_cap"] is True and summary["limits"]["curvature_speed_cap"] is True
        assert verify_plan(capped.columns(), summary).ok
        # The same check refuses the uncapped plan once its summary claims the cap.
        claimed = free.summary(spec)
        claimed["limits"]["curvature_speed_cap"] = True
        report = verify_plan(free.columns(), claimed)
        assert not report.ok
        assert any("curvature speed limit" in c.line() for c in report.failures())


def test_regression_thesis_shares_on_steps_within_rounding_of_zero():
    # The thesis variant "broke" (4.15): a share of 0.7071 on the S, 0.673 and 0.316 on the V, each on
    # a hold whose arc length moved by one ulp (a step of ~1e-18 m: the ratio of two rounding errors).
    from servotraj import make_s_locus, make_v_locus

    cases = [(make_s_locus(0.01), "s", 2.164155854571974, 0.005, (0.35495936876730594, 0.6027559113243068)),
             (make_v_locus(), "v", 3.984457776456341, 0.004, (0.3453497889480652, 0.6134041697247165)),
             (make_v_locus(), "v", 3.92807894884303, 0.005, (0.3917297704790903, 0.6039592876664203))]
    for locus, name, amax, T, bounds in cases:
        p = plan(locus, amax=amax, sample_time=T, robots=2, variant="thesis", contribution=bounds, certificate=False)
        share = p.contribution_a[np.isfinite(p.contribution_a)]
        assert share.min() >= bounds[0] - 1e-9 and share.max() <= bounds[1] + 1e-9
        assert np.isnan(p.contribution_a).any()  # the holds, exact or within rounding
        assert verify_plan(p.columns(), p.summary(locus_spec(name))).ok


def test_regression_long_paths_stay_near_the_limit():
    # The braking guide was solved on L / 2000 grid points whatever the path: the S chained 16 times
    # had 125 points per S and planned +0.6% above the limit, 64 times +15%. It now has at least one
    # grid point per sample.
    import servotraj as st

    s = st.make_s_locus(0.01)
    offset = s.end - s.start
    seg1, seg2 = s.segments
    chained = st.Locus(s.start)
    for k in range(16):
        chained.arc(seg1.center + k * offset, seg1.sweep_rad)
        chained.arc(seg2.center + k * offset, seg2.sweep_rad)
    p = plan(chained, amax=1.0, robots=2)
    assert abs(p.optimality_gap) < 0.001, p.optimality_gap


@pytest.mark.parametrize("name, amax, robots", CASES)
def test_sample_count_guard_coarse_estimate_is_within_a_percent_of_the_limit(name, amax, robots):
    # The guard decides on one coarse solve far from MAX_SAMPLES: it must be close to the refined limit.
    from servotraj.mintime import SCHEMA, implied_samples
    cfg = dict(SCHEMA.defaults()[""], amax=amax, robots=robots, chord_tolerance=0.0)
    coarse, exact = implied_samples(LOCI[name](), cfg, exact=False), implied_samples(LOCI[name](), cfg)
    assert exact == pytest.approx(limit(LOCI[name](), amax, robots) / cfg["sample_time"], rel=1e-12)
    assert abs(coarse / exact - 1) < 1e-2


def _guard_loci():
    from servotraj import make_circle, make_rounded_rectangle
    from servotraj._core import Locus, make_clothoid
    clothoid = Locus([0.0, 0.0])
    clothoid.line_to([0.02, 0.0])
    clothoid.append_segment(make_clothoid([0.02, 0.0], 0.0, 0.0, 2000.0, 0.03))  # curvature 0 to 60 / m over 3 cm
    return {"s": make_s_locus(0.01), "v": make_v_locus(), "circle": make_circle([0.0, 0.0], 0.02),
            "rectangle": make_rounded_rectangle(0.10, 0.05, 0.01), "clothoid": clothoid}


@pytest.mark.parametrize("name", ["s", "v", "circle", "rectangle", "clothoid"])
@pytest.mark.parametrize("box", [1.0, 2.0])
def test_sample_count_guard_closed_form_bound_is_above_the_limit(name, box):
    # The guard's no-solve pass (far below MAX_SAMPLES) needs an upper bound on the limit: a feasible plan's time.
    from servotraj.mintime import feasible_time_s
    locus = _guard_loci()[name]
    upper, lim = feasible_time_s(locus, box), limit(locus, box, 1)
    assert lim < upper < 3.0 * lim


def _feasible_time_in_python(locus, box):
    # The closed form feasible_time_s documents, segment by segment (the wrapper's own loop before the core had it).
    a = box / math.sqrt(2.0)
    total = 0.0
    for seg in locus.segments:
        d = float(seg.length_m)
        if seg.kind == _core.SegmentKind.Arc:
            v = math.sqrt(float(seg.radius_m) * a)
        elif seg.kind == _core.SegmentKind.Clothoid:
            k0 = float(seg.curvature_start_per_m)
            k = max(abs(k0), abs(k0 + float(seg.curvature_rate_per_m2) * d))
            v = math.sqrt(a / k) if k > 0 else math.inf
        else:
            v = math.inf
        total += 2.0 * math.sqrt(d / a) if v * v >= a * d else d / v + v / a
    return total


@pytest.mark.parametrize("name", ["s", "v", "circle", "rectangle", "clothoid"])
@pytest.mark.parametrize("box", [0.3, 2.0])
def test_feasible_time_in_the_core_is_the_closed_form_to_the_bit(name, box):
    from servotraj.mintime import feasible_time_s
    locus = _guard_loci()[name]
    assert feasible_time_s(locus, box) == _feasible_time_in_python(locus, box)
    with pytest.raises(InputError, match="box"):
        feasible_time_s(locus, 0.0)


@pytest.mark.parametrize("name", ["s", "v", "circle", "rectangle", "clothoid"])
@pytest.mark.parametrize("tol", [1e-5, 3e-7, 0.0])
def test_chord_samples_in_the_core_are_the_python_sum_to_the_bit(name, tol):
    # perf-call: the guard's and _short_plan's chord samples come from the core; the sum the wrapper's own
    # loop made before, arc by arc in segment order, and none without a tolerance or without the guide.
    from servotraj.mintime import _chord_samples
    locus = _guard_loci()[name]
    expected = 0.0
    for seg in locus.segments:
        if tol > 0 and seg.radius_m > 0:
            expected += abs(seg.sweep_rad) * seg.radius_m / math.sqrt(8.0 * seg.radius_m * tol)
    cfg = {"chord_tolerance": tol, "variant": "improved", "braking_guide": True}
    assert _chord_samples(locus, cfg) == expected
    assert (expected > 0) == (tol > 0 and name != "clothoid")
    assert _chord_samples(locus, dict(cfg, braking_guide=False)) == 0.0
    assert _chord_samples(locus, dict(cfg, variant="thesis")) == 0.0


@pytest.mark.parametrize("share, refused", [(0.9, False), (1.1, True), (20.0, True)])
def test_sample_count_guard_refuses_above_max_samples_only(share, refused):
    # Between half of MAX_SAMPLES and MAX_SAMPLES the refined limit decides; far above, the coarse one.
    from servotraj.mintime import MAX_SAMPLES, SCHEMA, check_sample_count
    s = make_s_locus()
    T = limit(s, 1.0, 1) / (share * MAX_SAMPLES)
    cfg = dict(SCHEMA.defaults()[""], robots=1, amax=1.0, sample_time=T, chord_tolerance=0.0)
    if refused:
        with pytest.raises(InputError, match="sample_time .* imply at least"):
            check_sample_count(s, cfg)
    else:
        check_sample_count(s, cfg)


def test_a_short_plan_is_made_in_the_calling_thread_a_long_one_in_the_worker(monkeypatch):
    # The worker thread's hand-off (two thread wake-ups) was up to a tenth of a millisecond plan.
    from servotraj import interrupt, mintime
    from servotraj.machine import RobotLimits

    calls = []

    def recorded(fn, *args, **kwargs):
        calls.append(fn)
        return interrupt.run_interruptible(fn, *args, **kwargs)

    monkeypatch.setattr(mintime, "run_interruptible", recorded)
    s = make_s_locus(0.01)
    direct = plan(s, amax=1.0, sample_time=0.002, robots=2)
    assert calls == []
    worker = plan(s, amax=1.0, sample_time=0.002, robots=2, robot_a=RobotLimits.scalar(1.0))  # limits: the worker
    assert len(calls) == 1
    assert worker.duration_s == direct.duration_s and np.array_equal(worker.s, direct.s)
    assert mintime._short_plan(s, 2.0, 0.002, 0.0, True)
    assert not mintime._short_plan(s, 2.0, 1e-5, 0.0, True)  # some 10^5 samples
    assert not mintime._short_plan(s, 2.0, 0.002, 3e-14, True)  # the chord tolerance's samples
    assert not mintime._short_plan(s, 2.0, 0.002, 0.0, False)  # the thesis variant, or no guide


def test_ctrl_c_stops_a_plan_made_in_the_calling_thread(monkeypatch):
    # The calling thread's core call is interrupted by the core's own poll, which runs the handler.
    import signal
    import time

    from servotraj import mintime

    monkeypatch.setattr(mintime, "DIRECT_CALL_SAMPLES", 10 ** 12)
    monkeypatch.setattr(mintime, "run_interruptible", None)  # not called

    def interrupt_now(*_):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt_now)
    t0 = time.monotonic()
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(KeyboardInterrupt):  # about 1.6 million samples: seconds of planning
            plan(make_s_locus(0.01), amax=1.0, sample_time=0.002, robots=2, chord_tolerance=3e-14)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)
    assert time.monotonic() - t0 < 3.0


def test_a_plan_after_an_interrupted_one_is_not_stopped_by_its_flag():
    # Regression (review): a Ctrl-C left the core's stop flag set, and the next short plan, made in
    # the calling thread, stopped at its first poll with a KeyboardInterrupt of its own.
    import signal
    import time

    from servotraj import _core

    def interrupt_now(*_):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, interrupt_now)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(KeyboardInterrupt):  # about 1.6 million samples: in the worker thread
            plan(make_s_locus(0.01), amax=1.0, sample_time=0.002, robots=2, chord_tolerance=3e-14)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)
    time.sleep(0.05)
    assert plan(make_s_locus(0.01), amax=1.0, sample_time=0.002, robots=2).duration_s > 0
    _core.request_interrupt()  # a flag set by anyone before a call is not that call's
    assert plan(make_s_locus(0.01), amax=1.0, sample_time=0.002, robots=2).duration_s > 0

@pytest.mark.parametrize("deg0,deg1,ratio", [(-1.5536850960222905, 0.0, 0.8), (-91.0, -89.0, 2.0 / 1.5)])
def test_the_curvature_check_takes_the_axis_limit_of_the_axis_direction_a_step_crosses(deg0, deg1, ratio):
    # Under a box of unequal axes (2.5, 1.5) a step that crosses the normal's X direction is held to
    # 2.5 (v^2 = 0.8 r 2.5 here passes), one that crosses its Y direction to 1.5. Regression: both
    # took min(bx, by) = 1.5, and two unequal robots' verified plan on the rounded rectangle failed by 22.5%.
    from servotraj import _core
    from servotraj.verify.mintime import curvature_speed_ratio

    r = 0.01
    arc = _core.Locus((-r, 0.0)).arc((0.0, 0.0), math.pi)  # through -90 deg to 0
    pts = np.array([[r * math.cos(math.radians(d)), r * math.sin(math.radians(d))] for d in (deg0, deg1)])
    T = np.linalg.norm(pts[1] - pts[0]) / math.sqrt(2.0 * r)  # v^2 / r = 2.0
    assert curvature_speed_ratio(pts, list(arc.segments), (2.5, 1.5), T) == pytest.approx(ratio, rel=2e-3)


def test_two_unequal_robots_plan_the_rounded_rectangle_within_its_curvature_limit():
    from servotraj import make_rounded_rectangle
    from servotraj.machine import RobotLimits

    rr = make_rounded_rectangle(0.10, 0.05, 0.01)
    a, b = RobotLimits(amax_m_s2=(2.0, 0.5), vmax_m_s=(math.inf, math.inf)), \
        RobotLimits(amax_m_s2=(0.5, 1.0), vmax_m_s=(math.inf, math.inf))
    p = plan(rr, sample_time=0.002, robots=2, robot_a=a, robot_b=b)
    report = verify_plan(p.columns(), p.summary(locus_spec("rectangle")))
    assert report.ok, report.text()
    assert p.duration_s >= p.sampled_limit_s - 1e-9


def test_plan_along_reuses_a_core_input_only_for_the_very_same_values():
    # perf-10x: scalar-limit calls reuse the core input made before for the same values. Each call below
    # differs from the first in one argument (a signed zero too); planned in turn with inputs kept, each
    # must give what it gives with none kept (a key that misses an argument hands a call another's input).
    from servotraj import mintime
    locus = make_v_locus()
    base = dict(amax=0.5, sample_time=0.002, robots=2, certificate=True)
    changes = [{}, {"amax": 0.4}, {"sample_time": 0.001}, {"robots": 1}, {"certificate": False},
               {"certificate_beside_plan": False}, {"chord_tolerance": 1e-6}, {"speed_cap": False},
               {"braking_guide": False}, {"variant": "thesis"}, {"contribution": (0.2, 0.8)},
               {"contribution": (0.2, 0.8), "split_within_contribution": True}, {"start_a": (0.1, 0.3)},
               {"start_b": (0.0, -0.0)}, {"sample_columns": False}, {"step_budget": 10**7}]

    def fingerprint(p):
        cols = [p.t, p.s, p.robot_a, p.robot_b, p.relative, p.contribution_a]
        return ([np.asarray(c).tobytes() for c in cols], repr(p.duration_s), repr(p.limit_s),
                repr(p.sampled_limit_s), p.stats, p.contribution_bounds, p.chord_tolerance_m, p.speed_cap)

    fresh = []
    for ch in changes:
        mintime._INPUTS.clear()
        fresh.append(fingerprint(plan(locus, **dict(base, **ch))))
    mintime._INPUTS.clear()
    for _ in range(2):
        for ch, want in zip(changes, fresh):
            assert fingerprint(plan(locus, **dict(base, **ch))) == want, ch
    assert len(mintime._INPUTS) == len(changes)  # one input each: -0.0 in start_b is a key of its own too
