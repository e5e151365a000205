#include "kincal/campaign/selection_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "kincal/input_error.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/random.hpp"

namespace kincal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// The generator of one draw of a trial: true errors (1), poses (2), noise (3), validation (4).
Random trialStream(std::uint64_t seed, int trial, std::uint64_t stream) {
  return Random(mix(mix(mix(seed) ^ (0x5E1EC7ULL + static_cast<std::uint64_t>(trial))) ^ stream));
}

SelectionSpread spreadOf(const std::vector<double>& values) {
  SelectionSpread s;
  double sum = 0.0, squares = 0.0;
  s.min = std::numeric_limits<double>::infinity();
  s.max = -s.min;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++s.count;
    sum += v;
    squares += v * v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  if (s.count == 0) return {kNaN, kNaN, kNaN, kNaN, 0};
  s.mean = sum / s.count;
  s.std = std::sqrt(std::max(0.0, squares / s.count - s.mean * s.mean));
  return s;
}

nlohmann::json toJson(const SelectionSpread& s) {
  const auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nullptr; };
  return {{"mean", number(s.mean)}, {"std", number(s.std)}, {"min", number(s.min)},
          {"max", number(s.max)},   {"count", s.count}};
}

}  // namespace

void SelectionComparisonOptions::validate() const {
  if (trials < 0) throw InputError("selection comparison: trials must not be negative");
  if (poses < 1) throw InputError("selection comparison: poses must be at least 1");
  if (validation_poses < 1) {
    throw InputError("selection comparison: validation poses must be at least 1");
  }
  if (!(errors.length_mm >= 0.0 && errors.angle_rad >= 0.0)) {
    throw InputError("selection comparison: error bounds must not be negative");
  }
  if (selections.empty()) throw InputError("selection comparison: no selection to compare");
  analysis.validate();
  solver.validate();
}

SelectionTrial simulateSelectionTrial(const KinematicModel& model,
                                      const SelectionComparisonOptions& options, int trial) {
  Random error_rng = trialStream(options.seed, trial, 1);
  Random pose_rng = trialStream(options.seed, trial, 2);
  Random noise_rng = trialStream(options.seed, trial, 3);
  Random validation_rng = trialStream(options.seed, trial, 4);
  SelectionTrial t;
  t.true_error = drawParameterErrors(model, options.errors, error_rng);
  t.data = simulateMeasurements(model, t.true_error,
                                randomConfigurations(model, options.poses, pose_rng),
                                options.noise, noise_rng);
  t.validation = simulateMeasurements(
      model, t.true_error, randomConfigurations(model, options.validation_poses, validation_rng),
      NoiseModel::none(), validation_rng);
  return t;
}

CalibrationRunOptions selectionRunOptions(const SelectionComparisonOptions& options,
                                          ParameterSelection selection) {
  CalibrationRunOptions run;
  run.analysis = options.analysis;
  run.solver = options.solver;
  run.reanalyze_at_estimate = false;
  run.selection = selection;
  return run;
}

SelectionComparisonResult compareSelections(const KinematicModel& model,
                                            const SelectionComparisonOptions& options) {
  options.validate();
  SelectionComparisonResult result;
  result.options = options;
  std::vector<std::vector<double>> kept(options.selections.size());
  for (ParameterSelection selection : options.selections) {
    SelectionComparisonRow row;
    row.selection = selection;
    row.name = parameterSelectionName(selection);
    result.rows.push_back(row);
  }
  const std::vector<int> free = defaultFreeParameters(model);
  for (int trial = 0; trial < options.trials; ++trial) {
    const SelectionTrial t = simulateSelectionTrial(model, options, trial);
    for (size_t s = 0; s < result.rows.size(); ++s) {
      SelectionComparisonRow& row = result.rows[s];
      const CalibrationRun run =
          runCalibration(model, t.data, free, selectionRunOptions(options, row.selection));
      if (!run.result.usable()) {
        ++row.unusable;
        row.trial_rms_mm.push_back(kNaN);
        continue;
      }
      row.trial_rms_mm.push_back(positionErrors(model, run.result.error, t.validation).rms_mm);
      kept[s].push_back(static_cast<double>(run.result.parameters.size()));
    }
  }
  for (size_t s = 0; s < result.rows.size(); ++s) {
    result.rows[s].validation_rms_mm = spreadOf(result.rows[s].trial_rms_mm);
    result.rows[s].parameters = spreadOf(kept[s]);
  }
  return result;
}

nlohmann::json toJson(const SelectionComparisonResult& result) {
  const SelectionComparisonOptions& o = result.options;
  nlohmann::json rows = nlohmann::json::array();
  for (const SelectionComparisonRow& row : result.rows) {
    nlohmann::json trials = nlohmann::json::array();
    for (double v : row.trial_rms_mm) {
      trials.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr));
    }
    rows.push_back({{"selection", row.name},
                    {"validation_rms_mm", toJson(row.validation_rms_mm)},
                    {"parameters", toJson(row.parameters)},
                    {"trial_validation_rms_mm", trials},
                    {"unusable", row.unusable}});
  }
  return {{"trials", o.trials},
          {"poses", o.poses},
          {"validation_poses", o.validation_poses},
          {"true_errors", {{"length_mm", o.errors.length_mm}, {"angle_rad", o.errors.angle_rad}}},
          {"true_errors_on", "every parameter of the model"},
          {"noise", o.noise.describe()},
          {"seed", o.seed},
          {"errors_are", "RMS of |true robot - calibrated model| on the validation poses (mm)"},
          {"rows", rows}};
}

std::string selectionComparisonText(const SelectionComparisonResult& result) {
  const SelectionComparisonOptions& o = result.options;
  std::ostringstream out;
  out.precision(4);
  out << "choice of the parameter set: " << o.trials << " true robots with errors on every "
      << "parameter (+-" << o.errors.length_mm << " mm, +-" << o.errors.angle_rad * 1e3
      << " mrad), " << o.poses << " poses, noise " << o.noise.describe() << "; RMS against the "
      << "true robot on " << o.validation_poses << " validation poses:\n";
  out << "  selection   mean mm    std mm     min mm     max mm     parameters\n";
  for (const SelectionComparisonRow& row : result.rows) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-9s %9.4f  %9.4f  %9.4f  %9.4f  %9.1f", row.name.c_str(),
                  row.validation_rms_mm.mean, row.validation_rms_mm.std,
                  row.validation_rms_mm.min, row.validation_rms_mm.max, row.parameters.mean);
    out << line;
    if (row.unusable > 0) out << "  (" << row.unusable << " unusable)";
    out << "\n";
  }
  return out.str();
}

}  // namespace kincal
