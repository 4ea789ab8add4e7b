#include "servotraj/csv_parse.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <limits>
#include <system_error>

namespace servotraj {

Eigen::Index csv_line_count(std::string_view text) {
  const auto lines = static_cast<Eigen::Index>(std::count(text.begin(), text.end(), '\n'));
  return lines + (!text.empty() && text.back() != '\n' ? 1 : 0);
}

namespace {

bool is_number_char(char c) {
  return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '-' || c == '+';
}

// One field [first, last): the spellings csv_rows writes, and any other decimal text from_chars
// reads whole. from_chars takes no leading '+' and, with only these characters, no inf or nan, so
// what it accepts is a decimal number strtod reads the same way.
bool parse_field(const char* first, const char* last, double& value) {
  const std::size_t n = static_cast<std::size_t>(last - first);
  if (n == 3 && std::memcmp(first, "nan", 3) == 0) {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (n == 3 && std::memcmp(first, "inf", 3) == 0) {
    value = std::numeric_limits<double>::infinity();
    return true;
  }
  if (n == 4 && std::memcmp(first, "-inf", 4) == 0) {
    value = -std::numeric_limits<double>::infinity();
    return true;
  }
  if (n == 0 || !std::all_of(first, last, is_number_char)) return false;
  // Out of range (overflow, underflow to zero) is left to the caller's general reader.
  const auto r = std::from_chars(first, last, value, std::chars_format::general);
  return r.ec == std::errc{} && r.ptr == last;
}

}  // namespace

bool csv_parse_rows(std::string_view text, Eigen::Ref<CsvRows> out) {
  const char* p = text.data();
  const char* const end = p + text.size();
  const Eigen::Index cols = out.cols();
  for (Eigen::Index i = 0; i < out.rows(); ++i) {
    if (p == end) return false;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (eol == nullptr) eol = end;
    for (Eigen::Index j = 0; j < cols; ++j) {
      const char* stop =
          j + 1 < cols ? static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(eol - p))) : eol;
      if (stop == nullptr || !parse_field(p, stop, out(i, j))) return false;
      p = stop + 1;  // past the ','; a ',' in the last field fails parse_field
    }
    p = eol == end ? end : eol + 1;
  }
  return p == end;
}

}  // namespace servotraj
