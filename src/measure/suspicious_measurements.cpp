#include "kincal/measure/suspicious_measurements.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "kincal/measure/measurement_residuals.hpp"

namespace kincal {

std::vector<SuspiciousMeasurement> findSuspiciousMeasurements(const KinematicModel& model,
                                                              const Eigen::VectorXd& error,
                                                              const MeasurementSet& data,
                                                              double factor,
                                                              double floor_sigma) {
  std::vector<SuspiciousMeasurement> out;
  if (data.size() == 0) return out;
  const MeasurementErrors errors = measurementErrors(model, error, data);
  std::vector<double> sorted = errors.weighted_sigma;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  const double median = n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  const double limit = std::max(factor * median, floor_sigma);
  for (int i = 0; i < data.size(); ++i) {
    const double w = errors.weighted_sigma[static_cast<size_t>(i)];
    if (w <= limit) continue;
    SuspiciousMeasurement s;
    s.index = i;
    s.source_line = data.measurements[static_cast<size_t>(i)].source_line;
    s.weighted_sigma = w;
    s.ratio_to_median = median > 0.0 ? w / median : 0.0;
    s.position_error_mm = errors.position_mm[static_cast<size_t>(i)];
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const SuspiciousMeasurement& a,
                                       const SuspiciousMeasurement& b) {
    return a.weighted_sigma > b.weighted_sigma;
  });
  return out;
}

nlohmann::json toJson(const std::vector<SuspiciousMeasurement>& suspicious) {
  nlohmann::json out = nlohmann::json::array();
  for (const SuspiciousMeasurement& s : suspicious) {
    out.push_back({{"index", s.index},
                   {"line", s.source_line},
                   {"weighted_residual_sigma", s.weighted_sigma},
                   {"ratio_to_median", s.ratio_to_median},
                   {"position_error_mm", s.position_error_mm}});
  }
  return out;
}

}  // namespace kincal
