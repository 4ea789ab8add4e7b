#include "servotraj/quartic.hpp"

#include <cmath>
#include <sstream>

#include "servotraj/errors.hpp"

namespace servotraj {

double quartic_position(double d0, double v0, double f, double T, double t) {
  // (3.25): alpha = -f / (2 T^2) of (3.23) puts the extrema of (3.24) at both ends, at -3f and +3f.
  const double t2 = t * t;
  return d0 + v0 * t - 1.5 * f * t2 + 2.0 * f * t2 * t / T - 0.5 * f * t2 * t2 / (T * T);
}

double quartic_acceleration(double f, double T, double t) {
  return -3.0 * f + 12.0 * f * t / T - 6.0 * f * t * t / (T * T);  // (3.24)
}

QuarticSamples interpolate_quartic(const Eigen::MatrixXd& knots, double T, double Ts) {
  require_positive("segment_time", T);
  require_positive("sample_time", Ts);
  const double ratio = T / Ts;
  const long per = std::lround(ratio);
  if (per < 1 || std::abs(ratio - static_cast<double>(per)) > 1e-9 * ratio) {
    std::ostringstream s;
    s << "segment_time " << T << " s must be a whole multiple of sample_time " << Ts << " s";
    throw InvalidInput(s.str());
  }
  const Eigen::Index n_knots = knots.rows(), joints = knots.cols();
  if (n_knots < 2) throw InvalidInput("quartic interpolation needs at least two knots");
  const Eigen::Index n_seg = n_knots - 1;
  const Eigen::Index n_samples = n_seg * per + 1;
  QuarticSamples out;
  out.t_s.resize(n_samples);
  out.q.resize(n_samples, joints);
  out.f_max = Eigen::VectorXd::Zero(joints);
  for (Eigen::Index k = 0; k < n_samples; ++k) out.t_s(k) = static_cast<double>(k) * Ts;
  for (Eigen::Index j = 0; j < joints; ++j) {
    for (Eigen::Index i = 0; i < n_seg; ++i) {
      const double v0 = (knots(i + 1, j) - knots(i, j)) / T;  // (3.11) Euler velocity of segment i
      const double v1 = i + 2 < n_knots ? (knots(i + 2, j) - knots(i + 1, j)) / T : 0.0;
      const double f = (v1 - v0) / T;  // (3.20)
      out.f_max(j) = std::max(out.f_max(j), std::abs(f));
      for (long m = 0; m < per; ++m)
        out.q(i * per + m, j) = quartic_position(knots(i, j), v0, f, T, static_cast<double>(m) * Ts);
    }
    out.q(n_samples - 1, j) = knots(n_knots - 1, j);
  }
  return out;
}

}  // namespace servotraj
