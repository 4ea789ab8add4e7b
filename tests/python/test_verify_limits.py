"""servotraj.verify.limits: the one definition of velocity, acceleration and jerk on samples."""
import numpy as np

from servotraj.verify import belt as verify_belt
from servotraj.verify.limits import difference_checks


def _by_order(checks):
    return {c.name.split("|")[1].split(" ")[0]: c for c in checks}


def test_a_cubic_has_third_differences_of_six_t_cubed():
    T = 0.002
    t = np.arange(50) * T
    x = t ** 3  # jerk 6, acceleration up to 6 t, velocity up to 3 t^2
    ok = _by_order(difference_checks("x", x, T, vmax=1.0, amax=1.0, jerk=6.0))
    assert set(ok) == {"first", "second", "third"}
    assert all(c.ok for c in ok.values())
    assert abs(ok["third"].value - 6.0) < 1e-6
    assert ok["third"].name == "max |third difference|/T^3 of x (m/s^3)"
    tight = _by_order(difference_checks("x", x, T, vmax=1.0, amax=1.0, jerk=5.99))
    assert not tight["third"].ok


def test_unlimited_is_none_zero_or_infinite_and_short_series_skip():
    x = np.arange(10.0) ** 2
    assert difference_checks("x", x, 1.0) == []
    assert difference_checks("x", x, 1.0, vmax=np.inf, amax=0.0, jerk=None) == []
    assert [c.name.split("|")[1].split(" ")[0] for c in difference_checks("x", x[:3], 1.0, 100, 100, 100)] == \
        ["first", "second"]


def test_rounding_allowance_is_two_to_the_order():
    T = 1.0
    x = np.zeros(8)
    x[4] = 1e-9  # a rounding-sized bump: third difference 3e-9 at most
    assert difference_checks("x", x, T, jerk=1e-12, rounding=1e-9)[0].ok  # bound 8e-9
    assert not difference_checks("x", x, T, jerk=1e-12, rounding=1e-10)[0].ok


def test_rest_ends_see_leaving_rest_with_a_jump_in_acceleration():
    T = 0.01
    x = 0.5 * (np.arange(20) * T) ** 2  # starts at rest with acceleration 1 at once: jerk 1/T
    inside = _by_order(difference_checks("x", x, T, amax=1.0, jerk=10.0))
    assert inside["third"].value < 1e-6  # the samples alone show no jerk
    padded = _by_order(difference_checks("x", x, T, amax=1.0, jerk=10.0, rest_ends=True))
    assert not padded["third"].ok and padded["third"].value > 0.4 / T


def test_belt_checks_use_the_shared_definition():
    T, vmax, amax, jerk = 0.001, 1.0, 10.0, 200.0
    x = np.zeros(10)
    mine = [c.name for c in difference_checks("r", x, T, vmax, amax, jerk, 0.0, unit="rad")]
    theirs = [c.name for c in verify_belt._limit_checks("r", x, T, vmax, amax, jerk, 0.0)]
    assert mine == theirs == ["max |first difference|/T of r (rad/s)", "max |second difference|/T^2 of r (rad/s^2)",
                              "max |third difference|/T^3 of r (rad/s^3)"]
