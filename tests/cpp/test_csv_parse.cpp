#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "servotraj/csv_parse.hpp"
#include "servotraj/csv_text.hpp"

using namespace servotraj;

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool parses(const std::string& text, Eigen::Index cols) {
  CsvRows out(csv_line_count(text), cols);
  return csv_parse_rows(text, out);
}
}  // namespace

TEST_CASE("csv_parse_rows reads csv_rows' text back to the bit, as strtod reads each value") {
  std::mt19937_64 rng{20261217};
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-1074, 1023);
  CsvRows data(500, 4);
  for (Eigen::Index i = 0; i < data.rows(); ++i)
    for (Eigen::Index j = 0; j < data.cols(); ++j) data(i, j) = std::ldexp(mant(rng), expo(rng));
  const double inf = std::numeric_limits<double>::infinity();
  data.row(0) << 0.0, -0.0, inf, -inf;
  data.row(1) << std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min(),
      std::numeric_limits<double>::min(), std::numeric_limits<double>::max();
  data.row(2) << 1e-5, 1e16, 1234567890125.0, std::numeric_limits<double>::quiet_NaN();
  for (int digits : {6, 12, 17}) {
    const std::string text = csv_rows(data, digits);
    CsvRows back(csv_line_count(text), data.cols());
    REQUIRE(back.rows() == data.rows());
    REQUIRE(csv_parse_rows(text, back));
    std::size_t at = 0;
    for (Eigen::Index i = 0; i < data.rows(); ++i)
      for (Eigen::Index j = 0; j < data.cols(); ++j) {
        const std::size_t stop = text.find_first_of(",\n", at);
        const std::string field = text.substr(at, stop - at);
        at = stop + 1;
        const double expected =
            field == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::strtod(field.c_str(), nullptr);
        CHECK_MESSAGE(same_bits(back(i, j), expected), field);
        if (digits == 17 && !std::isnan(data(i, j))) CHECK(same_bits(back(i, j), data(i, j)));
      }
  }
}

TEST_CASE("csv_parse_rows refuses every line csv_rows would not write, and reads a last line without '\\n'") {
  CHECK(parses("1,2\n3,4", 2));
  CHECK(parses("-0,nan\n", 2));
  CHECK(csv_line_count("") == 0);
  CHECK(csv_line_count("1\n2") == 2);
  for (const char* text : {"1,2\n\n3,4\n", "1,2\r\n", "+1,2\n", " 1,2\n", "1,2,3\n", "1\n", "1,\n", ",1\n", "1e400,2\n",
                           "1e-400,2\n", "Infinity,2\n", "-nan,2\n", "nan(1),2\n", "0x1p3,2\n", "1,2 #\n", "1e,2\n"})
    CHECK_MESSAGE(!parses(text, 2), text);
}
