#include "kincal/campaign/socket_planning.hpp"

#include <fmt/core.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "kincal/input_error.hpp"
#include "kincal/measure/constraint_residuals.hpp"

namespace kincal {
namespace {

/// A small multiple of the identity keeps the first greedy steps (fewer rows than parameters)
/// comparable.
constexpr double kRidge = 1e-9;

/// Scales from the whole pool, so that every candidate set is measured on the same scale.
Eigen::VectorXd poolScales(const Eigen::MatrixXd& J, const std::vector<int>& parameters) {
  Eigen::VectorXd s(static_cast<Eigen::Index>(parameters.size()));
  for (size_t c = 0; c < parameters.size(); ++c) {
    const double n = J.col(parameters[c]).norm();
    s[c] = n > 0.0 ? 1.0 / n : 1.0;
  }
  return s;
}

double logDet(const KinematicModel& model, const ConstraintSet& set,
              const std::vector<int>& parameters, const Eigen::VectorXd& scales) {
  const Eigen::MatrixXd J = constraintResiduals(model, set, Eigen::VectorXd(), true).jacobian;
  Eigen::MatrixXd Js(J.rows(), static_cast<Eigen::Index>(parameters.size()));
  for (size_t c = 0; c < parameters.size(); ++c) Js.col(c) = J.col(parameters[c]) * scales[c];
  const Eigen::MatrixXd M =
      Js.transpose() * Js + kRidge * Eigen::MatrixXd::Identity(Js.cols(), Js.cols());
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  return 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
}

ConstraintSet firstOfEach(const ConstraintSet& pool, int per_group) {
  ConstraintSet out = pool;
  for (ConstraintGroup& g : out.groups) g.configurations.resize(per_group);
  return out;
}

}  // namespace

double socketLogDet(const KinematicModel& model, const ConstraintSet& set,
                    const std::vector<int>& parameters) {
  const Eigen::MatrixXd J = constraintResiduals(model, set, Eigen::VectorXd(), true).jacobian;
  return logDet(model, set, parameters, poolScales(J, parameters));
}

SocketPlan planSocketConfigurations(const KinematicModel& model,
                                    const SocketSimulationOptions& pool_options, int per_group,
                                    const std::vector<int>& parameters, Random& rng) {
  if (per_group < 2 || per_group > pool_options.configurations_per_socket) {
    throw InputError(fmt::format("plan: {} configurations per socket from a pool of {}; expected "
                                 "2 to the pool size",
                                 per_group, pool_options.configurations_per_socket));
  }
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  const ConstraintSet pool = simulateConstraintData(model, zero, pool_options, rng);
  const Eigen::VectorXd scales =
      poolScales(constraintResiduals(model, pool, zero, true).jacobian, parameters);
  SocketPlan plan;
  plan.parameters = parameters;
  plan.selected = pool;
  for (ConstraintGroup& g : plan.selected.groups) g.configurations.clear();
  std::vector<std::vector<bool>> used(pool.groups.size());
  for (size_t g = 0; g < pool.groups.size(); ++g) used[g].assign(pool.groups[g].configurations.size(), false);
  // Seed every group with its first candidate, then add the best candidate, round robin.
  for (size_t g = 0; g < pool.groups.size(); ++g) {
    plan.selected.groups[g].configurations.push_back(pool.groups[g].configurations[0]);
    used[g][0] = true;
  }
  for (int round = 1; round < per_group; ++round) {
    for (size_t g = 0; g < pool.groups.size(); ++g) {
      double best = -std::numeric_limits<double>::infinity();
      size_t best_i = 0;
      for (size_t i = 0; i < pool.groups[g].configurations.size(); ++i) {
        if (used[g][i]) continue;
        ConstraintSet trial = plan.selected;
        trial.groups[g].configurations.push_back(pool.groups[g].configurations[i]);
        const double value = logDet(model, trial, parameters, scales);
        if (value > best || best_i == 0) {
          best = value;
          best_i = i;
        }
      }
      used[g][best_i] = true;
      plan.selected.groups[g].configurations.push_back(pool.groups[g].configurations[best_i]);
    }
  }
  plan.log_det_selected = logDet(model, plan.selected, parameters, scales);
  plan.log_det_random = logDet(model, firstOfEach(pool, per_group), parameters, scales);
  return plan;
}

}  // namespace kincal
