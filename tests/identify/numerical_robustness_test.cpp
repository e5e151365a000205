// Numerical robustness over many simulated robots (irb140, 100 seeds each): convergence from
// the nominal model when the true errors are ten to twenty times the paper's, and a robust loss
// that keeps gross outliers from pulling the fit.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "kincal/io/builtin_models.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/measure/robust_loss.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/measure/suspicious_measurements.hpp"

namespace kincal {
namespace {

constexpr int kSeeds = 100;

TEST(NumericalRobustness, ConvergesFromNominalWithErrorsOfTenMillimetresAndTenMilliradians) {
  const KinematicModel model = builtinModel("irb140");
  CalibrationRunOptions options;
  options.analysis.condition_threshold = 1e8;  // noise-free data: keep all but redundancies
  int converged = 0;
  double worst_mm = 0.0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    Random rng(static_cast<std::uint64_t>(seed));
    const Eigen::VectorXd true_error = drawParameterErrors(model, {10.0, 0.01}, rng);
    const MeasurementSet data = simulateMeasurements(
        model, true_error, randomConfigurations(model, 30, rng), NoiseModel::none(), rng);
    const MeasurementSet validation = simulateMeasurements(
        model, true_error, randomConfigurations(model, 100, rng), NoiseModel::none(), rng);
    const CalibrationRun run = runCalibration(model, data, defaultFreeParameters(model), options);
    if (run.result.status != SolverStatus::kConverged) {
      ADD_FAILURE() << "seed " << seed << ": " << run.result.message;
      continue;
    }
    const double max_mm = positionErrors(model, run.result.error, validation).max_mm;
    worst_mm = std::max(worst_mm, max_mm);
    EXPECT_LT(max_mm, 1e-6) << "seed " << seed;
    ++converged;
  }
  EXPECT_EQ(converged, kSeeds);
  RecordProperty("worst_validation_error_mm", std::to_string(worst_mm));
}

TEST(NumericalRobustness, FivePercentGrossOutliersAreResistedAndFlagged) {
  // 60 poses, tracker noise 0.05 mm; 3 of them (5 %) get a gross error of 10 to 50 mm. The
  // robust fit's validation error stays within 1.5 times that of the same data without the
  // outliers, and exactly the outliers are reported as suspicious.
  const KinematicModel model = builtinModel("irb140");
  CalibrationRunOptions robust;
  robust.solver.loss = parseRobustLoss("cauchy");
  int within = 0, flagged_exactly = 0;
  double worst_ratio = 0.0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    Random rng(static_cast<std::uint64_t>(1000 + seed));
    const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
    SimulatedInstrument tracker;
    tracker.position_noise = NoiseModel::gaussian(0.05);
    tracker.sigma_position_mm = Eigen::Vector3d::Constant(0.05);
    const MeasurementSet clean =
        simulateInstrument(model, true_error, randomConfigurations(model, 60, rng), tracker, rng);
    MeasurementSet dirty = clean;
    std::set<int> outliers;
    while (outliers.size() < 3) outliers.insert(static_cast<int>(rng.uniform(0, 60)));
    for (int i : outliers) {
      Eigen::Vector3d direction(rng.gaussian(), rng.gaussian(), rng.gaussian());
      dirty.measurements[static_cast<size_t>(i)].p_world_tcp_mm +=
          rng.uniform(10.0, 50.0) * direction.normalized();
    }
    const MeasurementSet validation = simulateMeasurements(
        model, true_error, randomConfigurations(model, 100, rng), NoiseModel::none(), rng);
    const CalibrationRun c = runCalibration(model, clean, defaultFreeParameters(model), {});
    const CalibrationRun r = runCalibration(model, dirty, defaultFreeParameters(model), robust);
    ASSERT_TRUE(c.result.usable() && r.result.usable()) << "seed " << seed;
    const double clean_rms = positionErrors(model, c.result.error, validation).rms_mm;
    const double robust_rms = positionErrors(model, r.result.error, validation).rms_mm;
    const double ratio = robust_rms / clean_rms;
    worst_ratio = std::max(worst_ratio, ratio);
    if (ratio <= 1.5) ++within;
    std::set<int> flagged;
    for (const SuspiciousMeasurement& s :
         findSuspiciousMeasurements(model, r.result.error, dirty)) {
      flagged.insert(s.index);
    }
    if (flagged == outliers) ++flagged_exactly;
    EXPECT_LE(ratio, 1.5) << "seed " << seed << ": clean " << clean_rms << " mm, robust "
                          << robust_rms << " mm";
    EXPECT_EQ(flagged, outliers) << "seed " << seed;
  }
  EXPECT_EQ(within, kSeeds);
  EXPECT_EQ(flagged_exactly, kSeeds);
  RecordProperty("worst_ratio", std::to_string(worst_ratio));
}

}  // namespace
}  // namespace kincal
