#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "servotraj/blend.hpp"
#include "servotraj/g2_blend.hpp"
#include "servotraj/locus.hpp"
#include "servotraj/locus_columns.hpp"

namespace py = pybind11;

namespace servotraj::bindings {

void bind_locus(py::module_& m) {
  py::enum_<SegmentKind>(m, "SegmentKind", "Kind of a locus segment")
      .value("Line", SegmentKind::Line, "a straight line")
      .value("Arc", SegmentKind::Arc, "a circular arc")
      .value("Clothoid", SegmentKind::Clothoid, "an Euler spiral: curvature linear in arc length");

  py::class_<Segment>(m, "Segment", "One line, circular arc or clothoid of a locus (m, rad)")
      .def_readonly("kind", &Segment::kind, "line, arc or clothoid")
      .def_readonly("start", &Segment::start, "first point (m)")
      .def_readonly("end", &Segment::end, "last point (m)")
      .def_readonly("center", &Segment::center, "arc centre (m); unused for lines")
      .def_readonly("radius_m", &Segment::radius_m, "arc radius (m); 0 for lines")
      .def_readonly("start_angle_rad", &Segment::start_angle_rad, "angle of start about the centre (rad)")
      .def_readonly("sweep_rad", &Segment::sweep_rad, "signed swept angle, > 0 counter-clockwise (rad)")
      .def_readonly("length_m", &Segment::length_m, "arc length (m)")
      .def_readonly("tag", &Segment::tag, "the caller's id (e.g. the G-code source line); -1 for none")
      .def_readonly("blend", &Segment::blend, "True for a piece inserted by blend_corners or smooth_curvature")
      .def_readonly("heading_rad", &Segment::heading_rad, "tangent direction at the start (rad); clothoids only")
      .def_readonly("curvature_start_per_m", &Segment::curvature_start_per_m,
                    "signed curvature at the start (1/m); clothoids only")
      .def_readonly("curvature_rate_per_m2", &Segment::curvature_rate_per_m2, "dkappa/du (1/m^2); clothoids only")
      .def("position", &Segment::position, py::arg("u"), "Position at arc length u from the segment start")
      .def("tangent", &Segment::tangent, py::arg("u"), "Unit tangent at arc length u")
      .def("curvature", &Segment::curvature, "Signed curvature (1/m), > 0 turning left; a clothoid's at its start")
      .def("curvature_at", &Segment::curvature_at, py::arg("u"), "Signed curvature (1/m) at arc length u")
      .def("curvature_rate", &Segment::curvature_rate, "dkappa/du (1/m^2); 0 for lines and arcs")
      .def("distance_to", &segment_distance, py::arg("p"),
           "Distance from p to this segment (m): closed form for lines and arcs, numeric (~1e-12 m) for clothoids")
      .def("__repr__", [](const Segment& s) {
        const char* kind = s.kind == SegmentKind::Line ? "line" : s.kind == SegmentKind::Arc ? "arc" : "clothoid";
        return std::string("<Segment ") + kind + " length_m=" + std::to_string(s.length_m) + ">";
      });

  py::class_<Locus>(m, "Locus", "A continuous planar path of lines and arcs, parameterised by arc length s (m)")
      .def(py::init<const Eigen::Vector2d&>(), py::arg("start") = Eigen::Vector2d::Zero(),
           "An empty locus starting at `start` (m)")
      .def("line_to", &Locus::line_to, py::arg("to"), py::kw_only(), py::arg("tag") = -1,
           py::return_value_policy::reference_internal,
           "Append a line from the current end to `to`; a move below 1 um joins its neighbour")
      .def("arc", &Locus::arc, py::arg("center"), py::arg("sweep_rad"), py::kw_only(), py::arg("tag") = -1,
           py::return_value_policy::reference_internal,
           "Append an arc about `center` sweeping `sweep_rad` (> 0 counter-clockwise)")
      .def("arc_to", &Locus::arc_to, py::arg("to"), py::arg("center"), py::arg("ccw"), py::arg("radius_tol_m") = 1e-6,
           py::kw_only(), py::arg("tag") = -1, py::return_value_policy::reference_internal,
           "Append an arc to `to` about `center`; start and end radii must agree within radius_tol_m (the "
           "centre then moves so the arc ends exactly at `to`); to == current end gives a full circle")
      .def_property_readonly("length", &Locus::length, "total arc length (m)")
      .def_property_readonly("segment_count", &Locus::segment_count, "number of segments")
      .def_property_readonly("segments", &Locus::segments, "all segments in order")
      .def("segment_start", &Locus::segment_start, py::arg("i"), "Arc length at which segment i starts (m)")
      .def("segment_at", &Locus::segment_at, py::arg("s"), "Index of the segment containing s")
      .def_property_readonly("start", &Locus::start, "start point (m)")
      .def_property_readonly("end", &Locus::end, "end point (m)")
      .def("position", &Locus::position, py::arg("s"), "Position at arc length s (clamped)")
      .def("tangent", &Locus::tangent, py::arg("s"), "Unit tangent at arc length s")
      .def("curvature", &Locus::curvature, py::arg("s"), "Signed curvature at s (1/m)")
      .def("curvature_rate", &Locus::curvature_rate, py::arg("s"), "dkappa/ds at s (1/m^2), non-zero on clothoids")
      .def("curvature_jumps", &Locus::curvature_jumps, py::arg("tol_per_m") = 1e-9,
           "Arc lengths of interior joints where the curvature jumps by more than tol_per_m (corners included)")
      .def("append_segment", &Locus::append_segment, py::arg("segment"), py::return_value_policy::reference_internal,
           "Append a segment exactly as given; it must start at the locus end")
      .def("positions", &Locus::positions, py::arg("s"), "Positions at every arc length in s, shape (n, 2)")
      .def("corners", &Locus::corners, py::arg("angle_tol_rad") = 1e-9,
           "Arc lengths of interior joints where the tangent jumps: points passed at zero speed")
      .def("distance_to", &Locus::distance_to, py::arg("p"),
           "Distance from p to the nearest point of the path (m), exact")
      .def("distances_to", &Locus::distances_to, py::arg("points"), py::arg("s_hint"), py::arg("window_m"),
           "Distance of each point (n, 2) to the segments overlapping [s_hint - window_m, s_hint + window_m]: "
           "never below distance_to, equal to it when the nearest point is in the window; "
           "O(points + segments) for hints in path order")
      .def("validate", &Locus::validate, "Raise InputError unless the locus has positive length")
      .def("__repr__", [](const Locus& l) {
        return "<Locus " + std::to_string(l.segment_count()) + " segments, length " + std::to_string(l.length()) +
               " m>";
      });

  m.def("append_moves", &append_moves, py::arg("locus"), py::arg("ends"), py::arg("kinds"), py::arg("centers"),
        py::arg("radius_tol_m"), py::arg("tags"),
        "Append one move a row (ends (n, 2); kinds 0 line, 1 clockwise arc, 2 counter-clockwise arc about "
        "centers (n, 2) within radius_tol_m; tags): as line_to / arc_to one by one; a refused move raises "
        "InputError 'line <tag>: ...'");
  m.def("segment_tags", &segment_tags, py::arg("locus"),
        "Each segment's tag (e.g. its G-code source line; -1 for none), as one int array");
  m.def("segment_blends", &segment_blends, py::arg("locus"),
        "Each segment's blend flag (inserted by blend_corners or smooth_curvature), as one bool array");
  m.def("locus_blend_arcs", &locus_blend_arcs, py::arg("locus"),
        "The blend arcs (blend pieces that are circular arcs), one row each: segment index, centre x, "
        "centre y, radius, start angle, signed sweep (m, rad); shape (n, 6)");

  py::class_<BlendedLocus>(m, "BlendedLocus", "A blended locus with what was done at each interior joint of the input")
      .def_readonly("locus", &BlendedLocus::locus, "the blended path (blend arcs have blend = True)")
      .def_readonly("deviation_m", &BlendedLocus::deviation_m,
                    "per input joint: bound on the blend arc's distance from the programmed path (m), 0 if none")
      .def_readonly("radius_m", &BlendedLocus::radius_m, "per input joint: the blend arc's radius (m), 0 if none")
      .def_readonly("sharp", &BlendedLocus::sharp,
                    "per input joint: True where a tangent jump remains (tolerance 0 or no blend fits)")
      .def_readonly("segment_deviation_m", &BlendedLocus::segment_deviation_m,
                    "per output segment: bound on its distance from the programmed path (m)")
      .def_readonly("source_s_m", &BlendedLocus::source_s_m,
                    "per output segment: arc length on the input locus where it starts (m); a point at s on "
                    "segment i is near source_s_m[i] + s - locus.segment_start(i) there (hint for distances_to)");
  m.def("blend_corners", py::overload_cast<const Locus&, double>(&blend_corners), py::arg("locus"),
        py::arg("tolerance_m"),
        "Replace every corner by a tangent arc within tolerance_m (m) of the programmed path, a guaranteed "
        "bound; 0 keeps corners sharp. tolerance_m is one value for all joints or one per interior joint");
  m.def("blend_corners",
        py::overload_cast<const Locus&, const std::vector<double>&, const std::vector<double>&>(&blend_corners),
        py::arg("locus"), py::arg("tolerance_m"), py::arg("segment_cap_m_s") = std::vector<double>{},
        "As above; segment_cap_m_s (one speed cap per segment, m/s, or empty): short pieces merge only "
        "with a neighbour at the same cap");
  m.def("blend_corners_detailed", &blend_corners_detailed, py::arg("locus"), py::arg("tolerance_m"),
        py::arg("segment_cap_m_s") = std::vector<double>{},
        "blend_corners with the bound, radius and sharpness of each joint; tolerance_m is a list (one "
        "per interior joint, or one for all); segment_cap_m_s: one speed cap per segment (m/s) or empty");
  py::class_<G2Smoothed>(m, "G2Smoothed", "A curvature-smoothed locus and what was done")
      .def_readonly("path", &G2Smoothed::path, "the smoothed path (transitions have blend = True)")
      .def_readonly("stops_s", &G2Smoothed::stops_s,
                    "arc lengths on path of the joints where the curvature still jumps (the planner stops there)")
      .def_readonly("smoothed", &G2Smoothed::smoothed, "joints replaced by a curvature-continuous transition")
      .def_readonly("segment_deviation_m", &G2Smoothed::segment_deviation_m,
                    "per output segment: bound on its distance from the input (m)")
      .def_readonly("source_s_m", &G2Smoothed::source_s_m,
                    "per output segment: arc length on the input near its start (m), a hint for distances_to");
  m.def("smooth_curvature", &smooth_curvature, py::arg("locus"), py::arg("tolerance_m"),
        "Replace every curvature jump by a clothoid transition within tolerance_m (m) of the path, a "
        "guaranteed bound (corners are first rounded by blend_corners with half of it); 0 returns it unchanged");
  m.def("smooth_curvature_detailed", &smooth_curvature_detailed, py::arg("locus"), py::arg("tolerance_m"),
        "smooth_curvature with the remaining stops, the count of smoothed joints and per-segment bounds");
  m.def("max_deviation", &max_deviation, py::arg("path"), py::arg("reference"), py::arg("step_m"),
        "Largest distance from path to reference (m) over samples of path at most step_m apart (slow: for checks)");

  m.def("make_clothoid", &make_clothoid, py::arg("start"), py::arg("heading_rad"), py::arg("curvature_start_per_m"),
        py::arg("curvature_rate_per_m2"), py::arg("length_m"), py::kw_only(), py::arg("tag") = -1,
        "A clothoid segment: curvature curvature_start_per_m + curvature_rate_per_m2 u over u in [0, length_m]");
  m.def("segment_piece", &segment_piece, py::arg("segment"), py::arg("u0"), py::arg("u1"),
        "The part of a segment between arc lengths u0 < u1");
  m.def("make_s_locus", &make_s_locus, py::arg("radius_m") = 0.01,
        "The thesis's S locus (4.3): two arcs of radius r about (r, 3r) and (r, r)");
  m.def("make_v_locus", &make_v_locus, py::arg("leg_m") = 0.05, py::arg("fillet_m") = 0.005,
        py::arg("angle_rad") = 3.14159265358979323846 / 3,
        "A letter V from the top of its left leg: straight legs of leg_m after a fillet of fillet_m");
  m.def("make_polyline", &make_polyline, py::arg("points"), py::arg("fillet_m") = 0.0,
        "A polyline through points (m); fillet_m > 0 rounds every corner with a tangent arc");
  m.def("make_circle", &make_circle, py::arg("center"), py::arg("radius_m"), py::arg("start_angle_rad") = 0.0,
        "A full counter-clockwise circle");
  m.def("make_rounded_rectangle", &make_rounded_rectangle, py::arg("width_m"), py::arg("height_m"),
        py::arg("corner_radius_m"), "A closed rectangle with rounded corners, from the middle of its bottom edge");
}

}  // namespace servotraj::bindings
