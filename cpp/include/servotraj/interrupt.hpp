#pragma once
//! \file interrupt.hpp
//! A process-wide interrupt poll for the long loops of the planners (Ctrl-C while the core runs).
//! The core stays free of Python: the bindings install a hook that asks the interpreter.

#include <functional>

namespace servotraj {

//! Installs the hook check_interrupt() calls; it returns true when the caller asked to stop.
//! An empty function removes it. Not to be changed while a planner runs.
void set_interrupt_poll(std::function<bool()> poll);

//! Cheap enough for an inner loop: reads the clock every 64 calls and runs the hook at most every
//! ~20 ms; throws Interrupted (errors.hpp) when the hook says so. Does nothing without a hook.
void check_interrupt();

}  // namespace servotraj
