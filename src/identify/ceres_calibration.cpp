#include "kincal/identify/ceres_calibration.hpp"

#include "kincal/input_error.hpp"

#ifdef KINCAL_HAVE_CERES

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "detail/chain_kernel.hpp"
#include "identify/detail/problem_setup.hpp"
#include "identify/detail/residual_statistics.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/jacobian.hpp"

namespace kincal {
namespace {

// The parameter point Ceres evaluates at, shared by all residual blocks: the trigonometry of
// every transform's constant part is done once per point, in PrepareForEvaluation, as
// kincal's own solver does once per iteration. Residual blocks only read it.
class ChainPoint : public ceres::EvaluationCallback {
 public:
  ChainPoint(const KinematicModel& model, const MeasurementSet& data,
             const std::vector<int>& parameters, const Eigen::VectorXd& start_error,
             const double* x)
      : kernel_(model, parameters),
        terms_(kernel_, configurations(data)),
        constants_(kernel_),
        parameters_(parameters),
        error_(start_error),
        x_(x) {
    update();
  }

  void PrepareForEvaluation(bool /*evaluate_jacobians*/, bool new_evaluation_point) override {
    if (new_evaluation_point) update();
  }

  /// Parameter errors (size parameterCount) at `x`.
  const Eigen::VectorXd& error() const { return error_; }
  const detail::ChainKernel& kernel() const { return kernel_; }
  const detail::ChainConstants& constants() const { return constants_; }
  const double* terms(size_t pose) const { return terms_.of(pose); }

  /// Re-reads x (the free parameters, in Ceres's parameter block).
  void update() {
    for (size_t c = 0; c < parameters_.size(); ++c) error_[parameters_[c]] = x_[c];
    constants_.set(kernel_, error_);
    terms_.update(kernel_, error_);
  }

 private:
  detail::ChainKernel kernel_;
  detail::PoseTerms terms_;
  detail::ChainConstants constants_;
  std::vector<int> parameters_;
  Eigen::VectorXd error_;
  const double* x_;
};

// One pose, the textbook way: poseJacobian at the full parameter vector (the fixed parameters
// at their start values, the free ones from Ceres's block), and the free columns copied to
// Ceres's row-major 3 x p Jacobian.
class PoseJacobianResidual : public ceres::CostFunction {
 public:
  PoseJacobianResidual(const KinematicModel& model, const Measurement& measurement,
                       const std::vector<int>& parameters, const Eigen::VectorXd& start_error)
      : model_(model),
        measurement_(measurement),
        parameters_(parameters),
        start_error_(start_error) {
    set_num_residuals(3);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(parameters.size()));
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Eigen::VectorXd error = start_error_;
    for (size_t c = 0; c < parameters_.size(); ++c) error[parameters_[c]] = x[0][c];
    Eigen::Vector3d p;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::MatrixXd J(3, parameterCount(model_));
      p = poseJacobian(model_, measurement_.q, error, Rows::kPosition, J).translation();
      const size_t free = parameters_.size();
      for (size_t c = 0; c < free; ++c) {
        for (int r = 0; r < 3; ++r) jacobians[0][r * free + c] = J(r, parameters_[c]);
      }
    } else {
      p = forwardKinematics(model_, measurement_.q, error).translation();
    }
    for (int r = 0; r < 3; ++r) residuals[r] = p[r] - measurement_.p_world_tcp_mm[r];
    return std::isfinite(residuals[0]) && std::isfinite(residuals[1]) &&
           std::isfinite(residuals[2]);
  }

 private:
  const KinematicModel& model_;
  const Measurement& measurement_;
  const std::vector<int>& parameters_;
  const Eigen::VectorXd& start_error_;
};

// One pose from the shared point: residual B(q_i, p) - M_i (mm), Jacobian dB/dp of the free
// parameters (row-major 3 x p, as Ceres wants it).
class PoseResidual : public ceres::CostFunction {
 public:
  PoseResidual(const ChainPoint& point, size_t pose, const Eigen::Vector3d& measured_mm,
               int free_count)
      : point_(point), pose_(pose), measured_mm_(measured_mm) {
    set_num_residuals(3);
    mutable_parameter_block_sizes()->push_back(free_count);
  }

  bool Evaluate(double const* const* /*parameters*/, double* residuals,
                double** jacobians) const override {
    const detail::ChainKernel& kernel = point_.kernel();
    Eigen::Vector3d p;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      constexpr int kOnStack = 64;
      double stack_scratch[6 * kOnStack];
      std::vector<double> heap_scratch;
      double* scratch = stack_scratch;
      if (kernel.scratchSize() > 6 * kOnStack) {
        heap_scratch.resize(kernel.scratchSize());
        scratch = heap_scratch.data();
      }
      p = detail::chainPositionAndJacobian(kernel, point_.constants(), point_.terms(pose_),
                                           jacobians[0], kernel.freeCount(), 1, scratch);
    } else {
      p = detail::chainPosition(kernel, point_.constants(), point_.terms(pose_));
    }
    for (int r = 0; r < 3; ++r) residuals[r] = p[r] - measured_mm_[r];
    return std::isfinite(residuals[0]) && std::isfinite(residuals[1]) &&
           std::isfinite(residuals[2]);
  }

 private:
  const ChainPoint& point_;
  size_t pose_;
  Eigen::Vector3d measured_mm_;
};

// Statistics of the residual norms at the current parameters (mm).
ErrorStatistics statisticsAt(const ChainPoint& point, const MeasurementSet& data,
                             std::vector<double>& norms, std::vector<double>& scratch) {
  for (size_t i = 0; i < data.measurements.size(); ++i) {
    const Eigen::Vector3d p =
        detail::chainPosition(point.kernel(), point.constants(), point.terms(i));
    norms[i] = (data.measurements[i].p_world_tcp_mm - p).norm();
  }
  return detail::statisticsOfNorms(norms.data(), data.size(), scratch.data());
}

// Statistics at the point after each successful Ceres iteration (update_state_every_iteration
// puts it in x); the history is assembled from the solver summary afterwards.
class ErrorRecorder : public ceres::IterationCallback {
 public:
  ErrorRecorder(ChainPoint& point, const MeasurementSet& data)
      : point_(point), data_(data), norms_(data.measurements.size()), scratch_(norms_.size()) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration > 0 && summary.step_is_successful) {
      point_.update();
      errors_.resize(static_cast<size_t>(summary.iteration) + 1);
      recorded_.resize(errors_.size(), false);
      errors_[static_cast<size_t>(summary.iteration)] =
          statisticsAt(point_, data_, norms_, scratch_);
      recorded_[static_cast<size_t>(summary.iteration)] = true;
    }
    return ceres::SOLVER_CONTINUE;
  }

  /// Statistics after iteration `i`, when they were recorded.
  const ErrorStatistics* errorsAfter(int i) const {
    const size_t at = static_cast<size_t>(i);
    return at < recorded_.size() && recorded_[at] ? &errors_[at] : nullptr;
  }

 private:
  ChainPoint& point_;
  const MeasurementSet& data_;
  std::vector<double> norms_, scratch_;
  std::vector<ErrorStatistics> errors_;
  std::vector<bool> recorded_;
};

}  // namespace

bool ceresAvailable() { return true; }

CalibrationResult calibrateWithCeres(const KinematicModel& model, const MeasurementSet& data,
                                     const std::vector<int>& parameters,
                                     const SolverOptions& options,
                                     const Eigen::VectorXd& initial_error) {
  return calibrateWithCeres(model, data, parameters, options, initial_error,
                            CeresEvaluation::kPerBlock);
}

CalibrationResult calibrateWithCeres(const KinematicModel& model, const MeasurementSet& data,
                                     const std::vector<int>& parameters,
                                     const SolverOptions& options,
                                     const Eigen::VectorXd& initial_error,
                                     CeresEvaluation evaluation) {
  CalibrationResult result;
  if (!detail::startCalibration("calibrateWithCeres", model, data, parameters, options,
                                initial_error, &result)) {
    return result;
  }
  if (!isPlainPositionSet(data) || options.loss.loss != RobustLoss::kNone ||
      !model.targets.empty()) {
    detail::refuseProblem(
        "the Ceres comparator solves the paper's problem only (positions of one target, "
        "unit weights, least squares); use kincal's own solver for orientations, weights, "
        "several targets or a robust loss",
        &result);
    return result;
  }

  const int p = static_cast<int>(parameters.size());
  std::vector<double> x(static_cast<size_t>(p));
  for (int c = 0; c < p; ++c) x[static_cast<size_t>(c)] = result.error[parameters[c]];
  ChainPoint point(model, data, parameters, result.error, x.data());

  std::vector<double> norms(data.measurements.size()), scratch(norms.size());
  result.initial = statisticsAt(point, data, norms, scratch);
  double initial_cost = 0.0;
  for (double e : norms) initial_cost += e * e;
  if (!std::isfinite(initial_cost)) {
    detail::refuseProblem(detail::kNonFiniteStart, &result);
    return result;
  }
  result.history.push_back({0, result.initial, initial_cost, 0.0, true});

  const Eigen::VectorXd start_error = result.error;
  ceres::Problem::Options problem_options;
  if (evaluation == CeresEvaluation::kSharedPoint) problem_options.evaluation_callback = &point;
  ceres::Problem problem(problem_options);
  for (size_t i = 0; i < data.measurements.size(); ++i) {
    if (evaluation == CeresEvaluation::kSharedPoint) {
      problem.AddResidualBlock(new PoseResidual(point, i, data.measurements[i].p_world_tcp_mm, p),
                               nullptr, x.data());
    } else {
      problem.AddResidualBlock(
          new PoseJacobianResidual(model, data.measurements[i], parameters, start_error), nullptr,
          x.data());
    }
  }

  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.num_threads = 1;
  solver_options.max_num_iterations = options.max_iterations;
  // Ceres tests the actual relative change of the cost, and below about 1e-12 that is rounding
  // noise: with a smaller tolerance it wanders through up to 15 more rejected steps at the
  // minimum, a number set by rounding luck. kincal's own test uses the predicted decrease, which
  // does not suffer from it. The floor costs no accuracy: the results agree to 1e-6 mm.
  solver_options.function_tolerance = std::max(options.cost_tolerance, 1e-12);
  solver_options.parameter_tolerance = options.step_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.initial_trust_region_radius = 1.0 / options.mu0;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  ErrorRecorder recorder(point, data);
  solver_options.update_state_every_iteration = true;
  solver_options.callbacks.push_back(&recorder);

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);

  point.update();
  result.error = point.error();
  result.final = statisticsAt(point, data, norms, scratch);
  // One record per Ceres iteration, like calibrate's: statistics at the current point (kept
  // through a rejected step), cost |b|^2 and mu = 1 / trust region radius.
  for (const ceres::IterationSummary& s : summary.iterations) {
    if (s.iteration == 0) continue;
    ErrorStatistics errors = result.history.back().errors;
    double cost = result.history.back().cost;
    if (s.step_is_successful) {
      const ErrorStatistics* recorded = recorder.errorsAfter(s.iteration);
      errors = recorded != nullptr ? *recorded : result.final;
      cost = 2.0 * s.cost;
    }
    result.history.push_back(
        {s.iteration, errors, cost, 1.0 / s.trust_region_radius, s.step_is_successful});
  }
  result.iterations = static_cast<int>(result.history.size()) - 1;
  result.message = "Ceres: " + summary.BriefReport();
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
      result.status = SolverStatus::kConverged;
      break;
    case ceres::NO_CONVERGENCE:
      result.status = SolverStatus::kIterationLimit;
      break;
    default:
      result.status = summary.IsSolutionUsable() && result.error.allFinite()
                          ? SolverStatus::kConverged
                          : SolverStatus::kNoProgress;
      if (!summary.IsSolutionUsable()) result.message += " (" + summary.message + ")";
      break;
  }
  return result;
}

}  // namespace kincal

#else  // KINCAL_HAVE_CERES

namespace kincal {

bool ceresAvailable() { return false; }

CalibrationResult calibrateWithCeres(const KinematicModel&, const MeasurementSet&,
                                     const std::vector<int>&, const SolverOptions&,
                                     const Eigen::VectorXd&, CeresEvaluation) {
  throw InputError(
      "kincal was built without Ceres Solver (KINCAL_WITH_CERES=OFF): the ceres "
      "solver is not available");
}

CalibrationResult calibrateWithCeres(const KinematicModel& model, const MeasurementSet& data,
                                     const std::vector<int>& parameters,
                                     const SolverOptions& options,
                                     const Eigen::VectorXd& initial_error) {
  return calibrateWithCeres(model, data, parameters, options, initial_error,
                            CeresEvaluation::kPerBlock);
}

}  // namespace kincal

#endif  // KINCAL_HAVE_CERES
