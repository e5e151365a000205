// kincal simulate --sockets: ball-in-socket (and plane-contact) recordings of a simulated robot.
#include "constraint_simulate.hpp"

#include <fmt/core.h>

#include "cli_support.hpp"
#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/constraint_files.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/io/socket_data.hpp"
#include "kincal/measure/constraint_metrics.hpp"

namespace kincal::cli {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

SocketSimulationOptions simulationOptions(const ConstraintSimulateCliOptions& o) {
  SocketSimulationOptions s;
  s.positions = o.positions;
  s.sockets_per_position = o.sockets_per_position;
  s.configurations_per_socket = o.configurations;
  s.plane_groups = o.planes;
  s.socket_distance_mm = o.socket_distance_mm;
  s.contact_noise_mm = o.contact_noise_mm;
  s.joint_noise_rad = o.joint_noise_deg * kRadPerDeg;
  s.backlash_rad = o.backlash_deg * kRadPerDeg;
  s.encoder_resolution_rad = o.encoder_resolution_deg * kRadPerDeg;
  s.reorientation_rad = o.reorientation_deg * kRadPerDeg;
  s.validate();
  return s;
}

}  // namespace

void addConstraintSimulateOptions(CLI::App* command, ConstraintSimulateCliOptions* o,
                                  CLI::Option* output) {
  CLI::Option* sockets = command->add_option(
      "--sockets", o->sockets,
      "Write ball-in-socket recordings instead: DIR/<position>/hole_<k>.csv (joint values, rad)");
  CLI::Option* groups = command->add_option(
      "--groups", o->groups, "Write constraint rows (sockets and planes) as a grouped CSV instead");
  command->add_option("--distances", o->distances, "With --groups: write the known distances here")
      ->needs(groups);
  output->excludes(sockets);
  output->excludes(groups);
  command->add_option("--socket-positions", o->positions, "Tool positions (plate placements)")
      ->capture_default_str();
  command->add_option("--sockets-per-position", o->sockets_per_position, "Sockets on each plate")
      ->capture_default_str();
  command->add_option("--socket-configurations", o->configurations, "Configurations per socket")
      ->capture_default_str();
  command->add_option("--planes", o->planes, "Plane-contact groups (with --groups)")
      ->capture_default_str();
  command->add_option("--socket-distance-mm", o->socket_distance_mm,
                      "Distance between consecutive sockets (mm; 0: none known)")
      ->capture_default_str();
  command->add_option("--contact-noise-mm", o->contact_noise_mm,
                      "Ball off the socket centre, Gaussian per axis (mm)")->capture_default_str();
  command->add_option("--joint-noise-deg", o->joint_noise_deg,
                      "Recorded joint values: Gaussian noise (deg)")->capture_default_str();
  command->add_option("--backlash-deg", o->backlash_deg,
                      "Recorded joint values: +- this backlash, random sign (deg)")
      ->capture_default_str();
  command->add_option("--encoder-resolution-deg", o->encoder_resolution_deg,
                      "Recorded joint values: quantised to this step (deg; 0: none)")
      ->capture_default_str();
  command->add_option("--reorientation-deg", o->reorientation_deg,
                      "Spread of each joint about a socket's reference configuration (deg)")
      ->capture_default_str();
}

bool constraintSimulationRequested(const ConstraintSimulateCliOptions& o) {
  return !o.sockets.empty() || !o.groups.empty();
}

int runConstraintSimulation(const ConstraintSimulateCliOptions& o, const SharedSimulateInputs& shared) {
  const KinematicModel model = loadModelForCli(shared.model);
  const SocketSimulationOptions options = simulationOptions(o);
  if (!o.sockets.empty() && o.planes > 0) {
    throw InputError("--planes: a socket folder holds fixed points only; write --groups instead");
  }
  const std::string base = o.sockets.empty() ? o.groups : o.sockets;
  const std::string true_model = shared.true_model.empty() ? base + ".true.yaml" : shared.true_model;
  requireOutputFolders({o.groups, o.distances, true_model, shared.json});
  Random rng(shared.seed);
  const Eigen::VectorXd truth =
      drawParameterErrors(model, {shared.length_error_mm, shared.angle_error_rad}, rng);
  const ConstraintSet set = simulateConstraintData(model, truth, options, rng);
  if (!o.sockets.empty()) writeSocketFolder(set, model, o.sockets);
  if (!o.groups.empty()) writeGroupCsv(set, model, o.groups);
  if (!o.distances.empty()) writeDistancesCsv(set, o.distances);
  writeModelYaml(withCorrections(model, truth), true_model);
  if (!shared.json.empty()) {
    nlohmann::json errors = nlohmann::json::array();
    for (int k = 0; k < parameterCount(model); ++k) {
      errors.push_back({{"name", model.chain[k].parameter_name}, {"true_error", truth[k]}});
    }
    writeJson({{"true_errors", errors},
               {"nominal", toJson(constraintConsistency(model, set, Eigen::VectorXd()))}},
              shared.json);
  }
  fmt::print("simulated {} groups, {} configurations, {} distances of {} (seed {})\n",
             set.groups.size(), configurationCount(set), set.distances.size(), model.name,
             shared.seed);
  fmt::print("recordings: {}\ntrue model: {}\n", base, true_model);
  return kExitOk;
}

}  // namespace kincal::cli
