// The constraint calibration from start to fit: analysis, parameter choice, solve.
#include "kincal/identify/constraint_pipeline.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "kincal/input_error.hpp"

namespace kincal {
namespace {

IdentifiabilityOptions analysisOptions(double threshold) {
  IdentifiabilityOptions o;
  o.condition_threshold = threshold;
  o.scaling = ColumnScaling::kUnitNorm;
  o.validate();
  return o;
}

/// The cross-validation the choice is scored by: by tool position when the set has two or
/// more, else by configuration (fewer folds when the groups are small; none possible: 0 folds).
ConstraintSelectionOptions selectionOptions(const ConstraintSet& set,
                                            const ConstraintRunOptions& o,
                                            const IdentifiabilityOptions& analysis) {
  ConstraintSelectionOptions s;
  s.cv.split = toolPositions(set).size() > 1 ? ConstraintSplit::kByToolPosition
                                              : ConstraintSplit::kByConfiguration;
  s.cv.folds = s.cv.split == ConstraintSplit::kByToolPosition ? o.folds
                                                              : constraintConfigurationFolds(set, o.folds);
  s.cv.analysis = analysis;
  s.cv.solver = o.solver;
  s.cv.solver.max_condition = std::max(o.solver.max_condition, o.prior_max_condition);
  s.cv.tolerance_length_mm = o.tolerance_length_mm;
  s.cv.tolerance_angle_rad = o.tolerance_angle_rad;
  s.max_scale = o.max_prior_scale;
  return s;
}

const char* ruleName(ConstraintRule rule) {
  switch (rule) {
    case ConstraintRule::kCrossValidatedPrior: return "cv";
    case ConstraintRule::kTolerancePrior: return "prior";
    case ConstraintRule::kConditionNumber: return "paper";
  }
  return "?";
}

}  // namespace

void ConstraintRunOptions::validate() const {
  if (!(condition_threshold > 1.0) || !(redundancy_condition > 1.0)) {
    throw InputError(fmt::format("condition thresholds {} and {}: expected numbers above 1",
                                 condition_threshold, redundancy_condition));
  }
  if (!(tolerance_length_mm > 0.0) || !(tolerance_angle_rad > 0.0)) {
    throw InputError(fmt::format("prior tolerances {} mm and {} rad: expected positive numbers",
                                 tolerance_length_mm, tolerance_angle_rad));
  }
  if (folds < 2) throw InputError(fmt::format("{} folds: expected at least 2", folds));
  if (!(prior_max_condition > 1.0)) {
    throw InputError(fmt::format("prior_max_condition {}: expected a number above 1",
                                 prior_max_condition));
  }
  if (!(max_prior_scale >= 1.0)) {
    throw InputError(fmt::format("widest prior {}: expected 1 or more tolerances", max_prior_scale));
  }
  solver.validate();
}

ConstraintRunOptions constraintRunOptions(ConstraintRule rule, double condition_threshold,
                                          int max_iterations, double outlier_factor,
                                          const GravityModel& compliance_gravity) {
  ConstraintRunOptions o;
  o.rule = rule;
  o.condition_threshold = condition_threshold;
  o.solver.max_iterations = max_iterations;
  o.solver.outlier_factor = outlier_factor;
  o.solver.compliance_gravity = compliance_gravity;
  o.validate();
  return o;
}

ConstraintRun runConstraintCalibration(const KinematicModel& model, const ConstraintSet& set,
                                       const std::vector<int>& candidates,
                                       const ConstraintRunOptions& options) {
  options.validate();
  ConstraintRun run;
  const bool prior = options.rule != ConstraintRule::kConditionNumber;
  run.analysis_threshold = prior ? options.redundancy_condition : options.condition_threshold;
  const IdentifiabilityOptions analysis = analysisOptions(run.analysis_threshold);
  run.start = constraintClosedFormStart(model, set);
  run.analysis = analyzeConstraintIdentifiability(model, set, candidates, analysis, run.start);
  run.solver = options.solver;
  const ConstraintSelectionOptions choice = selectionOptions(set, options, analysis);
  if (options.rule == ConstraintRule::kCrossValidatedPrior && choice.cv.folds >= 2) {
    run.selection = selectConstraintPrior(model, set, candidates, choice);
    run.prior_scale = run.selection->prior_scale;
  } else if (prior) {
    // kTolerancePrior, or groups too small to hold any configuration out: the tolerance.
    run.prior_scale = 1.0;
  }
  if (prior) {
    run.solver.max_condition = std::max(run.solver.max_condition, options.prior_max_condition);
    run.solver.prior_sigma =
        constraintPriorSigmas(model, run.analysis.analysis, run.prior_scale,
                              options.tolerance_length_mm, options.tolerance_angle_rad);
  }
  run.result =
      calibrateConstraints(model, set, run.analysis.analysis.identifiable, run.solver, run.start);
  return run;
}

ConstraintCrossValidation crossValidateRun(const KinematicModel& model, const ConstraintSet& set,
                                           const std::vector<int>& candidates,
                                           const ConstraintRunOptions& options,
                                           ConstraintSplit split, int folds,
                                           const std::function<void(int done)>& progress) {
  ConstraintCrossValidationOptions cv;
  cv.split = split;
  cv.folds = folds;
  int done = 0;
  const ConstraintFoldFit fit = [&](const ConstraintSet& train) {
    ConstraintCalibrationResult r = runConstraintCalibration(model, train, candidates, options).result;
    if (progress) progress(++done);
    return r;
  };
  return crossValidateConstraints(model, set, fit, cv);
}

ConstraintRule parseConstraintRule(const std::string& text, const std::string& what) {
  if (text == "cv") return ConstraintRule::kCrossValidatedPrior;
  if (text == "prior") return ConstraintRule::kTolerancePrior;
  if (text == "paper") return ConstraintRule::kConditionNumber;
  throw InputError(fmt::format("{} '{}' not understood; expected cv, prior or paper", what, text));
}

nlohmann::json selectionJson(const ConstraintRun& run, const ConstraintRunOptions& options,
                             const KinematicModel& model) {
  nlohmann::json out;
  if (run.selection) {
    out = toJson(*run.selection);
  } else if (run.prior_scale > 0.0) {
    const bool fallback = options.rule == ConstraintRule::kCrossValidatedPrior;
    out = {{"description", fmt::format("every parameter the analysis keeps, fitted with a "
                                       "Gaussian prior of the tolerance ({:g} mm, {:g} mrad){}",
                                       options.tolerance_length_mm,
                                       options.tolerance_angle_rad * 1e3,
                                       fallback ? ": the groups are too small to hold "
                                                  "configurations out, so no wider prior is "
                                                  "tried"
                                                : "")},
           {"prior_scale", run.prior_scale},
           {"tolerance_length_mm", options.tolerance_length_mm},
           {"tolerance_angle_mrad", options.tolerance_angle_rad * 1e3}};
  } else {
    out = {{"description", fmt::format("parameters removed while the condition number is above "
                                       "{:g}, least squares on the rest",
                                       options.condition_threshold)},
           {"condition_threshold", options.condition_threshold}};
  }
  out["rule"] = ruleName(options.rule);
  out["analysis_threshold"] = run.analysis_threshold;
  if (!run.solver.prior_sigma.empty()) {
    nlohmann::json widths = nlohmann::json::object();
    const std::vector<std::string> names = parameterNames(model);
    for (int k : run.result.parameters) {
      const double sigma = run.solver.prior_sigma[static_cast<size_t>(k)];
      const bool rotation = model.chain[static_cast<size_t>(k)].isRotation();
      widths[names[static_cast<size_t>(k)]] =
          std::isfinite(sigma) ? nlohmann::json(rotation ? sigma * 1e3 : sigma) : nlohmann::json();
    }
    out["prior_widths"] = widths;
    out["prior_widths_units"] = "mm for lengths, mrad for angles; null: no prior";
  }
  return out;
}

}  // namespace kincal
