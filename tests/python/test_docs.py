"""The reference sections of docs/ are generated from the parsers and schemas, and cover every option."""
import re

from servotraj.cli import build_parser
from servotraj.docs import SECTION_FILES, SECTIONS, main, schemas, subparsers, update_docs, update_readme


def _reference(repo):
    return (repo / "docs" / "reference.md").read_text(encoding="utf-8")


def test_generated_sections_are_up_to_date(repo):
    assert update_docs(repo, check=True) == [], "run: make readme (python -m servotraj.docs .)"


def test_check_exits_1_on_a_stale_page(repo, tmp_path, capsys):
    for page in set(SECTION_FILES.values()):
        (tmp_path / page).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / page).write_text((repo / page).read_text(encoding="utf-8"), encoding="utf-8")
    assert main(["--check", str(tmp_path)]) == 0
    page = tmp_path / SECTION_FILES["assumptions"]
    page.write_text(page.read_text(encoding="utf-8").replace("| 2 | Belt", "| 9 | Belt", 1), encoding="utf-8")
    assert main(["--check", str(tmp_path)]) == 1
    assert "docs/thesis.md: assumptions" in capsys.readouterr().err


def test_every_cli_option_of_every_command_is_in_the_reference(repo):
    readme = _reference(repo)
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
    readme = _reference(repo)
    for name in subparsers(build_parser()):
        r = cli(name, "--help")
        assert r.returncode == 0
        flags = set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", r.stdout))
        assert flags, name
        assert [f for f in sorted(flags) if f not in readme] == [], name


def test_every_config_key_is_in_the_reference(repo):
    readme = _reference(repo)
    for command, schema in schemas():
        for table, key in schema.keys():
            assert f"`{key.name}`" in readme, f"{command} [{table}] {key.name}"
    for section in SECTIONS:
        assert f"BEGIN GENERATED {section}" in (repo / SECTION_FILES[section]).read_text(encoding="utf-8")


def test_check_reports_a_stale_section(tmp_path, repo):
    stale = tmp_path / "reference.md"
    text = _reference(repo)
    stale.write_text(text.replace("| `--quiet` |", "| `--quieter` |", 1), encoding="utf-8")
    names = ["cli", "config"]
    assert update_readme(stale, check=True, names=names) == ["cli"]
    assert update_readme(stale, names=names) == ["cli"]
    assert update_readme(stale, check=True, names=names) == []


def test_project_notes_live_in_the_repository(repo):
    """docs/assumptions.md holds what servotraj assumes; the code cites it, not notes kept elsewhere."""
    from servotraj import thesis_tables as tt

    notes = repo / "docs" / "assumptions.md"
    text = notes.read_text(encoding="utf-8")
    headings = {line.lstrip("#").strip() for line in text.splitlines() if line.startswith("#")}
    cited = 0
    for path in [*repo.glob("python/**/*.py"), *repo.glob("cpp/**/*.[ch]pp"), *repo.glob("tests/**/*.py"),
                 *repo.glob("bench/**/*.py"), *repo.glob("configs/*"), repo / "README.md",
                 *[p for p in repo.glob("docs/*.md") if p.name != "assumptions.md"]]:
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
