#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "servotraj/servo_model.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_servo_model(py::module_& m) {
  py::class_<BeltParams>(m, "BeltParams", "Belt-drive parameters (Table 2.1; JM, JL chosen by servotraj).")
      .def(py::init([](double Kp, double Kv, double KL, double DL, double JM, double JL) {
             BeltParams p;
             p.Kp = Kp;
             p.Kv = Kv;
             p.KL = KL;
             p.DL = DL;
             p.JM = JM;
             p.JL = JL;
             return p;
           }),
           py::arg("Kp") = 15.0, py::arg("Kv") = 0.0023, py::arg("KL") = 51.3, py::arg("DL") = 5.24e-4,
           py::arg("JM") = 1.0e-5, py::arg("JL") = 2.0e-5)
      .def_readwrite("Kp", &BeltParams::Kp, "position loop gain, 1/s")
      .def_readwrite("Kv", &BeltParams::Kv, "servo amplifier velocity gain, N m s/rad")
      .def_readwrite("KL", &BeltParams::KL, "belt angular spring constant, N m/rad")
      .def_readwrite("DL", &BeltParams::DL, "load viscous damping, N m s/rad")
      .def_readwrite("JM", &BeltParams::JM, "motor + pulley inertia, kg m^2")
      .def_readwrite("JL", &BeltParams::JL, "load + pulley inertia, kg m^2")
      .def("validate", &BeltParams::validate, "Raise InputError naming the first bad parameter.");
  py::class_<StateSpace>(m, "StateSpace", "Continuous single-input model x' = A x + B u, y = C x + D u.")
      .def(py::init<>())
      .def_readwrite("A", &StateSpace::A, "system matrix (n x n)")
      .def_readwrite("B", &StateSpace::B, "input matrix (n x 1)")
      .def_readwrite("C", &StateSpace::C, "output matrix (p x n)")
      .def_readwrite("D", &StateSpace::D, "feedthrough (p x 1)")
      .def("order", &StateSpace::order, "Number of states.")
      .def("evaluate", &StateSpace::evaluate, py::arg("s"), py::arg("output"),
           "Transfer function to output row `output` at complex s.")
      .def("poles", &StateSpace::poles, "Eigenvalues of A, most negative real part first.")
      .def("steady_state", &StateSpace::steady_state, py::arg("u"), "State at rest under constant input u.");
  py::class_<TransferFunction>(m, "TransferFunction", "num(s)/den(s), coefficients highest power first.")
      .def(py::init<>())
      .def(py::init([](std::vector<double> num, std::vector<double> den) {
             return TransferFunction{num, den};
           }),
           py::arg("num"), py::arg("den"))
      .def_readwrite("num", &TransferFunction::num, "numerator coefficients, highest power first")
      .def_readwrite("den", &TransferFunction::den, "denominator coefficients, highest power first")
      .def("evaluate", &TransferFunction::evaluate, py::arg("s"), "Value at complex s.")
      .def("poles", &TransferFunction::poles, "Roots of den, most negative real part first.")
      .def("dc_gain", &TransferFunction::dc_gain, "num(0)/den(0).");
  m.def("first_order_model", &first_order_model, py::arg("Kp"), "(D.1) Kp/(s + Kp).");
  m.def("second_order_model", &second_order_model, py::arg("Kp"), py::arg("Kv_per_s"),
        "(D.2) Kp Kv/(s^2 + Kv s + Kp Kv); outputs (theta, omega).");
  m.def("belt_model", &belt_model, py::arg("params"),
        "4th-order belt model (2.6)-(2.10); states and outputs (theta_m, omega_m, theta_l, omega_l).");
  m.def("rigid_belt_model", &rigid_belt_model, py::arg("params"), "Rigid-belt limit; outputs (theta, omega).");
  m.def("rigid_belt_transfer", &rigid_belt_transfer, py::arg("params"), "Rigid-belt theta/u.");
  m.def("belt_motor_transfer", &belt_motor_transfer, py::arg("params"), "(2.11) G_M = theta_m/u.");
  m.def("belt_load_transfer", &belt_load_transfer, py::arg("params"), "(2.12) G_L = theta_l/u.");
  py::class_<DiscreteStateSpace>(m, "DiscreteStateSpace", "Exact ZOH model x[k+1] = Ad x[k] + Bd u[k].")
      .def_readonly("Ad", &DiscreteStateSpace::Ad, "e^{AT}")
      .def_readonly("Bd", &DiscreteStateSpace::Bd, "int_0^T e^{As} ds B")
      .def_readonly("C", &DiscreteStateSpace::C, "output matrix")
      .def_readonly("D", &DiscreteStateSpace::D, "feedthrough")
      .def_readonly("sample_time_s", &DiscreteStateSpace::sample_time_s, "T, s");
  m.def("matrix_exponential", &matrix_exponential, py::arg("M"), "e^M (scaling and squaring, Pade 13).");
  m.def("discretize_zoh", &discretize_zoh, py::arg("model"), py::arg("sample_time_s"),
        "Exact zero-order-hold discretisation.");
  m.def(
      "simulate",
      [](const DiscreteStateSpace& d, const DoubleArray& u, const Eigen::VectorXd& x0) {
        return simulate(d, to_vector(u), x0);
      },
      py::arg("model"), py::arg("u"), py::arg("x0"), "Outputs (N x p) at t = kT for held u[k], from state x0.");
  m.def(
      "simulate_from_rest",
      [](const StateSpace& c, const DiscreteStateSpace& d, const DoubleArray& u, double u_before) {
        return simulate_from_rest(c, d, to_vector(u), u_before);
      },
      py::arg("model"), py::arg("discrete"), py::arg("u"), py::arg("u_before"),
      "Outputs (N x p) starting at rest under input u_before.");
  py::class_<StepResponse>(m, "StepResponse", "Step response from partial fractions, the form of (2.16)-(2.17).")
      .def_readonly("dc", &StepResponse::dc, "G(0)")
      .def_readonly("real_amplitude", &StepResponse::real_amplitude, "amplitudes of the real-pole terms")
      .def_readonly("real_pole", &StepResponse::real_pole, "real poles, 1/s")
      .def_readonly("osc_amplitude", &StepResponse::osc_amplitude, "amplitude of each damped sinusoid")
      .def_readonly("osc_sigma", &StepResponse::osc_sigma, "decay rate (negative), 1/s")
      .def_readonly("osc_omega", &StepResponse::osc_omega, "damped frequency, rad/s")
      .def_readonly("osc_phase", &StepResponse::osc_phase, "phase, rad")
      .def(
          "evaluate",
          [](const StepResponse& s, const DoubleArray& t) {
            std::vector<double> out;
            for (double ti : to_vector(t)) out.push_back(s(ti));
            return to_array(out);
          },
          py::arg("t_s"), "s(t) at an array of times.");
  m.def("step_response", &step_response, py::arg("g"), "Partial-fraction step response (distinct poles).");
  m.def(
      "analytic_response",
      [](const StepResponse& s, const DoubleArray& u, double T, double u_before, const DoubleArray& t) {
        return to_array(analytic_response(s, to_vector(u), T, u_before, to_vector(t)));
      },
      py::arg("step"), py::arg("u"), py::arg("sample_time_s"), py::arg("u_before"), py::arg("times_s"),
      "(2.15)-(2.17): response to the held input u by superposed step responses.");
}

}  // namespace servotraj::bindings
