// kincal: a whole calibration from constraint rows (ball-in-socket recordings, grouped fixed
// points), every step in the order it is done.
//
// This is `kincal calibrate --sockets` without files and printing, and what
// kincal.calibrate_sockets() runs:
//  1. the rows split into the tool positions trained on and those held out;
//  2. runConstraintCalibration (constraint_pipeline.hpp): the closed-form start, the analysis,
//     the parameter choice, the solve with the outlier pass;
//  3. the fit quality: a fit that does not explain its rows is refused unless accepted;
//  4. the consistency before and after, trained and held out;
//  5. the cross-validation of the whole run (the choice nested in each fold), by tool position
//     or by configuration.
//
// Example:
//   ConstraintWorkflowOptions options;              // the program's defaults
//   options.train = {"front"};
//   ConstraintWorkflowResult r = runConstraintWorkflow(model, set, "sockets/", options);
//   if (r.usable()) KinematicModel calibrated = r.calibratedModel();
//   nlohmann::json doc = r.toJson();                // the program's --json
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/identify/constraint_pipeline.hpp"
#include "kincal/identify/constraint_validation.hpp"
#include "kincal/identify/workflow_log.hpp"
#include "kincal/measure/constraint_compliance.hpp"
#include "kincal/measure/constraint_fit_quality.hpp"
#include "kincal/measure/constraint_metrics.hpp"

namespace kincal {

/// The cross-validation asked of a constraint run.
struct ConstraintCrossValidationRequest {
  enum class Kind {
    kAuto,           ///< by tool position when the training rows have several, else 5 folds
                     ///< by configuration (fewer when the groups are small, none below 2)
    kNone,
    kPositions,      ///< each tool position held out in turn
    kConfigurations  ///< `folds` folds of configurations
  };
  Kind kind = Kind::kAuto;
  int folds = 5;
};

/// Every setting of the workflow, typed. The defaults are the program's.
struct ConstraintWorkflowOptions {
  ConstraintRule rule = ConstraintRule::kCrossValidatedPrior;
  double condition_threshold = 100.0;  ///< kConditionNumber's threshold
  int max_iterations = 200;
  double outlier_factor = 0.0;  ///< 0: keep all; > 1: one pass at this multiple of the median
  /// The link masses when each joint's compliance under gravity is fitted; empty: rigid joints.
  GravityModel compliance_gravity;
  /// Pose-dependent joint errors (joint_errors.hpp): with constraint rows the families are
  /// given (kGiven: added to the model, scaled on the rows' configurations; the known masses
  /// from `joint_errors.request.masses`), not chosen: kAuto and kNone fit the geometry alone.
  /// A gravity family cannot be given with compliance_gravity (the same deflection twice).
  JointErrorSetting joint_errors;
  std::vector<std::string> free, fix;  ///< parameter names
  std::vector<std::string> train;      ///< tool positions fitted (empty: all)
  std::vector<std::string> test;       ///< with train: the held-out positions reported
  ConstraintCrossValidationRequest cross_validation;
  bool accept_poor_fit = false;
  SettingSpelling spelling = SettingSpelling::kCommandLine;

  /// Throws InputError naming the setting that cannot work.
  void validate() const;
};

/// What became of a constraint run.
enum class ConstraintWorkflowStatus {
  kCalibrated,    ///< the calibrated model may be used
  kSolverFailed,  ///< the solver's result must not be used
  kPoorFit,       ///< the fit does not explain its rows (and was not accepted)
};

/// Everything a constraint run found.
struct ConstraintWorkflowResult {
  ConstraintWorkflowStatus status = ConstraintWorkflowStatus::kCalibrated;
  std::string message;  ///< why a run that is not kCalibrated stopped
  WorkflowLog log;
  ConstraintWorkflowOptions options;
  std::string source;  ///< the sockets folder or the groups file, as named
  KinematicModel model;
  ConstraintSet all;
  ConstraintSet train, test;
  std::vector<int> candidates;
  ConstraintRunOptions run_options;
  ConstraintRun run;
  ConstraintFitQuality fit_quality;
  std::optional<ConstraintCrossValidation> cross_validation;
  std::optional<ConstraintCrossValidationOptions> cross_validation_options;
  nlohmann::json doc;  ///< the program's --json, filled as the run goes

  bool usable() const { return status == ConstraintWorkflowStatus::kCalibrated; }
  /// The solver's status name, or "poor fit".
  std::string statusText() const;
  /// The calibrated geometry (the joint compliance is in the JSON, not in a model).
  KinematicModel calibratedModel() const;
  std::vector<std::string> warnings() const { return log.warnings(); }
  /// What `kincal calibrate --sockets` prints to its standard output.
  std::string fullReport() const { return log.notesText(); }
  nlohmann::json toJson() const { return doc; }
};

/// Runs the calibration of `model` on the constraint rows `all` (and its tracker rows, when it
/// has any), read from `source`. `progress` (optional) hears the folds of the cross-validation
/// done and their count. Throws InputError for settings, names or rows that cannot be used.
ConstraintWorkflowResult runConstraintWorkflow(
    const KinematicModel& model, const ConstraintSet& all, const std::string& source,
    const ConstraintWorkflowOptions& options, const WorkflowListener& listener = {},
    const std::function<void(int done, int total)>& progress = {});

}  // namespace kincal
