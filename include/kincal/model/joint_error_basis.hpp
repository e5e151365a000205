// kincal: basis functions of pose-dependent joint errors, delta_q_j(q) = sum_k beta_k b_k(q).
//
// A joint does not sit exactly at the value its encoder reads. Part of the difference depends on
// the pose, and is written here as a linear combination of known functions of the joint values,
// b_k(q), with unknown coefficients beta_k to identify from measurements. Each basis function
// belongs to one joint j; the error of joint j is the sum over its terms (rad, or mm for a
// prismatic joint). Three families:
//
// 1. Harmonics of the joint's own value: sin(n q_j) and cos(n q_j). Order 1 is an encoder
//    mounted off the axis of the shaft it reads (eccentricity), order 2 an elliptic bearing or
//    the cyclic error of a gear; users may add orders. Revolute joints only.
//
// 2. Gravity deflection without known masses (the gravity regressor). An elastic joint gives way
//    by its compliance k_j times the static torque it holds, delta_q_j = k_j tau_j. A point mass
//    m at world position p = o_i + R_i c on body i (c its centre of mass in the body's frame)
//    loads a revolute joint j beyond which it sits, with unit axis z_j through o_j, with
//        tau_j = m g . (z_j x (p - o_j)) = m (o_i - o_j) . (g x z_j) + (m c) . R_i^T (g x z_j),
//    the torque of the force m g about the axis (the same definition as gravityJointTorques:
//    tau_j = sum_b m_b g . dp_b/dq_j). The torque is linear in the body's mass moments
//    (m, m c_x, m c_y, m c_z), with coefficients given by the kinematics alone, so that
//    delta_q_j is linear in the unknown products beta = k_j (m, m c): the basis functions of
//    joint j are the four regressor columns (o_i - o_j) . (g x z_j) and the three components of
//    R_i^T (g x z_j), for every body i the joint moves. Body i is the rigid body after joint i:
//    its frame is the chain frame after joint i's own transform (the axis z_i, through its
//    origin o_i), and it carries every mass fixed to a frame up to the next joint. For a
//    prismatic joint the torque is the force along the axis, tau_j = m g . z_j, the same for
//    every body: one term, whose coefficient is the compliance times the total mass beyond j.
//    Two columns of a revolute joint's own body vanish identically (the mass at the axis' origin
//    and the moment along the axis) and are left out; the others may still be linearly
//    dependent (the base parameters of the dynamics literature): identifiability is decided by
//    the Jacobian of a calibration, not here. A joint whose axis is parallel to gravity (the
//    first axis of an upright arm) holds no torque: all its columns are zero at every pose.
//
// 3. Gravity deflection with known masses: one term per joint, b_j(q) = tau_j(q) of a
//    GravityModel (gravityJointTorques), whose coefficient is the joint's compliance.
//
// Units: lengths in m inside the torques, mass moments in kg and kg m; regressor columns in
// N m/kg (moment 0, and every prismatic column: N/kg) and N/kg (moments 1..3), known-mass columns
// in N m (N). Every function uses the nominal geometry (no parameter errors) and the gravity of
// the GravityModel passed (by default -z of the world frame, 9.80665 m/s^2).
//
// Example:
//   GravityModel gravity;                        // no masses: gravity along -z of the world
//   std::vector<JointErrorTerm> terms = harmonicTerms(model);
//   std::vector<JointErrorTerm> more = gravityRegressorTerms(model);
//   terms.insert(terms.end(), more.begin(), more.end());
//   Eigen::MatrixXd J_basis_q;
//   Eigen::VectorXd b = jointErrorBasis(model, terms, q, gravity, &J_basis_q);
//   Eigen::VectorXd scale = termScales(model, terms, qs, gravity);  // max |b_k| over the poses
//   Eigen::VectorXd beta = Eigen::VectorXd::Zero(b.size());
//   Eigen::VectorXd dq = jointErrorDeflection(model, terms, beta, q, gravity);
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kincal/model/gravity_torque.hpp"
#include "kincal/model/joint_error_term.hpp"
#include "kincal/model/kinematic_model.hpp"

namespace kincal {

/// Sine and cosine of each order in `orders` (each >= 1, no repeats) for every revolute joint,
/// joint by joint: "<joint>.h<n>s", "<joint>.h<n>c". Throws InputError on a bad order.
std::vector<JointErrorTerm> harmonicTerms(const KinematicModel& model,
                                          const std::vector<int>& orders = {1, 2});

/// The gravity regressor columns of every joint: for a revolute joint j and every body i it
/// moves (in chain order, j's own body first), "<j>.g.<i>.m" and "<j>.g.<i>.mcx/mcy/mcz" (bodies
/// named by their joint), without the two columns of j's own body that vanish identically; for a
/// prismatic joint the single column "<j>.g.<j>.m" (coefficient: the total mass beyond j).
std::vector<JointErrorTerm> gravityRegressorTerms(const KinematicModel& model);

/// One known-mass term per joint, "<joint>.g".
std::vector<JointErrorTerm> knownMassTerms(const KinematicModel& model);

/// Throws InputError unless every term fits the model: a joint index in range, a harmonic of a
/// revolute joint with order >= 1, a regressor column on the frame of a joint transform at or
/// beyond the term's joint with moment 0..3 (only 0 for a prismatic joint), no two equal names.
void validateJointErrorTerms(const KinematicModel& model, const std::vector<JointErrorTerm>& terms);

/// Value of every term at joint values `q` (size jointCount), at the nominal geometry, in the
/// gravity of `gravity` (whose masses only the known-mass terms use). The terms are those the
/// functions above list, or others validateJointErrorTerms accepts (they are not checked again
/// here: this runs once per pose). A harmonic is of the joint value q_j itself, not of the
/// transform's angle nominal + joint_sign q_j (orders 1 and 2 span the same functions). When
/// `J_basis_q` is not null it receives the derivative of the values w.r.t. q (terms x jointCount),
/// analytic for every family: d sin(n q_j)/dq_j = n cos(n q_j); a regressor column by moving o_i,
/// o_j, z_j and R_i with each joint (a revolute joint l turns every frame beyond it about z_l
/// through o_l, a prismatic one shifts it along z_l); a known-mass term as the regressor's
/// derivative times the GravityModel's mass moments. With `error` (size parameterCount) the
/// geometry is nominal + error instead.
Eigen::VectorXd jointErrorBasis(const KinematicModel& model,
                                const std::vector<JointErrorTerm>& terms, const Eigen::VectorXd& q,
                                const GravityModel& gravity = {},
                                Eigen::MatrixXd* J_basis_q = nullptr,
                                const Eigen::VectorXd& error = Eigen::VectorXd());

/// The joint errors delta_q (size jointCount; rad or mm): entry j sums beta_k b_k(q) over the
/// terms of joint j (`beta` sized like `terms`).
Eigen::VectorXd jointErrorDeflection(const KinematicModel& model,
                                     const std::vector<JointErrorTerm>& terms,
                                     const Eigen::VectorXd& beta, const Eigen::VectorXd& q,
                                     const GravityModel& gravity = {});

/// The largest |b_k| of each term over `configurations` (sized like `terms`; zero when there is
/// no configuration): dividing a term by its scale makes its coefficient read as the joint error
/// at the worst of those poses, so that a prior "1 mrad at the largest gravity torque" is a
/// width of 1e-3 on the scaled coefficient.
Eigen::VectorXd termScales(const KinematicModel& model, const std::vector<JointErrorTerm>& terms,
                           const std::vector<Eigen::VectorXd>& configurations,
                           const GravityModel& gravity = {});

/// The true coefficients of the regressor terms for the masses of `gravity` (sized like
/// `terms`; zero for the other families): the mass moments of each body, m (kg) and m c (kg m, c
/// in the body's frame), summed over the masses it carries; the total mass beyond the joint for
/// a prismatic column. With them the regressor reproduces gravityJointTorques at the nominal
/// geometry: tau_j = sum over the terms of joint j of moments_k b_k(q).
Eigen::VectorXd regressorMassMoments(const KinematicModel& model,
                                     const std::vector<JointErrorTerm>& terms,
                                     const GravityModel& gravity);

}  // namespace kincal
