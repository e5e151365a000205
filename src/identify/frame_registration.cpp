#include "kincal/identify/frame_registration.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "kincal/model/elementary_transform.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/model/orientation.hpp"

namespace kincal {
namespace {

constexpr int kBaseRowSize = 6;
constexpr int kToolRowSize = 3;
// Points whose second principal extent is below this fraction of the first are collinear.
constexpr double kCollinearTolerance = 1e-9;
// The tool offset and the base translation are not separable when the smallest singular value
// of the linear problem is below this fraction of the largest.
constexpr double kSeparableTolerance = 1e-9;

std::string describeTransform(const KinematicModel& model, int k) {
  const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
  std::string text = "transform " + std::to_string(k + 1) + " ('" + t.parameter_name + "') is " +
                     transformSymbol(t.motion, t.axis);
  if (t.joint >= 0) text += " driven by a joint";
  return text;
}

// First transform of the tool row (the last three of the common chain).
int toolRowStart(const KinematicModel& model) {
  int common = 0;
  for (const ElementaryTransform& t : model.chain) {
    if (t.target < 0) ++common;
  }
  return common - kToolRowSize;
}


// Checks that transforms [first, first + 3) are `motion` without joint about three different
// axes; returns what is wrong, or "".
std::string checkTriple(const KinematicModel& model, int first, Motion motion) {
  bool seen[3] = {false, false, false};
  for (int k = first; k < first + 3; ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    const int a = static_cast<int>(t.axis);
    if (t.motion != motion || t.joint >= 0 || seen[a]) return describeTransform(model, k);
    seen[a] = true;
  }
  return "";
}

void requireBaseRow(const KinematicModel& model, const std::string& who) {
  const std::string expected =
      ": the model '" + model.name +
      "' must start with the base row Tx Ty Tz Rx Ry Rz (three translations along x, y and z, "
      "then three rotations about three different axes, none driven by a joint)";
  if (parameterCount(model) < kBaseRowSize + kToolRowSize) {
    throw InputError(who + expected + "; its chain has only " +
                     std::to_string(parameterCount(model)) + " transforms");
  }
  std::string wrong = checkTriple(model, 0, Motion::kTranslation);
  if (wrong.empty()) wrong = checkTriple(model, 3, Motion::kRotation);
  if (!wrong.empty()) throw InputError(who + expected + "; " + wrong);
}

void requireToolRow(const KinematicModel& model, const std::string& who) {
  const std::string expected =
      ": the model '" + model.name +
      "' must end with the tool row Tx Ty Tz (three translations along x, y and z in the flange "
      "frame, none driven by a joint)";
  if (parameterCount(model) < kBaseRowSize + kToolRowSize) {
    throw InputError(who + expected + "; its chain has only " +
                     std::to_string(parameterCount(model)) + " transforms");
  }
  const std::string wrong = checkTriple(model, toolRowStart(model), Motion::kTranslation);
  if (!wrong.empty()) throw InputError(who + expected + "; " + wrong);
}

Eigen::Vector3d toolOffsetOf(const KinematicModel& model) {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  const int first = toolRowStart(model);
  for (int k = first; k < first + kToolRowSize; ++k) {
    const ElementaryTransform& e = model.chain[static_cast<size_t>(k)];
    t[static_cast<int>(e.axis)] = e.nominal;
  }
  return t;
}

// Angles (alpha, beta, gamma) with R = R_i(alpha) R_j(beta) R_k(gamma) for three different
// axes i, j, k; beta in [-pi/2, pi/2]. Gamma is taken from what remains after alpha and beta, so
// that the product is R to rounding even near gimbal lock (cos beta -> 0), where alpha and gamma
// turn about almost the same axis and only their sum is determined; at lock alpha = 0.
Eigen::Vector3d decomposeRotation(const Eigen::Matrix3d& R, int i, int j, int k) {
  // +1 when (i, j, k) is a cyclic order of (x, y, z), -1 otherwise.
  const double e = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double cos_beta = std::hypot(R(i, i), R(i, j));
  const double beta = std::atan2(e * R(i, k), cos_beta);
  const double alpha = cos_beta > 1e-12 ? std::atan2(-e * R(j, k), R(k, k)) : 0.0;
  const Eigen::Matrix3d N =
      elementaryTransform(Motion::kRotation, static_cast<Axis>(j), beta).linear().transpose() *
      elementaryTransform(Motion::kRotation, static_cast<Axis>(i), alpha).linear().transpose() * R;
  const int k1 = (k + 1) % 3;
  const int k2 = (k + 2) % 3;
  const double gamma = std::atan2(N(k2, k1), N(k1, k1));
  return {alpha, beta, gamma};
}

// Angle of a rotation, accurate near 0 too (acos of the trace is not).
double rotationAngle(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d axis(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * axis.norm(), 0.5 * (R.trace() - 1.0));
}

// Second-to-first principal extent of a weighted point set (0 for coincident points).
double planarity(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& w,
                 double total) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < points.size(); ++i) centroid += w[i] * points[i];
  centroid /= total;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d d = points[i] - centroid;
    scatter += w[i] * d * d.transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(scatter);
  const Eigen::Vector3d s = svd.singularValues().cwiseSqrt();
  return s[0] > 0.0 ? s[1] / s[0] : 0.0;
}

}  // namespace

Eigen::Isometry3d registerPointSets(const std::vector<Eigen::Vector3d>& p_model,
                                    const std::vector<Eigen::Vector3d>& p_measured,
                                    const std::vector<double>& weights) {
  if (p_model.size() != p_measured.size()) {
    throw InputError("point registration: " + std::to_string(p_model.size()) +
                     " model points but " + std::to_string(p_measured.size()) + " measured ones");
  }
  if (p_model.size() < 3) {
    throw InputError("point registration needs at least 3 points (got " +
                     std::to_string(p_model.size()) + ")");
  }
  if (!weights.empty() && weights.size() != p_model.size()) {
    throw InputError("point registration: " + std::to_string(weights.size()) + " weights for " +
                     std::to_string(p_model.size()) + " points");
  }
  std::vector<double> w = weights.empty() ? std::vector<double>(p_model.size(), 1.0) : weights;
  double total = 0.0;
  int weighted_points = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    if (!(std::isfinite(w[i]) && w[i] >= 0.0)) {
      throw InputError("point registration: weights must be finite and not negative");
    }
    if (!p_model[i].allFinite() || !p_measured[i].allFinite()) {
      throw InputError("point registration: point " + std::to_string(i) + " is not finite");
    }
    total += w[i];
    if (w[i] > 0.0) ++weighted_points;
  }
  if (!(total > 0.0) || weighted_points < 3) {
    throw InputError("point registration needs at least 3 points of positive weight");
  }
  if (planarity(p_model, w, total) < kCollinearTolerance ||
      planarity(p_measured, w, total) < kCollinearTolerance) {
    throw InputError(
        "point registration: the points are collinear (or coincide): the rotation about their "
        "line is not determined");
  }
  Eigen::Vector3d c_model = Eigen::Vector3d::Zero();
  Eigen::Vector3d c_measured = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < w.size(); ++i) {
    c_model += w[i] * p_model[i];
    c_measured += w[i] * p_measured[i];
  }
  c_model /= total;
  c_measured /= total;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  // cross-covariance, model x measured
  for (size_t i = 0; i < w.size(); ++i) {
    H += w[i] * (p_model[i] - c_model) * (p_measured[i] - c_measured).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  // The sign fix: the best proper rotation, never a reflection.
  Eigen::Vector3d d(1.0, 1.0, (V * U.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = V * d.asDiagonal() * U.transpose();
  T.translation() = c_measured - T.linear() * c_model;
  return T;
}

void FrameRegistrationOptions::validate() const {
  if (max_iterations < 1) {
    throw InputError("frame registration: max_iterations must be at least 1");
  }
  if (!(tolerance_mm > 0.0 && std::isfinite(tolerance_mm))) {
    throw InputError("frame registration: the tolerance must be a positive length (mm)");
  }
}

std::string frameStatusName(FrameStatus status) {
  switch (status) {
    case FrameStatus::kConverged:
      return "converged";
    case FrameStatus::kIterationLimit:
      return "iteration limit";
    case FrameStatus::kDegenerate:
      return "degenerate";
    case FrameStatus::kInvalidProblem:
      return "invalid problem";
  }
  return "?";
}

bool FrameEstimate::usable() const {
  return (status == FrameStatus::kConverged || status == FrameStatus::kIterationLimit) &&
         T_world_base.matrix().allFinite() && tool_offset_mm.allFinite();
}

std::string FrameEstimate::briefReport() const {
  std::ostringstream out;
  out.precision(6);
  out << "frames: " << frameStatusName(status) << " after " << iterations
      << " iterations: " << message << "\n";
  if (!usable()) return out.str();
  const Eigen::AngleAxisd rotation(T_world_base.linear());
  out << "  base in world: translation (" << T_world_base.translation().transpose()
      << ") mm, rotation " << rotation.angle() * kRadToDeg << " deg about ("
      << rotation.axis().transpose() << ")\n";
  out << "  tool offset (" << tool_offset_mm.transpose() << ") mm"
      << (tool_estimated ? "" : " (kept)") << "\n";
  out.precision(4);
  out << "  position error (mm) mean " << initial.mean_mm << " -> " << final.mean_mm << ", max "
      << initial.max_mm << " -> " << final.max_mm << "\n";
  if (gimbal_margin_rad < 10.0 * kDegToRad) {
    out << "  warning: the base row's middle rotation is " << gimbal_margin_rad * kRadToDeg
        << " deg from +-90 deg (gimbal lock): one base tilt is poorly identifiable\n";
  }
  return out.str();
}

Eigen::Isometry3d baseRowTransform(const KinematicModel& model) {
  requireBaseRow(model, "base row");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int k = 0; k < kBaseRowSize; ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    T = T * elementaryTransform(t.motion, t.axis, t.nominal);
  }
  return T;
}

KinematicModel withWorldFrame(const KinematicModel& model, const Eigen::Isometry3d& T_world_base) {
  requireBaseRow(model, "world frame");
  if (!T_world_base.matrix().allFinite()) {
    throw InputError("world frame: the transform is not finite");
  }
  KinematicModel out = model;
  for (int k = 0; k < 3; ++k) {
    ElementaryTransform& t = out.chain[static_cast<size_t>(k)];
    t.nominal = T_world_base.translation()[static_cast<int>(t.axis)];
  }
  const Eigen::Vector3d angles = decomposeRotation(
      T_world_base.linear(), static_cast<int>(model.chain[3].axis),
      static_cast<int>(model.chain[4].axis), static_cast<int>(model.chain[5].axis));
  for (int k = 0; k < 3; ++k) out.chain[static_cast<size_t>(3 + k)].nominal = angles[k];
  return out;
}

KinematicModel withToolOffset(const KinematicModel& model, const Eigen::Vector3d& tool_offset_mm) {
  requireToolRow(model, "tool offset");
  if (!tool_offset_mm.allFinite()) throw InputError("tool offset: the offset is not finite");
  KinematicModel out = model;
  const int first = toolRowStart(model);
  for (int k = first; k < first + kToolRowSize; ++k) {
    ElementaryTransform& t = out.chain[static_cast<size_t>(k)];
    t.nominal = tool_offset_mm[static_cast<int>(t.axis)];
  }
  return out;
}

KinematicModel withFrames(const KinematicModel& model, const FrameEstimate& frames) {
  return withToolOffset(withWorldFrame(model, frames.T_world_base), frames.tool_offset_mm);
}

FrameEstimate estimateWorldAndTool(const KinematicModel& model, const MeasurementSet& data,
                                   const FrameRegistrationOptions& options) {
  options.validate();
  requireBaseRow(model, "frame registration");
  requireToolRow(model, "frame registration");
  FrameEstimate estimate;
  estimate.tool_estimated = options.estimate_tool;
  estimate.tool_offset_mm = toolOffsetOf(model);
  const int n = parameterCount(model);
  const int m = data.size();
  if (m < 3) {
    estimate.message = "at least 3 poses are needed (got " + std::to_string(m) + ")";
    return estimate;
  }
  for (const Measurement& meas : data.measurements) {
    if (meas.q.size() != jointCount(model)) {
      estimate.message = "a measurement has " + std::to_string(meas.q.size()) +
                         " joint values, the model " + std::to_string(jointCount(model)) +
                         " joints";
      return estimate;
    }
    if (!meas.q.allFinite() || !meas.p_world_tcp_mm.allFinite()) {
      estimate.message = "a measurement holds a value that is not finite";
      return estimate;
    }
  }
  estimate.initial = positionErrors(model, Eigen::VectorXd::Zero(n), data);

  // Flange poses in the base frame, nominal geometry: the transforms between the two rows.
  std::vector<Eigen::Matrix3d> R_flange(static_cast<size_t>(m));
  std::vector<Eigen::Vector3d> p_flange(static_cast<size_t>(m));
  std::vector<Eigen::Vector3d> p_measured(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) {
    const Measurement& meas = data.measurements[static_cast<size_t>(i)];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int k = kBaseRowSize; k < toolRowStart(model); ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      T = T * elementaryTransform(t.motion, t.axis, transformValue(t, meas.q, 0.0));
    }
    R_flange[static_cast<size_t>(i)] = T.linear();
    p_flange[static_cast<size_t>(i)] = T.translation();
    p_measured[static_cast<size_t>(i)] = meas.p_world_tcp_mm;
  }

  // The linear problem of step (b) has the singular values of [R_f,i  I] whatever R_wb is.
  Eigen::MatrixXd A(3 * m, 6);
  for (int i = 0; i < m; ++i) {
    A.block<3, 3>(3 * i, 0) = R_flange[static_cast<size_t>(i)];
    A.block<3, 3>(3 * i, 3) = Eigen::Matrix3d::Identity();
  }
  if (options.estimate_tool) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
    const Eigen::VectorXd& s = svd.singularValues();
    if (!(s[5] > kSeparableTolerance * s[0])) {
      estimate.status = FrameStatus::kDegenerate;
      estimate.message =
          "the flange orientations of these poses are (nearly) all the same: the tool offset "
          "cannot be told from the base translation";
      return estimate;
    }
  }

  Eigen::Vector3d tool = estimate.tool_offset_mm;
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> p_model(static_cast<size_t>(m));
  Eigen::VectorXd rhs(3 * m);
  estimate.status = FrameStatus::kIterationLimit;
  estimate.message = "reached the iteration limit of " + std::to_string(options.max_iterations);
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // (a) Given the tool offset, the rigid registration.
    for (int i = 0; i < m; ++i) {
      p_model[static_cast<size_t>(i)] =
          R_flange[static_cast<size_t>(i)] * tool + p_flange[static_cast<size_t>(i)];
    }
    Eigen::Isometry3d T;
    try {
      T = registerPointSets(p_model, p_measured);
    } catch (const InputError& e) {
      estimate.status = FrameStatus::kDegenerate;
      estimate.message = e.message();
      return estimate;
    }
    Eigen::Vector3d new_tool = tool;
    // (b) Given the rotation, the tool offset and the base translation by linear least squares:
    // p_i - R p_f,i = R R_f,i t + t_wb.
    if (options.estimate_tool) {
      const Eigen::Matrix3d& R = T.linear();
      Eigen::MatrixXd A_rotated(3 * m, 6);
      for (int i = 0; i < m; ++i) {
        A_rotated.block<3, 3>(3 * i, 0) = R * R_flange[static_cast<size_t>(i)];
        A_rotated.block<3, 3>(3 * i, 3) = Eigen::Matrix3d::Identity();
        rhs.segment<3>(3 * i) =
            p_measured[static_cast<size_t>(i)] - R * p_flange[static_cast<size_t>(i)];
      }
      const Eigen::Matrix<double, 6, 1> x = A_rotated.colPivHouseholderQr().solve(rhs);
      new_tool = x.head<3>();
      T.translation() = x.tail<3>();
    }
    const double change =
        std::max({(new_tool - tool).norm(), (T.translation() - T_world_base.translation()).norm(),
                  1000.0 * rotationAngle(T.linear() * T_world_base.linear().transpose())});
    tool = new_tool;
    T_world_base = T;
    estimate.iterations = iteration;
    if (!options.estimate_tool || change <= options.tolerance_mm) {
      estimate.status = FrameStatus::kConverged;
      estimate.message = options.estimate_tool ? "the frames stopped changing"
                                               : "world frame by one rigid registration";
      break;
    }
  }
  estimate.T_world_base = T_world_base;
  estimate.tool_offset_mm = tool;
  const KinematicModel registered = withFrames(model, estimate);
  for (int k = 0; k < kBaseRowSize; ++k) {
    estimate.base_row_values[k] = registered.chain[static_cast<size_t>(k)].nominal;
  }
  estimate.gimbal_margin_rad = 0.5 * kPi - std::abs(estimate.base_row_values[4]);
  estimate.final = positionErrors(registered, Eigen::VectorXd::Zero(n), data);
  std::ostringstream msg;
  msg.precision(4);
  msg << estimate.message << "; position error rms " << estimate.initial.rms_mm << " -> "
      << estimate.final.rms_mm << " mm";
  estimate.message = msg.str();
  return estimate;
}

nlohmann::json toJson(const FrameEstimate& frames, const KinematicModel& model) {
  nlohmann::json out;
  out["status"] = frameStatusName(frames.status);
  out["message"] = frames.message;
  out["iterations"] = frames.iterations;
  nlohmann::json T = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    T.push_back({frames.T_world_base.matrix()(r, 0), frames.T_world_base.matrix()(r, 1),
                 frames.T_world_base.matrix()(r, 2), frames.T_world_base.matrix()(r, 3)});
  }
  out["T_world_base_mm"] = T;
  nlohmann::json values = nlohmann::json::array();
  for (int k = 0; k < kBaseRowSize && k < parameterCount(model); ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    values.push_back({{"name", t.parameter_name},
                      {"unit", parameterUnit(t.motion)},
                      {"value", frames.base_row_values[k]}});
  }
  out["base_row"] = values;
  out["tool_offset_mm"] = {frames.tool_offset_mm.x(), frames.tool_offset_mm.y(),
                           frames.tool_offset_mm.z()};
  out["tool_estimated"] = frames.tool_estimated;
  out["gimbal_margin_rad"] = frames.gimbal_margin_rad;
  out["initial"] = toJson(frames.initial);
  out["final"] = toJson(frames.final);
  return out;
}

namespace {

// The model with its target rows removed, and the tool offset moved by `target_offset_mm` (in
// the TCP frame, which the translation-only tool row leaves parallel to the flange frame).
KinematicModel singleTargetModel(const KinematicModel& model, int target) {
  KinematicModel out = model;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  out.chain.clear();
  for (const ElementaryTransform& t : model.chain) {
    if (t.target < 0) {
      out.chain.push_back(t);
    } else if (t.target == target) {
      if (t.isRotation()) {
        throw InputError("frame registration: target '" + model.targets[static_cast<size_t>(target)] +
                         "' has a rotation; target rows must be translations");
      }
      offset[static_cast<int>(t.axis)] += t.nominal;
    }
  }
  out.rows.erase(std::remove_if(out.rows.begin(), out.rows.end(),
                                [&](const ChainRow& row) { return row.first >= parameterCount(out); }),
                 out.rows.end());
  out.targets.clear();
  requireToolRow(out, "frame registration");
  return withToolOffset(out, toolOffsetOf(out) + offset);
}

int toolRotationRow(const KinematicModel& model) {
  for (size_t r = 0; r < model.rows.size(); ++r) {
    if (model.rows[r].name == "tool_rotation") return static_cast<int>(r);
  }
  return -1;
}

}  // namespace

Eigen::Matrix3d estimateToolRotation(const KinematicModel& model, const MeasurementSet& data) {
  requireBaseRow(model, "tool rotation");
  const int tool = toolRowStart(model);
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  int count = 0;
  for (const Measurement& m : data.measurements) {
    if (!m.has_orientation) continue;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int k = 0; k < tool; ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      T = T * elementaryTransform(t.motion, t.axis, transformValue(t, m.q, 0.0));
    }
    sum += T.linear().transpose() * m.R_world_tcp;
    ++count;
  }
  if (count == 0) throw InputError("tool rotation: no measurement has an orientation");
  return nearestRotation(sum / count);
}

KinematicModel withToolRotation(const KinematicModel& model, const Eigen::Matrix3d& R_flange_tool) {
  if (!R_flange_tool.allFinite()) throw InputError("tool rotation: the rotation is not finite");
  KinematicModel out = model;
  const int tool = toolRowStart(model);
  int first = -1;
  Eigen::Matrix3d R_old = Eigen::Matrix3d::Identity();
  const int row = toolRotationRow(model);
  if (row >= 0) {
    first = model.rows[static_cast<size_t>(row)].first;
    for (int k = first; k < first + 3; ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      R_old = R_old * elementaryTransform(t.motion, t.axis, t.nominal).linear();
    }
  } else {
    first = tool;
    std::vector<ElementaryTransform> rotations(3);
    const char* names[] = {"tool.rx", "tool.ry", "tool.rz"};
    for (int a = 0; a < 3; ++a) {
      rotations[static_cast<size_t>(a)].motion = Motion::kRotation;
      rotations[static_cast<size_t>(a)].axis = static_cast<Axis>(a);
      rotations[static_cast<size_t>(a)].parameter_name = names[a];
    }
    out.chain.insert(out.chain.begin() + first, rotations.begin(), rotations.end());
    for (ChainRow& r : out.rows) {
      if (r.first >= first) r.first += 3;
    }
    ChainRow rotation_row{"tool_rotation", RowConvention::kElementary, first, 3};
    auto at = std::find_if(out.rows.begin(), out.rows.end(),
                           [&](const ChainRow& r) { return r.first > first; });
    out.rows.insert(at, rotation_row);
  }
  const Eigen::Vector3d angles = decomposeRotation(R_flange_tool, 0, 1, 2);
  for (int a = 0; a < 3; ++a) out.chain[static_cast<size_t>(first + a)].nominal = angles[a];
  // The tool offset was stated in the frame turned by R_old; keep the TCP where it was.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  const int translations = first + 3;
  for (int k = translations; k < translations + kToolRowSize; ++k) {
    offset[static_cast<int>(out.chain[static_cast<size_t>(k)].axis)] =
        out.chain[static_cast<size_t>(k)].nominal;
  }
  const Eigen::Vector3d moved = R_flange_tool.transpose() * (R_old * offset);
  for (int k = translations; k < translations + kToolRowSize; ++k) {
    ElementaryTransform& t = out.chain[static_cast<size_t>(k)];
    t.nominal = moved[static_cast<int>(t.axis)];
  }
  validateModel(out);
  return out;
}

KinematicModel withRegisteredFrames(const KinematicModel& model, const MeasurementSet& data,
                                    const FrameRegistrationOptions& options, FrameEstimate* frames) {
  // The target measured most carries the world frame.
  std::vector<int> counts(model.targets.size() + 1, 0);
  for (const Measurement& m : data.measurements) {
    if (m.target >= -1 && m.target < static_cast<int>(model.targets.size())) {
      ++counts[static_cast<size_t>(m.target + 1)];
    }
  }
  const int main_target =
      static_cast<int>(std::max_element(counts.begin(), counts.end()) - counts.begin()) - 1;
  auto measurementsOf = [&](int target) {
    MeasurementSet out;
    out.source = data.source;
    for (const Measurement& m : data.measurements) {
      if (m.target == target) {
        out.measurements.push_back(m);
        out.measurements.back().target = -1;
      }
    }
    return out;
  };
  const MeasurementSet main_data = measurementsOf(main_target);
  const KinematicModel main_model = singleTargetModel(model, main_target);
  FrameEstimate estimate = estimateWorldAndTool(main_model, main_data, options);
  if (frames != nullptr) *frames = estimate;
  if (!estimate.usable()) return model;

  const Eigen::Vector3d tool_before = toolOffsetOf(model);
  KinematicModel out = withWorldFrame(model, estimate.T_world_base);
  if (main_target < 0) out = withToolOffset(out, estimate.tool_offset_mm);
  // Each target's offset in the TCP frame, from its own measurements with the world frame fixed.
  FrameRegistrationOptions per_target = options;
  for (size_t k = 0; k < model.targets.size(); ++k) {
    const MeasurementSet target_data = measurementsOf(static_cast<int>(k));
    if (target_data.size() < 3) continue;
    const KinematicModel target_model =
        withWorldFrame(singleTargetModel(model, static_cast<int>(k)), estimate.T_world_base);
    per_target.estimate_tool = true;
    const FrameEstimate target_frames = estimateWorldAndTool(target_model, target_data, per_target);
    if (!target_frames.usable()) continue;
    const Eigen::Vector3d offset = target_frames.tool_offset_mm - tool_before;
    for (ElementaryTransform& t : out.chain) {
      if (t.target == static_cast<int>(k) && !t.isRotation()) t.nominal = offset[static_cast<int>(t.axis)];
    }
  }
  if (hasOrientation(data)) {
    out = withToolRotation(out, estimateToolRotation(out, data));
  }
  validateModel(out);
  return out;
}

}  // namespace kincal
