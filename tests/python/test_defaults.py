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
