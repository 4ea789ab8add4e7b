"""servotraj export: csv, pvt and pulses of the demo's plans, read back and re-checked independently."""
import json
import math

import numpy as np
import pytest

from servotraj.export import continuous
from servotraj.io import read_csv


@pytest.fixture(scope="module")
def plans(tmp_path_factory):
    from conftest import run_cli

    root = tmp_path_factory.mktemp("plans")
    for name, args in (("belt", ["belt", "--fit-command"]), ("belt_raw", ["belt"]), ("mintime", ["mintime"]),
                       ("coop", ["coop"])):
        r = run_cli(*args, "--no-plots", "--quiet", "--out", root / name)
        assert r.returncode == 0, r.stderr
    return root


def _export(cli, plan, *args):
    r = cli("export", plan, "--json", *args)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def _second_diff(p, dt):
    padded = np.concatenate([p[:1], p, p[-1:]])
    return np.abs(np.diff(padded, 2)) / dt ** 2


def test_csv_at_the_plans_period_round_trips_with_units_in_the_header(cli, plans, tmp_path):
    meta = _export(cli, plans / "mintime", "--format", "csv", "--out", tmp_path / "e")
    back = read_csv(tmp_path / "e" / "axes.csv")
    plan = read_csv(plans / "mintime" / "trajectory.csv")
    assert list(back)[:4] == ["t[s]", "xa[m]", "xa_v[m/s]", "xa_a[m/s^2]"]
    for axis in ("xa", "ya", "xb", "yb"):
        assert np.array_equal(back[f"{axis}[m]"], plan[axis])
        T = meta["plan_sample_time_s"]
        assert np.max(_second_diff(back[f"{axis}[m]"], T)) <= 1.0 * (1 + 1e-9) + 1e-9
        # Velocity is the central difference, acceleration the second difference, at rest outside.
        p = plan[axis]
        padded = np.concatenate([p[:1], p, p[-1:]])
        assert np.allclose(back[f"{axis}_v[m/s]"], (padded[2:] - padded[:-2]) / (2 * T), rtol=0, atol=1e-12)
        assert np.allclose(back[f"{axis}_a[m/s^2]"], np.diff(padded, 2) / T ** 2, rtol=0, atol=1e-9)
    assert all(c["ok"] for c in meta["verification"])


def test_resampled_csv_stays_within_the_limits_and_near_the_samples(cli, plans, tmp_path):
    meta = _export(cli, plans / "coop", "--format", "csv", "--period", "0.0005", "--out", tmp_path / "e")
    back = read_csv(tmp_path / "e" / "axes.csv")
    plan = read_csv(plans / "coop" / "trajectory.csv")
    summary = json.loads((plans / "coop" / "summary.json").read_text())
    T, P = summary["limits"]["sample_time"], 0.0005
    assert np.allclose(np.diff(back["t[s]"]), P)
    lim = summary["limits"]
    for axis, bound in (("alpha_a", lim["joint_accel_a"]), ("beta_b", lim["joint_accel_b"])):
        p = back[f"{axis}[rad]"]
        assert np.max(_second_diff(p, P)) <= bound * (1 + 1e-6)
        a_plan = np.max(_second_diff(plan[axis], T))
        # The resampled motion at (k + 1/2) T is within max|a| T^2 / 8 of sample k.
        at = (np.arange(plan[axis].size) + 0.5) * T
        assert np.max(np.abs(np.interp(at, back["t[s]"], p) - plan[axis])) <= a_plan * (T ** 2 + P ** 2) / 8 + 1e-12
        assert p[0] == plan[axis][0] and abs(p[-1] - plan[axis][-1]) < 1e-15
    assert meta["motion"].startswith("continuous")


def test_pvt_is_exact_for_a_drives_cubic_interpolation(cli, plans, tmp_path):
    _export(cli, plans / "mintime", "--format", "pvt", "--out", tmp_path / "e")
    plan = read_csv(plans / "mintime" / "trajectory.csv")
    T = 0.002
    for axis in ("xa", "yb"):
        table = read_csv(tmp_path / "e" / f"{axis}.pvt.csv")
        t, p, v = table["t[s]"], table[f"{axis}[m]"], table[f"{axis}_v[m/s]"]
        # Cubic Hermite between the points: its acceleration is linear, so check both ends of every segment.
        h, dp = np.diff(t), np.diff(p)
        a0 = (6 * dp - h * (4 * v[:-1] + 2 * v[1:])) / h ** 2
        a1 = (-6 * dp + h * (2 * v[:-1] + 4 * v[1:])) / h ** 2
        assert max(np.max(np.abs(a0)), np.max(np.abs(a1))) <= 1.0 + 1e-6
        # The points are the sample midpoints; the motion starts and ends at rest at the plan's ends.
        mid = 0.5 * (np.concatenate([plan[axis][:1], plan[axis]]) + np.concatenate([plan[axis], plan[axis][-1:]]))
        assert np.allclose(p, mid, rtol=0, atol=1e-15)
        assert v[0] == 0 and v[-1] == 0
        assert np.allclose(np.diff(t), T)


def test_pulses_carry_the_rounding_remainder_app_c_ratios(cli, plans, tmp_path):
    meta = _export(cli, plans / "coop", "--format", "pulses", "--out", tmp_path / "e")
    assert meta["axes"]["alpha_a"]["counts_per_rev"] == 8192 and meta["axes"]["alpha_a"]["gear_ratio"] == 160
    k = 8192 * 160 / (2 * math.pi)
    back = read_csv(tmp_path / "e" / "pulses.csv")
    plan = read_csv(plans / "coop" / "trajectory.csv")
    for axis in ("alpha_a", "beta_a", "alpha_b", "beta_b"):
        counts, step = back[f"{axis}_count"], back[f"{axis}_step"]
        assert np.array_equal(counts, np.rint(counts)) and np.array_equal(step, np.rint(step))
        assert np.max(np.abs(counts / k - plan[axis])) <= 0.5 / k * (1 + 1e-9)
        assert np.sum(step) == counts[-1] - counts[0]  # no count lost
        # Rounding each step alone would drift: the carried sum must equal the rounded end exactly.
        assert counts[-1] == np.rint(plan[axis][-1] * k)


def test_pulses_take_gear_ratios_per_axis_and_refuse_a_wrong_count(cli, plans, tmp_path):
    meta = _export(cli, plans / "coop", "--format", "pulses", "--gear-ratio", "120,160,160,160", "--out",
                   tmp_path / "e")
    assert [meta["axes"][a]["gear_ratio"] for a in ("alpha_a", "beta_a", "alpha_b", "beta_b")] == [120, 160, 160, 160]
    r = cli("export", plans / "coop", "--format", "pulses", "--gear-ratio", "120,160", "--out", tmp_path / "f")
    assert r.returncode == 2 and "give one ratio or 4" in r.stderr and not (tmp_path / "f").exists()


def test_pulses_of_a_linear_axis_need_the_lead(cli, plans, tmp_path):
    r = cli("export", plans / "mintime", "--format", "pulses", "--out", tmp_path / "e")
    assert r.returncode == 2 and "lead_m (--lead-m)" in r.stderr
    meta = _export(cli, plans / "mintime", "--format", "pulses", "--lead-m", "0.005", "--out", tmp_path / "e")
    assert meta["axes"]["xa"]["counts_per_unit"] == pytest.approx(8192 / 0.005)


def test_belt_as_a_linear_axis_by_its_pulley_radius(cli, plans, tmp_path):
    meta = _export(cli, plans / "belt", "--format", "csv", "--pulley-radius", "0.02", "--out", tmp_path / "e")
    back = read_csv(tmp_path / "e" / "axes.csv")
    plan = read_csv(plans / "belt" / "trajectory.csv")
    assert np.allclose(back["u[m]"], 0.02 * plan["u"], rtol=0, atol=1e-15)
    summary = json.loads((plans / "belt" / "summary.json").read_text())
    assert meta["axes"]["u"]["vmax"] == pytest.approx(0.02 * summary["limits"]["u_vmax"])
    names = [c["name"] for c in meta["verification"]]
    assert any("first difference" in n for n in names)  # the fitted command is checked against vmax


def test_unfitted_belt_command_is_exported_with_a_warning(cli, plans, tmp_path):
    r = cli("export", plans / "belt_raw", "--format", "csv", "--out", tmp_path / "e")
    assert r.returncode == 0 and "warning: the belt's compensated command u is not held" in r.stderr


def test_export_of_a_tampered_plan_is_refused_and_writes_nothing(cli, plans, tmp_path):
    import shutil

    plan = tmp_path / "plan"
    shutil.copytree(plans / "mintime", plan)
    lines = (plan / "trajectory.csv").read_text().splitlines()
    cells = lines[100].split(",")
    cells[1] = "0.2"
    lines[100] = ",".join(cells)
    (plan / "trajectory.csv").write_text("\n".join(lines) + "\n")
    r = cli("export", plan, "--format", "csv", "--out", tmp_path / "e")
    assert r.returncode == 1 and "fails `servotraj verify`" in r.stderr
    assert not (tmp_path / "e").exists()


def test_export_inside_the_plan_folder_goes_with_the_next_plan(cli, plans, tmp_path):
    out = tmp_path / "m"
    assert cli("mintime", "--no-plots", "--quiet", "--out", out).returncode == 0
    assert cli("export", out, "--format", "pvt", "--quiet").returncode == 0
    assert (out / "export_pvt" / "xa.pvt.csv").is_file()
    r = cli("mintime", "--locus", "v", "--amax", "0.5", "--no-plots", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr  # the export is servotraj's: no --force needed
    assert not (out / "export_pvt").exists()


def test_pvt_refuses_a_period(cli, plans, tmp_path):
    r = cli("export", plans / "mintime", "--format", "pvt", "--period", "0.001", "--out", tmp_path / "e")
    assert r.returncode == 2 and "--period" in r.stderr


def test_continuous_motion_bounds_hold_for_random_samples():
    rng = np.random.default_rng(1)
    T = 0.002
    p = np.cumsum(np.cumsum(rng.uniform(-1, 1, 200) * T ** 2))
    amax = np.max(_second_diff(p, T))
    t = np.linspace(0, p.size * T, 3001)
    pos, vel, acc = continuous(p, T, t)
    assert np.max(np.abs(acc)) <= amax * (1 + 1e-12)
    assert pos[0] == p[0] and pos[-1] == p[-1] and vel[0] == 0 and vel[-1] == 0
    mid, _, _ = continuous(p, T, (np.arange(p.size) + 0.5) * T)
    assert np.max(np.abs(mid - p)) <= amax * T ** 2 / 8 * (1 + 1e-9)


def test_the_export_template_holds_the_defaults(repo):
    from servotraj.export import SCHEMA

    assert SCHEMA.load(repo / "configs" / "export.toml") == SCHEMA.defaults()
    text = (repo / "configs" / "export.toml").read_text()
    for _, key in SCHEMA.keys():
        assert key.name in text


_PROGRAM = """G21 G90 G94
G0 X1 Y1
G1 X6 Y1 F600
G1 X6 Y4
G2 X4 Y6 I-2 J0
G1 X1 Y6
G0 Z2
G4 P0.05
G0 X0 Y0
M2
"""


@pytest.fixture(scope="module")
def program_plan(tmp_path_factory):
    """A small whole program (contours, a rapid, a stop and a dwell) planned by `servotraj program`."""
    from conftest import run_cli

    root = tmp_path_factory.mktemp("program")
    (root / "p.ngc").write_text(_PROGRAM)
    r = run_cli("program", root / "p.ngc", "--no-plots", "--quiet", "--out", root / "plan")
    assert r.returncode == 0, r.stderr
    return root / "plan"


_PROGRAM_EXPORTS = [("csv",), ("csv", "--period", "0.0013"), ("pvt",), ("pulses", "--lead-m", "0.005"),
                    ("pulses", "--lead-m", "0.005", "--period", "0.0007")]


def _export_files(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.name != "export.json"}


@pytest.mark.parametrize("args", _PROGRAM_EXPORTS, ids=["csv", "csv-resampled", "pvt", "pulses", "pulses-resampled"])
def test_program_plan_exports_the_same_bytes_in_small_pieces_as_whole(program_plan, tmp_path, monkeypatch, args):
    """A `servotraj program` plan exports (each axis held to its robot's own vmax and amax), and reading
    the plan and the export back 700 bytes at a time, in windows of 7 rows, writes the same bytes and
    the same checks as one piece and one window."""
    from servotraj import export, io

    fmt, *rest = args
    given = {flag.lstrip("-").replace("-", "_"): float(value) for flag, value in zip(rest[::2], rest[1::2])}
    settings = export.SCHEMA.load(overrides={"": {"format": fmt, **given}})
    whole = export.export_plan(program_plan, settings, tmp_path / "whole")
    monkeypatch.setattr(io, "_CSV_READ_BYTES", 700)
    monkeypatch.setattr(export, "WINDOW_ROWS", 7)
    pieces = export.export_plan(program_plan, settings, tmp_path / "pieces")
    assert _export_files(tmp_path / "whole") == _export_files(tmp_path / "pieces")
    assert whole["verification"] == pieces["verification"]
    assert all(c["ok"] for c in whole["verification"]) and len(whole["verification"]) >= 12
    summary = json.loads((program_plan / "summary.json").read_text())
    assert whole["axes"]["xa"]["amax"] == summary["limits"]["robot_a"]["amax_m_s2"][0]
    assert whole["axes"]["yb"]["vmax"] == summary["limits"]["robot_b"]["vmax_m_s"][1]
    if fmt == "csv" and not rest:
        back, plan = read_csv(tmp_path / "whole" / "axes.csv"), read_csv(program_plan / "trajectory.csv")
        for axis in ("xa", "ya", "xb", "yb"):
            assert np.array_equal(back[f"{axis}[m]"], plan[axis])


def test_program_export_check_catches_a_sample_moved_in_a_windows_edge(program_plan, tmp_path, monkeypatch):
    """The windowed check sees a position changed on the first row of a window (a count moved by one:
    a step of 1/8192 of the 5 mm lead, twice the half count the check allows)."""
    from servotraj import export

    monkeypatch.setattr(export, "WINDOW_ROWS", 16)
    settings = export.SCHEMA.load(overrides={"": {"format": "pulses", "lead_m": 0.005}})
    meta = export.export_plan(program_plan, settings, tmp_path / "e")
    path = tmp_path / "e" / "pulses.csv"
    lines = path.read_text().splitlines()
    row = lines[1 + 32].split(",")  # row 32: the first of the third window
    row[1] = repr(float(row[1]) + 1.0)
    lines[1 + 32] = ",".join(row)
    path.write_text("\n".join(lines) + "\n")
    summary, table = export._read_plan_axes(program_plan, export.Spill())
    T, axes, _ = export.plan_axes(summary, table)
    report = export.check_export(tmp_path / "e", meta, {a.name: a for a in axes}, T)
    failed = [c.name for c in report if not c.ok]
    assert any(name.startswith("xa: positions vs the plan") for name in failed), failed


def test_continuous_in_windows_equals_continuous_whole():
    from servotraj.export import _continuous_window

    rng = np.random.default_rng(3)
    p = np.cumsum(np.cumsum(rng.normal(size=200)))
    T = 0.002
    t = np.arange(int(200 * T / 0.0007) + 2) * 0.0007
    pos, vel, acc = continuous(p, T, t)
    for lo in range(0, t.size, 13):
        w = _continuous_window(p, T, t[lo:lo + 13])
        for whole, part in zip((pos, vel, acc), w):
            assert np.array_equal(whole[lo:lo + 13], part)


def test_period_check_allows_the_rounding_of_a_long_plans_times_only():
    """A 25 M-sample plan's times (i T at T = 2 ms, up to 50 000 s) step by T within an ulp of t,
    7.3e-12 s: more than 1e-9 T, which the check allowed alone (a 13.9 h program's export failed its
    own check); a step off by 1e-10 s still fails."""
    from servotraj.export import _period_check

    T = 0.002
    t = np.arange(25_000_000 - 50, 25_000_000) * T
    assert np.max(np.abs(np.diff(t) - T)) > 1e-9 * T  # what the old bound refused
    assert _period_check("xa", t, T).ok
    bad = t.copy()
    bad[20] += 1e-10
    assert not _period_check("xa", bad, T).ok
    assert _period_check("xa", np.arange(1000) * T, T).bound < 1.01e-9 * T
