"""The whole-program figures: thinning for drawing keeps every peak."""
import numpy as np

from servotraj.plots_program import speed_envelope


def test_speed_envelope_keeps_the_fastest_and_slowest_step_of_every_piece():
    rng = np.random.default_rng(3)
    speed = rng.random(10_007)
    speed[4_321] = 7.0  # one spike between two drawn samples: every 11th step would miss it
    speed[5_000] = -1.0
    stride, starts, fastest, slowest = speed_envelope(speed, max_drawn=1_000)
    assert stride == 11 and len(starts) <= 1_000 and len(fastest) == len(slowest) == len(starts)
    assert fastest.max() == 7.0 and slowest.min() == -1.0
    for k in (0, 392, len(starts) - 1):  # each piece: exactly its steps' extremes
        piece = speed[starts[k]:starts[k] + stride]
        assert fastest[k] == piece.max() and slowest[k] == piece.min()


def test_speed_envelope_draws_short_plans_whole():
    speed = np.array([0.0, 1.0, 0.5])
    stride, starts, fastest, slowest = speed_envelope(speed)
    assert stride == 1 and np.array_equal(fastest, speed) and np.array_equal(slowest, speed)
    assert speed_envelope(np.zeros(0))[2].size == 0
