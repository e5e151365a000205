// kincal: calibration settings given as text, as a command line or a script gives them.
//
// The `kincal` program and the Python module read the same settings ("kfold:5", "estimate",
// "cv", parameter names); these functions parse them once, and name the setting in their
// errors the way the caller spells it ("--cross-validate" on the command line,
// "cross_validate" in Python).
//
// Example:
//   auto cv = crossValidationSetting("kfold:5", 30, "--cross-validate");
//   CalibrationWorkflowOptions o;
//   o.register_frames = frameRegistrationSetting("world+tool", "--register");
//   o.solver_options.loss = robustLossSetting("cauchy:2", "--robust");
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/identify/constraint_workflow.hpp"
#include "kincal/identify/cross_validation.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/measure/robust_loss.hpp"
#include "kincal/model/kinematic_model.hpp"

namespace kincal {

/// A positive finite number; InputError "`what`: 'text' is not a positive number" otherwise.
double positiveNumberSetting(const std::string& text, const std::string& what);

/// none, auto (5-fold from 10 configurations, else none), holdout[:FRACTION], kfold[:K] or loo.
/// `configurations`: how many the data hold (folds hold out whole ones).
std::optional<CrossValidationOptions> crossValidationSetting(const std::string& text,
                                                             int configurations,
                                                             const std::string& option);

/// auto, none or estimate: whether the instrument's orientations get a frame of their own.
OrientationFrameMode orientationFrameSetting(const std::string& text, const std::string& option);

/// cv, paper or prior: how the parameters to identify are chosen.
ParameterSelection parameterSelectionSetting(const std::string& text, const std::string& option);

/// The same, unresolved: auto stays automatic until the data are known.
CrossValidationRequest crossValidationRequestSetting(const std::string& text,
                                                     const std::string& option);

/// auto, none, world or world+tool: when the frames are found in closed form.
FrameRegistrationMode frameRegistrationSetting(const std::string& text, const std::string& option);

/// kincal or ceres (when this kincal was built with Ceres).
SolverChoice solverSetting(const std::string& text, const std::string& option);

/// auto or stated: whether the sigmas the data do not state are estimated.
WeightsMode weightsSetting(const std::string& text, const std::string& option);

/// paper, unit-norm or none: the column scaling of the Jacobian.
ColumnScaling columnScalingSetting(const std::string& text, const std::string& option);

/// none, huber[:C] or cauchy[:C] (C in sigmas): the loss of the residuals.
RobustLossSpec robustLossSetting(const std::string& text, const std::string& option);

/// auto, none, positions or kfold[:K]: the cross-validation of constraint rows.
ConstraintCrossValidationRequest constraintCrossValidationSetting(const std::string& text,
                                                                  const std::string& option);

/// cv, prior or paper: how the parameters of a constraint calibration are chosen.
ConstraintRule constraintRuleSetting(const std::string& text, const std::string& option);

/// The numbers of a comma-separated list, each finite; `what` names the setting in errors.
std::vector<double> numberListSetting(const std::string& text, const std::string& what);

/// auto, none, or a comma-separated list of gravity, harmonics and known-masses: the
/// pose-dependent joint errors (the list is kept whatever the data say).
JointErrorSetting jointErrorsSetting(const std::string& text, const std::string& option);

/// x,y,z, any nonzero length: the direction of gravity in the robot's base frame, returned as
/// an acceleration of 9.80665 m/s^2 (only the direction matters: the terms are scaled).
Eigen::Vector3d gravitySetting(const std::string& text, const std::string& option);

/// 1,2[,...]: the orders of the joint harmonics, each an integer >= 1, none repeated.
std::vector<int> harmonicOrdersSetting(const std::string& text, const std::string& option);

}  // namespace kincal
