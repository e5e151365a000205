#include "kincal/identify/column_scaling.hpp"

#include <algorithm>
#include <cmath>

namespace kincal {

bool parseColumnScaling(const std::string& text, ColumnScaling* out) {
  if (text == "paper") {
    *out = ColumnScaling::kPaper;
  } else if (text == "unit-norm") {
    *out = ColumnScaling::kUnitNorm;
  } else if (text == "none") {
    *out = ColumnScaling::kNone;
  } else {
    return false;
  }
  return true;
}

std::string columnScalingName(ColumnScaling scaling) {
  switch (scaling) {
    case ColumnScaling::kPaper:
      return "paper";
    case ColumnScaling::kUnitNorm:
      return "unit-norm";
    case ColumnScaling::kNone:
      return "none";
  }
  return "?";
}

double negligibleColumnNorm(const Eigen::VectorXd& column_norms) {
  double largest = 0.0;
  for (Eigen::Index c = 0; c < column_norms.size(); ++c) {
    if (std::isfinite(column_norms[c])) largest = std::max(largest, column_norms[c]);
  }
  return kNegligibleColumnRatio * largest;
}

Eigen::VectorXd columnScalesFromNorms(const Eigen::VectorXd& column_norms, ColumnScaling scaling,
                                      int pose_count) {
  Eigen::VectorXd scales = Eigen::VectorXd::Ones(column_norms.size());
  if (scaling == ColumnScaling::kNone) return scales;
  const double poses = pose_count > 0 ? static_cast<double>(pose_count) : 1.0;
  const double negligible = negligibleColumnNorm(column_norms);
  for (Eigen::Index c = 0; c < column_norms.size(); ++c) {
    const double norm = column_norms[c];
    if (!(norm > negligible) || !std::isfinite(norm)) continue;
    // kPaper: 1 mm over the RMS per-pose derivative norm, ||col|| / sqrt(poses).
    scales[c] = scaling == ColumnScaling::kPaper ? std::sqrt(poses) / norm : 1.0 / norm;
  }
  return scales;
}

Eigen::VectorXd columnScales(const Eigen::MatrixXd& J, ColumnScaling scaling, int pose_count) {
  return columnScalesFromNorms(J.colwise().norm().transpose(), scaling, pose_count);
}

}  // namespace kincal
