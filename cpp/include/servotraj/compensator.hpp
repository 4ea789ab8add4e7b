#pragma once
//! \file compensator.hpp
//! Feedforward compensator of the belt drive, F(s) = H(s)/G_L(s) (2.13) with the desired filter
//! H(s) = gamma^4/(s + gamma)^4 (2.14): the modified taught data u from the planned reference r.
//! Also the classic input shapers (ZV, ZVD, EI) tuned to one mode, the alternative of issue 5.

#include <string>
#include <vector>

#include "servotraj/profile.hpp"
#include "servotraj/servo_model.hpp"

namespace servotraj {

//! (2.14) H(s) = gamma^4/(s + gamma)^4 as a transfer function (gamma > 0 puts the poles at -gamma).
TransferFunction desired_filter(double gamma_per_s);

//! (2.13) F(s) = H(s)/G_L(s) as a transfer function (biproper: numerator and denominator of degree 4).
TransferFunction compensator_transfer(const BeltParams& p, double gamma_per_s);

//! State-space realisation of F: a chain of four first-order lags gamma/(s + gamma) whose last state
//! is the desired load angle theta_d = H r; u = G_L^{-1} theta_d reads its derivatives from the chain,
//! so every state is an angle in rad and the matrices stay well scaled. Outputs: (u, theta_d).
StateSpace compensator_state_space(const BeltParams& p, double gamma_per_s);

//! The same construction H/G for any all-pole plant G = num0/den(s) with deg den <= 4, e.g. the rigid
//! belt (a compensator of the delay dynamics only, blind to the belt mode). Outputs: (u, theta_d).
StateSpace inverse_filter_state_space(const TransferFunction& all_pole_plant, double gamma_per_s);

//! How the discrete compensator treats the samples.
enum class CompensatorHold {
  FohAverage,  //!< r linear between samples; u[k] = mean of the continuous F r over [kT, (k+1)T)
  ZohSample    //!< r held between samples; u[k] = (F r)(kT) (half a sample of lag; for comparison)
};

//! An exact discrete realisation of a single-input state-space filter for sampled input r:
//! x[k+1] = Ad x[k] + B0 r[k] + B1 r[k+1],  y[k] = Cd x[k] + D0 r[k] + D1 r[k+1].
struct DiscreteFilter {
  Eigen::MatrixXd Ad;                                  //!< state transition over one sample
  Eigen::MatrixXd B0;                                  //!< input matrix for r[k]
  Eigen::MatrixXd B1;                                  //!< input matrix for r[k+1] (zero for ZohSample)
  Eigen::MatrixXd Cd;                                  //!< output matrix
  Eigen::MatrixXd D0;                                  //!< feedthrough of r[k]
  Eigen::MatrixXd D1;                                  //!< feedthrough of r[k+1] (zero for ZohSample)
  double sample_time_s = 0.0;                          //!< T, s
  CompensatorHold hold = CompensatorHold::FohAverage;  //!< how it was discretised
};

//! Discretise a filter exactly, from one exponential of an augmented matrix (states, r, r', integral of y).
DiscreteFilter discretize_filter(const StateSpace& filter, double sample_time_s,
                                 CompensatorHold hold = CompensatorHold::FohAverage);

//! Apply a discrete filter to samples r, at rest on r[0] before t = 0 and holding r[N-1] after the last
//! sample; returns output row `output` (0: u, 1: theta_d = H r for the compensator), one value per sample.
std::vector<double> apply_filter(const StateSpace& filter, const DiscreteFilter& discrete, const std::vector<double>& r,
                                 int output = 0);

//! The modified taught data u = F r for the samples r of a planned reference (FohAverage by default).
std::vector<double> compensate(const BeltParams& p, double gamma_per_s, const std::vector<double>& r,
                               double sample_time_s, CompensatorHold hold = CompensatorHold::FohAverage);

//! An input shaper: impulses of amplitude A_i (summing to 1) at times t_i (t_0 = 0).
struct InputShaper {
  std::string name;                //!< "zv", "zvd", "ei" or "none"
  std::vector<double> amplitudes;  //!< A_i, dimensionless, sum 1
  std::vector<double> times_s;     //!< t_i, s, increasing from 0
  //! Time from the first to the last impulse, s (what the shaper adds to the move).
  double duration_s() const { return times_s.empty() ? 0.0 : times_s.back(); }
  //! Residual vibration ratio |sum A_i e^{zeta w t_i} e^{j w_d t_i}| for a mode (frequency_hz, damping):
  //! the vibration left after the impulses, relative to a single unit impulse.
  double residual_vibration(double frequency_hz, double damping) const;
};

//! Standard shapers for a mode of natural frequency frequency_hz and damping ratio damping:
//! ZV (Smith's posicast), ZVD (Singer and Seering), EI with vibration tolerance ei_tolerance.
//! name "none" gives the single unit impulse.
InputShaper make_shaper(const std::string& name, double frequency_hz, double damping, double ei_tolerance = 0.05);

//! Samples of the shaped reference sum_i A_i r(kT - t_i) of a continuous profile, k = 0..N-1, exact
//! at the shaper's (not sample-rounded) impulse times.
std::vector<double> shape_profile(const Profile& profile, const InputShaper& shaper, double sample_time_s,
                                  long n_samples);

}  // namespace servotraj
