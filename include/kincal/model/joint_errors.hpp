// kincal: pose-dependent joint errors as parameters of a robot model.
//
// The rigid model reads joint j at the encoder's value q_j. A model with joint error terms
// (joint_error_term.hpp) reads it at
//     q_j + delta_q_j(q),   delta_q_j(q) = sum over the terms k of joint j of beta_k b_k(q) / s_k,
// everywhere the chain is evaluated: forward kinematics, the identification Jacobian, the
// calibration, simulation and the inverse kinematics of compensation. Each coefficient beta_k
// is an error parameter like any other, the value of a chain transform marked with the term's
// index, so that the analysis, the selection, the uncertainty and the model file treat
// geometry and joint errors alike. The basis b_k is evaluated at the rigid geometry of the same
// parameter vector (nominal + error) and at the joint values as read, so that a model with its
// corrections applied (withCorrections) gives exactly what the model and its errors gave.
//
// Three families (joint_error_basis.hpp says what each function is):
//  - kGravityRegressor: the deflection of an elastic joint under gravity, without known masses;
//    the coefficients are compliance x mass moment products. The columns of one joint that
//    are combinations of its others at every pose are left out when the terms are added.
//  - kGravityKnownMasses: one compliance per joint, the torque from the model's masses.
//  - kHarmonic: sin/cos of orders 1 and 2 (or the orders asked) of each revolute joint's value.
//
// Example:
//   JointErrorRequest request;
//   request.families = {JointErrorFamily::kGravityRegressor, JointErrorFamily::kHarmonic};
//   KinematicModel with_terms = withJointErrorTerms(model, request, configurations(data));
//   Eigen::VectorXd beta = Eigen::VectorXd::Zero(parameterCount(with_terms));  // mm, rad
//   Eigen::VectorXd q_actual = effectiveJointValues(with_terms, q, beta);     // q: as read
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kincal/model/kinematic_model.hpp"

namespace kincal {

/// Standard gravity (m/s^2).
constexpr double kStandardGravity_m_s2 = 9.80665;

/// Which terms to add, and the prior width of each family.
struct JointErrorRequest {
  std::vector<JointErrorFamily> families;
  std::vector<int> harmonic_orders = {1, 2};  ///< kHarmonic: the orders (each >= 1)
  /// Gravity in the robot's base frame (m/s^2): -z by default (an arm standing upright).
  Eigen::Vector3d gravity_base_m_s2 = Eigen::Vector3d(0.0, 0.0, -9.80665);
  /// kGravityKnownMasses: the masses whose torque the joints give way under.
  std::vector<LinkMass> masses;
  /// Prior widths of the coefficients, as the joint's error at the term's scale (rad): a
  /// deflection of 1 mrad at the largest gravity torque, 0.2 mrad for a harmonic. A prismatic
  /// joint's gravity term gets `prismatic_gravity_prior_mm`.
  double gravity_prior_rad = 1e-3;
  double harmonic_prior_rad = 2e-4;
  double prismatic_gravity_prior_mm = 0.05;
  /// Poses drawn within the joint limits to find the scales and the redundant regressor
  /// columns, besides the configurations given.
  int sample_poses = 256;
};

/// True when the model has joint error terms.
inline bool hasJointErrors(const KinematicModel& model) { return !model.joint_errors.empty(); }

/// The chain indices of the model's joint error coefficients, in term order (all of them, or
/// those of `family`).
std::vector<int> jointErrorParameters(const KinematicModel& model);
std::vector<int> jointErrorParameters(const KinematicModel& model, JointErrorFamily family);

/// `candidates` (chain indices) without the joint error coefficients: the geometry's.
std::vector<int> geometryCandidates(const KinematicModel& model,
                                    const std::vector<int>& candidates);

/// The families the model has terms of, in the order of their first term.
std::vector<JointErrorFamily> jointErrorFamilies(const KinematicModel& model);

/// `model` with the terms of `request` added: a row "joint_errors.<family>" at the end of the
/// chain for each family, of coefficients starting at zero, free by default, with the family's
/// prior width. The scales are the largest |b| over `configurations` and the sample poses.
/// A term that vanishes at every pose (gravity about a vertical axis) is not added, nor a
/// regressor column that is a combination of its joint's others. Throws InputError when the
/// model has terms of a family asked again, on a bad order, or on known masses without masses.
KinematicModel withJointErrorTerms(const KinematicModel& model, const JointErrorRequest& request,
                                   const std::vector<Eigen::VectorXd>& configurations);

/// `model` without the joint error terms (the geometry alone), and `error` cut to match when
/// given. The transforms keep their order.
KinematicModel withoutJointErrorTerms(const KinematicModel& model,
                                      Eigen::VectorXd* error = nullptr);

/// `model` without the terms of `families` (the others keep their values and order).
KinematicModel withoutJointErrorFamilies(const KinematicModel& model,
                                         const std::vector<JointErrorFamily>& families);

/// The joint errors delta_q (size jointCount; rad or mm) at joint values `q`, with the
/// parameters at nominal + `error` (empty: nominal). When `d_delta_dq` is not null it receives
/// d delta_q / d q (jointCount x jointCount). Zero, without evaluating a basis, when every
/// coefficient is zero. When `scaled_basis` is not null it receives scaledJointErrorBasis, from
/// the same evaluation.
Eigen::VectorXd jointErrorsAt(const KinematicModel& model, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& error = Eigen::VectorXd(),
                              Eigen::MatrixXd* d_delta_dq = nullptr,
                              Eigen::VectorXd* scaled_basis = nullptr);

/// q + jointErrorsAt(model, q, error): the joint values the rigid chain is evaluated at.
Eigen::VectorXd effectiveJointValues(const KinematicModel& model, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& error = Eigen::VectorXd());

/// Each term's basis value b_k(q) / s_k (size terms), at nominal + `error`.
Eigen::VectorXd scaledJointErrorBasis(const KinematicModel& model, const Eigen::VectorXd& q,
                                      const Eigen::VectorXd& error = Eigen::VectorXd());

/// Throws InputError unless the terms fit the model: every term has exactly one coefficient
/// transform, of its joint's motion, and a positive finite scale (validateModel calls it).
void validateJointErrors(const KinematicModel& model);

}  // namespace kincal
