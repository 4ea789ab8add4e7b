"""verify/mintime.py on clothoids: its own numpy geometry agrees with the core's, and a path
smoothed by smooth_curvature is measured within the tolerance of the programmed one."""
import numpy as np

import servotraj
from servotraj.verify.mintime import _segment_distances, distance_to_segments

#: Agreement of the checker's own clothoid distances with the core's (m).
AGREE_M = 1e-11


def test_own_clothoid_geometry_matches_the_core():
    seg = servotraj.make_clothoid([0.01, -0.02], 0.3, -80.0, 6000.0, 0.03)  # curvature -80 .. 100 /m
    rng = np.random.default_rng(3)
    pts = np.asarray(seg.start) + rng.uniform(-0.02, 0.04, size=(300, 2))
    mine = _segment_distances(pts, seg)
    core = np.array([seg.distance_to(p) for p in pts])
    # Never below the core's (every value is a point of the curve); equal near the curve, where plans are.
    assert np.all(mine >= core - AGREE_M)
    near = core < 2e-3
    assert near.sum() > 10 and np.max(np.abs(mine - core)[near]) <= AGREE_M
    # Points on the curve are at zero distance, points off it along the normal at the offset.
    for u in (0.0, 0.004, 0.017, 0.03):
        q, t = np.asarray(seg.position(u)), np.asarray(seg.tangent(u))
        n = np.array([-t[1], t[0]])
        assert _segment_distances(q[None], seg)[0] <= AGREE_M
        if 0 < u < 0.03:
            assert abs(_segment_distances((q + 1e-4 * n)[None], seg)[0] - 1e-4) <= AGREE_M


def test_smoothed_s_is_within_its_tolerance_by_the_independent_check():
    s = servotraj.make_s_locus(0.01)
    g = servotraj.smooth_curvature_detailed(s, 50e-6)
    assert g.smoothed == 1 and g.stops_s == []
    pts = g.path.positions(np.linspace(0.0, g.path.length, 20001))
    # Against the programmed S: within the tolerance; against the smoothed path itself: on it.
    assert distance_to_segments(pts, list(s.segments)).max() <= 50e-6
    assert distance_to_segments(pts, list(g.path.segments)).max() <= AGREE_M
    assert [seg.kind for seg in g.path.segments].count(servotraj.SegmentKind.Clothoid) == 2
    assert servotraj.smooth_curvature(s, 0.0).segment_count == s.segment_count
