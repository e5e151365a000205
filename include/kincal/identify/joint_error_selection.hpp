// kincal: which families of pose-dependent joint errors the data support.
//
// A family of joint error terms (joint_errors.hpp) is a hypothesis about the robot: its joints
// give way under gravity, or they carry a cyclic error. The data decide, as they decide the
// geometry: the parameter set is selected (model_selection.hpp) first on the geometry alone,
// then with each family added in turn, and a family is kept only when the estimated held-out
// loss, configuration by configuration, falls by more than `standard_errors` paired standard
// errors of the differences. A robot whose error is already at the noise keeps the geometry
// alone: the terms would only fit the noise.
//
// Example:
//   JointErrorRequest request;
//   request.families = {JointErrorFamily::kGravityRegressor, JointErrorFamily::kHarmonic};
//   KinematicModel with_terms = withJointErrorTerms(model, request, qs);
//   ModelSelectionOptions options;
//   JointErrorSelection s = selectJointErrorFamilies(with_terms, data,
//                                                    defaultFreeParameters(with_terms), options,
//                                                    error);
//   s.kept;                    // the families kept, in the order tried
//   s.trials;                  // geometry alone, then each family tried, with its estimate
//   s.selection;               // the selection of the set finally kept
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kincal/identify/model_selection.hpp"
#include "kincal/measure/measurement.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {

/// One set of families fitted: the geometry alone, or the set kept so far with one more.
struct FamilyTrial {
  std::vector<JointErrorFamily> families;  ///< the families of the set (empty: geometry alone)
  bool geometry_only = true;
  JointErrorFamily added = JointErrorFamily::kHarmonic;  ///< the family tried (not geometry_only)
  bool ok = false;  ///< a candidate was chosen and its estimate is finite
  /// The chosen candidate's estimated held-out position RMS (PRESS, leave one configuration
  /// out), mm, and its criterion (mean held-out loss per configuration, sigma^2).
  double press_rms_mm = 0.0;
  double criterion = 0.0;
  /// Against the set it was added to: the fall of the criterion, and the paired standard error
  /// of that fall (sigma^2); 0 for the geometry alone.
  double gain = 0.0;
  double gain_standard_error = 0.0;
  bool kept = false;  ///< the family stays in the model
  int parameters = 0;  ///< parameters of the chosen candidate
};

/// The trials in a few lines: each one's estimate, its gain and whether it was kept.
std::string familyTrialsText(const std::vector<FamilyTrial>& trials);

/// Outcome of the choice.
struct JointErrorSelection {
  ModelSelection selection;           ///< of the set kept
  std::vector<int> candidates;        ///< the candidates of that set (chain order)
  std::vector<JointErrorFamily> kept;  ///< families kept, in the order tried
  std::vector<FamilyTrial> trials;    ///< geometry alone first, then one per family

  /// familyTrialsText(trials).
  std::string text() const { return familyTrialsText(trials); }
};

/// Selects the set on `candidates` without the joint error coefficients, then adds the model's
/// families (jointErrorFamilies order) one at a time, each kept when it predicts better by
/// `standard_errors` paired standard errors. `candidates` holds the coefficients the families
/// may use (a family with none among them is not tried).
JointErrorSelection selectJointErrorFamilies(const KinematicModel& model,
                                             const MeasurementSet& data,
                                             const std::vector<int>& candidates,
                                             const ModelSelectionOptions& options,
                                             const Eigen::VectorXd& start,
                                             double standard_errors = 1.0);

}  // namespace kincal
