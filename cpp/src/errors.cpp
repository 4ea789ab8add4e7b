#include "servotraj/errors.hpp"

#include "servotraj/text.hpp"

#include <cmath>

namespace servotraj {

void require_positive(const char* name, double value) {
  if (!std::isfinite(value) || value <= 0.0) throw InvalidInput(requirement_text(name, value, "finite and > 0"));
}

void require_finite(const char* name, double value) {
  if (!std::isfinite(value)) throw InvalidInput(requirement_text(name, value, "finite"));
}

}  // namespace servotraj
