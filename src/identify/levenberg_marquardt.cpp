#include "kincal/identify/levenberg_marquardt.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

#include "detail/chain_kernel.hpp"
#include "identify/detail/levenberg_marquardt_loop.hpp"
#include "identify/detail/problem_setup.hpp"
#include "identify/detail/residual_statistics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/measure/robust_loss.hpp"

namespace kincal {
namespace {

// The normal equations J^T W J, J^T W b of the free parameters, built measurement by
// measurement in blocks, and the residuals alone. W holds the inverse variances of the
// components and the robust weights rho'(s). Everything is sized once, at construction:
// evaluating allocates nothing.
class NormalEquations {
 public:
  NormalEquations(const KinematicModel& model, const MeasurementSet& data,
                  const std::vector<int>& parameters, const RobustLossSpec& loss)
      : data_(data),
        loss_(loss),
        kernel_(model, parameters),
        terms_(kernel_, configurations(data)),
        constants_(kernel_),
        plain_(isPlainPositionSet(data) && loss.loss == RobustLoss::kNone && !kernel_.hasTargets()),
        max_rows_(hasOrientation(data) ? 6 : 3),
        p_(static_cast<Eigen::Index>(parameters.size())),
        block_poses_(std::min(kBlockPoses, std::max(data.size(), 1))),
        J_block_(max_rows_ * block_poses_, p_),
        b_block_(max_rows_ * block_poses_),
        scratch_(kernel_.scratchSize()) {}

  /// Sets the parameter errors (size parameterCount) at which to evaluate.
  void setError(const Eigen::VectorXd& error) {
    constants_.set(kernel_, error);
    terms_.update(kernel_, error);
  }

  /// J^T W J (lower triangle) and J^T W b of the unscaled free-parameter Jacobian at the
  /// current errors, the norm of each measurement's position error (mm) in `norms` and its
  /// squared weighted residual in `weighted`. Returns the cost sum rho(s) (sigma^2; mm^2 for
  /// the paper's problem).
  double normalEquations(Eigen::MatrixXd& JtJ, Eigen::VectorXd& Jtb, double* norms,
                         double* weighted) {
    JtJ.setZero();
    Jtb.setZero();
    double cost = 0.0;
    for (int first = 0; first < data_.size(); first += block_poses_) {
      const int count = std::min(block_poses_, data_.size() - first);
      Eigen::Index rows = 0;
      for (int k = 0; k < count; ++k) {
        const int i = first + k;
        const Measurement& m = data_.measurements[static_cast<size_t>(i)];
        double* J = J_block_.data() + rows;
        const Eigen::Index stride = J_block_.outerStride();
        if (plain_) {
          const Eigen::Vector3d p = detail::chainPositionAndJacobian(
              kernel_, constants_, terms_.of(i), J, 1, stride, scratch_.data());
          const Eigen::Vector3d b = m.p_world_tcp_mm - p;
          b_block_.segment<3>(rows) = b;
          const double squared = b.squaredNorm();
          norms[i] = std::sqrt(squared);
          weighted[i] = squared;
          cost += squared;
          rows += 3;
          continue;
        }
        const int r = m.rows();
        detail::Frame frame;
        if (m.has_orientation) {
          frame = detail::chainFrameAndJacobian<true>(kernel_, constants_, terms_.of(i), m.target,
                                                      J, 1, stride, scratch_.data());
          const Eigen::Vector3d w = orientationError(m.R_world_tcp, frame.R);
          b_block_.segment<3>(rows + 3) = w;
          // The residual is log(R_M R^T): its exact derivative, column by column.
          const Eigen::Matrix3d D = orientationErrorJacobian(w);
          for (Eigen::Index c = 0; c < p_; ++c) {
            const Eigen::Vector3d column = J_block_.block<3, 1>(rows + 3, c);
            J_block_.block<3, 1>(rows + 3, c) = D * column;
          }
        } else {
          frame = detail::chainFrameAndJacobian<false>(kernel_, constants_, terms_.of(i), m.target,
                                                       J, 1, stride, scratch_.data());
        }
        const Eigen::Vector3d b = m.p_world_tcp_mm - frame.o;
        b_block_.segment<3>(rows) = b;
        norms[i] = b.norm();
        // Whitening: each row divided by its standard deviation.
        double squared = 0.0;
        for (int c = 0; c < r; ++c) {
          const double inverse_sigma = 1.0 / m.sigma(c);
          b_block_[rows + c] *= inverse_sigma;
          J_block_.row(rows + c) *= inverse_sigma;
          squared += b_block_[rows + c] * b_block_[rows + c];
        }
        weighted[i] = squared;
        cost += robustCost(loss_, squared);
        const double weight = robustWeight(loss_, squared);
        if (weight != 1.0) {
          const double root = std::sqrt(weight);
          b_block_.segment(rows, r) *= root;
          J_block_.middleRows(rows, r) *= root;
        }
        rows += r;
      }
      // A rank-`rows` update: the blocked product keeps the few hundred flops per pose in
      // registers instead of reloading J^T J for every pose.
      JtJ.selfadjointView<Eigen::Lower>().rankUpdate(J_block_.topRows(rows).transpose());
      Jtb.noalias() += J_block_.topRows(rows).transpose() * b_block_.head(rows);
    }
    return cost;
  }

 private:
  static constexpr int kBlockPoses = 32;
  const MeasurementSet& data_;
  RobustLossSpec loss_;
  detail::ChainKernel kernel_;
  detail::PoseTerms terms_;
  detail::ChainConstants constants_;
  bool plain_;
  int max_rows_;
  Eigen::Index p_;
  int block_poses_;
  Eigen::MatrixXd J_block_;
  Eigen::VectorXd b_block_;
  std::vector<double> scratch_;
};

// Condition number of the column-scaled Jacobian, from the pivots of the Cholesky
// factorisation of its normal matrix, and, when it exceeds `max_condition`, the parameters of
// the direction the data do not determine. Runs once, before the iterations.
std::string describeRankDeficiency(const Eigen::MatrixXd& JtJ_lower,
                                   const std::vector<int>& parameters,
                                   const std::vector<std::string>& names, double max_condition,
                                   double* condition) {
  const Eigen::Index p = JtJ_lower.rows();
  Eigen::MatrixXd normal = JtJ_lower.selfadjointView<Eigen::Lower>();
  Eigen::VectorXd inverse_norm(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    inverse_norm[j] = normal(j, j) > 0.0 ? 1.0 / std::sqrt(normal(j, j)) : 0.0;
  }
  std::string zero;
  for (Eigen::Index j = 0; j < p; ++j) {
    if (inverse_norm[j] == 0.0) zero += (zero.empty() ? "" : ", ") + names[parameters[j]];
  }
  if (!zero.empty()) {
    *condition = std::numeric_limits<double>::infinity();
    return "the data do not depend on " + zero +
           " at all (a zero Jacobian column); fix it, or let the identifiability analysis "
           "choose the parameters";
  }
  normal = inverse_norm.asDiagonal() * normal * inverse_norm.asDiagonal();
  Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
  const Eigen::VectorXd pivots = ldlt.vectorD();
  const double largest = pivots.cwiseAbs().maxCoeff();
  const double smallest = pivots.minCoeff();
  *condition =
      smallest > 0.0 ? std::sqrt(largest / smallest) : std::numeric_limits<double>::infinity();
  if (*condition <= max_condition) return "";
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normal);
  const Eigen::VectorXd direction = eigen.eigenvectors().col(0);
  const double biggest = direction.cwiseAbs().maxCoeff();
  std::vector<std::pair<double, int>> involved;
  for (Eigen::Index j = 0; j < p; ++j) {
    if (std::abs(direction[j]) >= 0.2 * biggest) {
      involved.emplace_back(-std::abs(direction[j]), static_cast<int>(j));
    }
  }
  std::sort(involved.begin(), involved.end());
  std::string list;
  for (const auto& [weight, j] : involved) {
    list += (list.empty() ? "" : ", ") + names[parameters[static_cast<size_t>(j)]];
  }
  std::ostringstream message;
  message.precision(3);
  message << "the problem is " << (std::isfinite(*condition) ? "ill-conditioned" : "rank-deficient")
          << " (condition number of the scaled Jacobian " << *condition << ", above "
          << max_condition << "): the data do not separate " << list
          << "; fix some of them, add poses that move them apart, or let the identifiability "
             "analysis choose the parameters";
  return message.str();
}

// The prior's rows x_k / sigma_k (target 0), added to the normal equations of the free
// parameters at `error`: diag(1 / sigma^2) to J^T W J and -x / sigma^2 to J^T W b. Returns
// their cost sum (x_k / sigma_k)^2. Allocates nothing.
double addPrior(const std::vector<double>& prior_sigma, const std::vector<int>& parameters,
                const Eigen::VectorXd& error, Eigen::MatrixXd& JtJ, Eigen::VectorXd& Jtb) {
  double cost = 0.0;
  for (size_t c = 0; c < parameters.size(); ++c) {
    const Eigen::Index i = static_cast<Eigen::Index>(c);
    const double sigma = prior_sigma[static_cast<size_t>(parameters[c])];
    const double inverse_variance = 1.0 / (sigma * sigma);
    const double x = error[parameters[c]];
    JtJ(i, i) += inverse_variance;
    Jtb[i] -= x * inverse_variance;
    cost += x * x * inverse_variance;
  }
  return cost;
}

// A cost below this per residual row (an RMS of 1e-9 sigma: a nanometre for sigma = 1 mm) is
// rounding: the model fits the data exactly.
constexpr double kRoundingCostPerRow = 1e-18;

// Why the loop stopped; the message is written after the loop, where allocating is fine.
enum class Stop {
  kIterationLimit,
  kGradient,
  kPredicted,
  kDecrease,
  kStep,
  kNoProgress,
  kRounding
};

/// One Levenberg-Marquardt solve (Eq. 15, 16): every buffer of the iterations is allocated by
/// the constructor, so that the loop allocates nothing.
class LevenbergMarquardtRun {
 public:
  LevenbergMarquardtRun(const KinematicModel& model, const MeasurementSet& data,
                        const std::vector<int>& parameters, const SolverOptions& options,
                        CalibrationResult& result)
      : data_(data),
        parameters_(parameters),
        options_(options),
        result_(result),
        poses_(data.size()),
        p_(static_cast<Eigen::Index>(parameters.size())),
        prior_(!options.prior_sigma.empty()),
        equations_(model, data, parameters, options.loss),
        JtJ_(p_, p_),
        trial_JtJ_(p_, p_),
        normal_(Eigen::MatrixXd::Zero(p_, p_)),
        Jtb_(p_),
        trial_Jtb_(p_),
        gradient_(p_),
        dx_(p_),
        normal_dx_(p_),
        x_scaled_(p_),
        trial_error_(parameterCount(model)),
        solver_(p_),
        norms_(static_cast<size_t>(poses_)),
        trial_norms_(norms_.size()),
        scratch_(norms_.size()),
        weighted_(norms_.size()),
        trial_weighted_(norms_.size()) {
    result_.history.reserve(static_cast<size_t>(std::min(options.max_iterations, 4096)) + 1);
  }

  /// The normal equations at the start, checked: false (and the result says why) when they are
  /// not finite or the problem is rank deficient.
  bool start(const std::vector<std::string>& names) {
    equations_.setError(result_.error);
    cost_ = equations_.normalEquations(JtJ_, Jtb_, norms_.data(), weighted_.data());
    if (prior_) cost_ += addPrior(options_.prior_sigma, parameters_, result_.error, JtJ_, Jtb_);
    if (!std::isfinite(cost_) || !JtJ_.allFinite() || !Jtb_.allFinite()) {
      detail::refuseProblem(detail::kNonFiniteStart, &result_);
      return false;
    }
    const std::string deficiency = describeRankDeficiency(
        JtJ_, parameters_, names, options_.max_condition, &result_.condition);
    if (!deficiency.empty()) {
      result_.status = SolverStatus::kIllConditioned;
      result_.message = deficiency;
      result_.initial = detail::statisticsOfNorms(norms_.data(), poses_, scratch_.data());
      result_.final = result_.initial;
      return false;
    }
    initial_cost_ = cost_;
    // Column scales are fixed at the start so that every iteration solves the same problem.
    // The column norms are the square roots of the diagonal of J^T J.
    scales_ = columnScalesFromNorms(JtJ_.diagonal().cwiseSqrt(), options_.scaling, poses_);
    result_.initial = detail::statisticsOfNorms(norms_.data(), poses_, scratch_.data());
    result_.history.push_back({0, result_.initial, cost_, 0.0, true});
    return true;
  }

  /// The iterations, until a stopping rule holds: the shared loop with the paper's damping.
  Stop iterate() {
    // Data the starting point fits to rounding level leave nothing to do.
    if (cost_ <= kRoundingCostPerRow * std::max(1, residualRows(data_))) return Stop::kRounding;
    detail::GeometricDamping damping(options_.mu0, options_.lambda, options_.max_mu);
    return detail::iterateLevenbergMarquardt(*this, damping, options_.max_iterations,
                                             Stop::kIterationLimit);
  }

  // ---- The hooks of the loop (identify/detail/levenberg_marquardt_loop.hpp) ----

  /// The gradient rule, on the scaled normal equations of the current point.
  std::optional<Stop> stopBeforeStep() {
    if (refresh_) refreshScaledNormalEquations();
    if (cost_ == 0.0 || gradient_.lpNorm<Eigen::Infinity>() <= options_.gradient_tolerance) {
      return Stop::kGradient;
    }
    return std::nullopt;
  }

  /// The step of damping `mu` and the cost at its trial point; a stop when even the decrease
  /// the linearised model predicts for it is below the tolerance (the remaining changes are
  /// rounding: the fit is at its minimum).
  detail::LmTrial<Stop> tryStep(double mu, int iteration) {
    solver_.compute(normal_ + mu * Eigen::MatrixXd::Identity(p_, p_));
    dx_ = solver_.solve(gradient_);
    const bool step_finite = solver_.info() == Eigen::Success && dx_.allFinite();
    normal_dx_.noalias() = normal_.selfadjointView<Eigen::Lower>() * dx_;
    const double predicted = 2.0 * dx_.dot(gradient_) - dx_.dot(normal_dx_);
    detail::LmTrial<Stop> trial;
    if (step_finite && predicted <= options_.cost_tolerance * cost_) {
      trial.stop = Stop::kPredicted;
      return trial;
    }
    trial_cost_ = trialCost(step_finite);
    result_.iterations = iteration;
    trial.outcome = !std::isfinite(trial_cost_) || !step_finite ? detail::LmStepOutcome::kNotFinite
                    : trial_cost_ < cost_                       ? detail::LmStepOutcome::kLower
                                                                : detail::LmStepOutcome::kNotLower;
    return trial;
  }

  /// Moves to the trial point; a stopping rule when the decrease or the step is below its
  /// tolerance.
  std::optional<Stop> accept(int iteration, double mu) {
    const double decrease = (cost_ - trial_cost_) / cost_;
    for (Eigen::Index c = 0; c < p_; ++c) x_scaled_[c] = result_.error[parameters_[c]] / scales_[c];
    std::swap(result_.error, trial_error_);
    std::swap(JtJ_, trial_JtJ_);
    std::swap(Jtb_, trial_Jtb_);
    std::swap(norms_, trial_norms_);
    std::swap(weighted_, trial_weighted_);
    cost_ = trial_cost_;
    refresh_ = true;
    result_.history.push_back({iteration,
                               detail::statisticsOfNorms(norms_.data(), poses_, scratch_.data()),
                               cost_, mu, true});
    if (decrease <= options_.cost_tolerance) return Stop::kDecrease;
    if (dx_.norm() <= options_.step_tolerance * (x_scaled_.norm() + options_.step_tolerance)) {
      return Stop::kStep;
    }
    return std::nullopt;
  }

  /// Records the rejected step: with the damping it was tried at, or, for a step that was not
  /// finite, the raised one (and then without the damping's limit).
  std::optional<Stop> reject(int iteration, detail::LmStepOutcome outcome, double mu,
                             double next_mu, bool within_limit) {
    const bool finite = outcome != detail::LmStepOutcome::kNotFinite;
    result_.history.push_back(
        {iteration, result_.history.back().errors, cost_, finite ? mu : next_mu, false});
    if (finite && !within_limit) return Stop::kNoProgress;
    return std::nullopt;
  }

  /// The final figures, and on data the model fits exactly a "no progress" read as convergence:
  /// the residual can reach rounding level, where no step lowers it further.
  Stop finish(Stop stop) {
    result_.final = result_.history.back().errors;
    result_.final_cost = cost_;
    result_.weighted_squared_residuals = weighted_;
    if (stop == Stop::kNoProgress &&
        (cost_ <= 1e-24 * initial_cost_ ||
         cost_ <= kRoundingCostPerRow * std::max(1, residualRows(data_)))) {
      return Stop::kRounding;
    }
    return stop;
  }

 private:
  /// J_s = J S: J_s^T J_s = S J^T J S and J_s^T b = S J^T b.
  void refreshScaledNormalEquations() {
    for (Eigen::Index j = 0; j < p_; ++j) {
      for (Eigen::Index i = j; i < p_; ++i) normal_(i, j) = scales_[i] * JtJ_(i, j) * scales_[j];
    }
    gradient_ = scales_.cwiseProduct(Jtb_);
    refresh_ = false;
  }

  /// The cost at the trial point error + S dx (infinite for a step that is not finite). The
  /// trial point's residuals come with its normal equations, in one pass over the poses: steps
  /// are mostly accepted, and an accepted step then needs no second pass.
  double trialCost(bool step_finite) {
    trial_error_ = result_.error;
    for (Eigen::Index c = 0; c < p_; ++c) trial_error_[parameters_[c]] += scales_[c] * dx_[c];
    if (!step_finite) return std::numeric_limits<double>::infinity();
    equations_.setError(trial_error_);
    double cost = equations_.normalEquations(trial_JtJ_, trial_Jtb_, trial_norms_.data(),
                                             trial_weighted_.data());
    if (prior_) {
      cost += addPrior(options_.prior_sigma, parameters_, trial_error_, trial_JtJ_, trial_Jtb_);
    }
    return cost;
  }

  const MeasurementSet& data_;
  const std::vector<int>& parameters_;
  const SolverOptions& options_;
  CalibrationResult& result_;
  const int poses_;
  const Eigen::Index p_;
  const bool prior_;
  NormalEquations equations_;
  Eigen::MatrixXd JtJ_, trial_JtJ_, normal_;
  Eigen::VectorXd Jtb_, trial_Jtb_, gradient_, dx_, normal_dx_, x_scaled_, trial_error_;
  Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> solver_;
  std::vector<double> norms_, trial_norms_, scratch_, weighted_, trial_weighted_;
  Eigen::VectorXd scales_;
  double cost_ = 0.0;
  double initial_cost_ = 0.0;
  double trial_cost_ = 0.0;
  bool refresh_ = true;
};

/// The result's status and message for the rule that stopped the iterations.
void describeStop(Stop stop, const SolverOptions& options, CalibrationResult& result) {
  switch (stop) {
    case Stop::kIterationLimit:
      result.status = SolverStatus::kIterationLimit;
      result.message = "reached the iteration limit of " + std::to_string(options.max_iterations);
      break;
    case Stop::kGradient:
      result.status = SolverStatus::kConverged;
      result.message = "gradient below tolerance: the fit is at a minimum";
      break;
    case Stop::kPredicted:
      result.status = SolverStatus::kConverged;
      result.message = "predicted decrease of the squared residual below tolerance";
      break;
    case Stop::kDecrease:
      result.status = SolverStatus::kConverged;
      result.message = "relative decrease of the squared residual below tolerance";
      break;
    case Stop::kStep:
      result.status = SolverStatus::kConverged;
      result.message = "step below tolerance";
      break;
    case Stop::kRounding:
      result.status = SolverStatus::kConverged;
      result.message = result.iterations == 0
                           ? "the starting point fits the data to rounding level"
                           : "the residual is at rounding level; no step lowers it further";
      break;
    case Stop::kNoProgress:
      result.status = SolverStatus::kNoProgress;
      result.message =
          "no step lowers the residual (damping above " + std::to_string(options.max_mu) + ")";
      break;
  }
  if (result.status == SolverStatus::kConverged && result.iterations <= 1) {
    result.message += " (stopped after " + std::to_string(result.iterations) +
                      (result.iterations == 1 ? " iteration" : " iterations") +
                      ": the starting point already fits)";
  }
}

}  // namespace

void SolverOptions::validate() const {
  if (!(mu0 > 0.0)) throw InputError("solver: mu0 must be positive");
  if (!(lambda > 1.0)) {
    throw InputError("solver: lambda must be above 1 (the paper uses 2.5 < lambda < 10)");
  }
  if (max_iterations < 1) throw InputError("solver: max_iterations must be at least 1");
  if (!(cost_tolerance >= 0.0 && step_tolerance >= 0.0 && gradient_tolerance >= 0.0)) {
    throw InputError("solver: tolerances must not be negative");
  }
  if (!(max_mu > mu0)) throw InputError("solver: max_mu must exceed mu0");
  if (!(max_condition > 1.0)) throw InputError("solver: max_condition must exceed 1");
  for (size_t k = 0; k < prior_sigma.size(); ++k) {
    if (!(prior_sigma[k] > 0.0)) {
      throw InputError("solver: the prior's standard deviation of parameter " + std::to_string(k) +
                       " must be positive (infinite: no prior)");
    }
  }
}

std::string statusName(SolverStatus status) {
  switch (status) {
    case SolverStatus::kConverged:
      return "converged";
    case SolverStatus::kIterationLimit:
      return "iteration limit";
    case SolverStatus::kNoProgress:
      return "no progress";
    case SolverStatus::kInvalidProblem:
      return "invalid problem";
    case SolverStatus::kIllConditioned:
      return "ill-conditioned";
  }
  return "?";
}

bool CalibrationResult::usable() const {
  return (status == SolverStatus::kConverged || status == SolverStatus::kIterationLimit) &&
         error.allFinite();
}

std::string CalibrationResult::briefReport() const {
  std::ostringstream out;
  out.precision(4);
  out << "solver: " << statusName(status) << " after " << iterations << " iterations: " << message
      << "\n";
  out << "position error (mm) mean " << initial.mean_mm << " -> " << final.mean_mm << ", max "
      << initial.max_mm << " -> " << final.max_mm << ", rms " << initial.rms_mm << " -> "
      << final.rms_mm << "\n";
  return out.str();
}

CalibrationResult calibrate(const KinematicModel& model, const MeasurementSet& data,
                            const std::vector<int>& parameters, const SolverOptions& options,
                            const Eigen::VectorXd& initial_error) {
  CalibrationResult result;
  if (!detail::startCalibration("calibrate", model, data, parameters, options, initial_error,
                                &result)) {
    return result;
  }
  const int n = parameterCount(model);
  if (!options.prior_sigma.empty()) {
    if (options.prior_sigma.size() != static_cast<size_t>(n)) {
      throw InputError("calibrate: the prior has " + std::to_string(options.prior_sigma.size()) +
                       " standard deviations, the model " + std::to_string(n) + " parameters");
    }
    result.prior_sigma = Eigen::Map<const Eigen::VectorXd>(options.prior_sigma.data(), n);
  }
  LevenbergMarquardtRun run(model, data, parameters, options, result);
  if (!run.start(parameterNames(model))) return result;
  describeStop(run.finish(run.iterate()), options, result);
  return result;
}

nlohmann::json toJson(const CalibrationResult& result, const KinematicModel& model) {
  nlohmann::json identified = nlohmann::json::array();
  for (int k : result.parameters) {
    const ElementaryTransform& t = model.chain.at(static_cast<size_t>(k));
    identified.push_back(
        {{"name", t.parameter_name},
         {"unit", parameterUnit(t.motion)},
         {"nominal", t.nominal},
         {"error", result.error.size() > k ? result.error[k] : 0.0},
         {"calibrated", t.nominal + (result.error.size() > k ? result.error[k] : 0.0)}});
  }
  nlohmann::json history = nlohmann::json::array();
  for (const IterationRecord& h : result.history) {
    history.push_back({{"iteration", h.iteration},
                       {"accepted", h.accepted},
                       {"mu", h.mu},
                       {"cost_mm2", h.cost},
                       {"errors", toJson(h.errors)}});
  }
  return {{"status", statusName(result.status)},
          {"usable", result.usable()},
          {"message", result.message},
          {"iterations", result.iterations},
          {"identified_parameters", identified},
          {"history", history},
          {"initial_errors", toJson(result.initial)},
          {"final_errors", toJson(result.final)},
          {"errors_are", "norms of measured minus modelled TCP positions on the fitted poses"}};
}

}  // namespace kincal
