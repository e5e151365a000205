#include "kincal/deploy/inverse_kinematics.hpp"

#include "kincal/model/joint_errors.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "identify/detail/levenberg_marquardt_loop.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

/// Damping beyond this multiple of the problem's scale means no step lowers the cost.
constexpr double kMaxRelativeDamping = 1e12;
/// Damping never falls below this multiple of the problem's scale (keeps a singular J^T J
/// solvable; far below any curvature the step depends on).
constexpr double kMinRelativeDamping = 1e-15;
/// An accepted step that lowers the cost by less than this fraction has stalled.
constexpr double kStallFraction = 1e-14;
/// A Jacobian whose smallest singular value is below this fraction of its largest is singular.
constexpr double kSingularRatio = 1e-3;
/// A joint within this much (rad or mm) of a limit sits on it.
constexpr double kOnLimit = 1e-12;

bool hasLower(const Joint& joint) { return joint.lower > -1e299; }
bool hasUpper(const Joint& joint) { return joint.upper < 1e299; }

bool revolute(const KinematicModel& model, int j) {
  return model.joints[static_cast<size_t>(j)].type == JointType::kRevolute;
}

/// A joint value for messages: deg for revolute joints, mm for prismatic ones.
std::string jointValueText(const KinematicModel& model, int j, double value) {
  return revolute(model, j) ? fmt::format("{:.6g} deg", value * kRadToDeg)
                            : fmt::format("{:.6g} mm", value);
}

/// The residual of `q`: position (mm), then the weighted orientation error.
struct Evaluation {
  Eigen::VectorXd r;
  double cost = 0.0;
  double position_mm = 0.0;
  double orientation_rad = 0.0;
};

/// Why the iterations stopped.
enum class IkStop { kWithinTolerance, kIterationLimit, kStalled, kNoProgress };

class Solver {
 public:
  Solver(const KinematicModel& model, const IkTarget& target, const IkOptions& options,
         const Eigen::VectorXd& error)
      : model_(model),
        target_(target),
        options_(options),
        error_(error),
        n_(jointCount(model)),
        with_orientation_(target.orientation.has_value()),
        m_(with_orientation_ ? 6 : 3),
        blocked_(static_cast<size_t>(n_), false) {
    // The damping measures a step in rad, a prismatic joint's travel in units of
    // prismatic_mm_per_rad: the least-norm solution weighs both alike.
    const double L = options.prismatic_mm_per_rad;
    for (int j = 0; j < n_; ++j)
      damping_weight_.push_back(revolute(model, j) ? 1.0 : 1.0 / (L * L));
  }

  /// The solution from `q_start`: the damped least-squares iterations on the shared loop with
  /// Nielsen's damping, then the status and the message.
  IkResult solve(const Eigen::VectorXd& q_start) {
    std::string start_note;
    start(startWithinLimits(q_start, &start_note));
    NielsenDamping damping(options_.mu0 * scale_, kMinRelativeDamping * scale_,
                           kMaxRelativeDamping * scale_);
    const IkStop stop = detail::iterateLevenbergMarquardt(*this, damping, options_.max_iterations,
                                                          IkStop::kIterationLimit);
    return finish(stop, start_note);
  }

  // ---- The hooks of the loop (identify/detail/levenberg_marquardt_loop.hpp) ----

  std::optional<IkStop> stopBeforeStep() const {
    if (withinTolerance(current_)) return IkStop::kWithinTolerance;
    return std::nullopt;
  }

  /// The damped step of `mu` (held on the limits under kClamp) and the residual at its end. It
  /// lowers the cost only when the linearisation also predicts a decrease for it.
  detail::LmTrial<IkStop> tryStep(double mu, int iteration) {
    q_new_ = q_ + step(q_, A_, g_, mu, &blocked_);
    if (options_.limits == JointLimitPolicy::kClamp) clampToLimits(&q_new_);
    const Eigen::VectorXd dq = q_new_ - q_;
    // Decrease of |r|^2 that the linearisation predicts for the step actually taken.
    const double predicted = 2.0 * dq.dot(g_) - dq.dot(A_ * dq);
    iterations_ = iteration;
    candidate_ = evaluate(q_new_, &J_new_);
    detail::LmTrial<IkStop> trial;
    if (std::isfinite(candidate_.cost) && candidate_.cost < current_.cost && predicted > 0.0) {
      trial.outcome = detail::LmStepOutcome::kLower;
      decrease_ = current_.cost - candidate_.cost;
      trial.gain = decrease_ / predicted;
    }
    return trial;
  }

  /// Moves to the trial point; stalled when that lowered the cost by next to nothing short of
  /// the tolerances.
  std::optional<IkStop> accept(int /*iteration*/, double /*mu*/) {
    const bool stalled = decrease_ <= kStallFraction * current_.cost;
    q_ = q_new_;
    current_ = candidate_;
    J_ = std::move(J_new_);
    A_ = J_.transpose() * J_;
    g_ = J_.transpose() * current_.r;
    if (stalled && !withinTolerance(current_)) return IkStop::kStalled;
    return std::nullopt;
  }

  std::optional<IkStop> reject(int /*iteration*/, detail::LmStepOutcome /*outcome*/, double /*mu*/,
                               double /*next_mu*/, bool within_limit) const {
    if (within_limit) return std::nullopt;
    return IkStop::kNoProgress;
  }

 private:
  using NielsenDamping = detail::NielsenDamping;

  /// `q_start`, under kClamp moved onto the limits it is beyond; `note` says so for the first
  /// such joint.
  Eigen::VectorXd startWithinLimits(const Eigen::VectorXd& q_start, std::string* note) const {
    Eigen::VectorXd q = q_start;
    if (options_.limits != JointLimitPolicy::kClamp) return q;
    for (int j = 0; j < n_; ++j) {
      const Joint& joint = model_.joints[static_cast<size_t>(j)];
      const double clamped = std::clamp(q[j], joint.lower, joint.upper);
      if (clamped != q[j] && note->empty()) {
        *note = fmt::format(
            "; the start value of {} ({}) was beyond its limits and was "
            "moved onto them",
            joint.name, jointValueText(model_, j, q[j]));
      }
      q[j] = clamped;
    }
    return q;
  }

  /// The residual, J^T J and J^T r at the start, and the problem's scale: the largest diagonal
  /// entry of J^T J over its damping weight.
  void start(const Eigen::VectorXd& q) {
    q_ = q;
    Eigen::MatrixXd J;
    current_ = evaluate(q_, &J);
    Eigen::MatrixXd A = J.transpose() * J;
    Eigen::VectorXd g = J.transpose() * current_.r;
    scale_ = 1e-12;
    for (int j = 0; j < n_; ++j)
      scale_ = std::max(scale_, A(j, j) / damping_weight_[static_cast<size_t>(j)]);
    J_ = std::move(J);
    A_ = std::move(A);
    g_ = std::move(g);
  }

  std::string stopReason(IkStop stop) const {
    switch (stop) {
      case IkStop::kIterationLimit:
        return fmt::format("the iteration limit ({}) was reached", options_.max_iterations);
      case IkStop::kStalled:
        return "the residual stopped decreasing";
      case IkStop::kNoProgress:
        return "no step lowers the residual";
      case IkStop::kWithinTolerance:
        break;
    }
    return "";
  }

  /// The result at the last iterate: moved by whole turns into the limits where that fits,
  /// then its status and message.
  IkResult finish(IkStop stop, const std::string& start_note) {
    IkResult result;
    result.q = q_;
    result.iterations = iterations_;
    result.position_residual_mm = current_.position_mm;
    result.orientation_residual_rad = current_.orientation_rad;
    Eigen::VectorXd q = q_;
    if (withinTolerance(current_) && options_.limits != JointLimitPolicy::kIgnore &&
        options_.whole_turns && wrapIntoLimits(&q)) {
      // The same pose, one turn round: the residuals are those of the wrapped values.
      Eigen::MatrixXd J_wrapped;
      current_ = evaluate(q, &J_wrapped);
      result.q = q;
      result.position_residual_mm = current_.position_mm;
      result.orientation_residual_rad = current_.orientation_rad;
    }
    if (withinTolerance(current_)) {
      describeWithinTolerance(q, start_note, &result);
    } else {
      describeNotConverged(q, stopReason(stop), &result);
    }
    return result;
  }

  /// Converged, or (kReport) a solution beyond a joint limit.
  void describeWithinTolerance(const Eigen::VectorXd& q, const std::string& start_note,
                               IkResult* result) const {
    const std::string residuals = residualText(current_);
    const std::string beyond = limitViolation(q);
    if (options_.limits == JointLimitPolicy::kReport && !beyond.empty()) {
      result->status = IkStatus::kJointLimit;
      result->message = fmt::format("the solution needs {}; residual {}", beyond, residuals);
    } else {
      result->status = IkStatus::kConverged;
      result->message = fmt::format("converged in {} iterations; residual {}{}", iterations_,
                                    residuals, start_note);
    }
  }

  /// Stopped at a joint limit (kClamp), or not converged: why, and whether on a singular
  /// configuration.
  void describeNotConverged(const Eigen::VectorXd& q, const std::string& stop_reason,
                            IkResult* result) const {
    const std::string residuals = residualText(current_);
    const std::string at_limit = blockingLimits(q, g_, blocked_);
    if (!at_limit.empty()) {
      result->status = IkStatus::kJointLimit;
      result->message = fmt::format(
          "{} stops the solver: the target is out of reach within the joint limits; "
          "{} after {} iterations; residual {}",
          at_limit, stop_reason, iterations_, residuals);
      return;
    }
    result->status = IkStatus::kNotConverged;
    result->message = fmt::format(
        "not converged: {} after {} iterations; residual {} ({})", stop_reason, iterations_,
        residuals,
        endsSingular() ? "the solver ended on a singular configuration: the target is probably at "
                         "or beyond the edge of the workspace"
                       : "the target may be out of reach, or the start too far from a solution or "
                         "near a singular configuration");
  }

  /// Whether the iterates ended on a singular configuration: J^T J has the squared singular
  /// values of J, its smallest against its largest says.
  bool endsSingular() const {
    const Eigen::VectorXd eigenvalues =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A_, Eigen::EigenvaluesOnly).eigenvalues();
    return eigenvalues.size() > 0 && eigenvalues.maxCoeff() > 0.0 &&
           std::sqrt(std::max(eigenvalues.minCoeff(), 0.0) / eigenvalues.maxCoeff()) <
               kSingularRatio &&
           n_ >= m_;
  }

  Evaluation evaluate(const Eigen::VectorXd& q, Eigen::MatrixXd* J) const {
    Eigen::MatrixXd J_pose;
    const Eigen::Isometry3d T = jointJacobian(model_, q, error_, with_orientation_, &J_pose);
    Evaluation e;
    e.r.resize(m_);
    e.r.head<3>() = target_.position_mm - T.translation();
    e.position_mm = e.r.head<3>().norm();
    if (with_orientation_) {
      const Eigen::Vector3d w = orientationError(*target_.orientation, T.linear());
      e.orientation_rad = w.norm();
      e.r.tail<3>() = options_.orientation_weight_mm_per_rad * w;
      J_pose.bottomRows<3>() *= options_.orientation_weight_mm_per_rad;
    }
    e.cost = e.r.squaredNorm();
    *J = std::move(J_pose);
    return e;
  }

  bool withinTolerance(const Evaluation& e) const {
    if (!std::isfinite(e.cost)) return false;
    if (e.position_mm > options_.position_tolerance_mm) return false;
    return !with_orientation_ || e.orientation_rad <= options_.orientation_tolerance_rad;
  }

  /// The damped least-squares step; under kClamp, joints on a limit that the step would push
  /// beyond it are held (marked in `blocked`) and the step is solved again without them.
  Eigen::VectorXd step(const Eigen::VectorXd& q, const Eigen::MatrixXd& A, const Eigen::VectorXd& g,
                       double mu, std::vector<bool>* blocked) const {
    std::fill(blocked->begin(), blocked->end(), false);
    Eigen::VectorXd dq;
    for (int pass = 0; pass <= n_; ++pass) {
      Eigen::MatrixXd M = A;
      Eigen::VectorXd b = g;
      for (int j = 0; j < n_; ++j) {
        if (!(*blocked)[static_cast<size_t>(j)]) continue;
        M.row(j).setZero();
        M.col(j).setZero();
        b[j] = 0.0;
      }
      for (int j = 0; j < n_; ++j) M(j, j) += mu * damping_weight_[static_cast<size_t>(j)];
      dq = M.ldlt().solve(b);
      if (options_.limits != JointLimitPolicy::kClamp) break;
      bool changed = false;
      for (int j = 0; j < n_; ++j) {
        if ((*blocked)[static_cast<size_t>(j)]) continue;
        const Joint& joint = model_.joints[static_cast<size_t>(j)];
        const bool on_upper = hasUpper(joint) && q[j] >= joint.upper - kOnLimit && dq[j] > 0.0;
        const bool on_lower = hasLower(joint) && q[j] <= joint.lower + kOnLimit && dq[j] < 0.0;
        if (on_upper || on_lower) {
          (*blocked)[static_cast<size_t>(j)] = true;
          changed = true;
        }
      }
      if (!changed) break;
    }
    double shrink = 1.0;
    for (int j = 0; j < n_; ++j) {
      const double largest = revolute(model_, j) ? options_.max_step_rad : options_.max_step_mm;
      if (std::abs(dq[j]) > largest) shrink = std::min(shrink, largest / std::abs(dq[j]));
    }
    return shrink * dq;
  }

  /// Moves each revolute joint beyond its limits by whole turns into them, where a turn fits.
  /// Returns true when a value changed.
  bool wrapIntoLimits(Eigen::VectorXd* q) const {
    bool changed = false;
    for (int j = 0; j < n_; ++j) {
      const Joint& joint = model_.joints[static_cast<size_t>(j)];
      const double value = (*q)[j];
      if (!revolute(model_, j) || (value >= joint.lower && value <= joint.upper)) continue;
      const double turns = value < joint.lower ? std::ceil((joint.lower - value) / (2.0 * kPi))
                                               : -std::ceil((value - joint.upper) / (2.0 * kPi));
      const double wrapped = value + turns * 2.0 * kPi;
      if (wrapped >= joint.lower && wrapped <= joint.upper) {
        (*q)[j] = wrapped;
        changed = true;
      }
    }
    return changed;
  }

  void clampToLimits(Eigen::VectorXd* q) const {
    for (int j = 0; j < n_; ++j) {
      const Joint& joint = model_.joints[static_cast<size_t>(j)];
      (*q)[j] = std::clamp((*q)[j], joint.lower, joint.upper);
    }
  }

  /// "j2 = 112 deg, beyond its upper limit 110 deg" for every joint outside its limits.
  std::string limitViolation(const Eigen::VectorXd& q) const {
    if (options_.limits == JointLimitPolicy::kIgnore) return "";
    std::string text;
    for (int j = 0; j < n_; ++j) {
      const Joint& joint = model_.joints[static_cast<size_t>(j)];
      const bool above = q[j] > joint.upper;
      if (!above && !(q[j] < joint.lower)) continue;
      text += fmt::format("{}{} = {}, beyond its {} limit {}", text.empty() ? "" : " and ",
                          joint.name, jointValueText(model_, j, q[j]), above ? "upper" : "lower",
                          jointValueText(model_, j, above ? joint.upper : joint.lower));
    }
    return text;
  }

  /// The joints held on a limit that the descent direction pushes against (kClamp only).
  std::string blockingLimits(const Eigen::VectorXd& q, const Eigen::VectorXd& g,
                             const std::vector<bool>& blocked) const {
    if (options_.limits != JointLimitPolicy::kClamp) return "";
    std::string text;
    for (int j = 0; j < n_; ++j) {
      const Joint& joint = model_.joints[static_cast<size_t>(j)];
      const bool on_upper = hasUpper(joint) && q[j] >= joint.upper - kOnLimit;
      const bool on_lower = hasLower(joint) && q[j] <= joint.lower + kOnLimit;
      const bool pushed =
          blocked[static_cast<size_t>(j)] || (on_upper && g[j] > 0.0) || (on_lower && g[j] < 0.0);
      if (!pushed || !(on_upper || on_lower)) continue;
      text += fmt::format("{}the {} limit of {} ({})", text.empty() ? "" : " and ",
                          on_upper ? "upper" : "lower", joint.name,
                          jointValueText(model_, j, on_upper ? joint.upper : joint.lower));
    }
    return text;
  }

  std::string residualText(const Evaluation& e) const {
    if (!with_orientation_) return fmt::format("{:.3g} mm", e.position_mm);
    return fmt::format("{:.3g} mm, {:.3g} deg", e.position_mm, e.orientation_rad * kRadToDeg);
  }

  const KinematicModel& model_;
  const IkTarget& target_;
  const IkOptions& options_;
  const Eigen::VectorXd& error_;
  const int n_;
  const bool with_orientation_;
  const int m_;
  std::vector<double> damping_weight_;
  double scale_ = 1e-12;  ///< the largest diagonal entry of J^T J at the start, over its weight
  Eigen::VectorXd q_;     ///< the current iterate and its residual, Jacobian, J^T J and J^T r
  Evaluation current_;
  Eigen::MatrixXd J_, A_;
  Eigen::VectorXd g_;
  std::vector<bool> blocked_;  ///< joints the last step held on a limit
  int iterations_ = 0;
  Eigen::VectorXd q_new_;  ///< the trial point, its residual and Jacobian
  Evaluation candidate_;
  Eigen::MatrixXd J_new_;
  double decrease_ = 0.0;  ///< of the cost, by a trial step that lowers it
};

bool finite(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

void IkOptions::validate() const {
  auto positive = [](double value, const char* name) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw InputError(
          fmt::format("inverse kinematics: {} must be a positive number, not {}", name, value));
    }
  };
  positive(orientation_weight_mm_per_rad, "the orientation weight (mm per rad)");
  positive(position_tolerance_mm, "the position tolerance (mm)");
  positive(orientation_tolerance_rad, "the orientation tolerance (rad)");
  positive(mu0, "the initial damping mu0");
  positive(prismatic_mm_per_rad, "the travel of a prismatic joint that counts as 1 rad (mm)");
  positive(max_step_rad, "the largest step of a revolute joint (rad)");
  positive(max_step_mm, "the largest step of a prismatic joint (mm)");
  if (max_iterations < 1) {
    throw InputError(
        fmt::format("inverse kinematics: the iteration limit must be at least 1, "
                    "not {}",
                    max_iterations));
  }
}

std::string statusName(IkStatus status) {
  switch (status) {
    case IkStatus::kConverged:
      return "converged";
    case IkStatus::kNotConverged:
      return "not_converged";
    case IkStatus::kJointLimit:
      return "joint_limit";
  }
  return "unknown";
}

Eigen::Isometry3d jointJacobian(const KinematicModel& model, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& error, bool with_orientation,
                                Eigen::MatrixXd* J_out) {
  const Rows rows = with_orientation ? Rows::kPose : Rows::kPosition;
  Eigen::MatrixXd J_parameters(rowsPerPose(rows), parameterCount(model));
  const Eigen::Isometry3d T = poseJacobian(model, q, error, rows, J_parameters);
  J_out->setZero(rowsPerPose(rows), jointCount(model));
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    if (t.joint < 0) continue;
    J_out->col(t.joint) += t.joint_sign * J_parameters.col(static_cast<Eigen::Index>(k));
  }
  if (hasJointErrors(model)) {
    // The chain turns at q + delta_q(q): d p / d q = J_actual (I + d delta_q / d q).
    Eigen::MatrixXd d_delta_dq;
    jointErrorsAt(model, q, error, &d_delta_dq);
    const Eigen::MatrixXd J_actual = *J_out;
    J_out->noalias() += J_actual * d_delta_dq;
  }
  return T;
}

IkResult solveInverseKinematics(const KinematicModel& model, const IkTarget& target,
                                const Eigen::VectorXd& q_start, const IkOptions& options,
                                const Eigen::VectorXd& error) {
  options.validate();
  if (q_start.size() != jointCount(model)) {
    throw InputError(
        fmt::format("inverse kinematics: the start configuration has {} joint values, "
                    "the model '{}' has {} joints",
                    q_start.size(), model.name, jointCount(model)));
  }
  if (error.size() != 0 && error.size() != parameterCount(model)) {
    throw InputError(
        fmt::format("inverse kinematics: {} parameter errors given, the model '{}' "
                    "has {} parameters",
                    error.size(), model.name, parameterCount(model)));
  }
  if (!finite(q_start))
    throw InputError("inverse kinematics: the start configuration is not finite");
  if (!target.position_mm.allFinite()) {
    throw InputError("inverse kinematics: the target position is not finite");
  }
  if (target.orientation) {
    const Eigen::Matrix3d& R = *target.orientation;
    if (!R.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        R.determinant() <= 0.0) {
      throw InputError("inverse kinematics: the target orientation is not a rotation matrix");
    }
  }
  IkResult clamped = Solver(model, target, options, error).solve(q_start);
  if (options.limits != JointLimitPolicy::kClamp || !options.whole_turns ||
      clamped.status != IkStatus::kJointLimit) {
    return clamped;
  }
  // A limit stopped the iterates; the target may still have a solution within the limits that
  // the direct way does not lead to (a joint that must go round the other way). Solve without
  // holding the iterates and keep that solution when it ends within the limits.
  IkOptions free_options = options;
  free_options.limits = JointLimitPolicy::kReport;
  IkResult free = Solver(model, target, free_options, error).solve(q_start);
  if (free.status != IkStatus::kConverged) {
    clamped.iterations += free.iterations;
    return clamped;
  }
  free.iterations += clamped.iterations;
  free.message += "; found by iterating past the joint limits (" + clamped.message + ")";
  return free;
}

}  // namespace kincal
