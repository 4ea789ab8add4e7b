"""README's reference sections are generated from the parsers and schemas, and cover every option."""
import re

from servotraj.cli import build_parser
from servotraj.docs import SECTIONS, schemas, subparsers, update_readme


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


def test_project_notes_live_in_the_repository(repo):
    """docs/assumptions.md holds what servotraj assumes; the code cites it, not notes kept elsewhere."""
    from servotraj import thesis_tables as tt

    notes = repo / "docs" / "assumptions.md"
    text = notes.read_text(encoding="utf-8")
    headings = {line.lstrip("#").strip() for line in text.splitlines() if line.startswith("#")}
    cited = 0
    for path in [*repo.glob("python/**/*.py"), *repo.glob("cpp/**/*.[ch]pp"), *repo.glob("tests/**/*.py"),
                 *repo.glob("bench/**/*.py"), *repo.glob("configs/*"), repo / "README.md"]:
        source = path.read_text(encoding="utf-8")
        assert "THESIS" + "-NOTES" not in source, f"{path} cites notes that are not in the repository"
        cited += source.count("docs/assumptions.md")
        for quoted in re.findall(r'docs/assumptions\.md, "([^"]+)"', source):
            assert quoted in headings, f"{path} cites a section docs/assumptions.md does not have: {quoted}"
    assert cited >= 8
    # The figures it quotes are thesis_tables' (the one copy in the code).
    for lim in tt.LIMITS:
        assert f"{lim.limit_s:g} s" in text, lim
    for row in tt.TABLE_4_3.rows:
        assert f"{row.printed} s" in text, row
    for key in ("mono_duration_s", "duration_s"):
        assert tt.TABLE_3_2.row(key).printed.replace(" [s]", " s") in text
