"""Property tests of the belt planner: random moves, limits, sample times, models and inputs must give
a plan that the independent checks of servotraj.verify confirm, or a clear ServotrajError; never
another exception and never a plan that breaks its limits."""

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from property_budget import budget
from servotraj import belt
from servotraj.errors import InputError, ServotrajError
from servotraj.io import jsonable
from servotraj.verify import verify_plan

@st.composite
def belt_settings(draw):
    s = belt.SCHEMA.defaults()
    s["move"].update(
        start=draw(st.floats(-10, 10)),
        distance=draw(st.one_of(st.just(0.0), st.floats(-5, 5), st.floats(1e-9, 1e-4))),
        vmax=draw(st.floats(1.0, 100.0)),
        amax=draw(st.floats(10.0, 1e5)),
        jerk=draw(st.one_of(st.just(0.0), st.floats(1e3, 1e8))),
    )
    s["model"].update(KL=draw(st.floats(20.0, 100.0)), JL=draw(st.floats(1e-5, 5e-5)))
    s["compensator"].update(gamma=draw(st.floats(100.0, 400.0)),
                            shaper=draw(st.sampled_from(["none", "zv", "zvd", "ei"])))
    # Coarse samples keep every case small; some are above the Nyquist limit and must be refused.
    s["simulation"].update(sample_time=draw(st.floats(3e-4, 1.5e-3)), settle_window=draw(st.floats(0.4, 0.7)))
    return s


def test_belt_plan_verifies_or_is_refused():
    """Every drawn move verifies or is refused clearly, and most of them plan and verify."""
    outcomes = {"verified": 0, "refused": 0}

    @budget(1000)
    @given(belt_settings())
    def case(s):
        try:
            run = belt.plan(s)
        except InputError as e:
            assert str(e) and "\n" not in str(e)
            outcomes["refused"] += 1
            event("refused")
            return
        report = verify_plan(run.columns(), jsonable(run.summary()))
        assert report.ok, report.text()
        outcomes["verified"] += 1
        event("verified")
        r = run.columns()["r"]
        mv = s["move"]
        assert r[-1] == pytest.approx(mv["start"] + mv["distance"], abs=1e-12 * max(1.0, abs(mv["start"])) + 1e-15)
        T = s["simulation"]["sample_time"]
        # The planner works at amax exactly; allow the rounding of positions of magnitude max|r|.
        rounding = 8 * np.finfo(float).eps * max(1.0, float(np.max(np.abs(r)))) / T ** 2
        assert np.max(np.abs(np.diff(r, 2))) / T ** 2 <= mv["amax"] * (1 + 1e-9) + rounding

    case()
    # Refusals are only the too-coarse sample times.
    total = outcomes["verified"] + outcomes["refused"]
    assert total and outcomes["verified"] >= 0.5 * total, outcomes



@budget(300)
@given(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(["vmax", "amax", "jerk", "distance", "start"]))
def test_any_number_in_the_move_table_is_checked(value, key):
    # Schema.load either accepts the value (then the planner plans or refuses) or names the key.
    try:
        s = belt.SCHEMA.load(overrides={"move": {key: value}})
    except InputError as e:
        assert f"[move] {key}" in str(e)
        return
    s["simulation"]["settle_window"] = 0.5
    s["simulation"]["sample_time"] = 5e-4
    try:
        run = belt.plan(s)
    except ServotrajError as e:
        assert str(e)
        return
    assert verify_plan(run.columns(), jsonable(run.summary())).ok
