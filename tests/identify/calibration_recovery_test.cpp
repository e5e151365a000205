// End to end on the built-in robots: simulate a robot with known errors, find what is
// identifiable, calibrate, and recover the true robot on poses never used for fitting.
#include <gtest/gtest.h>

#include <algorithm>

#include "kincal/io/builtin_models.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/campaign/simulation.hpp"

namespace kincal {
namespace {

struct Recovery {
  IdentifiabilityResult analysis;
  CalibrationResult calibration;
  ErrorStatistics validation_before, validation_after;
};

Recovery recover(const std::string& name, std::uint64_t seed, double error_scale,
                 const NoiseModel& noise, int poses, double threshold = 100.0) {
  const KinematicModel model = builtinModel(name);
  Random rng(seed);
  const Eigen::VectorXd true_error =
      drawParameterErrors(model, {1.0 * error_scale, 0.0005 * error_scale}, rng);
  const MeasurementSet fit = simulateMeasurements(
      model, true_error, randomConfigurations(model, poses, rng), noise, rng);
  const MeasurementSet validation = simulateMeasurements(
      model, true_error, randomConfigurations(model, 200, rng), NoiseModel::none(), rng);
  CalibrationRunOptions options;
  options.analysis.condition_threshold = threshold;
  const CalibrationRun run = runCalibration(model, fit, defaultFreeParameters(model), options);
  Recovery r;
  r.analysis = run.analysis;
  r.calibration = run.result;
  r.validation_before =
      positionErrors(model, Eigen::VectorXd::Zero(parameterCount(model)), validation);
  r.validation_after = positionErrors(model, r.calibration.error, validation);
  return r;
}

// With noise-free data there is no noise to amplify, so the threshold on k(J) only has to
// separate exact redundancies (k ~ 1e13 and above) from parameters that are merely
// ill-conditioned (k ~ 1e2 to 1e4 on a TCP near the last axis): 1e8 does.
constexpr double kNoiseFreeThreshold = 1e8;

class BuiltinRecovery : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinRecovery, ZeroNoiseRecoversTheTrueRobot) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Recovery r =
        recover(GetParam(), seed, 1.0, NoiseModel::none(), 30, kNoiseFreeThreshold);
    ASSERT_EQ(r.calibration.status, SolverStatus::kConverged) << r.calibration.message;
    EXPECT_TRUE(r.analysis.reached_threshold) << r.analysis.briefReport();
    EXPECT_GT(r.validation_before.max_mm, 0.5);
    EXPECT_LT(r.validation_after.max_mm, 1e-6)
        << GetParam() << " seed " << seed << "\n" << r.analysis.briefReport();
  }
}

TEST_P(BuiltinRecovery, ConvergesFromNominalWithTenTimesThePapersErrors) {
  for (std::uint64_t seed = 11; seed <= 13; ++seed) {
    const Recovery r =
        recover(GetParam(), seed, 10.0, NoiseModel::none(), 30, kNoiseFreeThreshold);
    ASSERT_EQ(r.calibration.status, SolverStatus::kConverged) << r.calibration.message;
    EXPECT_GT(r.validation_before.mean_mm, 5.0);
    EXPECT_LT(r.validation_after.max_mm, 1e-6) << GetParam() << " seed " << seed;
  }
}

TEST_P(BuiltinRecovery, PapersThresholdTradesASmallBiasForNoiseRobustness) {
  // With k(J) <= 100, parameters that are only ill-conditioned are removed too; on noise-free
  // data what they did is left as a small model error, never as a large one.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Recovery r = recover(GetParam(), seed, 1.0, NoiseModel::none(), 30);
    ASSERT_EQ(r.calibration.status, SolverStatus::kConverged) << r.calibration.message;
    EXPECT_LE(r.analysis.condition_final, 100.0);
    EXPECT_LT(r.validation_after.max_mm, 0.05) << GetParam() << " seed " << seed;
    EXPECT_LT(r.validation_after.max_mm, 0.02 * r.validation_before.max_mm);
  }
}

TEST_P(BuiltinRecovery, PaperNoiseIsAbsorbedIntoTheBaseAndStaysOutOfTheRobot) {
  // Uniform [0, 1] mm noise has a mean of 0.5 mm per axis: the fit stays at the noise level
  // against the measurements while the robot itself is recovered much better than that.
  const Recovery r = recover(GetParam(), 5, 1.0, NoiseModel::uniform(0.0, 1.0), 60);
  ASSERT_TRUE(r.calibration.usable()) << r.calibration.message;
  EXPECT_GT(r.calibration.final.mean_mm, 0.25);
  EXPECT_LT(r.calibration.final.mean_mm, 0.6);
  EXPECT_LT(r.validation_after.mean_mm, 0.5 * r.validation_before.mean_mm);
}

INSTANTIATE_TEST_SUITE_P(Models, BuiltinRecovery,
                         ::testing::Values("irb140-paper", "irb140", "iiwa14"),
                         [](const auto& test_param) {
                           std::string name = test_param.param;
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

TEST(PaperModel, HasThirtyParametersAndKnownRedundancies) {
  const KinematicModel model = builtinModel("irb140-paper");
  ASSERT_EQ(parameterCount(model), 30);
  const Recovery r = recover("irb140-paper", 1, 1.0, NoiseModel::none(), 30);
  // base.rz and j1.theta turn about the same axis one after the other, and base.z and j1.d
  // both shift along it: one of each pair must go.
  auto removedOneOf = [&](const std::string& a, const std::string& b) {
    const int ia = findParameter(model, a);
    const int ib = findParameter(model, b);
    const auto& kept = r.analysis.identifiable;
    const bool has_a = std::find(kept.begin(), kept.end(), ia) != kept.end();
    const bool has_b = std::find(kept.begin(), kept.end(), ib) != kept.end();
    return has_a != has_b;
  };
  EXPECT_TRUE(removedOneOf("base.rz", "j1.theta")) << r.analysis.briefReport();
  EXPECT_TRUE(removedOneOf("base.z", "j1.d")) << r.analysis.briefReport();
  EXPECT_LT(r.analysis.identifiable.size(), 30u);
  EXPECT_LE(r.analysis.condition_final, 100.0);
}

}  // namespace
}  // namespace kincal
