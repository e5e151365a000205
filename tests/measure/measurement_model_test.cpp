// Beyond the paper's laser tracker: 6-D measurements, standard deviations, several targets per
// pose, robust losses and the solver's refusal of problems the data do not determine. Every
// test simulates a robot with known errors and checks what the calibration recovers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "kincal/io/builtin_models.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/measure/measurement_residuals.hpp"
#include "kincal/measure/robust_loss.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/model/units.hpp"
#include "kincal/measure/suspicious_measurements.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

// A nest of three SMRs, about 60 mm off the TCP.
KinematicModel withSmrNest(const KinematicModel& model) {
  KinematicModel out = withTarget(model, "smr1", {60.0, 0.0, 20.0});
  out = withTarget(out, "smr2", {-30.0, 52.0, 20.0});
  return withTarget(out, "smr3", {-30.0, -52.0, 20.0});
}

double maxValidationError(const KinematicModel& model, const Eigen::VectorXd& true_error,
                          const Eigen::VectorXd& estimate, const std::vector<int>& targets,
                          Random& rng) {
  SimulatedInstrument exact;
  exact.targets = targets;
  const MeasurementSet validation =
      simulateInstrument(model, true_error, randomConfigurations(model, 100, rng), exact, rng);
  return positionErrors(model, estimate, validation).max_mm;
}

TEST(WeightedJacobian, MatchesFiniteDifferencesOfTheWeightedResiduals) {
  Random rng(3);
  const KinematicModel model = withSmrNest(builtinModel("irb140"));
  const Eigen::VectorXd error = drawParameterErrors(model, {}, rng);
  SimulatedInstrument instrument;
  instrument.measure_orientation = true;
  instrument.targets = {-1, 0, 2};
  instrument.sigma_position_mm = {0.1, 0.2, 0.3};
  instrument.sigma_orientation_rad = {1e-3, 2e-3, 5e-4};
  MeasurementSet data =
      simulateInstrument(model, drawParameterErrors(model, {}, rng),
                         randomConfigurations(model, 4, rng), instrument, rng);
  data.measurements[1].has_orientation = false;  // a mix of 3-row and 6-row measurements
  const Eigen::MatrixXd J = weightedJacobian(model, data, error);
  ASSERT_EQ(J.rows(), residualRows(data));
  const double h = 1e-6;
  for (int k = 0; k < parameterCount(model); ++k) {
    Eigen::VectorXd plus = error, minus = error;
    plus[k] += h;
    minus[k] -= h;
    // b = W (M - B(p)), so dB/dp weighted is -db/dp.
    const Eigen::VectorXd column =
        -(weightedResiduals(model, data, plus) - weightedResiduals(model, data, minus)) / (2 * h);
    EXPECT_LT((column - J.col(k)).norm(), 1e-5 * std::max(1.0, column.norm()))
        << parameterNames(model)[static_cast<size_t>(k)];
  }
  // A target's own offsets move only its own measurements.
  const int smr3_x = findParameter(model, "target.smr3.x");
  EXPECT_EQ(J.col(smr3_x).head(6).norm(), 0.0);  // measurement 0 is of the TCP
  EXPECT_GT(J.col(smr3_x).segment(9, 3).norm(), 0.0);
}

TEST(SixDimensional, ZeroNoiseRecoversTheTrueRobotIncludingTheOrientation) {
  const KinematicModel model = builtinModel("irb140");
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Random rng(seed);
    const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
    SimulatedInstrument instrument;
    instrument.measure_orientation = true;
    const MeasurementSet data = simulateInstrument(
        model, true_error, randomConfigurations(model, 20, rng), instrument, rng);
    CalibrationRunOptions options;
    options.analysis.condition_threshold = 1e8;
    const CalibrationRun run = runCalibration(model, data, defaultFreeParameters(model), options);
    ASSERT_EQ(run.result.status, SolverStatus::kConverged) << run.result.message;
    // Orientation makes the last joint's offset observable, which positions alone cannot.
    const int j6_theta = findParameter(model, "j6.theta");
    EXPECT_NE(std::find(run.analysis.identifiable.begin(), run.analysis.identifiable.end(),
                        j6_theta),
              run.analysis.identifiable.end());
    SimulatedInstrument exact = instrument;
    const MeasurementSet validation = simulateInstrument(
        model, true_error, randomConfigurations(model, 100, rng), exact, rng);
    const MeasurementErrors after = measurementErrors(model, run.result.error, validation);
    EXPECT_LT(*std::max_element(after.position_mm.begin(), after.position_mm.end()), 1e-6);
    EXPECT_LT(orientationStatistics(after).max_deg, 1e-7);
    const MeasurementErrors before =
        measurementErrors(model, Eigen::VectorXd::Zero(parameterCount(model)), validation);
    EXPECT_GT(orientationStatistics(before).max_deg, 0.01);
  }
}

TEST(SixDimensional, PositionsAloneCannotSeeTheLastJointOffset) {
  const KinematicModel model = builtinModel("irb140");
  Random rng(5);
  const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
  const MeasurementSet data = simulateInstrument(
      model, true_error, randomConfigurations(model, 20, rng), SimulatedInstrument(), rng);
  const CalibrationRun run = runCalibration(model, data, defaultFreeParameters(model), {});
  const int j6_theta = findParameter(model, "j6.theta");
  EXPECT_EQ(std::find(run.analysis.identifiable.begin(), run.analysis.identifiable.end(),
                      j6_theta),
            run.analysis.identifiable.end());
}

TEST(SeveralTargets, ThreeSmrsOnANestShareThePoseAndTheirOffsetsAreFound) {
  const KinematicModel nominal = withSmrNest(builtinModel("irb140"));
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Random rng(seed);
    Eigen::VectorXd true_error = drawParameterErrors(nominal, {}, rng);
    // The nest's seats are known to a few millimetres only.
    for (const char* name : {"target.smr1.x", "target.smr2.y", "target.smr3.z"}) {
      true_error[findParameter(nominal, name)] = rng.uniform(-5.0, 5.0);
    }
    SimulatedInstrument instrument;
    instrument.targets = {0, 1, 2};
    const MeasurementSet data = simulateInstrument(
        nominal, true_error, randomConfigurations(nominal, 12, rng), instrument, rng);
    ASSERT_EQ(data.size(), 36);
    CalibrationRunOptions options;
    options.analysis.condition_threshold = 1e8;
    const CalibrationRun run =
        runCalibration(nominal, data, defaultFreeParameters(nominal), options);
    ASSERT_EQ(run.result.status, SolverStatus::kConverged) << run.result.message;
    EXPECT_LT(maxValidationError(nominal, true_error, run.result.error, {0, 1, 2}, rng), 1e-6);
    // The TCP's own offset and the nest's offsets are redundant: one of each pair is removed.
    EXPECT_FALSE(run.analysis.removed.empty());
  }
}

TEST(SeveralTargets, TheModelFileKeepsTheTargets) {
  Random rng(8);
  const KinematicModel model = withSmrNest(builtinModel("irb140"));
  const KinematicModel calibrated = withCorrections(model, drawParameterErrors(model, {}, rng));
  const KinematicModel back = parseModelYaml(modelToYaml(calibrated), "nest.yaml");
  ASSERT_EQ(back.targets, calibrated.targets);
  for (const Eigen::VectorXd& q : randomConfigurations(model, 10, rng)) {
    for (int k = -1; k < 3; ++k) {
      EXPECT_LT((forwardKinematics(back, q, Eigen::VectorXd(), k).translation() -
                 forwardKinematics(calibrated, q, Eigen::VectorXd(), k).translation())
                    .norm(),
                1e-9);
    }
  }
}

TEST(StandardDeviations, AnImpreciseInstrumentCountsLess) {
  // Half the poses are measured by a precise tracker (0.02 mm), half by a rough one (2 mm).
  // Weighted by their standard deviations, the fit follows the tracker; unweighted, it
  // averages in the rough instrument's noise.
  const KinematicModel model = builtinModel("irb140");
  int weighted_better = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Random rng(seed);
    const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
    SimulatedInstrument tracker, rough;
    tracker.position_noise = NoiseModel::gaussian(0.02);
    tracker.sigma_position_mm = Eigen::Vector3d::Constant(0.02);
    rough.position_noise = NoiseModel::gaussian(2.0);
    rough.sigma_position_mm = Eigen::Vector3d::Constant(2.0);
    MeasurementSet data = simulateInstrument(
        model, true_error, randomConfigurations(model, 30, rng), tracker, rng);
    const MeasurementSet rough_data = simulateInstrument(
        model, true_error, randomConfigurations(model, 30, rng), rough, rng);
    data.measurements.insert(data.measurements.end(), rough_data.measurements.begin(),
                             rough_data.measurements.end());
    MeasurementSet unweighted = data;
    for (Measurement& m : unweighted.measurements) {
      m.sigma_position_mm = Eigen::Vector3d::Constant(kDefaultSigmaPosition_mm);
    }
    const CalibrationRun w = runCalibration(model, data, defaultFreeParameters(model), {});
    const CalibrationRun u = runCalibration(model, unweighted, defaultFreeParameters(model), {});
    ASSERT_TRUE(w.result.usable() && u.result.usable());
    Random validation_rng(100 + seed);
    const double e_w = maxValidationError(model, true_error, w.result.error, {-1}, validation_rng);
    Random validation_rng2(100 + seed);
    const double e_u = maxValidationError(model, true_error, u.result.error, {-1}, validation_rng2);
    if (e_w < 0.5 * e_u) ++weighted_better;
    EXPECT_LT(e_w, 0.2) << "seed " << seed;
  }
  EXPECT_EQ(weighted_better, 5);
}

TEST(RobustLoss, ParsesNamesAndScalesAndRejectsTheRest) {
  EXPECT_EQ(parseRobustLoss("none").loss, RobustLoss::kNone);
  EXPECT_EQ(parseRobustLoss("huber").loss, RobustLoss::kHuber);
  EXPECT_DOUBLE_EQ(parseRobustLoss("cauchy:2.5").scale, 2.5);
  EXPECT_EQ(robustLossName(parseRobustLoss("huber:2")), "huber:2");
  for (const char* bad : {"hubr", "huber:", "huber:-1", "huber:x", "none:3", "cauchy:inf"}) {
    EXPECT_THROW(parseRobustLoss(bad), InputError) << bad;
  }
  const RobustLossSpec huber{RobustLoss::kHuber, 2.0};
  EXPECT_DOUBLE_EQ(robustCost(huber, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(robustCost(huber, 16.0), 2 * 2 * 4 - 4);
  EXPECT_DOUBLE_EQ(robustWeight(huber, 16.0), 0.5);
  // rho' is the derivative of rho.
  for (const RobustLossSpec& spec : {huber, RobustLossSpec{RobustLoss::kCauchy, 3.0}}) {
    for (double s : {0.5, 3.0, 20.0, 400.0}) {
      const double h = 1e-6 * s;
      EXPECT_NEAR((robustCost(spec, s + h) - robustCost(spec, s - h)) / (2 * h),
                  robustWeight(spec, s), 1e-6);
    }
  }
}

TEST(RobustLoss, GrossOutliersAreResistedAndFlagged) {
  // 5 % of the measurements carry gross errors of 10-50 mm. Least squares is pulled by them;
  // the Cauchy loss keeps the validation error near that of the clean data, and the outliers
  // are the measurements reported as suspicious.
  const KinematicModel model = builtinModel("irb140");
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Random rng(seed);
    const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
    const std::vector<Eigen::VectorXd> qs = randomConfigurations(model, 60, rng);
    SimulatedInstrument clean;
    clean.position_noise = NoiseModel::gaussian(0.05);
    clean.sigma_position_mm = Eigen::Vector3d::Constant(0.05);
    Random noise_rng(seed + 50);
    const MeasurementSet clean_data = simulateInstrument(model, true_error, qs, clean, noise_rng);
    SimulatedInstrument dirty = clean;
    dirty.outlier_fraction = 0.05;
    std::vector<int> outliers;
    MeasurementSet dirty_data;
    for (std::uint64_t draw = 0; outliers.empty(); ++draw) {
      Random dirty_rng(seed + 50 + 1000 * draw);
      dirty_data = simulateInstrument(model, true_error, qs, dirty, dirty_rng, &outliers);
    }
    CalibrationRunOptions robust;
    robust.solver.loss = parseRobustLoss("cauchy");
    const CalibrationRun c = runCalibration(model, clean_data, defaultFreeParameters(model), {});
    const CalibrationRun r =
        runCalibration(model, dirty_data, defaultFreeParameters(model), robust);
    const CalibrationRun ls =
        runCalibration(model, dirty_data, defaultFreeParameters(model), {});
    ASSERT_TRUE(c.result.usable() && r.result.usable() && ls.result.usable());
    Random v1(seed + 7), v2(seed + 7), v3(seed + 7);
    const double e_clean = maxValidationError(model, true_error, c.result.error, {-1}, v1);
    const double e_robust = maxValidationError(model, true_error, r.result.error, {-1}, v2);
    const double e_ls = maxValidationError(model, true_error, ls.result.error, {-1}, v3);
    EXPECT_LT(e_robust, 1.5 * e_clean) << "seed " << seed;
    EXPECT_GT(e_ls, 2.0 * e_robust) << "seed " << seed;
    const std::vector<SuspiciousMeasurement> flagged =
        findSuspiciousMeasurements(model, r.result.error, dirty_data);
    std::set<int> flagged_indices;
    for (const SuspiciousMeasurement& s : flagged) flagged_indices.insert(s.index);
    EXPECT_EQ(flagged_indices, std::set<int>(outliers.begin(), outliers.end()));
  }
}

TEST(SolverSafety, ARankDeficientProblemIsRefusedNamingTheParameters) {
  // All 30 parameters of the paper's model: the base's z and the first joint's d cannot be told
  // apart, nor the base's rotation about z from the first joint's offset.
  const KinematicModel model = builtinModel("irb140-paper");
  Random rng(1);
  const MeasurementSet data =
      simulateMeasurements(model, drawParameterErrors(model, {}, rng),
                           randomConfigurations(model, 30, rng), NoiseModel::none(), rng);
  std::vector<int> all(static_cast<size_t>(parameterCount(model)));
  for (int k = 0; k < parameterCount(model); ++k) all[static_cast<size_t>(k)] = k;
  const CalibrationResult r = calibrate(model, data, all, SolverOptions());
  EXPECT_EQ(r.status, SolverStatus::kIllConditioned);
  EXPECT_FALSE(r.usable());
  EXPECT_NE(r.message.find("do not separate"), std::string::npos) << r.message;
  // The names come from the direction the data cannot see: some of the known redundancies.
  int named = 0;
  for (const char* name : {"base.z", "j1.d", "base.rz", "j1.theta", "j6.theta", "j3.theta",
                           "j3.beta", "j5.theta", "j5.d", "tool.z", "j6.d"}) {
    if (r.message.find(name) != std::string::npos) ++named;
  }
  EXPECT_GE(named, 2) << r.message;
}

TEST(SolverSafety, AConsistentProblemAtRoundingLevelCountsAsConverged) {
  // Start at the true errors: the residual is zero but for rounding.
  const KinematicModel model = builtinModel("irb140");
  Random rng(2);
  const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
  const MeasurementSet data = simulateMeasurements(
      model, true_error, randomConfigurations(model, 30, rng), NoiseModel::none(), rng);
  const CalibrationRun start = runCalibration(model, data, defaultFreeParameters(model), {});
  const CalibrationResult r =
      calibrate(model, data, start.analysis.identifiable, SolverOptions(), true_error);
  EXPECT_EQ(r.status, SolverStatus::kConverged) << r.message;
  EXPECT_EQ(r.iterations, 0);
  EXPECT_NE(r.message.find("iteration"), std::string::npos) << r.message;
}

// Largest position (mm) and orientation (deg) difference between two models over random poses,
// for every target of `estimate` (matched by name in `truth`), or for the TCP when it has none.
std::pair<double, double> largestDifference(const KinematicModel& truth,
                                            const Eigen::VectorXd& true_error,
                                            const KinematicModel& estimate,
                                            const Eigen::VectorXd& estimate_error, Random& rng) {
  double position = 0.0, orientation = 0.0;
  for (const Eigen::VectorXd& q : randomConfigurations(truth, 100, rng)) {
    // With targets, the TCP itself is never measured: only the targets can be compared.
    for (int k = estimate.targets.empty() ? -1 : 0; k < static_cast<int>(estimate.targets.size());
         ++k) {
      const int true_k = k < 0 ? -1 : findTarget(truth, estimate.targets[static_cast<size_t>(k)]);
      const Eigen::Isometry3d a = forwardKinematics(truth, q, true_error, true_k);
      const Eigen::Isometry3d b = forwardKinematics(estimate, q, estimate_error, k);
      position = std::max(position, (a.translation() - b.translation()).norm());
      orientation =
          std::max(orientation, orientationError(a.linear(), b.linear()).norm() * kRadToDeg);
    }
  }
  return {position, orientation};
}

Eigen::Isometry3d farAwayTracker() {
  // 6 m away and turned half round, tilted a little.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(kPi * 0.97, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(6000.0, -1500.0, 800.0);
  return T;
}

TEST(UnknownFrames, AFarTrackerAndANestOfUnknownSmrOffsetsAreFoundAndCalibrated) {
  const KinematicModel nominal = builtinModel("irb140");
  // What the user knows: three SMRs on a nest, offsets unknown (zero).
  KinematicModel guess = withTarget(nominal, "smr1");
  guess = withTarget(guess, "smr2");
  guess = withTarget(guess, "smr3");
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Random rng(seed);
    const KinematicModel truth = withWorldFrame(withSmrNest(nominal), farAwayTracker());
    const Eigen::VectorXd true_error = drawParameterErrors(truth, {}, rng);
    SimulatedInstrument tracker;
    tracker.targets = {0, 1, 2};
    const MeasurementSet data = simulateInstrument(
        truth, true_error, randomConfigurations(truth, 15, rng), tracker, rng);
    FrameEstimate frames;
    const KinematicModel registered = withRegisteredFrames(guess, data, {}, &frames);
    ASSERT_TRUE(frames.usable()) << frames.message;
    CalibrationRunOptions options;
    options.analysis.condition_threshold = 1e8;
    const CalibrationRun run =
        runCalibration(registered, data, defaultFreeParameters(registered), options);
    ASSERT_EQ(run.result.status, SolverStatus::kConverged) << run.result.message;
    const auto [position, orientation] =
        largestDifference(truth, true_error, registered, run.result.error, rng);
    EXPECT_LT(position, 1e-6) << "seed " << seed;
    // Without the closed-form frames, the solver does not find a 180 degree turn.
    const CalibrationRun unregistered =
        runCalibration(guess, data, defaultFreeParameters(guess), options);
    if (unregistered.result.usable()) {
      EXPECT_GT(largestDifference(truth, true_error, guess, unregistered.result.error, rng).first,
                1.0);
    }
  }
}

TEST(UnknownFrames, ACameraOnTheWristWithUnknownMountAndWorldIsCalibratedIn6D) {
  const KinematicModel nominal = builtinModel("irb140");
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Random rng(seed);
    // The camera is 130 mm off the flange and turned arbitrarily.
    KinematicModel truth = withWorldFrame(nominal, farAwayTracker());
    truth = withToolRotation(truth, rotationFromRollPitchYaw(0.4, -1.9, 2.5));
    truth = withToolOffset(truth, {20.0, -35.0, 130.0});
    const Eigen::VectorXd true_error = drawParameterErrors(truth, {}, rng);
    SimulatedInstrument camera;
    camera.measure_orientation = true;
    const MeasurementSet data = simulateInstrument(
        truth, true_error, randomConfigurations(truth, 20, rng), camera, rng);
    FrameEstimate frames;
    const KinematicModel registered = withRegisteredFrames(nominal, data, {}, &frames);
    ASSERT_TRUE(frames.usable()) << frames.message;
    CalibrationRunOptions options;
    options.analysis.condition_threshold = 1e8;
    const CalibrationRun run =
        runCalibration(registered, data, defaultFreeParameters(registered), options);
    ASSERT_EQ(run.result.status, SolverStatus::kConverged) << run.result.message;
    const auto [position, orientation] =
        largestDifference(truth, true_error, registered, run.result.error, rng);
    EXPECT_LT(position, 1e-6) << "seed " << seed;
    EXPECT_LT(orientation, 1e-7) << "seed " << seed;
  }
}

}  // namespace
}  // namespace kincal
