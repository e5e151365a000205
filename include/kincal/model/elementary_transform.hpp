// kincal: the elementary transforms Tx, Ty, Tz, Rx, Ry, Rz of which every robot model is a chain.
//
// Example:
//   ElementaryTransform t{Motion::kRotation, Axis::kZ, /*nominal=*/0.0, /*joint=*/0,
//                         /*joint_sign=*/1.0, "j1.theta"};
//   Eigen::Isometry3d T = elementaryTransform(t.motion, t.axis, t.nominal + q[0]);
//
// Units inside kincal: lengths in millimetres, angles in radians (see units.hpp).
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace kincal {

/// Coordinate axis of the frame a transform is expressed in.
enum class Axis { kX = 0, kY = 1, kZ = 2 };

/// Translation along an axis or rotation about it.
enum class Motion { kTranslation, kRotation };

/// One factor of a kinematic chain. Its value is
///   nominal + error + joint_sign * q[joint]   (the joint term only when joint >= 0),
/// in mm for a translation and rad for a rotation. Each elementary transform carries exactly one
/// error parameter, named `parameter_name` (e.g. "j3.alpha", "base.rz", "tool.x").
struct ElementaryTransform {
  Motion motion = Motion::kTranslation;
  Axis axis = Axis::kX;
  double nominal = 0.0;        ///< mm or rad
  int joint = -1;              ///< index of the joint variable added to this transform, or -1
  double joint_sign = 1.0;     ///< +1 or -1: direction of the joint variable along the axis
  std::string parameter_name;  ///< unique readable name of this transform's error parameter
  bool identify = true;        ///< default free (true) or fixed (false) in a calibration
  /// -1: part of the chain for every measurement. k >= 0: the transform belongs to target k
  /// (KinematicModel::targets) alone, a branch after the TCP that only measurements of that
  /// target pass through.
  int target = -1;
  /// Standard deviation of the Gaussian prior on this parameter's error (mm or rad) for a
  /// maximum-a-posteriori calibration (`--select prior`); 0: the default of the calibration
  /// (1 mm, 1 mrad).
  double prior_sigma = 0.0;
  /// -1: a transform of the geometry. k >= 0: the coefficient of the model's joint error term k
  /// (KinematicModel::joint_errors): its value beta = nominal + error adds beta * b_k(q) / s_k
  /// to the term's joint, and the transform itself is the identity wherever the chain is
  /// walked (its `motion` and `axis` are those of the joint's own transform).
  int term = -1;

  bool isRotation() const { return motion == Motion::kRotation; }
  bool isJointErrorTerm() const { return term >= 0; }
  /// True when a chain evaluated for `measured_target` passes through this transform.
  bool onPathTo(int measured_target) const { return target < 0 || target == measured_target; }
};

/// The homogeneous transform Trans(axis, value) or Rot(axis, value); value in mm or rad.
Eigen::Isometry3d elementaryTransform(Motion motion, Axis axis, double value);

/// "tx", "ty", "tz", "rx", "ry" or "rz".
std::string transformSymbol(Motion motion, Axis axis);

/// Unit of the parameter of a transform: "mm" for translations, "rad" for rotations.
const char* parameterUnit(Motion motion);

}  // namespace kincal
