#include "kincal/model/jacobian.hpp"

#include <cmath>
#include <optional>
#include <vector>

#include "detail/chain_kernel.hpp"
#include "detail/joint_error_evaluator.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {
namespace {

// Per-transform buffers of a Jacobian evaluation: on the stack for the usual chain lengths.
class Scratch {
 public:
  explicit Scratch(size_t doubles) {
    data_ = stack_;
    if (doubles > kOnStack) {
      heap_.resize(doubles);
      data_ = heap_.data();
    }
  }
  double* data() { return data_; }

 private:
  static constexpr size_t kOnStack = 512;
  double stack_[kOnStack];
  std::vector<double> heap_;
  double* data_;
};

// cos and sin of nominal + error for every rotation of the chain (c0, s0), and nominal + error
// for every translation (in c0).
void constantTerms(const KinematicModel& model, const Eigen::VectorXd& error, double* c0,
                   double* s0) {
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    // A joint error coefficient is the identity in the chain (its column is set afterwards).
    const double value =
        t.isJointErrorTerm()
            ? 0.0
            : t.nominal + (error.size() == 0 ? 0.0 : error[static_cast<Eigen::Index>(k)]);
    if (t.isRotation()) {
      c0[k] = std::cos(value);
      s0[k] = std::sin(value);
    } else {
      c0[k] = value;
      s0[k] = 0.0;
    }
  }
}

// The Jacobian of one pose from the constant terms. A joint rotation's cos and sin come from
// those of its constant and joint parts, so that identificationJacobian (constants computed
// once) and poseJacobian (per call) give the same bits. `origins`: 3 doubles per transform.
Eigen::Isometry3d jacobianFromTerms(const KinematicModel& model, const Eigen::VectorXd& q,
                                    const double* c0, const double* s0, Rows rows,
                                    Eigen::Ref<Eigen::MatrixXd> J_out, double* origins,
                                    int target) {
  const size_t n = model.chain.size();
  const bool with_orientation = rows == Rows::kPose;
  // One forward pass gives the world axis and origin of the frame each transform acts in. A
  // rotation's position column needs the TCP position, known only at the end: its axis goes to
  // the column now, its origin to `origins`, and the lever arm is applied afterwards.
  detail::Frame frame;
  for (size_t k = 0; k < n; ++k) {
    const ElementaryTransform& t = model.chain[k];
    const Eigen::Index col = static_cast<Eigen::Index>(k);
    const int a = static_cast<int>(t.axis);
    if (!t.onPathTo(target)) {
      J_out.col(col).setZero();
      continue;
    }
    J_out.block<3, 1>(0, col) = frame.R.col(a);
    if (t.isRotation()) {
      for (int r = 0; r < 3; ++r) origins[3 * k + r] = frame.o[r];
      if (with_orientation) J_out.block<3, 1>(3, col) = frame.R.col(a);
      double c = c0[k], s = s0[k];
      if (t.joint >= 0) {
        const double v = t.joint_sign * q[t.joint];
        detail::addAngles(c0[k], s0[k], std::cos(v), std::sin(v), &c, &s);
      }
      frame.rotate(a, c, s);
    } else {
      if (with_orientation) J_out.block<3, 1>(3, col).setZero();
      double v = c0[k];
      if (t.joint >= 0) v += t.joint_sign * q[t.joint];
      frame.translate(a, v);
    }
  }
  const Eigen::Vector3d p_world_tcp = frame.o;
  for (size_t k = 0; k < n; ++k) {
    if (!model.chain[k].isRotation() || !model.chain[k].onPathTo(target)) continue;
    const Eigen::Index col = static_cast<Eigen::Index>(k);
    const Eigen::Vector3d axis_world = J_out.block<3, 1>(0, col);
    detail::leverColumn(axis_world.data(), origins + 3 * k, p_world_tcp, &J_out(0, col),
                        J_out.innerStride());
  }
  Eigen::Isometry3d T_world_tcp = Eigen::Isometry3d::Identity();
  T_world_tcp.linear() = frame.R;
  T_world_tcp.translation() = p_world_tcp;
  return T_world_tcp;
}

// The columns of the joint error coefficients: coefficient k turns (or shifts) its joint by
// b_k(q) / s_k per unit, so its column is that times the joint's direction times the column of
// the joint's own transform. The basis is held at its value: its small dependence on the
// geometry through the gravity regressor is left out of the geometric columns.
void jointErrorColumns(const KinematicModel& model, const Eigen::VectorXd& basis,
                       Eigen::Ref<Eigen::MatrixXd> J_out) {
  const std::vector<int> parameters = jointErrorParameters(model);
  for (size_t k = 0; k < parameters.size(); ++k) {
    const int joint = model.joint_errors.terms[k].joint;
    for (size_t c = 0; c < model.chain.size(); ++c) {
      const ElementaryTransform& t = model.chain[c];
      if (t.joint != joint) continue;
      J_out.col(parameters[k]) = (t.joint_sign * basis[static_cast<Eigen::Index>(k)]) *
                                 J_out.col(static_cast<Eigen::Index>(c));
      break;
    }
  }
}

// The Jacobian of one pose: the rigid chain at the joint values the joint errors give, then the
// joint errors' columns.
Eigen::Isometry3d poseJacobianFromTerms(const KinematicModel& model, const Eigen::VectorXd& q,
                                        const detail::JointErrorEvaluator* joint_errors,
                                        const double* c0, const double* s0, Rows rows,
                                        Eigen::Ref<Eigen::MatrixXd> J_out, double* origins,
                                        int target) {
  if (joint_errors == nullptr) {
    return jacobianFromTerms(model, q, c0, s0, rows, J_out, origins, target);
  }
  Eigen::VectorXd basis(joint_errors->termCount()), delta(joint_errors->jointCount());
  std::vector<detail::Frame> frames;
  joint_errors->evaluate(q, delta.data(), basis.data(), frames);
  const Eigen::Isometry3d T =
      jacobianFromTerms(model, q + delta, c0, s0, rows, J_out, origins, target);
  jointErrorColumns(model, basis, J_out);
  return T;
}

}  // namespace

Eigen::Isometry3d poseJacobian(const KinematicModel& model, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& error, Rows rows,
                               Eigen::Ref<Eigen::MatrixXd> J_out, int target) {
  const size_t n = model.chain.size();
  Scratch scratch(5 * n);
  double* c0 = scratch.data();
  double* s0 = c0 + n;
  constantTerms(model, error, c0, s0);
  std::optional<detail::JointErrorEvaluator> joint_errors;
  if (hasJointErrors(model)) joint_errors.emplace(model, error);
  return poseJacobianFromTerms(model, q, joint_errors ? &*joint_errors : nullptr, c0, s0, rows,
                               J_out, s0 + n, target);
}

Eigen::MatrixXd identificationJacobian(const KinematicModel& model,
                                       const std::vector<Eigen::VectorXd>& configurations,
                                       const Eigen::VectorXd& error, Rows rows) {
  const int r = rowsPerPose(rows);
  const size_t n = model.chain.size();
  Eigen::MatrixXd J(r * static_cast<Eigen::Index>(configurations.size()), parameterCount(model));
  // The constant part of every transform is the same for all poses: its trigonometry is done
  // once.
  Scratch scratch(5 * n);
  double* c0 = scratch.data();
  double* s0 = c0 + n;
  constantTerms(model, error, c0, s0);
  std::optional<detail::JointErrorEvaluator> joint_errors;
  if (hasJointErrors(model)) joint_errors.emplace(model, error);
  for (size_t i = 0; i < configurations.size(); ++i) {
    poseJacobianFromTerms(model, configurations[i], joint_errors ? &*joint_errors : nullptr, c0,
                          s0, rows, J.middleRows(r * static_cast<Eigen::Index>(i), r), s0 + n,
                          -1);
  }
  return J;
}

Eigen::MatrixXd identificationJacobian(const KinematicModel& model,
                                       const std::vector<Eigen::VectorXd>& configurations,
                                       Rows rows) {
  return identificationJacobian(model, configurations, Eigen::VectorXd(), rows);
}

}  // namespace kincal
