// kincal compensate: the joint values to command so that the calibrated robot reaches what a
// program written for the nominal model meant.
#include <fmt/core.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "kincal/io/setting_text.hpp"
#include "kincal/deploy/compensation.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"
#include "kincal/io/program_csv.hpp"
#include "kincal/io/robot_program.hpp"
#include "kincal/model/orientation.hpp"

namespace kincal::cli {
namespace {

struct CompensateOptions {
  std::string nominal;
  std::string calibrated;
  std::string targets;
  std::string program;  ///< --program: a CSV program or a controller's (URScript, KRL, RAPID, LS)
  std::vector<std::string> base_frames;  ///< --base-frame NAME=x,y,z,a,b,c
  std::vector<std::string> tool_frames;  ///< --tool-frame NAME=x,y,z,a,b,c
  std::string output;
  std::string json;
  std::string seed;
  bool position_only = false;
  bool cartesian = false;  ///< --cartesian: a CSV program's output as compensated poses
  double max_joint_change_deg = 10.0;
  double max_prismatic_change_mm = 10.0;
  double orientation_weight = 100.0;
  std::string angle_unit, length_unit;
};


/// The --seed values: one per joint, in the angle unit (deg unless --angle-unit) for revolute
/// joints and the length unit (mm unless --length-unit) for prismatic ones.
Eigen::VectorXd parseSeed(const std::string& text, const KinematicModel& model,
                          const CsvUnits& units) {
  const std::vector<double> values = numberListSetting(text, "--seed");
  if (static_cast<int>(values.size()) != jointCount(model)) {
    throw InputError(fmt::format("--seed: {} values given, the model '{}' has {} joints",
                                 values.size(), model.name, jointCount(model)));
  }
  Eigen::VectorXd seed(jointCount(model));
  for (int j = 0; j < seed.size(); ++j) {
    const bool revolute = model.joints[static_cast<size_t>(j)].type == JointType::kRevolute;
    seed[j] = values[static_cast<size_t>(j)] *
              (revolute ? radiansPer(units.angle.value_or(AngleUnit::kDegree))
                        : millimetresPer(units.length.value_or(LengthUnit::kMillimetre)));
  }
  return seed;
}

nlohmann::json targetJson(const ProgramTarget& p, const CompensatedTarget& t) {
  nlohmann::json j = toJson(t);
  j["target"] = p.label;
  j["line"] = p.source_line;
  return j;
}

/// "2.15 deg of j4 at target 'weld 3'" for the largest joint change.
std::string largestChange(const KinematicModel& model, const RobotProgram& program,
                          const CompensationResult& r) {
  double largest = -1.0;
  std::string text = "none";
  for (size_t i = 0; i < r.targets.size(); ++i) {
    const CompensatedTarget& t = r.targets[i];
    for (int j = 0; j < t.joint_change.size(); ++j) {
      const bool revolute = model.joints[static_cast<size_t>(j)].type == JointType::kRevolute;
      // Compare prismatic travel as the inverse kinematics does: 100 mm like 1 rad.
      const double size = std::abs(t.joint_change[j]) / (revolute ? 1.0 : 100.0);
      if (size <= largest) continue;
      largest = size;
      text = fmt::format("{:.4f} {} of {} at target '{}'",
                         std::abs(t.joint_change[j]) * (revolute ? kRadToDeg : 1.0),
                         revolute ? "deg" : "mm", model.joints[static_cast<size_t>(j)].name,
                         program.targets[i].label);
    }
  }
  return text;
}

/// "NAME=x,y,z,a,b,c" (mm, deg; R = Rz(a) Ry(b) Rx(c), KUKA's A, B, C) as a name and a frame.
std::pair<std::string, Eigen::Isometry3d> parseFrame(const std::string& text,
                                                     const std::string& option) {
  const size_t equals = text.rfind('=');
  if (equals == std::string::npos) {
    throw InputError(fmt::format("{} '{}': expected NAME=x,y,z,a,b,c (mm and deg) or NAME={}",
                                 option, text, option == "--tool-frame" ? "tcp" : "world"));
  }
  // "UT1=tcp": the models' (calibrated) TCP; "UF0=world": the models' world frame.
  const std::string value = text.substr(equals + 1);
  if ((option == "--tool-frame" && value == "tcp") ||
      (option == "--base-frame" && value == "world")) {
    return {text.substr(0, equals), Eigen::Isometry3d::Identity()};
  }
  const std::vector<double> v = numberListSetting(value, option + " " + text);
  if (v.size() != 6) {
    throw InputError(fmt::format("{} '{}': {} values; expected x,y,z,a,b,c (mm and deg)", option,
                                 text, v.size()));
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  T.linear() = rotationFromRollPitchYaw(v[5] * kDegToRad, v[4] * kDegToRad, v[3] * kDegToRad);
  return {text.substr(0, equals), T};
}

ProgramFrames framesFromOptions(const CompensateOptions& o) {
  ProgramFrames frames;
  for (const std::string& text : o.base_frames)
    frames.bases.insert(parseFrame(text, "--base-frame"));
  for (const std::string& text : o.tool_frames)
    frames.tools.insert(parseFrame(text, "--tool-frame"));
  return frames;
}

/// A program in a controller's language: compensated in place, written in the same language.
int runControllerProgram(const CompensateOptions& o, const KinematicModel& nominal,
                         const KinematicModel& calibrated, const CompensationOptions& options,
                         const Eigen::VectorXd& seed) {
  std::vector<InputWarning> warnings;
  const ControllerProgram program = readControllerProgram(o.program, std::nullopt, &warnings);
  for (const InputWarning& w : warnings) fmt::print(stderr, "kincal: {}\n", w.format());
  if (program.targets.empty()) {
    throw InputError(o.program, 0,
                     fmt::format("no targets found: expected literal targets of the {} format "
                                 "(see docs/deployment.md)",
                                 programFormatName(program.format)));
  }
  ProgramCompensationOptions program_options;
  program_options.compensation = options;
  program_options.frames = framesFromOptions(o);
  program_options.seed = seed;
  const ProgramCompensation c =
      compensateControllerProgram(program, nominal, calibrated, program_options);
  const CompensationResult& r = c.result;
  int cartesian = 0;
  for (const ControllerTarget& t : program.targets) {
    cartesian += t.kind == ProgramTargetKind::kCartesian ? 1 : 0;
  }
  fmt::print("compensate {} ({}: {} targets, {} Cartesian) for {}, calibrated model {}: {}\n",
             o.program, programFormatName(program.format), program.targets.size(), cartesian,
             nominal.name, calibrated.name,
             r.full_pose ? "full pose (position and tool orientation)" : "position only");
  fmt::print(
      "error without compensation (calibrated model at the nominal joints): mean {:.4f} mm, "
      "max {:.4f} mm\n",
      r.mean_uncompensated_position_error_mm, r.max_uncompensated_position_error_mm);
  if (!c.ok()) {
    for (const std::string& e : c.errors) fmt::print(stderr, "kincal: {}\n", e);
    fmt::print(stderr,
               "kincal: error: {} of {} targets could not be compensated; nothing written\n",
               c.errors.size(), r.targets.size());
    return kExitNumerical;
  }
  fmt::print(
      "after compensation (calibrated model at the commanded joints): max position "
      "residual {:.3g} mm, max orientation residual {:.3g} deg\n",
      r.max_position_residual_mm, r.max_orientation_residual_rad * kRadToDeg);
  writeFileAtomically(o.output, c.text);
  if (!o.json.empty()) {
    nlohmann::json report = compensationJson(nominal, calibrated, r, false);
    report["targets_are"] = "as each target's kind says";
    report["program"] = o.program;
    report["format"] = programFormatName(program.format);
    report["output"] = o.output;
    nlohmann::json targets = nlohmann::json::array();
    for (size_t i = 0; i < r.targets.size(); ++i) {
      nlohmann::json j = toJson(r.targets[i]);
      j["target"] = program.targets[i].name;
      j["line"] = program.targets[i].line;
      j["kind"] = program.targets[i].kind == ProgramTargetKind::kCartesian ? "cartesian" : "joint";
      targets.push_back(j);
    }
    report["targets"] = targets;
    writeJson(report, o.json);
  }
  fmt::print("compensated program: {}\n", o.output);
  return kExitOk;
}

int runCompensate(const CompensateOptions& o) {
  const KinematicModel nominal = loadModelForCli(o.nominal);
  const KinematicModel calibrated = loadModelForCli(o.calibrated);
  const CsvUnits units = csvUnitsFromOptions(o.angle_unit, o.length_unit);
  if (o.targets.empty() == o.program.empty()) {
    throw InputError("give the program with --program (or a CSV program with --targets), once");
  }
  const std::string program_path = o.targets.empty() ? o.program : o.targets;
  // --program takes a CSV program too; every other extension is a controller's language.
  const bool controller_program =
      !o.program.empty() &&
      (o.program.size() < 4 || (o.program.compare(o.program.size() - 4, 4, ".csv") != 0 &&
                                o.program.compare(o.program.size() - 4, 4, ".CSV") != 0));
  const std::vector<std::string> inputs = {o.nominal, o.calibrated, program_path};
  requireOutputFolders({o.output, o.json});
  refuseToOverwriteInputs(o.output, inputs);
  if (!o.json.empty()) {
    refuseToOverwriteInputs(o.json, inputs);
    if (o.json == o.output) throw InputError("--json and -o name the same file '" + o.json + "'");
  }

  CompensationOptions options;
  options.mode = o.position_only ? CompensationMode::kPositionOnly : CompensationMode::kAuto;
  options.max_revolute_change_rad = o.max_joint_change_deg * kDegToRad;
  options.max_prismatic_change_mm = o.max_prismatic_change_mm;
  options.ik.orientation_weight_mm_per_rad = o.orientation_weight;
  try {
    options.validate();
  } catch (const InputError& e) {
    throw InputError("--max-joint-change, --max-prismatic-change or --orientation-weight: " +
                     e.message());
  }

  if (controller_program && o.cartesian) {
    throw InputError(
        "--cartesian is for CSV programs; a program in a controller's language "
        "keeps each target's kind (Cartesian targets are written as poses)");
  }
  if (controller_program) {
    const Eigen::VectorXd seed =
        o.seed.empty() ? Eigen::VectorXd() : parseSeed(o.seed, nominal, units);
    return runControllerProgram(o, nominal, calibrated, options, seed);
  }
  if (!o.base_frames.empty() || !o.tool_frames.empty()) {
    throw InputError(
        "--base-frame and --tool-frame are for programs in a controller's language; "
        "a CSV program's targets are in the models' world frame");
  }
  std::vector<InputWarning> warnings;
  const RobotProgram program = readProgramCsv(program_path, nominal, units, &warnings);
  for (const InputWarning& w : warnings) fmt::print(stderr, "kincal: {}\n", w.format());
  Eigen::VectorXd seed;
  if (!o.seed.empty()) {
    if (!program.cartesian()) {
      warn("--seed is used for Cartesian targets only; " + program_path + " gives joint targets");
    }
    seed = parseSeed(o.seed, nominal, units);
  }
  CompensationResult r;
  if (program.cartesian()) {
    if (!program.has_joints && seed.size() == 0) {
      throw InputError(program_path, 0,
                       "the program gives TCP positions but no joint columns to start the nominal "
                       "inverse kinematics from; add the joint columns (a seed per target) or give "
                       "one seed for all with --seed");
    }
    r = compensateCartesianTargets(nominal, calibrated, cartesianTargets(program), seed, options);
  } else {
    r = compensateJointTargets(nominal, calibrated, jointTargets(program), options);
  }

  fmt::print("compensate {} ({} {} targets) for {}, calibrated model {}: {}\n", program_path,
             program.size(), program.cartesian() ? "Cartesian" : "joint", nominal.name,
             calibrated.name,
             r.full_pose ? "full pose (position and tool orientation)" : "position only");
  fmt::print(
      "error without compensation (calibrated model at the nominal joints): mean {:.4f} mm, "
      "max {:.4f} mm\n",
      r.mean_uncompensated_position_error_mm, r.max_uncompensated_position_error_mm);
  if (!r.ok()) {
    for (int i : r.failed) {
      const ProgramTarget& p = program.targets[static_cast<size_t>(i)];
      const CompensatedTarget& t = r.targets[static_cast<size_t>(i)];
      fmt::print(stderr, "kincal: {}:{}: target '{}': {}: {}\n", program_path, p.source_line,
                 p.label, statusName(t.status), t.message);
    }
    std::string names;
    for (size_t k = 0; k < r.failed.size() && k < 10; ++k) {
      names += (k > 0 ? ", " : "") +
               fmt::format("'{}'", program.targets[static_cast<size_t>(r.failed[k])].label);
    }
    if (r.failed.size() > 10) names += fmt::format(" and {} more", r.failed.size() - 10);
    fmt::print(stderr,
               "kincal: error: {} of {} targets could not be compensated ({}); nothing written\n",
               r.failed.size(), r.targets.size(), names);
    return kExitNumerical;
  }
  fmt::print(
      "after compensation (calibrated model at the commanded joints): max position "
      "residual {:.3g} mm, max orientation residual {:.3g} deg\n",
      r.max_position_residual_mm, r.max_orientation_residual_rad * kRadToDeg);
  fmt::print("largest joint change: {}\n", largestChange(nominal, program, r));

  if (o.cartesian) {
    writeCommandedPosesCsv(program, r, o.output);
  } else {
    writeCommandedProgramCsv(program, r, nominal, o.output, units);
  }
  if (!o.json.empty()) {
    nlohmann::json report = compensationJson(nominal, calibrated, r, program.cartesian());
    report["program"] = program_path;
    report["output"] = o.output;
    nlohmann::json targets = nlohmann::json::array();
    for (size_t i = 0; i < r.targets.size(); ++i) {
      targets.push_back(targetJson(program.targets[i], r.targets[i]));
    }
    report["targets"] = targets;
    writeJson(report, o.json);
  }
  fmt::print("{}: {}\n", o.cartesian ? "commanded poses" : "commanded joints", o.output);
  return kExitOk;
}

}  // namespace

CommandRunner addCompensateCommand(CLI::App& app) {
  auto o = std::make_shared<CompensateOptions>();
  CLI::App* sub = app.add_subcommand(
      "compensate",
      "Targets to command so that the calibrated robot reaches what a program meant "
      "(docs/deployment.md)");
  sub->add_option("--nominal", o->nominal,
                  "Built-in model name or model file the program was written for")
      ->required();
  sub->add_option("--calibrated", o->calibrated, "Calibrated model file (from kincal calibrate)")
      ->required();
  sub->add_option("--targets", o->targets,
                  "Program CSV: joint targets (j1_deg, ...) or TCP targets (x_mm, y_mm, z_mm "
                  "[, an orientation as in measurement files: roll/pitch/yaw, qw..qz, r11..r33, "
                  "rx..rz] [, joint seeds]); a measurement or plan file is one");
  sub->add_option("--program", o->program,
                  "Program to compensate in its own language, by extension: .script (URScript), "
                  ".src/.dat (KUKA KRL), .mod/.modx/.prg (ABB RAPID), .ls (FANUC) or .csv");
  sub->add_option("--base-frame", o->base_frames,
                  "A program's base frame (work object, user frame UF<n>, BASE_DATA[n]) in the "
                  "models' world frame: NAME=x,y,z,a,b,c (mm, deg, R = Rz(a) Ry(b) Rx(c)), or "
                  "NAME=world; repeatable");
  sub->add_option("--tool-frame", o->tool_frames,
                  "A program's tool (tooldata name, UT<n>, TOOL_DATA[n]) relative to the models' "
                  "TCP: NAME=x,y,z,a,b,c (mm, deg), or NAME=tcp when it is the (calibrated) TCP; "
                  "repeatable");
  sub->add_option("-o,--output", o->output,
                  "Commanded joints CSV to write, or the compensated program in its language")
      ->required();
  sub->add_option("--json", o->json, "Write every target's result as JSON");
  sub->add_flag("--position-only", o->position_only,
                "Compensate the TCP position only (default: the full pose for 6 or more axes)");
  sub->add_flag("--cartesian", o->cartesian,
                "CSV programs: write the compensated targets as TCP poses (FK of the nominal "
                "model at the compensated joints, in the program's orientation convention) "
                "instead of joint values");
  sub->add_option("--seed", o->seed,
                  "Start of the nominal inverse kinematics of TCP targets without joint columns "
                  "(a controller program: of its first Cartesian target without a joint target "
                  "before it): one value per joint, comma-separated, deg and mm (or --angle-unit, "
                  "--length-unit)");
  sub->add_option("--max-joint-change", o->max_joint_change_deg,
                  "A target whose compensation moves a revolute joint by more than this (deg) "
                  "fails")
      ->capture_default_str();
  sub->add_option("--max-prismatic-change", o->max_prismatic_change_mm,
                  "Same for prismatic joints (mm)")
      ->capture_default_str();
  sub->add_option("--orientation-weight", o->orientation_weight,
                  "How many mm of position error one rad of orientation error counts as")
      ->capture_default_str();
  sub->add_option("--angle-unit", o->angle_unit, "Unit of angle columns without one: deg or rad");
  sub->add_option("--length-unit", o->length_unit,
                  "Unit of length columns without one: mm, m, cm or in");
  return [o] { return runCompensate(*o); };
}

}  // namespace kincal::cli
