// The prior's width for constraint rows: the tolerance, widened while the cross-validation says
// clearly that a wider one predicts better.
#include "kincal/identify/constraint_selection.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "kincal/input_error.hpp"

namespace kincal {
namespace {

/// The independent held-out errors (mm): each configuration's when the folds hold out
/// configurations; each fold's mean when they hold out whole tool positions, whose
/// configurations share the position and are not independent. Empty when a fold is unusable.
std::vector<double> heldOutUnits_mm(const ConstraintCrossValidation& cv, ConstraintSplit split) {
  std::vector<double> out;
  for (const ConstraintFold& f : cv.folds) {
    if (!f.usable) return {};
    if (split == ConstraintSplit::kByToolPosition) {
      out.push_back(f.after_mm);
    } else {
      out.insert(out.end(), f.errors_mm.begin(), f.errors_mm.end());
    }
  }
  return out;
}

/// Mean of narrower - wider over the held-out units, and its standard error; false when the
/// two cannot be paired (an unusable fold, different sizes, fewer than 2).
bool pairedImprovement(const std::vector<double>& narrower, const std::vector<double>& wider,
                       double* mean, double* standard_error) {
  const size_t n = narrower.size();
  if (n < 2 || wider.size() != n) return false;
  double sum = 0.0, sum2 = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double d = narrower[i] - wider[i];
    sum += d;
    sum2 += d * d;
  }
  *mean = sum / static_cast<double>(n);
  const double variance = (sum2 - static_cast<double>(n) * *mean * *mean) / static_cast<double>(n - 1);
  *standard_error = std::sqrt(std::max(variance, 0.0) / static_cast<double>(n));
  return true;
}

ConstraintPriorCandidate scored(const KinematicModel& model, const ConstraintSet& set,
                                const std::vector<int>& candidates,
                                const ConstraintSelectionOptions& options, double scale,
                                std::vector<double>* errors_mm) {
  ConstraintCrossValidationOptions cv = options.cv;
  cv.prior_scale = scale;
  const ConstraintCrossValidation result = crossValidateConstraints(model, set, candidates, cv);
  ConstraintPriorCandidate c;
  c.prior_scale = scale;
  c.cv_mm = result.mean_after_mm;
  c.unusable_folds = result.unusable_folds;
  *errors_mm = heldOutUnits_mm(result, cv.split);
  return c;
}

std::string describe(const ConstraintSelection& s) {
  const ConstraintPriorCandidate& last = s.candidates.back();
  double chosen_mm = 0.0;
  for (const ConstraintPriorCandidate& c : s.candidates) {
    if (c.chosen) chosen_mm = c.cv_mm;
  }
  std::string why;
  if (last.unusable_folds > 0) {
    why = fmt::format("{:g} tolerance{} left {} fold{} unusable", last.prior_scale,
                      last.prior_scale == 1.0 ? "" : "s", last.unusable_folds,
                      last.unusable_folds == 1 ? "" : "s");
  } else if (s.candidates.size() == 1) {
    why = "no wider prior is allowed";
  } else if (last.chosen) {
    why = fmt::format("the widest tried ({:g} tolerances)", last.prior_scale);
  } else {
    why = fmt::format("{:g} tolerances predict no better by {:g} standard errors "
                      "({:+.4f} +- {:.4f} mm)",
                      last.prior_scale, s.widen_standard_errors, last.improvement_mm,
                      last.standard_error_mm);
  }
  return fmt::format(
      "every parameter the analysis keeps, fitted with a Gaussian prior of {:g} x the tolerance "
      "(cross-validated by {}: {:.4f} mm); the tolerance is widened only while a wider prior "
      "predicts clearly better; stopped because {}",
      s.prior_scale, s.split, chosen_mm, why);
}

}  // namespace

void ConstraintSelectionOptions::validate() const {
  cv.validate();
  if (!(max_scale >= 1.0)) {
    throw InputError(fmt::format("constraint selection: widest prior {} tolerances; expected 1 "
                                 "or more", max_scale));
  }
  if (!(widen_standard_errors > 0.0)) {
    throw InputError(fmt::format("constraint selection: {} standard errors; expected a positive "
                                 "number", widen_standard_errors));
  }
}

ConstraintSelection selectConstraintPrior(const KinematicModel& model, const ConstraintSet& set,
                                          const std::vector<int>& candidates,
                                          const ConstraintSelectionOptions& options) {
  options.validate();
  ConstraintSelection s;
  s.tolerance_length_mm = options.cv.tolerance_length_mm;
  s.tolerance_angle_rad = options.cv.tolerance_angle_rad;
  s.widen_standard_errors = options.widen_standard_errors;
  s.split = options.cv.split == ConstraintSplit::kByToolPosition ? "tool position" : "configuration";
  std::vector<double> narrower;
  s.candidates.push_back(scored(model, set, candidates, options, 1.0, &narrower));
  s.prior_scale = 1.0;
  while (2.0 * s.prior_scale <= options.max_scale && !narrower.empty()) {
    std::vector<double> wider;
    ConstraintPriorCandidate c =
        scored(model, set, candidates, options, 2.0 * s.prior_scale, &wider);
    const bool paired = pairedImprovement(narrower, wider, &c.improvement_mm, &c.standard_error_mm);
    s.candidates.push_back(c);
    if (!paired || !(c.improvement_mm > options.widen_standard_errors * c.standard_error_mm)) {
      break;
    }
    s.prior_scale = c.prior_scale;
    narrower = std::move(wider);
  }
  for (ConstraintPriorCandidate& c : s.candidates) c.chosen = c.prior_scale == s.prior_scale;
  s.description = describe(s);
  return s;
}

nlohmann::json toJson(const ConstraintSelection& selection) {
  nlohmann::json candidates = nlohmann::json::array();
  for (const ConstraintPriorCandidate& c : selection.candidates) {
    candidates.push_back({{"prior_scale", c.prior_scale},
                          {"cv_mm", c.cv_mm},
                          {"unusable_folds", c.unusable_folds},
                          {"improvement_mm", c.improvement_mm},
                          {"standard_error_mm", c.standard_error_mm},
                          {"chosen", c.chosen}});
  }
  return {{"rule", "prior"},
          {"description", selection.description},
          {"prior_scale", selection.prior_scale},
          {"tolerance_length_mm", selection.tolerance_length_mm},
          {"tolerance_angle_mrad", selection.tolerance_angle_rad * 1e3},
          {"split", selection.split},
          {"widen_standard_errors", selection.widen_standard_errors},
          {"candidates", candidates}};
}

}  // namespace kincal
