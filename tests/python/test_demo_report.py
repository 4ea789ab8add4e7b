"""``servotraj demo`` ends by writing the report from the case folders it has just written."""
import json
import sys
import types

from servotraj import cli
from servotraj.commands import demo as demo_cmd


def test_demo_writes_the_report_after_the_cases(tmp_path, monkeypatch, capsys):
    calls = []
    fake = types.ModuleType("fake_demo_case")

    def demo(out_dir, quiet):
        from servotraj import mintime
        from servotraj.planner import write_verified

        calls.append((out_dir.name, quiet))
        write_verified(out_dir, mintime.plan(), plots=False)  # S, two robots

    fake.demo = demo
    monkeypatch.setitem(sys.modules, "fake_demo_case", fake)
    monkeypatch.setattr(demo_cmd, "CASES", (("s2", "fake_demo_case"),))
    assert cli.main(["demo", "--out", str(tmp_path / "demo"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert calls == [("s2", True)]  # --json keeps the cases quiet, so stdout is only the JSON
    assert out["cases"] == {"s2": str(tmp_path / "demo" / "s2")}
    page = tmp_path / "demo" / "report" / "report.html"
    assert out["report"] == str(page) and page.is_file()
    text = page.read_text(encoding="utf-8")
    assert "Cartesian: S, 2 robots" in text and "animation_mintime_s2.gif" in text
    assert (tmp_path / "demo" / "report" / "animation_mintime_s2.gif").is_file()


def test_demo_without_report(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(demo_cmd, "CASES", ())
    assert cli.main(["demo", "--out", str(tmp_path / "demo"), "--no-report", "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    assert not (tmp_path / "demo" / "report").exists()
