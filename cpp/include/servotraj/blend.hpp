#pragma once
//! \file blend.hpp
//! Corner blending: every tangent jump of a locus becomes a tangent arc whose distance from the
//! programmed path is bounded by the joint's tolerance (a guaranteed bound, not an estimate).
//!
//! The fillet at a joint is the circle tangent to both neighbouring pieces on the inner side of the
//! turn (for lines the classical fillet; for arcs the circle on both offset curves: offset lines and
//! concentric circles). Its radius is the largest that keeps (i) its distance from the programmed
//! path and the corner's distance from it within the tolerance (both ways, as grbl's junction
//! deviation and LinuxCNC's G64 P: a near reversal gets a tiny arc, not one that cuts away half of
//! both pieces within a few um of them), (ii) its tangent points within half of each neighbour (less
//! half the shortest piece, so consecutive blends never overlap and no piece falls below kMinPiece_m).
//! For two lines that is rho = min(tol / (1 / cos(phi/2) - 1), room / tan(phi/2)) (the arc's middle
//! is then rho (1 - cos(phi/2)), less, from the lines); for arcs it is found by bisection on rho,
//! each candidate's deviation bounded exactly (below). Where no tangent circle
//! exists in that room, the corner stays sharp and is passed at rest: a corner at a clothoid (whose
//! pieces come from smooth_curvature, itself blending); a reversal; a blend arc that
//! would be below kMinPiece_m (a tolerance too small for the angle); an inner blend that would need
//! 99.9% or more of an arc's radius; and a small kink into an arc that curves the same way more
//! tightly than the piece before it (a single circle would then have to turn tighter than both, so
//! it fits only within about kink / (curvature jump) of the joint: found in real programs as kinks
//! of 1e-5..1e-3 rad between arcs; a biarc would blend them, not done yet).
//!
//! A piece shorter than 10 um between corners (CAM's turn-arounds have 1 um flats) leaves no room
//! for blends: it first merges with a neighbouring line at the same speed cap into one line, within the short piece's
//! chord of the programmed path; that drift is spent from the tolerance of every joint it touches
//! (at most half of each) and counted in the reported bounds. Where the merged line replaces only
//! lines of the input, its drift is the largest distance of their vertices from it, exact both ways
//! (the replaced polyline joins its ends, so it covers the line's length within that distance): a
//! merge in two steps drifts by the farthest vertex, not the sum of both steps' drifts. With an arc
//! among the replaced pieces, the drifts add up: the piece's own plus its chord.
//!
//! An out-and-back spike (two short lines back to where the first starts: pcb2gcode's 3-8 um moves
//! at a vertex) is dropped whole first: the line before it (else the one after) is extended over
//! both, its drift the tip's distance (exact, as above), and that may take the whole tolerance of
//! the joints it touches (less the margin), not half: the fillet at the corner left gets the rest.
//! A piece at a time, its first half can drift as far as its tip, and the second then stays, passed
//! at rest at the tip (a reversal) between micrometre blends. A spike whose tip lies beyond the
//! tolerance stays as programmed.
//!
//! The deviation of a blend arc is the larger of the corner's distance from it and the max over its
//! points of min(d1, d2), d_i the distance to piece i.
//! Along the arc d1 grows monotonically from its tangent point and d2 shrinks towards its own, so
//! the maximum is where they cross; a bisection brackets the crossing and the reported value is the
//! larger of d1 and d2 at the bracket's ends, an upper bound (checked only where each nearest point
//! lies on its piece, otherwise the radius is refused).

#include <vector>

#include "servotraj/locus.hpp"

namespace servotraj {

//! A blended locus with what was done at each interior joint of the input.
struct BlendedLocus {
  Locus locus;  //!< the blended path (blend arcs have blend = true)
  std::vector<double>
      deviation_m;  //!< per input joint: bound on the blend's distance from the programmed path and back (m), 0 if none
  std::vector<double> radius_m;  //!< per input joint: the blend arc's radius (m), 0 if the joint was left as it is
  std::vector<bool> sharp;       //!< per input joint: true where a tangent jump remains (tolerance 0 or no blend fits)
  std::vector<double> segment_deviation_m;  //!< per output segment: bound on its distance from the programmed path (m)
  //! per output segment: arc length on the input locus where it starts (m), so that a point at s on
  //! segment i maps to about source_s_m[i] + s - locus.segment_start(i) there (exact on kept pieces,
  //! within the blend's length on blends): the hint for Locus::distances_to on the programmed path.
  std::vector<double> source_s_m;
};

//! Joints whose tangents differ by at most this angle (rad) are tangent-continuous and left as they are.
constexpr double kTangentJoint_rad = 1e-9;

//! Blends every corner of `locus`: tolerance_m holds one tolerance (m) per interior joint (joint i
//! joins segments i and i + 1), or a single value for all; 0 keeps that corner sharp. A blend arc
//! carries the tag of the segment it leaves (its speed cap is the caller's: it replaces parts of
//! both neighbours, so a feed cap holds it to the lower of theirs). segment_cap_m_s, when not
//! empty, holds each input segment's speed cap (m/s, inf for none): a short piece merges only with
//! a neighbour at the same cap, so no move is crossed at another move's feed. Throws InvalidInput
//! for a negative or non-finite tolerance or a list of the wrong length.
BlendedLocus blend_corners_detailed(const Locus& locus, const std::vector<double>& tolerance_m,
                                    const std::vector<double>& segment_cap_m_s = {});

//! blend_corners_detailed(...).locus.
Locus blend_corners(const Locus& locus, const std::vector<double>& tolerance_m,
                    const std::vector<double>& segment_cap_m_s = {});

//! The same tolerance (m) at every joint.
Locus blend_corners(const Locus& locus, double tolerance_m);

//! Largest distance from `path` to `reference` (m) over samples of `path` at most step_m apart (and
//! every segment end): for tests and checks, O(samples x reference segments).
double max_deviation(const Locus& path, const Locus& reference, double step_m);

}  // namespace servotraj
