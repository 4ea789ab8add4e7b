"""README's reference sections are generated from the parsers and schemas, and cover every option."""
import argparse
import re

from servotraj.cli import build_parser
from servotraj.docs import SECTIONS, config_reference, schemas, subparsers, update_readme


def test_generated_sections_are_up_to_date(repo):
    assert update_readme(repo / "README.md", check=True) == [], "run: python -m servotraj.docs README.md"


def test_every_cli_option_of_every_command_is_in_the_readme(repo):
    readme = (repo / "README.md").read_text(encoding="utf-8")
    missing = []
    subs = subparsers(build_parser())
    assert {"demo", "verify", "report", "animate"} <= set(subs)
    for name, parser in subs.items():
        if f"### `servotraj {name}`" not in readme:
            missing.append(f"section for {name}")
        for action in parser._actions:
            for flag in action.option_strings:
                if not re.search(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", readme):
                    missing.append(f"{name} {flag}")
    assert missing == []


def test_every_option_documented_matches_help_output(cli, repo):
    readme = (repo / "README.md").read_text(encoding="utf-8")
    for name in subparsers(build_parser()):
        r = cli(name, "--help")
        assert r.returncode == 0
        flags = set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", r.stdout))
        assert flags, name
        assert [f for f in sorted(flags) if f not in readme] == [], name


def test_every_config_key_is_in_the_readme(repo):
    readme = (repo / "README.md").read_text(encoding="utf-8")
    for command, schema in schemas():
        for table, key in schema.keys():
            assert f"`{key.name}`" in readme, f"{command} [{table}] {key.name}"
    for section in SECTIONS:
        assert f"BEGIN GENERATED {section}" in readme


def test_check_reports_a_stale_section(tmp_path, repo):
    stale = tmp_path / "README.md"
    text = (repo / "README.md").read_text(encoding="utf-8")
    stale.write_text(text.replace("| `--quiet` |", "| `--quieter` |", 1), encoding="utf-8")
    assert update_readme(stale, check=True) == ["cli"]
    assert update_readme(stale) == ["cli"]
    assert update_readme(stale, check=True) == []
