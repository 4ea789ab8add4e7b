#pragma once
//! \file text.hpp
//! Numbers and points as they appear in error messages: one place, so every message of the core
//! prints them alike.
#include <Eigen/Core>
#include <string>

namespace servotraj {

//! `value` with `digits` significant digits (6 by default: enough to find the place on a path).
std::string number_text(double value, int digits = 6);

//! "(x, y)" with `digits` significant digits, followed by " unit" when `unit` is not empty.
std::string point_text(const Eigen::Vector2d& p, int digits = 9, const char* unit = "");

//! "`name` must be `need`, got `value`" with the value to full precision (17 digits).
std::string requirement_text(const char* name, double value, const char* need);

}  // namespace servotraj
