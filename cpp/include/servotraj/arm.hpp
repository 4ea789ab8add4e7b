#pragma once
//! \file arm.hpp
//! A planar two-link arm (thesis Fig. 3.2) as a KDL chain, with a closed-form IK for inner loops.

#include <Eigen/Core>
#include <memory>
#include <string>

namespace servotraj {

//! Which of the two IK branches the arm keeps: the sign of the elbow angle beta.
enum class Elbow {
  Positive,  //!< beta > 0
  Negative   //!< beta < 0
};

//! Geometry of one arm. Angles are measured from the arm's own +y axis (3.12):
//! x = l2 sin(alpha) + l3 sin(alpha + beta), y = l2 cos(alpha) + l3 cos(alpha + beta).
struct ArmParams {
  double l2_m = 0.27;                //!< first link length (m)
  double l3_m = 0.23;                //!< second link length (m)
  Eigen::Vector2d base_m{0.0, 0.0};  //!< base (joint 1) in the common frame (m)
  bool mirrored = false;             //!< the arm's x axis points along the common -X (robot B, 3.1)
  Elbow elbow = Elbow::Positive;     //!< IK branch kept by ik()
  //! Throws InvalidInput unless the links are positive and the base is finite; `name` prefixes the message.
  void validate(const std::string& name = "arm") const;
};

//! Performer MK2 of Table 3.1 (robot A): links 0.27 m and 0.23 m, base at the origin.
ArmParams performer_mk2();
//! Performer MK3 of Table 3.1 (robot B): links 0.25 m and 0.215 m, mirrored, base at (0.5, 0) m.
ArmParams performer_mk3();

//! A planar two-link arm: forward kinematics and Jacobian through KDL, closed-form IK (3.14).
class Arm {
 public:
  //! Builds the KDL chain; throws InvalidInput for a bad geometry.
  explicit Arm(const ArmParams& params);
  //! Copies by rebuilding the KDL chain and its solvers.
  Arm(const Arm& other);
  //! Copy-assigns by rebuilding the KDL chain and its solvers.
  Arm& operator=(const Arm& other);
  //! Releases the KDL chain.
  ~Arm();

  //! The geometry the arm was built from.
  const ArmParams& params() const { return params_; }

  //! End effector in the arm's own frame by (3.12), closed form (m).
  Eigen::Vector2d fk_local(const Eigen::Vector2d& q_rad) const;
  //! End effector in the common frame, closed form (3.1, 3.12) (m).
  Eigen::Vector2d fk(const Eigen::Vector2d& q_rad) const;
  //! End effector in the common frame through the KDL chain (m).
  Eigen::Vector2d fk_kdl(const Eigen::Vector2d& q_rad) const;
  //! Jacobian d(X, Y)/d(alpha, beta) in the common frame through KDL (m/rad).
  Eigen::Matrix2d jacobian(const Eigen::Vector2d& q_rad) const;

  //! Common frame -> the arm's own frame (undoes the base offset and the mirroring).
  Eigen::Vector2d to_local(const Eigen::Vector2d& p_common) const;
  //! The arm's own frame -> common frame.
  Eigen::Vector2d to_common(const Eigen::Vector2d& p_local) const;

  //! Closed-form IK (3.14) with atan2, on the configured elbow branch; false if unreachable.
  //! It does not throw, so the search can call it for every candidate.
  bool ik(const Eigen::Vector2d& p_common, Eigen::Vector2d& q_rad) const;
  //! Closed-form IK that throws InvalidInput naming `what` when p is outside the workspace.
  Eigen::Vector2d ik_checked(const Eigen::Vector2d& p_common, const std::string& what) const;
  //! KDL's Levenberg-Marquardt IK from `q_init`, for cross-checks (slow: microseconds per call).
  Eigen::Vector2d ik_kdl(const Eigen::Vector2d& p_common, const Eigen::Vector2d& q_init) const;

  //! |sin(beta)| at the IK solution of p, 0 at the workspace boundary (singular); -1 if unreachable.
  double manipulability(const Eigen::Vector2d& p_common) const;
  //! Inner and outer workspace radii |l2 - l3| and l2 + l3 (m).
  Eigen::Vector2d workspace_radii() const;
  //! Throws InvalidInput naming `what` unless p is reachable with |sin(beta)| >= min_sin_beta.
  void require_regular(const Eigen::Vector2d& p_common, double min_sin_beta, const std::string& what) const;

 private:
  struct Kdl;
  ArmParams params_;
  std::unique_ptr<Kdl> kdl_;
};

}  // namespace servotraj
