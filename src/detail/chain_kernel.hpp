// kincal (internal, shared across stages): the hot loops of forward kinematics and the
// identification Jacobian. It belongs to the model stage (it includes only model headers) and is
// used by model (forward_kinematics, jacobian, gravity_torque), identify (the Levenberg-Marquardt
// and Ceres residuals) and campaign (monte_carlo); it is not installed and not public API.
//
// A chain is evaluated as a running world frame (R, o): a translation along local axis a adds
// v * R.col(a) to o; a rotation about local axis a turns the two other columns of R by (c, s).
// That is the product T * Trans(a, v) or T * Rot(a, v) without the zero terms.
//
// Calibration evaluates the same chain at many poses for one parameter vector, so the work is
// split by what it depends on:
//   - per calibration: the joint part of each transform, sin/cos(joint_sign * q) (PoseTerms);
//   - per parameter vector: nominal + error of each transform and its sin/cos (ChainConstants);
//   - per pose: cos(a + b) and sin(a + b) by the addition formulas, no trigonometric calls.
//
//   ChainKernel kernel(model, free_parameters);
//   PoseTerms terms(kernel, configurations(data));  // allocates: once per calibration
//   ChainConstants constants(kernel);       // allocates
//   constants.set(kernel, error);           // no allocation
//   terms.update(kernel, error);            // only a model with joint errors needs it
//   Eigen::Vector3d p = kernel.position(constants, terms.of(i));
//
// Joint errors (joint_errors.hpp) enter as the joint values of the pose: the per-pose terms
// are those of q + delta_q(q), and delta_q depends on the parameter vector, so that a model
// with joint errors refreshes them (PoseTerms::update) whenever its errors change. The
// coefficients themselves are the identity in the chain; the column of coefficient k is its
// basis value times the column of its joint's transform, kept as the chain is walked.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "detail/chain_kernel_frame.hpp"
#include "detail/joint_error_evaluator.hpp"
#include "kincal/model/joint_errors.hpp"
#include "kincal/model/kinematic_model.hpp"

namespace kincal::detail {

/// One elementary transform, flattened. `axis` 0..2; `rotation` false for a translation.
struct ChainLink {
  int axis = 0;
  bool rotation = false;
  int joint = -1;        ///< joint variable index, or -1
  int joint_slot = -1;   ///< index among the transforms that carry a joint, or -1
  int free_column = -1;  ///< column in the free-parameter Jacobian, or -1 when fixed
  int target = -1;       ///< -1: common chain; k: only on the path to target k
  double joint_sign = 1.0;
  double nominal = 0.0;  ///< mm or rad
  /// A joint error coefficient: its term's index (its basis value is in the pose terms), and
  /// the chain index of its joint's transform. -1 for the geometry.
  int term = -1;
  int term_joint_link = -1;
  /// A joint transform some free coefficient acts through: its slot among those (6 doubles of
  /// scratch each, after the free rotations'), or -1.
  int term_keep = -1;
};

/// A model's chain prepared for repeated evaluation of the free-parameter Jacobian.
class ChainKernel {
 public:
  ChainKernel() = default;
  /// `free_parameters`: chain indices whose Jacobian columns are wanted, in column order.
  ChainKernel(const KinematicModel& model, const std::vector<int>& free_parameters) {
    links_.resize(model.chain.size());
    for (size_t k = 0; k < model.chain.size(); ++k) {
      const ElementaryTransform& t = model.chain[k];
      ChainLink& link = links_[k];
      link.axis = static_cast<int>(t.axis);
      link.rotation = t.isRotation();
      link.joint = t.joint;
      link.joint_sign = t.joint_sign;
      link.nominal = t.nominal;
      link.target = t.target;
      if (t.target >= 0) has_targets_ = true;
      if (t.joint >= 0) {
        link.joint_slot = joint_links_++;
      }
    }
    for (size_t c = 0; c < free_parameters.size(); ++c) {
      links_[static_cast<size_t>(free_parameters[c])].free_column = static_cast<int>(c);
    }
    free_count_ = static_cast<int>(free_parameters.size());
    for (const ChainLink& link : links_) {
      if (link.rotation && link.free_column >= 0 && link.term < 0) ++free_rotations_;
    }
    if (hasJointErrors(model)) linkJointErrors(model);
  }

  const std::vector<ChainLink>& links() const { return links_; }
  int size() const { return static_cast<int>(links_.size()); }
  int jointLinks() const { return joint_links_; }
  int freeCount() const { return free_count_; }
  int freeRotations() const { return free_rotations_; }
  /// Doubles of scratch chainFrameAndJacobian needs.
  size_t scratchSize() const {
    return 6 * static_cast<size_t>(std::max(free_rotations_ + term_keeps_, 1));
  }
  bool hasTargets() const { return has_targets_; }
  /// The model, when it has joint errors (null otherwise): PoseTerms evaluates them.
  const KinematicModel* jointErrorModel() const { return joint_error_model_.get(); }
  int termCount() const { return term_count_; }

 private:
  void linkJointErrors(const KinematicModel& model) {
    joint_error_model_ = std::make_shared<const KinematicModel>(model);
    term_count_ = static_cast<int>(model.joint_errors.terms.size());
    std::vector<int> joint_link(model.joints.size(), -1);
    for (size_t k = 0; k < links_.size(); ++k) {
      if (links_[k].joint >= 0) joint_link[static_cast<size_t>(links_[k].joint)] = static_cast<int>(k);
    }
    for (size_t k = 0; k < links_.size(); ++k) {
      ChainLink& link = links_[k];
      link.term = model.chain[k].term;
      if (link.term < 0) continue;
      link.nominal = 0.0;  // the identity in the chain
      const int joint = model.joint_errors.terms[static_cast<size_t>(link.term)].joint;
      link.term_joint_link = joint_link[static_cast<size_t>(joint)];
      link.joint_sign = links_[static_cast<size_t>(link.term_joint_link)].joint_sign;
      ChainLink& through = links_[static_cast<size_t>(link.term_joint_link)];
      if (link.free_column >= 0 && through.term_keep < 0) through.term_keep = term_keeps_++;
    }
  }

  std::vector<ChainLink> links_;
  std::shared_ptr<const KinematicModel> joint_error_model_;
  int term_count_ = 0;
  int term_keeps_ = 0;
  bool has_targets_ = false;
  int joint_links_ = 0;
  int free_count_ = 0;
  int free_rotations_ = 0;
};

/// Per parameter vector: value nominal + error of each transform, and cos/sin of rotations.
class ChainConstants {
 public:
  ChainConstants() = default;
  explicit ChainConstants(const ChainKernel& kernel)
      : value_(static_cast<size_t>(kernel.size())),
        cos_(static_cast<size_t>(kernel.size()), 1.0),
        sin_(static_cast<size_t>(kernel.size()), 0.0) {}

  /// `error` indexed like the chain (size parameterCount), or empty for zero errors.
  void set(const ChainKernel& kernel, const Eigen::VectorXd& error) {
    const std::vector<ChainLink>& links = kernel.links();
    for (size_t k = 0; k < links.size(); ++k) {
      const double e = error.size() == 0 || links[k].term >= 0
                           ? 0.0
                           : error[static_cast<Eigen::Index>(k)];
      value_[k] = links[k].nominal + e;
      if (links[k].rotation) {
        cos_[k] = std::cos(value_[k]);
        sin_[k] = std::sin(value_[k]);
      }
    }
  }

  double value(size_t k) const { return value_[k]; }
  double cosine(size_t k) const { return cos_[k]; }
  double sine(size_t k) const { return sin_[k]; }

 private:
  std::vector<double> value_, cos_, sin_;
};

/// Per pose and joint transform: (cos, sin) of joint_sign * q for a rotation, (joint_sign * q, 0)
/// for a translation. Two doubles per joint transform and pose.
class PoseTerms {
 public:
  PoseTerms() = default;
  PoseTerms(const ChainKernel& kernel, const std::vector<Eigen::VectorXd>& configurations)
      : stride_(2 * kernel.jointLinks() + kernel.termCount()),
        terms_(static_cast<size_t>(stride_) * configurations.size()) {
    if (kernel.jointErrorModel() != nullptr) {
      configurations_ = configurations;
      update(kernel, Eigen::VectorXd());
      return;
    }
    for (size_t i = 0; i < configurations.size(); ++i) {
      fill(kernel, configurations[i], &terms_[i * static_cast<size_t>(stride_)]);
    }
  }

  /// With joint errors: the terms of every pose at the parameter errors `error` (empty: zero),
  /// the joints at q + delta_q(q) and each coefficient's basis value. Nothing to do otherwise.
  void update(const ChainKernel& kernel, const Eigen::VectorXd& error) {
    const KinematicModel* model = kernel.jointErrorModel();
    if (model == nullptr) return;
    const JointErrorEvaluator evaluator(*model, error);
    Eigen::VectorXd delta(evaluator.jointCount());
    std::vector<Frame> frames;
    for (size_t i = 0; i < configurations_.size(); ++i) {
      double* out = &terms_[i * static_cast<size_t>(stride_)];
      evaluator.evaluate(configurations_[i], delta.data(), out + 2 * kernel.jointLinks(), frames);
      fill(kernel, configurations_[i] + delta, out);
    }
  }

  /// Writes the terms of joint values `q` to `out` (2 * jointLinks doubles).
  static void fill(const ChainKernel& kernel, const Eigen::VectorXd& q, double* out) {
    for (const ChainLink& link : kernel.links()) {
      if (link.joint < 0) continue;
      const double v = link.joint_sign * q[link.joint];
      double* slot = out + 2 * link.joint_slot;
      if (link.rotation) {
        slot[0] = std::cos(v);
        slot[1] = std::sin(v);
      } else {
        slot[0] = v;
        slot[1] = 0.0;
      }
    }
  }

  const double* of(size_t pose) const {
    return terms_.data() + pose * static_cast<size_t>(stride_);
  }

 private:
  int stride_ = 0;
  std::vector<double> terms_;
  std::vector<Eigen::VectorXd> configurations_;  ///< kept only with joint errors
};

/// cos and sin of a + b from those of a (c0, s0) and b (cq, sq). Every evaluation of a joint
/// rotation goes through this one function, so that all of them round alike.
inline void addAngles(double c0, double s0, double cq, double sq, double* c, double* s) {
  *c = c0 * cq - s0 * sq;
  *s = s0 * cq + c0 * sq;
}

/// Applies transform `k` of the chain to `frame`, with the pose's joint terms.
inline void applyLink(const ChainLink& link, size_t k, const ChainConstants& constants,
                      const double* pose_terms, Frame& frame) {
  if (link.term >= 0) return;  // a joint error coefficient: the identity
  if (link.rotation) {
    double c = constants.cosine(k);
    double s = constants.sine(k);
    if (link.joint_slot >= 0) {
      addAngles(constants.cosine(k), constants.sine(k), pose_terms[2 * link.joint_slot],
                pose_terms[2 * link.joint_slot + 1], &c, &s);
    }
    frame.rotate(link.axis, c, s);
  } else {
    double v = constants.value(k);
    if (link.joint_slot >= 0) v += pose_terms[2 * link.joint_slot];
    frame.translate(link.axis, v);
  }
}

/// d p / d angle = axis x (p - origin), written to column[0], column[stride], column[2 stride].
inline void leverColumn(const double* axis, const double* origin, const Eigen::Vector3d& p,
                        double* column, Eigen::Index stride) {
  const double lx = p[0] - origin[0], ly = p[1] - origin[1], lz = p[2] - origin[2];
  column[0] = axis[1] * lz - axis[2] * ly;
  column[stride] = axis[2] * lx - axis[0] * lz;
  column[2 * stride] = axis[0] * ly - axis[1] * lx;
}

/// Position of `target` (-1: the TCP) in the world frame (mm).
inline Eigen::Vector3d chainPosition(const ChainKernel& kernel, const ChainConstants& constants,
                                     const double* pose_terms, int target = -1) {
  Frame frame;
  const std::vector<ChainLink>& links = kernel.links();
  for (size_t k = 0; k < links.size(); ++k) {
    if (links[k].target >= 0 && links[k].target != target) continue;
    applyLink(links[k], k, constants, pose_terms, frame);
  }
  return frame.o;
}

/// The columns of the free joint error coefficients: basis value times joint sign times the
/// column of the joint's transform, from the axis and origin kept at that transform.
template <bool orientation>
inline void jointErrorColumns(const ChainKernel& kernel, const double* pose_terms,
                              const Frame& frame, const double* term_keeps, double* J,
                              Eigen::Index row_stride, Eigen::Index column_stride) {
  const std::vector<ChainLink>& links = kernel.links();
  for (const ChainLink& link : links) {
    if (link.term < 0 || link.free_column < 0) continue;
    const ChainLink& through = links[static_cast<size_t>(link.term_joint_link)];
    const double* keep = term_keeps + 6 * through.term_keep;
    const double factor = link.joint_sign * pose_terms[2 * kernel.jointLinks() + link.term];
    double* column = J + link.free_column * column_stride;
    if (through.rotation) {
      leverColumn(keep, keep + 3, frame.o, column, row_stride);
      for (int r = 0; r < 3; ++r) column[r * row_stride] *= factor;
    } else {
      for (int r = 0; r < 3; ++r) column[r * row_stride] = factor * keep[r];
    }
    if constexpr (orientation) {
      for (int r = 0; r < 3; ++r) {
        column[(3 + r) * row_stride] = through.rotation ? factor * keep[r] : 0.0;
      }
    }
  }
}

/// World frame of `target` (-1: the TCP) and the position rows (and, when `orientation`, the
/// three orientation rows after them) of the free-parameter Jacobian: entry (r, c) is written to
/// J[r * row_stride + c * column_stride]. Columns of transforms not on the path are zero.
/// `scratch` holds 6 doubles per free rotation.
template <bool orientation>
inline Frame chainFrameAndJacobian(const ChainKernel& kernel, const ChainConstants& constants,
                                   const double* pose_terms, int target, double* J,
                                   Eigen::Index row_stride, Eigen::Index column_stride,
                                   double* scratch) {
  constexpr int kRows = orientation ? 6 : 3;
  Frame frame;
  const std::vector<ChainLink>& links = kernel.links();
  int rotations = 0;
  double* term_keeps = scratch + 6 * kernel.freeRotations();
  for (size_t k = 0; k < links.size(); ++k) {
    const ChainLink& link = links[k];
    const bool on_path = link.target < 0 || link.target == target;
    if (link.term >= 0) continue;  // the identity; its column is filled at the end
    if (link.term_keep >= 0) {
      double* keep = term_keeps + 6 * link.term_keep;
      for (int r = 0; r < 3; ++r) {
        keep[r] = frame.R(r, link.axis);
        keep[3 + r] = frame.o[r];
      }
    }
    if (link.free_column >= 0) {
      double* column = J + link.free_column * column_stride;
      if (!on_path) {
        for (int r = 0; r < kRows; ++r) column[r * row_stride] = 0.0;
        continue;
      }
      if (link.rotation) {
        // The lever arm needs the TCP position, known at the end: keep axis and origin.
        double* keep = scratch + 6 * rotations++;
        for (int r = 0; r < 3; ++r) {
          keep[r] = frame.R(r, link.axis);
          keep[3 + r] = frame.o[r];
        }
        if constexpr (orientation) {
          for (int r = 0; r < 3; ++r) column[(3 + r) * row_stride] = frame.R(r, link.axis);
        }
      } else {
        for (int r = 0; r < 3; ++r) column[r * row_stride] = frame.R(r, link.axis);
        if constexpr (orientation) {
          for (int r = 3; r < 6; ++r) column[r * row_stride] = 0.0;
        }
      }
    } else if (!on_path) {
      continue;
    }
    applyLink(link, k, constants, pose_terms, frame);
  }
  rotations = 0;
  for (const ChainLink& link : links) {
    if (link.free_column < 0 || !link.rotation || link.term >= 0) continue;
    if (link.target >= 0 && link.target != target) continue;
    const double* keep = scratch + 6 * rotations++;
    double* column = J + link.free_column * column_stride;
    leverColumn(keep, keep + 3, frame.o, column, row_stride);
  }
  if (kernel.termCount() > 0) {
    jointErrorColumns<orientation>(kernel, pose_terms, frame, term_keeps, J, row_stride,
                                   column_stride);
  }
  return frame;
}

/// TCP position (mm) and the 3 position rows of the free-parameter Jacobian: entry (r, c) is
/// written to J[r * row_stride + c * column_stride]. `scratch` holds 6 doubles per free rotation.
inline Eigen::Vector3d chainPositionAndJacobian(const ChainKernel& kernel,
                                                const ChainConstants& constants,
                                                const double* pose_terms, double* J,
                                                Eigen::Index row_stride, Eigen::Index column_stride,
                                                double* scratch) {
  return chainFrameAndJacobian<false>(kernel, constants, pose_terms, -1, J, row_stride,
                                      column_stride, scratch)
      .o;
}

}  // namespace kincal::detail
