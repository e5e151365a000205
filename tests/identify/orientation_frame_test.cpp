// The instrument's orientation frame (a constant rotation between the frame the orientations are
// given in and the position frame), the check that a fit explains its data, and the world frame
// shared by all targets in the closed-form registration: each against a simulated cell whose
// true frames are known.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/measure/fit_quality.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

// A UR5 whose base stands 2 m from a tracker and turned 150 deg, with paper-sized errors, its
// 6-D probe 80 mm off the flange; the probe's orientations are given in a frame turned by
// `R_instrument_world` against the tracker's position axes.
struct SixDCell {
  KinematicModel nominal = builtinModel("ur5");
  KinematicModel truth_model;
  Eigen::VectorXd truth;
  MeasurementSet data, validation;
};

SixDCell sixDCell(std::uint64_t seed, const Eigen::Matrix3d& R_instrument_world,
                  double position_noise_mm, double orientation_noise_rad) {
  SixDCell cell;
  Random rng(seed);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(2000.0, -500.0, 300.0);
  T.linear() = Eigen::Matrix3d(Eigen::AngleAxisd(150.0 * kDegToRad, Eigen::Vector3d::UnitZ()));
  cell.truth_model = withToolOffset(withWorldFrame(cell.nominal, T), Eigen::Vector3d(30, -20, 80));
  cell.truth = drawParameterErrors(cell.nominal, {}, rng);
  SimulatedInstrument probe;
  probe.position_noise = NoiseModel::gaussian(position_noise_mm);
  probe.measure_orientation = true;
  probe.orientation_noise_rad = orientation_noise_rad;
  cell.data = simulateInstrument(cell.truth_model, cell.truth,
                                 randomConfigurations(cell.nominal, 40, rng), probe, rng);
  cell.data = inPositionFrame(cell.data, R_instrument_world.transpose());  // turn into its frame
  cell.validation = simulateMeasurements(cell.truth_model, cell.truth,
                                         randomConfigurations(cell.nominal, 100, rng),
                                         NoiseModel::none(), rng);
  return cell;
}

const Eigen::Matrix3d kTurnedAboutZ =
    Eigen::AngleAxisd(90.0 * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();

TEST(OrientationFrames, ClosedFormRecoversBothRotationsExactly) {
  Random rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Matrix3d A =
        Eigen::Quaterniond(rng.gaussian(), rng.gaussian(), rng.gaussian(), rng.gaussian())
            .normalized()
            .toRotationMatrix();
    const SixDCell cell = sixDCell(100 + trial, A, 0.0, 0.0);
    // The geometry is nominal here so that the closed form is exact: the registered frames of
    // the true model with zero errors.
    MeasurementSet exact = cell.data;
    for (Measurement& m : exact.measurements) {
      const Eigen::Isometry3d T = forwardKinematics(cell.truth_model, m.q);
      m.p_world_tcp_mm = T.translation();
      m.R_world_tcp = A * T.linear();
    }
    const OrientationFrames found = estimateOrientationFrames(cell.truth_model, exact);
    EXPECT_LT(angleBetween(found.R_instrument_world, A), 1e-9) << trial;
    EXPECT_LT(angleBetween(found.R_flange_tool, Eigen::Matrix3d::Identity()), 1e-9) << trial;
  }
}

// The case of the report: the orientations are turned 90 deg about z. Without the orientation
// frame the fit cannot explain them and says so; with it (the default, auto) the registration
// finds the rotation in closed form and the calibration recovers the robot, no hand conversion.
TEST(OrientationFrames, NinetyDegreeProbeFrameIsFoundAndTheRobotRecovered) {
  const SixDCell cell = sixDCell(7, kTurnedAboutZ, 0.02, 1e-4);
  const auto calibrateWith = [&](OrientationFrameMode mode, FrameEstimate* frames,
                                 MeasurementSet* used) {
    FrameRegistrationOptions options;
    options.orientation_frame = mode;
    const KinematicModel model = withRegisteredFrames(cell.nominal, cell.data, options, frames);
    *used = frames->orientation_frame_estimated
                ? inPositionFrame(cell.data, frames->R_instrument_world)
                : cell.data;
    CalibrationRun run =
        runCalibration(model, *used, defaultFreeParameters(model), CalibrationRunOptions());
    for (int round = 0; round < 5 && frames->orientation_frame_estimated; ++round) {
      frames->R_instrument_world = refineInstrumentRotation(model, run.result.error, cell.data);
      *used = inPositionFrame(cell.data, frames->R_instrument_world);
      run = runCalibration(model, *used, defaultFreeParameters(model), CalibrationRunOptions(),
                           run.result.error);
    }
    return std::make_pair(model, run.result);
  };

  FrameEstimate none_frames;
  MeasurementSet none_data;
  const auto [none_model, none_fit] =
      calibrateWith(OrientationFrameMode::kNone, &none_frames, &none_data);
  EXPECT_FALSE(none_frames.orientation_frame_estimated);
  EXPECT_GT(none_frames.orientation_rms_deg_tool_only, 20.0);
  const FitQuality none_quality = assessFitQuality(none_model, none_fit.error, none_data);
  EXPECT_TRUE(none_quality.poor) << none_quality.message;
  EXPECT_TRUE(none_quality.orientation_poor);
  EXPECT_GT(none_quality.orientation_rms_deg, 3.0);
  EXPECT_NE(none_quality.message.find("does not explain"), std::string::npos);

  FrameEstimate frames;
  MeasurementSet used;
  const auto [model, fit] = calibrateWith(OrientationFrameMode::kAuto, &frames, &used);
  ASSERT_TRUE(frames.orientation_frame_estimated);
  EXPECT_LT(angleBetween(frames.R_instrument_world, kTurnedAboutZ), 2e-4);
  ASSERT_TRUE(fit.usable()) << fit.message;
  const FitQuality quality = assessFitQuality(model, fit.error, used);
  EXPECT_FALSE(quality.poor) << quality.message;
  EXPECT_LT(quality.position_rms_mm, 0.05);
  EXPECT_LT(quality.orientation_rms_deg, 0.02);
  // The robot is recovered: on 100 poses the fit did not see, far below the errors (mm) it had.
  const ErrorStatistics validation = positionErrors(model, fit.error, cell.validation);
  EXPECT_LT(validation.rms_mm, 0.1);
  EXPECT_GT(positionErrors(model, Eigen::VectorXd::Zero(parameterCount(model)), cell.validation)
                .rms_mm,
            10.0 * validation.rms_mm);

  // Orientations in the position frame already: auto leaves the frame alone.
  FrameEstimate plain_frames;
  withRegisteredFrames(cell.nominal, inPositionFrame(cell.data, kTurnedAboutZ), {}, &plain_frames);
  EXPECT_FALSE(plain_frames.orientation_frame_estimated);
  EXPECT_LT(plain_frames.orientation_rms_deg, 1.0);
}

TEST(FitQuality, ComparesEachKindWithItsSigma) {
  SixDCell cell = sixDCell(11, Eigen::Matrix3d::Identity(), 0.0, 0.0);
  const Eigen::VectorXd truth = cell.truth;
  // Residuals of exactly 3 sigma on each axis for every position, 10 sigma on each axis for
  // every orientation.
  for (Measurement& m : cell.data.measurements) {
    m.sigma_position_mm.setConstant(0.1);
    m.sigma_orientation_rad.setConstant(1e-4);
    m.p_world_tcp_mm += Eigen::Vector3d::Constant(0.3);
    m.R_world_tcp = Eigen::AngleAxisd(std::sqrt(3.0) * 1e-3, Eigen::Vector3d::Ones().normalized()) *
                    m.R_world_tcp;
  }
  const FitQuality q = assessFitQuality(cell.truth_model, truth, cell.data);
  EXPECT_EQ(q.position_rows, 3 * cell.data.size());
  EXPECT_NEAR(q.position_rms_mm, 0.3 * std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(q.position_sigma_mm, 0.1, 1e-12);
  EXPECT_NEAR(q.position_ratio, 3.0, 1e-9);
  EXPECT_NEAR(q.position_robust_ratio, 1.4826 * 3.0, 1e-6);
  EXPECT_NEAR(q.orientation_rms_deg, std::sqrt(3.0) * 1e-3 * kRadToDeg, 1e-6);
  EXPECT_NEAR(q.orientation_ratio, 10.0, 1e-4);
  EXPECT_FALSE(q.position_poor);
  EXPECT_FALSE(q.orientation_poor);  // typically 14.8 sigma: within the limit of 20
  // A few gross errors do not make a fit poor; the robust ratio ignores them.
  MeasurementSet outliers = cell.data;
  for (int i = 0; i < 3; ++i) outliers.measurements[static_cast<size_t>(i)].p_world_tcp_mm.x() += 50.0;
  const FitQuality with_outliers = assessFitQuality(cell.truth_model, truth, outliers);
  EXPECT_GT(with_outliers.position_ratio, 20.0);
  EXPECT_FALSE(with_outliers.position_poor) << with_outliers.message;
  FitQualityOptions strict;
  strict.max_sigma_ratio = 10.0;
  const FitQuality s = assessFitQuality(cell.truth_model, truth, cell.data, strict);
  EXPECT_TRUE(s.orientation_poor);
  EXPECT_FALSE(s.position_poor);
  EXPECT_TRUE(s.poor);
  FitQualityOptions bad;
  bad.max_sigma_ratio = 0.0;
  EXPECT_THROW(assessFitQuality(cell.truth_model, truth, cell.data, bad), InputError);
}

// Three SMRs on a nest: the world frame is shared by all targets. Fitted per target it is not,
// and the residual the registration leaves is larger than the fixed-world estimate's.
TEST(SharedWorldFrame, ThreeTargetsShareOneWorldFrame) {
  const KinematicModel robot = builtinModel("irb140");
  const int tool_row = parameterCount(robot) - 3;
  const Eigen::Vector3d tool(robot.chain[static_cast<size_t>(tool_row)].nominal,
                             robot.chain[static_cast<size_t>(tool_row + 1)].nominal,
                             robot.chain[static_cast<size_t>(tool_row + 2)].nominal);
  const KinematicModel nominal = withTarget(withTarget(withTarget(robot, "smr1"), "smr2"), "smr3");
  Random rng(5);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-3000.0, 4000.0, 500.0);
  T.linear() = Eigen::Matrix3d(Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.1, 0.2, 1).normalized()));
  const KinematicModel truth_model = withWorldFrame(
      withTarget(withTarget(withTarget(robot, "smr1", {60, 0, 10}), "smr2", {-30, 52, 10}), "smr3",
                 {-30, -52, 10}),
      T);
  const auto configurations = randomConfigurations(nominal, 10, rng);
  SimulatedInstrument smrs;
  smrs.targets = {0, 1, 2};
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(nominal));

  // Exact data of the nominal geometry: the frames are found exactly.
  const MeasurementSet exact = simulateInstrument(truth_model, zero, configurations, smrs, rng);
  FrameEstimate frames;
  const KinematicModel registered = withRegisteredFrames(nominal, exact, {}, &frames);
  ASSERT_TRUE(frames.usable()) << frames.message;
  EXPECT_LT(frames.final.rms_mm, 1e-8);
  EXPECT_LT(angleBetween(frames.T_world_base.linear(), T.linear()), 1e-12);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d tcp = forwardKinematics(registered, configurations[0], zero, k).translation();
    const Eigen::Vector3d truth = forwardKinematics(truth_model, configurations[0], zero, k).translation();
    EXPECT_LT((tcp - truth).norm(), 1e-8) << "target " << k;
  }

  // With geometric errors the closed form leaves a residual; sharing the world frame leaves no
  // more than fixing the world frame from one target and fitting the others' offsets to it.
  const Eigen::VectorXd errors = drawParameterErrors(nominal, {2.0, 0.002}, rng);
  const MeasurementSet data = simulateInstrument(truth_model, errors, configurations, smrs, rng);
  const KinematicModel shared = withRegisteredFrames(nominal, data, {}, &frames);
  const double shared_rms = positionErrors(shared, zero, data).rms_mm;
  EXPECT_NEAR(frames.final.rms_mm, shared_rms, 1e-12);
  // The fixed-world estimate: world frame from smr1 alone, each offset by linear least squares.
  MeasurementSet first;
  for (const Measurement& m : data.measurements) {
    if (m.target == 0) first.measurements.push_back(m);
  }
  FrameEstimate first_frames;
  withRegisteredFrames(nominal, first, {}, &first_frames);
  KinematicModel fixed_world = withWorldFrame(nominal, first_frames.T_world_base);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (const Measurement& m : data.measurements) {
      if (m.target != k) continue;
      // p = T_flange * (tool + offset): offset = R_f^T (p - p_f) - tool.
      const Eigen::Isometry3d flange =
          forwardKinematics(withToolOffset(fixed_world, Eigen::Vector3d::Zero()), m.q, zero);
      sum += flange.linear().transpose() * (m.p_world_tcp_mm - flange.translation()) - tool;
      ++count;
    }
    for (ElementaryTransform& t : fixed_world.chain) {
      if (t.target == k) t.nominal = (sum / count)[static_cast<int>(t.axis)];
    }
  }
  const double fixed_rms = positionErrors(fixed_world, zero, data).rms_mm;
  EXPECT_LE(shared_rms, fixed_rms + 1e-9);
  EXPECT_GT(shared_rms, 0.1);  // the geometric errors are there to be calibrated
}

}  // namespace
}  // namespace kincal
