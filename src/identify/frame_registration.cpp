#include "kincal/identify/frame_registration.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "kincal/model/elementary_transform.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/joint_errors.hpp"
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

// The frames shared by all targets: flange poses (R_flange, p_flange) in the base frame, each
// measurement's point p_measured in the world frame, and its slot (TCP or target), whose point
// in the flange frame is offsets[slot] (estimated when free[slot]).
struct SharedFrameProblem {
  std::vector<Eigen::Matrix3d> R_flange;
  std::vector<Eigen::Vector3d> p_flange;
  std::vector<Eigen::Vector3d> p_measured;
  std::vector<int> slot;
  std::vector<Eigen::Vector3d> offsets;
  std::vector<bool> free;
};

struct SharedFrameFit {
  FrameStatus status = FrameStatus::kInvalidProblem;
  std::string message;
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> offsets;
  int iterations = 0;
};

// Column of slot s's unknowns in the linear step, or -1 when the slot is fixed; *count receives
// the number of unknowns (3 per free slot and 3 for the base translation).
std::vector<int> freeColumns(const SharedFrameProblem& p, int* count) {
  std::vector<int> column(p.offsets.size(), -1);
  int next = 0;
  for (size_t s = 0; s < p.offsets.size(); ++s) {
    if (p.free[s]) {
      column[s] = next;
      next += 3;
    }
  }
  *count = next + 3;
  return column;
}

// The linear problem of step (b): p_i - R p_f,i - [fixed] R R_f,i t_s = [free] R R_f,i t_s + t_wb.
void linearStep(const SharedFrameProblem& p, const Eigen::Matrix3d& R, Eigen::MatrixXd* A,
                Eigen::VectorXd* rhs) {
  int unknowns = 0;
  const std::vector<int> column = freeColumns(p, &unknowns);
  const int m = static_cast<int>(p.p_measured.size());
  A->setZero(3 * m, unknowns);
  rhs->resize(3 * m);
  for (int i = 0; i < m; ++i) {
    const size_t ui = static_cast<size_t>(i);
    const size_t s = static_cast<size_t>(p.slot[ui]);
    rhs->segment<3>(3 * i) = p.p_measured[ui] - R * p.p_flange[ui];
    if (column[s] >= 0) {
      A->block<3, 3>(3 * i, column[s]) = R * p.R_flange[ui];
    } else {
      rhs->segment<3>(3 * i) -= R * p.R_flange[ui] * p.offsets[s];
    }
    A->block<3, 3>(3 * i, unknowns - 3) = Eigen::Matrix3d::Identity();
  }
}

// The alternation of the header, for any number of slots sharing one world frame.
SharedFrameFit fitSharedFrames(const SharedFrameProblem& p, const FrameRegistrationOptions& options) {
  SharedFrameFit fit;
  fit.offsets = p.offsets;
  const bool any_free = std::find(p.free.begin(), p.free.end(), true) != p.free.end();
  const int m = static_cast<int>(p.p_measured.size());
  Eigen::MatrixXd A;
  Eigen::VectorXd rhs;
  if (any_free) {
    // The singular values of the linear step do not depend on R: check once, at R = I.
    linearStep(p, Eigen::Matrix3d::Identity(), &A, &rhs);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
    const Eigen::VectorXd& sv = svd.singularValues();
    if (!(sv[sv.size() - 1] > kSeparableTolerance * sv[0])) {
      fit.status = FrameStatus::kDegenerate;
      fit.message =
          "the flange orientations of these poses are (nearly) all the same: the tool offset "
          "cannot be told from the base translation";
      return fit;
    }
  }
  std::vector<Eigen::Vector3d> p_model(static_cast<size_t>(m));
  fit.status = FrameStatus::kIterationLimit;
  fit.message = "reached the iteration limit of " + std::to_string(options.max_iterations);
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // (a) Given the offsets, the rigid registration of all points at once.
    for (int i = 0; i < m; ++i) {
      const size_t ui = static_cast<size_t>(i);
      p_model[ui] = p.R_flange[ui] * fit.offsets[static_cast<size_t>(p.slot[ui])] + p.p_flange[ui];
    }
    Eigen::Isometry3d T;
    try {
      T = registerPointSets(p_model, p.p_measured);
    } catch (const InputError& e) {
      fit.status = FrameStatus::kDegenerate;
      fit.message = e.message();
      return fit;
    }
    // (b) Given the rotation, the free offsets and the base translation by linear least squares.
    double change = 0.0;
    if (any_free) {
      linearStep(p, T.linear(), &A, &rhs);
      const Eigen::VectorXd x = A.colPivHouseholderQr().solve(rhs);
      int unknowns = 0;
      const std::vector<int> column = freeColumns(p, &unknowns);
      for (size_t s = 0; s < fit.offsets.size(); ++s) {
        if (column[s] < 0) continue;
        const Eigen::Vector3d t = x.segment<3>(column[s]);
        change = std::max(change, (t - fit.offsets[s]).norm());
        fit.offsets[s] = t;
      }
      T.translation() = x.tail<3>();
    }
    change = std::max(
        {change, (T.translation() - fit.T_world_base.translation()).norm(),
         1000.0 * rotationAngle(T.linear() * fit.T_world_base.linear().transpose())});
    fit.T_world_base = T;
    fit.iterations = iteration;
    if (!any_free || change <= options.tolerance_mm) {
      fit.status = FrameStatus::kConverged;
      fit.message = any_free ? "the frames stopped changing" : "world frame by one rigid registration";
      break;
    }
  }
  return fit;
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
  if (!(orientation_frame_auto_deg > 0.0 && std::isfinite(orientation_frame_auto_deg))) {
    throw InputError("frame registration: orientation_frame_auto_deg must be a positive angle");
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
  if (orientation_frame_estimated) {
    const Eigen::AngleAxisd turn(R_instrument_world);
    out << "  orientations in a frame of their own, turned " << turn.angle() * kRadToDeg
        << " deg about (" << turn.axis().transpose() << ") against the position frame: rms "
        << orientation_rms_deg_tool_only << " -> " << orientation_rms_deg << " deg\n";
  }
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
    const Eigen::VectorXd q_actual = effectiveJointValues(model, meas.q);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int k = kBaseRowSize; k < toolRowStart(model); ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      T = T * elementaryTransform(t.motion, t.axis, transformValue(t, q_actual, 0.0));
    }
    R_flange[static_cast<size_t>(i)] = T.linear();
    p_flange[static_cast<size_t>(i)] = T.translation();
    p_measured[static_cast<size_t>(i)] = meas.p_world_tcp_mm;
  }

  SharedFrameProblem problem;
  problem.R_flange = R_flange;
  problem.p_flange = p_flange;
  problem.p_measured = p_measured;
  problem.slot.assign(static_cast<size_t>(m), 0);
  problem.offsets = {estimate.tool_offset_mm};
  problem.free = {options.estimate_tool};
  const SharedFrameFit fit = fitSharedFrames(problem, options);
  estimate.status = fit.status;
  estimate.message = fit.message;
  estimate.iterations = fit.iterations;
  if (fit.status == FrameStatus::kDegenerate) return estimate;
  const Eigen::Isometry3d T_world_base = fit.T_world_base;
  const Eigen::Vector3d tool = fit.offsets[0];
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
  if (frames.orientation_rms_deg_tool_only > 0.0 || frames.orientation_frame_estimated) {
    nlohmann::json orientation = {
        {"instrument_frame_estimated", frames.orientation_frame_estimated},
        {"rms_deg_tool_rotation_only", frames.orientation_rms_deg_tool_only},
        {"rms_deg", frames.orientation_rms_deg}};
    if (frames.orientation_frame_estimated) {
      const Eigen::AngleAxisd turn(frames.R_instrument_world);
      nlohmann::json R = nlohmann::json::array();
      for (int r = 0; r < 3; ++r) {
        R.push_back({frames.R_instrument_world(r, 0), frames.R_instrument_world(r, 1),
                     frames.R_instrument_world(r, 2)});
      }
      orientation["R_instrument_world"] = R;
      orientation["angle_deg"] = turn.angle() * kRadToDeg;
      orientation["axis"] = {turn.axis().x(), turn.axis().y(), turn.axis().z()};
    }
    out["orientation"] = orientation;
  }
  return out;
}

namespace {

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
    const Eigen::VectorXd q_actual = effectiveJointValues(model, m.q);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int k = 0; k < tool; ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      T = T * elementaryTransform(t.motion, t.axis, transformValue(t, q_actual, 0.0));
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

namespace {

// Flange poses (the common chain up to the tool row) of every measurement, nominal geometry.
void flangePoses(const KinematicModel& model, const MeasurementSet& data,
                 std::vector<Eigen::Matrix3d>* R_flange, std::vector<Eigen::Vector3d>* p_flange) {
  const int tool = toolRowStart(model);
  for (const Measurement& meas : data.measurements) {
    const Eigen::VectorXd q_actual = effectiveJointValues(model, meas.q);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int k = kBaseRowSize; k < tool; ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      if (t.target >= 0) continue;
      T = T * elementaryTransform(t.motion, t.axis, transformValue(t, q_actual, 0.0));
    }
    R_flange->push_back(T.linear());
    p_flange->push_back(T.translation());
  }
}

// Nominal offset of target k in the TCP frame (its translations summed).
Eigen::Vector3d targetOffsetOf(const KinematicModel& model, int target) {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (const ElementaryTransform& t : model.chain) {
    if (t.target != target) continue;
    if (t.isRotation()) {
      throw InputError("frame registration: target '" +
                       model.targets[static_cast<size_t>(target)] +
                       "' has a rotation; target rows must be translations");
    }
    offset[static_cast<int>(t.axis)] += t.nominal;
  }
  return offset;
}

// The shared-frame problem of all measurements: slot 0 the TCP, slot k + 1 target k.
SharedFrameProblem sharedProblem(const KinematicModel& model, const MeasurementSet& data,
                                 const FrameRegistrationOptions& options) {
  SharedFrameProblem p;
  flangePoses(model, data, &p.R_flange, &p.p_flange);
  const Eigen::Vector3d tool = toolOffsetOf(model);
  const size_t slots = model.targets.size() + 1;
  std::vector<int> counts(slots, 0);
  for (const Measurement& meas : data.measurements) {
    const int slot = meas.target + 1;
    if (slot < 0 || slot >= static_cast<int>(slots)) {
      throw InputError("frame registration: a measurement names target " +
                       std::to_string(meas.target) + ", which the model does not have");
    }
    p.slot.push_back(slot);
    p.p_measured.push_back(meas.p_world_tcp_mm);
    ++counts[static_cast<size_t>(slot)];
  }
  p.offsets.push_back(tool);
  p.free.push_back(options.estimate_tool && counts[0] > 0);
  for (size_t k = 0; k + 1 < slots; ++k) {
    p.offsets.push_back(tool + targetOffsetOf(model, static_cast<int>(k)));
    p.free.push_back(counts[k + 1] > 0);
  }
  return p;
}

void checkMeasurements(const KinematicModel& model, const MeasurementSet& data,
                       FrameEstimate* estimate) {
  if (data.size() < 3) {
    estimate->message = "at least 3 poses are needed (got " + std::to_string(data.size()) + ")";
    return;
  }
  for (const Measurement& meas : data.measurements) {
    if (meas.q.size() != jointCount(model)) {
      estimate->message = "a measurement has " + std::to_string(meas.q.size()) +
                          " joint values, the model " + std::to_string(jointCount(model)) +
                          " joints";
      return;
    }
    if (!meas.q.allFinite() || !meas.p_world_tcp_mm.allFinite()) {
      estimate->message = "a measurement holds a value that is not finite";
      return;
    }
  }
  estimate->status = FrameStatus::kConverged;  // provisional: the inputs are fit to use
}

// The world frame and every measured target's offset from one fit of all measurements.
KinematicModel registerSharedFrames(const KinematicModel& model, const MeasurementSet& data,
                                    const FrameRegistrationOptions& options,
                                    FrameEstimate* estimate) {
  estimate->tool_estimated = options.estimate_tool;
  estimate->tool_offset_mm = toolOffsetOf(model);
  checkMeasurements(model, data, estimate);
  if (estimate->status != FrameStatus::kConverged) return model;
  const int n = parameterCount(model);
  estimate->initial = positionErrors(model, Eigen::VectorXd::Zero(n), data);
  const SharedFrameProblem problem = sharedProblem(model, data, options);
  const SharedFrameFit fit = fitSharedFrames(problem, options);
  estimate->status = fit.status;
  estimate->message = fit.message;
  estimate->iterations = fit.iterations;
  if (fit.status == FrameStatus::kDegenerate) return model;
  estimate->T_world_base = fit.T_world_base;
  const Eigen::Vector3d tool = problem.free[0] ? fit.offsets[0] : problem.offsets[0];
  estimate->tool_offset_mm = tool;
  KinematicModel out = withToolOffset(withWorldFrame(model, fit.T_world_base), tool);
  for (size_t k = 0; k < model.targets.size(); ++k) {
    if (!problem.free[k + 1]) continue;
    const Eigen::Vector3d offset = fit.offsets[k + 1] - tool;
    for (ElementaryTransform& t : out.chain) {
      if (t.target == static_cast<int>(k)) t.nominal = offset[static_cast<int>(t.axis)];
    }
  }
  for (int k = 0; k < kBaseRowSize; ++k) {
    estimate->base_row_values[k] = out.chain[static_cast<size_t>(k)].nominal;
  }
  estimate->gimbal_margin_rad = 0.5 * kPi - std::abs(estimate->base_row_values[4]);
  estimate->final = positionErrors(out, Eigen::VectorXd::Zero(n), data);
  std::ostringstream msg;
  msg.precision(4);
  msg << estimate->message << "; position error rms " << estimate->initial.rms_mm << " -> "
      << estimate->final.rms_mm << " mm";
  estimate->message = msg.str();
  return out;
}

// RMS orientation error (deg) of the model's nominal geometry against the data's orientations.
double orientationRmsDeg(const KinematicModel& model, const MeasurementSet& data) {
  return orientationStatistics(measurementErrors(model, Eigen::VectorXd::Zero(parameterCount(model)),
                                                 data))
      .rms_deg;
}

}  // namespace

KinematicModel withRegisteredFrames(const KinematicModel& model, const MeasurementSet& data,
                                    const FrameRegistrationOptions& options, FrameEstimate* frames) {
  options.validate();
  requireBaseRow(model, "frame registration");
  requireToolRow(model, "frame registration");
  FrameEstimate estimate;
  KinematicModel out = registerSharedFrames(model, data, options, &estimate);
  if (estimate.usable() && hasOrientation(data)) {
    out = withOrientationFrames(out, data, options, &estimate);
  }
  if (frames != nullptr) *frames = estimate;
  if (!estimate.usable()) return model;
  validateModel(out);
  return out;
}

// The orientation frames: the tool rotation always, the instrument's orientation frame when
// asked or, in auto mode, when the tool rotation alone leaves the orientations far off.
KinematicModel withOrientationFrames(const KinematicModel& model, const MeasurementSet& data,
                                     const FrameRegistrationOptions& options,
                                     FrameEstimate* estimate) {
  KinematicModel out = withToolRotation(model, estimateToolRotation(model, data));
  estimate->orientation_rms_deg_tool_only = orientationRmsDeg(out, data);
  estimate->orientation_rms_deg = estimate->orientation_rms_deg_tool_only;
  const bool wanted =
      options.orientation_frame == OrientationFrameMode::kEstimate ||
      (options.orientation_frame == OrientationFrameMode::kAuto &&
       estimate->orientation_rms_deg_tool_only > options.orientation_frame_auto_deg);
  if (!wanted) return out;
  OrientationFrames both;
  try {
    both = estimateOrientationFrames(model, data);
  } catch (const InputError&) {
    return out;  // the poses do not determine a second rotation: keep the tool rotation alone
  }
  const KinematicModel turned = withToolRotation(model, both.R_flange_tool);
  const double rms = orientationRmsDeg(turned, inPositionFrame(data, both.R_instrument_world));
  // In auto mode the instrument frame is kept only when it explains the orientations far better.
  if (options.orientation_frame == OrientationFrameMode::kAuto &&
      !(rms < 0.5 * estimate->orientation_rms_deg_tool_only)) {
    return out;
  }
  estimate->orientation_frame_estimated = true;
  estimate->R_instrument_world = both.R_instrument_world;
  estimate->orientation_rms_deg = rms;
  return turned;
}

MeasurementSet inPositionFrame(const MeasurementSet& data,
                               const Eigen::Matrix3d& R_instrument_world) {
  MeasurementSet out = data;
  for (Measurement& m : out.measurements) {
    if (m.has_orientation) m.R_world_tcp = R_instrument_world.transpose() * m.R_world_tcp;
  }
  return out;
}

namespace {

// World-frame orientations of the frame before the tool row (nominal geometry).
std::vector<Eigen::Matrix3d> flangeOrientations(const KinematicModel& model,
                                                const MeasurementSet& data) {
  const int tool = toolRowStart(model);
  std::vector<Eigen::Matrix3d> out;
  for (const Measurement& m : data.measurements) {
    if (!m.has_orientation) continue;
    const Eigen::VectorXd q_actual = effectiveJointValues(model, m.q);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int k = 0; k < tool; ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      T = T * elementaryTransform(t.motion, t.axis, transformValue(t, q_actual, 0.0));
    }
    out.push_back(T.linear());
  }
  return out;
}

// The rotation A minimising sum |A u_i - v_i|^2 (no centring: rotation vectors of relative
// rotations transform as vectors, R_meas,i R_meas,j^T = A (F_i F_j^T) A^T). Throws InputError
// when the u_i do not span two directions.
Eigen::Matrix3d rotateVectorsOnto(const std::vector<Eigen::Vector3d>& u,
                                  const std::vector<Eigen::Vector3d>& v) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < u.size(); ++i) {
    H += u[i] * v[i].transpose();
    spread += u[i] * u[i].transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> check(spread);
  if (!(check.singularValues()[1] > 1e-6 * check.singularValues()[0])) {
    throw InputError(
        "orientation frames: the poses turn the flange about one axis only; the instrument's "
        "orientation frame is not determined");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  const Eigen::Vector3d d(1.0, 1.0, (V * U.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  return V * d.asDiagonal() * U.transpose();
}

}  // namespace

OrientationFrames estimateOrientationFrames(const KinematicModel& model,
                                            const MeasurementSet& data) {
  requireBaseRow(model, "orientation frames");
  const std::vector<Eigen::Matrix3d> F = flangeOrientations(model, data);
  std::vector<Eigen::Matrix3d> M;
  for (const Measurement& m : data.measurements) {
    if (m.has_orientation) M.push_back(m.R_world_tcp);
  }
  if (M.size() < 3) {
    throw InputError("orientation frames: at least 3 measured orientations are needed (got " +
                     std::to_string(M.size()) + ")");
  }
  // Relative rotations between poses: their rotation vectors are turned by A alone. Pairs
  // turned by nearly half a turn have an ill-defined axis and are left out.
  std::vector<Eigen::Vector3d> u, v;
  const size_t count = M.size();
  for (size_t i = 0; i < count; ++i) {
    for (size_t j : {(i + 1) % count, (i + count / 2) % count}) {
      if (j == i) continue;
      const Eigen::Vector3d a = orientationError(F[i], F[j]);
      const Eigen::Vector3d b = orientationError(M[i], M[j]);
      if (a.norm() > 2.6 || b.norm() > 2.6) continue;
      u.push_back(a);
      v.push_back(b);
    }
  }
  if (u.size() < 2) {
    throw InputError("orientation frames: too few pairs of poses with a well-defined relative "
                     "rotation");
  }
  OrientationFrames out;
  out.R_instrument_world = rotateVectorsOnto(u, v);
  // Alternate the two Procrustes steps from there: each lowers sum |A F_i B - M_i|^2.
  for (out.iterations = 1; out.iterations <= 50; ++out.iterations) {
    Eigen::Matrix3d sum_b = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < count; ++i) sum_b += F[i].transpose() * out.R_instrument_world.transpose() * M[i];
    out.R_flange_tool = nearestRotation(sum_b);
    Eigen::Matrix3d sum_a = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < count; ++i) sum_a += M[i] * (F[i] * out.R_flange_tool).transpose();
    const Eigen::Matrix3d A = nearestRotation(sum_a);
    const double change = rotationAngle(A * out.R_instrument_world.transpose());
    out.R_instrument_world = A;
    if (change < 1e-13) break;
  }
  return out;
}

Eigen::Matrix3d refineInstrumentRotation(const KinematicModel& model, const Eigen::VectorXd& error,
                                         const MeasurementSet& data) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  int count = 0;
  for (const Measurement& m : data.measurements) {
    if (!m.has_orientation) continue;
    sum += m.R_world_tcp * forwardKinematics(model, m.q, error, m.target).linear().transpose();
    ++count;
  }
  if (count == 0) throw InputError("instrument rotation: no measurement has an orientation");
  return nearestRotation(sum);
}

MeasurementSet reoriented(const MeasurementSet& data, const MeasurementSet& measured,
                          const Eigen::Matrix3d& R_instrument_world) {
  MeasurementSet out = data;
  const MeasurementSet turned = inPositionFrame(measured, R_instrument_world);
  for (size_t i = 0; i < out.measurements.size(); ++i) {
    out.measurements[i].R_world_tcp = turned.measurements[i].R_world_tcp;
  }
  return out;
}

}  // namespace kincal
