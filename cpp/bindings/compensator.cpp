#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "servotraj/compensator.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_compensator(py::module_& m) {
  m.def("desired_filter", &desired_filter, py::arg("gamma"), "(2.14) H = gamma^4/(s + gamma)^4.");
  m.def("compensator_transfer", &compensator_transfer, py::arg("params"), py::arg("gamma"), "(2.13) F = H/G_L.");
  m.def("compensator_state_space", &compensator_state_space, py::arg("params"), py::arg("gamma"),
        "Realisation of F as a chain of lags; outputs (u, theta_d = H r).");
  m.def("inverse_filter_state_space", &inverse_filter_state_space, py::arg("plant"), py::arg("gamma"),
        "H/G for an all-pole plant of degree <= 4 (e.g. the rigid belt); outputs (u, theta_d).");
  py::enum_<CompensatorHold>(m, "CompensatorHold", "How the discrete compensator treats the samples")
      .value("FohAverage", CompensatorHold::FohAverage, "r linear between samples, u the interval mean of F r")
      .value("ZohSample", CompensatorHold::ZohSample, "r held, u = (F r)(kT): one sample of lag");
  py::class_<DiscreteFilter>(m, "DiscreteFilter", "Exact discrete filter x' = Ad x + B0 r[k] + B1 r[k+1].")
      .def_readonly("Ad", &DiscreteFilter::Ad, "state transition")
      .def_readonly("B0", &DiscreteFilter::B0, "input matrix of r[k]")
      .def_readonly("B1", &DiscreteFilter::B1, "input matrix of r[k+1]")
      .def_readonly("Cd", &DiscreteFilter::Cd, "output matrix")
      .def_readonly("D0", &DiscreteFilter::D0, "feedthrough of r[k]")
      .def_readonly("D1", &DiscreteFilter::D1, "feedthrough of r[k+1]")
      .def_readonly("sample_time_s", &DiscreteFilter::sample_time_s, "T, s")
      .def_readonly("hold", &DiscreteFilter::hold, "discretisation rule");
  m.def("discretize_filter", &discretize_filter, py::arg("filter"), py::arg("sample_time_s"),
        py::arg("hold") = CompensatorHold::FohAverage, "Exact discretisation of a filter for sampled input.");
  m.def(
      "apply_filter",
      [](const StateSpace& f, const DiscreteFilter& d, const DoubleArray& r, int output) {
        return to_array(apply_filter(f, d, to_vector(r), output));
      },
      py::arg("filter"), py::arg("discrete"), py::arg("r"), py::arg("output") = 0,
      "Filter samples r (at rest before, held after); returns output row `output`.");
  m.def(
      "compensate",
      [](const BeltParams& p, double gamma, const DoubleArray& r, double T, CompensatorHold hold) {
        return to_array(compensate(p, gamma, to_vector(r), T, hold));
      },
      py::arg("params"), py::arg("gamma"), py::arg("r"), py::arg("sample_time_s"),
      py::arg("hold") = CompensatorHold::FohAverage, "Modified taught data u = F r for the samples r.");
  py::class_<InputShaper>(m, "InputShaper", "Impulses A_i (sum 1) at times t_i.")
      .def_readonly("name", &InputShaper::name, "zv, zvd, ei or none")
      .def_readonly("amplitudes", &InputShaper::amplitudes, "A_i")
      .def_readonly("times_s", &InputShaper::times_s, "t_i, s")
      .def("duration_s", &InputShaper::duration_s, "Time from the first to the last impulse, s.")
      .def("residual_vibration", &InputShaper::residual_vibration, py::arg("frequency_hz"), py::arg("damping"),
           "Residual vibration ratio for a mode, relative to one unit impulse.");
  m.def("make_shaper", &make_shaper, py::arg("name"), py::arg("frequency_hz"), py::arg("damping"),
        py::arg("ei_tolerance") = 0.05, "Standard ZV, ZVD or EI shaper for one mode (or 'none').");
  m.def(
      "shape_profile",
      [](const Profile& p, const InputShaper& s, double T, long n) { return to_array(shape_profile(p, s, T, n)); },
      py::arg("profile"), py::arg("shaper"), py::arg("sample_time_s"), py::arg("n_samples"),
      "Samples of sum_i A_i r(kT - t_i), exact at the impulse times.");
}

}  // namespace servotraj::bindings
