// kincal: a whole calibration from constraint rows, step by step.
#include "kincal/identify/constraint_workflow.hpp"

#include "kincal/model/joint_errors.hpp"

#include <fmt/core.h>

#include <cmath>

#include "kincal/identify/constraint_calibration.hpp"
#include "kincal/input_error.hpp"

namespace kincal {
namespace {

nlohmann::json accuracyJson(const ConsistencyReport& before, const ConsistencyReport& after) {
  return {{"before", toJson(before)}, {"after", toJson(after)}};
}

std::string tableText(const std::string& label, const ConsistencyReport& before,
                      const ConsistencyReport& after) {
  std::string text;
  for (size_t p = 0; p < after.positions.size(); ++p) {
    const PositionConsistency& b = before.positions[p];
    const PositionConsistency& a = after.positions[p];
    text += fmt::format(
        "  {:<6} {:<16} {:>3} configs  consistency {:7.3f} -> {:6.3f} mm   distance error "
        "{:6.3f} -> {:6.3f} mm\n",
        label, a.position, a.configurations, b.mean_mm, a.mean_mm, b.distance_error_mm,
        a.distance_error_mm);
  }
  int configurations = 0;
  for (const PositionConsistency& p : after.positions) configurations += p.configurations;
  text += fmt::format(
      "  {:<6} {:<16} {:>3} configs  consistency {:7.3f} -> {:6.3f} mm (mean over positions "
      "{:.3f} -> {:.3f})\n",
      label, "all", configurations, before.mean_mm, after.mean_mm, before.position_mean_mm,
      after.position_mean_mm);
  return text;
}

/// One constraint run: the result it fills and the steps that fill it.
class ConstraintWorkflow {
 public:
  ConstraintWorkflow(const KinematicModel& model, const ConstraintSet& all,
                     const std::string& source, const ConstraintWorkflowOptions& options,
                     const WorkflowListener& listener,
                     const std::function<void(int, int)>& progress)
      : progress_(progress) {
    r_.log = WorkflowLog(listener);
    r_.options = options;
    r_.source = source;
    r_.model = model;
    r_.all = all;
  }

  ConstraintWorkflowResult run() {
    validateConstraintSet(r_.all, r_.model);
    if (!r_.options.compliance_gravity.empty() && !r_.all.tracker.measurements.empty()) {
      throw InputError(fmt::format(
          "{} applies to the constraint rows only; fit the tracker measurements without it",
          settingName(o().spelling, "joint-compliance")));
    }
    const std::string train_name = settingName(o().spelling, "train");
    const std::string test_name = settingName(o().spelling, "test");
    PositionSplit split = splitByPosition(r_.all, o().train, o().test, train_name, test_name);
    r_.train = std::move(split.train);
    r_.test = std::move(split.test);
    r_.run_options = constraintRunOptions(o().rule, o().condition_threshold, o().max_iterations,
                                          o().outlier_factor, o().compliance_gravity);
    addJointErrorTerms();
    noteInputs();
    r_.candidates =
        candidateParameters(r_.model, o().free, o().fix, settingName(o().spelling, "free"),
                            settingName(o().spelling, "fix"));
    r_.run = runConstraintCalibration(r_.model, r_.train, r_.candidates, r_.run_options);
    noteRun();
    if (!acceptSolve()) return finish();
    noteCompliance();
    if (!acceptFit()) return finish();
    startReport();
    addConsistency();
    crossValidateRun();
    return finish();
  }

 private:
  const ConstraintWorkflowOptions& o() const { return r_.options; }
  const ConstraintCalibrationResult& result() const { return r_.run.result; }
  Eigen::VectorXd zero() const { return Eigen::VectorXd::Zero(parameterCount(r_.model)); }
  /// The rows with the joints where the fitted compliance puts them.
  ConstraintSet real(const ConstraintSet& set) const {
    return deflectedConstraintSet(r_.model, set, result().compliance);
  }

  ConstraintWorkflowResult finish() {
    r_.log.detach();
    return std::move(r_);
  }

  /// The joint error families given, added to the model (scaled on every configuration).
  void addJointErrorTerms() {
    if (o().joint_errors.mode != JointErrorSetting::Mode::kGiven) return;
    for (JointErrorFamily f : o().joint_errors.families) {
      if (!o().compliance_gravity.empty() && f != JointErrorFamily::kHarmonic) {
        throw InputError(fmt::format(
            "{} and {} {} model the same deflection under gravity; give one of them",
            settingName(o().spelling, "joint-compliance"),
            settingName(o().spelling, "joint-errors"), jointErrorFamilyName(f)));
      }
    }
    JointErrorRequest request = o().joint_errors.request;
    request.families = o().joint_errors.families;
    std::vector<Eigen::VectorXd> qs;
    for (const ConstraintGroup& g : r_.all.groups) {
      qs.insert(qs.end(), g.configurations.begin(), g.configurations.end());
    }
    r_.model = withJointErrorTerms(r_.model, request, qs);
    r_.log.note(fmt::format("joint errors: {} terms of the families given\n",
                            r_.model.joint_errors.terms.size()));
  }

  void noteInputs() {
    const ConstraintSet& all = r_.all;
    if (!all.tracker.measurements.empty()) {
      r_.log.note(
          fmt::format("tracker {}: {} measurements fitted together with the constraint "
                      "rows\n",
                      all.tracker.source, all.tracker.size()));
    }
    r_.log.note(
        fmt::format("model {}: {} parameters; sockets {}: {} tool positions, {} groups, "
                    "{} configurations, {} known distances\n",
                    r_.model.name, parameterCount(r_.model), r_.source, toolPositions(all).size(),
                    all.groups.size(), configurationCount(all), all.distances.size()));
  }

  void noteRun() {
    const ConstraintRun& run = r_.run;
    std::string text;
    for (const std::string& w : run.analysis.warnings) text += w + "\n";
    text += run.analysis.analysis.fullReport(run.analysis_threshold);
    text += choiceText();
    text += fmt::format("solver: {} after {} iterations: {}\n", statusName(result().status),
                        result().iterations, result().message);
    r_.log.note(text);
  }

  /// The parameter choice: the candidates of the prior's width, or the tolerance alone.
  std::string choiceText() const {
    const ConstraintRun& run = r_.run;
    const std::string select = settingName(o().spelling, "select");
    if (run.selection) {
      std::string text = fmt::format("parameter choice ({} cv), cross-validated by {}:\n", select,
                                     run.selection->split);
      for (size_t i = 0; i < run.selection->candidates.size(); ++i) {
        const ConstraintPriorCandidate& c = run.selection->candidates[i];
        const std::string against =
            i == 0 ? std::string(45, ' ')
                   : fmt::format("   better than the narrower by {:+.4f} +- {:.4f} mm",
                                 c.improvement_mm, c.standard_error_mm);
        text += fmt::format("  prior {:6g} x tolerance   held-out {:.4f} mm{}{}\n", c.prior_scale,
                            c.cv_mm, against, c.chosen ? "   <- chosen" : "");
      }
      return text + fmt::format("  {}\n", run.selection->description);
    }
    if (run.prior_scale <= 0.0) return "";
    const bool fallback = o().rule == ConstraintRule::kCrossValidatedPrior;
    return fmt::format(
        "parameter choice ({} {}): every parameter above, prior of the tolerance ({:g} mm, {:g} "
        "mrad){}\n",
        select, fallback ? "cv" : "prior", r_.run_options.tolerance_length_mm,
        r_.run_options.tolerance_angle_rad * 1e3,
        fallback ? "; the groups are too small to hold configurations out, so no wider prior is "
                   "tried"
                 : "");
  }

  bool acceptSolve() {
    if (result().usable()) return true;
    r_.status = ConstraintWorkflowStatus::kSolverFailed;
    r_.message = "the calibration must not be used: " + result().message;
    r_.doc = baseReport();
    return false;
  }

  void noteCompliance() {
    const ConstraintCalibrationResult& r = result();
    if (r.compliance_joints.empty()) return;
    std::string text = "joint compliance under gravity (the joint read as q + c tau(q)):\n";
    for (int j : r.compliance_joints) {
      const double c = r.compliance.compliance[j];
      const double se =
          r.compliance_standard_errors.size() > j ? r.compliance_standard_errors[j] : std::nan("");
      const Joint& joint = r_.model.joints[static_cast<size_t>(j)];
      const bool revolute = joint.type == JointType::kRevolute;
      const std::string stiffness =
          revolute && c > 0.0 ? fmt::format("   stiffness {:.1f} kN m/rad", 1e-3 / c) : "";
      text += fmt::format("  {:<16} {:9.3f} +- {:.3f} {}{}\n", joint.name, c * 1e6, se * 1e6,
                          revolute ? "urad/(N m)" : "um/N", stiffness);
    }
    r_.log.note(text);
  }

  /// A fit that does not explain its rows is refused unless accepted, which is a warning.
  bool acceptFit() {
    const ConstraintSet fitted = real(result().fitted);
    r_.fit_quality =
        assessConstraintFitQuality(fitted, constraintConsistency(r_.model, fitted, result().error));
    if (!r_.fit_quality.poor) return true;
    const std::string accept = settingName(o().spelling, "accept-poor-fit");
    if (o().accept_poor_fit) {
      r_.log.warning(fmt::format("{}; written as asked ({})", r_.fit_quality.message, accept));
      return true;
    }
    r_.status = ConstraintWorkflowStatus::kPoorFit;
    r_.message = fmt::format(
        "the calibration must not be used: the fit does not explain the measurements: {}; "
        "nothing is written ({} writes it anyway)",
        r_.fit_quality.message, accept);
    r_.doc = baseReport();
    r_.doc["fit_quality"] = toJson(r_.fit_quality);
    return false;
  }

  nlohmann::json baseReport() const {
    return {{"command", "calibrate --sockets"},
            {"model", r_.model.name},
            {"sockets", r_.source},
            {"train_positions", toolPositions(r_.train)},
            {"identifiability", toJson(r_.run.analysis)},
            {"selection", selectionJson(r_.run, r_.run_options, r_.model)},
            {"calibration", toJson(result(), r_.model)}};
  }

  void startReport() {
    r_.doc = baseReport();
    r_.doc["fit_quality"] = toJson(r_.fit_quality);
  }

  /// The consistency before and after, trained and held out.
  void addConsistency() {
    const ConsistencyReport train_before = constraintConsistency(r_.model, r_.train, zero());
    const ConsistencyReport train_after =
        constraintConsistency(r_.model, real(r_.train), result().error);
    const ConsistencyReport fitted_after =
        constraintConsistency(r_.model, real(result().fitted), result().error);
    std::string text = "consistency error, nominal -> calibrated:\n";
    text += tableText("train", train_before, train_after);
    if (!result().outliers.empty()) {
      text += fmt::format("  train without the {} outliers: {:.3f} mm\n", result().outliers.size(),
                          fitted_after.mean_mm);
    }
    r_.doc["train"] = accuracyJson(train_before, train_after);
    r_.doc["train_without_outliers"] = toJson(fitted_after);
    if (!r_.test.groups.empty()) {
      const ConsistencyReport test_before = constraintConsistency(r_.model, r_.test, zero());
      const ConsistencyReport test_after =
          constraintConsistency(r_.model, real(r_.test), result().error);
      text += tableText("test", test_before, test_after);
      r_.doc["test_positions"] = toolPositions(r_.test);
      r_.doc["test"] = accuracyJson(test_before, test_after);
      if (o().outlier_factor > 0.0) text += heldOutWithoutOutliers();
    }
    r_.log.note(text);
  }

  /// The held-out rows under the training outlier rule: what MUKCa-style figures (outliers
  /// removed before the metric) compare with.
  std::string heldOutWithoutOutliers() {
    std::vector<std::string> removed;
    const ConstraintSet kept = withoutOutliers(r_.model, r_.test, result().error,
                                               result().compliance, o().outlier_factor, &removed);
    const ConsistencyReport kept_after =
        constraintConsistency(r_.model, real(kept), result().error);
    std::string text =
        fmt::format("  held out, the same outlier rule ({} of {} configurations set aside):\n",
                    removed.size(), configurationCount(r_.test));
    for (const PositionConsistency& p : kept_after.positions) {
      text += fmt::format("  test*  {:<16} {:>3} configs  consistency {:6.3f} mm\n", p.position,
                          p.configurations, p.mean_mm);
    }
    text += fmt::format(
        "  test*  {:<16} {:>3} configs  consistency {:6.3f} mm (mean over positions {:.3f})\n",
        "all", configurationCount(kept), kept_after.mean_mm, kept_after.position_mean_mm);
    r_.doc["test_without_outliers"] = toJson(kept_after);
    r_.doc["test_outliers"] = removed;
    return text;
  }

  /// The cross-validation asked for, or none: auto holds out whole tool positions when there
  /// are several, else configurations in 5 folds, fewer when the groups are small, none (said
  /// so) when not even 2 folds leave 2 configurations per group to fit on.
  std::optional<ConstraintCrossValidationOptions> crossValidationOptions() {
    using Kind = ConstraintCrossValidationRequest::Kind;
    const ConstraintCrossValidationRequest& asked = o().cross_validation;
    if (asked.kind == Kind::kNone) return std::nullopt;
    ConstraintCrossValidationOptions cv;
    if (asked.kind == Kind::kPositions ||
        (asked.kind == Kind::kAuto && toolPositions(r_.train).size() > 1)) {
      cv.split = ConstraintSplit::kByToolPosition;
      return cv;
    }
    cv.split = ConstraintSplit::kByConfiguration;
    if (asked.kind == Kind::kConfigurations) {
      cv.folds = asked.folds;
      return cv;
    }
    cv.folds = constraintConfigurationFolds(r_.train, 5);
    if (cv.folds >= 2) return cv;
    r_.log.note(
        fmt::format("cross-validation: none ({} auto): the groups are too small to hold "
                    "configurations out\n",
                    settingName(o().spelling, "cross-validate")));
    return std::nullopt;
  }

  /// The whole procedure, the parameter choice included, repeated per fold.
  void crossValidateRun() {
    r_.cross_validation_options = crossValidationOptions();
    if (!r_.cross_validation_options) return;
    const ConstraintCrossValidationOptions& asked = *r_.cross_validation_options;
    const bool by_position = asked.split == ConstraintSplit::kByToolPosition;
    const int folds = by_position ? static_cast<int>(toolPositions(r_.train).size()) : asked.folds;
    const ConstraintCrossValidation cv =
        kincal::crossValidateRun(r_.model, r_.train, r_.candidates, r_.run_options, asked.split,
                                 asked.folds, [this, folds](int done) {
                                   if (progress_) progress_(done, folds);
                                 });
    const bool nested = o().rule == ConstraintRule::kCrossValidatedPrior;
    r_.log.note(fmt::format(
        "cross-validation by {} ({} folds{}{}): held-out error {:.3f} -> {:.3f} mm\n",
        by_position ? "tool position" : "configuration", cv.folds.size(),
        cv.unusable_folds > 0 ? fmt::format(", {} unusable", cv.unusable_folds) : "",
        nested ? ", the choice made in each" : "", cv.mean_before_mm, cv.mean_after_mm));
    r_.doc["cross_validation"] = toJson(cv);
    r_.doc["cross_validation"]["nested_selection"] = nested;
    r_.cross_validation = cv;
  }

  std::function<void(int, int)> progress_;
  ConstraintWorkflowResult r_;
};

}  // namespace

void ConstraintWorkflowOptions::validate() const {
  // The solver's settings are checked by constraintRunOptions, the names by the run.
  if (cross_validation.kind == ConstraintCrossValidationRequest::Kind::kConfigurations &&
      cross_validation.folds < 2) {
    throw InputError(fmt::format("{} kfold:{}: at least 2 folds are needed",
                                 settingName(spelling, "cross-validate"), cross_validation.folds));
  }
}

std::string ConstraintWorkflowResult::statusText() const {
  if (status == ConstraintWorkflowStatus::kPoorFit) return "poor fit";
  return statusName(run.result.status);
}

KinematicModel ConstraintWorkflowResult::calibratedModel() const {
  return withCorrections(model, run.result.error);
}

ConstraintWorkflowResult runConstraintWorkflow(const KinematicModel& model,
                                               const ConstraintSet& all, const std::string& source,
                                               const ConstraintWorkflowOptions& options,
                                               const WorkflowListener& listener,
                                               const std::function<void(int, int)>& progress) {
  options.validate();
  return ConstraintWorkflow(model, all, source, options, listener, progress).run();
}

}  // namespace kincal
