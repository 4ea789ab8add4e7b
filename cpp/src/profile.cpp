#include "servotraj/profile.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "servotraj/errors.hpp"

namespace servotraj {

namespace {

ProfileState eval_segment(const ProfileSegment& s, double tau) {
  const double j = s.jerk_rad_s3;
  return {s.p0_rad + tau * (s.v0_rad_s + tau * (s.a0_rad_s2 / 2.0 + tau * j / 6.0)),
          s.v0_rad_s + tau * (s.a0_rad_s2 + tau * j / 2.0), s.a0_rad_s2 + tau * j};
}

// Appends a constant-jerk piece continuing from the end of the previous one; zero lengths are skipped
// so that every segment has a positive duration.
void append(Profile& p, double duration_s, double jerk) {
  if (!(duration_s > 0.0)) return;
  ProfileSegment s;
  if (p.segments.empty()) {
    s.p0_rad = p.start_rad;  // from rest
  } else {
    const ProfileSegment& prev = p.segments.back();
    const ProfileState end = eval_segment(prev, prev.duration_s);
    s.t0_s = prev.t0_s + prev.duration_s;
    s.p0_rad = end.position_rad;
    s.v0_rad_s = end.velocity_rad_s;
    s.a0_rad_s2 = end.acceleration_rad_s2;
  }
  s.duration_s = duration_s;
  s.jerk_rad_s3 = jerk;
  p.segments.push_back(s);
}

void check_move(double start_rad, double distance_rad) {
  require_finite("start", start_rad);
  require_finite("distance", distance_rad);
}

// Phase times of the trapezoid for a non-negative distance: acceleration time and cruise time.
void trapezoid_phases(double d, double vmax, double amax, double& ta, double& tc, double& vpeak) {
  if (d <= vmax * vmax / amax) {  // triangle: vmax is never reached
    ta = std::sqrt(d / amax);
    tc = 0.0;
    vpeak = amax * ta;
  } else {
    ta = vmax / amax;
    tc = d / vmax - vmax / amax;
    vpeak = vmax;
  }
}

// Phase times of the S-curve for a non-negative distance: jerk time tj, constant-acceleration time ta
// (per half of the acceleration phase pair), cruise time tv.
void scurve_phases(double d, double vmax, double amax, double jmax, double& tj, double& ta, double& tv, double& vpeak) {
  // Velocity reached while using the acceleration bound only if vmax >= amax^2/jmax.
  auto accel_phase = [&](double v, double& tj_, double& ta_) {
    if (v * jmax >= amax * amax) {
      tj_ = amax / jmax;
      ta_ = v / amax - tj_;
    } else {
      tj_ = std::sqrt(v / jmax);
      ta_ = 0.0;
    }
  };
  accel_phase(vmax, tj, ta);
  const double d_full = vmax * (2.0 * tj + ta);  // accelerate to vmax and back to rest
  if (d >= d_full) {
    vpeak = vmax;
    tv = (d - d_full) / vmax;
    return;
  }
  tv = 0.0;
  // Peak velocity vp < vmax: distance vp (vp/amax + amax/jmax) if amax is reached, else 2 vp^1.5/sqrt(jmax).
  const double d_amax = 2.0 * amax * amax * amax / (jmax * jmax);
  if (d >= d_amax) {
    const double b = amax / jmax;
    vpeak = 0.5 * amax * (-b + std::sqrt(b * b + 4.0 * d / amax));
  } else {
    vpeak = std::cbrt(d * d * jmax / 4.0);
  }
  vpeak = std::min(vpeak, vmax);
  accel_phase(vpeak, tj, ta);
}

}  // namespace

ProfileState Profile::evaluate(double t_s) const {
  if (segments.empty() || t_s <= 0.0) return {t_s <= 0.0 ? start_rad : start_rad + distance_rad, 0.0, 0.0};
  if (t_s >= duration_s) return {start_rad + distance_rad, 0.0, 0.0};
  // Binary search for the last segment starting at or before t.
  auto it = std::upper_bound(segments.begin(), segments.end(), t_s,
                             [](double t, const ProfileSegment& s) { return t < s.t0_s; });
  const ProfileSegment& s = *(it == segments.begin() ? it : it - 1);
  return eval_segment(s, t_s - s.t0_s);
}

std::vector<double> Profile::positions(const std::vector<double>& t_s) const {
  std::vector<double> out(t_s.size());
  for (size_t i = 0; i < t_s.size(); ++i) out[i] = evaluate(t_s[i]).position_rad;
  return out;
}

std::vector<double> Profile::switch_times() const {
  std::vector<double> out;
  for (const auto& s : segments) out.push_back(s.t0_s);
  if (!segments.empty()) out.push_back(duration_s);
  return out;
}

double trapezoid_duration(double distance_rad, double vmax_rad_s, double amax_rad_s2) {
  require_finite("distance", distance_rad);
  require_positive("vmax", vmax_rad_s);
  require_positive("amax", amax_rad_s2);
  double ta, tc, vp;
  trapezoid_phases(std::fabs(distance_rad), vmax_rad_s, amax_rad_s2, ta, tc, vp);
  return 2.0 * ta + tc;
}

double scurve_duration(double distance_rad, double vmax_rad_s, double amax_rad_s2, double jmax_rad_s3) {
  require_finite("distance", distance_rad);
  require_positive("vmax", vmax_rad_s);
  require_positive("amax", amax_rad_s2);
  require_positive("jerk", jmax_rad_s3);
  double tj, ta, tv, vp;
  const double d = std::fabs(distance_rad);
  if (d == 0.0) return 0.0;
  scurve_phases(d, vmax_rad_s, amax_rad_s2, jmax_rad_s3, tj, ta, tv, vp);
  return 4.0 * tj + 2.0 * ta + tv;
}

std::vector<double> trapezoid_durations(const std::vector<double>& distance_rad, const std::vector<double>& vmax_rad_s,
                                        const std::vector<double>& amax_rad_s2) {
  const size_t n = distance_rad.size();
  auto check_len = [n](const char* name, size_t len) {
    if (len != n && len != 1) {
      std::ostringstream s;
      s << name << " has " << len << " elements, expected 1 or " << n;
      throw InvalidInput(s.str());
    }
  };
  check_len("vmax", vmax_rad_s.size());
  check_len("amax", amax_rad_s2.size());
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i)
    out[i] = trapezoid_duration(distance_rad[i], vmax_rad_s[vmax_rad_s.size() == 1 ? 0 : i],
                                amax_rad_s2[amax_rad_s2.size() == 1 ? 0 : i]);
  return out;
}

Profile plan_trapezoid(double start_rad, double distance_rad, double vmax_rad_s, double amax_rad_s2) {
  check_move(start_rad, distance_rad);
  require_positive("vmax", vmax_rad_s);
  require_positive("amax", amax_rad_s2);
  Profile p;
  p.start_rad = start_rad;
  p.distance_rad = distance_rad;
  p.vmax_rad_s = vmax_rad_s;
  p.amax_rad_s2 = amax_rad_s2;
  if (distance_rad == 0.0) return p;  // a valid, empty move
  const double sign = distance_rad > 0.0 ? 1.0 : -1.0;
  double ta, tc, vp;
  trapezoid_phases(std::fabs(distance_rad), vmax_rad_s, amax_rad_s2, ta, tc, vp);
  // (2.3)-(2.4): +amax up to the peak velocity, cruise at vmax, then -amax; zero jerk throughout.
  const double a = sign * amax_rad_s2;
  const double v = sign * vp;
  const double p_accel = start_rad + 0.5 * a * ta * ta;
  p.segments.push_back({0.0, ta, start_rad, 0.0, a, 0.0});
  if (tc > 0.0) p.segments.push_back({ta, tc, p_accel, v, 0.0, 0.0});
  p.segments.push_back({ta + tc, ta, p_accel + v * tc, v, -a, 0.0});
  p.duration_s = 2.0 * ta + tc;
  p.peak_velocity_rad_s = vp;
  return p;
}

Profile plan_scurve(double start_rad, double distance_rad, double vmax_rad_s, double amax_rad_s2, double jmax_rad_s3) {
  check_move(start_rad, distance_rad);
  require_positive("vmax", vmax_rad_s);
  require_positive("amax", amax_rad_s2);
  require_positive("jerk", jmax_rad_s3);
  Profile p;
  p.start_rad = start_rad;
  p.distance_rad = distance_rad;
  p.vmax_rad_s = vmax_rad_s;
  p.amax_rad_s2 = amax_rad_s2;
  p.jmax_rad_s3 = jmax_rad_s3;
  if (distance_rad == 0.0) return p;
  const double sign = distance_rad > 0.0 ? 1.0 : -1.0;
  double tj, ta, tv, vp;
  scurve_phases(std::fabs(distance_rad), vmax_rad_s, amax_rad_s2, jmax_rad_s3, tj, ta, tv, vp);
  const double j = sign * jmax_rad_s3;
  append(p, tj, j);
  append(p, ta, 0.0);
  append(p, tj, -j);
  append(p, tv, 0.0);
  append(p, tj, -j);
  append(p, ta, 0.0);
  append(p, tj, j);
  p.duration_s = 4.0 * tj + 2.0 * ta + tv;
  p.peak_velocity_rad_s = vp;
  return p;
}

long sample_count(const Profile& profile, double sample_time_s, long extra_samples) {
  require_positive("sample_time", sample_time_s);
  if (extra_samples < 0) throw InvalidInput("extra_samples must be >= 0");
  const double n = std::ceil(profile.duration_s / sample_time_s);
  if (n + static_cast<double>(extra_samples) > 1e9) {
    std::ostringstream s;
    s << "sample_time " << sample_time_s << " s gives more than 1e9 samples for a " << profile.duration_s << " s move";
    throw InvalidInput(s.str());
  }
  return static_cast<long>(n) + 1 + extra_samples;
}

std::vector<double> sample_profile(const Profile& profile, double sample_time_s, long extra_samples) {
  const long n = sample_count(profile, sample_time_s, extra_samples);
  std::vector<double> r(static_cast<size_t>(n));
  for (long i = 0; i < n; ++i)
    r[static_cast<size_t>(i)] = profile.evaluate(static_cast<double>(i) * sample_time_s).position_rad;  // (2.5)
  return r;
}

}  // namespace servotraj
