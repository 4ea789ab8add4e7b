#pragma once
//! \file locus_columns.hpp
//! A locus to and from columns: what a caller that builds or walks a long contour needs (program
//! planning: its moves appended, the source line of each segment, which are blend pieces, the
//! blend arcs) without one Python call or object per segment.

#include <Eigen/Core>

#include "servotraj/locus.hpp"

namespace servotraj {

using MoveEnds = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

//! Appends one move a row, in order: kinds[i] 0 a line_to(ends[i]), 1 a clockwise and 2 a
//! counter-clockwise arc_to(ends[i], centers[i], radius_tol_m[i]), each tagged tags[i]. An
//! InvalidInput of a move is thrown again as "line <tag>: <what>", the moves before it appended.
void append_moves(Locus& locus, const MoveEnds& ends, const Eigen::VectorXi& kinds, const MoveEnds& centers,
                  const Eigen::VectorXd& radius_tol_m, const Eigen::VectorXi& tags);

//! Each segment's tag (the caller's id, e.g. the G-code source line; -1 for none), in order.
Eigen::VectorXi segment_tags(const Locus& locus);

//! Each segment's blend flag (inserted by blend_corners or smooth_curvature), in order.
Eigen::Matrix<bool, Eigen::Dynamic, 1> segment_blends(const Locus& locus);

//! One row per blend arc (a blend piece that is a circular arc), in order: its segment index,
//! centre x, centre y, radius, start angle, signed sweep (m, rad).
using BlendArcRows = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;
BlendArcRows locus_blend_arcs(const Locus& locus);

}  // namespace servotraj
