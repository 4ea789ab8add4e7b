"""Property tests of the cooperative planner (thesis Ch. 3): random loci (built-in S and V, CSV
polylines, G-code with arcs), limits, segment and sample times, grids and robot placements give a
plan that servotraj.verify confirms, or a clear ServotrajError. Never another exception, a hang
(every case runs under node and time budgets) or a written plan that breaks its limits.

The cases are kept small (short paths, coarse samples, small grids) so that 1000 of them run in
about a minute; ``make property`` runs 20 times as many.
"""
import json
import os
import tempfile
from pathlib import Path

from hypothesis import event, given
from hypothesis import strategies as st

from property_budget import budget
from property_loci import csv_polyline, gcode_path
from property_outcomes import raise_unless_verified, tally_refusal

from servotraj import coop
from servotraj.errors import ServotrajError
from servotraj.io import jsonable

_DIR = Path(tempfile.mkdtemp(prefix="servotraj-coop-props-"))

small = st.floats(-0.02, 0.02)


@st.composite
def locus_spec(draw):
    kind = draw(st.sampled_from(["s", "v", "csv", "gcode"]))
    if kind in ("s", "v"):
        return kind
    if kind == "csv":
        return draw(csv_polyline(_DIR, small, max_points=4, header=True))
    return draw(gcode_path(_DIR, small, max_moves=3, offset_mm=8.0, turn_rad=3.0))


@st.composite
def coop_settings(draw):
    s = coop.SCHEMA.defaults()
    T = draw(st.sampled_from([0.05, 0.1, 0.2]))
    s["cooperative"].update(
        locus=draw(locus_spec()), vmax=draw(st.floats(0.01, 0.06)), amax=draw(st.floats(0.04, 0.3)),
        start=[draw(st.floats(0.18, 0.32)), draw(st.floats(0.22, 0.38))],
        segment_time=T, sample_time=T / draw(st.sampled_from([2, 4, 5, 10])))
    for robot in ("robot_a", "robot_b"):
        s[robot].update(joint_accel_limit=draw(st.floats(0.15, 1.0)),
                        elbow=draw(st.sampled_from(["positive", "negative"])))
    s["robot_b"]["base"] = [draw(st.floats(0.35, 0.65)), draw(st.floats(-0.05, 0.05))]
    s["search"].update(grid=draw(st.integers(3, 7)), node_budget=20000, time_budget=2.0)
    return s


def _log_case(s):
    """With COOP_PROPS_LOG=FILE, keep the case about to run (and its locus file): a crash in the core
    kills the test process before hypothesis can report the example."""
    log = os.environ.get("COOP_PROPS_LOG")
    if log:
        spec = s["cooperative"]["locus"]
        Path(log).write_text(json.dumps(s) + "\n" + (Path(spec).read_text() if spec not in ("s", "v") else ""))


def plan_or_refuse(s):
    """What ``servotraj coop`` does before writing: plan, verify, refuse if verification fails."""
    _log_case(s)
    result = coop.plan(s)
    raise_unless_verified(result.columns(), jsonable(result.summary()))
    return result


def test_coop_plan_verifies_or_is_refused():
    """Every drawn case verifies or is refused clearly, and a fair share of them plan and verify."""
    outcomes = {}

    @budget(1000)
    @given(coop_settings())
    def case(s):
        try:
            result = plan_or_refuse(s)
        except ServotrajError as e:
            tally_refusal(outcomes, e, planner_may_fail_verification=True)
            return
        outcomes["verified"] = outcomes.get("verified", 0) + 1
        event("verified")
        lim = result.summary()["limits"]
        acc = result.summary()["max_joint_accel"]
        assert max(acc["a"].values()) <= lim["joint_accel_a"] * (1 + 1e-9)
        assert max(acc["b"].values()) <= lim["joint_accel_b"] * (1 + 1e-9)

    case()
    total = sum(outcomes.values())
    # The generator must not be degenerate: a fair share of the cases plan and verify.
    assert total and outcomes.get("verified", 0) >= 0.15 * total, outcomes
