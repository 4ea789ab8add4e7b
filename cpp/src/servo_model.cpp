#include "servotraj/servo_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <unsupported/Eigen/MatrixFunctions>

#include "servotraj/errors.hpp"

namespace servotraj {

namespace {

using cd = std::complex<double>;

void sort_poles(std::vector<cd>& p) {
  std::sort(p.begin(), p.end(),
            [](const cd& a, const cd& b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
}

cd polyval(const std::vector<double>& c, cd s) {
  cd v = 0.0;
  for (double ci : c) v = v * s + ci;
  return v;
}

std::vector<double> polyder(const std::vector<double>& c) {
  std::vector<double> d;
  const size_t n = c.size();
  for (size_t i = 0; i + 1 < n; ++i) d.push_back(c[i] * static_cast<double>(n - 1 - i));
  return d;
}

// Fixed-size recursion for the common orders: the 4-state belt runs several times faster than with
// dynamic matrices.
template <int N>
Eigen::MatrixXd simulate_fixed(const DiscreteStateSpace& m, const std::vector<double>& u, const Eigen::VectorXd& x0) {
  const Eigen::Matrix<double, N, N> Ad = m.Ad;
  const Eigen::Matrix<double, N, 1> Bd = m.Bd;
  Eigen::Matrix<double, N, 1> x = x0;
  Eigen::Matrix<double, N, Eigen::Dynamic> X(N, static_cast<Eigen::Index>(u.size()));
  for (size_t k = 0; k < u.size(); ++k) {
    X.col(static_cast<Eigen::Index>(k)) = x;
    x = Ad * x + Bd * u[k];
  }
  Eigen::Map<const Eigen::RowVectorXd> uv(u.data(), static_cast<Eigen::Index>(u.size()));
  Eigen::MatrixXd Y = (m.C * X).transpose();
  Y += (m.D.col(0) * uv).transpose();
  return Y;
}

}  // namespace

void BeltParams::validate() const {
  require_positive("Kp", Kp);
  require_positive("Kv", Kv);
  require_positive("KL", KL);
  require_finite("DL", DL);
  if (DL < 0.0) {
    std::ostringstream s;
    s << "DL must be >= 0, got " << DL;
    throw InvalidInput(s.str());
  }
  require_positive("JM", JM);
  require_positive("JL", JL);
}

cd StateSpace::evaluate(cd s, int output) const {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXcd M = s * Eigen::MatrixXcd::Identity(n, n) - A.cast<cd>();
  Eigen::VectorXcd x = M.partialPivLu().solve(B.col(0).cast<cd>());
  return (C.row(output).cast<cd>() * x)(0) + D(output, 0);
}

std::vector<cd> StateSpace::poles() const {
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  std::vector<cd> p(es.eigenvalues().data(), es.eigenvalues().data() + es.eigenvalues().size());
  sort_poles(p);
  return p;
}

Eigen::VectorXd StateSpace::steady_state(double u) const { return -A.fullPivLu().solve(B.col(0) * u); }

cd TransferFunction::evaluate(cd s) const { return polyval(num, s) / polyval(den, s); }

double TransferFunction::dc_gain() const { return num.back() / den.back(); }

std::vector<cd> TransferFunction::poles() const {
  const size_t n = den.size() - 1;
  if (n == 0) return {};
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) comp(0, static_cast<Eigen::Index>(i)) = -den[i + 1] / den[0];
  for (size_t i = 1; i < n; ++i) comp(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i - 1)) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
  std::vector<cd> p(es.eigenvalues().data(), es.eigenvalues().data() + es.eigenvalues().size());
  sort_poles(p);
  return p;
}

StateSpace first_order_model(double Kp) {
  require_positive("Kp", Kp);
  StateSpace m;  // (D.1): theta' = Kp (u - theta)
  m.A = Eigen::MatrixXd::Constant(1, 1, -Kp);
  m.B = Eigen::MatrixXd::Constant(1, 1, Kp);
  m.C = Eigen::MatrixXd::Identity(1, 1);
  m.D = Eigen::MatrixXd::Zero(1, 1);
  return m;
}

StateSpace second_order_model(double Kp, double Kv_per_s) {
  require_positive("Kp", Kp);
  require_positive("Kv", Kv_per_s);
  StateSpace m;  // (D.2): theta'' = Kv (Kp (u - theta) - theta')
  m.A.resize(2, 2);
  m.A << 0.0, 1.0, -Kp * Kv_per_s, -Kv_per_s;
  m.B.resize(2, 1);
  m.B << 0.0, Kp * Kv_per_s;
  m.C = Eigen::MatrixXd::Identity(2, 2);
  m.D = Eigen::MatrixXd::Zero(2, 1);
  return m;
}

StateSpace belt_model(const BeltParams& p) {
  p.validate();
  // Motor pulley (2.6), (2.8): JM thm'' = Kp Kv (u - thm) - Kv thm' - KL (thm - thl).
  // Load pulley (2.10):        JL thl'' = KL (thm - thl) - DL thl'.
  StateSpace m;
  m.A.resize(4, 4);
  m.A << 0.0, 1.0, 0.0, 0.0,                                         //
      -(p.Kp * p.Kv + p.KL) / p.JM, -p.Kv / p.JM, p.KL / p.JM, 0.0,  //
      0.0, 0.0, 0.0, 1.0,                                            //
      p.KL / p.JL, 0.0, -p.KL / p.JL, -p.DL / p.JL;
  m.B.resize(4, 1);
  m.B << 0.0, p.Kp * p.Kv / p.JM, 0.0, 0.0;
  m.C = Eigen::MatrixXd::Identity(4, 4);
  m.D = Eigen::MatrixXd::Zero(4, 1);
  return m;
}

StateSpace rigid_belt_model(const BeltParams& p) {
  p.validate();
  // Adding the two torque balances cancels the belt torque: (JM + JL) th'' = Kp Kv (u - th) - (Kv + DL) th'.
  const double J = p.JM + p.JL;
  StateSpace m;
  m.A.resize(2, 2);
  m.A << 0.0, 1.0, -p.Kp * p.Kv / J, -(p.Kv + p.DL) / J;
  m.B.resize(2, 1);
  m.B << 0.0, p.Kp * p.Kv / J;
  m.C = Eigen::MatrixXd::Identity(2, 2);
  m.D = Eigen::MatrixXd::Zero(2, 1);
  return m;
}

TransferFunction rigid_belt_transfer(const BeltParams& p) {
  p.validate();
  return {{p.Kp * p.Kv}, {p.JM + p.JL, p.Kv + p.DL, p.Kp * p.Kv}};
}

namespace {
// Denominator a4 s^4 + ... + a0 of (2.11)-(2.12): eliminating thm between (2.9) and (2.10).
std::vector<double> belt_denominator(const BeltParams& p) {
  const double a4 = p.JL * p.JM;
  const double a3 = p.DL * p.JM + p.Kv * p.JL;
  const double a2 = p.KL * p.JM + p.DL * p.Kv + p.Kp * p.Kv * p.JL + p.KL * p.JL;
  const double a1 = p.KL * p.Kv + p.Kp * p.Kv * p.DL + p.KL * p.DL;
  const double a0 = p.Kp * p.Kv * p.KL;
  return {a4, a3, a2, a1, a0};
}
}  // namespace

TransferFunction belt_motor_transfer(const BeltParams& p) {
  p.validate();
  const double g = p.Kp * p.Kv;  // (2.11): b2 = Kp Kv JL, b1 = Kp Kv DL, b0 = Kp Kv KL
  return {{g * p.JL, g * p.DL, g * p.KL}, belt_denominator(p)};
}

TransferFunction belt_load_transfer(const BeltParams& p) {
  p.validate();
  return {{p.Kp * p.Kv * p.KL}, belt_denominator(p)};  // (2.12)
}

Eigen::MatrixXd matrix_exponential(const Eigen::MatrixXd& M) { return M.exp(); }

DiscreteStateSpace discretize_zoh(const StateSpace& model, double sample_time_s) {
  require_positive("sample_time", sample_time_s);
  const Eigen::Index n = model.A.rows();
  // e^{[[A, B], [0, 0]] T} = [[Ad, Bd], [0, I]]: both blocks from one exponential, no inverse of A.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = model.A * sample_time_s;
  M.topRightCorner(n, 1) = model.B * sample_time_s;
  const Eigen::MatrixXd E = matrix_exponential(M);
  DiscreteStateSpace d;
  d.Ad = E.topLeftCorner(n, n);
  d.Bd = E.topRightCorner(n, 1);
  d.C = model.C;
  d.D = model.D;
  d.sample_time_s = sample_time_s;
  return d;
}

Eigen::MatrixXd simulate(const DiscreteStateSpace& m, const std::vector<double>& u, const Eigen::VectorXd& x0) {
  const Eigen::Index n = m.Ad.rows();
  if (x0.size() != n) {
    std::ostringstream s;
    s << "initial state has " << x0.size() << " elements, the model has " << n << " states";
    throw InvalidInput(s.str());
  }
  for (double v : u) require_finite("u", v);
  switch (n) {
    case 1:
      return simulate_fixed<1>(m, u, x0);
    case 2:
      return simulate_fixed<2>(m, u, x0);
    case 4:
      return simulate_fixed<4>(m, u, x0);
    default:
      break;
  }
  Eigen::VectorXd x = x0;
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(u.size()), m.C.rows());
  for (size_t k = 0; k < u.size(); ++k) {
    Y.row(static_cast<Eigen::Index>(k)) = (m.C * x + m.D.col(0) * u[k]).transpose();
    x = m.Ad * x + m.Bd * u[k];
  }
  return Y;
}

Eigen::MatrixXd simulate_from_rest(const StateSpace& model, const DiscreteStateSpace& discrete,
                                   const std::vector<double>& u, double u_before) {
  require_finite("u_before", u_before);
  return simulate(discrete, u, model.steady_state(u_before));
}

double StepResponse::operator()(double t) const {
  if (t < 0.0) return 0.0;
  double y = dc;
  for (size_t i = 0; i < real_pole.size(); ++i) y += real_amplitude[i] * std::exp(real_pole[i] * t);
  for (size_t j = 0; j < osc_sigma.size(); ++j)
    y += osc_amplitude[j] * std::exp(osc_sigma[j] * t) * std::sin(osc_omega[j] * t + osc_phase[j]);
  return y;
}

StepResponse step_response(const TransferFunction& g) {
  if (g.den.empty() || g.den[0] == 0.0) throw InvalidInput("transfer function denominator is empty");
  if (g.num.size() >= g.den.size()) throw InvalidInput("step_response needs a strictly proper transfer function");
  const std::vector<cd> p = g.poles();
  double scale = 0.0;
  for (const cd& pi : p) scale = std::max(scale, std::abs(pi));
  for (size_t i = 0; i < p.size(); ++i) {
    if (std::abs(p[i]) <= 1e-12 * scale) throw InvalidInput("step_response: the model has a pole at s = 0");
    for (size_t j = i + 1; j < p.size(); ++j)
      if (std::abs(p[i] - p[j]) <= 1e-9 * scale)
        throw InvalidInput("step_response: repeated poles, the partial fractions of (2.16)-(2.17) need distinct ones");
  }
  const std::vector<double> dden = polyder(g.den);
  StepResponse s;
  s.dc = g.dc_gain();
  // G(s)/s = dc/s + sum_k c_k/(s - p_k), c_k = num(p_k) / (p_k den'(p_k)); a conjugate pair gives
  // 2 Re(c e^{pt}) = 2|c| e^{sigma t} sin(omega t + arg c + pi/2).
  for (const cd& pk : p) {
    const cd c = polyval(g.num, pk) / (pk * polyval(dden, pk));
    const double tol = 1e-9 * std::abs(pk);
    if (std::fabs(pk.imag()) <= tol) {
      s.real_pole.push_back(pk.real());
      s.real_amplitude.push_back(c.real());
    } else if (pk.imag() > 0.0) {
      s.osc_sigma.push_back(pk.real());
      s.osc_omega.push_back(pk.imag());
      s.osc_amplitude.push_back(2.0 * std::abs(c));
      s.osc_phase.push_back(std::arg(c) + M_PI / 2.0);
    }
  }
  return s;
}

std::vector<double> analytic_response(const StepResponse& step, const std::vector<double>& u, double sample_time_s,
                                      double u_before, const std::vector<double>& times_s) {
  require_positive("sample_time", sample_time_s);
  require_finite("u_before", u_before);
  std::vector<double> du(u.size());
  double prev = u_before;
  for (size_t i = 0; i < u.size(); ++i) {
    require_finite("u", u[i]);
    du[i] = u[i] - prev;  // (2.15): the held input as a sum of delayed steps
    prev = u[i];
  }
  std::vector<double> y(times_s.size());
  for (size_t k = 0; k < times_s.size(); ++k) {
    const double t = times_s[k];
    double acc = step.dc * u_before;
    for (size_t i = 0; i < du.size(); ++i) {
      const double tau = t - static_cast<double>(i) * sample_time_s;
      if (tau < 0.0) break;
      if (du[i] != 0.0) acc += du[i] * step(tau);  // (2.16), (2.17)
    }
    y[k] = acc;
  }
  return y;
}

}  // namespace servotraj
