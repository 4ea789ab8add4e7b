"""The verifiers' work grows with the samples, not with samples times moves: the points the program
verifier measures against moves, counted, on the two shapes that took minutes (a G2 P arc of many
turns on one line; a run of thousands of tiny moves that blending merges), and the mintime
verifier's binning of the segments, once for all chunks of points."""
import numpy as np
import pytest

from servotraj import cli
from servotraj.verify import program as verify_program


@pytest.fixture
def measured(monkeypatch):
    """Points passed to the verifier's distance function, summed over its calls."""
    count = {"points": 0}
    distance = verify_program._Geometry.distance

    def counting(self, px, py, k):
        count["points"] += int(np.size(px))
        return distance(self, px, py, k)

    monkeypatch.setattr(verify_program._Geometry, "distance", counting)
    return count


def _plan(tmp_path, text):
    src = tmp_path / "p.nc"
    src.write_text(text)
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet"]) == 0
    with open(out / "trajectory.csv") as f:
        return sum(1 for _ in f) - 1


def test_turns_of_a_p_arc_are_measured_once(tmp_path, measured):
    # 60 full turns on line 2: every step's span holds 59 copies of one circle (before: about 60
    # distances a point; one group of identical turns is one distance).
    samples = _plan(tmp_path, "G21 G90 F6000\nG2 X0 Y0 I1 J0 P60\nM30\n")
    assert measured["points"] < 20 * samples, (measured["points"], samples)


def test_a_run_of_tiny_moves_costs_points_not_points_times_moves(tmp_path, measured):
    # 2 000 zigzag moves of 1 um: one merged run (before: two distances a point per move of the run).
    moves = "".join(f"G1 X{(i % 2) * 0.001:.4f} Y{i * 0.0001:.4f}\n" for i in range(2000))
    samples = _plan(tmp_path, "G21 G90 F100\n" + moves + "M30\n")
    assert measured["points"] < 50 * samples, (measured["points"], samples)


def test_mintime_distances_bin_the_segments_once_for_all_chunks_of_points(monkeypatch):
    # A 100 000-point CSV zigzag took minutes: every chunk of 8192 points binned every segment again
    # in a Python loop. The boxes are taken once, and the distances are the same doubles.
    from servotraj import _core
    from servotraj.verify import mintime as verify_mintime

    points = [[1e-4 * i, 1e-4 * (i % 2)] for i in range(400)]
    segments = list(_core.make_polyline(points, 0.0).segments)
    rng = np.random.default_rng(1)
    samples = rng.uniform([0.0, -1e-4], [0.04, 2e-4], size=(3 * verify_mintime._CHUNK, 2))
    expected = np.min(np.stack([verify_mintime._segment_distances(samples, s) for s in segments]), axis=0)
    calls = {"n": 0}
    bbox = verify_mintime._bbox

    def counting(seg):
        calls["n"] += 1
        return bbox(seg)

    monkeypatch.setattr(verify_mintime, "_bbox", counting)
    got = verify_mintime.distance_to_segments(samples, segments)
    assert calls["n"] <= len(segments), calls
    assert np.array_equal(got, expected)


def test_the_reported_worst_distance_is_over_every_move_of_the_run(tmp_path):
    # _inside_runs stops lowering a point's distance once it is within its bound, so the largest
    # distance beyond the bound read from those distances was above the true one (less negative)
    # on a passing plan; _worst_beyond lowers the points it reports over their whole run.
    from servotraj import gcode

    src = tmp_path / "p.nc"
    src.write_text("G21 G90 F100\n" + "".join(f"G1 X{(i % 2) * 0.005:.4f} Y{i * 0.0005:.4f}\n" for i in range(40)))
    moves = [m for m in gcode.read_program(src).moves if m.moves_xy]
    geo = verify_program._Geometry(moves, 1e-5, True)
    rng = np.random.default_rng(3)
    n = 300
    px, py = rng.uniform(-1e-6, 6e-6, n), rng.uniform(0.0, 2e-5, n)
    own = rng.integers(0, len(moves), n)
    d = geo.distance(px, py, own)  # a distance to one move of the run only: above the least
    bound = np.full(n, 1e-5)
    run_lo, run_hi = np.full(n, -1), np.full(n, len(moves))
    every = np.min([geo.distance(px, py, np.full(n, j)) for j in range(len(moves))], axis=0)
    exact = float(np.max(every - bound))
    assert exact < 0 and float(np.max(d - bound)) > exact + 1e-7  # the old figure was off
    mask = np.ones(n, dtype=bool)
    got = verify_program._worst_beyond(geo, px, py, d.copy(), bound, mask, run_lo, run_hi, -np.inf)
    assert got == exact
    # A floor above the exact value (a worse point elsewhere): nothing here beats it.
    assert verify_program._worst_beyond(geo, px, py, d.copy(), bound, mask, run_lo, run_hi, 0.0) <= 0.0


def test_a_dwell_inside_a_run_of_them_counts_only_its_own_periods(tmp_path):
    # Review 3: verify took every stop as (n + 1) T, but only the last of a run of stops and dwells
    # has the next block's repeated first sample: one followed at once by another's sample lasts
    # n T, as the program's certificate counts it. A plan with a 5 ms dwell cut to 2 samples
    # (4 ms at T = 2 ms) inside a run passed.
    src = tmp_path / "p.nc"
    src.write_text("G21 G90\nG1 X10 F600\nG4 P0.005\nG4 P0.005\nG4 P0.005\nG1 X20\nM2\n")
    out = tmp_path / "out"
    assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet"]) == 0
    assert cli.main(["verify", str(out)]) == 0
    path = out / "trajectory.csv"
    rows = path.read_text().splitlines()
    third = [i for i, r in enumerate(rows) if r.rsplit(",", 1)[-1] == "3"]
    assert len(third) == 3
    rows[third[-1]] = rows[third[-1]].rsplit(",", 1)[0] + ",4"  # the first dwell's last sample to the second
    path.write_text("\n".join(rows) + "\n")
    assert cli.main(["verify", str(out)]) == 1
