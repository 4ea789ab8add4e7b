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
