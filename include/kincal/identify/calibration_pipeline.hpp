// kincal: identifiability analysis and identification together, as a calibration is run.
//
// The identification Jacobian depends on where it is evaluated. At the nominal geometry a robot
// can be degenerate in ways the real one is not (a TCP exactly on the last axis makes the wrist
// offsets look redundant), so after a first solve the analysis is repeated at the estimate and,
// when it keeps a different set, the problem is solved again from there.
//
//   CalibrationRun run = runCalibration(model, data, defaultFreeParameters(model), {}, {});
//   if (run.result.usable()) KinematicModel calibrated = withCorrections(model, run.result.error);
#pragma once

#include <vector>

#include "kincal/identify/identifiability.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"

namespace kincal {

/// Settings of a calibration run.
struct CalibrationRunOptions {
  IdentifiabilityOptions analysis;
  SolverOptions solver;
  /// Repeat the analysis at the estimate and re-solve when the identifiable set changes.
  bool reanalyze_at_estimate = true;

  void validate() const;
};

/// Outcome: the analyses made (at nominal, then at the estimate) and the final result.
struct CalibrationRun {
  IdentifiabilityResult analysis;          ///< the analysis the final result used
  IdentifiabilityResult nominal_analysis;  ///< the first analysis, at the starting geometry
  CalibrationResult result;
  int stages = 1;                          ///< 2 when the estimate's analysis changed the set
};

/// Analyses `candidates` on the poses of `data`, identifies the identifiable ones, and, when
/// asked, repeats the analysis at the estimate. Starts from `initial_error` (zero when empty).
CalibrationRun runCalibration(const KinematicModel& model, const MeasurementSet& data,
                              const std::vector<int>& candidates,
                              const CalibrationRunOptions& options,
                              const Eigen::VectorXd& initial_error = Eigen::VectorXd());

}  // namespace kincal
