#pragma once
// Shared by the belt tests: the demo move of servotraj belt's defaults.
#include <cmath>

#include "servotraj/profile.hpp"
#include "servotraj/servo_model.hpp"

namespace servotraj::testing {
constexpr double kDemoDistance = M_PI;  // rad, configs/belt.toml's default
constexpr double kT = 125e-6;
constexpr double kVmax = 24.0, kAmax = 4314.0, kGamma = 130.0;
}  // namespace servotraj::testing
