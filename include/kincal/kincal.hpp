// kincal: the whole library in one include, stage by stage.
//
//   #include <kincal/kincal.hpp>
//
// Example:
//   kincal::KinematicModel model = kincal::loadModel("irb140");
//   kincal::MeasurementSet data = kincal::readMeasurementCsv("meas.csv", model);
//   kincal::CalibrationRun run =
//       kincal::runCalibration(model, data, kincal::defaultFreeParameters(model), {});
//
// The stages build on one another (docs/architecture.md): model < measure < identify <
// campaign < deploy < io < report. Each header can also be included alone.
#pragma once

#include "kincal/input_error.hpp"
#include "kincal/random.hpp"

// model
#include "kincal/model/elementary_transform.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/gravity_torque.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/model/joint_error_basis.hpp"
#include "kincal/model/joint_error_term.hpp"
#include "kincal/model/joint_errors.hpp"
#include "kincal/model/kinematic_model.hpp"
#include "kincal/model/model_lint.hpp"
#include "kincal/model/orientation.hpp"
#include "kincal/model/units.hpp"

// measure
#include "kincal/measure/constraint_compliance.hpp"
#include "kincal/measure/constraint_measurement.hpp"
#include "kincal/measure/constraint_metrics.hpp"
#include "kincal/measure/constraint_fit_quality.hpp"
#include "kincal/measure/constraint_residuals.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/measure/measurement.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/measure/robust_loss.hpp"
#include "kincal/measure/suspicious_measurements.hpp"
#include "kincal/measure/fit_quality.hpp"

// identify
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/identify/ceres_calibration.hpp"
#include "kincal/identify/column_scaling.hpp"
#include "kincal/identify/constraint_calibration.hpp"
#include "kincal/identify/constraint_identifiability.hpp"
#include "kincal/identify/constraint_validation.hpp"
#include "kincal/identify/constraint_selection.hpp"
#include "kincal/identify/constraint_pipeline.hpp"
#include "kincal/identify/constraint_workflow.hpp"
#include "kincal/identify/cross_validation.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/identify/joint_error_selection.hpp"
#include "kincal/identify/joint_error_summary.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/identify/model_selection.hpp"
#include "kincal/identify/prior_widths.hpp"
#include "kincal/identify/observability.hpp"
#include "kincal/identify/plausibility.hpp"
#include "kincal/identify/uncertainty.hpp"
#include "kincal/identify/variance_components.hpp"
#include "kincal/identify/setup_diagnosis.hpp"
#include "kincal/identify/workflow_log.hpp"

// campaign
#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/campaign/monte_carlo.hpp"
#include "kincal/campaign/planning_comparison.hpp"
#include "kincal/campaign/selection_comparison.hpp"
#include "kincal/campaign/pose_planning.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/campaign/socket_planning.hpp"
#include "kincal/campaign/study.hpp"

// deploy
#include "kincal/deploy/compensation.hpp"
#include "kincal/deploy/inverse_kinematics.hpp"

// io
#include "kincal/io/atomic_file.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/io/constraint_files.hpp"
#include "kincal/io/json_report.hpp"
#include "kincal/io/measurement_csv.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/io/plan_csv.hpp"
#include "kincal/io/program_csv.hpp"
#include "kincal/io/robot_program.hpp"
#include "kincal/io/setting_text.hpp"
#include "kincal/io/socket_data.hpp"
#include "kincal/io/urdf.hpp"
#include "kincal/io/urdf_patch.hpp"
#include "kincal/io/ur_calibration.hpp"

// report
#include "kincal/report/calibration_report.hpp"
#include "kincal/report/constraint_report.hpp"
#include "kincal/report/gnuplot_figure.hpp"
#include "kincal/report/joint_error_report.hpp"
#include "kincal/report/parameter_table.hpp"
#include "kincal/report/study_figures.hpp"
