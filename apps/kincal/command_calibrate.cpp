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
#include "kincal/io/urdf.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/measure/robust_loss.hpp"
#include "kincal/measure/suspicious_measurements.hpp"
#include "kincal/identify/uncertainty.hpp"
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
  SolverOptions solver_options;
  std::vector<std::string> free, fixed, only;
  CsvCliOptions csv;
  std::string export_urdf, export_table;
  UrdfImportOptions urdf;
  std::string command_line;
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

/// Parses --cross-validate: none, holdout[:FRACTION], kfold[:K], loo, auto.
std::optional<CrossValidationOptions> crossValidationFrom(const std::string& text, int poses) {
  std::string scheme = text;
  std::string argument;
  const size_t colon = text.find(':');
  if (colon != std::string::npos) {
    scheme = text.substr(0, colon);
    argument = text.substr(colon + 1);
  }
  if (scheme == "none") return std::nullopt;
  CrossValidationOptions cv;
  if (scheme == "auto") {
    if (poses < 10) return std::nullopt;
    cv.scheme = CrossValidationScheme::kKFold;
    cv.folds = 5;
    return cv;
  }
  if (!parseCrossValidationScheme(scheme, &cv.scheme)) {
    throw InputError("--cross-validate '" + text +
                     "' not understood; expected none, auto, holdout[:FRACTION], kfold[:K] or loo");
  }
  if (!argument.empty()) {
    if (cv.scheme == CrossValidationScheme::kKFold) {
      cv.folds = static_cast<int>(positiveNumberOption(argument, "--cross-validate kfold"));
    } else if (cv.scheme == CrossValidationScheme::kHoldOut) {
      cv.holdout_fraction = positiveNumberOption(argument, "--cross-validate holdout");
    } else {
      throw InputError("--cross-validate loo takes no argument");
    }
  }
  cv.validate();
  return cv;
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

nlohmann::json accuracyJson(const MeasurementErrors& before, const MeasurementErrors& after) {
  nlohmann::json out = {{"before", toJson(statisticsOf(before.position_mm))},
                        {"after", toJson(statisticsOf(after.position_mm))}};
  if (orientationStatistics(after).count > 0) {
    out["orientation_before_deg"] = toJson(orientationStatistics(before));
    out["orientation_after_deg"] = toJson(orientationStatistics(after));
  }
  return out;
}

int runCalibrate(CalibrateOptions o) {
  KinematicModel model = loadModelForCli(o.model, o.urdf);
  const CsvOptions csv = toCsvOptions(o.csv);
  // Targets named in the file but not in the model are added: their offsets are unknown.
  for (const std::string& name : readTargetNames(o.data, csv)) {
    if (findTarget(model, name) < 0) model = withTarget(model, name);
  }
  const MeasurementSet data = readMeasurementsForCli(o.data, model, csv);
  MeasurementSet validation;
  if (!o.validation.empty()) validation = readMeasurementsForCli(o.validation, model, csv);
  const std::string report_dir =
      o.no_report ? ""
                  : (!o.report.empty()
                         ? o.report
                         : (std::filesystem::path(o.output).replace_extension("").string() +
                            "-report"));
  requireOutputFolders({o.output, o.json, o.export_urdf, o.export_table});
  for (const std::string& out : {o.output, o.json, o.export_urdf, o.export_table}) {
    if (!out.empty()) refuseToOverwriteInputs(out, {o.model, o.data, o.validation});
  }

  IdentifiabilityOptions analysis_options;
  analysis_options.condition_threshold = o.threshold;
  if (!parseColumnScaling(o.scaling, &analysis_options.scaling)) {
    throw InputError("--scaling '" + o.scaling + "' not understood; expected paper, unit-norm or none");
  }
  analysis_options.validate();
  o.solver_options.scaling = analysis_options.scaling;
  o.solver_options.loss = parseRobustLoss(o.robust);
  o.solver_options.validate();
  const std::optional<CrossValidationOptions> cv_options =
      crossValidationFrom(o.cross_validate, data.size());
  if (o.register_frames != "auto" && o.register_frames != "none" &&
      o.register_frames != "world" && o.register_frames != "world+tool") {
    throw InputError("--register '" + o.register_frames +
                     "' not understood; expected auto, none, world or world+tool");
  }

  fmt::print("model {}: {} parameters; data {}: {} measurements, {} equations{}\n", model.name,
             parameterCount(model), o.data, data.size(), residualRows(data),
             hasOrientation(data) ? " (positions and orientations)" : "");

  // The frames in closed form, when the measurements are in a frame of their own.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  std::optional<FrameEstimate> frames;
  const double nominal_rms = statisticsOf(measurementErrors(model, zero, data).position_mm).rms_mm;
  const bool do_register = o.register_frames == "world" || o.register_frames == "world+tool" ||
                           (o.register_frames == "auto" && nominal_rms > kAutoRegisterRms_mm);
  if (do_register) {
    FrameRegistrationOptions registration;
    registration.estimate_tool = o.register_frames != "world";
    FrameEstimate estimate;
    model = withRegisteredFrames(model, data, registration, &estimate);
    frames = estimate;
    if (!estimate.usable()) {
      fmt::print(stderr, "kincal: error: the frames could not be found ({}): {}\n",
                 frameStatusName(estimate.status), estimate.message);
      return kExitNumerical;
    }
    fmt::print("frames found in closed form{}: rms {:.3f} -> {:.3f} mm\n",
               o.register_frames == "auto" ? " (the nominal model is " +
                                                 fmt::format("{:.1f}", nominal_rms) +
                                                 " mm rms off: --register auto)"
                                           : "",
               estimate.initial.rms_mm, estimate.final.rms_mm);
  } else if (hasOrientation(data)) {
    model = withToolRotation(model, estimateToolRotation(model, data));
  }
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(parameterCount(model));

  std::vector<int> candidates;
  if (o.only.empty()) {
    candidates = chooseCandidates(model, o.free, o.fixed);
  } else {
    if (!o.free.empty()) throw InputError("--only and --free cannot be used together");
    // Exactly the parameters named, and the frames found in closed form, minus --fix.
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
  const int equations = residualRows(data);
  CalibrationRun run;
  CalibrationResult& result = run.result;
  // The analysis at the starting geometry, for the paths that do not run runCalibration (which
  // makes the same analysis itself).
  const auto analyzeAtStart = [&] {
    run.analysis = analyzeIdentifiability(model, weightedJacobian(model, data, start),
                                          candidates, analysis_options);
    fmt::print("{}", describeIdentifiability(run.analysis, o.threshold));
  };
  // Repeated poses add no information about the geometry: count the equations of the distinct
  // ones (the same joint values and target).
  int distinct = 0, distinct_equations = 0;
  for (int i = 0; i < data.size(); ++i) {
    const Measurement& m = data.measurements[static_cast<size_t>(i)];
    bool repeated = false;
    for (int j = 0; j < i && !repeated; ++j) {
      const Measurement& e = data.measurements[static_cast<size_t>(j)];
      repeated = e.target == m.target && e.q == m.q;
    }
    if (repeated) continue;
    ++distinct;
    distinct_equations += m.rows();
  }
  if (distinct_equations < static_cast<int>(candidates.size())) {
    // Fewer equations than candidates: the analysis would keep only as many parameters as
    // there are equations and the fit would pass through every point, saying nothing. Refuse.
    analyzeAtStart();
    result.status = SolverStatus::kInvalidProblem;
    const std::string what =
        distinct == data.size()
            ? fmt::format("{} poses give {} equations", distinct, distinct_equations)
            : fmt::format("{} measurements at only {} distinct pose{} give {} equations",
                          data.size(), distinct, distinct == 1 ? "" : "s", distinct_equations);
    result.message = fmt::format(
        "{}, fewer than the {} candidate parameters; measure at least {} different poses (the "
        "paper recommends 2 to 3 times as many equations as parameters)",
        what, candidates.size(), (candidates.size() + 2) / 3);
    result.parameters = run.analysis.identifiable;
    result.error = start;
  } else {
    if (o.solver == "kincal") {
      CalibrationRunOptions run_options;
      run_options.analysis = analysis_options;
      run_options.solver = o.solver_options;
      run_options.reanalyze_at_estimate = !o.no_reanalyze;
      run = runCalibration(model, data, candidates, run_options);
      fmt::print("{}", describeIdentifiability(run.nominal_analysis, o.threshold));
      if (run.stages == 2) {
        fmt::print("re-analysis at the estimate changed the identifiable set; solved again:\n{}",
                   describeIdentifiability(run.analysis, o.threshold));
      }
    } else {
      analyzeAtStart();
      result = solve(o, model, data, run.analysis.identifiable);
    }
    if (equations < 2 * static_cast<int>(run.analysis.identifiable.size())) {
      warn(fmt::format("only {} equations for {} parameters: the fit will follow the noise; "
                       "the paper recommends 2 to 3 times as many equations as parameters",
                       equations, run.analysis.identifiable.size()));
    }
  }
  fmt::print("{}", result.briefReport());

  nlohmann::json report;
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
  report["calibration"] = toJson(result, model);

  if (!result.usable()) {
    if (!o.json.empty()) writeJson(report, o.json);
    fmt::print(stderr, "kincal: error: calibration failed ({}): {}; no model written\n",
               statusName(result.status), result.message);
    return kExitNumerical;
  }
  if (result.status == SolverStatus::kIterationLimit) {
    warn("the solver stopped at its iteration limit before converging; the model is the best "
         "found so far");
  }

  CalibrationReport human;
  human.command_line = o.command_line;
  human.data_file = o.data;
  human.model = model;
  human.data = data;
  human.run = run;
  human.robust_loss = robustLossName(o.solver_options.loss);
  human.frames = frames;
  human.fitted = {"fitted poses", measurementErrors(model, start, data),
                  measurementErrors(model, result.error, data)};
  fmt::print("{}", accuracyLine("fitted poses", human.fitted.before, human.fitted.after));
  report["fitted"] = accuracyJson(human.fitted.before, human.fitted.after);

  human.uncertainty = estimateUncertainty(model, data, result);
  report["uncertainty"] = toJson(human.uncertainty);
  fmt::print("identified parameters{}:\n",
             human.uncertainty.usable() ? " (+- one standard error)" : "");
  for (size_t i = 0; i < result.parameters.size(); ++i) {
    const int k = result.parameters[i];
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    const std::string sigma =
        human.uncertainty.usable()
            ? fmt::format(" +- {:.6f}", human.uncertainty.sigmas[i].standard_error)
            : "";
    fmt::print("  {:<18} {:>+14.6f}{} {}\n", t.parameter_name, result.error[k], sigma,
               parameterUnit(t.motion));
  }
  if (!human.uncertainty.usable()) warn("no standard errors: " + human.uncertainty.message);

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

  if (!o.validation.empty()) {
    human.validation = AccuracyComparison{"validation " + o.validation,
                                          measurementErrors(model, start, validation),
                                          measurementErrors(model, result.error, validation)};
    fmt::print("{}", accuracyLine("validation " + o.validation + " (not used for fitting)",
                                  human.validation->before, human.validation->after));
    report["validation"] = accuracyJson(human.validation->before, human.validation->after);
    report["validation"]["data"] = o.validation;
  }

  if (cv_options && o.solver == "kincal") {
    SolverOptions solver = o.solver_options;
    const FitFunction calibrated_fit =
        makeCalibrationFit(model, candidates, analysis_options, solver, start);
    const FitFunction frames_fit = makeCalibrationFit(model, frameParameters(model, candidates),
                                                      analysis_options, solver, start);
    FittedModel nominal;
    nominal.ok = true;
    nominal.model = model;
    nominal.error = start;
    human.cross_validation = crossValidate(data, *cv_options, calibrated_fit, {}, nominal);
    if (!frameParameters(model, candidates).empty()) {
      human.cross_validation_frames_only = crossValidate(data, *cv_options, frames_fit, {}, nominal);
    }
    const CrossValidationResult& cv = *human.cross_validation;
    std::string line = fmt::format("cross-validation ({}, {} folds), error on held-out poses:",
                                   crossValidationSchemeName(cv.scheme), cv.fold_count);
    if (human.cross_validation_frames_only && human.cross_validation_frames_only->usable()) {
      const CrossValidationResult& f = *human.cross_validation_frames_only;
      line += fmt::format(" frames only rms {:.4f} mm, max {:.4f} mm", f.after.rms_mm,
                          f.after.max_mm);
      if (f.orientation_after.count > 0) {
        line += fmt::format(" (orientation rms {:.4f} deg)", f.orientation_after.rms_deg);
      }
      line += " ->";
    }
    if (cv.usable()) {
      line += fmt::format(" calibrated rms {:.4f} mm, max {:.4f} mm", cv.after.rms_mm,
                          cv.after.max_mm);
      if (cv.orientation_after.count > 0) {
        line += fmt::format(" (orientation rms {:.4f} deg)", cv.orientation_after.rms_deg);
      }
    } else {
      line += " failed: " + cv.message;
    }
    fmt::print("{}\n", line);
    report["cross_validation"] = toJson(cv);
    if (human.cross_validation_frames_only) {
      report["cross_validation_frames_only"] = toJson(*human.cross_validation_frames_only);
    }
  }

  KinematicModel calibrated = withCorrections(model, result.error);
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
                        parameterTable(model, result.error,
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
                  "Accuracy on held-out poses: none, auto (kfold:5 from 10 measurements), "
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
  sub->add_option("--threshold", o->threshold, "Remove parameters while k(J) is above this")
      ->capture_default_str();
  sub->add_option("--scaling", o->scaling, "Column scaling: paper, unit-norm or none")
      ->capture_default_str();
  sub->add_option("--solver", o->solver, "kincal (Levenberg-Marquardt) or ceres")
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
    return runConstraintCalibration(
        *constraints, {o->model, o->output, o->json, o->export_urdf, o->urdf, o->threshold,
                       o->solver_options.max_iterations, o->free, o->fixed, o->cross_validate,
                       o->data, toCsvOptions(o->csv)});
  };
}

}  // namespace kincal::cli
