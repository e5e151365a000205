#include "identify/detail/problem_setup.hpp"

#include "identify/detail/problem_checks.hpp"
#include "kincal/input_error.hpp"

namespace kincal::detail {

bool refuseProblem(const std::string& why, CalibrationResult* result) {
  result->status = SolverStatus::kInvalidProblem;
  result->message = why;
  return false;
}

bool startCalibration(const char* solver, const KinematicModel& model, const MeasurementSet& data,
                      const std::vector<int>& parameters, const SolverOptions& options,
                      const Eigen::VectorXd& initial_error, CalibrationResult* result) {
  options.validate();
  const int n = parameterCount(model);
  result->parameters = parameters;
  result->error = initial_error.size() == 0 ? Eigen::VectorXd::Zero(n) : initial_error;
  if (result->error.size() != n) {
    throw InputError(std::string(solver) + ": the initial error vector has " +
                     std::to_string(result->error.size()) + " entries, the model " +
                     std::to_string(n) + " parameters");
  }
  const std::string invalid = describeInvalid(model, data, parameters, result->error);
  if (!invalid.empty()) return refuseProblem(invalid, result);
  return true;
}

}  // namespace kincal::detail
