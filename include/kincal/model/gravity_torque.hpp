// kincal: the static torque gravity puts on each joint, from the masses the chain carries.
//
// A joint whose gearing is elastic (a harmonic drive, a belt) deflects under the torque it
// holds: the link sits at q + c * tau(q), not at the q its encoder reads, with c the joint's
// compliance (rad/(N m)). Gravity is the torque it always holds. This is the static torque of
// the link masses about each joint axis, for a chain whose bodies are point masses at their
// centres of mass (the rotational inertia plays no part in a static torque):
//
// Example:
//   GravityModel gravity = readUrdfGravity("panda_inertial.urdf", import_options);
//   Eigen::VectorXd tau_Nm = gravityJointTorques(model, gravity, q);   // jointCount values
//
// The torque is the one gravity exerts on the joint (N m; N for a prismatic joint), positive
// about the joint's positive direction: a joint that gives way deflects by +c * tau.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kincal/model/joint_error_term.hpp"
#include "kincal/model/kinematic_model.hpp"

namespace kincal {

/// The masses a chain carries and the gravity they are in.
struct GravityModel {
  std::vector<LinkMass> masses;
  /// Gravitational acceleration in the model's world frame (m/s^2); the default is a robot
  /// standing upright, its world z axis up.
  Eigen::Vector3d gravity_world_m_s2 = Eigen::Vector3d(0.0, 0.0, -9.80665);
  /// Throws InputError unless every frame is a chain index (or -1), every mass is finite and
  /// non-negative, every centre of mass finite, and the gravity vector finite.
  void validate(const KinematicModel& model) const;
  /// True when no mass is given.
  bool empty() const { return masses.empty(); }
};

/// Static gravity torque on every joint (size jointCount; N m, or N for a prismatic joint) for
/// joint values `q`, with the chain at nominal + `error` (empty: nominal). The torque of joint j
/// sums, over the bodies beyond j, the moment of m g about j's axis; it is the negative
/// derivative of the potential energy, tau_j = sum_b m_b g . dp_b/dq_j.
Eigen::VectorXd gravityJointTorques(const KinematicModel& model, const GravityModel& gravity,
                                    const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& error = Eigen::VectorXd());

/// Potential energy of the bodies (J) for joint values `q`: -sum_b m_b g . p_b (p_b in m).
double gravityPotentialEnergy(const KinematicModel& model, const GravityModel& gravity,
                              const Eigen::VectorXd& q,
                              const Eigen::VectorXd& error = Eigen::VectorXd());

}  // namespace kincal
