#include "servotraj/mintime.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/locus_window.hpp"
#include "servotraj/mintime_improved.hpp"
#include "servotraj/mintime_thesis.hpp"
#include "servotraj/time_optimal.hpp"

// The driver: validates the input, cuts the locus at its corners into rest-to-rest pieces,
// solves the braking guide once, runs the chosen variant on each piece and assembles the samples.
// The path window is in locus_window.cpp, the variants in mintime_improved.cpp and mintime_thesis.cpp.

namespace servotraj {

using detail::kInf;
using detail::metres;
using Eigen::Vector2d;

namespace {

void validate(const MintimeInput& in) {
  require_positive("amax", in.amax_m_s2);
  require_positive("sample_time", in.sample_time_s);
  if (in.robots != 1 && in.robots != 2) throw InvalidInput("robots must be 1 or 2, got " + std::to_string(in.robots));
  require_finite("contribution_min", in.contribution_min);
  require_finite("contribution_max", in.contribution_max);
  if (!(in.contribution_min >= 0.0 && in.contribution_min <= 0.5))
    throw InvalidInput("contribution_min must be in [0, 0.5], got " + metres(in.contribution_min));
  if (!(in.contribution_max >= 0.5 && in.contribution_max <= 1.0))
    throw InvalidInput("contribution_max must be in [0.5, 1], got " + metres(in.contribution_max));
  require_finite("plan_margin", in.plan_margin);
  if (!(in.plan_margin >= 0.0 && in.plan_margin < 1e-3))
    throw InvalidInput("plan_margin must be in [0, 1e-3), got " + metres(in.plan_margin));
  for (int j = 0; j < 2; ++j) {
    require_finite("start_a", in.start_a_m[j]);
    require_finite("start_b", in.start_b_m[j]);
  }
  require_finite("chord_tolerance", in.chord_tolerance_m);
  if (in.chord_tolerance_m < 0.0) throw InvalidInput("chord_tolerance must be >= 0, got " + metres(in.chord_tolerance_m));
  if (in.step_budget == 0) throw InvalidInput("step_budget must be > 0");
  if (!(in.time_budget_s > 0.0) || !std::isfinite(in.time_budget_s))
    throw InvalidInput("time_budget must be finite and > 0, got " + metres(in.time_budget_s));
}


}  // namespace

std::string to_string(MintimeVariant variant) { return variant == MintimeVariant::Thesis ? "thesis" : "improved"; }

MintimeVariant parse_mintime_variant(const std::string& name) {
  if (name == "improved") return MintimeVariant::Improved;
  if (name == "thesis") return MintimeVariant::Thesis;
  throw InvalidInput("variant must be improved or thesis, got '" + name + "'");
}

MintimeResult plan_mintime(const Locus& locus, const MintimeInput& in) {
  validate(in);
  locus.validate();
  MintimeResult out;
  const double L = locus.length();
  const double T = in.sample_time_s;
  // Per-robot, per-axis bound on the second difference: the sampled (4.13).
  const double h = in.amax_m_s2 * T * T * (1.0 - in.plan_margin);
  const double max_samples = 4.0 * std::sqrt(2.0 * L / (in.amax_m_s2 * T * T)) + 100.0;
  if (max_samples > 2e7)
    throw InvalidInput("sample_time too small for this locus and amax: about " + metres(max_samples) +
                       " samples would be needed");

  // Unfilleted corners split the path into rest-to-rest pieces (zero speed at each corner).
  std::vector<double> cuts{0.0};
  for (double c : locus.corners())
    if (c > cuts.back() && c < L) cuts.push_back(c);
  cuts.push_back(L);
  out.stats.corner_stops = cuts.size() - 2;

  detail::LocusWindow path(locus, out.stats, in.step_budget, in.time_budget_s);
  double furthest = 0.0;
  std::vector<double> s_all;
  std::vector<Vector2d> pa_all, pb_all;
  const Vector2d q0 = locus.start();
  // The braking-curve guide: the time-optimal profile for the relative motion's box, a backward
  // pass computed once, so that the step-back does not have to rediscover it sample by sample.
  TimeOptimalProfile guide;
  const bool use_guide = in.variant == MintimeVariant::Improved && in.braking_guide;
  // The chord tolerance is a speed limit on every arc, which the guide must know too.
  const double chord_tol = use_guide ? in.chord_tolerance_m : 0.0;
  if (use_guide) {
    const double box_acc = (in.robots == 2 ? 2.0 : 1.0) * in.amax_m_s2;
    std::vector<double> chord_speed;
    if (chord_tol > 0.0) {
      for (std::size_t k = 0; k < locus.segment_count(); ++k) {
        const Segment& seg = locus.segment(k);
        chord_speed.push_back(seg.kind == SegmentKind::Arc ? detail::arc_step_for_chord(seg.radius_m, chord_tol) / T : kInf);
      }
    }
    guide = solve_time_optimal(locus, box_acc, L / 2000.0, chord_speed);
    // The guide must resolve the samples, not only the path: a plan of more samples than grid
    // points (the S chained 16 times: 4400 samples, 125 grid points per S, 1.7x the fold-backs)
    // gets one grid point per sample, up to L / 50000.
    const double samples = guide.duration_s / T;
    if (samples > 2000.0) guide = solve_time_optimal(locus, box_acc, L / std::min(samples, 50000.0), chord_speed);
  }
  try {
    Vector2d pa = Vector2d::Zero(), pb = Vector2d::Zero();
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      if (in.variant == MintimeVariant::Improved) {
        const double box = in.robots == 2 ? 2.0 * h : h;
        const auto piece = detail::plan_improved_piece(path, out.stats, box, cuts[k], cuts[k + 1], furthest,
                                                       use_guide ? &guide : nullptr, T, use_guide && in.speed_cap,
                                                       chord_tol);
        for (double s : piece) {
          // Split 50/50 along the chord: each robot's second difference is half the relative one.
          const Vector2d dq = path.at(s) - q0;
          s_all.push_back(s);
          pa_all.push_back(in.robots == 2 ? Vector2d(0.5 * dq) : dq);
          pb_all.push_back(in.robots == 2 ? Vector2d(-0.5 * dq) : Vector2d::Zero());
        }
      } else {
        const auto piece = detail::plan_thesis_piece(path, out.stats, in, h, cuts[k], cuts[k + 1], pa, pb, furthest);
        for (const detail::ThesisSample& smp : piece) {
          s_all.push_back(smp.s);
          pa_all.push_back(smp.pa);
          pb_all.push_back(smp.pb);
        }
        pa = pa_all.back();
        pb = pb_all.back();
      }
    }
  } catch (const detail::BudgetExhausted&) {
    throw NoSolution("step budget of " + std::to_string(in.step_budget) + " path evaluations exhausted after " +
                     std::to_string(out.stats.fold_backs) + " fold-backs; got to s = " + metres(furthest) +
                     " m of " + metres(L) + " m (" + metres(100.0 * furthest / L) + "%)");
  } catch (const detail::TimeBudgetExhausted&) {
    throw NoSolution("time budget of " + metres(in.time_budget_s) + " s ran out after " +
                     std::to_string(out.stats.steps) + " path evaluations and " + std::to_string(out.stats.fold_backs) +
                     " fold-backs; got to s = " + metres(furthest) + " m of " + metres(L) + " m (" +
                     metres(100.0 * furthest / L) + "%)");
  }

  const auto n = static_cast<Eigen::Index>(s_all.size());
  out.path_length_m = L;
  out.duration_s = static_cast<double>(n - 1) * T;
  out.t_s.resize(n);
  out.s_m.resize(n);
  out.robot_a_m.resize(n, 2);
  out.robot_b_m.resize(n, 2);
  out.relative_m.resize(n, 2);
  out.contribution_a.resize(std::max<Eigen::Index>(n - 1, 0));
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.t_s[i] = static_cast<double>(i) * T;
    out.s_m[i] = s_all[k];
    out.robot_a_m.row(i) = (in.start_a_m + pa_all[k]).transpose();
    out.robot_b_m.row(i) = (in.start_b_m + pb_all[k]).transpose();
    out.relative_m.row(i) = (q0 + pa_all[k] - pb_all[k]).transpose();
    if (i > 0) {
      const double da = (pa_all[k] - pa_all[k - 1]).norm();
      const double d = ((pa_all[k] - pb_all[k]) - (pa_all[k - 1] - pb_all[k - 1])).norm();
      // A step within rounding of zero (a hold whose arc length moved by an ulp) has no share to
      // speak of: da / d would be the ratio of two rounding errors. Below 1e-9 of the positions'
      // size the share's rounding exceeds 1e-6, so such steps are held (NaN) like exact holds.
      const double scale = pa_all[k].norm() + pb_all[k].norm() + pa_all[k - 1].norm() + pb_all[k - 1].norm();
      out.contribution_a[i - 1] = d > 1e-9 * scale ? da / d : std::numeric_limits<double>::quiet_NaN();  // (4.15)
    }
  }
  return out;
}

}  // namespace servotraj
