#include "kincal/measure/error_statistics.hpp"

#include <algorithm>
#include <cmath>

#include "kincal/model/forward_kinematics.hpp"

namespace kincal {

ErrorStatistics statisticsOf(const std::vector<double>& error_norms_mm) {
  ErrorStatistics s;
  s.count = static_cast<int>(error_norms_mm.size());
  if (s.count == 0) return s;
  double sum = 0.0;
  double sum_squares = 0.0;
  for (double e : error_norms_mm) {
    sum += e;
    sum_squares += e * e;
    s.max_mm = std::max(s.max_mm, e);
  }
  s.mean_mm = sum / s.count;
  s.rms_mm = std::sqrt(sum_squares / s.count);
  double deviation = 0.0;
  for (double e : error_norms_mm) deviation += (e - s.mean_mm) * (e - s.mean_mm);
  s.std_mm = std::sqrt(deviation / s.count);
  std::vector<double> sorted = error_norms_mm;
  std::sort(sorted.begin(), sorted.end());
  const double rank = 0.95 * (s.count - 1);
  const size_t below = static_cast<size_t>(std::floor(rank));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  s.p95_mm = sorted[below] + (rank - static_cast<double>(below)) * (sorted[above] - sorted[below]);
  return s;
}

std::vector<double> positionErrorNorms(const KinematicModel& model, const Eigen::VectorXd& error,
                                       const MeasurementSet& data) {
  std::vector<double> norms;
  norms.reserve(data.measurements.size());
  for (const Measurement& m : data.measurements) {
    const Eigen::Vector3d p_model_mm = forwardKinematics(model, m.q, error, m.target).translation();
    norms.push_back((m.p_world_tcp_mm - p_model_mm).norm());
  }
  return norms;
}

ErrorStatistics positionErrors(const KinematicModel& model, const Eigen::VectorXd& error,
                               const MeasurementSet& data) {
  return statisticsOf(positionErrorNorms(model, error, data));
}

nlohmann::json toJson(const ErrorStatistics& stats) {
  return {{"count", stats.count},       {"mean_mm", stats.mean_mm}, {"std_mm", stats.std_mm},
          {"max_mm", stats.max_mm},     {"rms_mm", stats.rms_mm},   {"p95_mm", stats.p95_mm}};
}

}  // namespace kincal
