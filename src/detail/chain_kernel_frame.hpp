// kincal (internal, model stage): the running world frame of a chain walk, shared by the chain
// kernel (chain_kernel.hpp) and the joint error evaluator (joint_error_evaluator.hpp).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "kincal/model/elementary_transform.hpp"

namespace kincal::detail {

/// The running world frame of a chain: rotation R (columns are the frame's axes) and origin o.
struct Frame {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d o = Eigen::Vector3d::Zero();

  void translate(int axis, double value) { o += value * R.col(axis); }
  /// Right-multiplies by Rot(axis, angle) given c = cos(angle), s = sin(angle).
  void rotate(int axis, double c, double s) {
    const int i = axis == 2 ? 0 : axis + 1;
    const int j = axis == 0 ? 2 : axis - 1;
    const Eigen::Vector3d ri = R.col(i);
    const Eigen::Vector3d rj = R.col(j);
    R.col(i) = c * ri + s * rj;
    R.col(j) = c * rj - s * ri;
  }
  /// Right-multiplies by the elementary transform `t` at `value` (mm or rad).
  void apply(const ElementaryTransform& t, double value) {
    if (t.isRotation()) {
      rotate(static_cast<int>(t.axis), std::cos(value), std::sin(value));
    } else {
      translate(static_cast<int>(t.axis), value);
    }
  }
};

}  // namespace kincal::detail
