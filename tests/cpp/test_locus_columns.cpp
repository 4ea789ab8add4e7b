#include <doctest/doctest.h>

#include <string>

#include "servotraj/blend.hpp"
#include "servotraj/errors.hpp"
#include "servotraj/locus_columns.hpp"

using namespace servotraj;
using Eigen::Vector2d;

TEST_CASE("segment columns hold each segment's tag and blend flag, in order") {
  Locus l({0, 0});
  l.line_to({1, 0}, 10).line_to({1, 1}, 11).arc_to({0, 1}, {0.5, 1}, true, 1e-9, 12);
  const Locus b = blend_corners(l, 0.01);
  const auto& segs = b.segments();
  const Eigen::VectorXi tags = segment_tags(b);
  const auto blends = segment_blends(b);
  REQUIRE(tags.size() == static_cast<Eigen::Index>(segs.size()));
  REQUIRE(blends.size() == static_cast<Eigen::Index>(segs.size()));
  int arcs = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    CHECK(tags[static_cast<Eigen::Index>(i)] == segs[i].tag);
    CHECK(blends[static_cast<Eigen::Index>(i)] == segs[i].blend);
    arcs += (segs[i].blend && segs[i].kind == SegmentKind::Arc) ? 1 : 0;
  }
  CHECK(arcs >= 1);  // the corner at (1, 0) is blended

  const BlendArcRows rows = locus_blend_arcs(b);
  REQUIRE(rows.rows() == arcs);
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    const Segment& s = segs[static_cast<std::size_t>(rows(r, 0))];
    CHECK(s.blend);
    CHECK(s.kind == SegmentKind::Arc);
    CHECK(rows(r, 1) == s.center.x());
    CHECK(rows(r, 2) == s.center.y());
    CHECK(rows(r, 3) == s.radius_m);
    CHECK(rows(r, 4) == s.start_angle_rad);
    CHECK(rows(r, 5) == s.sweep_rad);
  }
  // The programmed arc is no blend arc.
  CHECK(locus_blend_arcs(l).rows() == 0);
}

TEST_CASE("an empty locus has empty columns") {
  const Locus l({0, 0});
  CHECK(segment_tags(l).size() == 0);
  CHECK(segment_blends(l).size() == 0);
  CHECK(locus_blend_arcs(l).rows() == 0);
}

TEST_CASE("append_moves builds the locus that line_to and arc_to build one by one") {
  Locus one({0, 0});
  one.line_to({1, 0}, 3)
      .arc_to({2, 1}, {1, 1}, true, 1e-9, 4)
      .arc_to({3, 0}, {3, 1}, false, 1e-9, 5)
      .line_to({3, 0}, 6);
  MoveEnds ends(4, 2), centers(4, 2);
  ends << 1, 0, 2, 1, 3, 0, 3, 0;
  centers << 0, 0, 1, 1, 3, 1, 0, 0;
  Eigen::VectorXi kinds(4), tags(4);
  kinds << 0, 2, 1, 0;
  tags << 3, 4, 5, 6;
  const Eigen::VectorXd tol = Eigen::VectorXd::Constant(4, 1e-9);
  Locus bulk({0, 0});
  append_moves(bulk, ends, kinds, centers, tol, tags);
  REQUIRE(bulk.segment_count() == one.segment_count());
  for (std::size_t i = 0; i < one.segments().size(); ++i) {
    const Segment& a = one.segments()[i];
    const Segment& b = bulk.segments()[i];
    CHECK(a.kind == b.kind);
    CHECK(a.end == b.end);
    CHECK(a.center == b.center);
    CHECK(a.sweep_rad == b.sweep_rad);
    CHECK(a.tag == b.tag);
  }
}

TEST_CASE("append_moves names the tag of a refused move") {
  Locus l({0, 0});
  MoveEnds ends(2, 2), centers(2, 2);
  ends << 1, 0, 2, 0;
  centers << 0, 0, 1, 3;  // start radius 3, end radius 3.16
  Eigen::VectorXi kinds(2), tags(2);
  kinds << 0, 2;
  tags << 7, 8;
  const Eigen::VectorXd tol = Eigen::VectorXd::Constant(2, 1e-9);
  bool thrown = false;
  try {
    append_moves(l, ends, kinds, centers, tol, tags);
  } catch (const InvalidInput& e) {
    thrown = true;
    CHECK(std::string(e.what()).rfind("line 8: ", 0) == 0);
  }
  CHECK(thrown);
  CHECK(l.segment_count() == 1);  // the line before it
}
