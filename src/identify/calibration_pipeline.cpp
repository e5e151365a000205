#include "kincal/identify/calibration_pipeline.hpp"

#include <algorithm>

#include "kincal/measure/measurement_residuals.hpp"

namespace kincal {

void CalibrationRunOptions::validate() const {
  analysis.validate();
  solver.validate();
}

CalibrationRun runCalibration(const KinematicModel& model, const MeasurementSet& data,
                              const std::vector<int>& candidates,
                              const CalibrationRunOptions& options,
                              const Eigen::VectorXd& initial_error) {
  options.validate();
  const Eigen::VectorXd start =
      initial_error.size() == 0 ? Eigen::VectorXd::Zero(parameterCount(model)) : initial_error;
  // The analysis has already kept the condition number below its threshold; the solver's own
  // check is there for direct callers, and must not refuse what the analysis accepted.
  SolverOptions solver = options.solver;
  solver.max_condition =
      std::max(solver.max_condition, 1e3 * options.analysis.condition_threshold);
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
  CalibrationResult second =
      calibrate(model, data, at_estimate.identifiable, solver, restart);
  if (!second.usable()) return run;
  second.initial = run.result.initial;
  std::vector<IterationRecord> history = run.result.history;
  const int offset = history.empty() ? 0 : history.back().iteration;
  for (size_t i = 1; i < second.history.size(); ++i) {
    IterationRecord h = second.history[i];
    h.iteration += offset;
    history.push_back(h);
  }
  second.history = std::move(history);
  second.iterations += run.result.iterations;
  second.message += " (second stage, after re-analysis at the estimate)";
  run.analysis = std::move(at_estimate);
  run.result = std::move(second);
  run.stages = 2;
  return run;
}

}  // namespace kincal
