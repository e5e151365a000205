// kincal calibrate --sockets: calibration from ball-in-socket recordings (no instrument).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "kincal/io/measurement_csv.hpp"
#include "kincal/io/urdf.hpp"

namespace kincal::cli {

/// The options of the constraint path of `kincal calibrate`.
struct ConstraintCliOptions {
  std::string sockets;            ///< folder of tool positions with hole_<k>.csv files
  std::string groups;             ///< grouped CSV (constraint_files.hpp), instead of sockets
  std::string distances;          ///< distances CSV for the groups
  std::string socket_distance;    ///< "50mm", "50" (mm) or "0.05m"; empty: none known
  double distance_sigma_mm = 0.1;
  double contact_sigma_mm = 0.05;
  std::string angle_unit = "rad";
  std::vector<std::string> train;  ///< tool positions to fit; the others are held out
  std::vector<std::string> test;   ///< with train: the held-out positions reported (empty: all others)
  double outlier_factor = 0.0;     ///< 0: none; > 1: one pass at this multiple of the median
  std::string figure;              ///< figure base path (PNG, SVG, CSV, .gp); empty: none
  /// Fit each joint's compliance under gravity with the geometry (needs a URDF model whose
  /// links carry <inertial> masses).
  bool joint_compliance = false;
};

/// What the constraint path shares with the tracker path of `kincal calibrate`.
struct SharedCalibrateInputs {
  std::string model, output, json, export_urdf;
  UrdfImportOptions urdf;
  double threshold = 100.0;
  int max_iterations = 200;
  std::vector<std::string> free, fixed;
  /// auto (by tool position when the training rows have several, else kfold:5), none,
  /// positions, or kfold[:K] (by configuration)
  std::string cross_validate = "auto";
  std::string data;  ///< tracker measurements fitted together with the constraint rows (or empty)
  CsvOptions csv;
  std::string select = "cv";  ///< --select: cv, prior or paper (constraint_pipeline.hpp)
  std::string report;         ///< the Markdown report's folder (empty: from the output)
  bool no_report = false;
  std::string command_line;   ///< as typed, for the report
  bool accept_poor_fit = false;  ///< write the model even when the fit does not explain the rows
  /// --joint-errors, --gravity, --harmonic-orders as typed.
  std::string joint_errors = "auto", gravity = "0,0,-1", harmonic_orders = "1,2";
};

/// Adds --sockets, --socket-distance, --distance-sigma-mm, --contact-sigma-mm, --train,
/// --outliers, --figure, --groups, --distances and --joint-compliance to `calibrate`.
void addConstraintOptions(CLI::App* command, ConstraintCliOptions* options);

/// True when the command line asks for the constraint path.
bool constraintPathRequested(const ConstraintCliOptions& options);

/// Runs the constraint calibration; returns the exit code.
int runConstraintCalibration(const ConstraintCliOptions& options,
                             const SharedCalibrateInputs& shared);

}  // namespace kincal::cli
