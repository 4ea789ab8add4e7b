#pragma once
// One bind_* function per concept, each in its own cpp/bindings/<concept>.cpp; no logic here.
#include <pybind11/pybind11.h>

namespace servotraj::bindings {
void bind_errors(pybind11::module_& m);
void bind_profile(pybind11::module_& m);
void bind_servo_model(pybind11::module_& m);
void bind_compensator(pybind11::module_& m);
void bind_arm(pybind11::module_& m);
void bind_quartic(pybind11::module_& m);
void bind_joint_servo(pybind11::module_& m);
void bind_mono_baseline(pybind11::module_& m);
void bind_coop(pybind11::module_& m);
void bind_locus(pybind11::module_& m);
void bind_time_optimal(pybind11::module_& m);
void bind_mintime(pybind11::module_& m);
void bind_coop_mintime(pybind11::module_& m);
void bind_csv_text(pybind11::module_& m);
}  // namespace servotraj::bindings
