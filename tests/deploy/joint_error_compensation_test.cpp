// Compensation through the whole model, end to end: a simulated robot whose joints give way
// under gravity (up to 2 mrad at the largest torque) and carry harmonics is calibrated by the
// default workflow from noisy tracker measurements (0.02 mm per coordinate); the program's joint
// targets are compensated with the calibrated model, and the commanded joints are sent to the
// true robot. With its joint errors the compensated TCP lands within twice the noise of the
// intended pose; the geometry alone, calibrated and compensated the same way, misses by the
// deflection.
#include <gtest/gtest.h>

#include <cmath>

#include "kincal/campaign/simulation.hpp"
#include "kincal/deploy/compensation.hpp"
#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {
namespace {

/// RMS over `targets` of |FK_true(q_command) - intended| (mm).
double landingRms(const KinematicModel& nominal, const KinematicModel& calibrated,
                  const KinematicModel& truth, const Eigen::VectorXd& true_error,
                  const std::vector<Eigen::VectorXd>& targets) {
  CompensationOptions options;
  options.mode = CompensationMode::kPositionOnly;
  const CompensationResult r = compensateJointTargets(nominal, calibrated, targets, options);
  double sum = 0.0;
  for (const CompensatedTarget& t : r.targets) {
    EXPECT_TRUE(t.ok()) << t.message;
    const Eigen::Vector3d landed = forwardKinematics(truth, t.q_command, true_error).translation();
    sum += (landed - t.intended_position_mm).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(r.targets.size()));
}

TEST(JointErrorCompensation, TheCompensatedTargetsLandWithinTwiceTheNoise) {
  const KinematicModel nominal = builtinModel("irb140");
  Random rng(31);
  Eigen::VectorXd truth = drawParameterErrors(nominal, {1.0, 5e-4}, rng);
  SimulatedJointErrors elastic;
  elastic.deflection_rad = 2e-3;
  const KinematicModel robot = withSimulatedJointErrors(nominal, elastic, rng, &truth);
  const double sigma_mm = 0.02;
  const MeasurementSet data = simulateMeasurements(
      robot, truth, randomConfigurations(nominal, 120, rng), NoiseModel::gaussian(sigma_mm), rng);
  CalibrationWorkflowOptions options;
  options.cross_validation.kind = CrossValidationRequest::Kind::kNone;
  const CalibrationWorkflowResult with_errors = runCalibrationWorkflow(nominal, data, options);
  ASSERT_TRUE(with_errors.usable()) << with_errors.message;
  ASSERT_TRUE(hasJointErrors(with_errors.calibratedModel()));
  options.joint_errors.mode = JointErrorSetting::Mode::kNone;
  const CalibrationWorkflowResult geometry = runCalibrationWorkflow(nominal, data, options);
  ASSERT_TRUE(geometry.usable()) << geometry.message;

  const std::vector<Eigen::VectorXd> program = randomConfigurations(nominal, 40, rng);
  const double noise_rms = std::sqrt(3.0) * sigma_mm;
  const double landed =
      landingRms(nominal, with_errors.calibratedModel(), robot, truth, program);
  const double landed_geometry =
      landingRms(nominal, geometry.calibratedModel(), robot, truth, program);
  std::printf("landing rms on the true robot: with joint errors %.4f mm, geometry alone %.4f mm "
              "(noise %.4f mm)\n",
              landed, landed_geometry, noise_rms);
  EXPECT_LT(landed, 2.0 * noise_rms);
  EXPECT_GT(landed_geometry, 5.0 * landed);
}

}  // namespace
}  // namespace kincal
