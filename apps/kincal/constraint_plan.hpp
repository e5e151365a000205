// kincal plan --sockets: the configurations to record in each socket, by the D-criterion.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace kincal::cli {

/// The options of the socket path of `kincal plan`.
struct SocketPlanCliOptions {
  std::string sockets;  ///< socket folder of the chosen configurations to write
  int positions = 2;
  int sockets_per_position = 2;
  int configurations = 20;  ///< chosen per socket
  int candidates = 100;     ///< pool per socket
  double socket_distance_mm = 50.0;
  double reorientation_deg = 23.0;
};

/// Adds --sockets and the socket options to `plan`.
void addSocketPlanOptions(CLI::App* command, SocketPlanCliOptions* options);

/// Plans and writes the socket folder; returns the exit code.
int runSocketPlan(const SocketPlanCliOptions& options, const std::string& model,
                  std::uint64_t seed);

}  // namespace kincal::cli
