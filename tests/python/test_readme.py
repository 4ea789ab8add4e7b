"""A newcomer follows the README (one screen) and the pages it links: examples run, commands exist."""
import re

import pytest

from servotraj.docs import subparsers


def _python_blocks(readme):
    return re.findall(r"```python\n(.*?)```", readme, re.S)


def _run_blocks(page, blocks):
    for i, code in enumerate(blocks):
        try:
            exec(compile(code, f"{page} python block {i + 1}", "exec"), {"__name__": "__readme__"})
        except Exception as e:  # pragma: no cover - the message names the block
            pytest.fail(f"{page} python block {i + 1} fails: {type(e).__name__}: {e}")


def test_readme_python_examples_run(repo, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    readme_blocks = _python_blocks((repo / "README.md").read_text(encoding="utf-8"))
    assert len(readme_blocks) >= 1
    _run_blocks("README.md", readme_blocks)
    api_blocks = _python_blocks((repo / "docs" / "api.md").read_text(encoding="utf-8"))
    assert len(api_blocks) >= 3
    _run_blocks("docs/api.md", api_blocks)
    assert (tmp_path / "out" / "demo" / "report" / "report.html").is_file()


def test_readme_api_example_prints_no_float_noise(repo, tmp_path, monkeypatch, capsys):
    """Issue 15: the README's example printed the coop duration as 2.8000000000000003."""
    monkeypatch.chdir(tmp_path)
    _run_blocks("README.md", _python_blocks((repo / "README.md").read_text(encoding="utf-8")))
    printed = capsys.readouterr().out
    assert "coop 2.8000 s" in printed
    assert not re.search(r"\d\.\d{10,}", printed), printed


def test_readme_shell_commands_are_real_subcommands(repo):
    readme = (repo / "README.md").read_text(encoding="utf-8") + (repo / "docs" / "tour.md").read_text(encoding="utf-8")
    used = set(re.findall(r"^[ \t]+servotraj ([a-z]+)", readme, re.M))
    assert used, "the README's tour shows no commands"
    assert used <= set(subparsers()), f"the README uses commands that do not exist: {used - set(subparsers())}"


def test_readme_has_the_newcomer_sections(repo):
    """One screen a user can act on: set-up, own part, what is not supported, links to the rest (issue 15 item 7)."""
    readme = (repo / "README.md").read_text(encoding="utf-8")
    headings = [line for line in readme.splitlines() if line.startswith("## ")]
    assert headings == ["## Set-up (Debian 12)", "## Plan your own part", "## Not supported", "## Reference"]
    assert len(readme.splitlines()) <= 120
    assert "make demo" in readme and "make test" in readme and "report.html" in readme
    for name in ("circle", "rectangle"):
        assert re.search(rf"`{name}` \([^)]*\d+ ?(cm|mm|m)", readme), f"the size of the built-in {name} is not given"


def test_readme_links_only_pages_that_exist(repo):
    readme = (repo / "README.md").read_text(encoding="utf-8")
    links = re.findall(r"\]\((docs/[^)#]+)\)", readme)
    assert {"docs/reference.md", "docs/thesis.md", "docs/api.md", "docs/verify.md"} <= set(links)
    assert [link for link in links if not (repo / link).is_file()] == []
    reference = readme[readme.index("## Reference"):]
    listed = set(re.findall(r"\]\((docs/[^)#]+)\)", reference))
    on_disk = {f"docs/{p.name}" for p in (repo / "docs").glob("*.md")}
    assert on_disk <= listed, f"pages in docs/ the README does not list: {on_disk - listed}"


def test_readme_tour_commands_parse(repo):
    """Every command line of the README's tour is accepted by the parser as written."""
    import shlex

    from servotraj.cli import build_parser

    tour = (repo / "docs" / "tour.md").read_text(encoding="utf-8")
    lines = [line.strip() for line in tour.splitlines() if line.startswith("    servotraj ")]
    assert len(lines) >= 6
    parser = build_parser()
    for line in lines:
        args = parser.parse_args(shlex.split(line)[1:])  # exits 2 (SystemExit) on a wrong flag
        assert callable(args.func), line


def test_readme_recipe_runs_as_written(repo, tmp_path):
    """The "Plan your own part" recipe, run line by line in an empty folder, plans, verifies and exports."""
    import shlex
    import subprocess
    import sys

    readme = (repo / "README.md").read_text(encoding="utf-8")
    recipe = readme[readme.index("## Plan your own part"):readme.index("A whole G-code program")]
    lines = [line.strip() for line in recipe.splitlines() if line.startswith("    ")]
    assert lines[0].startswith("printf ") and len(lines) == 4
    subprocess.run(lines[0], shell=True, cwd=tmp_path, check=True)
    for line in lines[1:]:
        argv = shlex.split(line)
        assert argv[0] == "servotraj"
        r = subprocess.run([sys.executable, "-m", "servotraj", *argv[1:]], cwd=tmp_path, capture_output=True,
                           text=True, timeout=300)
        assert r.returncode == 0, (line, r.stderr)
    assert (tmp_path / "plan" / "trajectory.csv").is_file()
    assert any((tmp_path / "plan").glob("export_pulses/*"))
