#pragma once
//! \file errors.hpp
//! Error kinds shared by every planner: invalid input is the caller's to fix, no solution is not.

#include <stdexcept>
#include <string>

namespace servotraj {

//! Thrown for a parameter out of its domain; what() names the parameter and its value.
struct InvalidInput : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

//! Thrown when the limits admit no plan, or a budget runs out; what() says how far it got.
struct NoSolution : std::runtime_error {
  using std::runtime_error::runtime_error;
};

//! Thrown from check_interrupt() (interrupt.hpp) when the user asked to stop (Ctrl-C); nothing is returned.
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

//! Throws InvalidInput unless value is finite and strictly positive.
void require_positive(const char* name, double value);

//! Throws InvalidInput unless value is finite.
void require_finite(const char* name, double value);

}  // namespace servotraj
