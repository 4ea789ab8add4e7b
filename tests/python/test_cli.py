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


def test_regression_closed_stdout_pipe_gives_no_traceback(tmp_path):
    """`servotraj verify DIR | head` ended in a BrokenPipeError traceback."""
    import subprocess
    import sys

    plan = tmp_path / "plan"
    assert subprocess.run([sys.executable, "-m", "servotraj", "belt", "--distance", "0.5", "--no-plots", "--quiet",
                           "--out", str(plan)]).returncode == 0
    p = subprocess.Popen([sys.executable, "-m", "servotraj", "verify", str(plan)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    p.stdout.close()
    with p.stderr:
        err = p.stderr.read().decode()
    status = p.wait(timeout=60)
    assert "Traceback" not in err
    assert "BrokenPipeError" not in err
    assert status == 141, (status, err)  # 128 + SIGPIPE, as Unix tools report a reader that went away
