#pragma once
//! \file mintime_thesis.hpp
//! The thesis's minimum-time planner on one rest-to-rest piece, steps a-w of 4.3.2 as literally as
//! they can be read: robot A's furthest point along the chord within (4.15), robot B the
//! complement, per-robot fold-back pointers and a degree of fold-back.

#include <Eigen/Core>
#include <vector>

#include "servotraj/locus_window.hpp"
#include "servotraj/mintime.hpp"

namespace servotraj::detail {

//! One sample of the thesis planner.
struct ThesisSample {
  double s;     //!< arc length of the relative motion (m)
  Vector2d q;   //!< relative position on the locus (m)
  Vector2d pa;  //!< robot A's displacement from its start (m)
  Vector2d pb;  //!< robot B's displacement from its start (m)
};

//! The samples from rest at p0 (robots displaced by pa0, pb0) to rest at p1. `h` is the per-robot,
//! per-axis bound on the second difference (m). `furthest` is raised to the furthest arc length
//! planned. Throws NoSolution.
std::vector<ThesisSample> plan_thesis_piece(LocusWindow& path, MintimeStats& stats, const MintimeInput& in, double h,
                                            double p0, double p1, const Vector2d& pa0, const Vector2d& pb0,
                                            double& furthest);

}  // namespace servotraj::detail
