// kincal: what the identified joint errors amount to, over the poses that were measured.
//
// A coefficient reads as the joint's error at the pose where its basis function is largest; what
// a user wants to know is how far each joint was off at the poses of the data: the deflection
// delta_q_j(q) at every measured configuration, its RMS and largest value, and the standard
// error of that largest value from the covariance of the coefficients (the gradient of
// delta_q_j with respect to them is the scaled basis). The choice of the families (geometry
// alone, then each family added) goes with it, so that the report and the JSON say what each
// family gained on held-out configurations.
//
// Example:
//   ParameterUncertainty uncertainty = estimateUncertainty(model, data, run.result);
//   JointErrorSummary s = summarizeJointErrors(model, run.result.error, uncertainty, data,
//                                              run.family_trials);
//   s.text();                      // joint by joint, mrad
//   s.toJson();                    // the same, rad
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kincal/identify/joint_error_selection.hpp"
#include "kincal/identify/uncertainty.hpp"
#include "kincal/measure/measurement.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {

/// One joint's error over the measured configurations (rad, or mm for a prismatic joint).
struct JointErrorSize {
  int joint = 0;
  std::string name;
  bool prismatic = false;
  double rms = 0.0;            ///< RMS of delta_q_j over the configurations
  double largest = 0.0;        ///< the largest |delta_q_j|
  /// Standard error of delta_q_j at the configuration of the largest; NaN without a covariance.
  double largest_standard_error = 0.0;
  int terms = 0;  ///< identified terms of the joint
};

/// One identified term: its coefficient with its standard error, and its part over the data.
struct JointErrorTermSize {
  std::string name;
  JointErrorFamily family = JointErrorFamily::kHarmonic;
  int joint = 0;
  double coefficient = 0.0;     ///< rad (mm) at the term's scale
  double standard_error = 0.0;  ///< NaN without a covariance
  double rms = 0.0;             ///< RMS of its contribution over the configurations
};

/// The joint errors of a calibration.
struct JointErrorSummary {
  std::vector<JointErrorSize> joints;     ///< joints with at least one identified term
  std::vector<JointErrorTermSize> terms;  ///< identified terms, chain order
  std::vector<FamilyTrial> trials;        ///< the families' choice (empty: not chosen by data)
  int configurations = 0;

  bool empty() const { return joints.empty() && trials.empty(); }
  /// The estimated held-out position RMS of the geometry alone (mm; NaN when not tried).
  double geometryOnlyPressRms() const;
  /// Joint by joint in mrad (mm), then the choice of the families.
  std::string text() const;
  std::string jointsText() const;    ///< joint by joint alone
  std::string familiesText() const;  ///< the choice of the families alone
  nlohmann::json toJson() const;
};

/// The joint errors of `model` with the errors `error`, over the distinct configurations of
/// `data`, with the standard errors of `uncertainty` when it is usable.
JointErrorSummary summarizeJointErrors(const KinematicModel& model, const Eigen::VectorXd& error,
                                       const ParameterUncertainty& uncertainty,
                                       const MeasurementSet& data,
                                       const std::vector<FamilyTrial>& trials);

}  // namespace kincal
