// kincal: the terms of a pose-dependent joint error, as a robot model holds them.
//
// A joint does not sit exactly at the value its encoder reads: it gives way under the torque
// gravity puts on it, and its gearing and encoder add errors that repeat with its angle. kincal
// writes the error of joint j as delta_q_j(q) = sum_k beta_k b_k(q) / s_k: known functions
// b_k of the joint values (joint_error_basis.hpp) with unknown coefficients beta_k, identified
// like the geometry. Each coefficient is an error parameter of the model, an elementary
// transform of the chain whose `term` is k (joint_errors.hpp); s_k, the term's scale, is the
// largest |b_k| over a set of poses, so that beta_k reads as the joint's error at the worst of
// them (rad, or mm for a prismatic joint).
//
// Example:
//   JointErrorTerm term;                         // the cosine of joint 2's angle, first order
//   term.joint = 1;
//   term.family = JointErrorFamily::kHarmonic;
//   term.sine = false;
//   term.name = "j2.h1c";
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace kincal {

/// The kind of a joint error basis function.
enum class JointErrorFamily {
  kHarmonic,           ///< sin(n q_j) or cos(n q_j) (dimensionless)
  kGravityRegressor,   ///< one column of the gravity regressor (N m/kg or N/kg)
  kGravityKnownMasses  ///< the gravity torque of the model's known masses (N m, or N)
};

/// One basis function b(q) of the error of joint `joint`.
struct JointErrorTerm {
  int joint = 0;  ///< index into KinematicModel::joints whose value the term corrects
  JointErrorFamily family = JointErrorFamily::kHarmonic;
  int order = 1;     ///< harmonic order n >= 1 (kHarmonic only)
  bool sine = true;  ///< sin(n q_j) when true, cos(n q_j) when false (kHarmonic only)
  int link = -1;     ///< kGravityRegressor: chain index of body i's frame (a joint transform)
  int moment = 0;    ///< kGravityRegressor: 0 the mass, 1..3 the mass moment m c_x .. m c_z
  std::string name;  ///< "j2.h1s", "j2.g.j4.m", "j2.g.j4.mcx", "j2.g"
  /// The term's scale s (units of b): the model's joint error is beta * b(q) / s, so that the
  /// coefficient beta is in rad (mm) at the pose where |b| = s.
  double scale = 1.0;
};

/// A body fixed to one frame of the chain, reduced to its mass at its centre of mass.
struct LinkMass {
  std::string link;  ///< the body's name, for messages ("panda_link3")
  /// Index of the chain transform after which the body is fixed: it moves with every joint up to
  /// and including that transform. -1: fixed to the world frame (it loads no joint).
  int frame = -1;
  double mass_kg = 0.0;
  Eigen::Vector3d com_mm = Eigen::Vector3d::Zero();  ///< centre of mass in that frame (mm)
};

/// The pose-dependent joint errors of a model: the terms, and the gravity they are in.
struct JointErrorModel {
  /// Term k's coefficient is the chain transform whose `term` is k.
  std::vector<JointErrorTerm> terms;
  /// Gravitational acceleration in the robot's base frame (m/s^2): the frame after the chain's
  /// row "base", or the world frame when there is none. A registered world frame turns the
  /// base row, not this vector; the default is an arm standing upright.
  Eigen::Vector3d gravity_base_m_s2 = Eigen::Vector3d(0.0, 0.0, -9.80665);
  /// The masses the known-mass terms (kGravityKnownMasses) take the torque of.
  std::vector<LinkMass> masses;

  bool empty() const { return terms.empty(); }
};

/// "harmonic", "gravity" or "known-masses".
const char* jointErrorFamilyName(JointErrorFamily family);

}  // namespace kincal
