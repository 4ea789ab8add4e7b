"""The certificate's bench tools: bench/cert_diagnose.py (the model's step rule replayed on plans) and
bench/cone_certificate.py's support_growth bound (docs/verify.md "Where the certificate's model fails")."""
from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"
sys.path.insert(0, str(BENCH))

from servotraj import _core  # noqa: E402

FOUR_LINES = "G21 G90\nG1 X10 Y0 F7000\nX20 Y1\nX30 Y0\nM2\n"


def _plans(tmp_path, text, **overrides):
    from cone_certificate import recorded_plans

    path = tmp_path / "part.ngc"
    path.write_text(text)
    got = recorded_plans({"": {"program": str(path), **overrides}})
    return [g for g in got if not (g[0].segment_count == 1 and g[0].segments[0].kind == _core.SegmentKind.Line)]


def _least_line_steps(d, h, v):
    n = 1
    while _core.sampled_reach(n, h, v) < d * (1 - 1e-9):
        n += 1
    return n


@pytest.mark.parametrize("length_m, angle", [(0.004, 0.0), (0.0123, 0.5), (0.03, math.pi / 4)])
def test_the_support_bound_is_the_line_rule_on_a_line(length_m, angle):
    from cone_certificate import cone_locus_time

    T, box, vmax = 0.002, (1.0, 2.0), (0.1, 0.1)
    locus = _core.Locus()
    locus.line_to([length_m * math.cos(angle), length_m * math.sin(angle)])
    u = (abs(math.cos(angle)), abs(math.sin(angle)))
    a = min(box[j] / u[j] for j in range(2) if u[j] > 1e-12)
    v = min(vmax[j] / u[j] for j in range(2) if u[j] > 1e-12)
    want = T * _least_line_steps(length_m, a * T * T, v * T)
    assert cone_locus_time(locus, None, T, box, vmax, support_growth=True) == pytest.approx(want, abs=1e-12)


def test_the_diagnosis_reproduces_the_model_s_count(tmp_path):
    # The Python copy of the step rule counts what the C++ certificate counts (within the rescale by the
    # refined limit, below one step here), so the steps it flags break the rule the certificate uses.
    from cert_diagnose import diagnose

    (locus, kw, p), = _plans(tmp_path, FOUR_LINES, robots=1, corner_tolerance=1e-5, sample_time=0.001)
    rows = diagnose(locus, kw, p)
    assert len(rows) == 1
    T = kw["sample_time"]
    assert rows[0]["model_steps"] - 1 < p.sampled_limit_s / T <= rows[0]["model_steps"] + 1e-9
    assert rows[0]["plan_steps"] == round(p.duration_s / T)


def test_the_support_bound_stays_below_the_blended_contour_s_plan(tmp_path):
    # One of the two _CERT_ONE_STEP_OVER contours, where the model is above the plan (0.430 s against
    # 0.429 s): the derived bound must not be.
    from cone_certificate import _relative, cone_locus_time

    (locus, kw, p), = _plans(tmp_path, FOUR_LINES, robots=1, corner_tolerance=1e-5, sample_time=0.001)
    box, vmax = _relative(kw, p)
    corners = [int(locus.segment_at(c)) for c in locus.corners()]
    bound = cone_locus_time(locus, kw.get("segment_max_speed_m_s"), kw["sample_time"], box, vmax, corners,
                            support_growth=True)
    assert bound <= p.duration_s + 1e-12
    assert bound >= 0.99 * p.duration_s  # the diagonal-growth cone of last stop: 0.423 s (1.4% below)
