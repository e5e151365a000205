#include "kincal/identify/variance_components.hpp"

#include <fmt/format.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "kincal/input_error.hpp"
#include "kincal/measure/measurement_residuals.hpp"

namespace kincal {
namespace {

using GroupKey = std::pair<std::string, bool>;  // instrument, orientation

// The groups of `data` in order of first appearance, and each residual row's group.
std::vector<VarianceComponent> groupsOf(const MeasurementSet& data, std::vector<int>* row_group) {
  std::vector<VarianceComponent> groups;
  std::map<GroupKey, int> index;
  std::vector<double> sigma_squares;
  for (const Measurement& m : data.measurements) {
    for (int r = 0; r < m.rows(); ++r) {
      const GroupKey key{m.instrument, r >= 3};
      auto found = index.find(key);
      if (found == index.end()) {
        VarianceComponent c;
        c.instrument = m.instrument;
        c.orientation = r >= 3;
        c.estimated = true;
        found = index.emplace(key, static_cast<int>(groups.size())).first;
        groups.push_back(c);
        sigma_squares.push_back(0.0);
      }
      VarianceComponent& c = groups[static_cast<size_t>(found->second)];
      const bool stated = r < 3 ? m.sigma_position_stated : m.sigma_orientation_stated;
      if (stated) c.estimated = false;
      ++c.rows;
      sigma_squares[static_cast<size_t>(found->second)] += m.sigma(r) * m.sigma(r);
      row_group->push_back(found->second);
    }
  }
  for (size_t g = 0; g < groups.size(); ++g) {
    groups[g].sigma_given = std::sqrt(sigma_squares[g] / groups[g].rows);
    groups[g].sigma = groups[g].sigma_given;
  }
  return groups;
}

// Diagonal of the hat matrix of the weighted Jacobian's `parameters` columns.
Eigen::VectorXd hatDiagonal(const Eigen::MatrixXd& J_full, const std::vector<int>& parameters) {
  Eigen::MatrixXd J(J_full.rows(), static_cast<int>(parameters.size()));
  for (size_t c = 0; c < parameters.size(); ++c) J.col(static_cast<int>(c)) = J_full.col(parameters[c]);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(J);
  const int rank = static_cast<int>(qr.rank());
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(J.rows(), rank);
  return Q.rowwise().squaredNorm();
}

// Multiplies the sigmas of group `g`'s rows of `data` by `factor`.
void scaleGroup(MeasurementSet* data, const std::vector<int>& row_group, int g, double factor) {
  size_t row = 0;
  for (Measurement& m : data->measurements) {
    for (int r = 0; r < m.rows(); ++r, ++row) {
      if (row_group[row] != g) continue;
      if (r < 3) {
        m.sigma_position_mm[r] *= factor;
      } else {
        m.sigma_orientation_rad[r - 3] *= factor;
      }
    }
  }
}

}  // namespace

void VarianceComponentOptions::validate() const {
  if (max_iterations < 1) throw InputError("variance components: max_iterations must be >= 1");
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    throw InputError("variance components: the tolerance must be in (0, 1)");
  }
  if (!(min_redundancy > 0.0 && std::isfinite(min_redundancy))) {
    throw InputError("variance components: min_redundancy must be a positive number");
  }
}

std::string VarianceComponent::name() const {
  return std::string(orientation ? "orientation" : "position") +
         (instrument.empty() ? "" : " (" + instrument + ")");
}

std::string VarianceComponent::unit() const { return orientation ? "rad" : "mm"; }

bool VarianceComponentResult::anyEstimated() const {
  return std::any_of(components.begin(), components.end(),
                     [](const VarianceComponent& c) { return c.estimated; });
}

VarianceComponentResult estimateVarianceComponents(const KinematicModel& model,
                                                   const MeasurementSet& data,
                                                   const std::vector<int>& parameters,
                                                   const SolverOptions& solver,
                                                   const VarianceComponentOptions& options,
                                                   const Eigen::VectorXd& initial_error) {
  options.validate();
  VarianceComponentResult out;
  out.data = data;
  std::vector<int> row_group;
  out.components = groupsOf(data, &row_group);
  SolverOptions least_squares = solver;
  least_squares.loss = RobustLossSpec();
  Eigen::VectorXd error = initial_error;
  out.message = fmt::format("the sigmas still changed after {} fits", options.max_iterations);
  for (out.iterations = 1; out.iterations <= options.max_iterations; ++out.iterations) {
    out.fit = calibrate(model, out.data, parameters, least_squares, error);
    if (!out.fit.usable()) {
      out.message = "a fit failed: " + out.fit.message;
      return out;
    }
    error = out.fit.error;
    const Eigen::VectorXd b = weightedResiduals(model, out.data, error);
    const Eigen::VectorXd h = hatDiagonal(weightedJacobian(model, out.data, error), parameters);
    std::vector<double> squares(out.components.size(), 0.0), redundancy(out.components.size(), 0.0);
    for (int i = 0; i < b.size(); ++i) {
      squares[static_cast<size_t>(row_group[static_cast<size_t>(i)])] += b[i] * b[i];
      redundancy[static_cast<size_t>(row_group[static_cast<size_t>(i)])] += 1.0 - h[i];
    }
    double largest_change = 0.0;
    for (size_t g = 0; g < out.components.size(); ++g) {
      VarianceComponent& c = out.components[g];
      c.redundancy = redundancy[g];
      if (c.estimated && c.redundancy < options.min_redundancy) c.estimated = false;
      if (!c.estimated || !(squares[g] > 0.0)) continue;
      const double factor = std::sqrt(squares[g] / c.redundancy);
      largest_change = std::max(largest_change, std::abs(factor - 1.0));
      scaleGroup(&out.data, row_group, static_cast<int>(g), factor);
      c.sigma *= factor;
    }
    if (largest_change < options.tolerance) {
      out.converged = true;
      out.message = fmt::format("the sigmas stopped changing after {} fits", out.iterations);
      break;
    }
  }
  for (VarianceComponent& c : out.components) {
    c.standard_error = c.redundancy > 0.0 ? c.sigma / std::sqrt(2.0 * c.redundancy) : 0.0;
  }
  if (!out.converged) out.iterations = options.max_iterations;
  return out;
}

nlohmann::json toJson(const VarianceComponentResult& result) {
  nlohmann::json groups = nlohmann::json::array();
  for (const VarianceComponent& c : result.components) {
    groups.push_back({{"name", c.name()},
                      {"instrument", c.instrument},
                      {"kind", c.orientation ? "orientation" : "position"},
                      {"unit", c.unit()},
                      {"estimated", c.estimated},
                      {"rows", c.rows},
                      {"redundancy", c.redundancy},
                      {"sigma_given", c.sigma_given},
                      {"sigma", c.sigma},
                      {"standard_error", c.standard_error}});
  }
  return {{"converged", result.converged},
          {"message", result.message},
          {"iterations", result.iterations},
          {"components", groups}};
}

}  // namespace kincal
