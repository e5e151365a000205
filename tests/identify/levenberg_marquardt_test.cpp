// Levenberg-Marquardt recovers known parameter errors of simulated robots.
#include "kincal/identify/levenberg_marquardt.hpp"

#include <gtest/gtest.h>

#include "kincal/model/forward_kinematics.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/model/jacobian.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

using testing::randomDhModel;

struct Scenario {
  KinematicModel model;
  Eigen::VectorXd true_error;
  MeasurementSet fit;
  MeasurementSet validation;  // noise-free positions of the true robot
  std::vector<int> identifiable;
};

Scenario makeScenario(std::uint64_t seed, double error_scale, const NoiseModel& noise, int poses) {
  Random rng(seed);
  Scenario s;
  s.model = randomDhModel(rng, 6);
  s.true_error = drawParameterErrors(s.model, {1.0 * error_scale, 0.0005 * error_scale}, rng);
  s.fit = simulateMeasurements(s.model, s.true_error, randomConfigurations(s.model, poses, rng),
                               noise, rng);
  s.validation = simulateMeasurements(s.model, s.true_error,
                                      randomConfigurations(s.model, 100, rng), NoiseModel::none(),
                                      rng);
  const Eigen::MatrixXd J = identificationJacobian(s.model, configurations(s.fit), Rows::kPosition);
  s.identifiable =
      analyzeIdentifiability(s.model, J, defaultFreeParameters(s.model), {}).identifiable;
  return s;
}

TEST(LevenbergMarquardt, ZeroNoiseRecoversTheTrueRobot) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Scenario s = makeScenario(seed, 1.0, NoiseModel::none(), 30);
    const CalibrationResult r = calibrate(s.model, s.fit, s.identifiable, {});
    ASSERT_EQ(r.status, SolverStatus::kConverged) << r.message;
    EXPECT_LT(r.final.max_mm, 1e-7);
    EXPECT_LT(positionErrors(s.model, r.error, s.validation).max_mm, 1e-6) << "seed " << seed;
  }
}

TEST(LevenbergMarquardt, ConvergesFromNominalWithTenTimesThePapersErrors) {
  for (std::uint64_t seed = 10; seed < 15; ++seed) {
    const Scenario s = makeScenario(seed, 10.0, NoiseModel::none(), 30);
    const CalibrationResult r = calibrate(s.model, s.fit, s.identifiable, {});
    ASSERT_EQ(r.status, SolverStatus::kConverged) << r.message;
    EXPECT_GT(r.initial.mean_mm, 1.0);
    EXPECT_LT(positionErrors(s.model, r.error, s.validation).max_mm, 1e-6) << "seed " << seed;
  }
}

TEST(LevenbergMarquardt, NoiseLimitsAccuracyButCalibrationStillHelps) {
  const Scenario s = makeScenario(21, 1.0, NoiseModel::gaussian(0.05), 60);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(s.model));
  const CalibrationResult r = calibrate(s.model, s.fit, s.identifiable, {});
  ASSERT_TRUE(r.usable()) << r.message;
  const double before = positionErrors(s.model, zero, s.validation).mean_mm;
  const double after = positionErrors(s.model, r.error, s.validation).mean_mm;
  EXPECT_LT(after, 0.2 * before) << "before " << before << " after " << after;
  EXPECT_LT(after, 0.2);
}

TEST(LevenbergMarquardt, HistoryStartsAtTheStartAndEndsAtTheResult) {
  const Scenario s = makeScenario(2, 1.0, NoiseModel::uniform(0.0, 1.0), 30);
  const CalibrationResult r = calibrate(s.model, s.fit, s.identifiable, {});
  ASSERT_TRUE(r.usable());
  ASSERT_GE(r.history.size(), 2u);
  EXPECT_EQ(r.history.front().iteration, 0);
  EXPECT_DOUBLE_EQ(r.history.front().errors.mean_mm, r.initial.mean_mm);
  EXPECT_DOUBLE_EQ(r.history.back().errors.mean_mm, r.final.mean_mm);
  const ErrorStatistics direct = positionErrors(s.model, r.error, s.fit);
  EXPECT_NEAR(direct.mean_mm, r.final.mean_mm, 1e-9);
  // Accepted steps never raise the squared residual.
  double cost = r.history.front().cost;
  for (const IterationRecord& h : r.history) {
    if (!h.accepted) continue;
    EXPECT_LE(h.cost, cost + 1e-12);
    cost = h.cost;
  }
}

TEST(LevenbergMarquardt, TooFewEquationsIsAnInvalidProblemNotAResult) {
  const Scenario s = makeScenario(3, 1.0, NoiseModel::none(), 4);
  const CalibrationResult r = calibrate(s.model, s.fit, defaultFreeParameters(s.model), {});
  EXPECT_EQ(r.status, SolverStatus::kInvalidProblem);
  EXPECT_FALSE(r.usable());
  EXPECT_NE(r.message.find("fewer equations"), std::string::npos) << r.message;
}

TEST(LevenbergMarquardt, NonFiniteMeasurementIsRejected) {
  Scenario s = makeScenario(4, 1.0, NoiseModel::none(), 30);
  s.fit.measurements[3].p_world_tcp_mm.x() = std::nan("");
  const CalibrationResult r = calibrate(s.model, s.fit, s.identifiable, {});
  EXPECT_EQ(r.status, SolverStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("not finite"), std::string::npos) << r.message;
}

TEST(LevenbergMarquardt, IterationLimitIsReported) {
  const Scenario s = makeScenario(5, 10.0, NoiseModel::none(), 30);
  SolverOptions options;
  options.max_iterations = 1;
  const CalibrationResult r = calibrate(s.model, s.fit, s.identifiable, options);
  EXPECT_EQ(r.status, SolverStatus::kIterationLimit);
  EXPECT_NE(r.message.find("iteration limit"), std::string::npos);
}

TEST(LevenbergMarquardt, BadOptionsAreRejected) {
  SolverOptions options;
  options.lambda = 1.0;
  EXPECT_THROW(options.validate(), std::exception);
  options = {};
  options.mu0 = 0.0;
  EXPECT_THROW(options.validate(), std::exception);
}

}  // namespace
}  // namespace kincal
