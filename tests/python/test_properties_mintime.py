"""Property tests of the minimum-time planner (thesis Ch. 4): random loci (built-in S and V, CSV
polylines with fillets, G-code with arcs), limits, sample times, one or two robots, both variants
and contribution bounds give a plan that servotraj.verify confirms, or a clear ServotrajError.
Never another exception, a hang (every case runs under a step budget) or a plan that breaks its
limits. Cases are small (short paths, coarse samples); ``make property`` runs 20 times as many."""
import tempfile
from pathlib import Path

from hypothesis import event, given
from hypothesis import strategies as st

from property_budget import budget
from property_loci import csv_polyline, gcode_path
from property_outcomes import raise_unless_verified, tally_refusal

from servotraj import mintime
from servotraj.errors import ServotrajError
from servotraj.loci import load_locus, locus_spec

_DIR = Path(tempfile.mkdtemp(prefix="servotraj-mintime-props-"))

small = st.floats(-0.03, 0.03)


@st.composite
def locus_case(draw):
    """(spec, fillet) as the command takes them."""
    kind = draw(st.sampled_from(["s", "v", "csv", "csv", "gcode"]))
    if kind in ("s", "v"):
        return kind, 0.0
    if kind == "csv":
        path = draw(csv_polyline(_DIR, small, max_points=5, header=False))
        return path, draw(st.one_of(st.just(0.0), st.floats(1e-4, 5e-3)))
    return draw(gcode_path(_DIR, small, max_moves=4, offset_mm=10.0, turn_rad=3.1)), 0.0


@st.composite
def mintime_case(draw):
    spec, fillet = draw(locus_case())
    variant = draw(st.sampled_from(list(mintime.VARIANTS)))
    # The literal thesis variant is drawn with bounds near the thesis's (4.15) only: with wide bounds it
    # thrashes on the V (millions of fold-backs) and would spend the run in its time budget. (Its
    # shares 0.0014-0.0016 over the bounds, found by the long run, were rounding on steps of 1e-14 m
    # and less, not the planner: verify now allows the share's rounding and the planner reports no
    # share for a step within rounding of zero; see test_mintime.py.) The improved variant gets any bounds.
    lo = draw(st.floats(0.0, 0.5) if variant == "improved" else st.floats(0.3, 0.4))
    hi = draw(st.floats(0.5, 1.0) if variant == "improved" else st.floats(0.6, 0.7))
    return dict(spec=spec, fillet=fillet, amax=draw(st.floats(0.2, 5.0)),
                sample_time=draw(st.sampled_from([0.004, 0.005, 0.01, 0.02])), robots=draw(st.sampled_from([1, 2])),
                variant=variant, contribution=(lo, hi),
                start_a=[draw(small), draw(small)], start_b=[draw(small), draw(small)])


def plan_or_refuse(c):
    """What ``servotraj mintime`` does before writing: load, plan, verify, refuse on a failed check."""
    locus = load_locus(c["spec"], c["fillet"])
    p = mintime.plan_along(locus, amax=c["amax"], sample_time=c["sample_time"], robots=c["robots"],
                           variant=c["variant"], contribution=c["contribution"], start_a=c["start_a"],
                           start_b=c["start_b"], step_budget=200_000, certificate=False)
    summary = p.summary(locus_spec(c["spec"], c["fillet"]))
    raise_unless_verified(p.columns(), summary)
    return p, summary


def test_mintime_plan_verifies_or_is_refused():
    """Every drawn case verifies or is refused clearly, and most of them plan and verify."""
    outcomes = {}

    @budget(1000)
    @given(mintime_case())
    def case(c):
        try:
            p, summary = plan_or_refuse(c)
        except ServotrajError as e:
            tally_refusal(outcomes, e)
            return
        outcomes["verified"] = outcomes.get("verified", 0) + 1
        event(f"verified, {c['robots']} robot(s), {c['variant']}")
        worst = max(v for r in summary["max_abs_accel"].values() for v in r.values())
        assert worst <= c["amax"] * (1 + 1e-9)

    case()
    total = sum(outcomes.values())
    assert total and outcomes.get("verified", 0) >= 0.5 * total, outcomes
