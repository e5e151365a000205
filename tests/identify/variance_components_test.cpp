// Weights from the residuals: simulated 6-D data whose file states no sigma (the defaults, 1 mm
// and 1 mrad, are wrong for the instrument) reach the accuracy of a fit with the true sigmas,
// and their held-out position error is not worse than that of the same poses' positions alone.
#include "kincal/identify/variance_components.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

constexpr double kPositionSigma_mm = 0.03;     // a laser tracker
constexpr double kOrientationSigma_rad = 5e-4;  // a 6-D probe's orientation, 0.03 deg

struct Cell {
  KinematicModel model;  // nominal, frames registered
  Eigen::VectorXd truth;
  KinematicModel truth_model;
  MeasurementSet data;   // 6-D, default sigmas, not stated
  MeasurementSet validation;
};

Cell cell(std::uint64_t seed) {
  Cell c;
  Random rng(seed);
  const KinematicModel nominal = builtinModel("ur5");
  c.truth_model = withToolOffset(nominal, Eigen::Vector3d(20, 30, 90));
  c.truth = drawParameterErrors(nominal, {0.5, 0.001}, rng);
  SimulatedInstrument probe;
  probe.position_noise = NoiseModel::gaussian(kPositionSigma_mm);
  probe.measure_orientation = true;
  probe.orientation_noise_rad = kOrientationSigma_rad;
  c.data = simulateInstrument(c.truth_model, c.truth, randomConfigurations(nominal, 30, rng),
                              probe, rng);
  c.validation = simulateMeasurements(c.truth_model, c.truth,
                                      randomConfigurations(nominal, 200, rng), NoiseModel::none(),
                                      rng);
  FrameEstimate frames;
  FrameRegistrationOptions options;
  options.orientation_frame = OrientationFrameMode::kNone;
  c.model = withRegisteredFrames(nominal, c.data, options, &frames);
  return c;
}

MeasurementSet positionsOnly(MeasurementSet data) {
  for (Measurement& m : data.measurements) m.has_orientation = false;
  return data;
}

MeasurementSet withSigmas(MeasurementSet data, double position_mm, double orientation_rad) {
  for (Measurement& m : data.measurements) {
    m.sigma_position_mm.setConstant(position_mm);
    m.sigma_orientation_rad.setConstant(orientation_rad);
    m.sigma_position_stated = m.sigma_orientation_stated = true;
  }
  return data;
}

// Held-out position RMS (mm) of the model fitted to `data`, and the fit's identified set.
double heldOut(const Cell& c, const MeasurementSet& data, CalibrationRun* run_out = nullptr) {
  const CalibrationRun run =
      runCalibration(c.model, data, defaultFreeParameters(c.model), CalibrationRunOptions());
  EXPECT_TRUE(run.result.usable()) << run.result.message;
  if (run_out != nullptr) *run_out = run;
  return positionErrors(c.model, run.result.error, c.validation).rms_mm;
}

TEST(VarianceComponents, EstimatedSigmasMatchTheInstrumentAndItsAccuracy) {
  double sum_true = 0.0, sum_estimated = 0.0, sum_default = 0.0, sum_positions = 0.0;
  int seeds = 0, six_d_better = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed, ++seeds) {
    const Cell c = cell(seed);
    CalibrationRun first;
    const double with_default = heldOut(c, c.data, &first);
    const VarianceComponentResult weights = estimateVarianceComponents(
        c.model, c.data, first.analysis.identifiable, SolverOptions(), {}, first.result.error);
    ASSERT_TRUE(weights.converged) << weights.message;
    ASSERT_EQ(weights.components.size(), 2u);
    const VarianceComponent& p = weights.components[0];
    const VarianceComponent& o = weights.components[1];
    EXPECT_FALSE(p.orientation);
    EXPECT_TRUE(o.orientation);
    EXPECT_TRUE(p.estimated && o.estimated);
    EXPECT_EQ(p.rows, 90);
    // Within 3 standard errors of the truth, and the standard error is about sigma / sqrt(2 r).
    EXPECT_NEAR(p.sigma, kPositionSigma_mm, 3.0 * p.standard_error) << seed;
    EXPECT_NEAR(o.sigma, kOrientationSigma_rad, 3.0 * o.standard_error) << seed;
    EXPECT_NEAR(p.standard_error, p.sigma / std::sqrt(2.0 * p.redundancy), 1e-12);
    EXPECT_LT(p.redundancy, p.rows);
    EXPECT_GT(p.redundancy + o.redundancy,
              p.rows + o.rows - static_cast<double>(first.analysis.identifiable.size()) - 1e-6);

    const double with_estimated = heldOut(c, weights.data);
    const double with_true =
        heldOut(c, withSigmas(c.data, kPositionSigma_mm, kOrientationSigma_rad));
    const double positions = heldOut(c, positionsOnly(c.data));
    sum_true += with_true;
    sum_estimated += with_estimated;
    sum_default += with_default;
    sum_positions += positions;
    // Per seed, the estimated weights do about as well as the true ones; and the 6-D fit beats
    // the positions alone unless the fit with the true sigmas does not either (noise).
    EXPECT_LE(with_estimated, 1.10 * with_true) << "seed " << seed;
    if (with_true <= positions) {
      EXPECT_LE(with_estimated, 1.02 * positions) << "seed " << seed;
    }
    if (with_estimated <= positions) ++six_d_better;
  }
  // Measured (seeds 1-20), held-out position rms: true sigma 0.02945 mm, estimated 0.02952 mm
  // (+0.2 %), default sigma 0.10200 mm, positions alone 0.03229 mm; the 6-D fit with estimated
  // weights beats positions alone at 18 of 20 seeds, and at the two others (1, 15) so does not
  // the fit with the true sigmas.
  std::printf("held-out position rms (mm), mean of %d seeds: true sigma %.5f, estimated %.5f, "
              "default %.5f, positions alone %.5f; 6-D better than positions at %d seeds\n",
              seeds, sum_true / seeds, sum_estimated / seeds, sum_default / seeds,
              sum_positions / seeds, six_d_better);
  EXPECT_GE(six_d_better, seeds * 8 / 10);
  EXPECT_LE(sum_estimated, 1.05 * sum_true);
  EXPECT_LE(sum_estimated, sum_positions);
  EXPECT_LT(sum_estimated, sum_default);  // the defaults did cost accuracy
}

TEST(VarianceComponents, StatedSigmasAreKeptAndInstrumentsSeparated) {
  Cell c = cell(9);
  // Half the poses by a "tracker" of 0.03 mm, half by a "camera" whose stated sigma is kept.
  for (size_t i = 0; i < c.data.measurements.size(); ++i) {
    Measurement& m = c.data.measurements[i];
    m.has_orientation = false;
    m.instrument = i % 2 == 0 ? "tracker" : "camera";
    if (i % 2 == 1) {
      m.p_world_tcp_mm += Eigen::Vector3d(0.2, -0.1, 0.15);  // a worse instrument's reading
      m.sigma_position_mm.setConstant(0.25);
      m.sigma_position_stated = true;
    }
  }
  const CalibrationRun run =
      runCalibration(c.model, c.data, defaultFreeParameters(c.model), CalibrationRunOptions());
  ASSERT_TRUE(run.result.usable());
  const VarianceComponentResult w = estimateVarianceComponents(
      c.model, c.data, run.analysis.identifiable, SolverOptions(), {}, run.result.error);
  ASSERT_EQ(w.components.size(), 2u);
  EXPECT_EQ(w.components[0].instrument, "tracker");
  EXPECT_TRUE(w.components[0].estimated);
  EXPECT_EQ(w.components[1].instrument, "camera");
  EXPECT_FALSE(w.components[1].estimated);
  EXPECT_DOUBLE_EQ(w.components[1].sigma, 0.25);
  for (size_t i = 1; i < w.data.measurements.size(); i += 2) {
    EXPECT_DOUBLE_EQ(w.data.measurements[i].sigma_position_mm.x(), 0.25);
  }
  EXPECT_EQ(w.components[0].name(), "position (tracker)");
  VarianceComponentOptions bad;
  bad.tolerance = 0.0;
  EXPECT_THROW(bad.validate(), InputError);
}

}  // namespace
}  // namespace kincal
