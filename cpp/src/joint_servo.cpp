#include "servotraj/joint_servo.hpp"

#include <algorithm>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"

namespace servotraj {

void JointServoParams::validate() const {
  require_positive("kp", kp_per_s);
  require_positive("kv", kv_per_s);
  require_positive("joint acceleration limit of the servo", accel_limit_rad_s2);
}

Eigen::MatrixXd simulate_joint_servo(const Eigen::MatrixXd& reference, double Ts, const JointServoParams& p,
                                     int substeps) {
  p.validate();
  require_positive("sample_time", Ts);
  if (substeps < 1) throw InvalidInput("servo simulation needs at least one substep");
  const Eigen::Index n = reference.rows(), joints = reference.cols();
  Eigen::MatrixXd out(n, joints);
  if (n == 0) return out;
  const double h = Ts / substeps;
  for (Eigen::Index j = 0; j < joints; ++j) {
    double q = reference(0, j), w = 0.0;
    out(0, j) = q;
    for (Eigen::Index k = 1; k < n; ++k) {
      check_interrupt();  // Ctrl-C (interrupt.hpp)
      const double r0 = reference(k - 1, j), dr = reference(k, j) - r0;
      // (3.9) as q'' = Kv (Kp (r - q) - q'); the clamp models the torque limit of the amplifier.
      // The reference is interpolated linearly between samples so the hold adds no lag of its own.
      auto acc = [&](double tau, double qq, double ww) {
        const double r = r0 + dr * tau / Ts;
        return std::clamp(p.kv_per_s * (p.kp_per_s * (r - qq) - ww), -p.accel_limit_rad_s2, p.accel_limit_rad_s2);
      };
      for (int s = 0; s < substeps; ++s) {
        const double t0 = s * h;
        const double k1q = w, k1w = acc(t0, q, w);
        const double k2q = w + 0.5 * h * k1w, k2w = acc(t0 + 0.5 * h, q + 0.5 * h * k1q, w + 0.5 * h * k1w);
        const double k3q = w + 0.5 * h * k2w, k3w = acc(t0 + 0.5 * h, q + 0.5 * h * k2q, w + 0.5 * h * k2w);
        const double k4q = w + h * k3w, k4w = acc(t0 + h, q + h * k3q, w + h * k3w);
        q += h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
        w += h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w);
      }
      out(k, j) = q;
    }
  }
  return out;
}

}  // namespace servotraj
