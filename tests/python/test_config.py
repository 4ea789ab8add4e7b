import argparse

import pytest

from servotraj.config import Key, Schema
from servotraj.errors import InputError

SCHEMA = Schema({
    "": [Key("amax", "float", 1.0, unit="m/s^2", positive=True, flag="--amax")],
    "search": [Key("grid", "int", 21, minimum=3, flag="--grid"), Key("mode", "str", "a", choices=("a", "b"))],
    "robot_a": [Key("base", "vec2", [0.0, 0.0], unit="m"), Key("mirrored", "bool", False)],
})


def test_defaults_file_and_flags_layer_in_order(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text('amax = 2.5\n[search]\ngrid = 31\n[robot_a]\nbase = [0.5, 1]\nmirrored = true\n')
    parser = argparse.ArgumentParser()
    SCHEMA.add_arguments(parser)
    args = parser.parse_args(["--grid", "41"])
    s = SCHEMA.load(f, args)
    assert s[""]["amax"] == 2.5
    assert s["search"]["grid"] == 41
    assert s["robot_a"]["base"] == [0.5, 1.0]
    assert s["robot_a"]["mirrored"] is True
    assert s["search"]["mode"] == "a"


@pytest.mark.parametrize("text, fragment", [
    ("amax = -1\n", "amax: must be > 0"),
    ("amax = nan\n", "amax: must be finite"),
    ("amax = inf\n", "amax: must be finite"),
    ("amax = 'fast'\n", "amax: expected a number"),
    ("speed = 1\n", "unknown key speed"),
    ("[search]\nspeed = 1\n", "unknown key [search] speed"),
    ("[nope]\nx = 1\n", "unknown table nope"),
    ("[search]\ngrid = 2.5\n", "[search] grid: expected a whole number"),
    ("[search]\ngrid = 1\n", "[search] grid: must be >= 3"),
    ("[search]\nmode = 'c'\n", "[search] mode: must be one of a, b"),
    ("[robot_a]\nbase = [1]\n", "[robot_a] base: expected 2 numbers"),
    ("[robot_a]\nmirrored = 1\n", "[robot_a] mirrored: expected true or false"),
    ("amax = = 2\n", "malformed TOML"),
])
def test_bad_values_name_the_key(tmp_path, text, fragment):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        SCHEMA.load(f)
    assert fragment in str(e.value)
    assert str(f) in str(e.value)
    assert "\n" not in str(e.value)


def test_binary_garbage_and_missing_file(tmp_path):
    f = tmp_path / "garbage.toml"
    f.write_bytes(b"\xff\xfe\x00\x81garbage")
    with pytest.raises(InputError, match="malformed TOML"):
        SCHEMA.load(f)
    with pytest.raises(InputError, match="cannot read config"):
        SCHEMA.load(tmp_path / "missing.toml")


def test_bad_flag_names_the_flag():
    parser = argparse.ArgumentParser()
    SCHEMA.add_arguments(parser)
    with pytest.raises(InputError, match="--amax: must be > 0"):
        SCHEMA.load(None, parser.parse_args(["--amax", "0"]))


def test_regression_huge_whole_number_is_refused_not_passed_to_cpp():
    # node_budget = 1e30 used to reach pybind11 as a Python int beyond int64: a TypeError traceback.
    from servotraj.config import Key, Schema
    from servotraj.errors import InputError

    schema = Schema({"search": [Key("node_budget", "int", 10, positive=True)]})
    for value in (1e30, 2 ** 60, float("inf")):
        with pytest.raises(InputError, match=r"\[search\] node_budget: must be"):
            schema.load(overrides={"search": {"node_budget": value}})
    assert schema.load(overrides={"search": {"node_budget": 2.0 ** 53}})["search"]["node_budget"] == 2 ** 53


# ---- strict numbers (issue 15, D13) and paths relative to the TOML file (item 3) ---------------

def _flags(*argv):
    parser = argparse.ArgumentParser()
    SCHEMA.add_arguments(parser)
    return parser.parse_args(list(argv))


@pytest.mark.parametrize("text", ["1_0", "\uff11", "0x10", "1.5.2", "", " "])
def test_a_flag_number_must_be_plain_ascii(text):
    with pytest.raises(InputError, match="--amax: expected a number"):
        SCHEMA.load(args=_flags("--amax", text))


@pytest.mark.parametrize("text, value", [("2", 2.0), ("1e-3", 1e-3), ("+.5", 0.5), (" 3.25 ", 3.25)])
def test_a_flag_number_in_plain_notation_is_read(text, value):
    assert SCHEMA.load(args=_flags("--amax", text))[""]["amax"] == value


def test_a_whole_number_flag_refuses_a_fraction(tmp_path):
    with pytest.raises(InputError, match="--grid: expected a whole number, got '2.7'"):
        SCHEMA.load(args=_flags("--grid", "2.7"))


@pytest.mark.parametrize("text", ['amax = "11"\n', "amax = '5e-5'\n", '[robot_a]\nbase = "1, 2"\n'])
def test_a_string_for_a_number_in_toml_is_refused(tmp_path, text):
    f = tmp_path / "c.toml"
    f.write_text(text)
    with pytest.raises(InputError, match="a string"):
        SCHEMA.load(f)


def test_path_keys_resolve_against_the_tomls_folder(tmp_path):
    schema = Schema({"": [Key("locus", "str", "s", path=True), Key("name", "str", "x")]})
    f = tmp_path / "sub" / "c.toml"
    f.parent.mkdir()
    f.write_text('locus = "parts/a.csv"\nname = "parts/a.csv"\n')
    s = schema.load(f)
    assert s[""]["locus"] == str(tmp_path / "sub" / "parts" / "a.csv")
    assert s[""]["name"] == "parts/a.csv"  # not a path key
    f.write_text('locus = "circle"\n')
    assert schema.load(f)[""]["locus"] == "circle"  # a bare name is not a path
    f.write_text(f'locus = "{tmp_path / "abs.csv"}"\n')
    assert schema.load(f)[""]["locus"] == str(tmp_path / "abs.csv")


def test_deeply_nested_toml_is_an_input_error(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(InputError, match="malformed TOML"):
        SCHEMA.load(f)


@pytest.mark.parametrize("planner", ["belt", "mintime", "coop", "coop_sweep"])
def test_every_planner_has_a_commented_template_naming_every_key(repo, planner):
    import importlib

    schema = importlib.import_module(f"servotraj.{planner}").SCHEMA
    path = repo / "configs" / f"{planner}.toml"
    assert schema.load(path) == schema.defaults()
    text = path.read_text()
    for table, key in schema.keys():
        assert key.name in text, (planner, table, key.name)
    assert text.count("#") >= len(list(schema.keys()))  # commented
