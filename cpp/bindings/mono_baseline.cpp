#include <pybind11/eigen.h>

#include "bindings.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/mono_baseline.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_mono_baseline(py::module_& m) {
  py::class_<MonoInput>(m, "MonoInput", "One arm drawing the locus alone from start_m (App. E, plain data)")
      .def(py::init<>(),
           "Defaults: Performer MK2, 0.9 rad/s^2 on the samples, 0.035 m/s, Ts 2 ms, start (0.25, 0.30) m")
      .def_readwrite("arm", &MonoInput::arm, "the arm")
      .def_readwrite("accel_limit_rad_s2", &MonoInput::accel_limit_rad_s2,
                     "joint acceleration limit on the samples (rad/s^2)")
      .def_readwrite("speed_limit_m_s", &MonoInput::speed_limit_m_s, "end-effector speed limit (m/s)")
      .def_readwrite("sample_time_s", &MonoInput::sample_time_s, "sampling time of the output (s)")
      .def_readwrite("start_m", &MonoInput::start_m, "where the end effector starts; the locus start maps here (m)")
      .def_readwrite("min_sin_beta", &MonoInput::min_sin_beta, "smallest |sin(beta)| allowed along the path")
      .def_readwrite("grid_intervals", &MonoInput::grid_intervals,
                     "arc-length intervals of the forward/backward passes")
      .def("validate", &MonoInput::validate, "Raise InputError for a non-positive parameter");

  py::class_<MonoTrajectory>(m, "MonoTrajectory", "A sampled single-arm trajectory along the locus")
      .def_readonly("t_s", &MonoTrajectory::t_s, "sample times (s)")
      .def_readonly("s_m", &MonoTrajectory::s_m, "arc length along the locus per sample (m)")
      .def_readonly("q", &MonoTrajectory::q, "joint angles (alpha, beta) per sample (rad)")
      .def_readonly("p", &MonoTrajectory::p, "end effector per sample, common frame (m)")
      .def_readonly("duration_s", &MonoTrajectory::duration_s, "time of the last sample (s)")
      .def_readonly("max_joint_accel", &MonoTrajectory::max_joint_accel,
                    "largest |second difference| / Ts^2 per joint on the samples, stop included (rad/s^2)")
      .def_readonly("max_speed_m_s", &MonoTrajectory::max_speed_m_s, "largest |dp| / Ts on the samples (m/s)")
      .def_readonly("limit_scale", &MonoTrajectory::limit_scale,
                    "fraction of the limit the passes planned with so that the samples meet it");

  py::class_<ThesisBisection>(m, "ThesisBisection",
                              "Appendix E taken literally, kept to measure how it breaks its limits")
      .def_readonly("trajectory", &ThesisBisection::trajectory, "the concatenated sections")
      .def_readonly("fraction_above", &ThesisBisection::fraction_above,
                    "share of sampled joint accelerations above the limit")
      .def_readonly("max_ratio", &ThesisBisection::max_ratio, "largest sampled |joint acceleration| / limit")
      .def_readonly("steps", &ThesisBisection::steps, "samples planned");

  m.def("mono_min_time", &mono_min_time, py::arg("locus"), py::arg("input"),
        "Single-arm minimum time by forward/backward passes, checked on its samples (App. E)");
}

}  // namespace servotraj::bindings
