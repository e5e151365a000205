// kincal: a whole calibration from tracker measurements, every step in the order it is done.
//
// This is `kincal calibrate` without files and printing, and what kincal.calibrate() runs:
//  1. the frames in closed form when the nominal model is far off (or when asked), else the
//     tool rotation and the instrument's orientation frame for 6-D data;
//  2. the candidate parameters (the model's defaults, free, fix, or only);
//  3. the refusal of fewer equations than candidates, then runCalibration with the
//     parameter-set selection (or the Ceres comparator);
//  4. the instrument's orientation frame refined with the fit;
//  5. the fit quality: a poor fit is diagnosed (setup_diagnosis.hpp) and refused unless
//     accepted;
//  6. the weights from the residuals, and the solve again with them;
//  6b. the plausibility of the calibrated robot (plausibility.hpp): a units slip or another
//     robot than the one named fits well and is still refused, diagnosed, unless accepted;
//  7. the accuracy, the standard errors, the suspicious measurements, the validation poses, and
//     the cross-validation on whole configurations (nested with select cv) against the
//     frames-only baseline.
// Every solve starts from the nominal geometry (after the closed-form frames), also when the
// weights or the instrument frame changed: the choice of the parameter set compares candidates
// that hold the parameters they leave out at that start, so a start taken from an earlier fit
// would freeze its values in every candidate and make the smallest set look best.
//
// Example:
//   CalibrationWorkflowOptions options;          // the program's defaults
//   options.register_frames = FrameRegistrationMode::kNone;
//   CalibrationWorkflowResult r = runCalibrationWorkflow(model, data, options);
//   if (r.usable()) KinematicModel calibrated = r.calibratedModel();
//   std::string text = r.fullReport();           // what `kincal calibrate` prints
//   nlohmann::json doc = r.toJson();             // its --json
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/cross_validation.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/identify/joint_error_summary.hpp"
#include "kincal/identify/plausibility.hpp"
#include "kincal/identify/setup_diagnosis.hpp"
#include "kincal/identify/uncertainty.hpp"
#include "kincal/identify/variance_components.hpp"
#include "kincal/identify/workflow_log.hpp"
#include "kincal/measure/fit_quality.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/measure/suspicious_measurements.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {

/// When the world and tool frames are found in closed form before the fit.
enum class FrameRegistrationMode {
  kAuto,          ///< when the nominal model is more than 10 mm rms off the measurements
  kNone,          ///< never (the orientation frames of 6-D data are still found)
  kWorld,         ///< the world frame only; the model's tool is trusted
  kWorldAndTool,  ///< the world frame and the tool offset
};

/// The solver of the identification.
enum class SolverChoice {
  kKincal,  ///< kincal's Levenberg-Marquardt (levenberg_marquardt.hpp), priors included
  kCeres,   ///< the Ceres comparator (ceres_calibration.hpp): plain least squares
};

/// Where the measurements' standard deviations come from.
enum class WeightsMode {
  kAuto,    ///< the ones the file does not state are estimated from the residuals
  kStated,  ///< as stated, or the defaults
};

/// The cross-validation asked for: automatic (5 folds from 10 configurations), none, or given.
struct CrossValidationRequest {
  enum class Kind { kAuto, kNone, kGiven };
  Kind kind = Kind::kAuto;
  CrossValidationOptions given;  ///< kGiven

  /// The folds for data of `configurations` whole configurations, or none.
  std::optional<CrossValidationOptions> resolve(int configurations) const;
};

/// The pose-dependent joint errors asked for (joint_errors.hpp).
struct JointErrorSetting {
  enum class Mode {
    kAuto,   ///< with select cv, the data choose among the default families; else none
    kNone,   ///< the geometry alone
    kGiven,  ///< `families`, kept whatever the data say
  };
  Mode mode = Mode::kAuto;
  std::vector<JointErrorFamily> families;  ///< kGiven
  /// The terms' settings: harmonic orders, gravity in the base frame, prior widths, masses.
  JointErrorRequest request;

  /// The families added to the model for `selection` (none for kAuto unless kCrossValidation).
  std::vector<JointErrorFamily> familiesFor(ParameterSelection selection) const;
};

/// Every setting of the workflow, typed. The defaults are the program's.
struct CalibrationWorkflowOptions {
  FrameRegistrationMode register_frames = FrameRegistrationMode::kAuto;
  OrientationFrameMode orientation_frame = OrientationFrameMode::kAuto;
  WeightsMode weights = WeightsMode::kAuto;
  SolverChoice solver = SolverChoice::kKincal;
  ParameterSelection selection = ParameterSelection::kCrossValidation;
  IdentifiabilityOptions analysis;  ///< the condition threshold and the column scaling
  SolverOptions solver_options;     ///< damping, iteration limit, robust loss
  bool reanalyze = true;            ///< analyse again at the estimate (second stage)
  std::vector<std::string> free, fix, only;  ///< parameter names
  CrossValidationRequest cross_validation;
  bool accept_poor_fit = false;  ///< keep a fit that does not explain the measurements
  PlausibilityOptions plausibility;
  bool accept_implausible = false;  ///< keep a calibrated robot that is not the one named
  /// Other robots to compare when the calibrated one is implausible (the program passes its
  /// built-in models): the one the data fit best after the frames is named.
  std::vector<KinematicModel> alternatives;
  /// Pose-dependent joint errors: gravity deflection and joint harmonics, chosen by the data
  /// by default.
  JointErrorSetting joint_errors;
  /// How the messages name the settings: "--accept-poor-fit" or "accept_poor_fit".
  SettingSpelling spelling = SettingSpelling::kCommandLine;

  /// Throws InputError naming the setting that cannot work (or cannot work together).
  void validate() const;
};

/// What became of a run.
enum class WorkflowStatus {
  kCalibrated,      ///< the calibrated model may be used
  kFramesNotFound,  ///< the closed-form frames failed; nothing was solved
  kSolverFailed,    ///< the solver's result must not be used (CalibrationResult::usable)
  kPoorFit,         ///< the fit does not explain the measurements (and was not accepted)
  kImplausible,     ///< the calibrated robot is not the robot named (and was not accepted)
};

/// "calibrated", "frames not found", "solver failed", "poor fit", "implausible".
std::string workflowStatusName(WorkflowStatus status);

/// Everything a run found, in the order it found it.
struct CalibrationWorkflowResult {
  WorkflowStatus status = WorkflowStatus::kCalibrated;
  std::string message;  ///< why a run that is not kCalibrated stopped (empty otherwise)
  WorkflowLog log;      ///< the notes and warnings, as the program prints them
  CalibrationWorkflowOptions options;

  KinematicModel given_model;  ///< as given
  KinematicModel model;        ///< calibrated: with the frames found, or the tool rotation
  MeasurementSet measured;     ///< as given
  MeasurementSet data;         ///< orientations in the position frame, the weights estimated
  MeasurementSet data_given_weights;  ///< before the weights were estimated
  std::optional<MeasurementSet> validation;
  double nominal_rms_mm = 0.0;  ///< the given model against the measurements
  std::optional<FrameEstimate> frames;
  FitQuality start_quality;  ///< at the start (after the closed-form frames)
  std::vector<int> candidates;
  /// With the joint error families chosen by the data: the model with every family's terms and
  /// its candidates, which the nested cross-validation chooses from again in every fold.
  std::optional<KinematicModel> model_all_joint_errors;
  std::vector<int> candidates_all_joint_errors;
  /// The data's choice of the joint error families: geometry alone, then each tried.
  std::vector<FamilyTrial> family_trials;
  int equations = 0;
  CalibrationRun run;
  FitQuality fit_quality;
  std::optional<SetUpDiagnosis> diagnosis;         ///< run when the fit is poor
  std::optional<VarianceComponentResult> weights;  ///< the sigmas estimated, when any were
  PlausibilityCheck plausibility;  ///< of the solved robot (when the solve was usable)
  /// The alternative the data fit best after the frames, and its rms and the named model's
  /// (mm), when the calibrated robot is implausible and alternatives were given.
  std::optional<std::string> better_model;
  double better_model_rms_mm = 0.0, named_model_rms_mm = 0.0;

  // When the solve is usable:
  AccuracyComparison fitted;
  std::optional<AccuracyComparison> validation_accuracy;
  ParameterUncertainty uncertainty;
  /// The joint errors over the data and the choice of their families (empty without them).
  JointErrorSummary joint_error_summary;
  std::vector<SuspiciousMeasurement> suspicious;
  std::optional<CrossValidationResult> cross_validation;
  std::optional<CrossValidationResult> cross_validation_frames_only;
  /// Held-out errors with the stated (or default) sigmas, when the weights were estimated.
  std::optional<CrossValidationResult> cross_validation_given_weights;

  bool usable() const { return status == WorkflowStatus::kCalibrated; }
  /// The solver's status name when it was reached, else the workflow's ("poor fit",
  /// "implausible", "frames: degenerate").
  std::string statusText() const;
  /// The calibrated model, named "<model>-calibrated", its description naming the data.
  KinematicModel calibratedModel() const;
  /// The warnings alone, in order.
  std::vector<std::string> warnings() const { return log.warnings(); }
  /// The verdict, 3 to 6 lines a person reads first: what was calibrated from what, the
  /// held-out error before and after, whether the result can be trusted (fit quality,
  /// plausibility, the diagnosis), and what to look at next.
  std::vector<std::string> verdict() const;
  /// Everything the run said, as `kincal calibrate` prints it to its standard output.
  std::string fullReport() const { return log.notesText(); }
  /// The program's --json document.
  nlohmann::json toJson() const;
};

/// Runs the calibration of `model` on `measured` (checked against the model), with poses
/// `validation` to report on. Messages go to `listener` as they arise (and into the log).
/// Throws InputError for settings or parameter names that cannot be used; numerical failures
/// are statuses of the result.
CalibrationWorkflowResult runCalibrationWorkflow(
    const KinematicModel& model, const MeasurementSet& measured,
    const CalibrationWorkflowOptions& options,
    const std::optional<MeasurementSet>& validation = std::nullopt,
    const WorkflowListener& listener = {});

}  // namespace kincal
