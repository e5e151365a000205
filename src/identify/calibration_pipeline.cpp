#include "kincal/identify/calibration_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/core.h>

#include "kincal/input_error.hpp"
#include "kincal/measure/measurement_residuals.hpp"

namespace kincal {
namespace {

// The analysis has already kept the condition number below its threshold; the solver's own
// check is there for direct callers, and must not refuse what the analysis accepted.
SolverOptions solverFor(const CalibrationRunOptions& options, double condition_limit) {
  SolverOptions solver = options.solver;
  solver.max_condition = std::max(solver.max_condition, 1e3 * condition_limit);
  return solver;
}

// `second` continues `first`: its history is appended and its iterations counted.
void chainStages(const CalibrationResult& first, CalibrationResult& second) {
  second.initial = first.initial;
  std::vector<IterationRecord> history = first.history;
  const int offset = history.empty() ? 0 : history.back().iteration;
  for (size_t i = 1; i < second.history.size(); ++i) {
    IterationRecord h = second.history[i];
    h.iteration += offset;
    history.push_back(h);
  }
  second.history = std::move(history);
  second.iterations += first.iterations;
}

// The paper's rule: analysis, solve, and optionally re-analysis at the estimate and re-solve.
CalibrationRun runPaperRule(const KinematicModel& model, const MeasurementSet& data,
                            const std::vector<int>& candidates,
                            const CalibrationRunOptions& options, const Eigen::VectorXd& start) {
  const SolverOptions solver = solverFor(options, options.analysis.condition_threshold);
  CalibrationRun run;
  run.nominal_analysis = analyzeIdentifiability(model, weightedJacobian(model, data, start),
                                                candidates, options.analysis);
  run.analysis = run.nominal_analysis;
  run.result = calibrate(model, data, run.analysis.identifiable, solver, start);
  if (!options.reanalyze_at_estimate || !run.result.usable()) return run;

  IdentifiabilityResult at_estimate = analyzeIdentifiability(
      model, weightedJacobian(model, data, run.result.error), candidates, options.analysis);
  if (at_estimate.identifiable == run.analysis.identifiable) return run;
  // Parameters dropped by the second analysis go back to their starting values: they are
  // solved from the start again, with the set the estimate's geometry supports.
  Eigen::VectorXd restart = run.result.error;
  for (int k : at_estimate.removed) restart[k] = start[k];
  CalibrationResult second = calibrate(model, data, at_estimate.identifiable, solver, restart);
  if (!second.usable()) return run;
  chainStages(run.result, second);
  second.message += " (second stage, after re-analysis at the estimate)";
  run.analysis = std::move(at_estimate);
  run.result = std::move(second);
  run.stages = 2;
  return run;
}

// The elimination path cut after `removed` steps: the analysis of the chosen set.
IdentifiabilityResult cutPath(const IdentifiabilityResult& path, const CandidateModel& chosen) {
  IdentifiabilityResult out = path;
  out.steps.resize(static_cast<size_t>(chosen.removed));
  out.removed.resize(static_cast<size_t>(chosen.removed));
  out.identifiable = chosen.parameters;
  out.condition_final = chosen.condition;
  out.reached_threshold = true;
  char condition[32];
  std::snprintf(condition, sizeof condition, "%.3g", chosen.condition);
  out.message = std::to_string(chosen.parameters.size()) + " of " +
                std::to_string(path.candidates.size()) +
                " parameters chosen by cross-validation from " + std::to_string(path.equations) +
                " equations; k(J) " + condition;
  return out;
}

// The joint error families with a coefficient among `candidates`, in the model's order.
std::vector<JointErrorFamily> familiesAmong(const KinematicModel& model,
                                            const std::vector<int>& candidates) {
  std::vector<JointErrorFamily> out;
  for (JointErrorFamily family : jointErrorFamilies(model)) {
    for (int k : jointErrorParameters(model, family)) {
      if (std::find(candidates.begin(), candidates.end(), k) != candidates.end()) {
        out.push_back(family);
        break;
      }
    }
  }
  return out;
}

// Cross-validated choice of the set, then the chosen set solved from the start.
CalibrationRun runSelection(const KinematicModel& model, const MeasurementSet& data,
                            const std::vector<int>& candidates,
                            const CalibrationRunOptions& options, const Eigen::VectorXd& start) {
  const ModelSelectionOptions selection_options = selectionOptions(model, options);
  CalibrationRun run;
  if (options.choose_joint_error_families && !familiesAmong(model, candidates).empty()) {
    JointErrorSelection chosen = selectJointErrorFamilies(
        model, data, candidates, selection_options, start, options.family_standard_errors);
    run.selection = std::move(chosen.selection);
    run.joint_error_families = chosen.kept;
    run.family_trials = std::move(chosen.trials);
  } else {
    run.selection = selectModel(model, data, candidates, selection_options, start);
    run.joint_error_families = familiesAmong(model, candidates);
  }
  const ModelSelection& s = *run.selection;
  if (!s.ok) {
    run.analysis = s.path;
    run.nominal_analysis = s.path;
    run.result.status = SolverStatus::kInvalidProblem;
    run.result.message = "no parameter set could be chosen: " + s.message;
    run.result.error = start;
    return run;
  }
  const CandidateModel& chosen = s.candidates[static_cast<size_t>(s.chosen)];
  run.analysis = cutPath(s.path, chosen);
  run.nominal_analysis = run.analysis;
  SolverOptions solver = solverFor(options, options.redundancy_condition);
  solver.prior_sigma = solverPrior(chosen, s.noise_factor);
  run.result = calibrate(model, data, chosen.parameters, solver, start);
  if (!run.result.usable()) {
    // Solved from the start it failed; the selection's fit (warm-started) did not.
    CalibrationResult warm = calibrate(model, data, chosen.parameters, solver, chosen.error);
    if (warm.usable()) {
      chainStages(run.result, warm);
      run.result = std::move(warm);
    }
  }
  if (!chosen.prior_sigma.empty()) {
    // The prior itself, for the posterior (whose noise estimate from the residuals is s again).
    run.result.prior_sigma =
        Eigen::Map<const Eigen::VectorXd>(chosen.prior_sigma.data(), parameterCount(model));
    run.result.message += fmt::format(
        " (maximum a posteriori, Gaussian prior {:g} x the tolerance on every parameter; noise "
        "{:.3g} times the stated)",
        chosen.prior_scale, s.noise_factor);
  }
  return run;
}

// The factor s on the stated standard deviations of the measurements, from the residuals of
// the least-squares fit of every identifiable parameter: s^2 = |b_w|^2 / (rows - p); 1 when it
// cannot be had. The largest model leaves no real error in its residuals; a smaller one (the
// paper's set) would count the errors it left out as noise, and the prior would then outweigh
// the data exactly where they are right.
double noiseFactor(const MeasurementSet& data, const CalibrationResult& largest) {
  const int dof = residualRows(data) - static_cast<int>(largest.parameters.size());
  if (!largest.usable() || dof <= 0) return 1.0;
  double sum = 0.0;
  for (double w : largest.weighted_squared_residuals) sum += w;
  const double factor = std::sqrt(sum / dof);
  return factor > 0.0 && std::isfinite(factor) ? factor : 1.0;
}

// The maximum-a-posteriori fit: the exact redundancies removed (the elimination loop run to
// the redundancy threshold, at the estimate of the largest fit), every other candidate fitted
// with the prior. The prior weighs against the measurements in their stated standard
// deviations; when those are off (the 1 mm default for a 0.02 mm instrument) the balance would
// be wrong, so the measured rows are counted in units of the noise the largest least-squares
// fit finds: the prior enters as sigma_k / s.
CalibrationRun runPrior(const KinematicModel& model, const MeasurementSet& data,
                        const std::vector<int>& candidates, const CalibrationRunOptions& options,
                        const Eigen::VectorXd& start) {
  // The least-squares fit of every identifiable parameter: the paper's rule run to the
  // redundancy threshold, with its analysis again at the estimate (at the nominal geometry a
  // parameter can look exactly redundant that the real robot's geometry makes identifiable).
  CalibrationRunOptions largest_options = options;
  largest_options.analysis.condition_threshold = options.redundancy_condition;
  CalibrationRun run = runPaperRule(model, data, candidates, largest_options, start);
  const double factor = noiseFactor(data, run.result);
  std::vector<double> prior =
      priorSigmas(model, options.prior_length_sigma_mm, options.prior_angle_sigma_rad);
  widenForRedundancies(run.analysis.steps, prior);
  SolverOptions solver = solverFor(options, options.redundancy_condition);
  solver.prior_sigma = prior;
  for (double& sigma : solver.prior_sigma) sigma /= factor;
  run.result = calibrate(model, data, run.analysis.identifiable, solver, start);
  // The prior itself, for the posterior (whose noise estimate from the residuals is s again).
  run.result.prior_sigma = Eigen::Map<const Eigen::VectorXd>(prior.data(), parameterCount(model));
  char text[96];
  std::snprintf(text, sizeof text,
                " (maximum a posteriori, Gaussian prior on every parameter; noise %.3g times "
                "the stated)",
                factor);
  run.result.message += text;
  return run;
}

}  // namespace

ModelSelectionOptions selectionOptions(const KinematicModel& model,
                                       const CalibrationRunOptions& options) {
  ModelSelectionOptions selection;
  selection.analysis = options.analysis;
  selection.solver = options.solver;
  selection.redundancy_condition =
      std::max(options.redundancy_condition, 10.0 * options.analysis.condition_threshold);
  selection.reanalyze_at_estimate = options.reanalyze_at_estimate;
  selection.curve = options.selection_curve;
  if (options.prior_candidates) {
    selection.prior_sigma =
        priorSigmas(model, options.prior_length_sigma_mm, options.prior_angle_sigma_rad);
  }
  return selection;
}

std::string tooFewEquations(const MeasurementSet& data, size_t candidate_count) {
  const DistinctPoses distinct = distinctPoses(data);
  if (distinct.equations >= static_cast<int>(candidate_count)) return "";
  const std::string what =
      distinct.poses == data.size()
          ? fmt::format("{} poses give {} equations", distinct.poses, distinct.equations)
          : fmt::format("{} measurements at only {} distinct pose{} give {} equations",
                        data.size(), distinct.poses, distinct.poses == 1 ? "" : "s",
                        distinct.equations);
  return fmt::format(
      "{}, fewer than the {} candidate parameters; measure at least {} different poses (the "
      "paper recommends 2 to 3 times as many equations as parameters)",
      what, candidate_count, (candidate_count + 2) / 3);
}

std::string parameterSelectionName(ParameterSelection selection) {
  switch (selection) {
    case ParameterSelection::kPaper:
      return "paper";
    case ParameterSelection::kCrossValidation:
      return "cv";
    case ParameterSelection::kPrior:
      return "prior";
  }
  return "?";
}

bool parseParameterSelection(const std::string& text, ParameterSelection* out) {
  if (text == "paper") {
    *out = ParameterSelection::kPaper;
  } else if (text == "cv") {
    *out = ParameterSelection::kCrossValidation;
  } else if (text == "prior") {
    *out = ParameterSelection::kPrior;
  } else {
    return false;
  }
  return true;
}

void CalibrationRunOptions::validate() const {
  analysis.validate();
  solver.validate();
  if (!(family_standard_errors >= 0.0 && std::isfinite(family_standard_errors))) {
    throw InputError("the standard errors a joint error family must gain by must be >= 0");
  }
  if (!(redundancy_condition > 1.0)) {
    throw InputError("the redundancy condition number must be above 1");
  }
  if (!(prior_length_sigma_mm > 0.0 && std::isfinite(prior_length_sigma_mm) &&
        prior_angle_sigma_rad > 0.0 && std::isfinite(prior_angle_sigma_rad))) {
    throw InputError("the prior's standard deviations must be positive and finite");
  }
}

CalibrationRun runCalibration(const KinematicModel& model, const MeasurementSet& data,
                              const std::vector<int>& candidates,
                              const CalibrationRunOptions& options,
                              const Eigen::VectorXd& initial_error) {
  options.validate();
  const Eigen::VectorXd start =
      initial_error.size() == 0 ? Eigen::VectorXd::Zero(parameterCount(model)) : initial_error;
  if (options.selection == ParameterSelection::kCrossValidation) {
    return runSelection(model, data, candidates, options, start);
  }
  CalibrationRun run = options.selection == ParameterSelection::kPrior
                           ? runPrior(model, data, candidates, options, start)
                           : runPaperRule(model, data, candidates, options, start);
  run.joint_error_families = familiesAmong(model, candidates);
  return run;
}

}  // namespace kincal
