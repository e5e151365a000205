// The Ceres comparator solves the same identification as kincal's Levenberg-Marquardt: same
// residuals, same free parameters, same start, and it must land on the same calibrated robot.
#include "kincal/identify/ceres_calibration.hpp"

#include <gtest/gtest.h>

#include "kincal/io/builtin_models.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/campaign/simulation.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

struct Problem {
  KinematicModel model;
  Eigen::VectorXd true_error;
  MeasurementSet data;
  std::vector<Eigen::VectorXd> validation;  // poses on which the two calibrations are compared
  std::vector<int> identifiable;
};

Problem paperProblem(const KinematicModel& model, std::uint64_t seed, const NoiseModel& noise) {
  Random rng(seed);
  Problem p;
  p.model = model;
  p.true_error = drawParameterErrors(model, {}, rng);
  const auto qs = randomConfigurations(model, 30, rng);
  p.data = simulateMeasurements(model, p.true_error, qs, noise, rng);
  p.validation = randomConfigurations(model, 200, rng);
  p.identifiable = analyzeIdentifiability(model, identificationJacobian(model, qs),
                                          defaultFreeParameters(model), {})
                       .identifiable;
  return p;
}

// Largest distance (mm) between the TCP positions of two calibrations of `model`.
double largestTcpDifference(const Problem& p, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double largest = 0.0;
  for (const Eigen::VectorXd& q : p.validation) {
    const Eigen::Vector3d pa = forwardKinematics(p.model, q, a).translation();
    const Eigen::Vector3d pb = forwardKinematics(p.model, q, b).translation();
    largest = std::max(largest, (pa - pb).norm());
  }
  return largest;
}

class CeresCalibration : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!ceresAvailable()) GTEST_SKIP() << "built without Ceres Solver";
  }
};

TEST_F(CeresCalibration, AgreesWithKincalToAMicrometreOfAMillimetre) {
  for (const std::string name : {"irb140-paper", "irb140", "iiwa14"}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE(name + " seed " + std::to_string(seed));
      const Problem p = paperProblem(builtinModel(name), seed, NoiseModel::uniform(0.0, 1.0));
      const CalibrationResult own = calibrate(p.model, p.data, p.identifiable, {});
      ASSERT_EQ(own.status, SolverStatus::kConverged) << own.message;
      for (CeresEvaluation evaluation :
           {CeresEvaluation::kPerBlock, CeresEvaluation::kSharedPoint}) {
        SCOPED_TRACE(evaluation == CeresEvaluation::kPerBlock ? "per block" : "shared point");
        const CalibrationResult ceres =
            calibrateWithCeres(p.model, p.data, p.identifiable, {}, {}, evaluation);
        ASSERT_EQ(ceres.status, SolverStatus::kConverged) << ceres.message;
        EXPECT_LT(largestTcpDifference(p, own.error, ceres.error), 1e-6);
        EXPECT_NEAR(ceres.final.rms_mm, own.final.rms_mm, 1e-9);
        // The same start: the same residuals before the first step.
        EXPECT_NEAR(ceres.initial.mean_mm, own.initial.mean_mm, 1e-12);
        EXPECT_NEAR(ceres.history.front().cost, own.history.front().cost, 1e-9);
      }
    }
  }
}

TEST_F(CeresCalibration, RecoversTheTrueRobotWithoutNoise) {
  const Problem p = paperProblem(builtinModel("irb140"), 7, NoiseModel::none());
  const CalibrationResult r = calibrateWithCeres(p.model, p.data, p.identifiable, {});
  ASSERT_TRUE(r.usable()) << r.message;
  EXPECT_LT(r.final.max_mm, 1e-6);
  EXPECT_LT(largestTcpDifference(p, r.error, p.true_error), 1e-5);
}

TEST_F(CeresCalibration, OnlyTheFreeParametersMove) {
  const Problem p = paperProblem(builtinModel("irb140-paper"), 3, NoiseModel::uniform(0.0, 1.0));
  Eigen::VectorXd start = Eigen::VectorXd::Zero(parameterCount(p.model));
  for (int k = 0; k < start.size(); ++k) start[k] = 1e-4 * (k + 1);
  const CalibrationResult r = calibrateWithCeres(p.model, p.data, p.identifiable, {}, start);
  ASSERT_TRUE(r.usable()) << r.message;
  for (int k = 0; k < start.size(); ++k) {
    if (std::find(p.identifiable.begin(), p.identifiable.end(), k) != p.identifiable.end()) {
      continue;
    }
    EXPECT_EQ(r.error[k], start[k]) << p.model.chain[static_cast<size_t>(k)].parameter_name;
  }
  const CalibrationResult own = calibrate(p.model, p.data, p.identifiable, {}, start);
  EXPECT_LT(largestTcpDifference(p, own.error, r.error), 1e-6);
}

TEST_F(CeresCalibration, HistoryRecordsEveryIteration) {
  const Problem p = paperProblem(builtinModel("iiwa14"), 2, NoiseModel::uniform(0.0, 1.0));
  const CalibrationResult r = calibrateWithCeres(p.model, p.data, p.identifiable, {});
  ASSERT_TRUE(r.usable());
  ASSERT_EQ(r.history.size(), static_cast<size_t>(r.iterations) + 1);
  EXPECT_EQ(r.history.front().iteration, 0);
  EXPECT_DOUBLE_EQ(r.history.front().errors.mean_mm, r.initial.mean_mm);
  EXPECT_DOUBLE_EQ(r.history.back().errors.mean_mm, r.final.mean_mm);
  EXPECT_NEAR(positionErrors(p.model, r.error, p.data).mean_mm, r.final.mean_mm, 1e-9);
  double cost = r.history.front().cost;
  for (const IterationRecord& h : r.history) {
    EXPECT_LE(h.cost, cost * (1 + 1e-12));
    cost = h.cost;
  }
}

TEST_F(CeresCalibration, InvalidProblemsAreStatusesAsForKincal) {
  const Problem p = paperProblem(builtinModel("irb140"), 4, NoiseModel::none());
  const MeasurementSet few = subset(p.data, {0, 1, 2});
  const CalibrationResult own = calibrate(p.model, few, p.identifiable, {});
  const CalibrationResult ceres = calibrateWithCeres(p.model, few, p.identifiable, {});
  EXPECT_EQ(ceres.status, SolverStatus::kInvalidProblem);
  EXPECT_EQ(ceres.message, own.message);
  EXPECT_FALSE(ceres.usable());
  EXPECT_THROW(calibrateWithCeres(p.model, p.data, p.identifiable, {}, Eigen::VectorXd::Zero(3)),
               InputError);
}

}  // namespace
}  // namespace kincal
