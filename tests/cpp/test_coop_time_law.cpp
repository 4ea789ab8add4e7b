#include <doctest/doctest.h>

#include <cmath>

#include "servotraj/coop_time_law.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/profile.hpp"

using namespace servotraj;

TEST_CASE("the cooperative trapezoid of Table 3.1 lasts L / vmax + vmax / amax = 2.6815 s") {
  const Locus s = make_s_locus(0.01);
  const CoopTimeLaw law{s.length(), 0.035, 0.08};
  CHECK(law.duration_s() == doctest::Approx(2.5 * M_PI * 0.01 / 0.035 + 0.035 / 0.08).epsilon(1e-12));
  CHECK(law.duration_s() == doctest::Approx(2.6815).epsilon(1e-4));
  CHECK(law.s_at(law.duration_s()) == doctest::Approx(s.length()));
  CHECK(cooperative_knots(s, law, 0.1).size() == 28);
}

TEST_CASE("trapezoid_distance is continuous, clamped, and peaks at sqrt(d amax) on a triangle (3.5, 3.6)") {
  const double d = 0.01, vmax = 0.035, amax = 0.08;  // d < vmax^2 / amax: a triangle
  const double total = trapezoid_duration(d, vmax, amax);
  CHECK(trapezoid_distance(d, vmax, amax, -1.0) == 0.0);
  CHECK(trapezoid_distance(d, vmax, amax, total + 1.0) == d);
  CHECK(trapezoid_distance(d, vmax, amax, 0.5 * total) == doctest::Approx(0.5 * d));
  const double h = 1e-7, v_peak = (trapezoid_distance(d, vmax, amax, 0.5 * total + h) -
                                   trapezoid_distance(d, vmax, amax, 0.5 * total - h)) /
                                  (2 * h);
  CHECK(v_peak == doctest::Approx(std::sqrt(d * amax)).epsilon(1e-6));
  // A long piece cruises at vmax between the ramps.
  const double L = 0.1, T2 = trapezoid_duration(L, vmax, amax);
  CHECK(trapezoid_distance(L, vmax, amax, 0.5 * T2 + 0.1) - trapezoid_distance(L, vmax, amax, 0.5 * T2) ==
        doctest::Approx(0.1 * vmax));
}

TEST_CASE("a time law with stops outside the path or out of order is bad input") {
  CoopTimeLaw law{0.05, 0.035, 0.08, {0.03, 0.02}};
  CHECK_THROWS_AS(law.validate(), InvalidInput);
  law.stops_m = {0.06};
  CHECK_THROWS_AS(law.validate(), InvalidInput);
  law.stops_m = {0.02, 0.03};
  CHECK_NOTHROW(law.validate());
  law.vmax_m_s = 0.0;
  CHECK_THROWS_AS(law.validate(), InvalidInput);
}

TEST_CASE("the time law comes to rest at sharp corners: one trapezoid per piece") {
  const Locus l = make_polyline({{0, 0}, {0.02, 0}, {0.02, 0.02}});
  CoopTimeLaw law{l.length(), 0.035, 0.08, l.corners()};
  REQUIRE(law.stops_m.size() == 1);
  const double one = 0.02 / 0.035 + 0.035 / 0.08;  // each 2 cm leg is a full trapezoid
  CHECK(law.duration_s() == doctest::Approx(2 * one));
  CHECK(law.s_at(one) == doctest::Approx(0.02));
  CHECK(law.s_at(one - 1e-3) == doctest::Approx(0.02 - 0.5 * 0.08 * 1e-6));  // braking into the corner
  CHECK(law.s_at(2 * one) == doctest::Approx(0.04));
  CHECK(trapezoid_duration(0.01, 0.035, 0.08) == doctest::Approx(2 * std::sqrt(0.01 / 0.08)));  // triangle
}

TEST_CASE("regression: a trajectory shorter than one segment keeps its end knot") {
  // ceil(total / T - 1e-9) is 0 when total / T is below 1e-9: the end knot used to be lost, and the
  // planner refused with "needs at least two knots".
  const Locus s = make_s_locus(0.01);
  const CoopTimeLaw law{s.length(), 0.035, 0.08};
  const auto knots = cooperative_knots(s, law, 1e300);
  REQUIRE(knots.size() == 2);
  CHECK((knots.back() - s.end()).norm() < 1e-12);
}

TEST_CASE("regression: a trajectory of too many segments is refused before allocating") {
  // vmax = 1e-9 m/s used to build 7.8e8 knots (12 GB) and hang; 1e-300 cast inf to long.
  const Locus s = make_s_locus(0.01);
  for (double vmax : {1e-9, 1e-300}) {
    const CoopTimeLaw law{s.length(), vmax, 0.08};
    CHECK_THROWS_WITH_AS(cooperative_knots(s, law, 0.1), doctest::Contains("more than 100000"), InvalidInput);
  }
}
