"""A newcomer follows the README: its Python examples run as they stand, its commands exist."""
import re

import pytest

from servotraj.docs import subparsers


def _python_blocks(readme):
    return re.findall(r"```python\n(.*?)```", readme, re.S)


def test_readme_python_examples_run(repo, tmp_path, monkeypatch, capsys):
    readme = (repo / "README.md").read_text(encoding="utf-8")
    blocks = _python_blocks(readme)
    assert len(blocks) >= 3
    monkeypatch.chdir(tmp_path)
    for i, code in enumerate(blocks):
        try:
            exec(compile(code, f"README.md python block {i + 1}", "exec"), {"__name__": "__readme__"})
        except Exception as e:  # pragma: no cover - the message names the block
            pytest.fail(f"README python block {i + 1} fails: {type(e).__name__}: {e}")
    assert (tmp_path / "out" / "demo" / "report" / "report.html").is_file()


def test_readme_shell_commands_are_real_subcommands(repo):
    readme = (repo / "README.md").read_text(encoding="utf-8")
    used = set(re.findall(r"^[ \t]+servotraj ([a-z]+)", readme, re.M))
    assert used, "the README's tour shows no commands"
    assert used <= set(subparsers()), f"the README uses commands that do not exist: {used - set(subparsers())}"


def test_readme_has_the_newcomer_sections(repo):
    readme = (repo / "README.md").read_text(encoding="utf-8")
    for heading in ("## Set-up (Debian 12)", "## A 5-minute tour", "## Command reference", "## Configuration keys",
                    "## Python API", "## Assumptions, and how the results compare with the thesis"):
        assert heading in readme
    assert "make demo" in readme and "make test" in readme and "report.html" in readme


def test_readme_tour_commands_parse(repo):
    """Every command line of the README's tour is accepted by the parser as written."""
    import shlex

    from servotraj.cli import build_parser

    readme = (repo / "README.md").read_text(encoding="utf-8")
    tour = readme[readme.index("## A 5-minute tour"):readme.index("## Command reference")]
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
