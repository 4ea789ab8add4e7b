#include <pybind11/eigen.h>

#include "bindings.hpp"
#include "servotraj/joint_servo.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_joint_servo(py::module_& m) {
  py::class_<JointServoParams>(m, "JointServoParams",
                               "Gains and limit of one joint's servo: G(s) = Kp Kv / (s^2 + Kv s + Kp Kv) (3.9)")
      .def(py::init<>(), "Defaults: Kp 30 1/s, Kv 120 1/s (critically damped), saturation 0.9 rad/s^2")
      .def_readwrite("kp_per_s", &JointServoParams::kp_per_s, "position loop gain Kp (1/s), assumed")
      .def_readwrite("kv_per_s", &JointServoParams::kv_per_s, "velocity loop gain Kv (1/s), assumed")
      .def_readwrite("accel_limit_rad_s2", &JointServoParams::accel_limit_rad_s2,
                     "saturation of the commanded joint acceleration (rad/s^2), the limited torque")
      .def("validate", &JointServoParams::validate, "Raise InputError unless all three are positive and finite");
  // The lambda only drops the substep count, so the C++ default stays the one default.
  m.def(
      "simulate_joint_servo",
      [](const Eigen::MatrixXd& reference, double sample_time_s, const JointServoParams& params) {
        return simulate_joint_servo(reference, sample_time_s, params);
      },
      py::arg("reference"), py::arg("sample_time_s"), py::arg("params"),
      "Second-order servo (3.9) per column from rest on the first sample, acceleration clamped; returns the outputs");
}

}  // namespace servotraj::bindings
