#include "kincal/measure/fit_quality.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "kincal/input_error.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

// Sums of squares of the residual rows of one kind, and each row's |r / sigma|.
struct RowSums {
  std::vector<double> ratios;
  int rows = 0;
  double residual = 0.0;  // sum r^2 (mm^2 or rad^2)
  double sigma = 0.0;     // sum sigma^2
  double ratio = 0.0;     // sum (r / sigma)^2
  void add(double r, double s) {
    ++rows;
    residual += r * r;
    sigma += s * s;
    ratio += (r / s) * (r / s);
    ratios.push_back(std::abs(r / s));
  }
  // 1.4826 times the median |r / sigma|: the ratio a normal sample has, unmoved by a few gross
  // errors (which the robust loss and the suspicious-measurement check are for).
  double robustRatio() {
    if (ratios.empty()) return 0.0;
    const size_t middle = ratios.size() / 2;
    std::nth_element(ratios.begin(), ratios.begin() + static_cast<long>(middle), ratios.end());
    return 1.4826 * ratios[middle];
  }
  double rms(double sum) const { return rows > 0 ? std::sqrt(sum / rows) : 0.0; }
  // RMS length of the 3-vectors the rows make up (|position error|, orientation angle).
  double rmsLength(double sum) const { return rows > 0 ? std::sqrt(3.0 * sum / rows) : 0.0; }
};

std::string positionVerdict(const FitQuality& q, const FitQualityOptions& o) {
  return fmt::format("position error {:.4g} mm rms, typically {:.3g} times its standard "
                     "deviation ({:.4g} mm per coordinate){}",
                     q.position_rms_mm, q.position_robust_ratio, q.position_sigma_mm,
                     q.position_poor ? fmt::format(", above the limit of {:g}", o.max_sigma_ratio)
                                     : "");
}

std::string orientationVerdict(const FitQuality& q, const FitQualityOptions& o) {
  std::string limit;
  if (q.orientation_poor && q.orientation_robust_ratio <= o.max_sigma_ratio) {
    limit = fmt::format(", above the limit of {:g} deg", o.max_orientation_rms_deg);
  } else if (q.orientation_poor) {
    limit = fmt::format(", above the limit of {:g}", o.max_sigma_ratio);
  }
  return fmt::format("orientation error {:.4g} deg rms, typically {:.3g} times its standard "
                     "deviation ({:.4g} deg per axis){}",
                     q.orientation_rms_deg, q.orientation_robust_ratio, q.orientation_sigma_deg,
                     limit);
}

}  // namespace

void FitQualityOptions::validate() const {
  if (!(std::isfinite(max_sigma_ratio) && max_sigma_ratio > 0.0)) {
    throw InputError("fit quality: max_sigma_ratio must be a positive number");
  }
  if (!(std::isfinite(max_orientation_rms_deg) && max_orientation_rms_deg > 0.0)) {
    throw InputError("fit quality: max_orientation_rms_deg must be a positive angle (deg)");
  }
}

FitQuality assessFitQuality(const KinematicModel& model, const Eigen::VectorXd& error,
                            const MeasurementSet& data, const FitQualityOptions& options) {
  options.validate();
  const Eigen::VectorXd b = weightedResiduals(model, data, error);
  RowSums position, orientation;
  int row = 0;
  for (const Measurement& m : data.measurements) {
    for (int r = 0; r < m.rows(); ++r) {
      const double s = m.sigma(r);
      (r < 3 ? position : orientation).add(b[row + r] * s, s);
    }
    row += m.rows();
  }
  FitQuality q;
  q.position_rows = position.rows;
  q.position_rms_mm = position.rmsLength(position.residual);
  q.position_sigma_mm = position.rms(position.sigma);
  q.position_ratio = position.rms(position.ratio);
  q.orientation_rows = orientation.rows;
  q.orientation_rms_deg = orientation.rmsLength(orientation.residual) * kRadToDeg;
  q.orientation_sigma_deg = orientation.rms(orientation.sigma) * kRadToDeg;
  q.orientation_ratio = orientation.rms(orientation.ratio);
  q.position_robust_ratio = position.robustRatio();
  q.orientation_robust_ratio = orientation.robustRatio();
  q.position_poor = !(q.position_robust_ratio <= options.max_sigma_ratio);
  // The typical orientation angle, robustly: sqrt(3) times the robust per-axis error.
  const double typical_angle_deg =
      std::sqrt(3.0) * q.orientation_robust_ratio * q.orientation_sigma_deg;
  q.orientation_poor = orientation.rows > 0 &&
                       !(q.orientation_robust_ratio <= options.max_sigma_ratio &&
                         typical_angle_deg <= options.max_orientation_rms_deg);
  q.poor = q.position_poor || q.orientation_poor;
  q.message = positionVerdict(q, options);
  if (orientation.rows > 0) q.message += "; " + orientationVerdict(q, options);
  q.message += q.poor ? ": the model does not explain the measurements"
                      : ": the model explains the measurements";
  return q;
}

nlohmann::json toJson(const FitQuality& q) {
  nlohmann::json out = {{"poor", q.poor},
                        {"message", q.message},
                        {"position_rows", q.position_rows},
                        {"position_rms_mm", q.position_rms_mm},
                        {"position_sigma_mm", q.position_sigma_mm},
                        {"position_ratio", q.position_ratio},
                        {"position_robust_ratio", q.position_robust_ratio},
                        {"position_poor", q.position_poor}};
  if (q.orientation_rows > 0) {
    out["orientation_rows"] = q.orientation_rows;
    out["orientation_rms_deg"] = q.orientation_rms_deg;
    out["orientation_sigma_deg"] = q.orientation_sigma_deg;
    out["orientation_ratio"] = q.orientation_ratio;
    out["orientation_robust_ratio"] = q.orientation_robust_ratio;
    out["orientation_poor"] = q.orientation_poor;
  }
  return out;
}

}  // namespace kincal
