// kincal calibrate: identify a robot's parameter errors from measurements and write the
// calibrated model, its report, and the accuracy on poses the fit did not see. The calibration
// itself is the library's (identify/calibration_workflow.hpp); this file reads the files,
// checks the outputs, prints what the workflow says and writes what it found.
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "constraint_calibrate.hpp"
#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/report/calibration_report.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/report/parameter_table.hpp"
#include "kincal/io/setting_text.hpp"
#include "kincal/io/urdf.hpp"
#include "kincal/io/ur_calibration.hpp"
#include "kincal/io/urdf_patch.hpp"
#include "kincal/measure/robust_loss.hpp"

namespace kincal::cli {
namespace {

/// The command line of `kincal calibrate` (tracker measurements), as typed.
struct CalibrateOptions {
  std::string model;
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
  std::string joint_errors = "auto";  ///< --joint-errors: auto, none or a list of families
  std::string gravity = "0,0,-1";     ///< --gravity: its direction in the robot's base frame
  std::string harmonic_orders = "1,2";
  SolverOptions solver_options;
  std::vector<std::string> free, fixed, only;
  CsvCliOptions csv;
  std::string export_urdf, export_table;
  UrdfImportOptions urdf;
  UrdfPatchOptions urdf_patch;  ///< --export-urdf of a URDF model: where the frames go
  std::string ur_calibration, export_ur_calibration;  ///< UR driver calibration files
  /// Set-up checks: the orientation frame, the weights, the fit quality.
  struct SetUp {
    std::string orientation_frame = "auto";  ///< auto, none or estimate
    std::string weights = "auto";            ///< auto (estimate unstated sigmas) or stated
    bool accept_poor_fit = false;
    bool accept_implausible = false;
  } setup;
};

/// The workflow's settings from the command line's text, each checked and named as typed.
CalibrationWorkflowOptions workflowOptions(const CalibrateOptions& o) {
  CalibrationWorkflowOptions w;
  w.analysis.condition_threshold = o.threshold;
  w.analysis.scaling = columnScalingSetting(o.scaling, "--scaling");
  w.solver_options = o.solver_options;
  w.solver_options.loss = robustLossSetting(o.robust, "--robust");
  w.orientation_frame = orientationFrameSetting(o.setup.orientation_frame, "--orientation-frame");
  w.weights = weightsSetting(o.setup.weights, "--weights");
  w.cross_validation = crossValidationRequestSetting(o.cross_validate, "--cross-validate");
  w.register_frames = frameRegistrationSetting(o.register_frames, "--register");
  w.solver = solverSetting(o.solver, "--solver");
  w.selection = parameterSelectionSetting(o.select, "--select");
  w.joint_errors = jointErrorsSetting(o.joint_errors, "--joint-errors");
  w.joint_errors.request.gravity_base_m_s2 = gravitySetting(o.gravity, "--gravity");
  w.joint_errors.request.harmonic_orders =
      harmonicOrdersSetting(o.harmonic_orders, "--harmonic-orders");
  w.reanalyze = !o.no_reanalyze;
  w.free = o.free;
  w.fix = o.fixed;
  w.only = o.only;
  w.accept_poor_fit = o.setup.accept_poor_fit;
  w.accept_implausible = o.setup.accept_implausible;
  for (const std::string& name : builtinModelNames()) w.alternatives.push_back(builtinModel(name));
  w.spelling = SettingSpelling::kCommandLine;
  w.validate();
  return w;
}

/// The hash --export-ur-calibration keeps: that of --ur-calibration, which the driver compares
/// with the robot's calibration checksum.
std::string urCalibrationHash(const CalibrateOptions& o) {
  if (o.ur_calibration.empty()) {
    throw InputError("--export-ur-calibration needs --ur-calibration FILE, the robot's own "
                     "calibration file (from the driver's ur_calibration tool): the file written "
                     "keeps its hash, which the driver compares with the robot's");
  }
  return readUrCalibration(o.ur_calibration).hash;
}

/// What the files hold.
struct CalibrateInputs {
  KinematicModel model;
  MeasurementSet measured;
  std::optional<MeasurementSet> validation;
  std::string report_dir;  ///< empty with --no-report
  std::string ur_hash;     ///< the hash of --ur-calibration, for --export-ur-calibration
};

/// The model, the measurements and the output paths; refuses to overwrite an input.
CalibrateInputs readInputs(const CalibrateOptions& o) {
  CalibrateInputs in;
  in.model = loadModelForCli(o.model, o.urdf, o.ur_calibration);
  if (!o.export_ur_calibration.empty()) in.ur_hash = urCalibrationHash(o);
  if (!o.export_urdf.empty() && isUrdfPath(o.model)) checkTcpHasAPlace(in.model, o.urdf_patch);
  const CsvOptions csv = toCsvOptions(o.csv);
  // Targets named in the file but not in the model are added: their offsets are unknown.
  for (const std::string& name : readTargetNames(o.data, csv)) {
    if (findTarget(in.model, name) < 0) in.model = withTarget(in.model, name);
  }
  in.measured = readMeasurementsForCli(o.data, in.model, csv);
  if (!o.validation.empty()) in.validation = readMeasurementsForCli(o.validation, in.model, csv);
  in.report_dir = o.no_report ? ""
                  : !o.report.empty()
                      ? o.report
                      : std::filesystem::path(o.output).replace_extension("").string() + "-report";
  const std::vector<std::string> outputs = {o.output, o.json, o.export_urdf, o.export_table,
                                            o.export_ur_calibration};
  requireOutputFolders(outputs);
  for (const std::string& out : outputs) {
    if (!out.empty()) {
      refuseToOverwriteInputs(out, {o.model, o.data, o.validation, o.ur_calibration});
    }
  }
  return in;
}

/// The Markdown report's contents, from the run.
CalibrationReport humanReport(const CalibrateOptions& o, const CalibrationWorkflowResult& r) {
  CalibrationReport human;
  human.verdict = r.verdict();
  human.command_line = commandLine();
  human.data_file = o.data;
  human.model = r.model;
  human.data = r.data;
  human.run = r.run;
  human.robust_loss = robustLossName(r.options.solver_options.loss);
  human.frames = r.frames;
  human.weights = r.weights;
  human.fit_quality = r.fit_quality;
  human.plausibility = r.plausibility;
  human.fitted = r.fitted;
  human.uncertainty = r.uncertainty;
  human.suspicious = r.suspicious;
  human.validation = r.validation_accuracy;
  human.cross_validation = r.cross_validation;
  human.cross_validation_frames_only = r.cross_validation_frames_only;
  human.cross_validation_given_weights = r.cross_validation_given_weights;
  human.joint_errors = r.joint_error_summary;
  return human;
}

/// A URDF or UR calibration file written from a model with joint errors holds its geometry
/// alone: a warning, and the same line in the report, with what the geometry alone predicts.
void warnOfJointErrorsLeftOut(const CalibrateOptions& o, const CalibrationWorkflowResult& r,
                              CalibrationReport* human) {
  std::vector<std::string> files;
  for (const std::string& f : {o.export_urdf, o.export_ur_calibration}) {
    if (!f.empty()) files.push_back(f);
  }
  const JointErrorSummary& s = r.joint_error_summary;
  if (files.empty() || s.joints.empty()) return;
  double largest = 0.0;
  std::string joint;
  for (const JointErrorSize& j : s.joints) {
    if (j.largest > largest) {
      largest = j.largest;
      joint = j.name;
    }
  }
  std::string text = fmt::format(
      "{} hold{} the geometry alone: the joint errors (up to {:.3f} mrad on {} at the measured "
      "poses) are left out",
      fmt::join(files, " and "), files.size() == 1 ? "s" : "", 1e3 * largest, joint);
  const double geometry_rms = s.geometryOnlyPressRms();
  if (std::isfinite(geometry_rms)) {
    text += fmt::format("; the geometry alone predicts held-out configurations to {:.4f} mm rms "
                        "(estimated, leave one configuration out), the model with them to "
                        "{:.4f} mm",
                        geometry_rms, r.run.selection && r.run.selection->ok
                                          ? r.run.selection->candidates[static_cast<size_t>(
                                                                            r.run.selection->chosen)]
                                                .press_rms_mm
                                          : std::nan(""));
  }
  text += "; kincal compensate with the calibrated model carries them to the robot";
  fmt::print(stderr, "kincal: warning: {}\n", text);
  human->joint_errors_left_out = text;
}

/// The calibrated model, its URDF and table, the reports; says what was written.
void writeOutputs(const CalibrateOptions& o, const CalibrateInputs& in,
                  const CalibrationWorkflowResult& r) {
  nlohmann::json report = r.toJson();
  CalibrationReport human = humanReport(o, r);
  // A URDF model is written back into its own file: patched before anything is written, so
  // that a TCP it cannot hold stops the command with no output at all.
  // A URDF and the UR driver's file hold the geometry alone: the joint errors are left out.
  const KinematicModel geometry = withoutJointErrorTerms(r.calibratedModel());
  const KinematicModel given_geometry = withoutJointErrorTerms(r.model);
  std::optional<UrdfPatch> patched;
  if (!o.export_urdf.empty() && isUrdfPath(o.model)) {
    UrdfPatchOptions patch = o.urdf_patch;
    patch.chain = o.urdf;
    patched = patchUrdf(readFile(o.model), o.model, geometry, patch);
    report["urdf"] = toJson(*patched, o.export_urdf);
  }
  std::optional<UrCalibration> ur;
  if (!o.export_ur_calibration.empty()) {
    ur = urCalibrationOf(given_geometry, geometry, in.ur_hash);
  }
  writeModelYaml(r.calibratedModel(), o.output);
  human.outputs.push_back(o.output);
  if (ur) {
    writeUrCalibration(*ur, o.export_ur_calibration);
    human.outputs.push_back(o.export_ur_calibration);
  }
  if (patched) {
    writeFileAtomically(o.export_urdf, patched->text);
    human.outputs.push_back(o.export_urdf);
  } else if (!o.export_urdf.empty()) {
    writeUrdf(geometry, o.export_urdf);
    human.outputs.push_back(o.export_urdf);
  }
  warnOfJointErrorsLeftOut(o, r, &human);
  if (!o.export_table.empty()) {
    const bool as_csv = std::filesystem::path(o.export_table).extension() == ".csv";
    writeFileAtomically(o.export_table,
                        parameterTable(r.model, r.run.result.error,
                                       as_csv ? TableFormat::kCsv : TableFormat::kMarkdown));
    human.outputs.push_back(o.export_table);
  }
  if (!o.json.empty()) human.outputs.push_back(o.json);
  if (!in.report_dir.empty()) {
    writeCalibrationReport(human, in.report_dir);
    report["report"] = (std::filesystem::path(in.report_dir) / "report.md").string();
  }
  if (!o.json.empty()) writeJson(report, o.json);
  fmt::print("calibrated model: {}\n", o.output);
  for (size_t i = 1; i < human.outputs.size(); ++i) fmt::print("wrote {}\n", human.outputs[i]);
  if (!in.report_dir.empty()) {
    fmt::print("report: {}\n", (std::filesystem::path(in.report_dir) / "report.md").string());
  }
  if (patched) fmt::print("{}", urdfPatchSummary(*patched));
}

int runCalibrate(const CalibrateOptions& o) {
  const CalibrateInputs in = readInputs(o);
  CalibrationWorkflowOptions options = workflowOptions(o);
  // Known masses: the URDF's <inertial> elements (a model file holds its own).
  if (isUrdfPath(o.model) && options.joint_errors.mode == JointErrorSetting::Mode::kGiven) {
    options.joint_errors.request.masses = readUrdfGravity(o.model, o.urdf).masses;
  }
  const CalibrationWorkflowResult r =
      runCalibrationWorkflow(in.model, in.measured, options, in.validation, printWorkflowMessage);
  if (r.usable()) {
    writeOutputs(o, in, r);
    return kExitOk;
  }
  // A run stopped after its solve still has a report to write; the frames' failure has none.
  if (r.status != WorkflowStatus::kFramesNotFound && !o.json.empty()) writeJson(r.toJson(), o.json);
  fmt::print(stderr, "kincal: error: {}\n", r.message);
  return kExitNumerical;
}

/// Options of the tracker path that the constraint path (--sockets, --groups) does not use.
const std::vector<std::string> kTrackerOnlyOptions = {
    "--robust",  "--solver",       "--scaling",          "--only",   "--validation",
    "--weights", "--register",     "--export-table",     "--mu0",    "--lambda",
    "--orientation-frame",         "--no-reanalyze",     "--accept-implausible",
    "--ur-calibration", "--export-ur-calibration", "--urdf-world-link", "--urdf-tcp-joint",
    "--urdf-tcp-link"};

/// Options of the constraint path that the tracker path does not use.
const std::vector<std::string> kConstraintOnlyOptions = {
    "--socket-distance", "--distance-sigma-mm", "--contact-sigma-mm", "--socket-angle-unit",
    "--train",           "--test",              "--outliers",         "--figure",
    "--joint-compliance"};

/// A usage error for an option given to the path that would ignore it.
void refuseOptionsOfTheOtherPath(const CLI::App& command, bool constraint_path) {
  const std::vector<std::string>& unused =
      constraint_path ? kTrackerOnlyOptions : kConstraintOnlyOptions;
  for (const std::string& name : unused) {
    if (command.count(name) == 0) continue;
    throw CLI::ValidationError(
        name, constraint_path
                  ? "applies to tracker measurements (--data) only, not to constraint rows "
                    "(--sockets, --groups); leave it out"
                  : "applies to constraint rows (--sockets, --groups) only; leave it out or "
                    "give --sockets");
  }
}

}  // namespace

CommandRunner addCalibrateCommand(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Identify parameter errors from measurements; write the calibrated model and a report");
  sub->add_option("--model", o->model,
                  "The robot: a built-in model name (kincal models), a model YAML or a URDF file")
      ->required();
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
                  "Also write the calibrated model as URDF: a URDF --model is written back with "
                  "only its joint origins changed, another model as a kinematic skeleton");
  sub->add_option("--urdf-world-link", o->urdf_patch.world_link,
                  "--export-urdf of a URDF model: also write the instrument's world frame, as a "
                  "new root link of this name fixed to the base link (default: not written)");
  sub->add_option("--urdf-tcp-joint", o->urdf_patch.tcp_joint,
                  "--export-urdf of a URDF model: put the TCP on a new fixed joint of this name "
                  "from the tip link (default: into the tip link's joint, when it is fixed)");
  sub->add_option("--urdf-tcp-link", o->urdf_patch.tcp_link,
                  "The new link of --urdf-tcp-joint")
      ->capture_default_str();
  sub->add_option("--ur-calibration", o->ur_calibration,
                  "A UR driver calibration file (kinematics: shoulder .. wrist_3, hash) whose "
                  "joint origins are the nominal geometry of a UR --model");
  sub->add_option("--export-ur-calibration", o->export_ur_calibration,
                  "Also write the calibrated UR driver calibration file (the hash of "
                  "--ur-calibration kept)");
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
  sub->add_option("--joint-errors", o->joint_errors,
                  "Pose-dependent joint errors: auto (with --select cv, gravity deflection and "
                  "joint harmonics, each kept only when it predicts held-out configurations "
                  "better), none (the geometry alone), or a list of gravity, harmonics and "
                  "known-masses (the URDF's or model file's masses) kept whatever the data say")
      ->capture_default_str();
  sub->add_option("--gravity", o->gravity,
                  "Direction of gravity in the robot's base frame, x,y,z (0,0,-1 upright; a wall "
                  "or ceiling mount otherwise); the instrument's world frame does not change it")
      ->capture_default_str();
  sub->add_option("--harmonic-orders", o->harmonic_orders,
                  "Orders of the joint harmonics, sin and cos of n times the joint angle")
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
  sub->add_flag("--accept-implausible", o->setup.accept_implausible,
                "Write the model even when the calibrated robot is not plausible (the measured "
                "points at another scale than the model's, a length unit; or identified errors "
                "far beyond the tolerances and the nominal geometry, another robot)");
  sub->add_flag("--accept-poor-fit", o->setup.accept_poor_fit,
                "Write the model even when the fit does not explain the measurements (residuals "
                "over 20 sigma, or orientations over 3 deg rms; with --sockets or --groups: "
                "contacts or known distances over 20 sigma)");
  // Constraint rows (ball in socket) instead of measurements: constraint_calibrate.cpp.
  auto constraints = std::make_shared<ConstraintCliOptions>();
  addConstraintOptions(sub, constraints.get());
  sub->callback([sub, o, constraints] {
    if (o->data.empty() && !constraintPathRequested(*constraints)) {
      throw CLI::RequiredError("--data");  // or --sockets, --groups (see --help)
    }
    if (o->output.empty()) throw CLI::RequiredError("--output");
    refuseOptionsOfTheOtherPath(*sub, constraintPathRequested(*constraints));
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
    shared.joint_errors = o->joint_errors;
    shared.gravity = o->gravity;
    shared.harmonic_orders = o->harmonic_orders;
    return runConstraintCalibration(*constraints, shared);
  };
}

}  // namespace kincal::cli
