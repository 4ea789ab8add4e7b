#include "servotraj/locus_columns.hpp"

#include <cstddef>
#include <string>

#include "servotraj/errors.hpp"

namespace servotraj {

void append_moves(Locus& locus, const MoveEnds& ends, const Eigen::VectorXi& kinds, const MoveEnds& centers,
                  const Eigen::VectorXd& radius_tol_m, const Eigen::VectorXi& tags) {
  const Eigen::Index n = ends.rows();
  if (kinds.size() != n || centers.rows() != n || radius_tol_m.size() != n || tags.size() != n)
    throw InvalidInput("append_moves: ends, kinds, centers, radius_tol_m and tags must have one row per move");
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d to = ends.row(i).transpose();
    try {
      if (kinds[i] == 0) {
        locus.line_to(to, tags[i]);
      } else if (kinds[i] == 1 || kinds[i] == 2) {
        locus.arc_to(to, centers.row(i).transpose(), kinds[i] == 2, radius_tol_m[i], tags[i]);
      } else {
        throw InvalidInput("move kind " + std::to_string(kinds[i]) + " is none of 0 (line), 1 (cw arc), 2 (ccw arc)");
      }
    } catch (const InvalidInput& e) {
      throw InvalidInput("line " + std::to_string(tags[i]) + ": " + e.what());
    }
  }
}

Eigen::VectorXi segment_tags(const Locus& locus) {
  const auto& segs = locus.segments();
  Eigen::VectorXi out(static_cast<Eigen::Index>(segs.size()));
  for (std::size_t i = 0; i < segs.size(); ++i) out[static_cast<Eigen::Index>(i)] = segs[i].tag;
  return out;
}

Eigen::Matrix<bool, Eigen::Dynamic, 1> segment_blends(const Locus& locus) {
  const auto& segs = locus.segments();
  Eigen::Matrix<bool, Eigen::Dynamic, 1> out(static_cast<Eigen::Index>(segs.size()));
  for (std::size_t i = 0; i < segs.size(); ++i) out[static_cast<Eigen::Index>(i)] = segs[i].blend;
  return out;
}

BlendArcRows locus_blend_arcs(const Locus& locus) {
  const auto& segs = locus.segments();
  Eigen::Index n = 0;
  for (const auto& s : segs) n += (s.blend && s.kind == SegmentKind::Arc) ? 1 : 0;
  BlendArcRows out(n, 6);
  Eigen::Index row = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& s = segs[i];
    if (!s.blend || s.kind != SegmentKind::Arc) continue;
    out.row(row++) << static_cast<double>(i), s.center.x(), s.center.y(), s.radius_m, s.start_angle_rad, s.sweep_rad;
  }
  return out;
}

}  // namespace servotraj
