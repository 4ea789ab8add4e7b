#pragma once
//! \file servo_model.hpp
//! Servo models of one joint (thesis App. D and Sec. 2.4.2): 1st order (D.1), 2nd order (D.2) and
//! the 4th-order belt drive (2.6)-(2.12); exact zero-order-hold discretisation; simulation of a
//! sampled input; and the analytic solution by superposed step responses (2.15)-(2.17).

#include <complex>
#include <vector>

#include <Eigen/Dense>

namespace servotraj {

//! Belt-drive parameters (Table 2.1; JM and JL are not in the thesis, see docs/assumptions.md).
struct BeltParams {
  double Kp = 15.0;     //!< position loop gain, 1/s
  double Kv = 0.0023;   //!< servo amplifier velocity gain Kv^g, N m s/rad (= kg m^2/s)
  double KL = 51.3;     //!< angular spring constant of the belt, N m/rad (0.0513 kN/rad)
  double DL = 5.24e-4;  //!< viscous damping of the load, N m s/rad
  double JM = 1.0e-5;   //!< motor rotor + pulley inertia, kg m^2 (servotraj's choice)
  double JL = 2.0e-5;   //!< load + pulley inertia, kg m^2 (servotraj's choice)
  //! Throws InvalidInput naming the first parameter that is non-finite or <= 0 (DL may be 0).
  void validate() const;
};

//! Continuous-time single-input model x' = A x + B u, y = C x + D u.
struct StateSpace {
  Eigen::MatrixXd A;  //!< n x n system matrix
  Eigen::MatrixXd B;  //!< n x 1 input matrix
  Eigen::MatrixXd C;  //!< p x n output matrix
  Eigen::MatrixXd D;  //!< p x 1 feedthrough
  //! Number of states.
  int order() const { return static_cast<int>(A.rows()); }
  //! Transfer function from the input to output row `output` at complex frequency s.
  std::complex<double> evaluate(std::complex<double> s, int output) const;
  //! Eigenvalues of A, i.e. the poles, sorted by real part (most negative first).
  std::vector<std::complex<double>> poles() const;
  //! State at rest for a constant input u: x = -A^-1 B u.
  Eigen::VectorXd steady_state(double u) const;
};

//! A rational transfer function num(s)/den(s), coefficients in descending powers of s.
struct TransferFunction {
  std::vector<double> num;  //!< numerator coefficients, highest power first
  std::vector<double> den;  //!< denominator coefficients, highest power first
  //! Value at complex frequency s.
  std::complex<double> evaluate(std::complex<double> s) const;
  //! Roots of den (companion-matrix eigenvalues), sorted by real part (most negative first).
  std::vector<std::complex<double>> poles() const;
  //! Static gain num(0)/den(0).
  double dc_gain() const;
};

//! (D.1) G = Kp/(s + Kp): state and output theta.
StateSpace first_order_model(double Kp);
//! (D.2) G = Kp Kv/(s^2 + Kv s + Kp Kv), Kv the velocity loop gain in 1/s: states, outputs (theta, omega).
StateSpace second_order_model(double Kp, double Kv_per_s);
//! 4th-order belt model from the torque balances (2.6)-(2.10): states and outputs
//! (theta_m, omega_m, theta_l, omega_l), input the servo command u.
StateSpace belt_model(const BeltParams& p);
//! The belt model's rigid limit (KL -> infinity): one inertia JM + JL, outputs (theta, omega).
StateSpace rigid_belt_model(const BeltParams& p);
//! The rigid limit's theta/u = Kp Kv / ((JM + JL) s^2 + (Kv + DL) s + Kp Kv).
TransferFunction rigid_belt_transfer(const BeltParams& p);
//! (2.11) G_M = theta_m/u.
TransferFunction belt_motor_transfer(const BeltParams& p);
//! (2.12) G_L = theta_l/u.
TransferFunction belt_load_transfer(const BeltParams& p);

//! Exact zero-order-hold discretisation x[k+1] = Ad x[k] + Bd u[k], y[k] = C x[k] + D u[k].
struct DiscreteStateSpace {
  Eigen::MatrixXd Ad;          //!< e^{A T}
  Eigen::MatrixXd Bd;          //!< int_0^T e^{A s} ds B
  Eigen::MatrixXd C;           //!< output matrix (unchanged)
  Eigen::MatrixXd D;           //!< feedthrough (unchanged)
  double sample_time_s = 0.0;  //!< T, s
};

//! Matrix exponential e^M by scaling and squaring with a [13/13] Pade approximant (Eigen's
//! unsupported MatrixFunctions module, Higham 2005).
Eigen::MatrixXd matrix_exponential(const Eigen::MatrixXd& M);

//! ZOH discretisation from one exponential of the augmented matrix [[A, B], [0, 0]] T.
DiscreteStateSpace discretize_zoh(const StateSpace& model, double sample_time_s);

//! Outputs y[k] = C x[k] + D u[k], k = 0..N-1 (rows), for the held input u[k] on [kT, (k+1)T),
//! starting from state x0.
Eigen::MatrixXd simulate(const DiscreteStateSpace& model, const std::vector<double>& u, const Eigen::VectorXd& x0);

//! The same, started at rest with the input held at u_before (e.g. the start position) before t = 0.
Eigen::MatrixXd simulate_from_rest(const StateSpace& model, const DiscreteStateSpace& discrete,
                                   const std::vector<double>& u, double u_before);

//! Step response s(t) = dc + sum_i A_i e^{p_i t} + sum_j A_j e^{sigma_j t} sin(omega_j t + phi_j),
//! from partial fractions of G(s)/s with distinct poles; the form of (2.16)-(2.17).
struct StepResponse {
  double dc = 0.0;                     //!< G(0)
  std::vector<double> real_amplitude;  //!< A_i of the real poles (A1, A2 / B1, B2 in the thesis)
  std::vector<double> real_pole;       //!< p_i = -alpha_i, 1/s
  std::vector<double> osc_amplitude;   //!< A3 / B3 of each complex pair
  std::vector<double> osc_sigma;       //!< real part -zeta omega_L of each pair, 1/s
  std::vector<double> osc_omega;       //!< damped frequency omega_L sqrt(1 - zeta^2), rad/s
  std::vector<double> osc_phase;       //!< phi_1 / phi_2, rad
  //! s(t); zero for t < 0.
  double operator()(double t_s) const;
};

//! Partial-fraction step response of G; throws InvalidInput for repeated poles or a pole at 0.
StepResponse step_response(const TransferFunction& g);

//! (2.15)-(2.17): y(t) = dc u_before + sum_{iT <= t} (u[i] - u[i-1]) s(t - iT), u[-1] = u_before,
//! evaluated directly (O(N) per time) at each of times_s.
std::vector<double> analytic_response(const StepResponse& step, const std::vector<double>& u, double sample_time_s,
                                      double u_before, const std::vector<double>& times_s);

}  // namespace servotraj
