// kincal (private): the set-up every calibration solver shares (calibrate, calibrateWithCeres):
// the options checked, the result started at the initial errors, the problem refused with its
// reason when it cannot be solved.
//
//   CalibrationResult result;
//   if (!detail::startCalibration("calibrate", model, data, parameters, options, initial_error,
//                                 &result)) {
//     return result;  // status kInvalidProblem, message says why
//   }
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kincal/identify/levenberg_marquardt.hpp"

namespace kincal::detail {

/// What a solver reports when the model gives non-finite positions at the starting point.
inline constexpr const char* kNonFiniteStart =
    "the model gives non-finite positions at the starting point";

/// Validates `options` (throws InputError), sets result->parameters and result->error (the
/// initial errors, zeros when `initial_error` is empty; throws InputError naming `solver` when
/// its size is not parameterCount(model)). Returns false, with result->status kInvalidProblem and
/// the reason in result->message, when the problem cannot be solved.
bool startCalibration(const char* solver, const KinematicModel& model, const MeasurementSet& data,
                      const std::vector<int>& parameters, const SolverOptions& options,
                      const Eigen::VectorXd& initial_error, CalibrationResult* result);

/// Sets result->status to kInvalidProblem with `why` as its message; returns false.
bool refuseProblem(const std::string& why, CalibrationResult* result);

}  // namespace kincal::detail
