#include "servotraj/blend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>

#include "servotraj/errors.hpp"

namespace servotraj {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
// Pieces shorter than this between corners merge into a neighbouring line before blending.
constexpr double kShortPiece_m = 10e-6;
// Largest blend radius: positions on an arc cost about radius x 1e-16 in rounding, 0.1 pm here.
constexpr double kMaxRadius_m = 1e3;
// A merged line's drift is measured from the vertices it replaces where they are at most this many
// (a longer run of tiny pieces keeps the running bound, so merging stays linear).
constexpr std::size_t kExactMergePieces = 64;
// Relative margin kept below the tolerance (1 ppm), for rounding in the geometry.
constexpr double kMargin = 1e-6;
// A blend inside an arc stays below this share of its radius: nearer, the tangent point's direction
// comes from the difference of two nearly equal centres and loses its digits.
constexpr double kInnerShare = 0.999;

// What rounding can add to the distance of a point computed on the arc (centre + r (cos, sin)).
double rounding_m(const Eigen::Vector2d& centre, double radius) {
  return 1e-15 * (centre.lpNorm<Eigen::Infinity>() + radius);
}

using Eigen::Vector2d;

Vector2d left(const Vector2d& t) { return {-t.y(), t.x()}; }
double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Distance from p to the segment from a to b.
double segment_distance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + u * ab)).norm();
}
double angle_of(const Vector2d& v) { return std::atan2(v.y(), v.x()); }
Vector2d unit_at(double a) { return {std::cos(a), std::sin(a)}; }

// Angle from a to b turning in direction dir (+1 counter-clockwise), in [0, 2 pi).
double turn_between(double a, double b, double dir) {
  double d = std::fmod(dir * (b - a), kTwoPi);
  if (d < 0) d += kTwoPi;
  return d;
}

// One neighbour of a joint V: its carrier (line or circle) and how much of it a blend may take.
struct Piece {
  const Segment* seg;
  bool line;
  Vector2d t;      // line direction
  Vector2d c;      // arc centre
  double r = 0;    // arc radius
  double dir = 0;  // arc direction, +1 counter-clockwise
  double room = 0;

  // The carrier offset by rho to side sigma (+1 left of travel): a line through `at` or a circle.
  double offset_radius(double sigma, double rho) const {
    const double off = r - sigma * dir * rho;
    return off >= (1 - kInnerShare) * r ? off : -1.0;
  }
  // Distance from p to the carrier (line or full circle).
  double carrier_distance(const Vector2d& p, const Vector2d& v) const {
    return line ? std::abs(cross(t, p - v)) : std::abs((p - c).norm() - r);
  }
  // Nearest point of the carrier to p.
  Vector2d foot(const Vector2d& p, const Vector2d& v) const {
    return line ? Vector2d(v + t * (p - v).dot(t)) : Vector2d(c + r * (p - c).normalized());
  }
  // Unit tangent of the carrier at its point q, in the direction of travel.
  Vector2d tangent_at(const Vector2d& q) const { return line ? t : Vector2d(dir * left((q - c) / r)); }
  // True when the carrier's nearest point to p lies on the segment itself.
  bool foot_on_segment(const Vector2d& p) const {
    const double eps = 1e-12;
    if (line) {
      const double u = (p - seg->start).dot(t);
      return u >= -eps && u <= seg->length_m + eps;
    }
    const double rel = turn_between(seg->start_angle_rad, angle_of(p - c), dir);
    return rel <= std::abs(seg->sweep_rad) + eps / r || rel >= kTwoPi - eps / r;
  }
};

Piece make_piece(const Segment& seg) {
  Piece p;
  p.seg = &seg;
  p.line = seg.kind == SegmentKind::Line;
  p.t = p.line ? Vector2d((seg.end - seg.start) / seg.length_m) : Vector2d::Zero();
  p.c = seg.center;
  p.r = seg.radius_m;
  p.dir = seg.sweep_rad > 0 ? 1.0 : -1.0;
  // Half of the piece less the shortest piece: blends from both ends never overlap, never leave a sliver.
  p.room = std::max(0.0, 0.5 * seg.length_m - kMinPiece_m);
  return p;
}

struct Fillet {
  Vector2d centre, t1, t2;
  double sigma = 1, radius = 0, sweep = 0, trim1 = 0, trim2 = 0, deviation = 0;
};

// Centres at distance rho from both carriers on side sigma (at most two).
int offset_intersections(const Piece& a, const Piece& b, const Vector2d& v, double sigma, double rho,
                         std::array<Vector2d, 2>& out) {
  const auto line_circle = [&](const Vector2d& p, const Vector2d& t, const Vector2d& c, double radius) {
    if (radius <= 0) return 0;
    const Vector2d w = p - c;
    const double tw = t.dot(w), disc = tw * tw - (w.squaredNorm() - radius * radius);
    if (disc < 0) return 0;
    const double q = std::sqrt(disc);
    out[0] = p + (-tw - q) * t;
    out[1] = p + (-tw + q) * t;
    return 2;
  };
  if (a.line && b.line) {
    const Vector2d pa = v + sigma * rho * left(a.t), pb = v + sigma * rho * left(b.t);
    const double den = cross(a.t, b.t);
    if (den == 0) return 0;
    out[0] = pa + a.t * (cross(pb - pa, b.t) / den);
    return 1;
  }
  if (a.line) return line_circle(v + sigma * rho * left(a.t), a.t, b.c, b.offset_radius(sigma, rho));
  if (b.line) return line_circle(v + sigma * rho * left(b.t), b.t, a.c, a.offset_radius(sigma, rho));
  const double ra = a.offset_radius(sigma, rho), rb = b.offset_radius(sigma, rho);
  if (ra <= 0 || rb <= 0) return 0;
  const Vector2d d = b.c - a.c;
  const double dist = d.norm();
  if (dist == 0 || dist > ra + rb || dist < std::abs(ra - rb)) return 0;
  const Vector2d e = d / dist;
  const double along = (ra * ra - rb * rb + dist * dist) / (2 * dist);
  const double h = std::sqrt(std::max(0.0, ra * ra - along * along));
  out[0] = a.c + along * e + h * left(e);
  out[1] = a.c + along * e - h * left(e);
  return 2;
}

// The fillet of radius rho at joint v turning to side sigma: tangent on the right side of both
// pieces, touching each on the piece itself, with its deviation bounded as in blend.hpp.
std::optional<Fillet> fillet_at(const Piece& a, const Piece& b, const Vector2d& v, double sigma, double rho) {
  std::array<Vector2d, 2> centres;
  const int n = offset_intersections(a, b, v, sigma, rho, centres);
  std::optional<Fillet> best;
  for (int k = 0; k < n; ++k) {
    Fillet f;
    f.centre = centres[k];
    f.sigma = sigma;
    f.radius = rho;
    f.t1 = a.foot(f.centre, v);
    f.t2 = b.foot(f.centre, v);
    f.trim1 = a.line ? (v - f.t1).dot(a.t) : a.r * turn_between(angle_of(f.t1 - a.c), angle_of(v - a.c), a.dir);
    f.trim2 = b.line ? (f.t2 - v).dot(b.t) : b.r * turn_between(angle_of(v - b.c), angle_of(f.t2 - b.c), b.dir);
    if (!(f.trim1 >= 0 && f.trim1 <= a.seg->length_m && f.trim2 >= 0 && f.trim2 <= b.seg->length_m)) continue;
    const Vector2d u1 = (f.t1 - f.centre) / rho, u2 = (f.t2 - f.centre) / rho;
    // Tangent to each piece in the direction of travel (not the circle touching it the wrong way).
    if ((sigma * left(u1)).dot(a.tangent_at(f.t1)) < 1 - 1e-9) continue;
    if ((sigma * left(u2)).dot(b.tangent_at(f.t2)) < 1 - 1e-9) continue;
    const double a1 = angle_of(u1);
    f.sweep = turn_between(a1, angle_of(u2), sigma);
    if (!(f.sweep > 0 && f.sweep < kPi)) continue;
    // d1 grows from t1, d2 shrinks to t2 (both monotone over a sweep below pi): bracket the crossing.
    const auto at = [&](double beta) { return Vector2d(f.centre + rho * unit_at(a1 + sigma * beta)); };
    double lo = 0, hi = f.sweep;
    for (int it = 0; it < 60 && hi - lo > 1e-13 * f.sweep; ++it) {
      const double mid = 0.5 * (lo + hi);
      const Vector2d p = at(mid);
      if (a.carrier_distance(p, v) < b.carrier_distance(p, v))
        lo = mid;
      else
        hi = mid;
    }
    const Vector2d phi = at(hi), plo = at(lo);
    if (!a.foot_on_segment(phi) || !b.foot_on_segment(plo)) continue;
    // Both ways, as for two lines: the arc from the pieces (above) and the corner from the arc (the
    // circle where its nearest point lies on the arc, else the nearer end).
    const double along = turn_between(a1, angle_of(v - f.centre), sigma);
    const double corner =
        along <= f.sweep ? std::abs((v - f.centre).norm() - rho) : std::min((v - f.t1).norm(), (v - f.t2).norm());
    f.deviation =
        std::max({a.carrier_distance(phi, v), b.carrier_distance(plo, v), corner}) + rounding_m(f.centre, rho);
    if (!best || f.trim1 + f.trim2 < best->trim1 + best->trim2) best = f;
  }
  return best;
}

// The blend at the joint between a and b (meeting at v), or none where the corner stays sharp.
std::optional<Fillet> blend_joint(const Piece& a, const Piece& b, const Vector2d& v, double tol) {
  const Vector2d t0 = a.tangent_at(v), t1 = b.tangent_at(v);
  const double c = cross(t0, t1), phi = std::atan2(std::abs(c), t0.dot(t1));
  if (c == 0 || phi >= kPi) return std::nullopt;
  const double sigma = c > 0 ? 1.0 : -1.0;
  const double bulge = 2 * std::pow(std::sin(phi / 4), 2);  // 1 - cos(phi/2), without cancellation
  const double tan_half = std::tan(phi / 2);
  const double cos_half = std::sin((kPi - phi) / 2);  // cos(phi/2), with its digits near a reversal
  const double limit = tol * (1 - kMargin);
  // Two lines: the exact fillet; tangent length rho tan(phi/2). The arc's middle is rho (1 - cos(phi/2))
  // from both lines, and the corner rho (1 / cos(phi/2) - 1) from the arc, always the larger: that one
  // is bounded (grbl's junction deviation, LinuxCNC's G64 P). Bounding only the first let a near
  // reversal (a raster's pass merged with its 10 um step-over) cut away half of both 10 mm passes
  // while staying within 5 um of them.
  const double corner_share = bulge / cos_half;
  double rho = std::min({limit / corner_share, a.room / tan_half, b.room / tan_half, kMaxRadius_m});
  if (a.line && b.line) {
    // Leave room for rounding_m of the centre, which lies rho / cos(phi/2) from v.
    const double centre_norm = v.lpNorm<Eigen::Infinity>() + rho / cos_half;
    rho = std::min(rho, (limit - 1e-15 * (centre_norm + rho)) / corner_share);
    if (!(rho > 0) || rho * phi < kMinPiece_m) return std::nullopt;
    Fillet f;
    f.sigma = sigma;
    f.radius = rho;
    const double tl = rho * tan_half;
    f.t1 = v - t0 * tl;
    f.t2 = v + t1 * tl;
    f.centre = f.t1 + sigma * rho * left(t0);
    f.sweep = phi;
    f.trim1 = f.trim2 = tl;
    f.deviation = rho * corner_share + rounding_m(f.centre, rho);
    if (f.deviation > limit) return std::nullopt;
    return f;
  }
  // With an arc: from the two-line radius, rescale by what limits it (deviation ~ rho, trims ~ rho);
  // that converges in a few steps. Where the geometry fails on the way, the largest fitting radius
  // below by bisection.
  const auto fits = [&](const Fillet& g) { return g.trim1 <= a.room && g.trim2 <= b.room && g.deviation <= limit; };
  std::optional<Fillet> f;
  for (int it = 0; it < 8 && rho > 0; ++it) {
    const std::optional<Fillet> g = fillet_at(a, b, v, sigma, rho);
    if (!g) break;
    if (fits(*g)) {
      f = g;
      break;
    }
    const double scale =
        std::min({limit / g->deviation, a.room / std::max(g->trim1, 1e-300), b.room / std::max(g->trim2, 1e-300)});
    rho *= std::min(scale, 1.0) * (1 - 1e-4);
  }
  if (!f) {
    double lo = 0, hi = rho;
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      std::optional<Fillet> g = fillet_at(a, b, v, sigma, mid);
      if (g && fits(*g)) {
        lo = mid;
        f = g;
      } else {
        hi = mid;
      }
    }
  }
  if (!f || f->radius * f->sweep < kMinPiece_m) return std::nullopt;
  return f;
}

// Segment `seg` with trim_start cut from its start (ending at new_start) and trim_end from its end.
Segment trimmed(const Segment& seg, double trim_start, const Vector2d& new_start, double trim_end,
                const Vector2d& new_end) {
  if (trim_start == 0.0 && trim_end == 0.0) return seg;
  // Only lines and arcs are trimmed: a corner at a clothoid gets no fillet.
  Segment out = seg;
  out.start = new_start;
  out.end = new_end;
  if (seg.kind == SegmentKind::Line) {
    out.length_m = (new_end - new_start).norm();
    return out;
  }
  const double dir = seg.sweep_rad > 0 ? 1.0 : -1.0;
  const double sweep = std::abs(seg.sweep_rad) - (trim_start + trim_end) / seg.radius_m;
  out.start_angle_rad = trim_start > 0 ? angle_of(new_start - seg.center) : seg.start_angle_rad;
  out.sweep_rad = dir * sweep;
  out.length_m = seg.radius_m * sweep;
  return out;
}

}  // namespace

BlendedLocus blend_corners_detailed(const Locus& locus, const std::vector<double>& tolerance_m,
                                    const std::vector<double>& segment_cap_m_s) {
  const std::size_t n = locus.segment_count();
  if (!segment_cap_m_s.empty() && segment_cap_m_s.size() != n)
    throw InvalidInput("blend_corners: " + std::to_string(segment_cap_m_s.size()) + " speed caps for " +
                       std::to_string(n) + " segments (give one per segment, or none)");
  const std::size_t joints = n > 0 ? n - 1 : 0;
  if (tolerance_m.size() != joints && tolerance_m.size() != 1)
    throw InvalidInput("blend_corners: " + std::to_string(tolerance_m.size()) + " tolerances for " +
                       std::to_string(joints) + " interior joints (give one per joint, or one for all)");
  for (std::size_t j = 0; j < tolerance_m.size(); ++j) {
    if (!std::isfinite(tolerance_m[j]) || tolerance_m[j] < 0)
      throw InvalidInput("blend_corners: corner tolerance " + std::to_string(tolerance_m[j]) + " m at joint " +
                         std::to_string(j) + " must be finite and >= 0");
  }
  BlendedLocus out{Locus(locus.start()),
                   std::vector<double>(joints, 0.0),
                   std::vector<double>(joints, 0.0),
                   std::vector<bool>(joints, false),
                   {},
                   {}};
  // The working path, a linked list over the input's pieces so merging is O(1): each piece with a
  // bound on its distance from the programmed path (its drift) and the joint after it (tolerance,
  // input joint).
  const std::size_t none = std::numeric_limits<std::size_t>::max();
  const std::vector<Segment>& input = locus.segments();
  std::vector<Segment> piece(input);
  std::vector<double> drift(n, 0.0), jtol(n, 0.0);
  std::vector<std::size_t> jinput(n, none), prev(n), next(n);
  for (std::size_t i = 0; i < n; ++i) {
    prev[i] = i == 0 ? none : i - 1;
    next[i] = i + 1 < n ? i + 1 : none;
    if (i < joints) {
      jtol[i] = tolerance_m.size() == 1 ? tolerance_m[0] : tolerance_m[i];
      jinput[i] = i;
    }
  }
  const auto corner_after = [&](std::size_t i) {  // is the joint after piece i a tangent jump?
    const Segment &a = piece[i], &b = piece[next[i]];
    const Vector2d t0 = a.tangent(a.length_m), t1 = b.tangent(0);
    return std::atan2(std::abs(cross(t0, t1)), t0.dot(t1)) > kTangentJoint_rad;
  };
  // A piece below kShortPiece_m between corners leaves no room for blends (CAM's turn-arounds have
  // 1 um flats): it merges with a neighbouring line into one line, which stays within the short
  // piece's chord of both (a point t of the way along the new line is t x chord from the same
  // fraction of the neighbour) and, for a short line, within the height of the removed vertex.
  // The drift is spent from the tolerance of every joint it touches, at most half of each.
  struct Option {
    bool ok = false;
    Segment line;
    double drift = 0;
  };
  const auto option = [&](std::size_t k, bool backward) {
    Option o;
    const std::size_t nb = backward ? prev[k] : next[k];
    if (nb == none) return o;
    const Segment &sh = piece[k], &other = piece[nb];
    const std::size_t left = backward ? nb : k;  // the piece before the removed joint
    if (other.kind != SegmentKind::Line || !corner_after(left)) return o;
    // The merged line runs at one cap: a short move at another F (a slow move between two fast
    // ones) would be crossed at its neighbour's F, so pieces at different caps never merge.
    if (!segment_cap_m_s.empty() && !(segment_cap_m_s[k] == segment_cap_m_s[nb])) return o;
    const Vector2d from = backward ? other.start : sh.start, to = backward ? sh.end : other.end;
    const Vector2d vertex = backward ? sh.start : sh.end;
    if ((to - from).norm() < 2 * kMinPiece_m) return o;
    double d = (sh.end - sh.start).norm();
    // An arc is dropped whole: its points lie within its reach from the end the new line keeps, the
    // chord up to a half turn but the diameter beyond (a full circle's chord is 0).
    if (sh.kind == SegmentKind::Arc) d = 2 * sh.radius_m * std::sin(0.5 * std::min(std::abs(sh.sweep_rad), kPi));
    if (sh.kind == SegmentKind::Line) {
      const Vector2d dir = (to - from).normalized();
      const double u = (vertex - from).dot(dir);
      if (u >= 0 && u <= (to - from).norm()) d = std::min(d, std::abs(cross(dir, vertex - from)));
    }
    o.drift = std::max(drift[k], drift[nb]) + d;
    // Where every input piece the new line replaces is a line, its distance both ways is exact: the
    // replaced polyline runs from the new line's start to its end, so its projection covers the new
    // line and no point of it is farther than the farthest of its vertices (distance to a segment is
    // convex along a line). A run merged in two steps then drifts by its farthest vertex, not the
    // sum of both steps' drifts, which let the second step exceed the budget.
    const std::size_t right = backward ? k : nb;
    const std::size_t last = next[right] == none ? n - 1 : next[right] - 1;  // input pieces left..last
    if (last - left < kExactMergePieces) {
      bool lines = true;
      for (std::size_t j = left; j <= last && lines; ++j) lines = input[j].kind == SegmentKind::Line;
      if (lines) {
        double h = 0;
        for (std::size_t j = left; j < last; ++j) h = std::max(h, segment_distance(input[j].end, from, to));
        o.drift = std::min(o.drift, h + rounding_m(from, (to - from).norm()));
      }
    }
    // Joints touched: the removed one and the far ends of both pieces.
    double budget = jtol[left];
    if (prev[left] != none) budget = std::min(budget, jtol[prev[left]]);
    if (next[next[left]] != none) budget = std::min(budget, jtol[next[left]]);
    if (!(o.drift <= 0.5 * budget)) return o;
    o.line = other;
    o.line.start = from;
    o.line.end = to;
    o.line.length_m = (to - from).norm();
    o.ok = true;
    return o;
  };
  // Short line k and the short line after it go out and back to k's start: the line `nb` before
  // (backward) or after them is extended over both. The new line replaces input lines only, so its
  // drift is exact (as above): the spike's tip distance. It may take the whole tolerance of the
  // joints it touches, less the margin, not half: the fillet at the remaining corner gets the rest
  // (a spike left in place costs a stop at its tip and two micrometre blends).
  const auto spike = [&](std::size_t k, bool backward) {
    Option o;
    const std::size_t k2 = next[k];
    if (k2 == none || piece[k].kind != SegmentKind::Line || piece[k2].kind != SegmentKind::Line ||
        !(piece[k2].length_m < kShortPiece_m) || (piece[k2].end - piece[k].start).norm() > 1e-12)
      return o;
    const std::size_t nb = backward ? prev[k] : next[k2];
    if (nb == none || piece[nb].kind != SegmentKind::Line) return o;
    if (!segment_cap_m_s.empty() &&
        !(segment_cap_m_s[k] == segment_cap_m_s[nb] && segment_cap_m_s[k2] == segment_cap_m_s[nb]))
      return o;
    const std::size_t first = backward ? nb : k, end_slot = backward ? k2 : nb;
    const std::size_t last = next[end_slot] == none ? n - 1 : next[end_slot] - 1;  // input pieces first..last
    if (last - first >= kExactMergePieces) return o;
    for (std::size_t j = first; j <= last; ++j)
      if (input[j].kind != SegmentKind::Line) return o;
    const Vector2d from = backward ? piece[nb].start : piece[k].start;
    const Vector2d to = backward ? piece[k2].end : piece[nb].end;
    if ((to - from).norm() < 2 * kMinPiece_m) return o;
    double h = 0;
    for (std::size_t j = first; j < last; ++j) h = std::max(h, segment_distance(input[j].end, from, to));
    o.drift = h + rounding_m(from, (to - from).norm());
    double budget = std::min(jtol[first], jtol[next[first]]);  // the two joints removed
    if (prev[first] != none) budget = std::min(budget, jtol[prev[first]]);
    if (next[end_slot] != none) budget = std::min(budget, jtol[end_slot]);
    if (!(o.drift <= budget * (1 - kMargin))) return o;
    o.line = piece[nb];
    o.line.start = from;
    o.line.end = to;
    o.line.length_m = (to - from).norm();
    o.ok = true;
    return o;
  };
  for (std::size_t k = n > 1 ? 0 : none; k != none;) {
    if (piece[k].length_m >= kShortPiece_m) {
      k = next[k];
      continue;
    }
    // An out-and-back spike (pcb2gcode's 3-8 um moves at a vertex) is dropped whole into a
    // neighbour when its tip is within the tolerance: merged a piece at a time, its first half can
    // drift as far as its tip and take half the budget, which leaves the second half in place.
    const Option sb = spike(k, true), sf = sb.ok ? Option{} : spike(k, false);
    if (sb.ok || sf.ok) {
      const Option& o = sb.ok ? sb : sf;
      const std::size_t left = sb.ok ? prev[k] : k;
      for (int step = 0; step < 2; ++step) {
        const std::size_t right = next[left];
        out.deviation_m[jinput[left]] = o.drift;
        jtol[left] = jtol[right];
        jinput[left] = jinput[right];
        next[left] = next[right];
        if (next[right] != none) prev[next[right]] = left;
      }
      piece[left] = o.line;
      drift[left] = o.drift;
      k = left;
      continue;
    }
    const Option back = option(k, true), fwd = option(k, false);
    if (!back.ok && !fwd.ok) {
      k = next[k];
      continue;
    }
    const bool backward = back.ok && (!fwd.ok || back.drift <= fwd.drift);
    const Option& o = backward ? back : fwd;
    // Keep the left piece's slot; the joint after the right piece becomes the joint after it.
    const std::size_t left = backward ? prev[k] : k, right = next[left];
    out.deviation_m[jinput[left]] = o.drift;
    piece[left] = o.line;
    drift[left] = o.drift;
    jtol[left] = jtol[right];
    jinput[left] = jinput[right];
    next[left] = next[right];
    if (next[right] != none) prev[next[right]] = left;
    k = left;  // the merged line may take the next short piece too
  }
  std::vector<Segment> work;
  std::vector<double> wdrift, tol, source_start, source_end;  // source: arc lengths on the input
  std::vector<std::size_t> input_joint;
  for (std::size_t i = n > 0 ? 0 : none; i != none; i = next[i]) {
    work.push_back(piece[i]);
    wdrift.push_back(drift[i]);
    source_start.push_back(locus.segment_start(i));
    source_end.push_back(next[i] == none ? locus.length() : locus.segment_start(next[i]));
    if (next[i] != none) {
      tol.push_back(jtol[i]);
      input_joint.push_back(jinput[i]);
    }
  }
  drift.swap(wdrift);
  const auto is_corner = [&](std::size_t j) {
    const Vector2d t0 = work[j].tangent(work[j].length_m), t1 = work[j + 1].tangent(0);
    return std::atan2(std::abs(cross(t0, t1)), t0.dot(t1)) > kTangentJoint_rad;
  };
  const std::size_t m = work.size();
  std::vector<std::optional<Fillet>> fillets(m > 0 ? m - 1 : 0);
  for (std::size_t j = 0; j + 1 < m; ++j) {
    if (!is_corner(j)) continue;
    const double spare = tol[j] - std::max(drift[j], drift[j + 1]);
    // The fillet geometry knows lines and arcs: a corner at a clothoid stays sharp.
    const bool clothoid = work[j].kind == SegmentKind::Clothoid || work[j + 1].kind == SegmentKind::Clothoid;
    if (tol[j] > 0 && spare > 0 && !clothoid)
      fillets[j] = blend_joint(make_piece(work[j]), make_piece(work[j + 1]), work[j].end, spare);
    const std::size_t ij = input_joint[j];
    if (fillets[j]) {
      out.deviation_m[ij] = fillets[j]->deviation + std::max(drift[j], drift[j + 1]);
      out.radius_m[ij] = fillets[j]->radius;
    } else {
      out.sharp[ij] = true;
    }
  }
  for (std::size_t i = 0; i < m; ++i) {
    const Segment& seg = work[i];
    const std::optional<Fillet>* before = i > 0 ? &fillets[i - 1] : nullptr;
    const std::optional<Fillet>* after = i + 1 < m ? &fillets[i] : nullptr;
    const bool cut_start = before && before->has_value(), cut_end = after && after->has_value();
    out.locus.append_segment(trimmed(seg, cut_start ? (*before)->trim2 : 0.0, cut_start ? (*before)->t2 : seg.start,
                                     cut_end ? (*after)->trim1 : 0.0, cut_end ? (*after)->t1 : seg.end));
    out.segment_deviation_m.push_back(drift[i]);
    out.source_s_m.push_back(source_start[i] + (cut_start ? (*before)->trim2 : 0.0));
    if (!cut_end) continue;
    const Fillet& f = **after;
    Segment arc;
    arc.kind = SegmentKind::Arc;
    arc.start = f.t1;
    arc.end = f.t2;
    arc.center = f.centre;
    arc.radius_m = f.radius;
    arc.start_angle_rad = angle_of(f.t1 - f.centre);
    arc.sweep_rad = f.sigma * f.sweep;
    arc.length_m = f.radius * f.sweep;
    arc.tag = seg.tag;
    arc.blend = true;
    out.locus.append_segment(arc);
    out.segment_deviation_m.push_back(out.deviation_m[input_joint[i]]);
    out.source_s_m.push_back(source_end[i] - f.trim1);
  }
  return out;
}

Locus blend_corners(const Locus& locus, const std::vector<double>& tolerance_m,
                    const std::vector<double>& segment_cap_m_s) {
  return blend_corners_detailed(locus, tolerance_m, segment_cap_m_s).locus;
}

Locus blend_corners(const Locus& locus, double tolerance_m) {
  return blend_corners_detailed(locus, std::vector<double>{tolerance_m}).locus;
}

double max_deviation(const Locus& path, const Locus& reference, double step_m) {
  require_positive("max_deviation step", step_m);
  double worst = 0.0;
  for (const Segment& seg : path.segments()) {
    const int k = std::max(1, static_cast<int>(std::ceil(seg.length_m / step_m)));
    for (int q = 0; q <= k; ++q) worst = std::max(worst, reference.distance_to(seg.position(seg.length_m * q / k)));
  }
  return worst;
}

}  // namespace servotraj
