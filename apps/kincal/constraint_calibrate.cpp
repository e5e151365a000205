// kincal calibrate --sockets: fit a robot to ball-in-socket recordings, trained on some tool
// positions and tested on the others.
#include "constraint_calibrate.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <optional>

#include "cli_support.hpp"
#include "progress_bar.hpp"
#include "kincal/identify/constraint_calibration.hpp"
#include "kincal/identify/constraint_pipeline.hpp"
#include "kincal/identify/constraint_identifiability.hpp"
#include "kincal/identify/constraint_validation.hpp"
#include "kincal/identify/constraint_workflow.hpp"
#include "kincal/io/setting_text.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/constraint_files.hpp"
#include "kincal/report/constraint_report.hpp"
#include "kincal/report/gnuplot_figure.hpp"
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

/// The link masses for --joint-compliance: from the URDF the model was read from.
GravityModel complianceGravity(const ConstraintCliOptions& o, const SharedCalibrateInputs& shared) {
  if (!o.joint_compliance) return {};
  const std::string& path = shared.model;
  if (path.size() <= 5 || path.compare(path.size() - 5, 5, ".urdf") != 0) {
    throw InputError("--joint-compliance: the gravity torques need the link masses; give the "
                     "model as a URDF whose links have <inertial> masses (--model robot.urdf)");
  }
  return readUrdfGravity(path, shared.urdf);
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
    writeUrdf(withoutJointErrorTerms(calibrated), shared.export_urdf, urdf);
    if (hasJointErrors(calibrated)) {
      fmt::print(stderr, "kincal: warning: {} holds the geometry alone: the joint errors are "
                         "left out (the model file holds them; kincal compensate carries them "
                         "to the robot)\n",
                 shared.export_urdf);
    }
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

/// The workflow's settings from the command line's text.
ConstraintWorkflowOptions workflowOptions(const ConstraintCliOptions& o,
                                          const SharedCalibrateInputs& shared,
                                          const GravityModel& gravity) {
  ConstraintWorkflowOptions w;
  w.rule = constraintRuleSetting(shared.select, "--select");
  w.condition_threshold = shared.threshold;
  w.max_iterations = shared.max_iterations;
  w.outlier_factor = o.outlier_factor;
  w.compliance_gravity = gravity;
  w.free = shared.free;
  w.fix = shared.fixed;
  w.train = o.train;
  w.test = o.test;
  w.cross_validation = constraintCrossValidationSetting(shared.cross_validate, "--cross-validate");
  w.accept_poor_fit = shared.accept_poor_fit;
  w.spelling = SettingSpelling::kCommandLine;
  w.validate();
  return w;
}

}  // namespace

int runConstraintCalibration(const ConstraintCliOptions& o, const SharedCalibrateInputs& shared) {
  const KinematicModel model = loadModelForCli(shared.model, shared.urdf);
  ConstraintSet all = readConstraints(o, model);
  if (!shared.data.empty()) all.tracker = readMeasurementsForCli(shared.data, model, shared.csv);
  ConstraintWorkflowOptions options = workflowOptions(o, shared, complianceGravity(o, shared));
  options.joint_errors = jointErrorsSetting(shared.joint_errors, "--joint-errors");
  options.joint_errors.request.gravity_base_m_s2 = gravitySetting(shared.gravity, "--gravity");
  options.joint_errors.request.harmonic_orders =
      harmonicOrdersSetting(shared.harmonic_orders, "--harmonic-orders");
  if (options.joint_errors.mode == JointErrorSetting::Mode::kGiven && isUrdfPath(shared.model)) {
    options.joint_errors.request.masses = readUrdfGravity(shared.model, shared.urdf).masses;
  }
  requireOutputFolders({shared.output, shared.json, shared.export_urdf, o.figure});
  std::unique_ptr<ProgressBar> bar;
  const auto progress = [&bar](int done, int total) {
    if (!bar) bar = std::make_unique<ProgressBar>("cross-validation: folds", total, false);
    bar->update(done);
    if (done == total) bar->finish();
  };
  const ConstraintWorkflowResult r = runConstraintWorkflow(
      model, all, o.sockets.empty() ? o.groups : o.sockets, options, printWorkflowMessage, progress);
  if (!r.usable()) {
    if (!shared.json.empty()) writeJson(r.toJson(), shared.json);
    fmt::print(stderr, "kincal: {}\n", r.message);
    return kExitNumerical;
  }
  writeOutputs(r.model, o, shared, r.run.result, r.toJson());
  return kExitOk;
}

}  // namespace kincal::cli
