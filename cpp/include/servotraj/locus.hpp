#pragma once
//! \file locus.hpp
//! Planar paths made of straight lines and circular arcs, parameterised by arc length s (m).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace servotraj {

//! The two kinds of path piece.
enum class SegmentKind { Line, Arc };

//! One line or circular arc of a locus, in the locus's own frame (m, rad).
struct Segment {
  SegmentKind kind = SegmentKind::Line;  //!< line or arc
  Eigen::Vector2d start{0, 0};           //!< first point (m)
  Eigen::Vector2d end{0, 0};             //!< last point (m)
  Eigen::Vector2d center{0, 0};          //!< arc centre (m); unused for lines
  double radius_m = 0.0;                 //!< arc radius (m); 0 for lines
  double start_angle_rad = 0.0;          //!< angle of start about center (rad); arcs only
  double sweep_rad = 0.0;                //!< signed swept angle, > 0 counter-clockwise (rad); arcs only
  double length_m = 0.0;                 //!< arc length (m)

  //! Position at arc length u in [0, length_m] from the segment start.
  Eigen::Vector2d position(double u) const;
  //! Unit tangent in the direction of travel at u.
  Eigen::Vector2d tangent(double u) const;
  //! Signed curvature (1/m), > 0 when turning left; 0 for lines.
  double curvature() const;
};

//! A continuous path of segments, parameterised by arc length from its start.
class Locus {
 public:
  //! An empty locus starting at `start`.
  explicit Locus(const Eigen::Vector2d& start = Eigen::Vector2d::Zero());

  //! Appends a straight line from the current end to `to`; a zero-length line is ignored.
  Locus& line_to(const Eigen::Vector2d& to);
  //! Appends an arc about `center` sweeping `sweep_rad` (signed, > 0 counter-clockwise) from the current end.
  Locus& arc(const Eigen::Vector2d& center, double sweep_rad);
  //! Appends an arc from the current end to `to` about `center`; `ccw` picks the direction.
  //! Start and end radii must agree within `radius_tol_m`; to == current end gives a full circle.
  Locus& arc_to(const Eigen::Vector2d& to, const Eigen::Vector2d& center, bool ccw, double radius_tol_m = 1e-6);

  //! Total arc length (m).
  double length() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }
  //! Number of segments.
  std::size_t segment_count() const { return segments_.size(); }
  //! Segment i.
  const Segment& segment(std::size_t i) const { return segments_.at(i); }
  //! All segments in order.
  const std::vector<Segment>& segments() const { return segments_; }
  //! Arc length at which segment i starts (m); segment_start(segment_count()) is length().
  double segment_start(std::size_t i) const;
  //! Index of the segment containing s (s is clamped to [0, length()]).
  std::size_t segment_at(double s) const;
  //! Start point (m).
  Eigen::Vector2d start() const { return start_; }
  //! End point (m).
  Eigen::Vector2d end() const { return segments_.empty() ? start_ : segments_.back().end; }

  //! Position at arc length s (clamped to the path).
  Eigen::Vector2d position(double s) const;
  //! Unit tangent at s (the incoming segment's at a joint).
  Eigen::Vector2d tangent(double s) const;
  //! Signed curvature at s (1/m).
  double curvature(double s) const;
  //! Positions at every arc length in s, one row per entry.
  Eigen::MatrixX2d positions(const Eigen::VectorXd& s) const;

  //! Arc lengths of the interior joints where the tangent jumps by more than `angle_tol_rad`:
  //! points the path must pass at zero speed.
  std::vector<double> corners(double angle_tol_rad = 1e-9) const;
  //! Distance from p to the nearest point of the path (m).
  double distance_to(const Eigen::Vector2d& p) const;
  //! Throws InvalidInput unless the locus has at least one segment and positive length.
  void validate() const;

 private:
  Eigen::Vector2d start_;
  std::vector<Segment> segments_;
  std::vector<double> cumulative_;  // arc length at each segment's end
  void push(const Segment& seg);
};

//! The thesis's S locus (4.3): two arcs of radius r about (r, 3r) and (r, r), lambda from pi/4 to
//! 3pi/2 on the first (counter-clockwise) and from pi/2 to -3pi/4 on the second (clockwise).
Locus make_s_locus(double radius_m = 0.01);

//! A letter V drawn from the top of its left leg: straight legs of `leg_m` after filleting,
//! a corner fillet of `fillet_m` and `angle_rad` between the legs (docs/assumptions.md, Table 4.2).
Locus make_v_locus(double leg_m = 0.05, double fillet_m = 0.005, double angle_rad = 3.14159265358979323846 / 3);

//! A polyline through `points` (m); with fillet_m > 0 each corner becomes a tangent arc of that
//! radius, otherwise corners stay sharp (passed at rest). Repeated and collinear points are merged.
//! Throws InvalidInput for fewer than two distinct points or a fillet that does not fit.
Locus make_polyline(const std::vector<Eigen::Vector2d>& points, double fillet_m = 0.0);

//! A full circle of radius r about center, starting at angle start_angle_rad, counter-clockwise.
Locus make_circle(const Eigen::Vector2d& center, double radius_m, double start_angle_rad = 0.0);

//! A closed rectangle of width x height with corners rounded by corner_radius_m, counter-clockwise
//! from the middle of its bottom edge; its lower-left corner is at the origin.
Locus make_rounded_rectangle(double width_m, double height_m, double corner_radius_m);

}  // namespace servotraj
