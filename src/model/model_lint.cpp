#include "kincal/model/model_lint.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kincal/model/elementary_transform.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

/// Index of the transform of `row` that carries a joint, or -1.
int jointTransformOf(const KinematicModel& model, const ChainRow& row) {
  for (int k = row.first; k < row.first + row.count; ++k) {
    if (model.chain[static_cast<size_t>(k)].joint >= 0) return k;
  }
  return -1;
}

/// Index of the nearest transform after (step +1) or before (step -1) `k` that carries a joint,
/// or -1.
int neighbourJointTransform(const KinematicModel& model, int k, int step) {
  for (int i = k + step; i >= 0 && i < parameterCount(model); i += step) {
    if (model.chain[static_cast<size_t>(i)].joint >= 0) return i;
  }
  return -1;
}

/// Angle (rad, in [0, pi/2]) between the lines of the joint axes of transforms `from` < `to`.
/// Only fixed transforms lie between two consecutive joints, and a joint's own motion leaves its
/// axis in place, so the angle is the same in every configuration; it is taken at the nominal
/// geometry with all joints at zero.
double axisAngle(const KinematicModel& model, int from, int to) {
  Eigen::Matrix3d R_from_to = Eigen::Matrix3d::Identity();
  for (int i = from; i < to; ++i) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(i)];
    if (t.isRotation() && !t.isJointErrorTerm()) R_from_to *= elementaryTransform(t.motion, t.axis, t.nominal).linear();
  }
  const ElementaryTransform& a = model.chain[static_cast<size_t>(from)];
  const ElementaryTransform& b = model.chain[static_cast<size_t>(to)];
  const Eigen::Vector3d axis_a = Eigen::Vector3d::Unit(static_cast<int>(a.axis));
  const Eigen::Vector3d axis_b = R_from_to * Eigen::Vector3d::Unit(static_cast<int>(b.axis));
  const double sine = std::min(1.0, axis_a.cross(axis_b).norm());
  return std::asin(sine);
}

std::string jointName(const KinematicModel& model, int k) {
  return model.joints[static_cast<size_t>(model.chain[static_cast<size_t>(k)].joint)].name;
}

/// A model whose lengths all stay below this (mm) was probably written in metres with mm units.
constexpr double kSmallestPlausibleLength_mm = 5.0;
/// A length above this (mm, 50 m) was probably written in millimetres with m units.
constexpr double kLargestPlausibleLength_mm = 50000.0;
/// An angle or revolute limit above this (rad, two turns) was probably written in degrees with
/// rad units.
constexpr double kLargestPlausibleAngle_rad = 4.0 * kPi;
/// Joint limits of this magnitude or more mean "none".
constexpr double kNoLimit = 1e300;

/// Warnings for values that do not fit the units the model file states: all lengths tiny (metres
/// written where the file says mm), a huge length (mm where it says m), an angle of more than two
/// turns (degrees where it says rad).
void lintUnits(const KinematicModel& model, std::vector<LintWarning>* warnings) {
  const ElementaryTransform* longest = nullptr;
  const ElementaryTransform* widest = nullptr;
  for (const ElementaryTransform& t : model.chain) {
    if (!std::isfinite(t.nominal)) continue;
    const ElementaryTransform*& extreme = t.isRotation() ? widest : longest;
    if (extreme == nullptr || std::abs(t.nominal) > std::abs(extreme->nominal)) extreme = &t;
  }
  const std::string row_of_longest =
      longest == nullptr ? "" : longest->parameter_name.substr(0, longest->parameter_name.rfind('.'));
  if (longest != nullptr && std::abs(longest->nominal) > 0.0 &&
      std::abs(longest->nominal) < kSmallestPlausibleLength_mm) {
    warnings->push_back(
        {row_of_longest,
         fmt::format("every length of the model is below {:g} mm (the longest is {} = {:g} mm); "
                     "were they written in metres? (then the file states units: {{length: m}})",
                     kSmallestPlausibleLength_mm, longest->parameter_name, longest->nominal)});
  }
  if (longest != nullptr && std::abs(longest->nominal) > kLargestPlausibleLength_mm) {
    warnings->push_back(
        {row_of_longest,
         fmt::format("the model's lengths reach {:g} m ({} = {:g} mm); were they written in "
                     "millimetres? (then the file states units: {{length: mm}})",
                     std::abs(longest->nominal) / 1000.0, longest->parameter_name,
                     longest->nominal)});
  }
  std::string angle_name;
  double angle = 0.0;
  if (widest != nullptr) {
    angle_name = widest->parameter_name;
    angle = std::abs(widest->nominal);
  }
  for (const Joint& joint : model.joints) {
    if (joint.type != JointType::kRevolute) continue;
    for (const double limit : {joint.lower, joint.upper}) {
      if (std::abs(limit) < kNoLimit && std::abs(limit) > angle) {
        angle = std::abs(limit);
        angle_name = "the limit of joint " + joint.name;
      }
    }
  }
  if (angle > kLargestPlausibleAngle_rad) {
    warnings->push_back(
        {"", fmt::format("the model's angles reach {:g} rad ({}), more than two turns; were they "
                         "written in degrees? (then the file states units: {{angle: deg}})",
                         angle, angle_name)});
  }
}

}  // namespace

std::vector<LintWarning> lintModel(const KinematicModel& model, double parallel_tolerance_rad) {
  std::vector<LintWarning> warnings;
  const double sine_tolerance = std::sin(parallel_tolerance_rad);
  for (const ChainRow& row : model.rows) {
    const bool dh = row.convention == RowConvention::kDenavitHartenberg;
    const bool mdh = row.convention == RowConvention::kModifiedDenavitHartenberg;
    if (!dh && !mdh) continue;
    if (row.first < 0 || row.count <= 0 || row.first + row.count > parameterCount(model)) continue;
    const int k = jointTransformOf(model, row);
    if (k < 0) continue;
    // DH: the row's alpha turns this joint's axis into the next one's. MDH: the row's alpha
    // turns the previous joint's axis into this one's.
    const int other = neighbourJointTransform(model, k, dh ? +1 : -1);
    if (other < 0) continue;
    const double angle_rad = dh ? axisAngle(model, k, other) : axisAngle(model, other, k);
    if (std::sin(angle_rad) >= sine_tolerance) continue;
    const std::string this_joint = jointName(model, k);
    const std::string other_joint = jointName(model, other);
    const std::string pair =
        dh ? this_joint + " and " + other_joint : other_joint + " and " + this_joint;
    warnings.push_back(
        {row.name,
         fmt::format("row '{}' ({}): the axes of joints {} are parallel ({:.3g} deg apart), so "
                     "the common normal of the {} convention is undefined and the error model "
                     "is singular there; write the transform between these axes as a Hayati row "
                     "(hayati: {{joint: ..., theta, a, alpha, beta}})",
                     row.name, dh ? "dh" : "mdh", pair, angle_rad * kRadToDeg,
                     dh ? "DH" : "modified DH")});
  }
  lintUnits(model, &warnings);
  return warnings;
}

}  // namespace kincal
