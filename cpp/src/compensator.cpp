#include "servotraj/compensator.hpp"

#include <cmath>
#include <sstream>

#include "servotraj/errors.hpp"

namespace servotraj {

namespace {
std::vector<double> filter_denominator(double g) {
  return {1.0, 4.0 * g, 6.0 * g * g, 4.0 * g * g * g, g * g * g * g};  // (s + gamma)^4
}
double binomial(int n, int k) {
  double b = 1.0;
  for (int i = 1; i <= k; ++i) b = b * static_cast<double>(n - k + i) / static_cast<double>(i);
  return b;
}
}  // namespace

TransferFunction desired_filter(double gamma_per_s) {
  require_positive("gamma", gamma_per_s);
  const double g = gamma_per_s;
  return {{g * g * g * g}, filter_denominator(g)};  // (2.14), poles at -gamma
}

TransferFunction compensator_transfer(const BeltParams& p, double gamma_per_s) {
  require_positive("gamma", gamma_per_s);
  const TransferFunction gl = belt_load_transfer(p);
  const double g4 = std::pow(gamma_per_s, 4);
  TransferFunction f;
  for (double a : gl.den) f.num.push_back(g4 * a / gl.num[0]);  // (2.13): H/G_L = gamma^4 den_L / (a0 (s+gamma)^4)
  f.den = filter_denominator(gamma_per_s);
  return f;
}

StateSpace compensator_state_space(const BeltParams& p, double gamma_per_s) {
  return inverse_filter_state_space(belt_load_transfer(p), gamma_per_s);
}

StateSpace inverse_filter_state_space(const TransferFunction& g, double gamma_per_s) {
  require_positive("gamma", gamma_per_s);
  if (g.num.size() != 1 || g.num[0] == 0.0 || g.den.empty() || g.den.size() > 5)
    throw InvalidInput("inverse_filter_state_space needs an all-pole plant num0/den(s) with deg den <= 4");
  const double gm = gamma_per_s;
  // Coefficients of den / num0 in ascending powers: u = sum_k c_k s^k theta_d inverts the plant.
  std::vector<double> c(5, 0.0);
  const size_t deg = g.den.size() - 1;
  for (size_t k = 0; k <= deg; ++k) c[k] = g.den[deg - k] / g.num[0];
  StateSpace f;
  // x_i' = gamma (x_{i-1} - x_i), x_0 = r: x_4 = H r (2.14).
  f.A = Eigen::MatrixXd::Zero(4, 4);
  for (int i = 0; i < 4; ++i) {
    f.A(i, i) = -gm;
    if (i > 0) f.A(i, i - 1) = gm;
  }
  f.B = Eigen::MatrixXd::Zero(4, 1);
  f.B(0, 0) = gm;
  // (2.13): u = G^{-1} H r, with s^k x_4 = gamma^k sum_j C(k, j) (-1)^j x_{4-k+j}; the s^4 term reaches
  // r itself, which is the feedthrough of the biproper F.
  Eigen::RowVectorXd cu = Eigen::RowVectorXd::Zero(4);
  double du = 0.0;
  for (int k = 0; k <= 4; ++k) {
    const double gk = std::pow(gm, k);
    for (int j = 0; j <= k; ++j) {
      const int idx = 4 - k + j;  // state index, 0 is r
      const double v = c[static_cast<size_t>(k)] * gk * binomial(k, j) * ((j % 2) ? -1.0 : 1.0);
      if (idx == 0)
        du += v;
      else
        cu(idx - 1) += v;
    }
  }
  f.C = Eigen::MatrixXd::Zero(2, 4);
  f.C.row(0) = cu;
  f.C(1, 3) = 1.0;
  f.D = Eigen::MatrixXd::Zero(2, 1);
  f.D(0, 0) = du;
  return f;
}

DiscreteFilter discretize_filter(const StateSpace& filter, double sample_time_s, CompensatorHold hold) {
  require_positive("sample_time", sample_time_s);
  const double T = sample_time_s;
  const Eigen::Index n = filter.A.rows(), p = filter.C.rows();
  // Augmented state (x, r, r', z) with z' = C x + D r: over one sample with r linear, e^{M T} gives the
  // next state and the integral of the output, both exactly.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 2 + p, n + 2 + p);
  M.topLeftCorner(n, n) = filter.A;
  M.block(0, n, n, 1) = filter.B;
  M(n, n + 1) = 1.0;
  M.block(n + 2, 0, p, n) = filter.C;
  M.block(n + 2, n, p, 1) = filter.D;
  const Eigen::MatrixXd E = matrix_exponential(M * T);
  const Eigen::MatrixXd Exx = E.topLeftCorner(n, n), Exr = E.block(0, n, n, 1), Exv = E.block(0, n + 1, n, 1);
  const Eigen::MatrixXd Ezx = E.block(n + 2, 0, p, n), Ezr = E.block(n + 2, n, p, 1), Ezv = E.block(n + 2, n + 1, p, 1);
  DiscreteFilter d;
  d.Ad = Exx;
  d.sample_time_s = T;
  d.hold = hold;
  if (hold == CompensatorHold::FohAverage) {
    d.B0 = Exr - Exv / T;
    d.B1 = Exv / T;
    d.Cd = Ezx / T;
    d.D0 = (Ezr - Ezv / T) / T;
    d.D1 = Ezv / (T * T);
  } else {
    d.B0 = Exr;
    d.B1 = Eigen::MatrixXd::Zero(n, 1);
    d.Cd = filter.C;
    d.D0 = filter.D;
    d.D1 = Eigen::MatrixXd::Zero(p, 1);
  }
  return d;
}

std::vector<double> apply_filter(const StateSpace& filter, const DiscreteFilter& d, const std::vector<double>& r,
                                 int output) {
  if (output < 0 || output >= d.Cd.rows()) {
    std::ostringstream s;
    s << "output " << output << " out of range, the filter has " << d.Cd.rows();
    throw InvalidInput(s.str());
  }
  std::vector<double> y(r.size());
  if (r.empty()) return y;
  for (double v : r) require_finite("r", v);
  Eigen::VectorXd x = filter.steady_state(r[0]);
  const Eigen::RowVectorXd c = d.Cd.row(output);
  const double d0 = d.D0(output, 0), d1 = d.D1(output, 0);
  for (size_t k = 0; k < r.size(); ++k) {
    const double rn = k + 1 < r.size() ? r[k + 1] : r.back();
    y[k] = c.dot(x) + d0 * r[k] + d1 * rn;
    x = d.Ad * x + d.B0 * r[k] + d.B1 * rn;
  }
  return y;
}

std::vector<double> compensate(const BeltParams& p, double gamma_per_s, const std::vector<double>& r,
                               double sample_time_s, CompensatorHold hold) {
  const StateSpace f = compensator_state_space(p, gamma_per_s);
  return apply_filter(f, discretize_filter(f, sample_time_s, hold), r, 0);
}

double InputShaper::residual_vibration(double frequency_hz, double damping) const {
  const double wn = 2.0 * M_PI * frequency_hz;
  const double wd = wn * std::sqrt(1.0 - damping * damping);
  const double tn = duration_s();
  double c = 0.0, s = 0.0;
  for (size_t i = 0; i < amplitudes.size(); ++i) {
    const double e = amplitudes[i] * std::exp(-damping * wn * (tn - times_s[i]));
    c += e * std::cos(wd * times_s[i]);
    s += e * std::sin(wd * times_s[i]);
  }
  return std::hypot(c, s);
}

InputShaper make_shaper(const std::string& name, double frequency_hz, double damping, double ei_tolerance) {
  InputShaper sh;
  sh.name = name;
  if (name == "none") {
    sh.amplitudes = {1.0};
    sh.times_s = {0.0};
    return sh;
  }
  require_positive("shaper frequency", frequency_hz);
  require_finite("shaper damping", damping);
  if (damping < 0.0 || damping >= 1.0) {
    std::ostringstream s;
    s << "shaper damping must be in [0, 1), got " << damping;
    throw InvalidInput(s.str());
  }
  const double df = std::sqrt(1.0 - damping * damping);
  const double K = std::exp(-damping * M_PI / df);
  const double td = 1.0 / (frequency_hz * df);  // damped period
  std::vector<double> a;
  if (name == "zv") {
    a = {1.0, K};
    sh.times_s = {0.0, 0.5 * td};
  } else if (name == "zvd") {
    a = {1.0, 2.0 * K, K * K};
    sh.times_s = {0.0, 0.5 * td, td};
  } else if (name == "ei") {
    require_positive("ei_tolerance", ei_tolerance);
    if (ei_tolerance >= 1.0) throw InvalidInput("ei_tolerance must be < 1");
    // Extra-insensitive: residual ei_tolerance at the design frequency, zero at two frequencies beside it;
    // damping enters through K as for ZVD (exact for zero damping).
    a = {0.25 * (1.0 + ei_tolerance), 0.5 * (1.0 - ei_tolerance) * K, 0.25 * (1.0 + ei_tolerance) * K * K};
    sh.times_s = {0.0, 0.5 * td, td};
  } else {
    throw InvalidInput("shaper must be one of zv, zvd, ei, none, got '" + name + "'");
  }
  double sum = 0.0;
  for (double v : a) sum += v;
  for (double v : a) sh.amplitudes.push_back(v / sum);
  return sh;
}

std::vector<double> shape_profile(const Profile& profile, const InputShaper& shaper, double sample_time_s,
                                  long n_samples) {
  require_positive("sample_time", sample_time_s);
  if (n_samples < 0) throw InvalidInput("n_samples must be >= 0");
  std::vector<double> out(static_cast<size_t>(n_samples), 0.0);
  for (long k = 0; k < n_samples; ++k) {
    const double t = static_cast<double>(k) * sample_time_s;
    double v = 0.0;
    for (size_t i = 0; i < shaper.amplitudes.size(); ++i)
      v += shaper.amplitudes[i] * profile.evaluate(t - shaper.times_s[i]).position_rad;
    out[static_cast<size_t>(k)] = v;
  }
  return out;
}

}  // namespace servotraj
