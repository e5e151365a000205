#include "kincal/identify/cross_validation.hpp"

#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/model/units.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/random.hpp"

namespace kincal {
namespace {

nlohmann::json finiteOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

// Fisher-Yates with the platform-independent generator.
std::vector<int> shuffledIndices(int count, std::uint64_t seed) {
  std::vector<int> order(static_cast<size_t>(count));
  std::iota(order.begin(), order.end(), 0);
  Random rng(seed);
  for (int i = count - 1; i > 0; --i) {
    const int j = static_cast<int>(rng.next() % static_cast<std::uint64_t>(i + 1));
    std::swap(order[static_cast<size_t>(i)], order[static_cast<size_t>(j)]);
  }
  return order;
}

std::vector<int> complementOf(const std::vector<int>& held_out, int count) {
  std::vector<bool> out(static_cast<size_t>(count), false);
  for (int i : held_out) out[static_cast<size_t>(i)] = true;
  std::vector<int> rest;
  for (int i = 0; i < count; ++i) {
    if (!out[static_cast<size_t>(i)]) rest.push_back(i);
  }
  return rest;
}

// Error norms of `fitted` on the poses `indices`, and orientation errors (deg, NaN where not
// measured); false when a prediction is not finite.
bool errorNorms(const MeasurementSet& data, const std::vector<int>& indices,
                const FittedModel& fitted, const PredictFunction& predict,
                std::vector<Eigen::Vector3d>* residuals, std::vector<double>* norms,
                std::vector<double>* orientation_deg = nullptr) {
  for (int i : indices) {
    const Measurement& m = data.measurements[static_cast<size_t>(i)];
    const Eigen::Isometry3d T = predict(fitted, m);
    const Eigen::Vector3d r = m.p_world_tcp_mm - T.translation();
    if (!r.allFinite() || !T.linear().allFinite()) return false;
    if (residuals != nullptr) residuals->push_back(r);
    norms->push_back(r.norm());
    if (orientation_deg != nullptr) {
      orientation_deg->push_back(
          m.has_orientation ? orientationError(m.R_world_tcp, T.linear()).norm() * kRadToDeg
                            : std::numeric_limits<double>::quiet_NaN());
    }
  }
  return true;
}


void appendStatistics(std::ostringstream& out, const char* label, const ErrorStatistics& s) {
  out << "  " << label << ": mean " << s.mean_mm << ", rms " << s.rms_mm << ", p95 " << s.p95_mm
      << ", max " << s.max_mm << " mm (" << s.count << " errors)\n";
}

}  // namespace

bool parseCrossValidationScheme(const std::string& text, CrossValidationScheme* out) {
  if (text == "holdout") {
    *out = CrossValidationScheme::kHoldOut;
  } else if (text == "kfold") {
    *out = CrossValidationScheme::kKFold;
  } else if (text == "loo") {
    *out = CrossValidationScheme::kLeaveOneOut;
  } else {
    return false;
  }
  return true;
}

std::string crossValidationSchemeName(CrossValidationScheme scheme) {
  switch (scheme) {
    case CrossValidationScheme::kHoldOut:
      return "holdout";
    case CrossValidationScheme::kKFold:
      return "kfold";
    case CrossValidationScheme::kLeaveOneOut:
      return "loo";
  }
  return "?";
}

std::string crossValidationStatusName(CrossValidationStatus status) {
  switch (status) {
    case CrossValidationStatus::kOk:
      return "ok";
    case CrossValidationStatus::kSomeFoldsFailed:
      return "some folds failed";
    case CrossValidationStatus::kAllFoldsFailed:
      return "all folds failed";
  }
  return "?";
}

void CrossValidationOptions::validate() const {
  if (scheme == CrossValidationScheme::kKFold && folds < 2) {
    throw InputError("cross-validation: k-fold needs at least 2 folds (got " +
                     std::to_string(folds) + ")");
  }
  if (scheme == CrossValidationScheme::kHoldOut &&
      !(holdout_fraction > 0.0 && holdout_fraction < 1.0)) {
    throw InputError("cross-validation: the hold-out fraction must lie in (0, 1)");
  }
}

Eigen::Isometry3d predictTargetPose(const FittedModel& fitted, const Measurement& m) {
  return forwardKinematics(fitted.model, m.q, fitted.error, m.target);
}

std::vector<int> configurationGroups(const MeasurementSet& data) {
  const int m = data.size();
  // Union-find over the measurements: joined by equal joint values and by equal labels.
  std::vector<int> parent(static_cast<size_t>(m));
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&parent](int i) {
    while (parent[static_cast<size_t>(i)] != i) {
      parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
      i = parent[static_cast<size_t>(i)];
    }
    return i;
  };
  const auto join = [&](int a, int b) {
    a = root(a);
    b = root(b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  };
  std::map<std::vector<double>, int> by_joints;
  std::map<std::string, int> by_label;
  for (int i = 0; i < m; ++i) {
    const Measurement& meas = data.measurements[static_cast<size_t>(i)];
    const std::vector<double> q(meas.q.data(), meas.q.data() + meas.q.size());
    const auto joints = by_joints.emplace(q, i);
    if (!joints.second) join(joints.first->second, i);
    if (meas.pose.empty()) continue;
    const auto label = by_label.emplace(meas.pose, i);
    if (!label.second) join(label.first->second, i);
  }
  std::vector<int> group_of(static_cast<size_t>(m), -1);
  std::vector<int> number_of_root(static_cast<size_t>(m), -1);
  int groups = 0;
  for (int i = 0; i < m; ++i) {
    int& number = number_of_root[static_cast<size_t>(root(i))];
    if (number < 0) number = groups++;
    group_of[static_cast<size_t>(i)] = number;
  }
  return group_of;
}

int groupCount(const std::vector<int>& group_of) {
  int count = 0;
  for (int g : group_of) count = std::max(count, g + 1);
  return count;
}

std::vector<std::vector<int>> groupMembers(const std::vector<int>& group_of) {
  std::vector<std::vector<int>> members(static_cast<size_t>(groupCount(group_of)));
  for (size_t i = 0; i < group_of.size(); ++i) {
    members[static_cast<size_t>(group_of[i])].push_back(static_cast<int>(i));
  }
  return members;
}

std::vector<std::vector<int>> crossValidationFolds(int pose_count,
                                                   const CrossValidationOptions& options) {
  std::vector<int> each_alone(static_cast<size_t>(std::max(pose_count, 0)));
  std::iota(each_alone.begin(), each_alone.end(), 0);
  return crossValidationFolds(each_alone, options);
}

std::vector<std::vector<int>> crossValidationFolds(const std::vector<int>& group_of,
                                                   const CrossValidationOptions& options) {
  options.validate();
  const std::vector<std::vector<int>> members = groupMembers(group_of);
  const int groups = static_cast<int>(members.size());
  const bool grouped = groups < static_cast<int>(group_of.size());
  const std::string unit = grouped ? " configurations" : " poses";
  if (groups < 2) {
    throw InputError("cross-validation needs at least 2" + unit + " (got " +
                     std::to_string(groups) + ")");
  }
  // Folds of group numbers, then each expanded to its measurements.
  std::vector<std::vector<int>> group_folds;
  switch (options.scheme) {
    case CrossValidationScheme::kLeaveOneOut:
      for (int g = 0; g < groups; ++g) group_folds.push_back({g});
      break;
    case CrossValidationScheme::kHoldOut: {
      const int held = std::clamp(
          static_cast<int>(std::lround(options.holdout_fraction * groups)), 1, groups - 1);
      const std::vector<int> order = shuffledIndices(groups, options.seed);
      group_folds.emplace_back(order.begin(), order.begin() + held);
      break;
    }
    case CrossValidationScheme::kKFold: {
      if (options.folds > groups) {
        throw InputError("cross-validation: " + std::to_string(options.folds) +
                         " folds asked for " + std::to_string(groups) + unit +
                         "; use at most one fold per" + (grouped ? " configuration" : " pose"));
      }
      const std::vector<int> order = shuffledIndices(groups, options.seed);
      const int k = options.folds;
      int start = 0;
      for (int f = 0; f < k; ++f) {
        // The first (groups mod k) folds take one group more.
        const int size = groups / k + (f < groups % k ? 1 : 0);
        group_folds.emplace_back(order.begin() + start, order.begin() + start + size);
        start += size;
      }
      break;
    }
  }
  std::vector<std::vector<int>> folds;
  for (const std::vector<int>& group_fold : group_folds) {
    std::vector<int> fold;
    for (int g : group_fold) {
      const std::vector<int>& rows = members[static_cast<size_t>(g)];
      fold.insert(fold.end(), rows.begin(), rows.end());
    }
    std::sort(fold.begin(), fold.end());
    folds.push_back(std::move(fold));
  }
  return folds;
}

CrossValidationResult crossValidate(const MeasurementSet& data,
                                    const CrossValidationOptions& options, const FitFunction& fit,
                                    const PredictFunction& predict,
                                    const std::optional<FittedModel>& before) {
  if (!fit) throw InputError("cross-validation: no fit function given");
  const PredictFunction predictor = predict ? predict : PredictFunction(predictTargetPose);
  CrossValidationResult result;
  result.scheme = options.scheme;
  result.pose_count = data.size();
  const std::vector<int> group_of = configurationGroups(data);
  result.group_count = groupCount(group_of);
  const std::vector<std::vector<int>> folds = crossValidationFolds(group_of, options);
  result.fold_count = static_cast<int>(folds.size());
  result.has_before = before.has_value();

  std::vector<double> training_norms, held_out_norms, before_norms;
  for (size_t f = 0; f < folds.size(); ++f) {
    FoldResult fold;
    fold.fold = static_cast<int>(f);
    fold.held_out = folds[f];
    fold.training = complementOf(fold.held_out, data.size());
    const FittedModel fitted = fit(subset(data, fold.training));
    fold.message = fitted.message;
    fold.ok = fitted.ok;
    std::vector<double> train, held, held_orientation;
    std::vector<Eigen::Vector3d> residuals;
    if (fold.ok && !errorNorms(data, fold.training, fitted, predictor, nullptr, &train)) {
      fold.ok = false;
      fold.message += (fold.message.empty() ? "" : "; ") +
                      std::string("the fitted model predicts non-finite positions");
    }
    if (fold.ok && !errorNorms(data, fold.held_out, fitted, predictor, &residuals, &held,
                               &held_orientation)) {
      fold.ok = false;
      fold.message += (fold.message.empty() ? "" : "; ") +
                      std::string("the fitted model predicts non-finite positions");
    }
    if (!fold.ok) {
      ++result.failed_folds;
      result.folds.push_back(std::move(fold));
      continue;
    }
    fold.training_errors = statisticsOf(train);
    fold.held_out_errors = statisticsOf(held);
    training_norms.insert(training_norms.end(), train.begin(), train.end());
    for (size_t h = 0; h < fold.held_out.size(); ++h) {
      const int i = fold.held_out[h];
      const Measurement& m = data.measurements[static_cast<size_t>(i)];
      HeldOutPose pose;
      pose.pose = i;
      pose.fold = fold.fold;
      pose.source_line = m.source_line;
      pose.residual_mm = residuals[h];
      pose.error_mm = held[h];
      pose.orientation_error_deg = held_orientation[h];
      pose.before_mm = std::numeric_limits<double>::quiet_NaN();
      pose.before_orientation_deg = std::numeric_limits<double>::quiet_NaN();
      if (before) {
        const Eigen::Isometry3d T = predictor(*before, m);
        pose.before_mm = (m.p_world_tcp_mm - T.translation()).norm();
        if (m.has_orientation) {
          pose.before_orientation_deg =
              orientationError(m.R_world_tcp, T.linear()).norm() * kRadToDeg;
        }
      }
      result.poses.push_back(pose);
    }
    result.folds.push_back(std::move(fold));
  }
  std::sort(result.poses.begin(), result.poses.end(),
            [](const HeldOutPose& a, const HeldOutPose& b) { return a.pose < b.pose; });
  std::vector<double> orientation_after, orientation_before;
  for (const HeldOutPose& pose : result.poses) {
    held_out_norms.push_back(pose.error_mm);
    if (before) before_norms.push_back(pose.before_mm);
    orientation_after.push_back(pose.orientation_error_deg);
    orientation_before.push_back(pose.before_orientation_deg);
  }
  result.orientation_after = angularStatisticsOf(orientation_after);
  result.orientation_before = angularStatisticsOf(orientation_before);
  result.after = statisticsOf(held_out_norms);
  result.training = statisticsOf(training_norms);
  if (before) result.before = statisticsOf(before_norms);

  const int succeeded = result.fold_count - result.failed_folds;
  std::ostringstream msg;
  msg.precision(4);
  msg << crossValidationSchemeName(options.scheme) << " over " << result.pose_count << " poses";
  if (result.group_count < result.pose_count) {
    msg << " in " << result.group_count << " configurations (held out whole)";
  }
  msg << ": " << succeeded << " of " << result.fold_count << " folds fitted";
  if (succeeded == 0) {
    result.status = CrossValidationStatus::kAllFoldsFailed;
    msg << "; no held-out errors";
  } else {
    result.status = result.failed_folds == 0 ? CrossValidationStatus::kOk
                                             : CrossValidationStatus::kSomeFoldsFailed;
    msg << "; held-out rms " << result.after.rms_mm << " mm on " << result.after.count << " poses";
    if (result.failed_folds > 0) {
      msg << " (" << result.pose_count - result.after.count
          << " poses of failed folds not predicted)";
    }
  }
  result.message = msg.str();
  return result;
}

std::string CrossValidationResult::briefReport() const {
  std::ostringstream out;
  out.precision(4);
  out << "cross-validation: " << crossValidationStatusName(status) << ": " << message << "\n";
  for (const FoldResult& f : folds) {
    if (!f.ok) out << "  fold " << f.fold << " failed: " << f.message << "\n";
  }
  if (!usable()) return out.str();
  if (has_before) appendStatistics(out, "before (held-out poses)", before);
  appendStatistics(out, "training", training);
  appendStatistics(out, "held out", after);
  return out.str();
}

FitFunction makeCalibrationFit(const KinematicModel& model, const std::vector<int>& candidates,
                               const IdentifiabilityOptions& identifiability,
                               const SolverOptions& solver, const Eigen::VectorXd& initial_error) {
  CalibrationRunOptions options;
  options.analysis = identifiability;
  options.solver = solver;
  return makeCalibrationRunFit(model, candidates, options, initial_error);
}

FitFunction makeCalibrationRunFit(const KinematicModel& model, const std::vector<int>& candidates,
                                  const CalibrationRunOptions& options,
                                  const Eigen::VectorXd& initial_error) {
  options.validate();
  const Eigen::VectorXd start =
      initial_error.size() == 0 ? Eigen::VectorXd::Zero(parameterCount(model)) : initial_error;
  if (start.size() != parameterCount(model)) {
    throw InputError("calibration fit: the initial error vector has " +
                     std::to_string(start.size()) + " entries, the model " +
                     std::to_string(parameterCount(model)) + " parameters");
  }
  // Inside a fold only the choice matters, not the curve of candidates behind it.
  CalibrationRunOptions fold_options = options;
  fold_options.selection_curve = false;
  return [model, candidates, fold_options, start](const MeasurementSet& training) {
    FittedModel fitted;
    fitted.model = model;
    fitted.error = start;
    const CalibrationRun run =
        runCalibration(model, training, candidates, fold_options, start);
    const IdentifiabilityResult& analysis = run.analysis;
    if (analysis.identifiable.empty()) {
      fitted.message = "no identifiable parameters: " + analysis.message;
      return fitted;
    }
    const CalibrationResult& calibration = run.result;
    fitted.ok = calibration.usable();
    fitted.message = statusName(calibration.status) + " after " +
                     std::to_string(calibration.iterations) + " iterations, " +
                     std::to_string(analysis.identifiable.size()) + " of " +
                     std::to_string(analysis.candidates.size()) + " parameters " +
                     (run.selection ? "chosen by cross-validation" : "identified");
    if (!fitted.ok) fitted.message += ": " + calibration.message;
    if (fitted.ok) fitted.error = calibration.error;
    return fitted;
  };
}

nlohmann::json toJson(const CrossValidationResult& result) {
  nlohmann::json out;
  out["scheme"] = crossValidationSchemeName(result.scheme);
  out["status"] = crossValidationStatusName(result.status);
  out["message"] = result.message;
  out["pose_count"] = result.pose_count;
  out["group_count"] = result.group_count;
  out["folds_hold_out"] = "whole configurations (rows with the same joint values or pose label)";
  out["fold_count"] = result.fold_count;
  out["failed_folds"] = result.failed_folds;
  out["before"] = result.has_before ? toJson(result.before) : nlohmann::json(nullptr);
  out["after"] = toJson(result.after);
  out["training"] = toJson(result.training);
  if (result.orientation_after.count > 0) {
    out["orientation_after_deg"] = toJson(result.orientation_after);
    out["orientation_before_deg"] =
        result.has_before ? toJson(result.orientation_before) : nlohmann::json(nullptr);
  }
  nlohmann::json folds = nlohmann::json::array();
  for (const FoldResult& f : result.folds) {
    nlohmann::json fold = {{"fold", f.fold},
                           {"ok", f.ok},
                           {"message", f.message},
                           {"training", f.training},
                           {"held_out", f.held_out}};
    fold["training_errors"] = f.ok ? toJson(f.training_errors) : nlohmann::json(nullptr);
    fold["held_out_errors"] = f.ok ? toJson(f.held_out_errors) : nlohmann::json(nullptr);
    folds.push_back(fold);
  }
  out["folds"] = folds;
  nlohmann::json poses = nlohmann::json::array();
  for (const HeldOutPose& p : result.poses) {
    poses.push_back({{"pose", p.pose},
                     {"fold", p.fold},
                     {"source_line", p.source_line},
                     {"residual_mm", {p.residual_mm.x(), p.residual_mm.y(), p.residual_mm.z()}},
                     {"error_mm", finiteOrNull(p.error_mm)},
                     {"before_mm", finiteOrNull(p.before_mm)},
                     {"orientation_error_deg", finiteOrNull(p.orientation_error_deg)},
                     {"before_orientation_deg", finiteOrNull(p.before_orientation_deg)}});
  }
  out["poses"] = poses;
  return out;
}

std::string heldOutPosesCsv(const CrossValidationResult& result) {
  std::ostringstream out;
  out.precision(9);
  out << "pose,fold,source_line,dx_mm,dy_mm,dz_mm,error_mm,before_mm,orientation_error_deg,"
         "before_orientation_deg\n";
  for (const HeldOutPose& p : result.poses) {
    out << p.pose << "," << p.fold << "," << p.source_line << "," << p.residual_mm.x() << ","
        << p.residual_mm.y() << "," << p.residual_mm.z() << "," << p.error_mm << ",";
    if (std::isfinite(p.before_mm)) out << p.before_mm;
    out << ",";
    if (std::isfinite(p.orientation_error_deg)) out << p.orientation_error_deg;
    out << ",";
    if (std::isfinite(p.before_orientation_deg)) out << p.before_orientation_deg;
    out << "\n";
  }
  return out.str();
}

}  // namespace kincal
