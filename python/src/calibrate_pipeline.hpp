// kincal Python module: the calibration as `kincal calibrate` runs it, on a model and
// measurements already in memory.
//
//   CalibrateSettings settings;               // the program's defaults
//   settings.register_frames = "none";
//   CalibrationOutcome outcome = runCalibratePipeline(model, data, settings);
//   if (outcome.usable()) writeModelYaml(outcome.calibrated(), "calibrated.yaml");
//   nlohmann::json report = outcome.report();  // the program's --json, without file names
//
// The steps mirror the program's (apps/kincal/command_calibrate.cpp, which interleaves them with
// its printing): the frames in closed form when the nominal model is far off (or when asked),
// the tool rotation and the instrument's orientation frame for 6-D data, the candidate
// parameters (model defaults, free, fix, only), the refusal of fewer equations than candidates,
// runCalibration with the parameter-set selection (or the Ceres solver), the refinement of the
// orientation frame, the fit-quality check (a poor fit is refused, with a set-up diagnosis,
// unless accepted), the weights from the residuals (every re-solve from the nominal start), then
// accuracy, uncertainty, suspicious measurements, validation and (nested) cross-validation. The accuracy, uncertainty and suspicious measurements are
// computed when first asked for, so that a calibration costs what the library's does.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/cross_validation.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/identify/setup_diagnosis.hpp"
#include "kincal/identify/uncertainty.hpp"
#include "kincal/identify/variance_components.hpp"
#include "kincal/measure/fit_quality.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/measure/suspicious_measurements.hpp"

namespace kincal::python {

/// The settings of `kincal calibrate` that make sense in a library (no file names). Defaults
/// are the program's.
struct CalibrateSettings {
  std::string register_frames = "auto";  ///< auto, none, world or world+tool
  std::string robust = "none";           ///< none, huber[:C] or cauchy[:C] (C in sigmas)
  double threshold = 100.0;              ///< condition number the analysis keeps below
  std::string scaling = "paper";         ///< paper, unit-norm or none
  std::string solver = "kincal";         ///< kincal or ceres
  bool reanalyze = true;                 ///< analyse again at the estimate (second stage)
  std::string cross_validate = "auto";   ///< none, auto, holdout[:F], kfold[:K] or loo
  SolverOptions solver_options;          ///< mu0, lambda, max_iterations
  std::vector<std::string> free, fix, only;  ///< parameter names
  std::optional<MeasurementSet> validation;  ///< poses not used for fitting
  std::string select = "cv";             ///< parameter-set selection: cv or paper
  std::string weights = "auto";          ///< auto (estimate unstated sigmas) or stated
  std::string orientation_frame = "auto";  ///< instrument orientation frame: auto, none, estimate
  bool accept_poor_fit = false;          ///< keep a fit that does not explain the data

  /// Throws InputError naming the setting that cannot work.
  void validate() const;
};

/// Everything a calibration produced; the costly reports are computed on first use.
struct CalibrationOutcome {
  KinematicModel input_model;  ///< the model given
  KinematicModel model;        ///< the model calibrated: after the frames found, a tool rotation
  MeasurementSet data;
  CalibrateSettings settings;
  std::optional<FrameEstimate> frames;
  CalibrationRun run;
  std::vector<std::string> warnings;  ///< what the program prints as "warning:"
  std::optional<CrossValidationResult> cross_validation, cross_validation_frames_only;
  /// Held-out errors with the stated (or default) sigmas, when the weights were estimated.
  std::optional<CrossValidationResult> cross_validation_given_weights;
  FitQuality start_quality;  ///< residuals at the start (after the closed-form frames)
  FitQuality fit_quality;    ///< residuals of the fit against the sigmas
  std::optional<SetUpDiagnosis> diagnosis;        ///< run when the fit is poor
  std::optional<VarianceComponentResult> weights;  ///< the sigmas estimated from the residuals
  bool poor_fit_refused = false;  ///< the fit is poor and accept_poor_fit was not set
  std::string poor_fit_message;   ///< what the program says of a poor fit

  /// True when the frames (if estimated) and the solver's result may be used.
  bool usable() const;
  /// The solver's status name, "poor fit" when a poor fit was refused, or "frames: <status>"
  /// when the frames could not be found.
  std::string status() const;
  std::string message() const;
  /// The calibrated model (name "<model>-calibrated").
  KinematicModel calibrated() const;
  const MeasurementErrors& before() const;  ///< errors of `model` at zero parameter errors
  const MeasurementErrors& after() const;   ///< errors with the identified errors
  const ParameterUncertainty& uncertainty() const;
  const std::vector<SuspiciousMeasurement>& suspicious() const;
  /// The program's JSON report (--json), without the "report" path.
  nlohmann::json report() const;

 private:
  mutable std::optional<MeasurementErrors> before_, after_;
  mutable std::optional<ParameterUncertainty> uncertainty_;
  mutable std::optional<std::vector<SuspiciousMeasurement>> suspicious_;
};

/// Runs the calibration. Throws InputError for settings or names that cannot be used; numerical
/// failures are statuses of the outcome.
CalibrationOutcome runCalibratePipeline(const KinematicModel& model, const MeasurementSet& data,
                                        const CalibrateSettings& settings);

}  // namespace kincal::python
