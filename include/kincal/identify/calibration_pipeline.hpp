// kincal: identifiability analysis and identification together, as a calibration is run.
//
// The identification Jacobian depends on where it is evaluated. At the nominal geometry a robot
// can be degenerate in ways the real one is not (a TCP exactly on the last axis makes the wrist
// offsets look redundant), so after a first solve the analysis is repeated at the estimate and,
// when it keeps a different set, the problem is solved again from there.
//
// This is the one place that decides the stages of a calibration. Which parameters are
// identified is chosen by one of two rules:
//  - kPaper: the paper's elimination loop, remove while k(J) > condition_threshold;
//  - kCrossValidation: every prefix of the elimination path is fitted, and the largest set
//    also with a prior at several widths; the one that best predicts configurations it did not
//    see is kept (model_selection.hpp);
//  - kPrior: every numerically identifiable parameter is kept (only exact redundancies, k(J)
//    above redundancy_condition, removed) and fitted with a Gaussian prior on each one
//    (maximum a posteriori): the data pull a parameter away from zero only where they can.
//
// Example:
//   CalibrationRun run = runCalibration(model, data, defaultFreeParameters(model), {}, {});
//   if (run.result.usable()) KinematicModel calibrated = withCorrections(model, run.result.error);
//   CalibrationRunOptions cv;
//   cv.selection = ParameterSelection::kCrossValidation;
//   run = runCalibration(model, data, defaultFreeParameters(model), cv);
//   run.selection->curveText();  // the candidates and the choice
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "kincal/identify/identifiability.hpp"
#include "kincal/identify/joint_error_selection.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/identify/model_selection.hpp"
#include "kincal/identify/prior_widths.hpp"

namespace kincal {

/// How the parameters to identify are chosen.
enum class ParameterSelection {
  kPaper,            ///< remove while k(J) > analysis.condition_threshold (the paper's rule)
  kCrossValidation,  ///< the prefix of the elimination path with the best held-out estimate
  kPrior,  ///< all but the exact redundancies, with a Gaussian prior (maximum a posteriori)
};

/// "paper", "cv" or "prior".
std::string parameterSelectionName(ParameterSelection selection);
/// Parses "paper", "cv" or "prior".
bool parseParameterSelection(const std::string& text, ParameterSelection* out);

/// Settings of a calibration run.
struct CalibrationRunOptions {
  IdentifiabilityOptions analysis;
  SolverOptions solver;
  /// Repeat the analysis at the estimate and re-solve when the identifiable set changes (for
  /// kCrossValidation: build the path of candidates at the largest candidate's estimate).
  bool reanalyze_at_estimate = true;
  ParameterSelection selection = ParameterSelection::kPaper;
  /// kCrossValidation, kPrior: a removal above this condition number is an exact redundancy.
  double redundancy_condition = 1e8;
  /// kPrior: the prior's standard deviation of a length and of an angle error (mm, rad), for
  /// the parameters whose model row gives none (ElementaryTransform::prior_sigma).
  double prior_length_sigma_mm = 1.0;
  double prior_angle_sigma_rad = 1e-3;
  /// kCrossValidation: besides the prefixes of the path, the largest set fitted with the prior
  /// at 1, 2, 4, 8 and 16 times those widths is a candidate (model_selection.hpp).
  bool prior_candidates = true;
  /// kCrossValidation, when the candidates hold joint error coefficients (joint_errors.hpp):
  /// the data choose each family (joint_error_selection.hpp), kept only when it predicts
  /// held-out configurations better by `family_standard_errors` paired standard errors; false:
  /// every family among the candidates is kept, as the other rules do.
  bool choose_joint_error_families = true;
  double family_standard_errors = 1.0;
  /// kCrossValidation: fit every prefix of the path for the curve (ModelSelectionOptions::curve);
  /// false where only the choice matters (the folds of a nested cross-validation).
  bool selection_curve = true;

  void validate() const;
};

/// Outcome: the analyses made (at nominal, then at the estimate) and the final result.
struct CalibrationRun {
  IdentifiabilityResult analysis;          ///< the analysis the final result used
  IdentifiabilityResult nominal_analysis;  ///< the first analysis, at the starting geometry
  CalibrationResult result;
  int stages = 1;                          ///< 2 when the estimate's analysis changed the set
  /// kCrossValidation: the candidates, their scores and the choice. `analysis` is then the
  /// elimination path cut at the chosen set.
  std::optional<ModelSelection> selection;
  /// The joint error families the result holds, and, when the data chose them, the trials
  /// (geometry alone first).
  std::vector<JointErrorFamily> joint_error_families;
  std::vector<FamilyTrial> family_trials;
};

/// The settings of the selection that kCrossValidation runs with `options` on `model`: its
/// analysis and solver, and the prior's widths (priorSigmas) when prior_candidates is set.
ModelSelectionOptions selectionOptions(const KinematicModel& model,
                                       const CalibrationRunOptions& options);

/// Why a calibration of `candidate_count` parameters on `data` is refused before it is solved:
/// its distinct poses give fewer equations than there are candidates, so the analysis would
/// keep only as many parameters as equations and the fit would pass through every point,
/// saying nothing. Empty when it may go on.
std::string tooFewEquations(const MeasurementSet& data, size_t candidate_count);

/// Analyses `candidates` on the poses of `data`, identifies the identifiable ones, and, when
/// asked, repeats the analysis at the estimate; or, with kCrossValidation, selects the set
/// (selectModel) and solves it. Starts from `initial_error` (zero when empty).
/// Parameters a candidate set leaves out stay at `initial_error`: with kCrossValidation, pass
/// the nominal start (zero), not an earlier fit, or every candidate inherits that fit's values
/// and the smallest set looks best.
CalibrationRun runCalibration(const KinematicModel& model, const MeasurementSet& data,
                              const std::vector<int>& candidates,
                              const CalibrationRunOptions& options,
                              const Eigen::VectorXd& initial_error = Eigen::VectorXd());

}  // namespace kincal
