#include "kincal/campaign/monte_carlo.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

#include "detail/chain_kernel.hpp"
#include "identify/detail/residual_statistics.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/jacobian.hpp"

namespace kincal {

void MonteCarloOptions::validate() const {
  if (trials < 1) throw InputError("Monte Carlo: at least one trial is needed");
  if (poses < 1) throw InputError("Monte Carlo: at least one pose per calibration is needed");
  if (validation_poses < 1) throw InputError("Monte Carlo: at least one validation pose is needed");
  if (threads < 0) throw InputError("Monte Carlo: the number of threads must not be negative");
  if (!(parameter_errors.length_mm >= 0.0) || !(parameter_errors.angle_rad >= 0.0)) {
    throw InputError("Monte Carlo: parameter error bounds must not be negative");
  }
  identifiability.validate();
  solver.validate();
}

std::uint64_t trialSeed(std::uint64_t seed, int trial) {
  // SplitMix64 of the seed advanced by the trial index: consecutive trials get unrelated seeds.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(trial) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

TrialOutcome runTrial(const KinematicModel& model, const MonteCarloOptions& options, int trial) {
  TrialOutcome outcome;
  outcome.trial = trial;
  outcome.seed = trialSeed(options.seed, trial);
  Random rng(outcome.seed);
  const Eigen::VectorXd true_error = drawParameterErrors(model, options.parameter_errors, rng);
  const std::vector<Eigen::VectorXd> poses = randomConfigurations(model, options.poses, rng);
  const MeasurementSet data = simulateMeasurements(model, true_error, poses, options.noise, rng);
  const std::vector<Eigen::VectorXd> validation =
      randomConfigurations(model, options.validation_poses, rng);

  CalibrationResult result;
  if (options.parameters.empty()) {
    // The paper's single stage through the one pipeline: the analysis at the nominal
    // geometry, then the solve.
    CalibrationRunOptions run_options;
    run_options.analysis = options.identifiability;
    run_options.solver = options.solver;
    run_options.reanalyze_at_estimate = false;
    CalibrationRun run =
        runCalibration(model, data, defaultFreeParameters(model), run_options);
    outcome.condition = run.analysis.condition_final;
    outcome.identified = static_cast<int>(run.analysis.identifiable.size());
    result = std::move(run.result);
  } else {
    // A fixed set: no stage to decide.
    outcome.identified = static_cast<int>(options.parameters.size());
    result = calibrate(model, data, options.parameters, options.solver);
  }
  outcome.status = result.status;
  outcome.iterations = result.iterations;
  outcome.fit = result.final;

  // The validation poses against the noise-free true robot: three evaluations of the chain per
  // pose (true, nominal, calibrated) sharing the joints' trigonometry.
  const detail::ChainKernel kernel(model, {});
  // With joint errors the joints' terms depend on the errors too: one set for each.
  const detail::PoseTerms terms(kernel, validation);
  detail::PoseTerms true_terms = terms, calibrated_terms = terms;
  true_terms.update(kernel, true_error);
  calibrated_terms.update(kernel, result.error);
  detail::ChainConstants truth(kernel), nominal(kernel), calibrated(kernel);
  truth.set(kernel, true_error);
  nominal.set(kernel, Eigen::VectorXd());
  calibrated.set(kernel, result.error);
  std::vector<double> before(validation.size()), after(validation.size()),
      scratch(validation.size());
  for (size_t i = 0; i < validation.size(); ++i) {
    const Eigen::Vector3d p_true = detail::chainPosition(kernel, truth, true_terms.of(i));
    before[i] = (p_true - detail::chainPosition(kernel, nominal, terms.of(i))).norm();
    after[i] =
        (p_true - detail::chainPosition(kernel, calibrated, calibrated_terms.of(i))).norm();
  }
  const int count = static_cast<int>(validation.size());
  outcome.before = detail::statisticsOfNorms(before.data(), count, scratch.data());
  outcome.after = result.usable() ? detail::statisticsOfNorms(after.data(), count, scratch.data())
                                  : outcome.before;
  return outcome;
}

MonteCarloResult runMonteCarlo(const KinematicModel& model, const MonteCarloOptions& options) {
  options.validate();
  validateModel(model);
  MonteCarloResult study;
  study.trials.resize(static_cast<size_t>(options.trials));
  int threads = options.threads;
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, options.trials);
  study.threads = threads;

  std::mutex progress_mutex;
  int done = 0;
  std::vector<std::exception_ptr> failures(static_cast<size_t>(threads));
  // A fixed partition of the trial indices: which thread runs a trial changes nothing in it.
  auto work = [&](int t) {
    const int first = static_cast<int>(static_cast<long long>(options.trials) * t / threads);
    const int last = static_cast<int>(static_cast<long long>(options.trials) * (t + 1) / threads);
    try {
      for (int trial = first; trial < last; ++trial) {
        study.trials[static_cast<size_t>(trial)] = runTrial(model, options, trial);
        if (options.progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          options.progress(++done, options.trials);
        }
      }
    } catch (...) {
      failures[static_cast<size_t>(t)] = std::current_exception();
    }
  };
  std::vector<std::thread> workers;
  workers.reserve(static_cast<size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) workers.emplace_back(work, t);
  work(0);
  for (std::thread& worker : workers) worker.join();
  for (const std::exception_ptr& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }

  // Summaries in trial order.
  std::vector<double> before, after;
  double iterations = 0.0;
  for (const TrialOutcome& t : study.trials) {
    const bool usable =
        t.status == SolverStatus::kConverged || t.status == SolverStatus::kIterationLimit;
    if (!usable) continue;
    ++study.usable;
    if (t.status == SolverStatus::kConverged) ++study.converged;
    before.push_back(t.before.mean_mm);
    after.push_back(t.after.mean_mm);
    iterations += t.iterations;
  }
  study.accuracy_before = statisticsOf(before);
  study.accuracy_after = statisticsOf(after);
  study.mean_iterations = study.usable > 0 ? iterations / study.usable : 0.0;
  return study;
}

std::string MonteCarloResult::briefReport() const {
  std::ostringstream out;
  out.precision(4);
  out << trials.size() << " simulated calibrations on " << threads << " thread"
      << (threads == 1 ? "" : "s") << ": " << usable << " usable, " << converged << " converged, "
      << mean_iterations << " iterations on average\n";
  out << "mean error against the true robot (mm), over trials: before " << accuracy_before.mean_mm
      << " (worst " << accuracy_before.max_mm << "), after " << accuracy_after.mean_mm << " (std "
      << accuracy_after.std_mm << ", p95 " << accuracy_after.p95_mm << ", worst "
      << accuracy_after.max_mm << ")\n";
  return out.str();
}

}  // namespace kincal
