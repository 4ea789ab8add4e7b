#include "servotraj/errors.hpp"

#include <cmath>
#include <sstream>

namespace servotraj {

namespace {
std::string describe(const char* name, double value, const char* need) {
  std::ostringstream s;
  s.precision(17);
  s << name << " must be " << need << ", got " << value;
  return s.str();
}
}  // namespace

void require_positive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0.0) throw InvalidInput(describe(name, value, "finite and > 0"));
}

void require_finite(const char* name, double value) {
  if (!std::isfinite(value)) throw InvalidInput(describe(name, value, "finite"));
}

}  // namespace servotraj
