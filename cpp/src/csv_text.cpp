#include "servotraj/csv_text.hpp"

#include <charconv>
#include <cmath>

#include "servotraj/errors.hpp"

namespace servotraj {

namespace {
// 10^k for k = 0..17, exact in a double and within long long.
constexpr double kPowersOfTen[] = {1e0, 1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,
                                   1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17};
}  // namespace

std::string csv_rows(const Eigen::Ref<const CsvRows>& data, int significant_digits) {
  if (significant_digits < 1 || significant_digits > 17)
    throw InvalidInput("significant_digits must be in [1, 17], got " + std::to_string(significant_digits));
  std::string out;
  // %.17g needs at most 24 characters ("-1.2345678901234567e-308"), plus the separator.
  out.resize(static_cast<std::size_t>(data.rows() * data.cols()) * 25 + 1);
  char* p = out.data();
  char* const end = out.data() + out.size();
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    for (Eigen::Index j = 0; j < data.cols(); ++j) {
      const double v = data(i, j);
      if (j > 0) *p++ = ',';
      // std::to_chars(general, precision) is specified as printf's %.*g; only NaN differs
      // from Python's formatting, which never writes a sign on it.
      if (std::isnan(v)) {
        *p++ = 'n';
        *p++ = 'a';
        *p++ = 'n';
        continue;
      }
      // An integer of at most significant_digits digits is written by %g as the integer itself
      // (exponent below the precision, trailing zeros and point dropped): a program's line column
      // and its zeros, written without the general formatting.
      if (std::trunc(v) == v && std::fabs(v) < kPowersOfTen[significant_digits]) {
        if (std::signbit(v)) *p++ = '-';
        p = std::to_chars(p, end, static_cast<long long>(std::fabs(v))).ptr;
        continue;
      }
      p = std::to_chars(p, end, v, std::chars_format::general, significant_digits).ptr;
    }
    *p++ = '\n';
  }
  out.resize(static_cast<std::size_t>(p - out.data()));
  return out;
}

}  // namespace servotraj
