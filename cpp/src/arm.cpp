#include "servotraj/arm.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <cmath>
#include <sstream>

#include "servotraj/errors.hpp"
#include "servotraj/text.hpp"

namespace servotraj {

namespace {
std::string fmt_point(const Eigen::Vector2d& p) { return point_text(p, 6, "m"); }
}  // namespace

void ArmParams::validate(const std::string& name) const {
  require_positive((name + " links[0]").c_str(), l2_m);
  require_positive((name + " links[1]").c_str(), l3_m);
  require_finite((name + " base[0]").c_str(), base_m.x());
  require_finite((name + " base[1]").c_str(), base_m.y());
}

ArmParams performer_mk2() { return ArmParams{0.27, 0.23, {0.0, 0.0}, false, Elbow::Positive}; }
ArmParams performer_mk3() { return ArmParams{0.25, 0.215, {0.50, 0.0}, true, Elbow::Positive}; }

struct Arm::Kdl {
  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainIkSolverPos_LMA ik;
  static KDL::Chain build(const ArmParams& p) {
    KDL::Chain c;
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), KDL::Frame(KDL::Vector(p.base_m.x(), p.base_m.y(), 0))));
    // (3.12) measures angles from +y towards +x, i.e. clockwise: a rotation about -z. Mirroring
    // (3.1) flips the arm's x axis, which turns that into a rotation about +z in the common frame.
    const double scale = p.mirrored ? 1.0 : -1.0;
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ, scale), KDL::Frame(KDL::Vector(0, p.l2_m, 0))));
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ, scale), KDL::Frame(KDL::Vector(0, p.l3_m, 0))));
    return c;
  }
  static Eigen::Matrix<double, 6, 1> planar_weights() {
    Eigen::Matrix<double, 6, 1> w;
    w << 1, 1, 0, 0, 0, 0;  // only X and Y are constrained for a planar arm
    return w;
  }
  explicit Kdl(const ArmParams& p)
      : chain(build(p)), fk(chain), jac(chain), ik(chain, planar_weights(), 1e-12, 500, 1e-15) {}
};

Arm::Arm(const ArmParams& params) : params_(params) {
  params_.validate();
  kdl_ = std::make_unique<Kdl>(params_);
}
Arm::Arm(const Arm& other) : params_(other.params_), kdl_(std::make_unique<Kdl>(other.params_)) {}
Arm& Arm::operator=(const Arm& other) {
  if (this != &other) {
    params_ = other.params_;
    kdl_ = std::make_unique<Kdl>(params_);
  }
  return *this;
}
Arm::~Arm() = default;

Eigen::Vector2d Arm::fk_local(const Eigen::Vector2d& q) const {
  const double a = q.x(), ab = q.x() + q.y();
  return {params_.l2_m * std::sin(a) + params_.l3_m * std::sin(ab),  // (3.12)
          params_.l2_m * std::cos(a) + params_.l3_m * std::cos(ab)};
}

Eigen::Vector2d Arm::to_common(const Eigen::Vector2d& p) const {
  return {params_.base_m.x() + (params_.mirrored ? -p.x() : p.x()), params_.base_m.y() + p.y()};  // (3.1)
}
Eigen::Vector2d Arm::to_local(const Eigen::Vector2d& p) const {
  const double dx = p.x() - params_.base_m.x();
  return {params_.mirrored ? -dx : dx, p.y() - params_.base_m.y()};
}

Eigen::Vector2d Arm::fk(const Eigen::Vector2d& q) const { return to_common(fk_local(q)); }

Eigen::Vector2d Arm::fk_kdl(const Eigen::Vector2d& q) const {
  KDL::JntArray j(2);
  j(0) = q.x();
  j(1) = q.y();
  KDL::Frame f;
  kdl_->fk.JntToCart(j, f);
  return {f.p.x(), f.p.y()};
}

Eigen::Matrix2d Arm::jacobian(const Eigen::Vector2d& q) const {
  KDL::JntArray j(2);
  j(0) = q.x();
  j(1) = q.y();
  KDL::Jacobian J(2);
  kdl_->jac.JntToJac(j, J);
  Eigen::Matrix2d out;
  out << J(0, 0), J(0, 1), J(1, 0), J(1, 1);
  return out;
}

bool Arm::ik(const Eigen::Vector2d& p_common, Eigen::Vector2d& q) const {
  const Eigen::Vector2d p = to_local(p_common);
  const double l2 = params_.l2_m, l3 = params_.l3_m;
  const double c = (p.squaredNorm() - l2 * l2 - l3 * l3) / (2 * l2 * l3);  // (3.14), cos(beta)
  if (!(c >= -1.0 && c <= 1.0)) return false;
  const double s = (params_.elbow == Elbow::Positive ? 1.0 : -1.0) * std::sqrt(1.0 - c * c);
  const double beta = std::atan2(s, c);
  // (3.14) in its asin form holds only for y > 0 and l2 + l3 cos(beta) >= 0; atan2 holds everywhere.
  const double alpha = std::atan2(p.x(), p.y()) - std::atan2(l3 * s, l2 + l3 * c);
  q = {alpha, beta};
  return true;
}

Eigen::Vector2d Arm::ik_checked(const Eigen::Vector2d& p_common, const std::string& what) const {
  Eigen::Vector2d q;
  if (!ik(p_common, q)) {
    const Eigen::Vector2d r = workspace_radii();
    std::ostringstream s;
    s << what << ": point " << fmt_point(p_common) << " is outside the workspace (distance "
      << to_local(p_common).norm() << " m from the base, reach " << r.x() << " to " << r.y() << " m)";
    throw InvalidInput(s.str());
  }
  return q;
}

Eigen::Vector2d Arm::ik_kdl(const Eigen::Vector2d& p_common, const Eigen::Vector2d& q_init) const {
  KDL::JntArray in(2), out(2);
  in(0) = q_init.x();
  in(1) = q_init.y();
  const KDL::Frame target(KDL::Vector(p_common.x(), p_common.y(), 0));
  const int rc = kdl_->ik.CartToJnt(in, target, out);
  if (rc < 0) throw NoSolution("KDL LMA IK did not converge for " + fmt_point(p_common));
  return {out(0), out(1)};
}

double Arm::manipulability(const Eigen::Vector2d& p_common) const {
  Eigen::Vector2d q;
  if (!ik(p_common, q)) return -1.0;
  return std::abs(std::sin(q.y()));
}

Eigen::Vector2d Arm::workspace_radii() const {
  return {std::abs(params_.l2_m - params_.l3_m), params_.l2_m + params_.l3_m};
}

void Arm::require_regular(const Eigen::Vector2d& p_common, double min_sin_beta, const std::string& what) const {
  ik_checked(p_common, what);
  const double m = manipulability(p_common);
  if (m < min_sin_beta) {
    std::ostringstream s;
    s << what << ": point " << fmt_point(p_common) << " is at a singularity (|sin(beta)| = " << m << " < "
      << min_sin_beta << ": the arm is stretched out or folded back)";
    throw InvalidInput(s.str());
  }
}

}  // namespace servotraj
