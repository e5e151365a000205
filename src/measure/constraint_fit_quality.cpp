// The constraint rows of a fit against their sigmas: contacts and known distances.
#include "kincal/measure/constraint_fit_quality.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace kincal {
namespace {

constexpr double kMedianOfNormal = 0.6744897501960817;   // median |z|, z ~ N(0, 1)
constexpr double kMedianOf3dNormal = 1.5381722544550522;  // median |z|, z ~ N(0, I_3)

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle), values.end());
  return values[middle];
}

}  // namespace

ConstraintFitQuality assessConstraintFitQuality(const ConstraintSet& set,
                                                const ConsistencyReport& after,
                                                const FitQualityOptions& options) {
  options.validate();
  ConstraintFitQuality q;
  std::vector<double> contacts;
  for (size_t g = 0; g < set.groups.size() && g < after.groups.size(); ++g) {
    const ConstraintGroup& group = set.groups[g];
    const double scale = group.kind == ConstraintKind::kPlane ? group.sigma_mm * kMedianOfNormal
                                                              : group.sigma_mm * kMedianOf3dNormal;
    for (double d : after.groups[g].row_mm) contacts.push_back(std::abs(d) / scale);
  }
  q.contact_ratio = median(contacts);
  std::vector<double> distances, errors;
  for (size_t i = 0; i < set.distances.size() && i < after.distances.size(); ++i) {
    errors.push_back(after.distances[i].error_mm);
    distances.push_back(after.distances[i].error_mm / (set.distances[i].sigma_mm * kMedianOfNormal));
  }
  q.distance_ratio = median(distances);
  q.distance_error_mm = median(errors);
  const double limit = options.max_sigma_ratio;
  q.poor = q.contact_ratio > limit || q.distance_ratio > limit;
  if (!q.poor) {
    q.message = fmt::format("the fit explains its rows: contacts {:.2g} sigma{}", q.contact_ratio,
                            distances.empty() ? std::string()
                                              : fmt::format(", distances {:.2g} sigma",
                                                            q.distance_ratio));
    return q;
  }
  std::string what;
  if (q.distance_ratio > limit) {
    what = fmt::format("the known distances are missed by {:.3g} mm typically ({:.3g} sigma)",
                       q.distance_error_mm, q.distance_ratio);
  }
  if (q.contact_ratio > limit) {
    what += fmt::format("{}the contacts sit {:.3g} sigma from their points or planes typically",
                        what.empty() ? "" : "; ", q.contact_ratio);
  }
  q.message = fmt::format("{} (limit {:g}): a set-up mistake (joint unit, model, socket "
                          "distance) rather than a calibration",
                          what, limit);
  return q;
}

nlohmann::json toJson(const ConstraintFitQuality& quality) {
  return {{"poor", quality.poor},
          {"message", quality.message},
          {"contact_ratio", quality.contact_ratio},
          {"distance_ratio", quality.distance_ratio},
          {"distance_error_mm", quality.distance_error_mm}};
}

}  // namespace kincal
