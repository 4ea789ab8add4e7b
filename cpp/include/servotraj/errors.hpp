#pragma once
//! \file errors.hpp
//! Error kinds shared by every planner: invalid input is the caller's to fix, no solution is not.

#include <stdexcept>
#include <string>

namespace servotraj {

//! Outcome of a planning call, as in Ruckig: plain data rather than error strings.
enum class Result {
  Ok,              //!< the plan exists and meets its limits
  InvalidInput,    //!< a parameter is out of its domain (the message names it)
  NoSolution,      //!< the limits admit no plan (the message says how far it got)
  BudgetExhausted  //!< a node, step or time budget ran out before a plan was found
};

//! Thrown for a parameter out of its domain; what() names the parameter and its value.
struct InvalidInput : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

//! Thrown when the limits admit no plan, or a budget runs out; what() says how far it got.
struct NoSolution : std::runtime_error {
  using std::runtime_error::runtime_error;
};

//! Throws InvalidInput unless value is finite and strictly positive.
void require_positive(const char* name, double value);

//! Throws InvalidInput unless value is finite.
void require_finite(const char* name, double value);

}  // namespace servotraj
