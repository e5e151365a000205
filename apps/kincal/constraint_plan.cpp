// kincal plan --sockets: choose null-space and re-orientation moves for each socket.
#include "constraint_plan.hpp"

#include <fmt/core.h>

#include "cli_support.hpp"
#include "kincal/campaign/socket_planning.hpp"
#include "kincal/identify/constraint_identifiability.hpp"
#include "kincal/io/socket_data.hpp"

namespace kincal::cli {

void addSocketPlanOptions(CLI::App* command, SocketPlanCliOptions* o) {
  command->add_option("--sockets", o->sockets,
                      "Plan ball-in-socket recordings instead: write the chosen configurations "
                      "as DIR/<position>/hole_<k>.csv (rad)");
  command->add_option("--socket-positions", o->positions, "Tool positions (plate placements)")
      ->capture_default_str();
  command->add_option("--sockets-per-position", o->sockets_per_position, "Sockets on each plate")
      ->capture_default_str();
  command->add_option("--socket-configurations", o->configurations,
                      "Configurations to choose per socket")->capture_default_str();
  command->add_option("--socket-candidates", o->candidates, "Candidate pool per socket")
      ->capture_default_str();
  command->add_option("--socket-distance-mm", o->socket_distance_mm,
                      "Distance between consecutive sockets (mm)")->capture_default_str();
  command->add_option("--reorientation-deg", o->reorientation_deg,
                      "Spread of each joint about a socket's reference configuration (deg)")
      ->capture_default_str();
}

int runSocketPlan(const SocketPlanCliOptions& o, const std::string& model_name, std::uint64_t seed) {
  const KinematicModel model = loadModelForCli(model_name);
  SocketSimulationOptions pool;
  pool.positions = o.positions;
  pool.sockets_per_position = o.sockets_per_position;
  pool.configurations_per_socket = o.candidates;
  pool.socket_distance_mm = o.socket_distance_mm;
  pool.reorientation_rad = o.reorientation_deg * 3.14159265358979323846 / 180.0;
  pool.validate();
  Random rng(seed);
  // The parameters to plan for: those a large pool identifies.
  Random pool_rng(seed);
  const ConstraintSet all = simulateConstraintData(model, Eigen::VectorXd(), pool, pool_rng);
  IdentifiabilityOptions io;
  io.scaling = ColumnScaling::kUnitNorm;
  const ConstraintIdentifiability a =
      analyzeConstraintIdentifiability(model, all, defaultFreeParameters(model), io);
  const SocketPlan plan = planSocketConfigurations(model, pool, o.configurations,
                                                   a.analysis.identifiable, rng);
  writeSocketFolder(plan.selected, model, o.sockets);
  fmt::print("planned {} configurations in each of {} sockets for {} identifiable parameters of "
             "{} (seed {})\n",
             o.configurations, plan.selected.groups.size(), plan.parameters.size(), model.name,
             seed);
  fmt::print("D-criterion log det: {:.2f} chosen, {:.2f} for {} random candidates per socket\n",
             plan.log_det_selected, plan.log_det_random, o.configurations);
  fmt::print("recordings to make: {}\n", o.sockets);
  return kExitOk;
}

}  // namespace kincal::cli
