// kincal: machine-readable results (JSON), for scripts and other tools.
//
//   nlohmann::json report;
//   report["identifiability"] = toJson(analysis, model);
//   report["calibration"] = toJson(result, model);
//   writeFileAtomically("report.json", report.dump(2));
//
// Lengths are written in mm and angles in rad; every value that has a unit says it next to it.
#pragma once

#include <nlohmann/json.hpp>

#include "kincal/error_statistics.hpp"
#include "kincal/identifiability.hpp"
#include "kincal/kinematic_model.hpp"
#include "kincal/levenberg_marquardt.hpp"
#include "kincal/measurement_residuals.hpp"

namespace kincal {

/// {"count", "mean_mm", "std_mm", "max_mm", "rms_mm", "p95_mm"}.
nlohmann::json toJson(const ErrorStatistics& stats);

/// Orientation error statistics: count, mean_deg, std_deg, max_deg, rms_deg, p95_deg.
nlohmann::json toJson(const AngularErrorStatistics& stats);

/// The model's parameters: [{"index", "name", "unit", "nominal", "free_by_default"}].
nlohmann::json parametersToJson(const KinematicModel& model);

/// Names, candidates, identifiable and removed sets (by name), every elimination step with its
/// condition numbers and look-alikes, singular values, rank, message.
nlohmann::json toJson(const IdentifiabilityResult& result);

/// Status, message, iterations, identified values with units, the per-iteration statistics,
/// initial and final error statistics.
nlohmann::json toJson(const CalibrationResult& result, const KinematicModel& model);

}  // namespace kincal
