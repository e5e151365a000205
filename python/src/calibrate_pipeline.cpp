// kincal Python module: the calibration as `kincal calibrate` runs it, on data in memory.
#include "calibrate_pipeline.hpp"

#include <fmt/core.h>

#include "kincal/identify/identifiability.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/json_report.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/measure/robust_loss.hpp"
#ifdef KINCAL_HAVE_CERES
#include "kincal/identify/ceres_calibration.hpp"
#endif

namespace kincal::python {
namespace {

/// Above this RMS error (mm) of the nominal model, register "auto" finds the frames first.
constexpr double kAutoRegisterRms_mm = 10.0;

/// The parameters that place the frames: the base row, the tool rows and the targets.
std::vector<int> frameParameters(const KinematicModel& model, const std::vector<int>& candidates) {
  std::vector<int> out;
  for (int k : candidates) {
    for (const ChainRow& row : model.rows) {
      const bool frame_row = row.name == "base" || row.name == "tool" ||
                             row.name == "tool_rotation" || row.name.rfind("target.", 0) == 0;
      if (frame_row && k >= row.first && k < row.first + row.count) out.push_back(k);
    }
  }
  return out;
}

int parameterIndex(const KinematicModel& model, const std::string& name, const char* option) {
  const int k = findParameter(model, name);
  if (k < 0) {
    std::string known;
    for (const std::string& n : parameterNames(model)) known += (known.empty() ? "" : ", ") + n;
    throw InputError(std::string(option) + ": model '" + model.name + "' has no parameter '" +
                     name + "'; its parameters are: " + known);
  }
  return k;
}

/// The model's default free set, plus `free`, minus `fixed`.
std::vector<int> chooseCandidates(const KinematicModel& model, const std::vector<std::string>& free,
                                  const std::vector<std::string>& fixed) {
  std::vector<bool> chosen(model.chain.size(), false);
  for (int k : defaultFreeParameters(model)) chosen[static_cast<size_t>(k)] = true;
  for (const std::string& name : free) chosen[static_cast<size_t>(parameterIndex(model, name, "free"))] = true;
  for (const std::string& name : fixed) chosen[static_cast<size_t>(parameterIndex(model, name, "fix"))] = false;
  std::vector<int> out;
  for (size_t k = 0; k < chosen.size(); ++k) {
    if (chosen[k]) out.push_back(static_cast<int>(k));
  }
  return out;
}

/// The cross-validation setting: none, auto (kfold:5 from 10 poses), holdout[:F], kfold[:K], loo.
std::optional<CrossValidationOptions> crossValidationFrom(const std::string& text, int poses) {
  std::string scheme = text, argument;
  const size_t colon = text.find(':');
  if (colon != std::string::npos) {
    scheme = text.substr(0, colon);
    argument = text.substr(colon + 1);
  }
  if (scheme == "none") return std::nullopt;
  CrossValidationOptions cv;
  if (scheme == "auto") {
    if (poses < 10) return std::nullopt;
    cv.folds = 5;
    return cv;
  }
  if (!parseCrossValidationScheme(scheme, &cv.scheme)) {
    throw InputError("cross_validate '" + text +
                     "' not understood; expected none, auto, holdout[:FRACTION], kfold[:K] or loo");
  }
  if (!argument.empty()) {
    double value = 0.0;
    try {
      size_t used = 0;
      value = std::stod(argument, &used);
      if (used != argument.size()) value = 0.0;
    } catch (const std::exception&) {
    }
    if (!(value > 0.0)) {
      throw InputError("cross_validate '" + text + "': '" + argument + "' is not a positive number");
    }
    if (cv.scheme == CrossValidationScheme::kKFold) {
      cv.folds = static_cast<int>(value);
    } else if (cv.scheme == CrossValidationScheme::kHoldOut) {
      cv.holdout_fraction = value;
    } else {
      throw InputError("cross_validate loo takes no argument");
    }
  }
  cv.validate();
  return cv;
}

nlohmann::json accuracyJson(const MeasurementErrors& before, const MeasurementErrors& after) {
  nlohmann::json out = {{"before", toJson(statisticsOf(before.position_mm))},
                        {"after", toJson(statisticsOf(after.position_mm))}};
  if (orientationStatistics(after).count > 0) {
    out["orientation_before_deg"] = toJson(orientationStatistics(before));
    out["orientation_after_deg"] = toJson(orientationStatistics(after));
  }
  return out;
}

/// The frames in closed form when asked or when the nominal model is far off; the tool rotation
/// for 6-D data otherwise. False when the frames could not be found.
bool placeFrames(CalibrationOutcome& o) {
  const std::string& mode = o.settings.register_frames;
  bool do_register = mode == "world" || mode == "world+tool";
  if (mode == "auto") {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(o.model));
    do_register = statisticsOf(measurementErrors(o.model, zero, o.data).position_mm).rms_mm >
                  kAutoRegisterRms_mm;
  }
  if (do_register) {
    FrameRegistrationOptions registration;
    registration.estimate_tool = mode != "world";
    FrameEstimate estimate;
    o.model = withRegisteredFrames(o.model, o.data, registration, &estimate);
    o.frames = estimate;
    return estimate.usable();
  }
  if (hasOrientation(o.data)) o.model = withToolRotation(o.model, estimateToolRotation(o.model, o.data));
  return true;
}

std::vector<int> candidatesOf(const CalibrationOutcome& o) {
  const CalibrateSettings& s = o.settings;
  if (s.only.empty()) return chooseCandidates(o.model, s.free, s.fix);
  if (!s.free.empty()) throw InputError("only and free cannot be used together");
  std::vector<std::string> names = s.only;
  if (o.frames || hasOrientation(o.data)) {
    for (int k : frameParameters(o.model, defaultFreeParameters(o.model))) {
      names.push_back(o.model.chain[static_cast<size_t>(k)].parameter_name);
    }
  }
  KinematicModel none_free = o.model;
  for (ElementaryTransform& t : none_free.chain) t.identify = false;
  return chooseCandidates(none_free, names, s.fix);
}

/// Equations of the distinct poses (the same joint values and target count once), and their
/// number.
std::pair<int, int> distinctEquations(const MeasurementSet& data) {
  int distinct = 0, equations = 0;
  for (int i = 0; i < data.size(); ++i) {
    const Measurement& m = data.measurements[static_cast<size_t>(i)];
    bool repeated = false;
    for (int j = 0; j < i && !repeated; ++j) {
      const Measurement& e = data.measurements[static_cast<size_t>(j)];
      repeated = e.target == m.target && e.q == m.q;
    }
    if (repeated) continue;
    ++distinct;
    equations += m.rows();
  }
  return {distinct, equations};
}

IdentifiabilityOptions analysisOptions(const CalibrateSettings& s) {
  IdentifiabilityOptions options;
  options.condition_threshold = s.threshold;
  parseColumnScaling(s.scaling, &options.scaling);
  return options;
}

void solve(CalibrationOutcome& o, const std::vector<int>& candidates) {
  const IdentifiabilityOptions analysis = analysisOptions(o.settings);
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(parameterCount(o.model));
  const auto [distinct, distinct_equations] = distinctEquations(o.data);
  CalibrationResult& result = o.run.result;
  if (distinct_equations < static_cast<int>(candidates.size()) || o.settings.solver != "kincal") {
    o.run.analysis = analyzeIdentifiability(o.model, weightedJacobian(o.model, o.data, start),
                                            candidates, analysis);
  }
  if (distinct_equations < static_cast<int>(candidates.size())) {
    result.status = SolverStatus::kInvalidProblem;
    const std::string what =
        distinct == o.data.size()
            ? fmt::format("{} poses give {} equations", distinct, distinct_equations)
            : fmt::format("{} measurements at only {} distinct pose{} give {} equations",
                          o.data.size(), distinct, distinct == 1 ? "" : "s", distinct_equations);
    result.message = fmt::format(
        "{}, fewer than the {} candidate parameters; measure at least {} different poses (the "
        "paper recommends 2 to 3 times as many equations as parameters)",
        what, candidates.size(), (candidates.size() + 2) / 3);
    result.parameters = o.run.analysis.identifiable;
    result.error = start;
    return;
  }
  if (o.settings.solver == "kincal") {
    CalibrationRunOptions run_options;
    run_options.analysis = analysis;
    run_options.solver = o.settings.solver_options;
    run_options.reanalyze_at_estimate = o.settings.reanalyze;
    o.run = runCalibration(o.model, o.data, candidates, run_options);
  } else {
#ifdef KINCAL_HAVE_CERES
    result = calibrateWithCeres(o.model, o.data, o.run.analysis.identifiable, o.settings.solver_options);
#endif
  }
  const int equations = residualRows(o.data);
  if (equations < 2 * static_cast<int>(o.run.analysis.identifiable.size())) {
    o.warnings.push_back(fmt::format(
        "only {} equations for {} parameters: the fit will follow the noise; the paper "
        "recommends 2 to 3 times as many equations as parameters",
        equations, o.run.analysis.identifiable.size()));
  }
}

void crossValidateOutcome(CalibrationOutcome& o, const std::vector<int>& candidates) {
  const std::optional<CrossValidationOptions> cv =
      crossValidationFrom(o.settings.cross_validate, o.data.size());
  if (!cv || o.settings.solver != "kincal") return;
  const IdentifiabilityOptions analysis = analysisOptions(o.settings);
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(parameterCount(o.model));
  FittedModel nominal;
  nominal.ok = true;
  nominal.model = o.model;
  nominal.error = start;
  o.cross_validation = crossValidate(
      o.data, *cv,
      makeCalibrationFit(o.model, candidates, analysis, o.settings.solver_options, start), {},
      nominal);
  const std::vector<int> frames = frameParameters(o.model, candidates);
  if (!frames.empty()) {
    o.cross_validation_frames_only = crossValidate(
        o.data, *cv,
        makeCalibrationFit(o.model, frames, analysis, o.settings.solver_options, start), {},
        nominal);
  }
}

}  // namespace

void CalibrateSettings::validate() const {
  if (register_frames != "auto" && register_frames != "none" && register_frames != "world" &&
      register_frames != "world+tool") {
    throw InputError("register '" + register_frames +
                     "' not understood; expected auto, none, world or world+tool");
  }
  IdentifiabilityOptions analysis;
  analysis.condition_threshold = threshold;
  if (!parseColumnScaling(scaling, &analysis.scaling)) {
    throw InputError("scaling '" + scaling + "' not understood; expected paper, unit-norm or none");
  }
  analysis.validate();
  parseRobustLoss(robust);
  solver_options.validate();
#ifdef KINCAL_HAVE_CERES
  if (solver != "kincal" && solver != "ceres") {
    throw InputError("solver '" + solver + "' not understood; expected kincal or ceres");
  }
#else
  if (solver != "kincal") {
    throw InputError("solver '" + solver +
                     "' not available; this kincal was built without Ceres; expected kincal");
  }
#endif
}

bool CalibrationOutcome::usable() const {
  return (!frames || frames->usable()) && run.result.usable();
}

std::string CalibrationOutcome::status() const {
  if (frames && !frames->usable()) return "frames: " + frameStatusName(frames->status);
  return statusName(run.result.status);
}

std::string CalibrationOutcome::message() const {
  if (frames && !frames->usable()) return "the frames could not be found: " + frames->message;
  return run.result.message;
}

KinematicModel CalibrationOutcome::calibrated() const {
  KinematicModel out = withCorrections(model, run.result.error);
  out.name = model.name + "-calibrated";
  out.description = "calibrated from " + data.source + " (" + std::to_string(data.size()) +
                    " measurements); " + model.description;
  return out;
}

const MeasurementErrors& CalibrationOutcome::before() const {
  if (!before_) before_ = measurementErrors(model, Eigen::VectorXd::Zero(parameterCount(model)), data);
  return *before_;
}

const MeasurementErrors& CalibrationOutcome::after() const {
  if (!after_) after_ = measurementErrors(model, run.result.error, data);
  return *after_;
}

const ParameterUncertainty& CalibrationOutcome::uncertainty() const {
  if (!uncertainty_) uncertainty_ = estimateUncertainty(model, data, run.result);
  return *uncertainty_;
}

const std::vector<SuspiciousMeasurement>& CalibrationOutcome::suspicious() const {
  if (!suspicious_) suspicious_ = findSuspiciousMeasurements(model, run.result.error, data);
  return *suspicious_;
}

nlohmann::json CalibrationOutcome::report() const {
  nlohmann::json report;
  report["command"] = "calibrate";
  report["model"] = model.name;
  report["data"] = data.source;
  report["measurements"] = data.size();
  report["equations"] = residualRows(data);
  report["solver"] = settings.solver;
  report["robust_loss"] = robustLossName(settings.solver_options.loss);
  report["parameters"] = parametersToJson(model);
  if (frames) report["frames"] = toJson(*frames, model);
  if (frames && !frames->usable()) return report;
  report["identifiability"] = toJson(run.analysis);
  report["calibration"] = toJson(run.result, model);
  if (!run.result.usable()) return report;
  report["fitted"] = accuracyJson(before(), after());
  report["uncertainty"] = toJson(uncertainty());
  report["suspicious_measurements"] = toJson(suspicious());
  if (settings.validation) {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
    report["validation"] = accuracyJson(measurementErrors(model, zero, *settings.validation),
                                        measurementErrors(model, run.result.error, *settings.validation));
    report["validation"]["data"] = settings.validation->source;
  }
  if (cross_validation) report["cross_validation"] = toJson(*cross_validation);
  if (cross_validation_frames_only) {
    report["cross_validation_frames_only"] = toJson(*cross_validation_frames_only);
  }
  return report;
}

CalibrationOutcome runCalibratePipeline(const KinematicModel& model, const MeasurementSet& data,
                                        const CalibrateSettings& settings) {
  settings.validate();
  CalibrationOutcome o;
  o.input_model = model;
  o.model = model;
  o.data = data;
  o.settings = settings;
  o.settings.solver_options.loss = parseRobustLoss(settings.robust);
  parseColumnScaling(settings.scaling, &o.settings.solver_options.scaling);
  crossValidationFrom(settings.cross_validate, data.size());  // refuse a bad setting up front
  if (!placeFrames(o)) return o;
  const std::vector<int> candidates = candidatesOf(o);
  solve(o, candidates);
  if (!o.run.result.usable()) return o;
  if (o.run.result.status == SolverStatus::kIterationLimit) {
    o.warnings.push_back(
        "the solver stopped at its iteration limit before converging; the model is the best "
        "found so far");
  }
  crossValidateOutcome(o, candidates);
  return o;
}

}  // namespace kincal::python
