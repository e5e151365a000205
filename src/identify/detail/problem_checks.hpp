// kincal (private): what makes a calibration problem unsolvable, shared by every solver.
//
//   std::string why = detail::describeInvalid(model, data, parameters, start_error);
//   if (!why.empty()) { result.status = SolverStatus::kInvalidProblem; result.message = why; }
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kincal/model/kinematic_model.hpp"
#include "kincal/measure/measurement.hpp"

namespace kincal::detail {

/// Empty when the problem can be solved; otherwise why not, in a sentence.
inline std::string describeInvalid(const KinematicModel& model, const MeasurementSet& data,
                                   const std::vector<int>& parameters,
                                   const Eigen::VectorXd& error) {
  if (parameters.empty()) return "no parameters to identify";
  for (int p : parameters) {
    if (p < 0 || p >= parameterCount(model)) return "parameter index out of range";
  }
  const int equations = residualRows(data);
  if (equations < static_cast<int>(parameters.size())) {
    return "fewer equations (" + std::to_string(equations) + " from " +
           std::to_string(data.size()) + " poses) than parameters to identify (" +
           std::to_string(parameters.size()) + ")";
  }
  if (!error.allFinite()) return "the starting parameter errors are not finite";
  for (const Measurement& m : data.measurements) {
    if (m.q.size() != jointCount(model)) {
      return "a measurement has " + std::to_string(m.q.size()) + " joint values, the model " +
             std::to_string(jointCount(model)) + " joints";
    }
    if (!m.q.allFinite() || !m.p_world_tcp_mm.allFinite() ||
        (m.has_orientation && !m.R_world_tcp.allFinite())) {
      return "a measurement holds a value that is not finite";
    }
    if (!(m.sigma_position_mm.array() > 0.0).all() || !m.sigma_position_mm.allFinite() ||
        (m.has_orientation && (!(m.sigma_orientation_rad.array() > 0.0).all() ||
                               !m.sigma_orientation_rad.allFinite()))) {
      return "a measurement has a standard deviation that is not a positive number";
    }
    if (m.target < -1 || m.target >= static_cast<int>(model.targets.size())) {
      return "a measurement names target " + std::to_string(m.target) + ", the model has " +
             std::to_string(model.targets.size()) + " targets";
    }
  }
  return "";
}

}  // namespace kincal::detail
