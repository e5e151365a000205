// kincal (internal, model stage): the joint errors of many poses for one parameter vector.
//
// jointErrorBasis (joint_error_basis.hpp) is the definition: a chain walk with its own
// trigonometry per transform, for any terms. A calibration evaluates the same terms at every
// pose for each parameter vector, so the work that depends on the parameter vector alone is
// done once here: the coefficients, the gravity in the world frame (the base row turns it), the
// cos/sin of every transform's constant part, and the bodies' mass moments for the known-mass
// terms. Per pose there remain one cos/sin per joint and the dot products of the regressor.
// The values agree with jointErrorBasis to rounding (joint_errors_test checks it).
//
// An evaluator keeps scratch of its own: one evaluator per thread.
//
//   JointErrorEvaluator evaluator(model, error);          // per parameter vector
//   evaluator.evaluate(q, delta.data(), basis.data(), scratch);  // per pose
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "detail/chain_kernel_frame.hpp"
#include "kincal/model/joint_errors.hpp"
#include "kincal/model/kinematic_model.hpp"

namespace kincal::detail {

/// The rotation from the robot's base frame (after the chain's row "base") to the world frame,
/// at nominal + `error` (empty: nominal): what turns the base frame's gravity into the world's.
Eigen::Matrix3d rotationWorldFromBase(const KinematicModel& model, const Eigen::VectorXd& error);

class JointErrorEvaluator {
 public:
  JointErrorEvaluator() = default;
  JointErrorEvaluator(const KinematicModel& model, const Eigen::VectorXd& error);

  int termCount() const { return static_cast<int>(terms_.size()); }
  int jointCount() const { return joints_; }
  /// Every coefficient is zero: delta is zero at every pose.
  bool zero() const { return zero_; }

  /// delta_q (jointCount values) and each term's scaled basis b_k / s_k (termCount values) at
  /// joint values `q`; `frames` is scratch.
  void evaluate(const Eigen::VectorXd& q, double* delta, double* scaled_basis,
                std::vector<Frame>& frames) const;

 private:
  struct Link {
    int axis = 0;
    bool rotation = false;
    int joint = -1;
    double joint_sign = 1.0;
    double c0 = 1.0, s0 = 0.0;  ///< cos/sin of the constant part (rotation), or its value in c0
    int frame_slot = -1;        ///< joint transforms: where the frame after it is kept
  };
  struct Term {
    int joint = 0;
    JointErrorFamily family = JointErrorFamily::kHarmonic;
    int order = 1;
    bool sine = true;
    int joint_slot = -1;  ///< frame slot of the joint's transform
    int joint_axis = 0;   ///< the joint transform's axis, sign and motion
    double joint_sign = 1.0;
    bool joint_rotation = true;
    int body_slot = -1;   ///< kGravityRegressor: frame slot of the body
    int moment = 0;
    double beta = 0.0;
    double inverse_scale = 1.0;
  };

  double regressorValue(const Term& t, const std::vector<Frame>& frames) const;
  double harmonic(const Term& t) const;
  double knownMassTorque(const Term& t, const std::vector<Frame>& frames) const;

  std::vector<Link> links_;  ///< the common chain, joint error coefficients left out
  std::vector<Term> terms_;
  std::vector<bool> slot_prismatic_;  ///< per frame slot: the joint transform is a translation
  /// Per frame slot: the mass moments (kg, kg m in the body frame) of the body after it.
  std::vector<Eigen::Vector4d> body_moments_;
  Eigen::Vector3d g_world_ = Eigen::Vector3d::Zero();
  int joints_ = 0;
  bool zero_ = true;
  /// Scratch of evaluate: cos and sin of each joint value (an evaluator serves one thread).
  mutable std::vector<double> cos_q_, sin_q_;
};

}  // namespace kincal::detail
