"""servotraj verify on folders that are not plans: clear errors, exit 2, no traceback."""
import re

import numpy as np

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


def _belt_summary():
    return {"planner": "belt", "limits": {"sample_time": 0.1, "vmax": 1.0, "amax": 1.0, "start": 0.0,
                                          "distance": 0.0, "duration_s": 0.0}}


@pytest.mark.parametrize("mutate, fragment", [
    (lambda s: s.pop("limits"), "'limits' must be a JSON object"),
    (lambda s: s.update(limits="x"), "'limits' must be a JSON object"),
    (lambda s: s["limits"].update(amax="nan"), "limits.amax must be a finite number"),
    (lambda s: s["limits"].update(amax=None), "limits.amax must be a finite number"),
    (lambda s: s["limits"].update(amax=float("nan")), "limits.amax must be a finite number"),
    (lambda s: s["limits"].update(sample_time=0), "limits.sample_time must be > 0"),
    (lambda s: s["limits"].pop("start"), "summary.json lacks limits.start"),
    (lambda s: s["limits"].update(jerk="fast", distance=1.0), "not a complete belt plan"),
])
def test_regression_malformed_limits_are_input_errors_not_tracebacks(mutate, fragment):
    # These used to end in KeyError, TypeError or ZeroDivisionError inside the belt checker.
    s = _belt_summary()
    mutate(s)
    cols = {"t": np.zeros(3), "r": np.zeros(3), "u": np.zeros(3)}
    with pytest.raises(InputError, match=re.escape(fragment)):
        verify_plan(cols, s)


def test_regression_missing_column_is_an_input_error():
    with pytest.raises(InputError, match="no column 'u'"):
        verify_plan({"t": np.zeros(3), "r": np.zeros(3)}, _belt_summary())


def test_regression_mintime_summary_without_locus_is_refused_not_half_verified():
    # Without summary["locus"] the mintime checker skipped every path check and still said "verified".
    cols = {k: np.zeros(3) for k in ("t", "xa", "ya", "xb", "yb", "xc", "yc")}
    cols["t"] = np.array([0.0, 0.1, 0.2])
    s = {"planner": "mintime", "duration_s": 0.2,
         "limits": {"amax": 1.0, "sample_time_s": 0.1, "robots": 1, "path_tolerance_m": 1e-9}}
    with pytest.raises(InputError, match="no locus spec"):
        verify_plan(cols, s)


def test_a_summary_lacking_limit_keys_is_input_error(tmp_path, cli):
    import numpy as np
    from servotraj.io import write_csv, write_json

    t = np.linspace(0, 1, 5)
    write_csv(tmp_path / "trajectory.csv", ["t", "r", "u", "theta_m", "theta_l"], [t, t, t, t, t])
    write_json(tmp_path / "summary.json", {"planner": "belt", "limits": {}})
    r = cli("verify", tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "lacks" in r.stderr
