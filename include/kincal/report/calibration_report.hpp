// kincal: the calibration report a person reads, in Markdown with figures.
//
// A calibration writes its JSON for programs and this report for people: the model, what was
// identifiable and why the rest was not, the parameters with their standard errors, residual
// plots, and the accuracy before and after, on the fitted poses and on poses the fit did not
// see (cross-validation, a validation file).
//
// Example:
//   CalibrationReport report;            // filled by the caller from the run
//   report.model = model; report.data = data; report.run = run;  // ...
//   std::vector<std::string> files = writeCalibrationReport(report, "cell-report");
//   // cell-report/report.md, cell-report/residuals.png, ...
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/cross_validation.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/identify/joint_error_summary.hpp"
#include "kincal/identify/plausibility.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/measure/suspicious_measurements.hpp"
#include "kincal/identify/uncertainty.hpp"
#include "kincal/identify/variance_components.hpp"
#include "kincal/measure/fit_quality.hpp"

namespace kincal {

/// Everything a report shows. Optional parts are left out when empty.
struct CalibrationReport {
  /// The verdict the report opens with (CalibrationWorkflowResult::verdict), one line each.
  std::vector<std::string> verdict;
  std::string command_line;
  std::string data_file;
  KinematicModel model;  ///< the model calibrated (with the frames found, when registered)
  MeasurementSet data;
  CalibrationRun run;
  std::string robust_loss = "none";
  std::optional<FrameEstimate> frames;
  ParameterUncertainty uncertainty;
  std::vector<SuspiciousMeasurement> suspicious;
  AccuracyComparison fitted;
  std::optional<AccuracyComparison> validation;
  /// Cross-validation of the frames alone (the baseline) and of the whole calibration.
  std::optional<CrossValidationResult> cross_validation_frames_only;
  std::optional<CrossValidationResult> cross_validation;
  std::vector<std::string> outputs;  ///< files the calibration wrote (model, URDF, ...)
  /// Set-up checks: the fit against the sigmas, the sigmas estimated from the residuals, and
  /// the cross-validation with the stated (or default) sigmas, to show what the estimate changed.
  std::optional<FitQuality> fit_quality;
  std::optional<PlausibilityCheck> plausibility;
  std::optional<VarianceComponentResult> weights;
  std::optional<CrossValidationResult> cross_validation_given_weights;
  /// The joint errors over the data and the choice of their families (empty: none).
  JointErrorSummary joint_errors;
  /// Written when a URDF or driver file left the joint errors out: what it loses.
  std::string joint_errors_left_out;
};

/// Writes `folder`/report.md and its figures (PNG and SVG by gnuplot, with their CSV data),
/// creating the folder. Returns the paths written. Figures need gnuplot; without it the report
/// is written and says which figures are missing.
std::vector<std::string> writeCalibrationReport(const CalibrationReport& report,
                                                const std::string& folder);

/// The Markdown text alone (figures referred to by file name, not drawn).
std::string calibrationReportMarkdown(const CalibrationReport& report,
                                      const std::vector<std::string>& figures_drawn);

}  // namespace kincal
