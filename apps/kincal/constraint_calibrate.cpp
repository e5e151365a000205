// kincal calibrate --sockets: fit a robot to ball-in-socket recordings, trained on some tool
// positions and tested on the others.
#include "constraint_calibrate.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "cli_support.hpp"
#include "progress_bar.hpp"
#include "kincal/identify/constraint_calibration.hpp"
#include "kincal/identify/constraint_pipeline.hpp"
#include "kincal/identify/constraint_identifiability.hpp"
#include "kincal/identify/constraint_validation.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/constraint_files.hpp"
#include "kincal/io/constraint_report.hpp"
#include "kincal/io/gnuplot_figure.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/io/socket_data.hpp"
#include "kincal/io/urdf.hpp"
#include "kincal/measure/constraint_compliance.hpp"
#include "kincal/measure/constraint_fit_quality.hpp"
#include "kincal/measure/constraint_metrics.hpp"
#include "kincal/model/units.hpp"

namespace kincal::cli {
namespace {

/// "50mm", "50 mm", "0.05m" or "50" (mm) as millimetres.
double lengthOption_mm(const std::string& text, const std::string& what) {
  size_t end = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &end);
  } catch (const std::exception&) {
    throw InputError(fmt::format("{}: '{}' is not a length; expected e.g. 50mm", what, text));
  }
  std::string unit = text.substr(end);
  unit.erase(std::remove(unit.begin(), unit.end(), ' '), unit.end());
  double scale = 1.0;
  if (!unit.empty()) {
    const std::optional<LengthUnit> parsed = parseLengthUnit(unit);
    if (!parsed) {
      throw InputError(fmt::format("{}: unit '{}' not understood; expected mm, cm or m", what, unit));
    }
    scale = millimetresPer(*parsed);
  }
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(fmt::format("{}: '{}' is not a positive length", what, text));
  }
  return value * scale;
}

SocketReadOptions readOptions(const ConstraintCliOptions& o) {
  SocketReadOptions r;
  const std::optional<AngleUnit> angle = parseAngleUnit(o.angle_unit);
  if (!angle) throw InputError("--angle-unit '" + o.angle_unit + "' not understood; expected rad or deg");
  r.angle_scale = radiansPer(*angle);
  if (!o.socket_distance.empty()) r.socket_distance_mm = lengthOption_mm(o.socket_distance, "--socket-distance");
  r.distance_sigma_mm = positiveNumberOption(fmt::format("{}", o.distance_sigma_mm), "--distance-sigma-mm");
  r.contact_sigma_mm = positiveNumberOption(fmt::format("{}", o.contact_sigma_mm), "--contact-sigma-mm");
  return r;
}

/// The cross-validation asked for, or none. `auto` holds out whole tool positions when there
/// are several, else configurations in 5 folds, fewer when the groups are small, none when not
/// even 2 folds leave 2 configurations per group to fit on (said so).
std::optional<ConstraintCrossValidationOptions> crossValidation(const std::string& text,
                                                                const ConstraintSet& train) {
  if (text == "none") return std::nullopt;
  ConstraintCrossValidationOptions o;
  if (text == "positions" || (text == "auto" && toolPositions(train).size() > 1)) {
    o.split = ConstraintSplit::kByToolPosition;
    return o;
  }
  o.split = ConstraintSplit::kByConfiguration;
  if (text == "auto") {
    o.folds = constraintConfigurationFolds(train, 5);
    if (o.folds >= 2) return o;
    fmt::print("cross-validation: none (--cross-validate auto): the groups are too small to hold "
               "configurations out\n");
    return std::nullopt;
  }
  if (text == "kfold") return o;
  if (text.rfind("kfold:", 0) == 0) {
    o.folds = static_cast<int>(positiveNumberOption(text.substr(6), "--cross-validate kfold:K"));
    return o;
  }
  throw InputError("--cross-validate '" + text +
                   "' not understood with constraint rows; expected auto, none, positions or "
                   "kfold[:K]");
}

void printTable(const std::string& label, const ConsistencyReport& before,
                const ConsistencyReport& after) {
  for (size_t p = 0; p < after.positions.size(); ++p) {
    const PositionConsistency& b = before.positions[p];
    const PositionConsistency& a = after.positions[p];
    fmt::print("  {:<6} {:<16} {:>3} configs  consistency {:7.3f} -> {:6.3f} mm   distance "
               "error {:6.3f} -> {:6.3f} mm\n",
               label, a.position, a.configurations, b.mean_mm, a.mean_mm, b.distance_error_mm,
               a.distance_error_mm);
  }
  int configurations = 0;
  for (const PositionConsistency& p : after.positions) configurations += p.configurations;
  fmt::print("  {:<6} {:<16} {:>3} configs  consistency {:7.3f} -> {:6.3f} mm (mean over "
             "positions {:.3f} -> {:.3f})\n",
             label, "all", configurations, before.mean_mm, after.mean_mm,
             before.position_mean_mm, after.position_mean_mm);
}

nlohmann::json accuracyJson(const ConsistencyReport& before, const ConsistencyReport& after) {
  return {{"before", toJson(before)}, {"after", toJson(after)}};
}

/// The link masses for --joint-compliance: from the URDF the model was read from.
GravityModel complianceGravity(const ConstraintCliOptions& o, const SharedCalibrateInputs& shared,
                               const ConstraintSet& all) {
  if (!o.joint_compliance) return {};
  const std::string& path = shared.model;
  if (path.size() <= 5 || path.compare(path.size() - 5, 5, ".urdf") != 0) {
    throw InputError("--joint-compliance: the gravity torques need the link masses; give the "
                     "model as a URDF whose links have <inertial> masses (--model robot.urdf)");
  }
  if (!all.tracker.measurements.empty()) {
    throw InputError("--joint-compliance applies to the constraint rows only; fit --data "
                     "without it");
  }
  return readUrdfGravity(path, shared.urdf);
}

void printCompliance(const ConstraintCalibrationResult& r, const KinematicModel& model) {
  if (r.compliance_joints.empty()) return;
  fmt::print("joint compliance under gravity (the joint read as q + c tau(q)):\n");
  for (int j : r.compliance_joints) {
    const double c = r.compliance.compliance[j];
    const double se = r.compliance_standard_errors.size() > j ? r.compliance_standard_errors[j]
                                                              : std::nan("");
    const bool revolute = model.joints[static_cast<size_t>(j)].type == JointType::kRevolute;
    const std::string stiffness =
        revolute && c > 0.0 ? fmt::format("   stiffness {:.1f} kN m/rad", 1e-3 / c) : "";
    fmt::print("  {:<16} {:9.3f} +- {:.3f} {}{}\n", model.joints[static_cast<size_t>(j)].name,
               c * 1e6, se * 1e6, revolute ? "urad/(N m)" : "um/N", stiffness);
  }
}

void printInputs(const KinematicModel& model, const ConstraintSet& all,
                 const ConstraintCliOptions& o, const SharedCalibrateInputs& shared) {
  if (!all.tracker.measurements.empty()) {
    fmt::print("tracker {}: {} measurements fitted together with the constraint rows\n",
               shared.data, all.tracker.size());
  }
  fmt::print("model {}: {} parameters; sockets {}: {} tool positions, {} groups, {} "
             "configurations, {} known distances\n",
             model.name, parameterCount(model), o.sockets.empty() ? o.groups : o.sockets,
             toolPositions(all).size(), all.groups.size(), configurationCount(all),
             all.distances.size());
}

/// The Markdown report's folder: --report, else the output without .yaml and "-report"; empty
/// with --no-report.
std::string reportFolder(const SharedCalibrateInputs& shared) {
  if (shared.no_report) return "";
  if (!shared.report.empty()) return shared.report;
  if (shared.output.empty()) return "";
  return std::filesystem::path(shared.output).replace_extension("").string() + "-report";
}

}  // namespace

void addConstraintOptions(CLI::App* command, ConstraintCliOptions* o) {
  CLI::Option* groups = command->add_option(
      "--groups", o->groups,
      "Constraint rows: a CSV with a group column (fixed points and planes), instead of --data");
  command->add_option("--distances", o->distances,
                      "With --groups: known distances, group_a,group_b,distance_mm[,sigma_mm]")
      ->needs(groups);
  CLI::Option* sockets = command->add_option("--sockets", o->sockets,
                      "Ball-in-socket recordings: a folder of tool positions, each with "
                      "hole_<k>.csv files (joint values per line); with --data, fitted together "
                      "with those measurements");
  command->add_option("--socket-distance", o->socket_distance,
                      "Known distance between consecutive sockets of a tool position (50mm)");
  command->add_option("--distance-sigma-mm", o->distance_sigma_mm,
                      "Standard deviation of the socket distance (mm)")->capture_default_str();
  command->add_option("--contact-sigma-mm", o->contact_sigma_mm,
                      "Standard deviation of a ball in its socket, per axis (mm)")
      ->capture_default_str();
  command->add_option("--socket-angle-unit", o->angle_unit,
                      "Unit of the joint values in the socket files (rad or deg)")
      ->capture_default_str();
  command->add_option("--train", o->train,
                      "With --sockets: fit on these tool positions only; the others are held "
                      "out and reported as a test")
      ->delimiter(',');
  command->add_option("--test", o->test,
                      "With --train: the held-out tool positions to report (default: every one "
                      "not trained on)")
      ->delimiter(',');
  command->add_option("--outliers", o->outlier_factor,
                      "With --sockets: set aside configurations further than this many times "
                      "the median distance from their socket's centroid, once, and refit "
                      "(0: keep all)")
      ->capture_default_str();
  command->add_option("--figure", o->figure,
                      "With --sockets: draw the consistency before and after (PATH.png, .svg)");
  command->add_flag("--joint-compliance", o->joint_compliance,
                    "With --sockets or --groups and a URDF model whose links have <inertial> "
                    "masses: fit each joint's compliance under gravity (the joint read as q + c "
                    "tau(q)) with the geometry");
  sockets->excludes(groups);
}

bool constraintPathRequested(const ConstraintCliOptions& options) {
  return !options.sockets.empty() || !options.groups.empty();
}

ConstraintSet readConstraints(const ConstraintCliOptions& o, const KinematicModel& model) {
  if (!o.sockets.empty()) return readSocketFolder(o.sockets, model, readOptions(o));
  ConstraintSet set = readGroupCsv(o.groups, model, o.contact_sigma_mm);
  if (!o.distances.empty()) addDistancesCsv(o.distances, &set);
  return set;
}

namespace {

void printRun(const ConstraintRun& run, const ConstraintRunOptions& options) {
  for (const std::string& w : run.analysis.warnings) fmt::print("{}\n", w);
  fmt::print("{}", describeIdentifiability(run.analysis.analysis, run.analysis_threshold));
  if (run.selection) {
    fmt::print("parameter choice (--select cv), cross-validated by {}:\n", run.selection->split);
    for (size_t i = 0; i < run.selection->candidates.size(); ++i) {
      const ConstraintPriorCandidate& c = run.selection->candidates[i];
      const std::string against =
          i == 0 ? std::string(45, ' ')
                 : fmt::format("   better than the narrower by {:+.4f} +- {:.4f} mm",
                               c.improvement_mm, c.standard_error_mm);
      fmt::print("  prior {:6g} x tolerance   held-out {:.4f} mm{}{}\n", c.prior_scale, c.cv_mm,
                 against, c.chosen ? "   <- chosen" : "");
    }
    fmt::print("  {}\n", run.selection->description);
  } else if (run.prior_scale > 0.0) {
    const bool fallback = options.rule == ConstraintRule::kCrossValidatedPrior;
    fmt::print("parameter choice (--select {}): every parameter above, prior of the tolerance "
               "({:g} mm, {:g} mrad){}\n",
               fallback ? "cv" : "prior", options.tolerance_length_mm,
               options.tolerance_angle_rad * 1e3,
               fallback ? "; the groups are too small to hold configurations out, so no wider "
                          "prior is tried"
                        : "");
  }
  const ConstraintCalibrationResult& result = run.result;
  fmt::print("solver: {} after {} iterations: {}\n", statusName(result.status), result.iterations,
             result.message);
}

/// The held-out rows under the training outlier rule: what MUKCa-style figures (outliers
/// removed before the metric) compare with.
void heldOutWithoutOutliers(const KinematicModel& model, const ConstraintSet& test,
                            const ConstraintCalibrationResult& result, double factor,
                            nlohmann::json* doc) {
  std::vector<std::string> removed;
  const ConstraintSet kept =
      withoutOutliers(model, test, result.error, result.compliance, factor, &removed);
  const ConsistencyReport kept_after = constraintConsistency(
      model, deflectedConstraintSet(model, kept, result.compliance), result.error);
  fmt::print("  held out, the same outlier rule ({} of {} configurations set aside):\n",
             removed.size(), configurationCount(test));
  for (const PositionConsistency& p : kept_after.positions) {
    fmt::print("  test*  {:<16} {:>3} configs  consistency {:6.3f} mm\n", p.position,
               p.configurations, p.mean_mm);
  }
  fmt::print("  test*  {:<16} {:>3} configs  consistency {:6.3f} mm (mean over positions "
             "{:.3f})\n",
             "all", configurationCount(kept), kept_after.mean_mm, kept_after.position_mean_mm);
  (*doc)["test_without_outliers"] = toJson(kept_after);
  (*doc)["test_outliers"] = removed;
}

/// The consistency before and after, trained and held out, printed and in `doc`.
void addConsistency(const KinematicModel& model, const ConstraintSet& train,
                    const ConstraintSet& test, const ConstraintCliOptions& o,
                    const ConstraintCalibrationResult& result, nlohmann::json* doc) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  // The calibrated figures see the joints where the fitted compliance puts them.
  const auto real = [&](const ConstraintSet& set) {
    return deflectedConstraintSet(model, set, result.compliance);
  };
  const ConsistencyReport train_before = constraintConsistency(model, train, zero);
  const ConsistencyReport train_after = constraintConsistency(model, real(train), result.error);
  const ConsistencyReport fitted_after =
      constraintConsistency(model, real(result.fitted), result.error);
  fmt::print("consistency error, nominal -> calibrated:\n");
  printTable("train", train_before, train_after);
  if (!result.outliers.empty()) {
    fmt::print("  train without the {} outliers: {:.3f} mm\n", result.outliers.size(),
               fitted_after.mean_mm);
  }
  (*doc)["train"] = accuracyJson(train_before, train_after);
  (*doc)["train_without_outliers"] = toJson(fitted_after);
  if (test.groups.empty()) return;
  const ConsistencyReport test_before = constraintConsistency(model, test, zero);
  const ConsistencyReport test_after = constraintConsistency(model, real(test), result.error);
  printTable("test", test_before, test_after);
  (*doc)["test_positions"] = toolPositions(test);
  (*doc)["test"] = accuracyJson(test_before, test_after);
  if (o.outlier_factor > 0.0) heldOutWithoutOutliers(model, test, result, o.outlier_factor, doc);
}

/// --cross-validate: the whole procedure, the parameter choice included, repeated per fold.
void crossValidate(const KinematicModel& model, const ConstraintSet& train,
                   const std::vector<int>& candidates, const ConstraintRunOptions& options,
                   const std::string& text, nlohmann::json* doc) {
  const auto asked = crossValidation(text, train);
  if (!asked) return;
  const int folds = asked->split == ConstraintSplit::kByToolPosition
                        ? static_cast<int>(toolPositions(train).size())
                        : asked->folds;
  ProgressBar bar("cross-validation: folds", folds, false);
  const ConstraintCrossValidation cv = crossValidateRun(
      model, train, candidates, options, asked->split, asked->folds,
      [&bar](int done) { bar.update(done); });
  bar.finish();
  fmt::print("cross-validation by {} ({} folds{}{}): held-out error {:.3f} -> {:.3f} mm\n",
             asked->split == ConstraintSplit::kByToolPosition ? "tool position" : "configuration",
             cv.folds.size(),
             cv.unusable_folds > 0 ? fmt::format(", {} unusable", cv.unusable_folds) : "",
             options.rule == ConstraintRule::kCrossValidatedPrior ? ", the choice made in each"
                                                                  : "",
             cv.mean_before_mm, cv.mean_after_mm);
  (*doc)["cross_validation"] = toJson(cv);
  (*doc)["cross_validation"]["nested_selection"] =
      options.rule == ConstraintRule::kCrossValidatedPrior;
}

/// The model, the JSON, the URDF, the figure and the Markdown report.
void writeOutputs(const KinematicModel& model, const ConstraintCliOptions& o,
                  const SharedCalibrateInputs& shared, const ConstraintCalibrationResult& result,
                  const nlohmann::json& doc) {
  const KinematicModel calibrated = withCorrections(model, result.error);
  if (!result.compliance_joints.empty() && (!shared.output.empty() || !shared.export_urdf.empty())) {
    fmt::print("note: the model file and the URDF hold the calibrated geometry; the joint "
               "compliance is in the report (JSON calibration.joint_compliance)\n");
  }
  if (!shared.output.empty()) writeModelYaml(calibrated, shared.output);
  if (!shared.json.empty()) writeJson(doc, shared.json);
  if (!shared.export_urdf.empty()) {
    UrdfExportOptions urdf;
    urdf.tcp_link = "ball_link";
    writeUrdf(calibrated, shared.export_urdf, urdf);
  }
  if (!o.figure.empty()) {
    fmt::print("figure: {}\n", renderFigure(constraintConsistencyFigure(doc), o.figure).png_path);
  }
  const std::string folder = reportFolder(shared);
  if (!folder.empty()) {
    writeConstraintReport(doc, folder, shared.command_line);
    fmt::print("report: {}/report.md\n", folder);
  }
}

}  // namespace

int runConstraintCalibration(const ConstraintCliOptions& o, const SharedCalibrateInputs& shared) {
  const KinematicModel model = loadModelForCli(shared.model, shared.urdf);
  ConstraintSet all = readConstraints(o, model);
  if (!shared.data.empty()) all.tracker = readMeasurementsForCli(shared.data, model, shared.csv);
  validateConstraintSet(all, model);
  const PositionSplit split = splitByPosition(all, o.train, o.test, "--train", "--test");
  const ConstraintSet& train = split.train;
  const ConstraintSet& test = split.test;
  const GravityModel gravity = complianceGravity(o, shared, all);
  const ConstraintRunOptions options =
      constraintRunOptions(parseConstraintRule(shared.select, "--select"), shared.threshold,
                           shared.max_iterations, o.outlier_factor, gravity);
  requireOutputFolders({shared.output, shared.json, shared.export_urdf, o.figure});
  printInputs(model, all, o, shared);

  const std::vector<int> candidates = chooseCandidates(model, shared.free, shared.fixed);
  const ConstraintRun run = kincal::runConstraintCalibration(model, train, candidates, options);
  printRun(run, options);
  const ConstraintCalibrationResult& result = run.result;
  if (!result.usable()) {
    fmt::print(stderr, "kincal: the calibration must not be used: {}\n", result.message);
    return kExitNumerical;
  }
  printCompliance(result, model);
  const ConstraintSet fitted = deflectedConstraintSet(model, result.fitted, result.compliance);
  const ConstraintFitQuality quality =
      assessConstraintFitQuality(fitted, constraintConsistency(model, fitted, result.error));
  if (quality.poor && !shared.accept_poor_fit) {
    fmt::print(stderr,
               "kincal: the calibration must not be used: the fit does not explain the "
               "measurements: {}; nothing is written (--accept-poor-fit writes it anyway)\n",
               quality.message);
    return kExitNumerical;
  }
  if (quality.poor) fmt::print("warning: {}; written as asked (--accept-poor-fit)\n", quality.message);
  nlohmann::json doc = {{"model", model.name},
                        {"sockets", o.sockets.empty() ? o.groups : o.sockets},
                        {"train_positions", toolPositions(train)},
                        {"identifiability", toJson(run.analysis)},
                        {"selection", selectionJson(run, options, model)},
                        {"calibration", toJson(result, model)},
                        {"fit_quality", toJson(quality)}};
  addConsistency(model, train, test, o, result, &doc);
  crossValidate(model, train, candidates, options, shared.cross_validate, &doc);
  writeOutputs(model, o, shared, result, doc);
  return kExitOk;
}

}  // namespace kincal::cli
