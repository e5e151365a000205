// kincal: choosing the parameter set by how well it predicts configurations it did not see.
//
// The elimination loop of identifiability.hpp orders the parameters, weakest first. Every
// prefix of that path is a candidate model: from all the numerically identifiable parameters
// (only exact redundancies removed, k(J) above `redundancy_condition`), down through the
// paper's rule (k(J) <= 100) and further. Each candidate is fitted, and its leave-one-
// configuration-out error is estimated without refitting: at the solution, the held-out
// residual of configuration g is (I - H_gg)^-1 r_g, where H_gg is the block of the weighted hat
// matrix H = J (J^T J)^-1 J^T of the rows of g (3 per target position, 6 with orientation).
// This is the PRESS statistic for blocks of rows: one QR per candidate, not one fit per pose.
// The choice is the smallest candidate whose estimated held-out error lies within one standard
// error of the best one (the one-standard-error rule): the data must show that a parameter
// helps before it is kept.
//
//   ModelSelectionOptions options;              // analysis and solver settings
//   ModelSelection s = selectModel(model, data, defaultFreeParameters(model), options);
//   const CandidateModel& chosen = s.candidates[s.chosen];
//   chosen.parameters;             // the set chosen
//   chosen.press_rms_mm;           // its estimated held-out position RMS
//   s.candidates[s.paper];         // what the paper's rule would have kept
//   std::cout << s.curveText();    // estimated held-out error against number of parameters
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kincal/identify/identifiability.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/measure/measurement.hpp"
#include "kincal/model/kinematic_model.hpp"

namespace kincal {

/// Which candidate the estimated held-out errors choose.
enum class SelectionRule {
  /// The largest candidate within one standard error of the lowest: a parameter is dropped only
  /// when the data show that dropping it predicts better.
  kLargestWithinOneStandardError,
  /// The smallest candidate within one standard error of the lowest (the textbook
  /// one-standard-error rule).
  kSmallestWithinOneStandardError,
  kLowest,  ///< the lowest estimated held-out error
  /// The paper's set, unless the lowest is better than it by more than one standard error:
  /// then the lowest (the default: the best of these rules in the docs' simulation table).
  kPaperUnlessOneStandardErrorWorse,
};

/// Settings of the selection.
struct ModelSelectionOptions {
  SelectionRule rule = SelectionRule::kPaperUnlessOneStandardErrorWorse;
  /// Column scaling and tolerances of the elimination path; its condition_threshold marks the
  /// paper's point on the path (the candidate `--select paper` would keep).
  IdentifiabilityOptions analysis;
  SolverOptions solver;
  /// A removal at a condition number above this is an exact redundancy: the largest candidate
  /// is the set left after them.
  double redundancy_condition = 1e8;
  /// Candidates below the paper's point are tried until their estimated error exceeds this
  /// many times the best so far (they only get worse), and at least this many below it.
  double stop_ratio = 4.0;
  int below_paper = 3;
  /// The standard error of the one-standard-error rule: of the differences to the best
  /// candidate, configuration by configuration (paired; true), or of the best candidate's own
  /// mean (the textbook rule; false). Paired, the noise common to all candidates cancels.
  bool paired_standard_error = true;
  /// Compute the elimination path again at the estimate of the largest candidate (whose
  /// geometry can be less degenerate than the nominal one), and use that path.
  bool reanalyze_at_estimate = true;

  /// Throws InputError on settings that cannot work.
  void validate() const;
};

/// One candidate: a prefix of the elimination path, fitted.
struct CandidateModel {
  std::vector<int> parameters;  ///< chain order
  int removed = 0;              ///< steps of the path removed before it
  double condition = 0.0;       ///< k(J) of its scaled Jacobian on the path (inf: redundant)
  bool ok = false;              ///< the fit was usable and the held-out estimate finite
  std::string message;
  Eigen::VectorXd error;        ///< fitted parameter errors (mm, rad), size parameterCount
  double fitted_rms_mm = 0.0;   ///< position RMS on the fitted measurements
  /// Estimated held-out position RMS over the measurements (PRESS, linearised), mm.
  double press_rms_mm = 0.0;
  /// Estimated held-out orientation RMS, deg; NaN without orientation.
  double press_orientation_rms_deg = 0.0;
  /// The criterion: mean over configurations of the held-out loss (squared weighted residual,
  /// or rho of it under a robust loss), sigma^2; inf when a configuration alone determines a
  /// parameter (leverage 1).
  double criterion = 0.0;
  double criterion_standard_error = 0.0;  ///< standard error of that mean, sigma^2
  std::vector<double> group_loss;         ///< the held-out loss of each configuration, sigma^2
  /// Standard error of each fitted parameter (mm, rad; 0 for those not in the set): the
  /// diagonal of (J^T J)^-1 scaled by the residual variance per degree of freedom.
  Eigen::VectorXd standard_error;
  /// Position RMS of exact leave-one-configuration-out refits, mm; NaN until computed
  /// (addExactLeaveOneOut).
  double exact_loo_rms_mm = 0.0;
};

/// Outcome of the selection.
struct ModelSelection {
  bool ok = false;  ///< a candidate was chosen
  std::string message;
  /// The whole elimination path (at the estimate when re-analysed): its steps are the order in
  /// which candidates lose parameters.
  IdentifiabilityResult path;
  std::vector<CandidateModel> candidates;  ///< largest first
  int best = -1;    ///< index of the lowest criterion
  int chosen = -1;  ///< index chosen by the rule
  int paper = -1;   ///< index of the paper's rule (k(J) <= analysis.condition_threshold)
  int measurement_count = 0;
  int group_count = 0;  ///< configurations held out one at a time
  double paper_threshold = 100.0;
  SelectionRule rule = SelectionRule::kPaperUnlessOneStandardErrorWorse;
  /// Parameters the chosen set has and the paper's does not, and the reverse.
  std::vector<int> added_vs_paper, removed_vs_paper;

  /// The choice in a few lines: candidates tried, chosen against the paper's, what differs.
  std::string briefReport(const KinematicModel& model) const;
  /// The curve as a text table: parameters, k(J), fitted and estimated held-out RMS, marks.
  std::string curveText() const;
};

/// Builds the candidates from `candidates` (indices into the model's chain) on the
/// measurements of `data`, fits and scores each, and chooses. Starts from `initial_error`
/// (zero when empty). Throws InputError on invalid options.
ModelSelection selectModel(const KinematicModel& model, const MeasurementSet& data,
                           const std::vector<int>& candidates, const ModelSelectionOptions& options,
                           const Eigen::VectorXd& initial_error = Eigen::VectorXd());

/// The block PRESS of a fitted parameter set: fills press_rms_mm, press_orientation_rms_deg,
/// criterion and its standard error of `candidate` from its `error` and `parameters`.
/// `group_of` is configurationGroups(data).
void scoreByPress(const KinematicModel& model, const MeasurementSet& data,
                  const std::vector<int>& group_of, const RobustLossSpec& loss,
                  CandidateModel* candidate);

/// Computes exact leave-one-configuration-out refits (each configuration held out, the
/// candidate's parameters fitted to the rest) of the candidates `which` (indices), into their
/// exact_loo_rms_mm.
void addExactLeaveOneOut(const KinematicModel& model, const MeasurementSet& data,
                         const ModelSelectionOptions& options, const std::vector<int>& which,
                         ModelSelection* selection,
                         const Eigen::VectorXd& initial_error = Eigen::VectorXd());

/// The rule, counts, the candidates (size, k, fitted, estimated and exact held-out errors),
/// the indices best / chosen / paper and the parameters added and removed against the paper's
/// rule with their values.
nlohmann::json toJson(const ModelSelection& selection, const KinematicModel& model);

}  // namespace kincal
