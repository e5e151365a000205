// kincal simulate: measurements of a simulated robot with known errors (the paper's Sec. 5).
#include <fmt/core.h>

#include <algorithm>
#include <memory>

#include "cli_support.hpp"
#include "commands.hpp"
#include "kincal/io/setting_text.hpp"
#include "constraint_simulate.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/json_report.hpp"
#include "kincal/io/measurement_csv.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/model/orientation.hpp"
#include "kincal/model/units.hpp"

namespace kincal::cli {
namespace {

struct SimulateOptions {
  std::string model;
  int poses = 30;
  std::uint64_t seed = 1;
  std::string output;
  std::string true_model;
  std::string noise = "uniform:0:1";
  double length_error_mm = 1.0;
  double angle_error_rad = 0.0005;
  std::string json;
  double orientation_noise_deg = -1.0;  ///< < 0: positions only
  double outliers = 0.0;
  std::vector<double> world;  ///< x, y, z (mm), rx, ry, rz (deg): the instrument's frame
  double joint_deflection_mrad = 0.0;  ///< gravity deflection at the largest torque
  double joint_harmonics_mrad = 0.0;   ///< harmonics of orders 1 and 2, up to this
  std::string gravity;                 ///< x,y,z in the base frame; empty: upright
};

std::string defaultTrueModelPath(const std::string& output) {
  const size_t dot = output.rfind('.');
  const size_t slash = output.rfind('/');
  const bool has_extension =
      dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_extension ? output.substr(0, dot) : output) + ".true.yaml";
}

int runSimulate(const SimulateOptions& o) {
  if (o.poses < 1)
    throw InputError("--poses must be at least 1 (got " + std::to_string(o.poses) + ")");
  if (o.length_error_mm < 0 || o.angle_error_rad < 0) {
    throw InputError("--length-error-mm and --angle-error-rad must not be negative");
  }
  if (!(o.joint_deflection_mrad >= 0.0 && o.joint_harmonics_mrad >= 0.0)) {
    throw InputError("--joint-deflection-mrad and --joint-harmonics-mrad must not be negative");
  }
  if (!(o.outliers >= 0.0 && o.outliers <= 1.0)) {
    throw InputError("--outliers must be a fraction in [0, 1] (got " + std::to_string(o.outliers) +
                     ")");
  }
  if (!o.world.empty() && o.world.size() != 6) {
    throw InputError("--world takes 6 values, x,y,z in mm and rx,ry,rz in deg (got " +
                     std::to_string(o.world.size()) + ")");
  }
  KinematicModel model = loadModelForCli(o.model);
  if (!o.world.empty()) {
    // The instrument stands elsewhere: the robot's base as seen from it.
    Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
    T_world_base.translation() = Eigen::Vector3d(o.world[0], o.world[1], o.world[2]);
    T_world_base.linear() = rotationFromRollPitchYaw(o.world[3] * kDegToRad, o.world[4] * kDegToRad,
                                                     o.world[5] * kDegToRad);
    model = withWorldFrame(model, T_world_base);
  }
  const NoiseModel noise = NoiseModel::parse(o.noise);
  const std::string true_model_path =
      o.true_model.empty() ? defaultTrueModelPath(o.output) : o.true_model;
  requireOutputFolders({o.output, true_model_path, o.json});
  refuseToOverwriteInputs(o.output, {o.model});
  refuseToOverwriteInputs(true_model_path, {o.model});

  Random rng(o.seed);
  Eigen::VectorXd true_error =
      drawParameterErrors(model, {o.length_error_mm, o.angle_error_rad}, rng);
  SimulatedJointErrors joint_errors;
  joint_errors.deflection_rad = o.joint_deflection_mrad * 1e-3;
  joint_errors.harmonic_rad = o.joint_harmonics_mrad * 1e-3;
  if (!o.gravity.empty()) joint_errors.gravity_base_m_s2 = gravitySetting(o.gravity, "--gravity");
  model = withSimulatedJointErrors(model, joint_errors, rng, &true_error);
  const auto qs = randomConfigurations(model, o.poses, rng);
  SimulatedInstrument instrument;
  instrument.position_noise = noise;
  instrument.measure_orientation = o.orientation_noise_deg >= 0.0;
  instrument.orientation_noise_rad = std::max(0.0, o.orientation_noise_deg) * kDegToRad;
  instrument.outlier_fraction = o.outliers;
  std::vector<int> outliers;
  MeasurementSet data = simulateInstrument(model, true_error, qs, instrument, rng, &outliers);

  KinematicModel true_robot = withCorrections(model, true_error);
  true_robot.name = model.name + "-true";
  true_robot.description =
      fmt::format("simulated true robot: {} with random errors (seed {})", model.name, o.seed);
  writeMeasurementCsv(data, model, o.output);
  writeModelYaml(true_robot, true_model_path);
  if (!o.json.empty()) {
    nlohmann::json report;
    report["command"] = "simulate";
    report["model"] = model.name;
    report["seed"] = o.seed;
    report["poses"] = o.poses;
    report["noise"] = noise.describe();
    report["measurements"] = o.output;
    report["true_model"] = true_model_path;
    nlohmann::json errors = nlohmann::json::array();
    for (int k = 0; k < parameterCount(model); ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      errors.push_back({{"name", t.parameter_name},
                        {"unit", parameterUnit(t.motion)},
                        {"true_error", true_error[k]}});
    }
    report["true_errors"] = errors;
    nlohmann::json lines = nlohmann::json::array();
    for (int i : outliers) lines.push_back(i);
    report["outlier_rows"] = lines;
    writeJson(report, o.json);
  }
  fmt::print("simulated {} poses of {} (noise: {}{}, seed {}){}\n", o.poses, model.name,
             noise.describe(),
             instrument.measure_orientation
                 ? fmt::format(", orientation noise {} deg", o.orientation_noise_deg)
                 : "",
             o.seed, outliers.empty() ? "" : fmt::format("; {} gross outliers", outliers.size()));
  fmt::print("measurements: {}\ntrue model:   {}\n", o.output, true_model_path);
  return kExitOk;
}

}  // namespace

CommandRunner addSimulateCommand(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Simulate measurements of a robot with random parameter errors");
  sub->add_option("--model", o->model, kModelOptionHelp)->required();
  sub->add_option("--poses", o->poses, "Number of random joint configurations")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  CLI::Option* output = sub->add_option("-o,--output", o->output, "Measurement CSV to write");
  sub->add_option("--true-model", o->true_model,
                  "Where to write the true (simulated) robot model [default: OUTPUT.true.yaml]");
  sub->add_option("--noise", o->noise,
                  "Measurement noise per coordinate, mm: none, uniform:LO:HI or gaussian:SIGMA")
      ->capture_default_str();
  sub->add_option("--length-error-mm", o->length_error_mm,
                  "True length errors are uniform in +-this (mm)")
      ->capture_default_str();
  sub->add_option("--angle-error-rad", o->angle_error_rad,
                  "True angle errors are uniform in +-this (rad)")
      ->capture_default_str();
  sub->add_option("--joint-deflection-mrad", o->joint_deflection_mrad,
                  "The true robot's joints give way under gravity: by up to this at the largest "
                  "torque of random link masses (mrad; 0: rigid)")
      ->capture_default_str();
  sub->add_option("--joint-harmonics-mrad", o->joint_harmonics_mrad,
                  "The true robot's joints carry harmonics of orders 1 and 2 of their angle, "
                  "coefficients up to this (mrad; 0: none)")
      ->capture_default_str();
  sub->add_option("--gravity", o->gravity,
                  "With --joint-deflection-mrad: direction of gravity in the base frame, x,y,z "
                  "(default 0,0,-1)");
  sub->add_option("--json", o->json, "Also write the true errors (and outlier rows) as JSON");
  sub->add_option("--orientation-noise-deg", o->orientation_noise_deg,
                  "Measure orientations too (6-D), with this Gaussian noise per axis (deg)");
  sub->add_option("--outliers", o->outliers,
                  "Fraction of measurements given a gross error of 10 to 50 mm")
      ->capture_default_str();
  sub->add_option("--world", o->world,
                  "The instrument's frame: the robot base at x,y,z (mm), rx,ry,rz (deg, "
                  "R = Rz Ry Rx) in it")
      ->delimiter(',');
  // Constraint recordings (ball in socket, planes) instead: constraint_simulate.cpp.
  auto constraints = std::make_shared<ConstraintSimulateCliOptions>();
  addConstraintSimulateOptions(sub, constraints.get(), output);
  sub->callback([o, constraints] {
    if (o->output.empty() && !constraintSimulationRequested(*constraints)) {
      throw CLI::RequiredError("--output");  // or --sockets, --groups (see --help)
    }
  });
  return [o, constraints] {
    if (!constraintSimulationRequested(*constraints)) return runSimulate(*o);
    return runConstraintSimulation(*constraints, {o->model, o->true_model, o->json, o->seed,
                                                  o->length_error_mm, o->angle_error_rad});
  };
}

}  // namespace kincal::cli
