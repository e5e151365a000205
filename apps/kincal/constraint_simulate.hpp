// kincal simulate --sockets / --groups: constraint recordings of a robot with known errors.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace kincal::cli {

/// The options of the constraint path of `kincal simulate`.
struct ConstraintSimulateCliOptions {
  std::string sockets;    ///< socket folder to write (fixed points only)
  std::string groups;     ///< grouped CSV to write (sockets and planes)
  std::string distances;  ///< distances CSV to write with --groups
  int positions = 3;
  int sockets_per_position = 2;
  int configurations = 20;
  int planes = 0;
  double socket_distance_mm = 50.0;
  double contact_noise_mm = 0.0;
  double joint_noise_deg = 0.0;
  double backlash_deg = 0.0;
  double encoder_resolution_deg = 0.0;
  double reorientation_deg = 23.0;
};

/// What the constraint path shares with `kincal simulate`.
struct SharedSimulateInputs {
  std::string model, true_model, json;
  std::uint64_t seed = 1;
  double length_error_mm = 1.0;
  double angle_error_rad = 0.0005;
};

/// Adds --sockets, --groups, --distances and the socket options to `simulate`; makes `output`
/// exclude --sockets and --groups.
void addConstraintSimulateOptions(CLI::App* command, ConstraintSimulateCliOptions* options,
                                  CLI::Option* output);

/// True when the command line asks for constraint recordings.
bool constraintSimulationRequested(const ConstraintSimulateCliOptions& options);

/// Simulates and writes the recordings and the true model; returns the exit code.
int runConstraintSimulation(const ConstraintSimulateCliOptions& options,
                            const SharedSimulateInputs& shared);

}  // namespace kincal::cli
