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
// Besides the prefixes, the largest set is also fitted with a Gaussian prior on every error
// (maximum a posteriori, prior_widths.hpp) at several widths: tolerance x 1, 2, 4, 8, 16. Such a
// fit keeps every parameter and pulls one only as far as the data can; its hat matrix is
// J (J^T J + P)^-1 J^T, for which the same PRESS formula is exact in the linearisation.
// The default rule takes the prior fit whose estimated held-out error is lowest; the prefixes
// are scored too, for the curve and for the other rules (SelectionRule). Wider priors are not
// tried: they approach least squares on the largest set, whose leverages are so high that the
// linearised estimate misjudges it (docs/validation-and-uncertainty.md).
//
// Example:
//   ModelSelectionOptions options;              // analysis and solver settings
//   ModelSelection s = selectModel(model, data, defaultFreeParameters(model), options);
//   const CandidateModel& chosen = s.candidates[s.chosen];
//   chosen.parameters;             // the set chosen
//   chosen.press_rms_mm;           // its estimated held-out position RMS
//   s.candidates[s.paper];         // what the paper's rule would have kept
//   std::cout << s.curveText();    // estimated held-out error against number of parameters
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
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
  /// then the lowest.
  kPaperUnlessOneStandardErrorWorse,
  /// The prior fit with the lowest estimate (the default: the best of these rules in the docs'
  /// simulation table, and the only one within 1.15x of the better of the paper's set and all
  /// identifiable on every seed). Without prior candidates, as kPaperUnlessOneStandardErrorWorse.
  kLowestPrior,
};

/// Settings of the selection.
struct ModelSelectionOptions {
  SelectionRule rule = SelectionRule::kLowestPrior;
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
  /// The prior's tolerance of every parameter of the model (mm, rad, chain order;
  /// priorSigmas()); empty: no prior candidates. It is widened for the exact redundancies, and
  /// the measurements are counted in units of the noise of the largest least-squares fit.
  std::vector<double> prior_sigma;
  /// The widths of the prior candidates, as multiples of prior_sigma.
  std::vector<double> prior_scales = {1.0, 2.0, 4.0};
  /// When the widest of prior_scales predicts best, the width is doubled while that predicts
  /// better by more than widen_standard_errors, up to this multiple (errors far beyond the
  /// tolerance: a joint zero offset from another tool's convention); only with at least twice
  /// as many equations as parameters.
  double max_prior_scale = 1024.0;
  /// How many paired standard errors a doubled width must predict better by to be kept.
  double widen_standard_errors = 2.0;
  /// Fit and score every prefix of the path (the curve of the report). False, with
  /// kLowestPrior and prior widths: only the largest set (for the noise and the exact
  /// redundancies, the path taken only that far) and the prior fits, what that rule chooses
  /// from; the choice is the same, without the curve (the family trials, the folds of a nested
  /// cross-validation).
  bool curve = true;

  /// Throws InputError on settings that cannot work.
  void validate() const;
};

/// One candidate: a prefix of the elimination path fitted by least squares, or the largest
/// prefix fitted with a prior.
struct CandidateModel {
  std::vector<int> parameters;  ///< chain order
  int removed = 0;              ///< steps of the path removed before it
  /// 0 for least squares; else the prior's width as a multiple of the tolerance.
  double prior_scale = 0.0;
  /// The prior's standard deviations (mm, rad, chain order), widened for the redundancies;
  /// empty for least squares. The solver gets them divided by ModelSelection::noise_factor.
  std::vector<double> prior_sigma;
  /// Effective number of parameters, the trace of the hat matrix (the count for least squares).
  double effective_parameters = 0.0;
  double condition = 0.0;  ///< k(J) of its scaled Jacobian on the path (inf: redundant)
  bool ok = false;         ///< the fit was usable and the held-out estimate finite
  std::string message;
  Eigen::VectorXd error;       ///< fitted parameter errors (mm, rad), size parameterCount
  double fitted_rms_mm = 0.0;  ///< position RMS on the fitted measurements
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
  /// diagonal of (J^T J)^-1 scaled by the residual variance per degree of freedom (with a
  /// prior: of the posterior (J^T J + P)^-1, scaled by the noise factor squared).
  Eigen::VectorXd standard_error;
  /// Weighted residual variance per degree of freedom of the fit (sigma^2); NaN without
  /// degrees of freedom.
  double residual_variance = 0.0;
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
  int best = -1;                           ///< index of the lowest criterion
  int chosen = -1;                         ///< index chosen by the rule
  int paper = -1;  ///< index of the paper's rule (k(J) <= analysis.condition_threshold)
  int measurement_count = 0;
  int group_count = 0;  ///< configurations held out one at a time
  double paper_threshold = 100.0;
  SelectionRule rule = SelectionRule::kPaperUnlessOneStandardErrorWorse;
  /// The factor on the stated standard deviations of the measurements that the largest
  /// least-squares fit finds (its residual RMS per degree of freedom); the prior candidates
  /// weigh the measurements in these units.
  double noise_factor = 1.0;
  /// Parameters the chosen set has and the paper's does not, and the reverse.
  std::vector<int> added_vs_paper, removed_vs_paper;

  /// The choice in a few lines: candidates tried, chosen against the paper's, what differs.
  std::string briefReport(const KinematicModel& model) const;
  /// The curve as a text table: parameters, k(J), fitted and estimated held-out RMS, marks.
  /// One line: why the chosen candidate wins (the loss it minimises, in sigma^2, and the
  /// held-out position and orientation errors), and, when another predicts positions better,
  /// why that one lost.
  std::string whyText() const;
  std::string curveText() const;
};

/// Builds the candidates from `candidates` (indices into the model's chain) on the
/// measurements of `data`, fits and scores each, and chooses. Starts from `initial_error`
/// (zero when empty). Throws InputError on invalid options.
ModelSelection selectModel(const KinematicModel& model, const MeasurementSet& data,
                           const std::vector<int>& candidates, const ModelSelectionOptions& options,
                           const Eigen::VectorXd& initial_error = Eigen::VectorXd());

/// The block PRESS of a fitted parameter set, and what the same factorisation gives besides:
/// what scoreByPress computes, and applyPressScore copies into a CandidateModel (whose members
/// of the same names say what each is).
struct PressScore {
  double effective_parameters = 0.0;  ///< the trace of the hat matrix
  double residual_variance = 0.0;     ///< per degree of freedom, sigma^2; NaN without any
  Eigen::VectorXd standard_error;     ///< mm, rad, size parameterCount (0 outside the set)
  /// The mean held-out loss over configurations, sigma^2; inf when leverage_one.
  double criterion = 0.0;
  double criterion_standard_error = 0.0;   ///< sigma^2; 0 when leverage_one
  std::vector<double> group_loss;          ///< per configuration, sigma^2; empty when leverage_one
  double press_rms_mm = 0.0;               ///< estimated held-out position RMS; inf: leverage_one
  double press_orientation_rms_deg = 0.0;  ///< NaN without orientation; inf: leverage_one
  /// A configuration alone determines a parameter (a leverage of 1): no held-out estimate.
  bool leverage_one = false;
};

/// The block PRESS of the parameter set `parameters` (chain order) fitted to `error` (size
/// parameterCount): the held-out figures, the standard errors, the residual variance and the
/// effective parameters. `group_of` is configurationGroups(data). With `solver_prior_sigma`
/// (chain order, as the solver got it: in units of the stated standard deviations times
/// `noise_factor`), the hat matrix is the prior fit's.
PressScore scoreByPress(const KinematicModel& model, const MeasurementSet& data,
                        const std::vector<int>& group_of, const RobustLossSpec& loss,
                        const std::vector<int>& parameters, const Eigen::VectorXd& error,
                        const std::vector<double>& solver_prior_sigma = {},
                        double noise_factor = 1.0);

/// Copies `score` into `candidate`'s members of the same names; a leverage of 1 is appended to
/// its message.
void applyPressScore(const PressScore& score, CandidateModel* candidate);

/// The solver's prior of a candidate: its prior_sigma divided by `noise_factor` (empty for
/// least squares).
std::vector<double> solverPrior(const CandidateModel& candidate, double noise_factor);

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
