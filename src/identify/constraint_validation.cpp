#include "kincal/identify/constraint_validation.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "kincal/identify/constraint_identifiability.hpp"
#include "kincal/identify/prior_widths.hpp"
#include "kincal/input_error.hpp"
#include "kincal/measure/constraint_compliance.hpp"
#include "kincal/measure/constraint_metrics.hpp"
#include "kincal/measure/constraint_residuals.hpp"

namespace kincal {
namespace {

/// The fold's calibration from `train` by the analysis, prior and solver of `o`.
ConstraintCalibrationResult fitFold(const KinematicModel& model, const ConstraintSet& train,
                                    const std::vector<int>& candidates,
                                    const ConstraintCrossValidationOptions& o) {
  const Eigen::VectorXd start = constraintClosedFormStart(model, train);
  const ConstraintIdentifiability a =
      analyzeConstraintIdentifiability(model, train, candidates, o.analysis, start);
  ConstraintCalibrationOptions solver = o.solver;
  if (o.prior_scale > 0.0) {
    solver.prior_sigma = constraintPriorSigmas(model, a.analysis, o.prior_scale,
                                               o.tolerance_length_mm, o.tolerance_angle_rad);
  }
  return calibrateConstraints(model, train, a.analysis.identifiable, solver, start);
}

/// Runs `fit` on a fold's training rows: usable or not, and the unknowns it identified.
ConstraintCalibrationResult fitted(const ConstraintFoldFit& fit, const ConstraintSet& train,
                                   ConstraintFold* fold) {
  ConstraintCalibrationResult r = fit(train);
  fold->parameters = static_cast<int>(r.parameters.size() + r.compliance_joints.size());
  fold->usable = r.usable();
  return r;
}

/// The distance (mm) of each held-out configuration from the centroid of its group's training
/// configurations.
std::vector<double> heldOutDistances_mm(const KinematicModel& model, const ConstraintSet& train,
                                        const ConstraintSet& test, const Eigen::VectorXd& error) {
  std::vector<double> out;
  for (size_t g = 0; g < test.groups.size(); ++g) {
    if (test.groups[g].configurations.empty() || test.groups[g].kind != ConstraintKind::kFixedPoint) {
      continue;
    }
    const Eigen::Vector3d centre = groupPoints(model, train.groups[g], error).rowwise().mean();
    const Eigen::Matrix3Xd P = groupPoints(model, test.groups[g], error);
    const Eigen::VectorXd d = (P.colwise() - centre).colwise().norm().transpose();
    out.insert(out.end(), d.data(), d.data() + d.size());
  }
  return out;
}

double mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

/// Every configuration's distance (mm) from its group's centroid, or from its plane.
std::vector<double> consistencyDistances_mm(const ConsistencyReport& report) {
  std::vector<double> out;
  for (const GroupConsistency& g : report.groups) {
    for (double v : g.row_mm) out.push_back(std::abs(v));
  }
  return out;
}

void splitByConfiguration(const ConstraintSet& set, int folds, int fold, ConstraintSet* train,
                          ConstraintSet* test) {
  *train = set;
  *test = set;
  for (size_t g = 0; g < set.groups.size(); ++g) {
    train->groups[g].configurations.clear();
    train->groups[g].sources.clear();
    test->groups[g].configurations.clear();
    test->groups[g].sources.clear();
    const ConstraintGroup& group = set.groups[g];
    for (size_t i = 0; i < group.configurations.size(); ++i) {
      ConstraintGroup& to = static_cast<int>(i % folds) == fold ? test->groups[g] : train->groups[g];
      to.configurations.push_back(group.configurations[i]);
      if (i < group.sources.size()) to.sources.push_back(group.sources[i]);
    }
  }
}

void addFold(ConstraintCrossValidation* cv, ConstraintFold fold) {
  if (!fold.usable) ++cv->unusable_folds;
  cv->folds.push_back(std::move(fold));
}

void summarise(ConstraintCrossValidation* cv) {
  double before = 0.0, after = 0.0;
  int n = 0;
  for (const ConstraintFold& f : cv->folds) {
    if (!f.usable) continue;
    before += f.before_mm * f.configurations;
    after += f.after_mm * f.configurations;
    n += f.configurations;
  }
  cv->mean_before_mm = n > 0 ? before / n : 0.0;
  cv->mean_after_mm = n > 0 ? after / n : 0.0;
}

}  // namespace

int constraintConfigurationFolds(const ConstraintSet& set, int wanted) {
  size_t smallest = std::numeric_limits<size_t>::max();
  for (const ConstraintGroup& g : set.groups) smallest = std::min(smallest, g.configurations.size());
  for (int k = wanted; k >= 2; --k) {
    const size_t held_out = (smallest + static_cast<size_t>(k) - 1) / static_cast<size_t>(k);
    if (smallest >= held_out + 2) return k;
  }
  return 0;
}

std::vector<double> constraintPriorSigmas(const KinematicModel& model,
                                          const IdentifiabilityResult& analysis, double scale,
                                          double tolerance_length_mm, double tolerance_angle_rad) {
  std::vector<double> sigma =
      priorSigmas(model, scale * tolerance_length_mm, scale * tolerance_angle_rad);
  widenForRedundancies(analysis.steps, sigma);
  return sigma;
}

void ConstraintCrossValidationOptions::validate() const {
  if (split == ConstraintSplit::kByConfiguration && folds < 2) {
    throw InputError(fmt::format("cross-validation by configuration: {} folds; expected at least 2", folds));
  }
  if (!(prior_scale >= 0.0) || !(tolerance_length_mm > 0.0) || !(tolerance_angle_rad > 0.0)) {
    throw InputError(fmt::format("constraint prior: scale {} (expected 0 or more), tolerances "
                                 "{} mm and {} rad (expected positive)",
                                 prior_scale, tolerance_length_mm, tolerance_angle_rad));
  }
  analysis.validate();
  solver.validate();
}

ConstraintCrossValidation crossValidateConstraints(const KinematicModel& model,
                                                   const ConstraintSet& set,
                                                   const std::vector<int>& candidates,
                                                   const ConstraintCrossValidationOptions& o) {
  o.validate();
  const ConstraintFoldFit fit = [&](const ConstraintSet& train) {
    return fitFold(model, train, candidates, o);
  };
  return crossValidateConstraints(model, set, fit, o);
}

ConstraintCrossValidation crossValidateConstraints(const KinematicModel& model,
                                                   const ConstraintSet& set,
                                                   const ConstraintFoldFit& fit,
                                                   const ConstraintCrossValidationOptions& o) {
  o.validate();
  ConstraintCrossValidation cv;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  if (o.split == ConstraintSplit::kByToolPosition) {
    const std::vector<std::string> positions = toolPositions(set);
    if (positions.size() < 2) {
      throw InputError("cross-validation by tool position needs at least 2 tool positions");
    }
    for (const std::string& p : positions) {
      const ConstraintSet train = selectPositions(set, {p}, false);
      const ConstraintSet test = selectPositions(set, {p}, true);
      ConstraintFold fold;
      fold.held_out = p;
      fold.configurations = configurationCount(test);
      const ConstraintCalibrationResult r = fitted(fit, train, &fold);
      fold.before_mm = constraintConsistency(model, test, zero).mean_mm;
      if (fold.usable) {
        const ConsistencyReport after =
            constraintConsistency(model, deflectedConstraintSet(model, test, r.compliance), r.error);
        fold.after_mm = after.mean_mm;
        fold.errors_mm = consistencyDistances_mm(after);
      }
      addFold(&cv, fold);
    }
  } else {
    for (int f = 0; f < o.folds; ++f) {
      ConstraintSet train, test;
      splitByConfiguration(set, o.folds, f, &train, &test);
      ConstraintFold fold;
      fold.held_out = fmt::format("configurations i mod {} = {}", o.folds, f);
      fold.configurations = configurationCount(test);
      for (const ConstraintGroup& g : train.groups) {
        if (g.configurations.size() < 2) {
          throw InputError(fmt::format("cross-validation by configuration: group '{}' keeps "
                                       "{} configuration(s) in a fold; use fewer folds",
                                       g.name, g.configurations.size()));
        }
      }
      const ConstraintCalibrationResult r = fitted(fit, train, &fold);
      fold.before_mm = mean(heldOutDistances_mm(model, train, test, zero));
      if (fold.usable) {
        fold.errors_mm = heldOutDistances_mm(model, deflectedConstraintSet(model, train, r.compliance),
                                             deflectedConstraintSet(model, test, r.compliance),
                                             r.error);
        fold.after_mm = mean(fold.errors_mm);
      }
      addFold(&cv, fold);
    }
  }
  summarise(&cv);
  return cv;
}

nlohmann::json toJson(const ConstraintCrossValidation& result) {
  nlohmann::json folds = nlohmann::json::array();
  for (const ConstraintFold& f : result.folds) {
    folds.push_back({{"held_out", f.held_out},
                     {"configurations", f.configurations},
                     {"usable", f.usable},
                     {"parameters", f.parameters},
                     {"before_mm", f.before_mm},
                     {"after_mm", f.after_mm}});
  }
  return {{"folds", folds},
          {"mean_before_mm", result.mean_before_mm},
          {"mean_after_mm", result.mean_after_mm},
          {"unusable_folds", result.unusable_folds}};
}

}  // namespace kincal
