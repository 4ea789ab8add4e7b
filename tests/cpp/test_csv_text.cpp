#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "servotraj/csv_text.hpp"
#include "servotraj/errors.hpp"

using namespace servotraj;

namespace {
std::string printf_g(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}
}  // namespace

TEST_CASE("csv_rows writes every value as printf's %.*g, rows by '\\n', values by ','") {
  std::mt19937_64 rng{20261216};
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-320, 300);
  CsvRows data(400, 3);
  for (Eigen::Index i = 0; i < data.rows(); ++i)
    for (Eigen::Index j = 0; j < data.cols(); ++j) data(i, j) = std::ldexp(mant(rng), expo(rng) / 3) * (j + 1);
  data.row(0) << 0.0, -0.0, 123.0;
  data.row(1) << 1e-5, 0.1 + 0.2, std::numeric_limits<double>::denorm_min();
  data.row(2) << std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 1e22;
  // Integers either side of 10^digits (written as integers only below it) and large ones.
  for (int k = 0; k <= 17; ++k) {
    const double p = std::pow(10.0, k);
    data.row(3 + 3 * k) << p - 1.0, -p, p + 1.0;
    data.row(4 + 3 * k) << -(p - 1.0), p, -(p + 1.0);
    data.row(5 + 3 * k) << std::nextafter(p, 0.0), std::nextafter(p, 2 * p), std::trunc(p / 3.0);
  }
  data.row(60) << 9007199254740993.0, 123456789012345678.0, -31964.0;
  for (int digits : {1, 6, 12, 17}) {
    std::string expected;
    for (Eigen::Index i = 0; i < data.rows(); ++i)
      for (Eigen::Index j = 0; j < data.cols(); ++j)
        expected += printf_g(data(i, j), digits) + (j + 1 < data.cols() ? "," : "\n");
    CHECK(csv_rows(data, digits) == expected);
  }
}

TEST_CASE("csv_rows writes NaN as nan whatever its sign, and refuses a precision outside 1..17") {
  CsvRows data(1, 2);
  data << std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN();
  CHECK(csv_rows(data, 17) == "nan,nan\n");
  CHECK(csv_rows(CsvRows(0, 8), 17).empty());
  CHECK_THROWS_AS(csv_rows(data, 0), InvalidInput);
  CHECK_THROWS_AS(csv_rows(data, 18), InvalidInput);
}
