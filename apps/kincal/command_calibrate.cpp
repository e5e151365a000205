// kincal calibrate: identify a robot's parameter errors from measurements and write the
// calibrated model, its report, and the accuracy on poses the fit did not see.
#include <fmt/core.h>

#include <filesystem>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "constraint_calibrate.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/cross_validation.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"
#include "kincal/io/calibration_report.hpp"
#include "kincal/io/json_report.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/io/parameter_table.hpp"
#include "kincal/io/setting_text.hpp"
#include "kincal/io/urdf.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/measure/robust_loss.hpp"
#include "kincal/measure/suspicious_measurements.hpp"
#include "kincal/identify/uncertainty.hpp"
#include "kincal/identify/variance_components.hpp"
#include "kincal/identify/setup_diagnosis.hpp"
#include "kincal/measure/fit_quality.hpp"
#include "kincal/model/units.hpp"
#ifdef KINCAL_HAVE_CERES
#include "kincal/identify/ceres_calibration.hpp"
#endif

namespace kincal::cli {
namespace {

/// Above this RMS error (mm) of the nominal model, the measurements are plainly in another
/// frame than the model's world: --register auto finds the frames first.
constexpr double kAutoRegisterRms_mm = 10.0;

struct CalibrateOptions {
  std::string model = "irb140-paper";
  std::string data;
  std::string output;
  std::string json;
  std::string report;
  bool no_report = false;
  std::string validation;
  std::string cross_validate = "auto";
  std::string register_frames = "auto";
  std::string robust = "none";
  double threshold = 100.0;
  std::string scaling = "paper";
  std::string solver = "kincal";
  bool no_reanalyze = false;
  std::string select = "cv";  ///< --select: how the parameter set is chosen
  SolverOptions solver_options;
  std::vector<std::string> free, fixed, only;
  CsvCliOptions csv;
  std::string export_urdf, export_table;
  UrdfImportOptions urdf;
  /// Set-up checks: the orientation frame, the weights, the fit quality.
  struct SetUp {
    std::string orientation_frame = "auto";  ///< auto, none or estimate
    std::string weights = "auto";            ///< auto (estimate unstated sigmas) or stated
    bool accept_poor_fit = false;
  } setup;
};

CalibrationResult solve(const CalibrateOptions& o, const KinematicModel& model,
                        const MeasurementSet& data, const std::vector<int>& parameters) {
  if (o.solver == "kincal") return calibrate(model, data, parameters, o.solver_options);
#ifdef KINCAL_HAVE_CERES
  if (o.solver == "ceres") return calibrateWithCeres(model, data, parameters, o.solver_options);
  throw InputError("--solver '" + o.solver + "' not understood; expected kincal or ceres");
#else
  throw InputError("--solver '" + o.solver +
                   "' not available; this kincal was built without Ceres; expected kincal");
#endif
}

/// Parses --cross-validate (io/setting_text.hpp).
std::optional<CrossValidationOptions> crossValidationFrom(const std::string& text, int poses) {
  return crossValidationSetting(text, poses, "--cross-validate");
}

std::string accuracyLine(const std::string& label, const MeasurementErrors& before,
                         const MeasurementErrors& after) {
  const ErrorStatistics b = statisticsOf(before.position_mm);
  const ErrorStatistics a = statisticsOf(after.position_mm);
  std::string line = fmt::format(
      "{}: position mean {:.4f} -> {:.4f} mm, rms {:.4f} -> {:.4f} mm, p95 {:.4f} -> {:.4f} mm, "
      "max {:.4f} -> {:.4f} mm",
      label, b.mean_mm, a.mean_mm, b.rms_mm, a.rms_mm, b.p95_mm, a.p95_mm, b.max_mm, a.max_mm);
  const AngularErrorStatistics ob = orientationStatistics(before);
  const AngularErrorStatistics oa = orientationStatistics(after);
  if (oa.count > 0) {
    line += fmt::format("; orientation mean {:.4f} -> {:.4f} deg, max {:.4f} -> {:.4f} deg",
                        ob.mean_deg, oa.mean_deg, ob.max_deg, oa.max_deg);
  }
  return line + "\n";
}

// ---- Parameter-set selection (--select) ---------------------------------------------------

/// --select: cv (default) or paper.
ParameterSelection selectionFrom(const std::string& text) {
  return parameterSelectionSetting(text, "--select");
}

/// The settings of runCalibration from the command line.
CalibrationRunOptions runOptionsFrom(const CalibrateOptions& o,
                                     const IdentifiabilityOptions& analysis_options) {
  CalibrationRunOptions run_options;
  run_options.analysis = analysis_options;
  run_options.solver = o.solver_options;
  run_options.reanalyze_at_estimate = !o.no_reanalyze;
  run_options.selection = selectionFrom(o.select);
  // The Ceres comparator solves plain least squares: with it, cv chooses among the prefixes.
  run_options.prior_candidates = o.solver == "kincal";
  return run_options;
}

/// Exact leave-one-configuration-out refits of the chosen, the paper's and the largest
/// candidate, for the curve, when there are few enough configurations for it to be quick.
void addExactPoints(const KinematicModel& model, const MeasurementSet& data,
                    const CalibrationRunOptions& run_options, ModelSelection& selection) {
  constexpr int kMaxConfigurationsForExactPoints = 200;
  if (selection.group_count > kMaxConfigurationsForExactPoints || !selection.ok) return;
  const ModelSelectionOptions options = selectionOptions(model, run_options);
  addExactLeaveOneOut(model, data, options, {0, selection.chosen, selection.paper}, &selection);
}

/// What the selection printed: the parameters removed on the way to the chosen set and why,
/// the curve, and the choice against the paper's rule.
void printSelection(const CalibrationRun& run, const KinematicModel& model) {
  const IdentifiabilityResult& a = run.analysis;
  fmt::print("{} candidate parameters, {} equations; numerical rank {}\n", a.candidates.size(),
             a.equations, a.numerical_rank);
  if (!a.steps.empty()) fmt::print("removed, weakest first, on the way to the chosen set:\n");
  for (const EliminationStep& s : a.steps) {
    fmt::print("  {:>2} -> {:>2}  remove {:<12} k {:9.3g} -> {:9.3g}  {}\n", s.parameters_before,
               s.parameters_before - 1, s.name, s.condition_before, s.condition_after,
               s.explanation);
  }
  fmt::print("{}{}", run.selection->curveText(), run.selection->briefReport(model));
}

// ---- end of parameter-set selection --------------------------------------------------------

/// Analyses the candidates and solves, with the solver asked for, from `start`. Prints nothing
/// but warnings; printRun says what was found.
CalibrationRun solveProblem(const CalibrateOptions& o, const KinematicModel& model,
                            const MeasurementSet& data, const std::vector<int>& candidates,
                            const IdentifiabilityOptions& analysis_options,
                            const Eigen::VectorXd& start) {
  const int equations = residualRows(data);
  CalibrationRun run;
  CalibrationResult& result = run.result;
  // The analysis at the starting geometry, for the paths that do not run runCalibration (which
  // makes the same analysis itself).
  const auto analyzeAtStart = [&] {
    run.analysis = analyzeIdentifiability(model, weightedJacobian(model, data, start),
                                          candidates, analysis_options);
    run.nominal_analysis = run.analysis;
  };
  if (const std::string refusal = tooFewEquations(data, candidates.size()); !refusal.empty()) {
    analyzeAtStart();
    result.status = SolverStatus::kInvalidProblem;
    result.message = refusal;
    result.parameters = run.analysis.identifiable;
    result.error = start;
    return run;
  }
  const CalibrationRunOptions run_options = runOptionsFrom(o, analysis_options);
  if (run_options.selection == ParameterSelection::kPrior && o.solver != "kincal") {
    throw InputError("--select prior needs --solver kincal: the Ceres comparator solves plain "
                     "least squares, without the prior");
  }
  if (run_options.selection == ParameterSelection::kCrossValidation) {
    run = runCalibration(model, data, candidates, run_options, start);
    if (o.solver != "kincal" && run.selection && run.selection->ok) {
      result = solve(o, model, data, run.analysis.identifiable);
    }
  } else if (o.solver == "kincal") {
    run = runCalibration(model, data, candidates, run_options, start);
  } else {
    analyzeAtStart();
    result = solve(o, model, data, run.analysis.identifiable);
  }
  if (equations < 2 * static_cast<int>(run.analysis.identifiable.size())) {
    warn(fmt::format("only {} equations for {} parameters: the fit will follow the noise; "
                     "the paper recommends 2 to 3 times as many equations as parameters",
                     equations, run.analysis.identifiable.size()));
  }
  return run;
}

/// The identifiability analyses of a run (or the choice of the parameter set), as the user
/// reads them.
void printRun(const CalibrationRun& run, const KinematicModel& model, double threshold) {
  if (run.selection) {
    printSelection(run, model);
    return;
  }
  fmt::print("{}", describeIdentifiability(run.nominal_analysis, threshold));
  if (run.stages == 2) {
    fmt::print("re-analysis at the estimate changed the identifiable set; solved again:\n{}",
               describeIdentifiability(run.analysis, threshold));
  }
}

// ---- Set-up checks: the instrument's orientation frame, weights from the data, fit quality ----

OrientationFrameMode orientationFrameMode(const std::string& text) {
  return orientationFrameSetting(text, "--orientation-frame");
}

void validateSetUp(const CalibrateOptions::SetUp& setup) {
  orientationFrameMode(setup.orientation_frame);
  if (setup.weights != "auto" && setup.weights != "stated") {
    throw InputError("--weights '" + setup.weights + "' not understood; expected auto or stated");
  }
}

void printOrientationFrame(const FrameEstimate& frames) {
  const Eigen::AngleAxisd turn(frames.R_instrument_world);
  fmt::print("orientations in a frame of their own, turned {:.3f} deg about ({:.3f}, {:.3f}, "
             "{:.3f}) against the position frame: rms {:.3f} -> {:.3f} deg\n",
             turn.angle() * kRadToDeg, turn.axis().x(), turn.axis().y(), turn.axis().z(),
             frames.orientation_rms_deg_tool_only, frames.orientation_rms_deg);
}

/// Refuses (or, with --accept-poor-fit, warns about) a fit that does not explain the data.
/// Returns true when the run must stop.
bool refusePoorFit(const CalibrateOptions& o, const FitQuality& quality,
                   const std::optional<FrameEstimate>& frames, const CalibrationResult& fit) {
  if (!quality.poor) return false;
  const std::string what = fmt::format(
      "the fit does not explain the measurements: {}. Tried: {}. A set-up mistake is likely (a "
      "frame, a unit, an orientation convention, a joint's sign or zero); `kincal diagnose` "
      "tests the usual ones",
      quality.message, triedSummary(frames, fit));
  if (o.setup.accept_poor_fit) {
    warn(what + "; the model is written as asked (--accept-poor-fit)");
    return false;
  }
  fmt::print(stderr, "kincal: error: {}; no model written (--accept-poor-fit writes it anyway)\n",
             what);
  return true;
}

/// Refines the instrument's orientation frame by alternating it with the solver: given the fit,
/// the best rotation in closed form; given the rotation, the fit. Returns the final data.
template <typename Solve>
MeasurementSet refineOrientationFrame(FrameEstimate* frames, const KinematicModel& model,
                                      const MeasurementSet& measured, MeasurementSet data,
                                      CalibrationRun* run, const Solve& solve) {
  for (int round = 0; round < 8 && run->result.usable(); ++round) {
    const Eigen::Matrix3d R = refineInstrumentRotation(model, run->result.error, measured);
    const double change =
        Eigen::AngleAxisd(R * frames->R_instrument_world.transpose()).angle();
    frames->R_instrument_world = R;
    data = reoriented(data, measured, R);
    if (change < 1e-9) break;
    *run = solve(data, run->result.error);
  }
  return data;
}

/// The set-up diagnosis run when the fit is poor: the data as read against the model as given.
SetUpDiagnosis diagnoseForPoorFit(const CalibrateOptions& o, const KinematicModel& given_model,
                                  const MeasurementSet& measured) {
  DiagnosisOptions options;
  options.estimate_tool = o.register_frames != "world";
  const SetUpDiagnosis diagnosis = diagnoseSetUp(given_model, measured, options);
  fmt::print(stderr, "{}", describeDiagnosis(diagnosis, 3));
  return diagnosis;
}

void printWeights(const VarianceComponentResult& weights) {
  fmt::print("weights from the residuals (variance components, {}):\n", weights.message);
  for (const VarianceComponent& c : weights.components) {
    const double scale = c.orientation ? kRadToDeg : 1.0;
    const char* unit = c.orientation ? "deg" : "mm";
    if (c.estimated) {
      fmt::print("  sigma {:<24} {:.4g} +- {:.2g} {} (was {:.4g}; redundancy {:.1f} of {} rows)\n",
                 c.name(), c.sigma * scale, c.standard_error * scale, unit,
                 c.sigma_given * scale, c.redundancy, c.rows);
    } else {
      fmt::print("  sigma {:<24} {:.4g} {} (stated, kept)\n", c.name(), c.sigma * scale, unit);
    }
  }
}

// ---- end of the set-up checks ----

/// The identified parameters, each with its standard error when there is one.
void printParameters(const KinematicModel& model, const CalibrationResult& result,
                     const ParameterUncertainty& uncertainty) {
  fmt::print("identified parameters{}:\n", uncertainty.usable() ? " (+- one standard error)" : "");
  for (size_t i = 0; i < result.parameters.size(); ++i) {
    const int k = result.parameters[i];
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    const std::string sigma =
        uncertainty.usable() ? fmt::format(" +- {:.6f}", uncertainty.sigmas[i].standard_error)
                             : "";
    fmt::print("  {:<18} {:>+14.6f}{} {}\n", t.parameter_name, result.error[k], sigma,
               parameterUnit(t.motion));
  }
  if (!uncertainty.usable()) warn("no standard errors: " + uncertainty.message);
}

/// The console line of the cross-validation: frames only -> calibrated, on held-out poses.
std::string crossValidationLine(const CrossValidationResult& cv,
                                const std::optional<CrossValidationResult>& frames_only,
                                bool nested) {
  std::string line = fmt::format(
      "cross-validation ({}, {} folds of whole configurations: {} configurations, {} "
      "measurements{}), error on held-out poses:",
      crossValidationSchemeName(cv.scheme), cv.fold_count, cv.group_count, cv.pose_count,
      nested ? "; nested: the parameter set chosen again inside every fold" : "");
  if (frames_only && frames_only->usable()) {
    line += fmt::format(" frames only rms {:.4f} mm, max {:.4f} mm", frames_only->after.rms_mm,
                        frames_only->after.max_mm);
    if (frames_only->orientation_after.count > 0) {
      line += fmt::format(" (orientation rms {:.4f} deg)", frames_only->orientation_after.rms_deg);
    }
    line += " ->";
  }
  if (!cv.usable()) return line + " failed: " + cv.message;
  line += fmt::format(" calibrated rms {:.4f} mm, max {:.4f} mm", cv.after.rms_mm, cv.after.max_mm);
  if (cv.orientation_after.count > 0) {
    line += fmt::format(" (orientation rms {:.4f} deg)", cv.orientation_after.rms_deg);
  }
  return line;
}

/// What the estimated weights changed on the held-out poses.
std::string weightsChangeLine(const CrossValidationResult& given, const CrossValidationResult& cv) {
  std::string change = fmt::format(
      "held-out poses, weighted by the stated or default sigmas -> by the estimated ones: "
      "position rms {:.4f} -> {:.4f} mm",
      given.after.rms_mm, cv.after.rms_mm);
  if (cv.orientation_after.count > 0) {
    change += fmt::format(", orientation rms {:.4f} -> {:.4f} deg", given.orientation_after.rms_deg,
                          cv.orientation_after.rms_deg);
  }
  return change;
}

// ---- the calibrate command, step by step ---------------------------------------------------

/// What one `kincal calibrate` run reads, finds and computes, in the order it does.
struct CalibrateSession {
  CalibrateOptions o;
  KinematicModel model;        ///< with the closed-form frames once they are found
  KinematicModel given_model;  ///< as read, before the frames
  MeasurementSet measured;     ///< as read
  MeasurementSet data;         ///< orientations in the position frame, the weights estimated
  MeasurementSet validation;
  std::string report_dir;
  IdentifiabilityOptions analysis_options;
  std::optional<CrossValidationOptions> cv_options;
  std::optional<FrameEstimate> frames;
  Eigen::VectorXd start;
  FitQuality registered_quality;
  std::vector<int> candidates;
  int equations = 0;
  CalibrationRun run;
  FitQuality quality;
  std::optional<SetUpDiagnosis> diagnosis;
  std::optional<VarianceComponentResult> weights;
  MeasurementSet data_given_weights;
  nlohmann::json report;
  CalibrationReport human;

  /// The model, the measurements and the output paths; refuses to overwrite an input.
  void readInputs() {
    model = loadModelForCli(o.model, o.urdf);
    const CsvOptions csv = toCsvOptions(o.csv);
    // Targets named in the file but not in the model are added: their offsets are unknown.
    for (const std::string& name : readTargetNames(o.data, csv)) {
      if (findTarget(model, name) < 0) model = withTarget(model, name);
    }
    measured = readMeasurementsForCli(o.data, model, csv);
    data = measured;
    given_model = model;
    if (!o.validation.empty()) validation = readMeasurementsForCli(o.validation, model, csv);
    report_dir = o.no_report ? ""
                 : !o.report.empty()
                     ? o.report
                     : std::filesystem::path(o.output).replace_extension("").string() + "-report";
    requireOutputFolders({o.output, o.json, o.export_urdf, o.export_table});
    for (const std::string& out : {o.output, o.json, o.export_urdf, o.export_table}) {
      if (!out.empty()) refuseToOverwriteInputs(out, {o.model, o.data, o.validation});
    }
  }

  /// The analysis, solver, set-up and cross-validation settings, checked.
  void checkSettings() {
    analysis_options.condition_threshold = o.threshold;
    if (!parseColumnScaling(o.scaling, &analysis_options.scaling)) {
      throw InputError("--scaling '" + o.scaling +
                       "' not understood; expected paper, unit-norm or none");
    }
    analysis_options.validate();
    o.solver_options.scaling = analysis_options.scaling;
    o.solver_options.loss = parseRobustLoss(o.robust);
    o.solver_options.validate();
    validateSetUp(o.setup);
    cv_options = crossValidationFrom(o.cross_validate, groupCount(configurationGroups(data)));
    if (o.register_frames != "auto" && o.register_frames != "none" &&
        o.register_frames != "world" && o.register_frames != "world+tool") {
      throw InputError("--register '" + o.register_frames +
                       "' not understood; expected auto, none, world or world+tool");
    }
  }

  /// The frames in closed form, when the measurements are in a frame of their own (or only the
  /// orientation frames). Returns false, having said why, when they cannot be found.
  bool registerFrames() {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
    const double nominal_rms =
        statisticsOf(measurementErrors(model, zero, data).position_mm).rms_mm;
    const bool do_register = o.register_frames == "world" || o.register_frames == "world+tool" ||
                             (o.register_frames == "auto" && nominal_rms > kAutoRegisterRms_mm);
    FrameRegistrationOptions registration;
    registration.orientation_frame = orientationFrameMode(o.setup.orientation_frame);
    FrameEstimate estimate;
    if (do_register) {
      registration.estimate_tool = o.register_frames != "world";
      model = withRegisteredFrames(model, data, registration, &estimate);
      frames = estimate;
      if (estimate.orientation_frame_estimated) {
        data = inPositionFrame(measured, estimate.R_instrument_world);
        printOrientationFrame(estimate);
      }
      if (!estimate.usable()) {
        fmt::print(stderr, "kincal: error: the frames could not be found ({}): {}\n",
                   frameStatusName(estimate.status), estimate.message);
        return false;
      }
      fmt::print("frames found in closed form{}: rms {:.3f} -> {:.3f} mm\n",
                 o.register_frames == "auto" ? " (the nominal model is " +
                                                   fmt::format("{:.1f}", nominal_rms) +
                                                   " mm rms off: --register auto)"
                                             : "",
                 estimate.initial.rms_mm, estimate.final.rms_mm);
    } else if (hasOrientation(data)) {
      model = withOrientationFrames(model, data, registration, &estimate);
      if (estimate.orientation_frame_estimated) {
        data = inPositionFrame(measured, estimate.R_instrument_world);
        printOrientationFrame(estimate);
        estimate.status = FrameStatus::kConverged;
        estimate.message = "orientation frames only (--register none)";
        frames = estimate;
      }
    }
    return true;
  }

  /// The parameters the analysis may keep: --free/--fix, or exactly --only and the frames.
  void chooseParameters() {
    start = Eigen::VectorXd::Zero(parameterCount(model));
    registered_quality = assessFitQuality(model, start, data);
    if (registered_quality.poor) {
      fmt::print("at the start{}: {}; the solver may still find the rest\n",
                 frames ? " (after the closed-form frames)" : "", registered_quality.message);
    }
    if (o.only.empty()) {
      candidates = chooseCandidates(model, o.free, o.fixed);
    } else {
      if (!o.free.empty()) throw InputError("--only and --free cannot be used together");
      std::vector<std::string> names = o.only;
      if (frames || hasOrientation(data)) {
        for (int k : frameParameters(model, defaultFreeParameters(model))) {
          names.push_back(model.chain[static_cast<size_t>(k)].parameter_name);
        }
      }
      KinematicModel none_free = model;
      for (ElementaryTransform& t : none_free.chain) t.identify = false;
      candidates = chooseCandidates(none_free, names, o.fixed);
    }
    equations = residualRows(data);
  }

  // Every solve starts from the nominal geometry (after the closed-form frames), also when the
  // weights or the instrument frame changed: the choice of the parameter set compares
  // candidates that hold the parameters they leave out at that start, so a start taken from an
  // earlier fit would freeze its values in every candidate and make the smallest set look best.
  CalibrationRun solve(const MeasurementSet& d) const {
    return solveProblem(o, model, d, candidates, analysis_options, start);
  }

  /// The solve with the set-up checks around it: the instrument's orientation frame refined,
  /// a poor fit refused (returns false, having written the JSON), the weights estimated.
  bool solveWithChecks() {
    run = solve(data);
    if (frames && frames->orientation_frame_estimated) {
      data = refineOrientationFrame(&*frames, model, measured, data, &run,
                                    [this](const MeasurementSet& d, const Eigen::VectorXd&) {
                                      return solve(d);
                                    });
      fmt::print("instrument orientation frame refined with the fit: ");
      printOrientationFrame(*frames);
    }
    quality = assessFitQuality(model, run.result.usable() ? run.result.error : start, data);
    if (run.result.usable() && quality.poor) diagnosis = diagnoseForPoorFit(o, given_model, measured);
    if (run.result.usable() && refusePoorFit(o, quality, frames, run.result)) {
      printRun(run, model, o.threshold);
      fmt::print("{}", run.result.briefReport());
      if (!o.json.empty()) {
        writeJson({{"command", "calibrate"}, {"model", model.name}, {"data", o.data},
                   {"status", "poor fit"}, {"fit_quality", toJson(quality)},
                   {"diagnosis", toJson(*diagnosis)},
                   {"calibration", toJson(run.result, model)},
                   {"frames", frames ? toJson(*frames, model) : nlohmann::json()}},
                  o.json);
      }
      return false;
    }
    data_given_weights = data;
    if (run.result.usable() && o.setup.weights == "auto") {
      VarianceComponentResult w = estimateVarianceComponents(
          model, data, run.analysis.identifiable, o.solver_options, {}, run.result.error);
      if (w.anyEstimated() && w.converged) {
        printWeights(w);
        data = w.data;
        run = solve(data);
        weights = std::move(w);
      }
    }
    if (run.selection) {
      addExactPoints(model, data, runOptionsFrom(o, analysis_options), *run.selection);
    }
    printRun(run, model, o.threshold);
    fmt::print("{}", run.result.briefReport());
    return true;
  }

  /// The JSON report's account of the run so far.
  void startReport() {
    report["command"] = "calibrate";
    report["model"] = model.name;
    report["data"] = o.data;
    report["measurements"] = data.size();
    report["equations"] = equations;
    report["solver"] = o.solver;
    report["robust_loss"] = robustLossName(o.solver_options.loss);
    report["parameters"] = parametersToJson(model);
    if (frames) report["frames"] = toJson(*frames, model);
    report["identifiability"] = toJson(run.analysis);
    report["parameter_selection"] = parameterSelectionName(selectionFrom(o.select));
    if (run.selection) report["selection"] = toJson(*run.selection, model);
    report["calibration"] = toJson(run.result, model);
    report["fit_quality"] = toJson(quality);
    report["start_quality"] = toJson(registered_quality);
    if (weights) report["weights"] = toJson(*weights);
    if (diagnosis) report["diagnosis"] = toJson(*diagnosis);
  }

  /// The accuracy on the fitted poses, the parameters with their standard errors, and the
  /// measurements that look wrong.
  void describeFit() {
    const CalibrationResult& result = run.result;
    human.command_line = commandLine();
    human.data_file = o.data;
    human.model = model;
    human.data = data;
    human.run = run;
    human.robust_loss = robustLossName(o.solver_options.loss);
    human.frames = frames;
    human.weights = weights;
    human.fit_quality = quality;
    human.fitted = {"fitted poses", measurementErrors(model, start, data),
                    measurementErrors(model, result.error, data)};
    fmt::print("{}", accuracyLine("fitted poses", human.fitted.before, human.fitted.after));
    report["fitted"] = accuracyJson(human.fitted.before, human.fitted.after);

    human.uncertainty = estimateUncertainty(model, data, result);
    report["uncertainty"] = toJson(human.uncertainty);
    printParameters(model, result, human.uncertainty);

    human.suspicious = findSuspiciousMeasurements(model, result.error, data);
    report["suspicious_measurements"] = toJson(human.suspicious);
    for (const SuspiciousMeasurement& s : human.suspicious) {
      warn(fmt::format("{}:{}: suspicious measurement: residual {:.3g} sigma, {:.1f} times the "
                       "median ({:.3f} mm){}",
                       o.data, s.source_line, s.weighted_sigma, s.ratio_to_median,
                       s.position_error_mm,
                       o.solver_options.loss.loss == RobustLoss::kNone
                           ? "; --robust cauchy would let it count less"
                           : ""));
    }
  }

  /// The accuracy on the --validation file.
  void checkOnValidationFile() {
    if (o.validation.empty()) return;
    human.validation = AccuracyComparison{"validation " + o.validation,
                                          measurementErrors(model, start, validation),
                                          measurementErrors(model, run.result.error, validation)};
    fmt::print("{}", accuracyLine("validation " + o.validation + " (not used for fitting)",
                                  human.validation->before, human.validation->after));
    report["validation"] = accuracyJson(human.validation->before, human.validation->after);
    report["validation"]["data"] = o.validation;
  }

  /// Cross-validation by whole configurations, against the frames-only baseline, and with the
  /// weights as given when they were estimated. With --select cv the choice is made again
  /// inside every fold (nested).
  void crossValidateRun() {
    if (!cv_options || o.solver != "kincal") return;
    const FitFunction calibrated_fit =
        makeCalibrationRunFit(model, candidates, runOptionsFrom(o, analysis_options), start);
    const FitFunction frames_fit = makeCalibrationFit(model, frameParameters(model, candidates),
                                                      analysis_options, o.solver_options, start);
    FittedModel nominal;
    nominal.ok = true;
    nominal.model = model;
    nominal.error = start;
    human.cross_validation = crossValidate(data, *cv_options, calibrated_fit, {}, nominal);
    if (!frameParameters(model, candidates).empty()) {
      human.cross_validation_frames_only = crossValidate(data, *cv_options, frames_fit, {}, nominal);
    }
    const CrossValidationResult& cv = *human.cross_validation;
    fmt::print("{}\n", crossValidationLine(cv, human.cross_validation_frames_only,
                                           run.selection.has_value()));
    if (weights) {
      human.cross_validation_given_weights =
          crossValidate(data_given_weights, *cv_options, calibrated_fit, {}, nominal);
      const CrossValidationResult& g = *human.cross_validation_given_weights;
      if (g.usable() && cv.usable()) fmt::print("{}\n", weightsChangeLine(g, cv));
      report["cross_validation_given_weights"] = toJson(g);
    }
    report["cross_validation"] = toJson(cv);
    report["cross_validation"]["nested_selection"] = run.selection.has_value();
    if (human.cross_validation_frames_only) {
      report["cross_validation_frames_only"] = toJson(*human.cross_validation_frames_only);
    }
  }

  /// The calibrated model, its URDF and table, the reports; what was written.
  void writeOutputs() {
    KinematicModel calibrated = withCorrections(model, run.result.error);
    calibrated.name = model.name + "-calibrated";
    calibrated.description = "calibrated from " + o.data + " (" + std::to_string(data.size()) +
                             " measurements); " + model.description;
    writeModelYaml(calibrated, o.output);
    human.outputs.push_back(o.output);
    if (!o.export_urdf.empty()) {
      writeUrdf(calibrated, o.export_urdf);
      human.outputs.push_back(o.export_urdf);
    }
    if (!o.export_table.empty()) {
      const bool as_csv = std::filesystem::path(o.export_table).extension() == ".csv";
      writeFileAtomically(o.export_table,
                          parameterTable(model, run.result.error,
                                         as_csv ? TableFormat::kCsv : TableFormat::kMarkdown));
      human.outputs.push_back(o.export_table);
    }
    if (!o.json.empty()) human.outputs.push_back(o.json);
    if (!report_dir.empty()) {
      writeCalibrationReport(human, report_dir);
      report["report"] = (std::filesystem::path(report_dir) / "report.md").string();
    }
    if (!o.json.empty()) writeJson(report, o.json);
    fmt::print("calibrated model: {}\n", o.output);
    for (size_t i = 1; i < human.outputs.size(); ++i) fmt::print("wrote {}\n", human.outputs[i]);
    if (!report_dir.empty()) {
      fmt::print("report: {}\n", (std::filesystem::path(report_dir) / "report.md").string());
    }
  }
};

/// Refuses a failed solve (the JSON still written) and warns at the iteration limit. Returns
/// false when no model may be written.
bool acceptResult(const CalibrateSession& s) {
  const CalibrationResult& result = s.run.result;
  if (!result.usable()) {
    if (!s.o.json.empty()) writeJson(s.report, s.o.json);
    fmt::print(stderr, "kincal: error: calibration failed ({}): {}; no model written\n",
               statusName(result.status), result.message);
    return false;
  }
  if (result.status == SolverStatus::kIterationLimit) {
    warn("the solver stopped at its iteration limit before converging; the model is the best "
         "found so far");
  }
  return true;
}

int runCalibrate(CalibrateOptions o) {
  CalibrateSession s;
  s.o = std::move(o);
  s.readInputs();
  s.checkSettings();
  fmt::print("model {}: {} parameters; data {}: {} measurements, {} equations{}\n", s.model.name,
             parameterCount(s.model), s.o.data, s.data.size(), residualRows(s.data),
             hasOrientation(s.data) ? " (positions and orientations)" : "");
  if (!s.registerFrames()) return kExitNumerical;
  s.chooseParameters();
  if (!s.solveWithChecks()) return kExitNumerical;
  s.startReport();
  if (!acceptResult(s)) return kExitNumerical;
  s.describeFit();
  s.checkOnValidationFile();
  s.crossValidateRun();
  s.writeOutputs();
  return kExitOk;
}

}  // namespace

CommandRunner addCalibrateCommand(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Identify parameter errors from measurements; write the calibrated model and a report");
  sub->add_option("--model", o->model, "Built-in model name, model YAML or URDF file")
      ->capture_default_str();
  sub->add_option("--data", o->data, "Measurement CSV");
  sub->add_option("--urdf-base", o->urdf.base_link,
                  "With a URDF model: the link the chain starts at (default: the root)");
  sub->add_option("--urdf-tip", o->urdf.tip_link,
                  "With a URDF model: the link the chain ends at (default: the only leaf)");
  sub->add_option("-o,--output", o->output, "Calibrated model YAML to write");
  sub->add_option("--json", o->json, "Write the full report as JSON");
  sub->add_option("--report", o->report,
                  "Folder of the Markdown report with figures (default: OUTPUT without .yaml, "
                  "then -report)");
  sub->add_flag("--no-report", o->no_report, "Write no Markdown report");
  sub->add_option("--validation", o->validation,
                  "Measurement CSV of poses not used for fitting, to report accuracy on");
  sub->add_option("--cross-validate", o->cross_validate,
                  "Accuracy on held-out configurations: none, auto (kfold:5 from 10 configurations), "
                  "holdout[:FRACTION], kfold[:K] or loo")
      ->capture_default_str();
  sub->add_option("--register", o->register_frames,
                  "Find the frames in closed form first: auto (when the nominal model is over "
                  "10 mm rms off), none, world, world+tool")
      ->capture_default_str();
  sub->add_option("--robust", o->robust,
                  "Loss: none (least squares), huber[:C] or cauchy[:C], C in sigmas (default 3)")
      ->capture_default_str();
  sub->add_option("--export-urdf", o->export_urdf,
                  "Also write the calibrated model as URDF (corrections in the joint origins)");
  sub->add_option("--export-table", o->export_table,
                  "Also write the parameter table (.md Markdown, .csv CSV)");
  sub->add_option("--threshold", o->threshold,
                  "--select paper: remove parameters while k(J) is above this (--select cv: "
                  "marks the paper's point on the curve)")
      ->capture_default_str();
  sub->add_option("--scaling", o->scaling, "Column scaling: paper, unit-norm or none")
      ->capture_default_str();
  sub->add_option("--solver", o->solver, "kincal (Levenberg-Marquardt) or ceres")
      ->capture_default_str();
  sub->add_option("--select", o->select,
                  "How the parameters are chosen: cv (by estimated held-out error: every "
                  "parameter but exact redundancies, fitted with a Gaussian prior of 1, 2 or 4 "
                  "times the tolerance, +-1 mm / +-1 mrad or the model's prior_sigma; the "
                  "prefixes of the elimination path are shown against it), paper (remove while "
                  "k(J) > --threshold) or prior (the prior at the tolerance itself, no choice). "
                  "With --sockets or --groups, cv starts at the tolerance and doubles it while "
                  "the cross-validation says clearly that a wider prior predicts better")
      ->capture_default_str();
  sub->add_flag("--no-reanalyze", o->no_reanalyze,
                "Keep the identifiable set found at the nominal geometry (no second stage)");
  sub->add_option("--mu0", o->solver_options.mu0, "Initial LM damping")->capture_default_str();
  sub->add_option("--lambda", o->solver_options.lambda,
                  "LM damping factor (the paper: 2.5 < lambda < 10)")->capture_default_str();
  sub->add_option("--max-iterations", o->solver_options.max_iterations, "LM iteration limit")
      ->capture_default_str();
  sub->add_option("--free", o->free, "Parameters to add to the model's free set")->delimiter(',');
  sub->add_option("--fix", o->fixed, "Parameters to hold at nominal")->delimiter(',');
  sub->add_option("--only", o->only,
                  "Identify only these parameters (and the frames, when found in closed form); "
                  "a smaller model for few or noisy measurements")
      ->delimiter(',');
  addCsvOptions(sub, &o->csv);
  // Set-up checks.
  sub->add_option("--orientation-frame", o->setup.orientation_frame,
                  "Measured orientations in a frame of their own, turned against the position "
                  "frame: auto (estimated when the tool rotation alone leaves over 1 deg rms), "
                  "none, estimate")
      ->capture_default_str();
  sub->add_option("--weights", o->setup.weights,
                  "auto: estimate the sigmas the file does not state from the residuals "
                  "(variance components); stated: use the stated or default sigmas")
      ->capture_default_str();
  sub->add_flag("--accept-poor-fit", o->setup.accept_poor_fit,
                "Write the model even when the fit does not explain the measurements (residuals "
                "over 20 sigma, or orientations over 3 deg rms; with --sockets or --groups: "
                "contacts or known distances over 20 sigma)");
  // Constraint rows (ball in socket) instead of measurements: constraint_calibrate.cpp.
  auto constraints = std::make_shared<ConstraintCliOptions>();
  addConstraintOptions(sub, constraints.get());
  sub->callback([o, constraints] {
    if (o->data.empty() && !constraintPathRequested(*constraints)) {
      throw CLI::RequiredError("--data");  // or --sockets, --groups (see --help)
    }
    if (o->output.empty()) throw CLI::RequiredError("--output");
  });
  return [o, constraints] {
    if (!constraintPathRequested(*constraints)) return runCalibrate(*o);
    SharedCalibrateInputs shared;
    shared.model = o->model;
    shared.output = o->output;
    shared.json = o->json;
    shared.export_urdf = o->export_urdf;
    shared.urdf = o->urdf;
    shared.threshold = o->threshold;
    shared.max_iterations = o->solver_options.max_iterations;
    shared.free = o->free;
    shared.fixed = o->fixed;
    shared.cross_validate = o->cross_validate;
    shared.data = o->data;
    shared.csv = toCsvOptions(o->csv);
    shared.select = o->select;
    shared.report = o->report;
    shared.no_report = o->no_report;
    shared.command_line = commandLine();
    shared.accept_poor_fit = o->setup.accept_poor_fit;
    return runConstraintCalibration(*constraints, shared);
  };
}

}  // namespace kincal::cli
