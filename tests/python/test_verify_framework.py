"""servotraj verify on folders that are not plans: clear errors, exit 2, no traceback."""
import json

import pytest

from servotraj.errors import InputError
from servotraj.verify import Report, verify_dir, verify_plan, within


def test_within_and_report():
    ok = within("max |a|", 0.9, 1.0)
    bad = within("max |a|", 1.1, 1.0)
    nan = within("max |a|", float("nan"), 1.0)
    assert ok.ok and not bad.ok and not nan.ok
    r = Report("mintime", [ok, bad])
    assert not r.ok and r.failures() == [bad]
    assert "VIOLATES" in r.text() and "FAIL" in r.text()
    assert Report("mintime", [ok]).ok


def test_unknown_planner_is_refused():
    with pytest.raises(InputError, match="planner must be one of"):
        verify_plan({}, {"planner": "laser"})


def test_missing_files(tmp_path):
    with pytest.raises(InputError, match="summary.json: not found"):
        verify_dir(tmp_path)


def test_bad_json(tmp_path):
    (tmp_path / "summary.json").write_text("{not json")
    (tmp_path / "trajectory.csv").write_text("t,x\n0,0\n")
    with pytest.raises(InputError, match="not valid JSON"):
        verify_dir(tmp_path)


@pytest.mark.parametrize("files", [{}, {"summary.json": "[]", "trajectory.csv": "t\n0\n"},
                                   {"summary.json": "{}", "trajectory.csv": "\x00\x01binary"}])
def test_cli_verify_on_a_non_plan(cli, tmp_path, files):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    r = cli("verify", tmp_path)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr
