"""Property tests of the jerk-limited planner (issue 13): random loci (built-in S and V, CSV
polylines with fillets, G-code with arcs) with random jerk, acceleration and sample times give a
plan that servotraj.verify confirms (third differences included), or a clear ServotrajError.
Cases are small (short paths, coarse samples, a time budget) so that 1000 of them run in CI."""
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

_DIR = Path(tempfile.mkdtemp(prefix="servotraj-jerk-props-"))

small = st.floats(-0.03, 0.03)


@st.composite
def jerk_case(draw):
    kind = draw(st.sampled_from(["s", "v", "csv", "csv", "gcode"]))
    if kind in ("s", "v"):
        spec, fillet = kind, 0.0
    elif kind == "csv":
        spec = draw(csv_polyline(_DIR, small, max_points=4, header=False))
        fillet = draw(st.one_of(st.just(0.0), st.floats(1e-4, 5e-3)))
    else:
        spec, fillet = draw(gcode_path(_DIR, small, max_moves=3, offset_mm=10.0, turn_rad=3.1)), 0.0
    return dict(spec=spec, fillet=fillet, amax=draw(st.floats(0.2, 5.0)), jerk=draw(st.floats(2.0, 500.0)),
                sample_time=draw(st.sampled_from([0.005, 0.01, 0.02])), robots=draw(st.sampled_from([1, 2])))


def plan_or_refuse(c):
    locus = load_locus(c["spec"], c["fillet"])
    p = mintime.plan_along(locus, amax=c["amax"], jerk=c["jerk"], sample_time=c["sample_time"], robots=c["robots"],
                           time_budget=5.0)
    summary = p.summary(locus_spec(c["spec"], c["fillet"]))
    raise_unless_verified(p.columns(), summary)
    return p, summary


def test_jerk_plan_verifies_or_is_refused():
    outcomes = {}

    @budget(1000)
    @given(jerk_case())
    def case(c):
        try:
            p, summary = plan_or_refuse(c)
        except ServotrajError as e:
            tally_refusal(outcomes, e)
            return
        outcomes["verified"] = outcomes.get("verified", 0) + 1
        event(f"verified, {c['robots']} robot(s)")
        worst = max(v for r in summary["max_abs_jerk"].values() for v in r.values())
        assert worst <= c["jerk"] * (1 + 1e-9)
        assert summary["jerk_limit_s"] <= p.duration_s + c["sample_time"]

    case()
    total = sum(outcomes.values())
    assert total and outcomes.get("verified", 0) >= 0.5 * total, outcomes
