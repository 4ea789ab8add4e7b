#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "servotraj/profile.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_profile(py::module_& m) {
  py::class_<ProfileSegment>(m, "ProfileSegment", "One constant-jerk piece of a profile, with its start state.")
      .def_readonly("t0_s", &ProfileSegment::t0_s, "start time, s")
      .def_readonly("duration_s", &ProfileSegment::duration_s, "length, s")
      .def_readonly("p0_rad", &ProfileSegment::p0_rad, "position at the start, rad")
      .def_readonly("v0_rad_s", &ProfileSegment::v0_rad_s, "velocity at the start, rad/s")
      .def_readonly("a0_rad_s2", &ProfileSegment::a0_rad_s2, "acceleration at the start, rad/s^2")
      .def_readonly("jerk_rad_s3", &ProfileSegment::jerk_rad_s3, "constant jerk, rad/s^3");
  py::class_<ProfileState>(m, "ProfileState", "Position, velocity and acceleration at one instant.")
      .def_readonly("position_rad", &ProfileState::position_rad, "r(t), rad")
      .def_readonly("velocity_rad_s", &ProfileState::velocity_rad_s, "r'(t), rad/s")
      .def_readonly("acceleration_rad_s2", &ProfileState::acceleration_rad_s2, "r''(t), rad/s^2");
  py::class_<Profile>(m, "Profile", "A planned rest-to-rest move of one axis (trapezoid, triangle or S-curve).")
      .def_readonly("start_rad", &Profile::start_rad, "position at rest before the move, rad")
      .def_readonly("distance_rad", &Profile::distance_rad, "signed displacement, rad")
      .def_readonly("vmax_rad_s", &Profile::vmax_rad_s, "velocity bound, rad/s")
      .def_readonly("amax_rad_s2", &Profile::amax_rad_s2, "acceleration bound, rad/s^2")
      .def_readonly("jmax_rad_s3", &Profile::jmax_rad_s3, "jerk bound, rad/s^3 (0: unlimited)")
      .def_readonly("duration_s", &Profile::duration_s, "total move time, s")
      .def_readonly("peak_velocity_rad_s", &Profile::peak_velocity_rad_s, "largest |r'| reached, rad/s")
      .def_readonly("segments", &Profile::segments, "constant-jerk segments in time order")
      .def("evaluate", &Profile::evaluate, py::arg("t_s"),
           "ProfileState at time t_s (at rest outside [0, duration_s]).")
      .def(
          "positions", [](const Profile& p, const DoubleArray& t) { return to_array(p.positions(to_vector(t))); },
          py::arg("t_s"), "Positions r(t) at an array of times, rad.")
      .def(
          "velocities",
          [](const Profile& p, const DoubleArray& t) {
            std::vector<double> out;
            for (double ti : to_vector(t)) out.push_back(p.evaluate(ti).velocity_rad_s);
            return to_array(out);
          },
          py::arg("t_s"), "Velocities r'(t) at an array of times, rad/s.")
      .def(
          "accelerations",
          [](const Profile& p, const DoubleArray& t) {
            std::vector<double> out;
            for (double ti : to_vector(t)) out.push_back(p.evaluate(ti).acceleration_rad_s2);
            return to_array(out);
          },
          py::arg("t_s"), "Accelerations r''(t) at an array of times, rad/s^2.")
      .def(
          "switch_times", [](const Profile& p) { return to_array(p.switch_times()); },
          "Times where the acceleration (trapezoid) or the jerk (S-curve) changes, s.");
  m.def("plan_trapezoid", &plan_trapezoid, py::arg("start_rad"), py::arg("distance_rad"), py::arg("vmax"),
        py::arg("amax"), "Minimum-time rest-to-rest trapezoid (triangle when short) under vmax, amax (2.1)-(2.4).");
  m.def("plan_scurve", &plan_scurve, py::arg("start_rad"), py::arg("distance_rad"), py::arg("vmax"), py::arg("amax"),
        py::arg("jmax"), "Minimum-time rest-to-rest 7-segment S-curve under vmax, amax and jerk jmax.");
  m.def("trapezoid_duration", &trapezoid_duration, py::arg("distance_rad"), py::arg("vmax"), py::arg("amax"),
        "Closed-form trapezoid/triangle duration, s.");
  m.def("scurve_duration", &scurve_duration, py::arg("distance_rad"), py::arg("vmax"), py::arg("amax"), py::arg("jmax"),
        "Closed-form S-curve duration, s.");
  m.def(
      "trapezoid_durations",
      [](const DoubleArray& d, const DoubleArray& v, const DoubleArray& a) {
        return to_array(trapezoid_durations(to_vector(d), to_vector(v), to_vector(a)));
      },
      py::arg("distance_rad"), py::arg("vmax"), py::arg("amax"),
      "Durations of many trapezoid problems at once; vmax and amax broadcast from length 1.");
  m.def(
      "sample_profile", [](const Profile& p, double T, long extra) { return to_array(sample_profile(p, T, extra)); },
      py::arg("profile"), py::arg("sample_time_s"), py::arg("extra_samples") = 0,
      "Samples r(iT), i = 0..ceil(duration/T) + extra_samples, for a zero-order-hold servo (2.5).");
  m.def("sample_count", &sample_count, py::arg("profile"), py::arg("sample_time_s"), py::arg("extra_samples") = 0,
        "Number of samples sample_profile returns.");
}

}  // namespace servotraj::bindings
