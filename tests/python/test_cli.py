"""CLI behaviour shared by every command."""


def test_help_lists_commands(cli):
    r = cli("--help")
    assert r.returncode == 0
    assert "demo" in r.stdout


def test_unknown_command_is_one_line_exit_2(cli):
    r = cli("no-such-command")
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr
