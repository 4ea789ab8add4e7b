#include "servotraj/coop_search.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <vector>

#include "servotraj/errors.hpp"
#include "servotraj/interrupt.hpp"

namespace servotraj {

void CoopSearchInput::validate() const {
  robot_a.validate("[robot_a]");
  robot_b.validate("[robot_b]");
  require_positive("[robot_a] joint_accel_limit", accel_limit_a_rad_s2);
  require_positive("[robot_b] joint_accel_limit", accel_limit_b_rad_s2);
  require_positive("[cooperative] segment_time", segment_time_s);
  require_finite("[cooperative] start[0]", start_m.x());
  require_finite("[cooperative] start[1]", start_m.y());
  if (grid < 2) throw InvalidInput("[search] grid must be >= 2, got " + std::to_string(grid));
  if (!(allowance_rad_s2 >= 0.0) || !std::isfinite(allowance_rad_s2))
    throw InvalidInput("[search] allowance must be >= 0, got " + std::to_string(allowance_rad_s2));
  if (!(tie_break >= 0.0) || !std::isfinite(tie_break)) throw InvalidInput("tie_break must be >= 0");
  if (!(margin_weight >= 0.0) || !std::isfinite(margin_weight)) throw InvalidInput("margin_weight must be >= 0");
  if (hold_segments < 0) throw InvalidInput("hold_segments must be >= 0");
  if (!(min_sin_beta > 0.0 && min_sin_beta < 1.0)) throw InvalidInput("min_sin_beta must be in (0, 1)");
  if (node_budget < 1) throw InvalidInput("[search] node_budget must be >= 1, got " + std::to_string(node_budget));
  require_positive("time budget", time_budget_s);
  if (objective.size() < 2) throw InvalidInput("the cooperative trajectory needs at least two knots");
}

Eigen::MatrixXd single_robot_knot_accel(const Arm& arm, const std::vector<Eigen::Vector2d>& points, double T) {
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd q(n, 2), a = Eigen::MatrixXd::Zero(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) q.row(k) = arm.ik_checked(points[k], "single-robot path").transpose();
  for (Eigen::Index k = 1; k + 1 < n; ++k)
    a.row(k) = (q.row(k + 1) - 2.0 * q.row(k) + q.row(k - 1)) / (T * T);  // (3.15)
  if (n >= 2) a.row(n - 1) = -(q.row(n - 1) - q.row(n - 2)) / (T * T);    // the stop after the last knot
  return a;
}

namespace {

// Bounds both the second directional derivative of (3.12) (|d2p[d, d]| <= l2 da^2 + l3 (da + db)^2)
// and the change of the Jacobian's columns (sum |dJ_i| <= (l2 + 4 l3) |dq|_inf) of a two-link arm.
double curvature_bound(const ArmParams& p) { return p.l2_m + 4.0 * p.l3_m; }

// d(X, Y)/d(alpha, beta) of (3.12) in the common frame (3.1), in closed form: the same as
// Arm::jacobian's KDL chain to rounding, at a fraction of its cost on the search's hot path.
Eigen::Matrix2d planar_jacobian(const ArmParams& p, const Eigen::Vector2d& q) {
  const double c1 = std::cos(q.x()), s1 = std::sin(q.x()), c12 = std::cos(q.x() + q.y()), s12 = std::sin(q.x() + q.y());
  const double sx = p.mirrored ? -1.0 : 1.0;  // the mirrored arm's x axis runs along the common -X
  Eigen::Matrix2d j;
  j << sx * (p.l2_m * c1 + p.l3_m * c12), sx * p.l3_m * c12, -p.l2_m * s1 - p.l3_m * s12, -p.l3_m * s12;
  return j;
}

// The acceleration bound of cooperative_reach from a node at knot k: configuration (qa, qb) and the
// largest joint speeds (speed_a, speed_b) of the segment ending there, over the knots k .. last.
struct ReachFrom {
  const Arm& arm_a;
  const Arm& arm_b;
  double fa, fb, T, ca, cb;
  int k_max;
  const std::vector<Eigen::Vector2d>& objective;

  const Eigen::Vector2d& at(int k) const {
    const int n = static_cast<int>(objective.size());
    return objective[static_cast<std::size_t>(std::clamp(k - 1, 0, n - 1))];
  }

  CoopReach operator()(int k, const Eigen::Vector2d& qa, const Eigen::Vector2d& qb, double speed_a, double speed_b,
                       int last) const {
    CoopReach worst;
    double worst_ratio = -1.0, travel_a = 0.0, travel_b = 0.0;
    const Eigen::Matrix2d ja = planar_jacobian(arm_a.params(), qa), jb = planar_jacobian(arm_b.params(), qb);
    // Most joint speed at knot j: from this node's speeds at f per segment, and low enough to stop by k_max.
    auto vmax_a = [&](int j) { return std::min(speed_a + fa * T * (j - k), fa * T * (k_max - j + 1)); };
    auto vmax_b = [&](int j) { return std::min(speed_b + fb * T * (j - k), fb * T * (k_max - j + 1)); };
    for (int j = k; j <= std::min(last, k_max - 1); ++j) {
      if (j > k) {
        travel_a += vmax_a(j) * T;
        travel_b += vmax_b(j) * T;
      }
      const Eigen::Vector2d d2c = (at(j + 1) - 2.0 * at(j) + at(j - 1)) / (T * T);  // (3.13): = d2pa - d2pb
      const double demand = d2c.norm();
      if (demand <= 0.0) continue;
      const Eigen::Vector2d u = d2c / demand;
      const double va0 = vmax_a(j), va1 = vmax_a(j + 1), vb0 = vmax_b(j), vb1 = vmax_b(j + 1);
      const double bound =
          fa * ((ja.transpose() * u).cwiseAbs().sum() + ca * travel_a) + 0.5 * ca * (va0 * va0 + va1 * va1) +
          fb * ((jb.transpose() * u).cwiseAbs().sum() + cb * travel_b) + 0.5 * cb * (vb0 * vb0 + vb1 * vb1);
      const double padded = bound * (1.0 + 1e-6);  // the search's checks allow 1e-9 relative
      if (demand / padded > worst_ratio) {
        worst_ratio = demand / padded;
        worst = CoopReach{j, demand, padded};
      }
    }
    return worst;
  }
};

std::string reach_message(const CoopReach& r, double T) {
  std::ostringstream m;
  m.precision(3);
  m << "cooperative search: no split exists: at knot " << r.knot << " (t = " << (r.knot - 1) * T
    << " s of the cooperative trajectory) the relative motion needs " << r.demand_m_s2 << " m/s^2, more than the "
    << r.bound_m_s2 << " m/s^2 both arms can give there under their joint "
    << "acceleration limits f (joint-speed terms included); lower vmax or amax, or raise joint_accel_limit";
  return m.str();
}

struct Node {
  Eigen::Vector2d qa, qb;  // joint positions at this knot
  Eigen::Vector2d va, vb;  // Euler velocities of the segment that ends here (3.11)
  double score = 0.0;
  bool shortlisted = true;
};

double max_abs(const Eigen::Vector2d& v) { return std::max(std::abs(v.x()), std::abs(v.y())); }

// A node's state on the search's lattice: robot A's speeds move in steps of f_A T times the grid
// step of k (3.10) and its angles in T times those (3.11), so (knot, angle steps, speed steps) is
// exact; robot B's angles follow from A's by (3.13-3.14), and its speeds from the knot before.
// The subtree of a node depends on that state only, so a state whose subtree ran empty is dead
// on every path that reaches it.
struct LatticeKey {
  long long k, q1, q2, v1, v2;
  bool operator==(const LatticeKey& o) const {
    return k == o.k && q1 == o.q1 && q2 == o.q2 && v1 == o.v1 && v2 == o.v2;
  }
};
struct LatticeHash {
  static std::uint64_t mix(std::uint64_t z) {  // splitmix64's finaliser
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::size_t operator()(const LatticeKey& x) const {
    std::uint64_t h = 0;
    for (long long v : {x.k, x.q1, x.q2, x.v1, x.v2})
      h = mix(h + static_cast<std::uint64_t>(v) + 0x9e3779b97f4a7c15ull);
    return static_cast<std::size_t>(h);
  }
};

// The dead states as an open-addressing set (linear probing, power-of-two capacity, at most half
// full) that probes a dense array of 64-bit hashes and reads a key only on a hash match: the search
// asks it once per candidate, and a node-based std::unordered_set spent about half the search's
// time there on cache misses.
class DeadStates {
 public:
  bool empty() const { return size_ == 0; }
  bool count(const LatticeKey& key) const {
    if (size_ == 0) return false;
    const std::uint64_t h = hash(key);
    for (std::size_t i = h & mask_;; i = (i + 1) & mask_) {
      if (hashes_[i] == 0) return false;
      if (hashes_[i] == h && keys_[i] == key) return true;
    }
  }
  void insert(const LatticeKey& key) {
    if (2 * (size_ + 1) > hashes_.size()) grow();
    if (place(hash(key), key)) ++size_;
  }

 private:
  static std::uint64_t hash(const LatticeKey& key) { return LatticeHash{}(key) | 1u; }  // 0 marks an empty slot
  bool place(std::uint64_t h, const LatticeKey& key) {
    for (std::size_t i = h & mask_;; i = (i + 1) & mask_) {
      if (hashes_[i] == 0) {
        hashes_[i] = h;
        keys_[i] = key;
        return true;
      }
      if (hashes_[i] == h && keys_[i] == key) return false;
    }
  }
  void grow() {
    std::vector<std::uint64_t> old_hashes = std::move(hashes_);
    std::vector<LatticeKey> old_keys = std::move(keys_);
    const std::size_t cap = old_hashes.empty() ? 1024 : 2 * old_hashes.size();
    hashes_.assign(cap, 0);
    keys_.assign(cap, LatticeKey{0, 0, 0, 0, 0});
    mask_ = cap - 1;
    for (std::size_t i = 0; i < old_hashes.size(); ++i)
      if (old_hashes[i] != 0) place(old_hashes[i], old_keys[i]);
  }
  std::vector<std::uint64_t> hashes_;
  std::vector<LatticeKey> keys_;
  std::size_t mask_ = 0, size_ = 0;
};

std::string how_far(int deepest, int needed, double T, long nodes, long folds) {
  std::ostringstream s;
  s << "deepest level " << deepest << " of " << needed << " (t = " << deepest * T << " s of the cooperative "
    << "trajectory), " << nodes << " nodes generated, " << folds << " fold-backs";
  return s.str();
}

}  // namespace

CoopReach cooperative_reach(const CoopSearchInput& in) {
  in.validate();
  const Arm arm_a(in.robot_a), arm_b(in.robot_b);
  const int n_obj = static_cast<int>(in.objective.size());
  const ReachFrom reach{arm_a,
                        arm_b,
                        in.accel_limit_a_rad_s2,
                        in.accel_limit_b_rad_s2,
                        in.segment_time_s,
                        curvature_bound(in.robot_a),
                        curvature_bound(in.robot_b),
                        n_obj + in.hold_segments,
                        in.objective};
  const Eigen::Vector2d qa = arm_a.ik_checked(in.start_m, "[cooperative] start, robot A");
  const Eigen::Vector2d qb = arm_b.ik_checked(in.start_m, "[cooperative] start, robot B");
  return reach(1, qa, qb, 0.0, 0.0, n_obj + in.hold_segments);
}

CoopSearchResult search_cooperative(const CoopSearchInput& in) {
  in.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const Arm arm_a(in.robot_a), arm_b(in.robot_b);
  const double T = in.segment_time_s, fa = in.accel_limit_a_rad_s2, fb = in.accel_limit_b_rad_s2;
  const double ca = curvature_bound(in.robot_a);

  // Knots: 0 is the start at rest, 1 repeats it (the lead-in segment the quartic needs, 3.25), then
  // one knot per segment of the cooperative trajectory, then up to hold_segments holding the end.
  const int n_obj = static_cast<int>(in.objective.size());
  const int k_min = n_obj;                     // first knot at which the trajectory is covered
  const int k_max = n_obj + in.hold_segments;  // last knot allowed
  auto objective_at = [&](int k) -> const Eigen::Vector2d& {
    return in.objective[static_cast<std::size_t>(std::clamp(k - 1, 0, n_obj - 1))];
  };
  const Eigen::Vector2d q0 = objective_at(0);

  // Workspace and singularity checks on the start and on each arm's single-robot path: the split
  // stays between the two, so a locus either arm cannot draw alone near its start is refused.
  arm_a.require_regular(in.start_m, in.min_sin_beta, "[cooperative] start, robot A");
  arm_b.require_regular(in.start_m, in.min_sin_beta, "[cooperative] start, robot B");
  std::vector<Eigen::Vector2d> alone_a, alone_b;
  for (int k = 0; k <= k_min; ++k) {
    const Eigen::Vector2d d = objective_at(k) - q0;
    alone_a.push_back(in.start_m + d);
    alone_b.push_back(in.start_m - d);
  }
  for (std::size_t k = 0; k < alone_a.size(); ++k) {
    arm_a.require_regular(alone_a[k], in.min_sin_beta, "locus drawn by robot A");
    arm_b.require_regular(alone_b[k], in.min_sin_beta, "locus drawn by robot B");
  }

  CoopSearchResult res;
  res.single_accel_a = single_robot_knot_accel(arm_a, alone_a, T);
  res.single_accel_b = single_robot_knot_accel(arm_b, alone_b, T);

  Node root;
  root.qa = arm_a.ik_checked(in.start_m, "[cooperative] start, robot A");
  root.qb = arm_b.ik_checked(in.start_m, "[cooperative] start, robot B");
  root.va.setZero();
  root.vb.setZero();
  const Eigen::Vector2d pa0 = arm_a.fk(root.qa), pb0 = arm_b.fk(root.qb);
  const double elbow_a = in.robot_a.elbow == Elbow::Positive ? 1.0 : -1.0;

  std::vector<double> kgrid(static_cast<std::size_t>(in.grid));
  for (int i = 0; i < in.grid; ++i) kgrid[static_cast<std::size_t>(i)] = -1.0 + 2.0 * i / (in.grid - 1);

  CoopSearchStats& st = res.stats;
  st.levels_needed = k_min - 1;
  const double tol = 1e-9;

  // A necessary condition first: if the objective asks for more relative acceleration somewhere
  // than both arms can give, no split exists and the tree need not be searched.
  const ReachFrom reach{arm_a, arm_b,       fa, fb, T, curvature_bound(in.robot_a), curvature_bound(in.robot_b),
                        k_max, in.objective};
  const CoopReach root_reach = reach(1, root.qa, root.qb, 0.0, 0.0, k_max);
  if (!root_reach.feasible()) throw NoSolution(reach_message(root_reach, T));
  // Per node the same bound, from its own configuration and speeds, over a short window: further
  // ahead the travel terms make it too loose to cut anything, and the window bounds its cost.
  constexpr int kReachWindow = 16;

  // Why candidates were dropped, per knot of the node expanded: an exhausted tree says what closed
  // the level it could not fill.
  enum Drop { kBrakeA, kSingularA, kReachB, kSingularB, kAccelB, kBrakeB, kDrops };
  std::vector<std::array<long, kDrops>> drops(static_cast<std::size_t>(k_max) + 1, std::array<long, kDrops>{});
  auto drop = [&](int k, Drop why) { ++drops[static_cast<std::size_t>(k)][why]; };
  auto why_closed = [&](int deepest) {
    const auto& d = drops[static_cast<std::size_t>(std::min(deepest + 1, k_max))];
    static const char* names[kDrops] = {"robot A could not brake in time",      "robot A at its singularity",
                                        "outside robot B's workspace",          "robot B at its singularity",
                                        "robot B's joint acceleration above f", "robot B could not brake in time"};
    std::ostringstream m;
    m << "; the candidates for knot " << deepest + 2 << " were dropped for: ";
    bool first = true;
    for (int i = 0; i < kDrops; ++i) {
      if (d[static_cast<std::size_t>(i)] == 0) continue;
      m << (first ? "" : ", ") << names[i] << " (" << d[static_cast<std::size_t>(i)] << ")";
      first = false;
    }
    if (first)
      m << (st.pruned_by_bound > 0 ? "none, every node of level " + std::to_string(deepest) +
                                         " was cut by the acceleration bound (no completion exists below it)"
                                   : std::string("none (no node of that level was expanded)"));
    return m.str();
  };

  // Dead states (see LatticeKey): a second path into a state whose subtree ran empty is cut at once.
  const double dv = fa * T * 2.0 / (in.grid - 1), dq = dv * T;
  DeadStates dead;
  auto key_of = [&](const Node& n, int k) {
    return LatticeKey{k, std::llround((n.qa.x() - root.qa.x()) / dq), std::llround((n.qa.y() - root.qa.y()) / dq),
                      std::llround(n.va.x() / dv), std::llround(n.va.y() / dv)};
  };

  // Children of `node` at knot k: the feasible solution space of segment k (Fig. 3.6).
  auto expand = [&](const Node& node, int k, std::vector<Node>& out) {
    out.clear();
    if (k >= k_max) return;
    const Eigen::Vector2d sa =
        res.single_accel_a.row(std::min<Eigen::Index>(k, res.single_accel_a.rows() - 1)).transpose();
    const Eigen::Vector2d sb =
        res.single_accel_b.row(std::min<Eigen::Index>(k, res.single_accel_b.rows() - 1)).transpose();
    const double brake_a = fa * T * (k_max - k) * (1 + tol), brake_b = fb * T * (k_max - k) * (1 + tol);
    const Eigen::Vector2d dq_obj = objective_at(k + 1) - q0;
    // A cheap exact screen before FK and IK: with both arms' next knots written as their Euler
    // predictions plus d (qa + va T + da, qb + vb T + db), (3.15) passes only with |db| <= f_B T^2,
    // and (3.12-3.13) linearised about the predictions give db = Jb^-1 (g + Ja da) up to Taylor
    // remainders of at most C |d|^2 / 2 (curvature_bound). A candidate whose linear db lies beyond the
    // box by more than those remainders cannot pass, and is dropped without its trigonometry.
    const Eigen::Vector2d qa_pred = node.qa + node.va * T, qb_pred = node.qb + node.vb * T;
    const Eigen::Matrix2d ja = planar_jacobian(in.robot_a, qa_pred), jb = planar_jacobian(in.robot_b, qb_pred);
    const double det_b = jb(0, 0) * jb(1, 1) - jb(0, 1) * jb(1, 0);
    const bool screen = std::abs(det_b) > 1e-9;
    Eigen::Matrix2d jb_inv = Eigen::Matrix2d::Zero();
    if (screen) jb_inv << jb(1, 1) / det_b, -jb(0, 1) / det_b, -jb(1, 0) / det_b, jb(0, 0) / det_b;
    const Eigen::Matrix2d m_screen = jb_inv * ja;
    const Eigen::Vector2d c_screen = jb_inv * (pb0 + (arm_a.fk(qa_pred) - pa0) - dq_obj - arm_b.fk(qb_pred));
    const double inv_row = std::max(jb_inv.row(0).norm(), jb_inv.row(1).norm());  // |Jb^-1 r|_inf <= inv_row |r|
    const double box_b = fb * T * T * (1 + tol);
    const double rem_b = 0.5 * curvature_bound(in.robot_b) * box_b * box_b;
    for (double k1 : kgrid) {
      for (double k2 : kgrid) {
        ++st.candidates;
        Node c;
        c.va = node.va + Eigen::Vector2d(fa * k1, fa * k2) * T;  // (3.10)
        if (in.braking_check && max_abs(c.va) > brake_a) {
          drop(k, kBrakeA);
          continue;
        }
        c.qa = node.qa + c.va * T;  // (3.11)
        if (elbow_a * std::sin(c.qa.y()) < in.min_sin_beta) {
          drop(k, kSingularA);
          continue;
        }  // A may not cross its singularity
        if (screen) {
          const Eigen::Vector2d da = Eigen::Vector2d(fa * k1, fa * k2) * T * T;
          const double rem_a = 0.5 * ca * max_abs(da) * max_abs(da);
          if (max_abs(c_screen + m_screen * da) > (box_b + inv_row * (rem_a + rem_b)) * (1 + 1e-7)) {
            drop(k, kAccelB);
            continue;
          }
        }
        const Eigen::Vector2d pa = arm_a.fk(c.qa);  // (3.12)
        // (3.13) with the sign the extraction lost: P_B moves with P_A minus the cooperative step.
        const Eigen::Vector2d pb = pb0 + (pa - pa0) - dq_obj;
        if (!arm_b.ik(pb, c.qb)) {
          drop(k, kReachB);
          continue;
        }  // (3.14)
        if (std::abs(std::sin(c.qb.y())) < in.min_sin_beta) {
          drop(k, kSingularB);
          continue;
        }
        c.vb = (c.qb - node.qb) / T;
        const Eigen::Vector2d ab = (c.vb - node.vb) / T;  // (3.15)
        if (max_abs(ab) > fb * (1 + tol)) {
          drop(k, kAccelB);
          continue;
        }
        if (in.braking_check && max_abs(c.vb) > brake_b) {
          drop(k, kBrakeB);
          continue;
        }
        if (in.shortlist == Shortlist::Prune || in.shortlist == Shortlist::Order) {
          // (3.16): d_a <= m_a + allowance, m_a the single-robot joint acceleration at this knot.
          const Eigen::Vector2d aa(fa * k1, fa * k2);
          const bool keep = (aa.cwiseAbs() - sa.cwiseAbs()).maxCoeff() <= in.allowance_rad_s2 &&
                            (ab.cwiseAbs() - sb.cwiseAbs()).maxCoeff() <= in.allowance_rad_s2;
          if (!keep) {
            ++st.shortlisted_out;
            if (in.shortlist == Shortlist::Prune) continue;
            c.shortlisted = false;
          }
        }
        if (!dead.empty() && dead.count(key_of(c, k + 1))) {
          ++st.pruned_as_explored;
          continue;
        }
        const double sa_max = max_abs(c.va), sb_max = max_abs(c.vb);
        c.score = std::abs(sa_max - sb_max) + in.tie_break * (sa_max + sb_max);  // (3.8) plus the tie-break
        // Leaving B slack keeps later segments open: B absorbs whatever A's grid step cannot.
        if (in.shortlist == Shortlist::Margin) c.score += in.margin_weight * max_abs(ab) / fb;
        out.push_back(c);
      }
    }
    std::sort(out.begin(), out.end(), [](const Node& x, const Node& y) {
      if (x.shortlisted != y.shortlisted) return x.shortlisted;
      return x.score < y.score;
    });
    st.nodes_generated += static_cast<long>(out.size());
  };

  auto at_rest = [&](const Node& n) {
    return max_abs(n.va) <= fa * T * (1 + tol) && max_abs(n.vb) <= fb * T * (1 + tol);
  };

  // Depth-first over levels: each level holds the children of the chosen node of the level above,
  // best first (Fig. 3.4 i-ii); a node without children is deleted and the next best tried (iii);
  // a level that runs empty deletes its parent and folds back one level.
  std::vector<std::vector<Node>> levels;
  std::vector<std::size_t> cursor;
  levels.push_back({root});
  cursor.push_back(0);
  std::vector<Node> children;
  bool done = false;
  while (!done) {
    const int L = static_cast<int>(levels.size()) - 1;
    const int k = L + 1;  // knot of this level
    const Node& node = levels.back()[cursor.back()];
    if (k >= k_min && at_rest(node)) {
      done = true;
      break;
    }
    ++st.expansions;
    if ((st.expansions & 255) == 0) {
      check_interrupt();  // Ctrl-C (interrupt.hpp)
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (in.progress) in.progress(st.deepest_level, st.levels_needed, st.nodes_generated);
      if (el > in.time_budget_s) {
        std::ostringstream m;
        m << "cooperative search: time budget of " << in.time_budget_s << " s ran out; "
          << how_far(st.deepest_level, st.levels_needed, T, st.nodes_generated, st.fold_backs)
          << why_closed(st.deepest_level);
        throw NoSolution(m.str());
      }
    }
    if (st.nodes_generated > in.node_budget)
      throw NoSolution("cooperative search: node budget of " + std::to_string(in.node_budget) + " ran out; " +
                       how_far(st.deepest_level, st.levels_needed, T, st.nodes_generated, st.fold_backs) +
                       why_closed(st.deepest_level));
    if (L > 0 && dead.count(key_of(node, k))) {
      children.clear();  // a sibling generated before another path found this state dead
      ++st.pruned_as_explored;
    } else if (L > 0 && !reach(k, node.qa, node.qb, max_abs(node.va), max_abs(node.vb), k + kReachWindow).feasible()) {
      children.clear();  // no completion exists below this node
      ++st.pruned_by_bound;
    } else {
      expand(node, k, children);
    }
    if (!children.empty()) {
      levels.push_back(children);
      cursor.push_back(0);
      st.deepest_level = std::max(st.deepest_level, L + 1);
      continue;
    }
    ++st.nodes_deleted;
    dead.insert(key_of(levels.back()[cursor.back()], k));
    while (true) {
      if (++cursor.back() < levels.back().size()) break;
      if (levels.size() == 1)
        throw NoSolution(
            "cooperative search: the state tree is exhausted (the limits admit no split at this "
            "grid); " +
            how_far(st.deepest_level, st.levels_needed, T, st.nodes_generated, st.fold_backs) +
            why_closed(st.deepest_level));
      levels.pop_back();
      cursor.pop_back();
      ++st.fold_backs;
      ++st.nodes_deleted;  // the parent that produced the empty level
      dead.insert(key_of(levels.back()[cursor.back()], static_cast<int>(levels.size())));
    }
  }

  const int n_knots = static_cast<int>(levels.size()) + 1;  // knot 0 plus one per level
  res.knots_a.resize(n_knots, 2);
  res.knots_b.resize(n_knots, 2);
  res.objective.resize(n_knots, 2);
  res.knots_a.row(0) = root.qa.transpose();
  res.knots_b.row(0) = root.qb.transpose();
  double z_sum = 0.0;
  for (std::size_t L = 0; L < levels.size(); ++L) {
    const Node& n = levels[L][cursor[L]];
    res.knots_a.row(static_cast<Eigen::Index>(L) + 1) = n.qa.transpose();
    res.knots_b.row(static_cast<Eigen::Index>(L) + 1) = n.qb.transpose();
    res.max_speed_a_rad_s = std::max(res.max_speed_a_rad_s, max_abs(n.va));
    res.max_speed_b_rad_s = std::max(res.max_speed_b_rad_s, max_abs(n.vb));
    z_sum += std::abs(max_abs(n.va) - max_abs(n.vb));
  }
  for (int k = 0; k < n_knots; ++k) res.objective.row(k) = objective_at(k).transpose();
  res.hold_segments_used = n_knots - 1 - k_min;
  {
    CoopHold& h = res.hold;
    h.segments = res.hold_segments_used;
    const Node& end = levels[static_cast<std::size_t>(k_min - 1)][cursor[static_cast<std::size_t>(k_min - 1)]];
    h.end_speed_a_rad_s = max_abs(end.va);
    h.end_speed_b_rad_s = max_abs(end.vb);
    h.stop_speed_a_rad_s = fa * T;
    h.stop_speed_b_rad_s = fb * T;
    std::ostringstream m;
    m.precision(3);
    const bool a_fast = h.end_speed_a_rad_s > h.stop_speed_a_rad_s * (1 + tol);
    const bool b_fast = h.end_speed_b_rad_s > h.stop_speed_b_rad_s * (1 + tol);
    if (h.segments == 0) {
      m << "no hold: when the cooperative trajectory ends, both arms' joints are slow enough to stop within one "
        << "segment (A " << h.end_speed_a_rad_s << " rad/s, B " << h.end_speed_b_rad_s
        << " rad/s; f T = " << h.stop_speed_a_rad_s << " and " << h.stop_speed_b_rad_s << " rad/s)";
    } else {
      m << "when the cooperative trajectory ends, ";
      if (a_fast) m << "robot A's joints still move at up to " << h.end_speed_a_rad_s << " rad/s";
      if (a_fast && b_fast) m << " and ";
      if (b_fast) m << "robot B's at up to " << h.end_speed_b_rad_s << " rad/s";
      m << ", more than the f T = " << (a_fast ? h.stop_speed_a_rad_s : h.stop_speed_b_rad_s)
        << " rad/s one segment can stop (the time law ends at rest only for the relative motion, and "
        << "the arms share a common drift): both arms hold the relative end point for " << h.segments << " segment"
        << (h.segments == 1 ? "" : "s") << " (" << h.segments * T << " s) while they brake together";
    }
    h.reason = m.str();
  }
  res.fairness_rad_s = std::abs(res.max_speed_a_rad_s - res.max_speed_b_rad_s);  // (3.8) on the whole plan
  res.mean_segment_z_rad_s = levels.size() > 1 ? z_sum / static_cast<double>(levels.size() - 1) : 0.0;
  auto knot_accel = [&](const Eigen::MatrixXd& q) {
    Eigen::Vector2d m(0, 0);
    for (int k = 1; k < n_knots; ++k) {
      const Eigen::Vector2d prev =
          k >= 2 ? Eigen::Vector2d((q.row(k - 1) - q.row(k - 2)).transpose()) : Eigen::Vector2d::Zero();
      const Eigen::Vector2d cur = (q.row(k) - q.row(k - 1)).transpose();
      m = m.cwiseMax(((cur - prev) / (T * T)).cwiseAbs());
    }
    const Eigen::Vector2d last = (q.row(n_knots - 1) - q.row(n_knots - 2)).transpose();
    return Eigen::Vector2d(m.cwiseMax((last / (T * T)).cwiseAbs()));
  };
  res.max_knot_accel_a = knot_accel(res.knots_a);
  res.max_knot_accel_b = knot_accel(res.knots_b);
  st.search_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (in.progress) in.progress(st.deepest_level, st.levels_needed, st.nodes_generated);
  return res;
}

}  // namespace servotraj
