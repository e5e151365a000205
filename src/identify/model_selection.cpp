#include "kincal/identify/model_selection.hpp"

#include <fmt/core.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "identify/detail/prior_rows.hpp"
#include "kincal/identify/cross_validation.hpp"
#include "kincal/identify/prior_widths.hpp"
#include "kincal/input_error.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/measure/robust_loss.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json finiteOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

// The elimination path: the analysis run down to a single parameter.
// Without the curve, the default rule needs only the largest set and the prior fits.
bool priorOnly(const ModelSelectionOptions& options) {
  return !options.curve && options.rule == SelectionRule::kLowestPrior &&
         !options.prior_sigma.empty();
}

IdentifiabilityResult eliminationPath(const KinematicModel& model, const MeasurementSet& data,
                                      const std::vector<int>& candidates,
                                      const ModelSelectionOptions& options,
                                      const Eigen::VectorXd& error) {
  IdentifiabilityOptions all_the_way = options.analysis;
  all_the_way.condition_threshold = priorOnly(options) ? options.redundancy_condition : 1.0 + 1e-9;
  return analyzeIdentifiability(model, weightedJacobian(model, data, error), candidates,
                                all_the_way);
}

// Steps of the path removed before the set that the rule "remove while k > threshold" keeps.
int removalsFor(const IdentifiabilityResult& path, double threshold) {
  int j = 0;
  while (j < static_cast<int>(path.steps.size()) &&
         path.steps[static_cast<size_t>(j)].condition_before > threshold) {
    ++j;
  }
  return j;
}

// The candidate left after the first `removed` steps of the path, in chain order.
std::vector<int> prefixSet(const IdentifiabilityResult& path, int removed) {
  std::vector<int> out = path.candidates;
  for (int j = 0; j < removed; ++j) {
    const int k = path.steps[static_cast<size_t>(j)].parameter;
    out.erase(std::remove(out.begin(), out.end(), k), out.end());
  }
  return out;
}

double conditionAfter(const IdentifiabilityResult& path, int removed) {
  if (removed == 0) return path.condition_initial;
  return path.steps[static_cast<size_t>(removed - 1)].condition_after;
}

// The solver may not refuse what the selection considers: only exact redundancies are out.
SolverOptions solverFor(const ModelSelectionOptions& options) {
  SolverOptions solver = options.solver;
  solver.max_condition = std::max(solver.max_condition, 1e3 * options.redundancy_condition);
  return solver;
}

// Fits the candidate from `start` and scores it.
CandidateModel fitCandidate(const KinematicModel& model, const MeasurementSet& data,
                            const std::vector<int>& group_of, const IdentifiabilityResult& path,
                            int removed, SolverOptions solver, const Eigen::VectorXd& start,
                            const CandidateModel& prior = {}, double noise_factor = 1.0) {
  CandidateModel c;
  c.removed = removed;
  c.prior_scale = prior.prior_scale;
  c.prior_sigma = prior.prior_sigma;
  solver.prior_sigma = solverPrior(c, noise_factor);
  c.parameters = prefixSet(path, removed);
  c.condition = conditionAfter(path, removed);
  c.exact_loo_rms_mm = kNaN;
  c.error = start;
  c.standard_error = Eigen::VectorXd::Zero(start.size());
  const CalibrationResult fit = calibrate(model, data, c.parameters, solver, start);
  c.message = statusName(fit.status);
  if (!fit.usable()) {
    c.message += ": " + fit.message;
    c.criterion = kInfinity;
    c.press_rms_mm = kInfinity;
    return c;
  }
  c.error = fit.error;
  c.fitted_rms_mm = fit.final.rms_mm;
  applyPressScore(scoreByPress(model, data, group_of, solver.loss, c.parameters, c.error,
                               solver.prior_sigma, noise_factor),
                  &c);
  c.ok = std::isfinite(c.criterion);
  return c;
}

// The mean over configurations of `c`'s held-out loss minus `other`'s, and its standard error:
// that of the per-configuration differences (paired, so that the noise common to both
// cancels). False when the two were not scored on the same configurations.
struct PairedDifference {
  double mean = 0.0;
  double standard_error = 0.0;
};
bool pairedDifference(const CandidateModel& c, const CandidateModel& other, PairedDifference* d) {
  const size_t n = c.group_loss.size();
  if (n != other.group_loss.size() || n < 2) return false;
  const double G = static_cast<double>(n);
  d->mean = 0.0;
  for (size_t g = 0; g < n; ++g) d->mean += (c.group_loss[g] - other.group_loss[g]) / G;
  double spread = 0.0;
  for (size_t g = 0; g < n; ++g)
    spread += std::pow(c.group_loss[g] - other.group_loss[g] - d->mean, 2);
  d->standard_error = std::sqrt(spread / (G - 1) / G);
  return true;
}

// Whether `c` is within one standard error of `best`: paired, or of the best candidate's own
// mean (the textbook rule).
bool withinOneStandardError(const CandidateModel& c, const CandidateModel& best, bool paired) {
  PairedDifference d;
  if (!paired || !pairedDifference(c, best, &d)) {
    return c.criterion <= best.criterion + best.criterion_standard_error;
  }
  return d.mean <= d.standard_error;
}

bool isPrior(const CandidateModel& c) { return c.prior_scale > 0.0; }

// Index of the lowest criterion among the candidates `which` accepts; -1 when none is usable.
template <typename Which>
int lowestWhere(const ModelSelection& s, Which which) {
  int lowest = -1;
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    const CandidateModel& c = s.candidates[i];
    if (!c.ok || !which(c)) continue;
    if (lowest < 0 || c.criterion < s.candidates[static_cast<size_t>(lowest)].criterion) {
      lowest = static_cast<int>(i);
    }
  }
  return lowest;
}

// Whether `c` predicts better than `other` by more than `standard_errors` paired standard
// errors.
bool clearlyBetter(const CandidateModel& c, const CandidateModel& other, double standard_errors) {
  PairedDifference d;
  return pairedDifference(c, other, &d) && -d.mean > standard_errors * d.standard_error;
}

// When the widest prior of the list predicts best, the data may hold an error far beyond the
// tolerance (a joint zero offset of 90 degrees, from a convention of another tool): the width
// is doubled while that predicts better by more than widen_standard_errors paired standard
// errors, up to max_prior_scale. A wider prior that is not clearly better is not kept.
// With fewer than twice as many equations as parameters (below the paper's advice of 2 to 3
// times), the estimate of a nearly unregularised fit is too unreliable for that: the width
// stays within the list.
template <typename FitAt>
void widenWhileBetter(ModelSelection& s, const ModelSelectionOptions& options, int equations,
                      FitAt fitAt) {
  if (options.prior_scales.empty()) return;
  if (equations < 2 * static_cast<int>(s.candidates.front().parameters.size())) return;
  int widest = static_cast<int>(s.candidates.size()) - 1;
  while (true) {
    const CandidateModel& last = s.candidates[static_cast<size_t>(widest)];
    const int lowest = lowestWhere(s, isPrior);
    const double scale = 2.0 * last.prior_scale;
    if (lowest != widest || scale > options.max_prior_scale) return;
    CandidateModel wider = fitAt(scale);
    if (!wider.ok || !clearlyBetter(wider, last, options.widen_standard_errors)) return;
    s.candidates.push_back(std::move(wider));
    widest = static_cast<int>(s.candidates.size()) - 1;
  }
}

// The largest set fitted with the prior at each width, from the largest least-squares fit.
// The measurements count in units of that fit's noise: with the stated standard deviations
// off (the 1 mm default for a 0.02 mm instrument) the prior would weigh wrongly against them.
void fitPriorCandidates(const KinematicModel& model, const MeasurementSet& data,
                        const std::vector<int>& group_of, const ModelSelectionOptions& options,
                        int first, ModelSelection& s) {
  if (options.prior_sigma.empty() || s.candidates.empty() || !s.candidates.front().ok) return;
  const CandidateModel& largest = s.candidates.front();
  s.noise_factor = std::isfinite(largest.residual_variance) && largest.residual_variance > 0.0
                       ? std::sqrt(largest.residual_variance)
                       : 1.0;
  std::vector<double> widths = options.prior_sigma;
  widenForRedundancies(
      std::vector<EliminationStep>(s.path.steps.begin(), s.path.steps.begin() + first), widths);
  const SolverOptions solver = solverFor(options);
  Eigen::VectorXd warm = largest.error;
  const auto fitAt = [&](double scale) {
    CandidateModel prior;
    prior.prior_scale = scale;
    prior.prior_sigma = widths;
    for (double& v : prior.prior_sigma) v *= scale;
    CandidateModel c =
        fitCandidate(model, data, group_of, s.path, first, solver, warm, prior, s.noise_factor);
    if (c.ok) warm = c.error;
    return c;
  };
  for (double scale : options.prior_scales) s.candidates.push_back(fitAt(scale));
  widenWhileBetter(s, options, residualRows(data), fitAt);
}

// `preferred` unless the lowest least-squares prefix predicts better than it by more than one
// standard error.
int preferUnlessWorse(const ModelSelection& s, int preferred, int lowest_prefix, bool paired) {
  if (preferred < 0 || !s.candidates[static_cast<size_t>(preferred)].ok) return lowest_prefix;
  if (lowest_prefix < 0) return preferred;
  return withinOneStandardError(s.candidates[static_cast<size_t>(preferred)],
                                s.candidates[static_cast<size_t>(lowest_prefix)], paired)
             ? preferred
             : lowest_prefix;
}

// The largest or smallest prefix within one standard error of the lowest one.
int sizeWithinOneStandardError(const ModelSelection& s, int lowest, bool smallest, bool paired) {
  int chosen = lowest;
  const CandidateModel& best = s.candidates[static_cast<size_t>(lowest)];
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    const CandidateModel& c = s.candidates[i];
    if (!c.ok || isPrior(c) || !withinOneStandardError(c, best, paired)) continue;
    const size_t size = s.candidates[static_cast<size_t>(chosen)].parameters.size();
    if (smallest ? c.parameters.size() < size : c.parameters.size() > size) {
      chosen = static_cast<int>(i);
    }
  }
  return chosen;
}

// The lowest candidate (`best`), and the one the rule chooses. Only the prior rule and kLowest
// look at the prior candidates; the others choose among the prefixes.
void choose(ModelSelection& s, const ModelSelectionOptions& options) {
  const int lowest_prefix = lowestWhere(s, [](const CandidateModel& c) { return !isPrior(c); });
  s.best = lowestWhere(s, [](const CandidateModel&) { return true; });
  if (s.best < 0) return;
  const bool paired = options.paired_standard_error;
  switch (options.rule) {
    case SelectionRule::kLowest:
      s.chosen = s.best;
      return;
    case SelectionRule::kLowestPrior: {
      const int prior = lowestWhere(s, isPrior);
      s.chosen = prior >= 0 ? prior : preferUnlessWorse(s, s.paper, lowest_prefix, paired);
      return;
    }
    case SelectionRule::kPaperUnlessOneStandardErrorWorse:
      s.chosen = preferUnlessWorse(s, s.paper, lowest_prefix, paired);
      return;
    case SelectionRule::kLargestWithinOneStandardError:
    case SelectionRule::kSmallestWithinOneStandardError:
      if (lowest_prefix < 0) return;
      s.chosen = sizeWithinOneStandardError(
          s, lowest_prefix, options.rule == SelectionRule::kSmallestWithinOneStandardError, paired);
      return;
  }
}

void compareWithPaper(ModelSelection& s) {
  if (s.chosen < 0 || s.paper < 0) return;
  const std::vector<int>& chosen = s.candidates[static_cast<size_t>(s.chosen)].parameters;
  const std::vector<int>& paper = s.candidates[static_cast<size_t>(s.paper)].parameters;
  for (int k : chosen) {
    if (std::find(paper.begin(), paper.end(), k) == paper.end()) s.added_vs_paper.push_back(k);
  }
  for (int k : paper) {
    if (std::find(chosen.begin(), chosen.end(), k) == chosen.end()) {
      s.removed_vs_paper.push_back(k);
    }
  }
}

// Fits candidates down the path from the largest: through the paper's point, then until they
// are plainly worse. Each starts from the previous solution with the removed parameters back
// at their starting values.
void fitCandidates(const KinematicModel& model, const MeasurementSet& data,
                   const std::vector<int>& group_of, const ModelSelectionOptions& options,
                   const Eigen::VectorXd& start, const Eigen::VectorXd& largest_start,
                   ModelSelection& s) {
  const SolverOptions solver = solverFor(options);
  const int first = removalsFor(s.path, options.redundancy_condition);
  const int paper_removed =
      std::max(first, removalsFor(s.path, options.analysis.condition_threshold));
  const int last = static_cast<int>(s.path.steps.size());
  Eigen::VectorXd warm = largest_start;
  double best = kInfinity;
  for (int removed = first; removed <= last; ++removed) {
    if (static_cast<int>(prefixSet(s.path, removed).size()) == 0) break;
    if (removed > first) {
      const int k = s.path.steps[static_cast<size_t>(removed - 1)].parameter;
      warm[k] = start[k];
    }
    CandidateModel c = fitCandidate(model, data, group_of, s.path, removed, solver, warm);
    if (c.ok) {
      warm = c.error;
      best = std::min(best, c.criterion);
    }
    if (removed == paper_removed) s.paper = static_cast<int>(s.candidates.size());
    const bool far_worse = !(c.criterion <= options.stop_ratio * best);
    s.candidates.push_back(std::move(c));
    if (priorOnly(options)) break;  // the largest alone: the prior fits follow
    if (removed >= paper_removed + options.below_paper && far_worse) break;
  }
  fitPriorCandidates(model, data, group_of, options, first, s);
}

const char* ruleText(SelectionRule rule) {
  switch (rule) {
    case SelectionRule::kLargestWithinOneStandardError:
      return "largest within one standard error of the lowest";
    case SelectionRule::kSmallestWithinOneStandardError:
      return "smallest within one standard error of the lowest";
    case SelectionRule::kLowest:
      return "lowest";
    case SelectionRule::kPaperUnlessOneStandardErrorWorse:
      return "the paper's set unless the lowest predicts better by more than one standard error";
    case SelectionRule::kLowestPrior:
      return "the prior fit with the lowest estimate";
  }
  return "";
}

// "31 parameters" or "31 parameters with a prior 2 x the tolerance".
std::string candidateName(const CandidateModel& c) {
  std::string name = fmt::format("{} parameters", c.parameters.size());
  if (isPrior(c)) name += fmt::format(" with a prior {:g} x the tolerance", c.prior_scale);
  return name;
}

// Why the rule chose what it chose, in words.
std::string ruleOutcome(const ModelSelection& s, size_t priors) {
  const CandidateModel& chosen = s.candidates[static_cast<size_t>(s.chosen)];
  const CandidateModel& best = s.candidates[static_cast<size_t>(s.best)];
  const std::string lowest = fmt::format("{}, {:.4g} mm", candidateName(best), best.press_rms_mm);
  switch (s.rule) {
    case SelectionRule::kLowestPrior:
      if (priors == 0 || !isPrior(chosen)) break;
      return s.chosen == s.best
                 ? "the prior fit with the lowest estimate, lowest of all candidates"
                 : "the prior fit with the lowest estimate (lowest of all candidates: " + lowest +
                       ")";
    case SelectionRule::kPaperUnlessOneStandardErrorWorse:
      break;
    case SelectionRule::kLargestWithinOneStandardError:
      return "the largest within one standard error of the lowest (" + lowest + ")";
    case SelectionRule::kSmallestWithinOneStandardError:
      return "the smallest within one standard error of the lowest (" + lowest + ")";
    case SelectionRule::kLowest:
      return "the lowest (" + lowest + ")";
  }
  return s.chosen == s.paper
             ? "the paper's set, as no candidate predicts better by more than one standard "
               "error (lowest: " +
                   lowest + ")"
             : "the lowest (" + lowest +
                   "), which predicts better than the paper's set by "
                   "more than one standard error";
}

std::string describeChoice(const ModelSelection& s) {
  if (s.chosen < 0) return "no candidate could be fitted and scored";
  size_t prefixes = 0, priors = 0;
  for (const CandidateModel& c : s.candidates) ++(isPrior(c) ? priors : prefixes);
  std::string text = fmt::format(
      "{} chosen of {} candidates ({} least-squares sets of {} to {} parameters{}; estimated "
      "held-out error, leave one configuration out, {} configurations): ",
      candidateName(s.candidates[static_cast<size_t>(s.chosen)]), s.candidates.size(), prefixes,
      s.candidates[prefixes - 1].parameters.size(), s.candidates.front().parameters.size(),
      priors > 0 ? fmt::format(", and {} fits of the largest with a prior", priors) : "",
      s.group_count);
  text += ruleOutcome(s, priors);
  if (s.paper >= 0) {
    const CandidateModel& paper = s.candidates[static_cast<size_t>(s.paper)];
    text += fmt::format("; the paper's rule (k <= {:g}) keeps {} ({:.4g} mm estimated)",
                        s.paper_threshold, paper.parameters.size(), paper.press_rms_mm);
  }
  return text;
}

}  // namespace

void ModelSelectionOptions::validate() const {
  analysis.validate();
  solver.validate();
  if (!(redundancy_condition > analysis.condition_threshold)) {
    throw InputError(
        "model selection: the redundancy condition number must be above the "
        "threshold of the paper's rule");
  }
  if (!(stop_ratio > 1.0) || below_paper < 0) {
    throw InputError("model selection: stop ratio must be above 1 and below_paper >= 0");
  }
  for (double v : prior_sigma) {
    if (!(v > 0.0)) {  // infinite: no prior on that parameter
      throw InputError("model selection: every prior standard deviation must be positive");
    }
  }
  for (double v : prior_scales) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw InputError("model selection: every prior width factor must be positive");
    }
  }
}

std::vector<double> solverPrior(const CandidateModel& candidate, double noise_factor) {
  std::vector<double> sigma = candidate.prior_sigma;
  for (double& v : sigma) v /= noise_factor;
  return sigma;
}

namespace {

// Robust weights as the solver applies them at its solution (IRLS): rows of measurement i
// times sqrt(rho'(s_i)).
Eigen::VectorXd robustRowWeights(const MeasurementSet& data, const Eigen::VectorXd& r,
                                 const std::vector<int>& offsets, const RobustLossSpec& loss) {
  Eigen::VectorXd row_weight = Eigen::VectorXd::Ones(r.size());
  for (int i = 0; i < data.size(); ++i) {
    const int n = data.measurements[static_cast<size_t>(i)].rows();
    const double s = r.segment(offsets[static_cast<size_t>(i)], n).squaredNorm();
    row_weight.segment(offsets[static_cast<size_t>(i)], n)
        .setConstant(std::sqrt(robustWeight(loss, s)));
  }
  return row_weight;
}

// The weighted columns of `parameters`, scaled to unit norm (the same hat matrix, a better
// conditioned QR); the scales in `scale`.
Eigen::MatrixXd unitColumns(const Eigen::MatrixXd& J_all, const std::vector<int>& parameters,
                            const Eigen::VectorXd& row_weight, Eigen::VectorXd* scale) {
  const Eigen::Index p = static_cast<Eigen::Index>(parameters.size());
  Eigen::MatrixXd A(J_all.rows(), p);
  scale->resize(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    A.col(j) = J_all.col(parameters[static_cast<size_t>(j)]).cwiseProduct(row_weight);
    const double norm = A.col(j).norm();
    (*scale)[j] = norm > 0.0 ? 1.0 / norm : 1.0;
    A.col(j) *= (*scale)[j];
  }
  return A;
}

// The thin QR of the weighted, scaled Jacobian: Q's data rows give the hat matrix Q Q^T.
struct HatFactors {
  Eigen::MatrixXd Q;  ///< rows x p: the data rows of Q
  Eigen::MatrixXd R;  ///< p x p, upper triangular
};

// With a prior, its rows x_j / sigma_j go below the measurements' (never left out): the data
// rows of Q then give the prior fit's hat matrix A (A^T A + P)^-1 A^T.
HatFactors hatFactors(const Eigen::MatrixXd& A, const std::vector<int>& parameters,
                      const Eigen::VectorXd& scale, const std::vector<double>& prior_sigma) {
  const Eigen::Index rows = A.rows();
  const Eigen::Index p = A.cols();
  const Eigen::MatrixXd A_all =
      prior_sigma.empty()
          ? A
          : detail::withPriorRows(
                A, parameters,
                Eigen::Map<const Eigen::VectorXd>(prior_sigma.data(),
                                                  static_cast<Eigen::Index>(prior_sigma.size())),
                scale);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A_all);
  Eigen::MatrixXd Q =
      (qr.householderQ() * Eigen::MatrixXd::Identity(A_all.rows(), p)).topRows(rows);
  Eigen::MatrixXd R = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  return {std::move(Q), std::move(R)};
}

// Standard errors: (A^T A)^-1 = R^-1 R^-T, unscaled; variance per degree of freedom (with the
// prior, the posterior's, in units of the noise factor).
void addVarianceAndStandardErrors(const HatFactors& f, const Eigen::VectorXd& rw,
                                  const std::vector<int>& parameters, const Eigen::VectorXd& scale,
                                  bool prior, double noise_factor, PressScore* s) {
  const Eigen::Index rows = f.Q.rows();
  const Eigen::Index p = f.Q.cols();
  const Eigen::Index dof = rows - p;
  if (prior) {
    const double free = static_cast<double>(rows) - s->effective_parameters;
    s->residual_variance = free > 0.0 ? rw.squaredNorm() / free : kNaN;
  } else {
    s->residual_variance = dof > 0 ? (rw - f.Q * (f.Q.transpose() * rw)).squaredNorm() / dof : kNaN;
  }
  const double variance = prior ? noise_factor * noise_factor : s->residual_variance;
  const Eigen::MatrixXd R_inverse =
      f.R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  for (Eigen::Index j = 0; j < p; ++j) {
    s->standard_error[parameters[static_cast<size_t>(j)]] =
        std::sqrt(variance * R_inverse.row(j).squaredNorm()) * scale[j];
  }
}

// The residual rows of the measurements of one configuration.
std::vector<Eigen::Index> groupRows(const MeasurementSet& data, const std::vector<int>& group,
                                    const std::vector<int>& offsets) {
  std::vector<Eigen::Index> rows;
  for (int i : group) {
    for (int k = 0; k < data.measurements[static_cast<size_t>(i)].rows(); ++k) {
      rows.push_back(offsets[static_cast<size_t>(i)] + k);
    }
  }
  return rows;
}

// The sums over the held-out residuals that the score is made of.
struct HeldOutSums {
  std::vector<double> group_loss;
  double position_mm2 = 0.0;
  double orientation_rad2 = 0.0;
  int orientation_count = 0;
};

// The held-out residuals of one configuration, (I - H_gg)^-1 r_g, into `sums`; false when the
// configuration alone determines a parameter (leverage 1).
bool addHeldOutGroup(const MeasurementSet& data, const std::vector<int>& group,
                     const std::vector<int>& offsets, const Eigen::MatrixXd& Q,
                     const Eigen::VectorXd& rw, const Eigen::VectorXd& row_weight,
                     const RobustLossSpec& loss, HeldOutSums* sums) {
  const std::vector<Eigen::Index> group_rows = groupRows(data, group, offsets);
  const Eigen::Index n = static_cast<Eigen::Index>(group_rows.size());
  Eigen::MatrixXd Qg(n, Q.cols());
  Eigen::VectorXd rg(n);
  for (Eigen::Index a = 0; a < n; ++a) {
    Qg.row(a) = Q.row(group_rows[static_cast<size_t>(a)]);
    rg[a] = rw[group_rows[static_cast<size_t>(a)]];
  }
  const Eigen::MatrixXd I_minus_H = Eigen::MatrixXd::Identity(n, n) - Qg * Qg.transpose();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(I_minus_H);
  const double smallest_pivot = ldlt.vectorD().minCoeff();
  if (ldlt.info() != Eigen::Success || !(smallest_pivot > 1e-10)) return false;
  const Eigen::VectorXd held = ldlt.solve(rg);  // weighted rows, robust weights applied
  double loss_g = 0.0;
  Eigen::Index a = 0;
  for (int i : group) {
    const Measurement& m = data.measurements[static_cast<size_t>(i)];
    Eigen::VectorXd e = held.segment(a, m.rows()) / row_weight[group_rows[static_cast<size_t>(a)]];
    a += m.rows();
    loss_g += robustCost(loss, e.squaredNorm());
    for (int k = 0; k < 3; ++k) sums->position_mm2 += std::pow(e[k] * m.sigma(k), 2);
    if (m.has_orientation) {
      for (int k = 3; k < 6; ++k) sums->orientation_rad2 += std::pow(e[k] * m.sigma(k), 2);
      ++sums->orientation_count;
    }
  }
  sums->group_loss.push_back(loss_g);
  return true;
}

// The criterion (the mean held-out loss over configurations) with its standard error, and the
// held-out RMS figures.
void summarizeHeldOut(HeldOutSums&& sums, int measurements, PressScore* s) {
  const double G = static_cast<double>(sums.group_loss.size());
  double mean = 0.0;
  for (double v : sums.group_loss) mean += v / G;
  double spread = 0.0;
  for (double v : sums.group_loss) spread += (v - mean) * (v - mean);
  s->criterion = mean;
  s->group_loss = std::move(sums.group_loss);
  s->criterion_standard_error = G > 1 ? std::sqrt(spread / (G - 1) / G) : kInfinity;
  s->press_rms_mm = std::sqrt(sums.position_mm2 / measurements);
  s->press_orientation_rms_deg =
      sums.orientation_count > 0
          ? std::sqrt(sums.orientation_rad2 / sums.orientation_count) * kRadToDeg
          : kNaN;
}

}  // namespace

PressScore scoreByPress(const KinematicModel& model, const MeasurementSet& data,
                        const std::vector<int>& group_of, const RobustLossSpec& loss,
                        const std::vector<int>& parameters, const Eigen::VectorXd& error,
                        const std::vector<double>& solver_prior_sigma, double noise_factor) {
  const Eigen::MatrixXd J_all = weightedJacobian(model, data, error);
  const Eigen::VectorXd r = weightedResiduals(model, data, error);
  const std::vector<int> offsets = residualRowOffsets(data);
  const Eigen::VectorXd row_weight = robustRowWeights(data, r, offsets, loss);
  Eigen::VectorXd scale;
  const Eigen::MatrixXd A = unitColumns(J_all, parameters, row_weight, &scale);
  const HatFactors f = hatFactors(A, parameters, scale, solver_prior_sigma);
  const Eigen::VectorXd rw = r.cwiseProduct(row_weight);
  PressScore s;
  s.effective_parameters = f.Q.squaredNorm();
  s.standard_error = Eigen::VectorXd::Zero(error.size());
  addVarianceAndStandardErrors(f, rw, parameters, scale, !solver_prior_sigma.empty(), noise_factor,
                               &s);
  HeldOutSums sums;
  for (const std::vector<int>& group : groupMembers(group_of)) {
    if (!addHeldOutGroup(data, group, offsets, f.Q, rw, row_weight, loss, &sums)) {
      s.leverage_one = true;
      s.criterion = kInfinity;
      s.criterion_standard_error = 0.0;
      s.press_rms_mm = kInfinity;
      s.press_orientation_rms_deg = kInfinity;
      return s;
    }
  }
  summarizeHeldOut(std::move(sums), data.size(), &s);
  return s;
}

void applyPressScore(const PressScore& score, CandidateModel* candidate) {
  CandidateModel& c = *candidate;
  c.effective_parameters = score.effective_parameters;
  c.residual_variance = score.residual_variance;
  c.standard_error = score.standard_error;
  c.criterion = score.criterion;
  c.criterion_standard_error = score.criterion_standard_error;
  c.group_loss = score.group_loss;
  c.press_rms_mm = score.press_rms_mm;
  c.press_orientation_rms_deg = score.press_orientation_rms_deg;
  if (score.leverage_one)
    c.message += "; a configuration alone determines a parameter (leverage 1)";
}

ModelSelection selectModel(const KinematicModel& model, const MeasurementSet& data,
                           const std::vector<int>& candidates, const ModelSelectionOptions& options,
                           const Eigen::VectorXd& initial_error) {
  options.validate();
  const Eigen::VectorXd start =
      initial_error.size() == 0 ? Eigen::VectorXd::Zero(parameterCount(model)) : initial_error;
  ModelSelection s;
  s.measurement_count = data.size();
  s.paper_threshold = options.analysis.condition_threshold;
  s.rule = options.rule;
  const std::vector<int> group_of = configurationGroups(data);
  s.group_count = groupCount(group_of);
  s.path = eliminationPath(model, data, candidates, options, start);
  Eigen::VectorXd largest_start = start;
  if (options.reanalyze_at_estimate && !s.path.candidates.empty()) {
    const int first = removalsFor(s.path, options.redundancy_condition);
    const CalibrationResult largest =
        calibrate(model, data, prefixSet(s.path, first), solverFor(options), start);
    if (largest.usable()) {
      s.path = eliminationPath(model, data, candidates, options, largest.error);
      largest_start = largest.error;
      const int again = removalsFor(s.path, options.redundancy_condition);
      for (int j = 0; j < again; ++j) {
        const int k = s.path.steps[static_cast<size_t>(j)].parameter;
        largest_start[k] = start[k];
      }
    }
  }
  fitCandidates(model, data, group_of, options, start, largest_start, s);
  choose(s, options);
  compareWithPaper(s);
  s.ok = s.chosen >= 0;
  s.message = describeChoice(s);
  return s;
}

void addExactLeaveOneOut(const KinematicModel& model, const MeasurementSet& data,
                         const ModelSelectionOptions& options, const std::vector<int>& which,
                         ModelSelection* selection, const Eigen::VectorXd& initial_error) {
  const SolverOptions solver = solverFor(options);
  const Eigen::VectorXd start =
      initial_error.size() == 0 ? Eigen::VectorXd::Zero(parameterCount(model)) : initial_error;
  CrossValidationOptions loo;
  loo.scheme = CrossValidationScheme::kLeaveOneOut;
  for (int index : which) {
    if (index < 0 || index >= static_cast<int>(selection->candidates.size())) continue;
    CandidateModel& c = selection->candidates[static_cast<size_t>(index)];
    const std::vector<int> parameters = c.parameters;
    SolverOptions candidate_solver = solver;
    candidate_solver.prior_sigma = solverPrior(c, selection->noise_factor);
    const FitFunction fit = [&model, parameters, solver = candidate_solver,
                             start](const MeasurementSet& training) {
      FittedModel fitted;
      fitted.model = model;
      const CalibrationResult r = calibrate(model, training, parameters, solver, start);
      fitted.ok = r.usable();
      fitted.message = r.message;
      fitted.error = fitted.ok ? r.error : start;
      return fitted;
    };
    const CrossValidationResult cv = crossValidate(data, loo, fit);
    c.exact_loo_rms_mm = cv.status == CrossValidationStatus::kOk ? cv.after.rms_mm : kNaN;
  }
}

std::string ModelSelection::briefReport(const KinematicModel& model) const {
  std::string out = "parameter set chosen by cross-validation: " + message + "\n";
  const auto list = [&](const char* label, const std::vector<int>& indices) {
    if (indices.empty()) return;
    out += std::string("  ") + label + ":";
    const CandidateModel& from = candidates[static_cast<size_t>(label[0] == 'a' ? chosen : paper)];
    for (int k : indices) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      out += fmt::format(" {} {:+.4g} +- {:.2g} {};", t.parameter_name, from.error[k],
                         from.standard_error[k], parameterUnit(t.motion));
    }
    out += "\n";
  };
  if (ok) {
    list("added against the paper's rule", added_vs_paper);
    list("removed against the paper's rule (values of the paper's fit)", removed_vs_paper);
  }
  return out;
}

namespace {

/// True when the candidates were scored on orientations too (6-D measurements).
bool scoredOrientations(const ModelSelection& s) {
  for (const CandidateModel& c : s.candidates) {
    if (std::isfinite(c.press_orientation_rms_deg) && c.press_orientation_rms_deg > 0.0) {
      return true;
    }
  }
  return false;
}

/// The candidate with the lowest estimated held-out position error, or -1.
int lowestPositionError(const ModelSelection& s) {
  int lowest = -1;
  for (size_t i = 0; i < s.candidates.size(); ++i) {
    const CandidateModel& c = s.candidates[i];
    if (!c.ok || !std::isfinite(c.press_rms_mm)) continue;
    if (lowest < 0 || c.press_rms_mm < s.candidates[static_cast<size_t>(lowest)].press_rms_mm) {
      lowest = static_cast<int>(i);
    }
  }
  return lowest;
}

std::string heldOutText(const CandidateModel& c, bool orientations) {
  std::string text = fmt::format("{:.4f} mm", c.press_rms_mm);
  if (orientations) text += fmt::format(", {:.4f} deg", c.press_orientation_rms_deg);
  return text;
}

}  // namespace

std::string ModelSelection::whyText() const {
  if (chosen < 0) return "";
  const bool orientations = scoredOrientations(*this);
  const CandidateModel& c = candidates[static_cast<size_t>(chosen)];
  std::string text = fmt::format(
      "why: {} has the lowest estimated held-out loss, {:.4g} sigma^2 (held out {}){}",
      candidateName(c), c.criterion, heldOutText(c, orientations),
      orientations ? "; the loss weighs positions and orientations by their sigmas" : "");
  const int position_best = lowestPositionError(*this);
  if (position_best >= 0 && position_best != chosen &&
      candidates[static_cast<size_t>(position_best)].press_rms_mm < c.press_rms_mm) {
    const CandidateModel& p = candidates[static_cast<size_t>(position_best)];
    text += fmt::format("; {} predicts positions better ({}) but its loss is {:.4g} sigma^2{}",
                        candidateName(p), heldOutText(p, orientations), p.criterion,
                        orientations ? ": it predicts the orientations worse" : "");
  }
  return text + "\n";
}

std::string ModelSelection::curveText() const {
  const bool orientations = scoredOrientations(*this);
  std::string out = fmt::format(
      "estimated held-out error by number of parameters (leave one configuration out, {} "
      "configurations of {} measurements; prior: its width as a multiple of the tolerance; "
      "loss: the mean squared held-out residual over its sigma{}, which the choice minimises; "
      "measurements in units of {:.3g} x their stated sigma):\n",
      group_count, measurement_count, orientations ? ", positions and orientations together" : "",
      noise_factor);
  out += fmt::format("  {:>6} {:>7} {:>10} {:>12} {:>14}{} {:>14} {:>12}  {}\n", "params",
                     "prior", "k(J)", "fitted mm", "held-out mm",
                     orientations ? fmt::format(" {:>14}", "held-out deg") : "", "loss sigma^2",
                     "exact LOO mm", "");
  for (size_t i = 0; i < candidates.size(); ++i) {
    const CandidateModel& c = candidates[i];
    std::string marks;
    if (static_cast<int>(i) == chosen) marks += " chosen";
    if (static_cast<int>(i) == best) marks += " (lowest loss)";
    if (static_cast<int>(i) == paper) marks += fmt::format(" paper (k <= {:g})", paper_threshold);
    out += fmt::format(
        "  {:>6} {:>7} {:>10.3g} {:>12.4f} {:>14.4f}{} {:>14.4g} {:>12}  {}\n",
        c.parameters.size(), isPrior(c) ? fmt::format("x{:g}", c.prior_scale) : std::string("-"),
        c.condition, c.fitted_rms_mm, c.press_rms_mm,
        orientations ? fmt::format(" {:>14.4f}", c.press_orientation_rms_deg) : "", c.criterion,
        std::isfinite(c.exact_loo_rms_mm) ? fmt::format("{:.4f}", c.exact_loo_rms_mm)
                                          : std::string("-"),
        marks);
  }
  return out + whyText();
}

nlohmann::json toJson(const ModelSelection& s, const KinematicModel& model) {
  const std::vector<std::string> names = parameterNames(model);
  nlohmann::json candidates = nlohmann::json::array();
  for (const CandidateModel& c : s.candidates) {
    nlohmann::json set = nlohmann::json::array();
    for (int k : c.parameters) set.push_back(names[static_cast<size_t>(k)]);
    candidates.push_back(
        {{"parameter_count", c.parameters.size()},
         {"prior_scale",
          c.prior_scale > 0.0 ? nlohmann::json(c.prior_scale) : nlohmann::json(nullptr)},
         {"effective_parameters", c.effective_parameters},
         {"parameters", set},
         {"condition", finiteOrNull(c.condition)},
         {"ok", c.ok},
         {"message", c.message},
         {"fitted_rms_mm", c.fitted_rms_mm},
         {"estimated_held_out_rms_mm", finiteOrNull(c.press_rms_mm)},
         {"estimated_held_out_orientation_rms_deg", finiteOrNull(c.press_orientation_rms_deg)},
         {"criterion_sigma2", finiteOrNull(c.criterion)},
         {"criterion_standard_error_sigma2", finiteOrNull(c.criterion_standard_error)},
         {"exact_loo_rms_mm", finiteOrNull(c.exact_loo_rms_mm)}});
  }
  const auto changed = [&](const std::vector<int>& indices, int from) {
    nlohmann::json out = nlohmann::json::array();
    if (from < 0) return out;
    const CandidateModel& c = s.candidates[static_cast<size_t>(from)];
    for (int k : indices) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      out.push_back({{"name", t.parameter_name},
                     {"value", c.error[k]},
                     {"standard_error", c.standard_error[k]},
                     {"unit", parameterUnit(t.motion)}});
    }
    return out;
  };
  return {{"rule", ruleText(s.rule)},
          {"estimate", "block PRESS: (I - H_gg)^-1 r_g on the weighted hat matrix at each fit"},
          {"ok", s.ok},
          {"message", s.message},
          {"measurement_count", s.measurement_count},
          {"group_count", s.group_count},
          {"paper_threshold", s.paper_threshold},
          {"noise_factor", s.noise_factor},
          {"best", s.best},
          {"chosen", s.chosen},
          {"paper", s.paper},
          {"candidates", candidates},
          {"added_vs_paper", changed(s.added_vs_paper, s.chosen)},
          {"removed_vs_paper", changed(s.removed_vs_paper, s.paper)}};
}

}  // namespace kincal
