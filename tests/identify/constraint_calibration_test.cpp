// Calibration from fixed points, distances and planes: noise-free data of a robot with known
// errors recover everything the data can identify (the robot up to where the set-up stands), on
// the Panda and on a 6-axis arm; and the analysis says what such data cannot see.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>

#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/constraint_calibration.hpp"
#include "kincal/identify/constraint_identifiability.hpp"
#include "kincal/identify/prior_widths.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/constraint_metrics.hpp"
#include "kincal/model/forward_kinematics.hpp"

namespace kincal {
namespace {

/// Largest distance (mm) between the calibrated and the true TCP over random configurations,
/// after the best rigid motion between them: the part of the robot fixed points can identify.
double identifiablePositionError_mm(const KinematicModel& model, const Eigen::VectorXd& truth,
                                    const Eigen::VectorXd& estimate, Random& rng) {
  const std::vector<Eigen::VectorXd> qs = randomConfigurations(model, 100, rng);
  Eigen::Matrix3Xd p_true(3, qs.size()), p_est(3, qs.size());
  for (size_t i = 0; i < qs.size(); ++i) {
    p_true.col(i) = forwardKinematics(model, qs[i], truth).translation();
    p_est.col(i) = forwardKinematics(model, qs[i], estimate).translation();
  }
  const Eigen::Matrix4d T = Eigen::umeyama(p_est, p_true, false);
  const Eigen::Matrix3Xd aligned = (T.topLeftCorner<3, 3>() * p_est).colwise() + T.topRightCorner<3, 1>();
  return (aligned - p_true).colwise().norm().maxCoeff();
}

struct Recovery {
  ConstraintIdentifiability analysis;
  ConstraintCalibrationResult result;
  double position_error_mm = 0.0;
};

Recovery recover(const std::string& name, std::uint64_t seed, const SocketSimulationOptions& o) {
  const KinematicModel model = builtinModel(name);
  Random rng(seed);
  const Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 0.001}, rng);
  const ConstraintSet set = simulateConstraintData(model, truth, o, rng);
  validateConstraintSet(set, model);
  const Eigen::VectorXd start = constraintClosedFormStart(model, set);
  IdentifiabilityOptions io;
  io.scaling = ColumnScaling::kUnitNorm;
  io.condition_threshold = 1e5;  // remove exact redundancies only: the rest must be recovered
  Recovery r;
  r.analysis = analyzeConstraintIdentifiability(model, set, defaultFreeParameters(model), io, start);
  ConstraintCalibrationOptions solver;
  r.result = calibrateConstraints(model, set, r.analysis.analysis.identifiable, solver, start);
  r.position_error_mm = identifiablePositionError_mm(model, truth, r.result.error, rng);
  return r;
}

bool removedAsUnobservable(const ConstraintIdentifiability& a, const std::string& name) {
  for (int k : a.unobservable) {
    if (a.analysis.names[k] == name) return true;
  }
  return false;
}

TEST(ConstraintCalibration, RecoversThePandaFromNoiseFreeSockets) {
  SocketSimulationOptions o;
  o.positions = 4;
  o.configurations_per_socket = 15;
  const Recovery r = recover("panda", 21, o);
  ASSERT_TRUE(r.result.usable()) << r.result.message;
  EXPECT_TRUE(r.analysis.length_reference);
  EXPECT_TRUE(removedAsUnobservable(r.analysis, "base.x"));
  EXPECT_TRUE(removedAsUnobservable(r.analysis, "base.rz"));
  EXPECT_GE(r.analysis.analysis.identifiable.size(), 20u);
  EXPECT_LT(r.result.final_cost, 1e-12);
  EXPECT_LT(r.position_error_mm, 1e-6);
}

TEST(ConstraintCalibration, RecoversASixAxisArmFromSocketsAndPlanes) {
  SocketSimulationOptions o;
  o.positions = 4;
  o.configurations_per_socket = 15;
  o.plane_groups = 2;
  const Recovery r = recover("irb140", 5, o);
  ASSERT_TRUE(r.result.usable()) << r.result.message;
  EXPECT_LT(r.result.final_cost, 1e-12);
  EXPECT_LT(r.position_error_mm, 1e-6);
}

/// Sockets without a known distance and eight tracker points of a robot with errors `truth`.
ConstraintSet socketsAndTracker(const KinematicModel& model, const Eigen::VectorXd& truth) {
  Random rng(9);
  SocketSimulationOptions o;
  o.positions = 3;
  o.socket_distance_mm = 0.0;
  o.configurations_per_socket = 12;
  ConstraintSet set = simulateConstraintData(model, truth, o, rng);
  set.tracker = simulateMeasurements(model, truth, randomConfigurations(model, 8, rng),
                                     NoiseModel::none(), rng);
  return set;
}

TEST(ConstraintCalibration, TrackerRowsAndSocketsInOneFitRecoverTheWholeRobot) {
  // Sockets without a known distance, and eight tracker points in the world frame: together
  // they see the base pose and the scale. The true robot has errors on the parameters the
  // analysis keeps (its identifiable errors); it is recovered without any alignment.
  const KinematicModel model = builtinModel("panda");
  Random rng(9);
  IdentifiabilityOptions io;
  io.scaling = ColumnScaling::kUnitNorm;
  io.condition_threshold = 1e5;
  const Eigen::VectorXd all_errors = drawParameterErrors(model, {1.0, 0.001}, rng);
  const ConstraintIdentifiability first = analyzeConstraintIdentifiability(
      model, socketsAndTracker(model, all_errors), defaultFreeParameters(model), io);
  Eigen::VectorXd truth = Eigen::VectorXd::Zero(parameterCount(model));
  for (int k : first.analysis.identifiable) truth[k] = all_errors[k];
  const ConstraintSet set = socketsAndTracker(model, truth);
  validateConstraintSet(set, model);
  const ConstraintIdentifiability a =
      analyzeConstraintIdentifiability(model, set, defaultFreeParameters(model), io);
  EXPECT_TRUE(a.length_reference);
  EXPECT_FALSE(removedAsUnobservable(a, "base.x"));
  const ConstraintCalibrationResult r =
      calibrateConstraints(model, set, a.analysis.identifiable, {});
  ASSERT_TRUE(r.usable()) << r.message;
  double worst_mm = 0.0;
  for (const Eigen::VectorXd& q : randomConfigurations(model, 100, rng)) {
    worst_mm = std::max(worst_mm, (forwardKinematics(model, q, truth).translation() -
                                   forwardKinematics(model, q, r.error).translation()).norm());
  }
  EXPECT_LT(worst_mm, 1e-6);
}

TEST(ConstraintCalibration, APriorHoldsTheParametersNearTheStart) {
  const KinematicModel model = builtinModel("irb140");
  Random rng(6);
  const Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 0.001}, rng);
  SocketSimulationOptions o;
  o.positions = 3;
  o.configurations_per_socket = 10;
  const ConstraintSet set = simulateConstraintData(model, truth, o, rng);
  const Eigen::VectorXd start = constraintClosedFormStart(model, set);
  const std::vector<int> parameters =
      analyzeConstraintIdentifiability(model, set, defaultFreeParameters(model), {}, start)
          .analysis.identifiable;
  ConstraintCalibrationOptions free_fit, held;
  held.prior_length_mm = 1e-4;
  held.prior_angle_rad = 1e-7;
  const double moved = (calibrateConstraints(model, set, parameters, free_fit, start).error - start).norm();
  const double held_moved = (calibrateConstraints(model, set, parameters, held, start).error - start).norm();
  EXPECT_GT(moved, 0.1);
  EXPECT_LT(held_moved, 0.01 * moved);
}

TEST(ConstraintCalibration, StandardErrorsPredictTheSpreadOverNoiseDraws) {
  const KinematicModel model = builtinModel("irb140");
  Random rng(14);
  SocketSimulationOptions o;
  o.positions = 3;
  o.configurations_per_socket = 10;
  const ConstraintSet clean =
      simulateConstraintData(model, drawParameterErrors(model, {1.0, 0.001}, rng), o, rng);
  const std::vector<int> parameters =
      analyzeConstraintIdentifiability(model, clean, defaultFreeParameters(model), {},
                                       constraintClosedFormStart(model, clean))
          .analysis.identifiable;
  const int draws = 40;
  Eigen::MatrixXd estimates(draws, parameters.size());
  Eigen::VectorXd mean_se = Eigen::VectorXd::Zero(parameters.size());
  for (int d = 0; d < draws; ++d) {
    ConstraintSet noisy = clean;
    for (ConstraintGroup& g : noisy.groups) {
      for (Eigen::VectorXd& q : g.configurations) {
        for (Eigen::Index j = 0; j < q.size(); ++j) q[j] += 2e-5 * rng.gaussian();
      }
    }
    const ConstraintCalibrationResult r = calibrateConstraints(
        model, noisy, parameters, {}, constraintClosedFormStart(model, noisy));
    ASSERT_TRUE(r.usable()) << r.message;
    for (size_t c = 0; c < parameters.size(); ++c) {
      estimates(d, c) = r.error[parameters[c]];
      mean_se[c] += r.standard_errors[parameters[c]] / draws;
    }
  }
  std::vector<double> ratios;
  for (size_t c = 0; c < parameters.size(); ++c) {
    const Eigen::VectorXd column = estimates.col(c);
    const double spread = std::sqrt((column.array() - column.mean()).square().sum() / (draws - 1));
    ratios.push_back(spread / mean_se[c]);
  }
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios[ratios.size() / 2];
  EXPECT_GT(median, 0.7);
  EXPECT_LT(median, 1.4);
}

TEST(ConstraintCalibration, StandardErrorsWithAPriorAreThoseOfThePosterior) {
  // s^2 (J^T J + P)^-1: never wider than without the prior, and the same when the prior is so
  // wide that it says nothing.
  const KinematicModel model = builtinModel("irb140");
  Random rng(15);
  SocketSimulationOptions o;
  o.positions = 2;
  o.configurations_per_socket = 10;
  o.contact_noise_mm = 0.02;
  const ConstraintSet set =
      simulateConstraintData(model, drawParameterErrors(model, {1.0, 0.001}, rng), o, rng);
  const Eigen::VectorXd start = constraintClosedFormStart(model, set);
  const std::vector<int> parameters =
      analyzeConstraintIdentifiability(model, set, defaultFreeParameters(model), {}, start)
          .analysis.identifiable;
  const ConstraintCalibrationResult plain = calibrateConstraints(model, set, parameters, {}, start);
  ConstraintCalibrationOptions prior, vague;
  prior.prior_sigma = priorSigmas(model, 0.1, 1e-4);
  vague.prior_sigma = priorSigmas(model, 1e7, 1e4);
  const ConstraintCalibrationResult tight = calibrateConstraints(model, set, parameters, prior, start);
  const ConstraintCalibrationResult wide = calibrateConstraints(model, set, parameters, vague, start);
  ASSERT_TRUE(plain.usable() && tight.usable() && wide.usable());
  int narrower = 0;
  for (int k : parameters) {
    EXPECT_NEAR(wide.standard_errors[k], plain.standard_errors[k], 1e-6 * plain.standard_errors[k]);
    EXPECT_NEAR(wide.error[k], plain.error[k], 1e-6);
    if (isFrameParameter(model, k)) continue;
    // The data's sigma s is estimated from the fit's own residuals, which the prior raises a
    // little; the prior's information can only narrow the rest.
    EXPECT_LT(tight.standard_errors[k], 1.1 * plain.standard_errors[k]) << k;
    if (tight.standard_errors[k] < 0.9 * plain.standard_errors[k]) ++narrower;
  }
  EXPECT_GT(narrower, 0);
}

TEST(ConstraintCalibration, NoiseFreeButUncalibratedIsFarOff) {
  // The same comparison at the nominal model: the recovery above is not vacuous.
  const KinematicModel model = builtinModel("irb140");
  Random rng(5);
  const Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 0.001}, rng);
  EXPECT_GT(identifiablePositionError_mm(model, truth, Eigen::VectorXd::Zero(parameterCount(model)), rng), 0.5);
}

TEST(ConstraintIdentifiability, WithoutADistanceTheScaleIsUnobservable) {
  const KinematicModel model = builtinModel("panda");
  Random rng(2);
  const Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 0.001}, rng);
  SocketSimulationOptions o;
  o.positions = 3;
  o.socket_distance_mm = 0.0;  // sockets, but no known distance between them
  o.configurations_per_socket = 12;
  const ConstraintSet set = simulateConstraintData(model, truth, o, rng);
  ASSERT_TRUE(set.distances.empty());
  const ConstraintIdentifiability a = analyzeConstraintIdentifiability(
      model, set, defaultFreeParameters(model), {}, constraintClosedFormStart(model, set));
  EXPECT_FALSE(a.length_reference);
  const std::string all = [&] {
    std::string s;
    for (const std::string& w : a.warnings) s += w + "\n";
    return s;
  }();
  EXPECT_NE(all.find("no length reference: add a known distance"), std::string::npos) << all;
  // With the distance, the same kind of data has a length reference.
  o.socket_distance_mm = 50.0;
  const ConstraintSet with = simulateConstraintData(model, truth, o, rng);
  EXPECT_TRUE(analyzeConstraintIdentifiability(model, with, defaultFreeParameters(model), {})
                  .length_reference);
}

TEST(ConstraintIdentifiability, ADistanceBetweenPlanesIsALengthReference) {
  const KinematicModel model = builtinModel("panda");
  Random rng(15);
  SocketSimulationOptions o;
  o.positions = 0;
  o.plane_groups = 3;
  o.configurations_per_plane = 15;
  const Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 0.001}, rng);
  ConstraintSet set = simulateConstraintData(model, truth, o, rng);
  const std::vector<int> candidates = defaultFreeParameters(model);
  EXPECT_FALSE(analyzeConstraintIdentifiability(model, set, candidates, {}).length_reference);
  set.plane_relations.push_back({PlaneRelation::Kind::kAngle, 0, 1, 0.5, 1e-4, ""});
  EXPECT_FALSE(analyzeConstraintIdentifiability(model, set, candidates, {}).length_reference);
  set.plane_relations.push_back({PlaneRelation::Kind::kDistance, 0, 2, 40.0, 0.05, ""});
  validateConstraintSet(set, model);
  const ConstraintIdentifiability a = analyzeConstraintIdentifiability(model, set, candidates, {});
  EXPECT_TRUE(a.length_reference);
  EXPECT_TRUE(removedAsUnobservable(a, "base.y"));
  const ConsistencyReport r = constraintConsistency(model, set, truth);
  ASSERT_EQ(r.plane_relations.size(), 2u);
  EXPECT_LT(r.max_flatness_mm, 1e-9);
}

TEST(ConstraintIdentifiability, TheBasePoseActsLikeTheSocketCentres) {
  const KinematicModel model = builtinModel("irb140");
  Random rng(4);
  SocketSimulationOptions o;
  o.positions = 2;
  o.configurations_per_socket = 10;
  o.contact_noise_mm = 0.2;  // inconsistent groups: the rotation directions are projected out
  const ConstraintSet set = simulateConstraintData(model, drawParameterErrors(model, {}, rng), o, rng);
  const ConstraintIdentifiability a =
      analyzeConstraintIdentifiability(model, set, defaultFreeParameters(model), {});
  for (const char* name : {"base.x", "base.y", "base.z", "base.rx", "base.ry", "base.rz"}) {
    EXPECT_TRUE(removedAsUnobservable(a, name)) << name;
  }
  bool worded = false;
  for (const EliminationStep& s : a.analysis.steps) {
    worded = worded || s.explanation.rfind("base.x acts like the socket centres", 0) == 0;
  }
  EXPECT_TRUE(worded);
  // One fixed point constrains less than a tracker point: 3 (N - 1) equations per group.
  EXPECT_EQ(a.equations, 4 * 3 * 9 + 2);
}

TEST(ConstraintCalibration, OutlierPassSetsAsideAGrossConfiguration) {
  const KinematicModel model = builtinModel("panda");
  Random rng(8);
  const Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 0.001}, rng);
  SocketSimulationOptions o;
  o.positions = 3;
  o.configurations_per_socket = 12;
  o.contact_noise_mm = 0.02;
  ConstraintSet set = simulateConstraintData(model, truth, o, rng);
  set.groups[1].configurations[3][3] += 0.02;  // a joint misread by 1.1 deg
  const Eigen::VectorXd start = constraintClosedFormStart(model, set);
  const ConstraintIdentifiability a =
      analyzeConstraintIdentifiability(model, set, defaultFreeParameters(model), {}, start);
  ConstraintCalibrationOptions solver;
  solver.outlier_factor = 5.0;
  const ConstraintCalibrationResult r =
      calibrateConstraints(model, set, a.analysis.identifiable, solver, start);
  ASSERT_TRUE(r.usable()) << r.message;
  ASSERT_EQ(r.outliers.size(), 1u);
  EXPECT_NE(r.outliers[0].find(set.groups[1].name), std::string::npos);
  EXPECT_LT(constraintConsistency(model, r.fitted, r.error).mean_mm, 0.05);
}

}  // namespace
}  // namespace kincal
