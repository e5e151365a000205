#include "kincal/identify/joint_error_selection.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace kincal {
namespace {

bool contains(const std::vector<int>& v, int k) { return std::find(v.begin(), v.end(), k) != v.end(); }

/// `set` with the coefficients of `family` that are among `candidates`, in chain order.
std::vector<int> withFamily(const KinematicModel& model, const std::vector<int>& set,
                            const std::vector<int>& candidates, JointErrorFamily family) {
  std::vector<int> out = set;
  for (int k : jointErrorParameters(model, family)) {
    if (contains(candidates, k)) out.push_back(k);
  }
  std::sort(out.begin(), out.end());
  return out;
}

const CandidateModel* chosenOf(const ModelSelection& s) {
  if (!s.ok || s.chosen < 0) return nullptr;
  const CandidateModel& c = s.candidates[static_cast<size_t>(s.chosen)];
  return std::isfinite(c.criterion) ? &c : nullptr;
}

FamilyTrial trialOf(const ModelSelection& s, std::vector<JointErrorFamily> families) {
  FamilyTrial trial;
  trial.families = std::move(families);
  trial.geometry_only = trial.families.empty();
  if (!trial.geometry_only) trial.added = trial.families.back();
  const CandidateModel* c = chosenOf(s);
  trial.ok = c != nullptr;
  if (c != nullptr) {
    trial.press_rms_mm = c->press_rms_mm;
    trial.criterion = c->criterion;
    trial.parameters = static_cast<int>(c->parameters.size());
  }
  return trial;
}

/// The mean fall of the held-out loss from `before` to `after`, configuration by configuration,
/// and its standard error.
void pairedGain(const CandidateModel& before, const CandidateModel& after, double* gain,
                double* standard_error) {
  const size_t n = std::min(before.group_loss.size(), after.group_loss.size());
  if (n < 2) {
    *gain = before.criterion - after.criterion;
    *standard_error = std::numeric_limits<double>::infinity();
    return;
  }
  double sum = 0.0, sum2 = 0.0;
  for (size_t g = 0; g < n; ++g) {
    const double d = before.group_loss[g] - after.group_loss[g];
    sum += d;
    sum2 += d * d;
  }
  const double mean = sum / static_cast<double>(n);
  const double variance = std::max(0.0, (sum2 - n * mean * mean) / static_cast<double>(n - 1));
  *gain = mean;
  *standard_error = std::sqrt(variance / static_cast<double>(n));
}

}  // namespace

JointErrorSelection selectJointErrorFamilies(const KinematicModel& model,
                                             const MeasurementSet& data,
                                             const std::vector<int>& candidates,
                                             const ModelSelectionOptions& options,
                                             const Eigen::VectorXd& start,
                                             double standard_errors) {
  JointErrorSelection out;
  // The trials need the choice alone; the set kept gets its curve when asked: the last trial is
  // run with it (when kept, it is the set), else the set kept is selected again.
  ModelSelectionOptions trial_options = options;
  trial_options.curve = false;
  std::vector<JointErrorFamily> families_to_try;
  for (JointErrorFamily family : jointErrorFamilies(model)) {
    const std::vector<int> tried = withFamily(model, {}, candidates, family);
    if (!tried.empty()) families_to_try.push_back(family);
  }
  out.candidates = geometryCandidates(model, candidates);
  out.selection = selectModel(model, data, out.candidates,
                              families_to_try.empty() ? options : trial_options, start);
  bool has_curve = families_to_try.empty() || !options.curve;
  out.trials.push_back(trialOf(out.selection, {}));
  out.trials.back().kept = true;
  for (size_t f = 0; f < families_to_try.size(); ++f) {
    const JointErrorFamily family = families_to_try[f];
    const bool last = f + 1 == families_to_try.size();
    const std::vector<int> tried = withFamily(model, out.candidates, candidates, family);
    std::vector<JointErrorFamily> families = out.kept;
    families.push_back(family);
    ModelSelection s = selectModel(model, data, tried, last ? options : trial_options, start);
    FamilyTrial trial = trialOf(s, families);
    const CandidateModel* before = chosenOf(out.selection);
    const CandidateModel* after = chosenOf(s);
    if (after != nullptr && before == nullptr) {
      trial.kept = true;
    } else if (after != nullptr) {
      pairedGain(*before, *after, &trial.gain, &trial.gain_standard_error);
      trial.kept = trial.gain > standard_errors * trial.gain_standard_error;
    }
    if (trial.kept) {
      out.kept = families;
      out.candidates = tried;
      out.selection = std::move(s);
      has_curve = last || !options.curve;
    }
    out.trials.push_back(trial);
  }
  if (!has_curve) out.selection = selectModel(model, data, out.candidates, options, start);
  return out;
}

std::string familyTrialsText(const std::vector<FamilyTrial>& trials) {
  std::string out = "joint error families (estimated held-out position rms, leave one "
                    "configuration out):\n";
  for (const FamilyTrial& t : trials) {
    std::string label = "geometry alone";
    if (!t.geometry_only) label = fmt::format("+ {}", jointErrorFamilyName(t.added));
    if (!t.ok) {
      out += fmt::format("  {:<22} no usable fit\n", label);
      continue;
    }
    out += fmt::format("  {:<22} {:8.4f} mm  {:3d} parameters", label, t.press_rms_mm,
                       t.parameters);
    if (!t.geometry_only) {
      out += fmt::format("  loss {:+.3g} +- {:.2g} sigma^2 per configuration: {}", -t.gain,
                         t.gain_standard_error, t.kept ? "kept" : "left out");
    }
    out += "\n";
  }
  return out;
}

}  // namespace kincal
