#include "kincal/io/json_report.hpp"

#include <cmath>

namespace kincal {
namespace {

// JSON has no infinity: an unbounded condition number is written as null with a note.
nlohmann::json number(double x) {
  if (std::isfinite(x)) return x;
  return nullptr;
}

nlohmann::json namesOf(const std::vector<int>& indices, const std::vector<std::string>& names) {
  nlohmann::json out = nlohmann::json::array();
  for (int i : indices) out.push_back(names.at(static_cast<size_t>(i)));
  return out;
}

}  // namespace

nlohmann::json toJson(const ErrorStatistics& stats) {
  return {{"count", stats.count},       {"mean_mm", stats.mean_mm}, {"std_mm", stats.std_mm},
          {"max_mm", stats.max_mm},     {"rms_mm", stats.rms_mm},   {"p95_mm", stats.p95_mm}};
}

nlohmann::json toJson(const AngularErrorStatistics& stats) {
  return {{"count", stats.count},     {"mean_deg", stats.mean_deg}, {"std_deg", stats.std_deg},
          {"max_deg", stats.max_deg}, {"rms_deg", stats.rms_deg},   {"p95_deg", stats.p95_deg}};
}

nlohmann::json parametersToJson(const KinematicModel& model) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    out.push_back({{"index", k},
                   {"name", t.parameter_name},
                   {"transform", transformSymbol(t.motion, t.axis)},
                   {"unit", parameterUnit(t.motion)},
                   {"nominal", t.nominal},
                   {"joint", t.joint >= 0 ? nlohmann::json(model.joints[static_cast<size_t>(
                                                               t.joint)].name)
                                          : nlohmann::json(nullptr)},
                   {"free_by_default", t.identify}});
  }
  return out;
}

nlohmann::json toJson(const IdentifiabilityResult& result) {
  nlohmann::json steps = nlohmann::json::array();
  for (const EliminationStep& s : result.steps) {
    nlohmann::json aliases = nlohmann::json::array();
    for (const Alias& a : s.aliases) {
      aliases.push_back({{"name", a.name}, {"ratio", a.ratio}, {"weight", a.weight}});
    }
    steps.push_back({{"removed", s.name},
                     {"parameters_before", s.parameters_before},
                     {"condition_before", number(s.condition_before)},
                     {"condition_after", number(s.condition_after)},
                     {"smallest_singular_value", s.smallest_singular_value},
                     {"exactly_redundant", s.exactly_redundant},
                     {"acts_like", aliases},
                     {"alias_fit_residual", s.alias_fit_residual},
                     {"explanation", s.explanation}});
  }
  std::vector<double> singular(result.singular_values.data(),
                               result.singular_values.data() + result.singular_values.size());
  return {{"parameter_names", result.names},
          {"candidates", namesOf(result.candidates, result.names)},
          {"identifiable", namesOf(result.identifiable, result.names)},
          {"removed", namesOf(result.removed, result.names)},
          {"elimination_steps", steps},
          {"equations", result.equations},
          {"numerical_rank", result.numerical_rank},
          {"condition_initial", number(result.condition_initial)},
          {"condition_final", number(result.condition_final)},
          {"condition_unscaled", number(result.condition_unscaled)},
          {"reached_threshold", result.reached_threshold},
          {"singular_values_scaled", singular},
          {"message", result.message},
          {"note", "condition numbers are of the column-scaled Jacobian; null means infinite"}};
}

nlohmann::json toJson(const CalibrationResult& result, const KinematicModel& model) {
  nlohmann::json identified = nlohmann::json::array();
  for (int k : result.parameters) {
    const ElementaryTransform& t = model.chain.at(static_cast<size_t>(k));
    identified.push_back({{"name", t.parameter_name},
                          {"unit", parameterUnit(t.motion)},
                          {"nominal", t.nominal},
                          {"error", result.error.size() > k ? result.error[k] : 0.0},
                          {"calibrated", t.nominal + (result.error.size() > k ? result.error[k] : 0.0)}});
  }
  nlohmann::json history = nlohmann::json::array();
  for (const IterationRecord& h : result.history) {
    history.push_back({{"iteration", h.iteration},
                       {"accepted", h.accepted},
                       {"mu", h.mu},
                       {"cost_mm2", h.cost},
                       {"errors", toJson(h.errors)}});
  }
  return {{"status", statusName(result.status)},
          {"usable", result.usable()},
          {"message", result.message},
          {"iterations", result.iterations},
          {"identified_parameters", identified},
          {"history", history},
          {"initial_errors", toJson(result.initial)},
          {"final_errors", toJson(result.final)},
          {"errors_are", "norms of measured minus modelled TCP positions on the fitted poses"}};
}

}  // namespace kincal
