#include "servotraj/mintime_samples.hpp"

#include <algorithm>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/locus_window.hpp"

namespace servotraj {

using detail::metres;
using Eigen::Vector2d;

namespace {
constexpr Eigen::Index kSamplesPerThread = 50000;  // the least rows a second writer thread gets

// rows(first, last) over [0, n): a long block (a program's millions of samples: point evaluations
// and fresh pages) is halved over two threads; a short one is not worth a thread's start. Each
// half's results must not depend on the other's (each range starts afresh).
template <class Rows>
void over_rows(Eigen::Index n, const Rows& rows) {
  if (n >= kSamplesPerThread * 2 && std::thread::hardware_concurrency() > 1) {
    const Eigen::Index half = n / 2;
    auto upper = std::async(std::launch::async, rows, half, n);
    rows(0, half);
    upper.get();
  } else {
    rows(0, n);
  }
}
}  // namespace

void check_mintime_travel(const MintimeInput& in, const ConstSampleRows& robot_a, const ConstSampleRows& robot_b) {
  if (!in.per_robot_limits) return;
  for (const auto* r : {&in.robot_a, &in.robot_b}) {
    const ConstSampleRows& p = r == &in.robot_a ? robot_a : robot_b;
    for (int j = 0; j < 2; ++j) {
      const Eigen::Index n = p.rows();
      for (Eigen::Index i = 0; i < n; ++i) {
        const double v = p(i, j);
        if (v >= r->travel_m(j, 0) && v <= r->travel_m(j, 1)) continue;
        throw NoSolution(std::string(r == &in.robot_a ? "robot A" : "robot B") + " leaves its " + (j == 0 ? "x" : "y") +
                         " travel [" + metres(r->travel_m(j, 0)) + ", " + metres(r->travel_m(j, 1)) + "] m at t = " +
                         metres(static_cast<double>(i) * in.sample_time_s) + " s (" + metres(v) + " m)");
      }
    }
  }
}

void write_mintime_samples(const Locus& locus, const MintimeInput& in, const Vector2d& split_a,
                           const Eigen::Ref<const Eigen::VectorXd>& s, SampleRows robot_a, SampleRows robot_b,
                           SampleRows relative) {
  const Eigen::Index n = s.size();
  if (robot_a.rows() != n || robot_b.rows() != n || relative.rows() != n)
    throw InvalidInput("write_mintime_samples: " + std::to_string(n) + " arc lengths need as many rows, got " +
                       std::to_string(robot_a.rows()) + ", " + std::to_string(robot_b.rows()) + " and " +
                       std::to_string(relative.rows()));
  if (in.robots != 1 && in.robots != 2) throw InvalidInput("robots must be 1 or 2, got " + std::to_string(in.robots));
  locus.validate();
  const Vector2d q0 = locus.start();
  // Rows [first, last): each row depends on s[i] alone, so two ranges may be written at once.
  const auto write_rows = [&](Eigen::Index first, Eigen::Index last) {
    // The planner's own position lookup (the same values as locus.position), so that the samples
    // are the very ones plan_mintime writes. One per thread: it remembers the last segment.
    MintimeStats unused;
    const detail::LocusWindow path(locus, unused, 1, 1.0);
    for (Eigen::Index i = first; i < last; ++i) {
      Vector2d pa, pb;
      detail::split_offset(path.at(s[i]) - q0, split_a, in.robots, pa, pb);
      robot_a.row(i) = (in.start_a_m + pa).transpose();
      robot_b.row(i) = (in.start_b_m + pb).transpose();
      relative.row(i) = (q0 + pa - pb).transpose();
    }
  };
  over_rows(n, write_rows);
  check_mintime_travel(in, robot_a, robot_b);
}

void segments_under_way(const Locus& locus, const Eigen::Ref<const Eigen::VectorXd>& s,
                        Eigen::Ref<Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>> segment) {
  const Eigen::Index n = s.size();
  if (segment.size() != n)
    throw InvalidInput("segments_under_way: " + std::to_string(n) + " arc lengths need as many entries, got " +
                       std::to_string(segment.size()));
  const std::size_t count = locus.segment_count();
  if (count == 0) throw InvalidInput("locus has no segments");
  std::vector<double> starts(count);
  for (std::size_t k = 0; k < count; ++k) starts[k] = locus.segment_start(k);
  // The last start at or before x: upper_bound - 1, clipped to [0, count - 1].
  const auto search = [&](double x) {
    const auto it = std::upper_bound(starts.begin(), starts.end(), x);
    return it == starts.begin() ? std::size_t{0} : static_cast<std::size_t>(it - starts.begin()) - 1;
  };
  // Entries [first, last): a range starts with a search, which finds what the pass would have.
  const auto write_range = [&](Eigen::Index first, Eigen::Index last) {
    std::size_t k = 0;
    for (Eigen::Index i = first; i < last; ++i) {
      const double x = s[i];
      if (i == first || x < s[i - 1]) {
        k = search(x);
      } else {
        while (k + 1 < count && starts[k + 1] <= x) ++k;
      }
      segment[i] = static_cast<std::int64_t>(k);
    }
  };
  over_rows(n, write_range);
}

}  // namespace servotraj
