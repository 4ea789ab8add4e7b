"""Smoke test of bench/: every measurement module runs at its tiny size and returns well-formed rows.

No timing is asserted (speed goals live in the benchmark's printed table, never in tests). A
module whose anchor is not installed is skipped with the reason; a servotraj planner that is not
in this build shows up as a "not measured" row, which is well-formed too.
"""
from __future__ import annotations

import importlib
import importlib.util
import json
import math
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"
sys.path.insert(0, str(BENCH))

from common import MEASURED, NOT_MEASURED, ROW_KEYS, UNAVAILABLE, fit_exponent, row  # noqa: E402

#: module -> anchor packages it needs (skip the module's test without them)
MODULES = {
    "profiles": ("ruckig",),
    "belt_sim": ("scipy", "control"),
    "path_timing": ("toppra",),
    "vibration": (),
    "scaling": (),
    "memory": (),
    "program": (),
    "cli": (),
    "split": (),
    "jerk_vs_nlp": ("casadi",),
    "coop_vs_nlp": ("casadi",),
    "coop_sweep": (),
}


def _check_rows(rows):
    assert isinstance(rows, list) and rows, "a module must return at least one row"
    for r in rows:
        assert tuple(r) == ROW_KEYS
        assert r["status"] in (MEASURED, NOT_MEASURED, UNAVAILABLE)
        assert isinstance(r["section"], str) and r["section"]
        assert isinstance(r["quantity"], str) and r["quantity"]
        for k in ("servotraj", "anchor_value", "ratio"):
            assert r[k] is None or (isinstance(r[k], float) and math.isfinite(r[k])), (k, r)
        if r["status"] == MEASURED:
            assert r["servotraj"] is not None or r["anchor_value"] is not None, r
        else:
            assert r["note"], "a row that is not measured must say why"
    json.dumps(rows, allow_nan=False)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_rows_tiny(name):
    missing = [p for p in MODULES[name] if importlib.util.find_spec(p) is None]
    if missing:
        pytest.skip(f"anchor not installed: {', '.join(missing)} (make bench-deps installs it)")
    mod = importlib.import_module(name)
    _check_rows(mod.run("tiny"))


def test_row_cleans_non_finite_and_rejects_bad_status():
    r = row("s", "c", "q", servotraj=float("nan"), anchor_value=2, ratio=float("inf"))
    assert r["servotraj"] is None and r["anchor_value"] == 2.0 and r["ratio"] is None
    with pytest.raises(ValueError):
        row("s", "c", "q", status="guessed")


def test_fit_exponent_recovers_a_power_law():
    assert fit_exponent([1, 4, 16], [2.0, 2.0 * 4 ** 1.5, 2.0 * 16 ** 1.5]) == pytest.approx(1.5)


@pytest.mark.skipif(importlib.util.find_spec("toppra") is None, reason="anchor not installed: toppra")
def test_locus_path_matches_the_locus():
    import numpy as np
    import servotraj as st
    from locus_path import LocusPath

    locus = st.make_rounded_rectangle(0.10, 0.05, 0.01)
    path = LocusPath(locus)
    s = np.linspace(0.0, locus.length, 777)
    assert np.abs(path(s, 0) - locus.positions(s)).max() < 1e-15
    assert max(np.abs(path(x, 1) - locus.tangent(x)).max() for x in s) < 1e-15
    # second derivative: magnitude is |curvature|, and it matches a central difference of q'
    assert max(abs(np.hypot(*path(x, 2)) - abs(locus.curvature(x))) for x in s) < 1e-9
    inner = s[(s > 1e-4) & (s < locus.length - 1e-4)]
    inner = inner[np.all(np.abs(inner[:, None] - path.joints()[None, :]) > 1e-4, axis=1)]
    h = 1e-7
    fd = (path(inner + h, 1) - path(inner - h, 1)) / (2 * h)
    assert np.abs(fd - path(inner, 2)).max() < 1e-5


def test_run_writes_json_and_markdown(tmp_path):
    run = importlib.import_module("run")
    assert run.main(["--out", str(tmp_path), "--size", "tiny", "--only", "scaling"]) == 0
    data = json.loads((tmp_path / "bench.json").read_text())
    assert data["machine"]["nproc"] >= 1 and data["rows"]
    _check_rows(data["rows"])
    md = (tmp_path / "bench.md").read_text()
    assert md.startswith("# servotraj benchmarks") and "| section |" in md


def test_nlp_paths_are_servotraj_loci():
    """The NLP references build the circle and the S themselves; they must be servotraj's paths."""
    import numpy as np
    import servotraj as st
    from nlp_jerk import circle, s_locus

    for arcs, locus in ((s_locus(0.01), st.make_s_locus(0.01)), (circle(0.02), st.make_circle([0.0, 0.0], 0.02))):
        assert sum(a.length_m for a in arcs) == pytest.approx(locus.length, rel=1e-12)
        s0 = 0.0
        for a in arcs:
            u = np.linspace(0.0, a.length_m, 37)
            x, xs, xss, _ = a.derivatives(u)
            assert np.abs(np.column_stack(x) - locus.positions(s0 + u)).max() < 1e-12
            mid = s0 + a.length_m / 2
            assert np.hypot(*[v[18] for v in xs]) == pytest.approx(1.0)
            assert np.hypot(*[v[18] for v in xss]) == pytest.approx(abs(locus.curvature(mid)))
            s0 += a.length_m


def test_nlp_arms_are_servotraj_arms():
    """bench/nlp_coop.py writes (3.1, 3.12) out; its FK and IK must be servotraj's default arms'."""
    import numpy as np
    from nlp_coop import ROBOT_A, ROBOT_B, START_M

    from servotraj import _core

    for mine, arm in ((ROBOT_A, _core.Arm(_core.performer_mk2())), (ROBOT_B, _core.Arm(_core.performer_mk3()))):
        for q in ([0.3, 1.2], [-0.4, 2.0], [1.1, 0.5]):
            assert np.allclose(mine.fk(q[0], q[1]), arm.fk(q), atol=1e-15)
        assert np.allclose(mine.ik(np.asarray(START_M))[0], arm.ik(START_M), atol=1e-12)


def test_richardson_recovers_a_power_law_and_refuses_a_non_monotone_ladder():
    from nlp_jerk import richardson

    t, p = richardson([100, 200, 400], [1.0 + 0.3 / 100 ** 2, 1.0 + 0.3 / 200 ** 2, 1.0 + 0.3 / 400 ** 2])
    assert t == pytest.approx(1.0, abs=1e-12) and p == pytest.approx(2.0)
    assert richardson([100, 200, 400], [1.01, 1.00, 1.005]) == (None, None)
    assert richardson([100, 300, 900], [1.01, 1.005, 1.001]) == (None, None)
    assert richardson([100, 200, 400], [1.0001, 1.00006, 1.00002]) == (None, None)  # order 0: no rate
