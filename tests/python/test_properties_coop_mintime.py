"""Property tests of minimum-time cooperation: random placements, start points, loci (S of any size,
V, CSV polylines), bounds and speed caps give a plan that servotraj.verify confirms, or a clear
ServotrajError. Never another exception or a plan that breaks its bounds."""
import tempfile
from pathlib import Path

from hypothesis import event, given
from hypothesis import strategies as st

from property_budget import budget
from property_loci import csv_polyline

from servotraj import coop
from servotraj.errors import ServotrajError
from servotraj.io import jsonable
from servotraj.verify import verify_plan

_DIR = Path(tempfile.mkdtemp(prefix="servotraj-coop-mintime-props-"))


@st.composite
def settings(draw):
    s = coop.SCHEMA.defaults()
    kind = draw(st.sampled_from(["s", "v", "csv"]))
    locus = kind if kind != "csv" else draw(csv_polyline(_DIR, st.floats(-0.02, 0.02), max_points=4, header=True))
    s["cooperative"].update(objective="min-time", locus=locus, vmax=draw(st.sampled_from([0.0, 0.02, 0.05])),
                            start=[draw(st.floats(0.18, 0.32)), draw(st.floats(0.22, 0.38))],
                            sample_time=draw(st.sampled_from([0.002, 0.005])))
    s["robot_b"]["base"] = [draw(st.floats(0.40, 0.60)), draw(st.floats(-0.05, 0.05))]
    for r in ("robot_a", "robot_b"):
        s[r]["joint_accel_max"] = [draw(st.floats(0.3, 2.0)), draw(st.floats(0.3, 2.0))]
        s[r]["joint_vel_max"] = [draw(st.floats(0.2, 2.0)), draw(st.floats(0.2, 2.0))]
        s[r]["elbow"] = draw(st.sampled_from(["positive", "negative"]))
    return s


@budget(12)
@given(settings())
def test_min_time_plans_verify_or_are_refused_with_a_reason(s):
    try:
        plan = coop.plan(s)
    except ServotrajError as e:
        assert str(e).strip(), "a refusal must say why"
        event("refused")
        return
    report = verify_plan(plan.columns(), jsonable(plan.summary()))
    assert report.ok, report.text()
    event("verified")
