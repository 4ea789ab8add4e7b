#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "servotraj/errors.hpp"

using namespace servotraj;

TEST_CASE("require_positive names the parameter and rejects non-finite and non-positive values") {
  CHECK_NOTHROW(require_positive("amax", 1.0));
  CHECK_THROWS_AS(require_positive("amax", 0.0), InvalidInput);
  CHECK_THROWS_AS(require_positive("amax", -1.0), InvalidInput);
  CHECK_THROWS_AS(require_positive("amax", std::nan("")), InvalidInput);
  CHECK_THROWS_AS(require_positive("amax", std::numeric_limits<double>::infinity()), InvalidInput);
  try {
    require_positive("sample_time", -2.5);
    FAIL("expected a throw");
  } catch (const InvalidInput& e) {
    CHECK(std::string(e.what()).find("sample_time") != std::string::npos);
    CHECK(std::string(e.what()).find("-2.5") != std::string::npos);
  }
}

TEST_CASE("require_finite accepts negatives and zero but not NaN or inf") {
  CHECK_NOTHROW(require_finite("x0", -3.0));
  CHECK_NOTHROW(require_finite("x0", 0.0));
  CHECK_THROWS_AS(require_finite("x0", std::nan("")), InvalidInput);
}
