"""Defaults live in one place: the C++ input structs (through _core) and thesis_tables.

Every schema reads its defaults from there; these tests prove that what the user sees (the
schemas, the keyword defaults of the Python API, the shipped configs) agrees with that one place.
"""
import inspect

import numpy as np
import pytest

from servotraj import _core, belt, mintime
from servotraj.thesis_tables import TABLE_2_1, TABLE_4_1


def test_belt_model_defaults_are_belt_params_and_table_2_1():
    model = belt.SCHEMA.defaults()["model"]
    p = _core.BeltParams()
    assert model == {name: getattr(p, name) for name in ("Kp", "Kv", "KL", "DL", "JM", "JL")}
    for name in ("Kp", "Kv", "KL", "DL"):
        assert getattr(p, name) == TABLE_2_1.row(name).value, name
    move, comp = belt.SCHEMA.defaults()["move"], belt.SCHEMA.defaults()["compensator"]
    assert (move["vmax"], move["amax"]) == (TABLE_2_1.row("vmax").value, TABLE_2_1.row("amax").value)
    assert comp["gamma"] == -TABLE_2_1.row("gamma").value  # Table 2.1 gives the pole location -gamma


def test_belt_config_file_states_the_defaults(repo):
    assert belt.SCHEMA.load(repo / "configs" / "belt.toml") == belt.SCHEMA.defaults()


def _mintime_input_defaults():
    d = _core.MintimeInput()
    variant = {_core.MintimeVariant.Improved: "improved", _core.MintimeVariant.Thesis: "thesis"}[d.variant]
    return {"amax": d.amax_m_s2, "sample_time": d.sample_time_s, "robots": d.robots, "variant": variant,
            "contribution_min": d.contribution_min, "contribution_max": d.contribution_max,
            "start_a": list(np.asarray(d.start_a_m, float)), "start_b": list(np.asarray(d.start_b_m, float)),
            "step_budget": d.step_budget, "time_budget": d.time_budget_s, "braking_guide": d.braking_guide,
            "speed_cap": d.speed_cap, "chord_tolerance": d.chord_tolerance_m}


def test_mintime_schema_defaults_are_mintime_input():
    schema = mintime.SCHEMA.defaults()[""]
    for key, value in _mintime_input_defaults().items():
        assert schema[key] == value, key
    assert schema["amax"] == TABLE_4_1.row("amax").value
    assert schema["sample_time"] == TABLE_4_1.row("sample_time_s").value


@pytest.mark.parametrize("kwarg, key", [("amax", "amax"), ("sample_time", "sample_time"), ("robots", "robots"),
                                        ("variant", "variant"), ("step_budget", "step_budget"),
                                        ("time_budget", "time_budget"), ("braking_guide", "braking_guide"),
                                        ("speed_cap", "speed_cap"), ("chord_tolerance", "chord_tolerance")])
def test_mintime_plan_along_keyword_defaults_are_mintime_input(kwarg, key):
    default = inspect.signature(mintime.plan_along).parameters[kwarg].default
    assert default == _mintime_input_defaults()[key]


def test_mintime_plan_along_vector_defaults_are_mintime_input():
    params = inspect.signature(mintime.plan_along).parameters
    d = _mintime_input_defaults()
    assert list(params["contribution"].default) == [d["contribution_min"], d["contribution_max"]]
    assert list(params["start_a"].default) == d["start_a"] and list(params["start_b"].default) == d["start_b"]


def test_coop_schema_defaults_are_coop_plan_input_and_table_3_1(repo):
    from servotraj import coop
    from servotraj.thesis_tables import TABLE_3_1

    d = coop.SCHEMA.defaults()
    inp = _core.CoopPlanInput()
    se = inp.search
    for name, arm, f in (("robot_a", se.robot_a, se.accel_limit_a_rad_s2), ("robot_b", se.robot_b,
                                                                              se.accel_limit_b_rad_s2)):
        t = d[name]
        assert t["links"] == [arm.l2_m, arm.l3_m] and t["base"] == list(np.asarray(arm.base_m, float))
        assert t["mirrored"] == arm.mirrored and t["joint_accel_limit"] == f
        assert t["elbow"] == ("positive" if arm.elbow == _core.Elbow.Positive else "negative")
    c = d["cooperative"]
    assert (c["vmax"], c["amax"], c["sample_time"]) == (inp.vmax_m_s, inp.amax_m_s2, inp.sample_time_s)
    assert c["start"] == list(np.asarray(se.start_m, float)) and c["segment_time"] == se.segment_time_s
    assert (d["search"]["grid"], d["search"]["node_budget"], d["search"]["time_budget"]) == (
        se.grid, se.node_budget, se.time_budget_s)
    assert d["search"]["allowance"] is None and se.shortlist == _core.Shortlist.Off  # unset: no shortlisting
    assert (d["servo"]["kp"], d["servo"]["kv"]) == (inp.kp_per_s, inp.kv_per_s)
    # The C++ defaults are Table 3.1's (its cooperative limits are in the locus parameter, at r = 1 cm).
    r = TABLE_3_1.row("radius").value
    assert inp.vmax_m_s == pytest.approx(TABLE_3_1.row("vmax").value * r, rel=1e-12)
    assert inp.amax_m_s2 == pytest.approx(TABLE_3_1.row("amax").value * r, rel=1e-12)
    assert se.accel_limit_a_rad_s2 == se.accel_limit_b_rad_s2 == TABLE_3_1.row("joint_accel_limit").value
    assert se.segment_time_s == TABLE_3_1.row("segment_time").value
    assert inp.sample_time_s == TABLE_3_1.row("sample_time").value
    assert [se.robot_a.l2_m, se.robot_a.l3_m] == [TABLE_3_1.row("links_a_l2").value, TABLE_3_1.row("links_a_l3").value]
    assert [se.robot_b.l2_m, se.robot_b.l3_m] == [TABLE_3_1.row("links_b_l2").value, TABLE_3_1.row("links_b_l3").value]
    assert coop.SCHEMA.load(repo / "configs" / "coop.toml") == d

