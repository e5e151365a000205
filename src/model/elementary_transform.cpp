#include "kincal/model/elementary_transform.hpp"

#include <cmath>

namespace kincal {

Eigen::Isometry3d elementaryTransform(Motion motion, Axis axis, double value) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const int a = static_cast<int>(axis);
  if (motion == Motion::kTranslation) {
    T.translation()[a] = value;
    return T;
  }
  // Rotation about one coordinate axis, written out: cheaper and exact at 0 compared with
  // AngleAxis.
  const double c = std::cos(value);
  const double s = std::sin(value);
  const int i = (a + 1) % 3;
  const int j = (a + 2) % 3;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R(i, i) = c;
  R(i, j) = -s;
  R(j, i) = s;
  R(j, j) = c;
  T.linear() = R;
  return T;
}

std::string transformSymbol(Motion motion, Axis axis) {
  static const char* kAxes[] = {"x", "y", "z"};
  return std::string(motion == Motion::kTranslation ? "t" : "r") + kAxes[static_cast<int>(axis)];
}

const char* parameterUnit(Motion motion) { return motion == Motion::kTranslation ? "mm" : "rad"; }

}  // namespace kincal
