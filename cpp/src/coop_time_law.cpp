#include "servotraj/coop_time_law.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "servotraj/errors.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/profile.hpp"

namespace servotraj {

double trapezoid_distance(double d, double vmax, double amax, double t) {
  const double total = trapezoid_duration(d, vmax, amax);
  if (t <= 0.0) return 0.0;
  if (t >= total) return d;
  // A piece too short to reach vmax peaks at sqrt(d amax): the triangle of (3.5, 3.6).
  const double v_peak = std::min(vmax, std::sqrt(d * amax));
  const double t_acc = v_peak / amax;
  if (t <= t_acc) return 0.5 * amax * t * t;                                         // (3.6): s'' = amax
  if (t <= total - t_acc) return 0.5 * amax * t_acc * t_acc + v_peak * (t - t_acc);  // (3.5): s' = vmax
  const double r = total - t;
  return d - 0.5 * amax * r * r;  // (3.6): s'' = -amax
}

void CoopTimeLaw::validate() const {
  require_positive("locus length", length_m);
  require_positive("vmax", vmax_m_s);
  require_positive("amax", amax_m_s2);
  double prev = 0.0;
  for (double s : stops_m) {
    if (!(s > prev && s < length_m)) throw InvalidInput("time law: stops must be ascending and inside the path");
    prev = s;
  }
}

double CoopTimeLaw::duration_s() const {
  double total = 0.0, prev = 0.0;
  for (double s : stops_m) {
    total += trapezoid_duration(s - prev, vmax_m_s, amax_m_s2);
    prev = s;
  }
  return total + trapezoid_duration(length_m - prev, vmax_m_s, amax_m_s2);
}

double CoopTimeLaw::s_at(double t) const {
  if (t <= 0.0) return 0.0;
  double prev = 0.0;
  for (std::size_t i = 0; i <= stops_m.size(); ++i) {
    const double end = i < stops_m.size() ? stops_m[i] : length_m;
    const double d = end - prev, dur = trapezoid_duration(d, vmax_m_s, amax_m_s2);
    if (t < dur || i == stops_m.size()) return prev + trapezoid_distance(d, vmax_m_s, amax_m_s2, t);
    t -= dur;
    prev = end;
  }
  return length_m;
}

std::vector<Eigen::Vector2d> cooperative_knots(const Locus& locus, const CoopTimeLaw& law_in, double T) {
  require_positive("segment_time", T);
  CoopTimeLaw law = law_in;
  law.stops_m = locus.corners();
  law.validate();
  const double total = law.duration_s();
  const double segments = total / T;
  // Refuse before casting: a tiny vmax gives a count beyond long (or inf), and memory grows with it.
  if (!(segments <= kMaxCoopSegments)) {
    std::ostringstream m;
    m << "[cooperative] the trajectory lasts " << total << " s: " << segments << " segments of segment_time " << T
      << " s, more than " << kMaxCoopSegments << " (raise vmax, amax or segment_time)";
    throw InvalidInput(m.str());
  }
  // A trajectory shorter than one segment still has its end knot (ceil(x - 1e-9) is 0 for tiny x).
  const long n = std::max(total > 0.0 ? 1L : 0L, static_cast<long>(std::ceil(segments - 1e-9)));
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<std::size_t>(n) + 1);
  for (long i = 0; i <= n; ++i) out.push_back(locus.position(law.s_at(static_cast<double>(i) * T)));
  return out;
}

}  // namespace servotraj
