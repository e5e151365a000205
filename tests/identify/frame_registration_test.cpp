// Rigid registration of point sets, the world and tool frames in closed form, and what they do
// for Levenberg-Marquardt when the tracker stands 6 m away and turned round.
#include "kincal/identify/frame_registration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/campaign/simulation.hpp"

namespace kincal {
namespace {

Eigen::Matrix3d randomRotation(Random& rng) {
  Eigen::Quaterniond q(rng.gaussian(), rng.gaussian(), rng.gaussian(), rng.gaussian());
  return q.normalized().toRotationMatrix();
}

std::vector<Eigen::Vector3d> randomPoints(Random& rng, int count, double spread_mm) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    points.emplace_back(rng.uniform(-spread_mm, spread_mm), rng.uniform(-spread_mm, spread_mm),
                        rng.uniform(-spread_mm, spread_mm));
  }
  return points;
}

std::vector<Eigen::Vector3d> transformed(const Eigen::Isometry3d& T,
                                         const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& p : points) out.push_back(T * p);
  return out;
}

double rotationDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

TEST(RegisterPointSets, RecoversARigidTransform) {
  Random rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = trial == 0 ? Eigen::Matrix3d(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()))
                            : randomRotation(rng);
    T.translation() = Eigen::Vector3d(rng.uniform(-6000, 6000), rng.uniform(-6000, 6000),
                                      rng.uniform(-2000, 2000));
    const std::vector<Eigen::Vector3d> model = randomPoints(rng, 4 + trial, 800);
    const Eigen::Isometry3d found = registerPointSets(model, transformed(T, model));
    EXPECT_LT(rotationDistance(found.linear(), T.linear()), 1e-12) << "trial " << trial;
    EXPECT_LT((found.translation() - T.translation()).norm(), 1e-8) << "trial " << trial;
  }
}

TEST(RegisterPointSets, CoplanarPointsAndMirrorImagesGiveProperRotations) {
  Random rng(2);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = randomRotation(rng);
  T.translation() = Eigen::Vector3d(100, -200, 300);
  std::vector<Eigen::Vector3d> plane = randomPoints(rng, 10, 500);
  for (Eigen::Vector3d& p : plane) p.z() = 0.0;
  const Eigen::Isometry3d found = registerPointSets(plane, transformed(T, plane));
  EXPECT_NEAR(found.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT(rotationDistance(found.linear(), T.linear()), 1e-12);

  // A mirror image has no rigid fit; the best proper rotation is returned, not the reflection.
  const std::vector<Eigen::Vector3d> model = randomPoints(rng, 10, 500);
  std::vector<Eigen::Vector3d> mirrored = model;
  for (Eigen::Vector3d& p : mirrored) p.x() = -p.x();
  const Eigen::Isometry3d best = registerPointSets(model, mirrored);
  EXPECT_NEAR(best.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT((best.linear() * best.linear().transpose() - Eigen::Matrix3d::Identity()).norm(),
            1e-12);
}

TEST(RegisterPointSets, WeightsAndBadInput) {
  Random rng(3);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = randomRotation(rng);
  T.translation() = Eigen::Vector3d(1, 2, 3);
  const std::vector<Eigen::Vector3d> model = randomPoints(rng, 8, 500);
  std::vector<Eigen::Vector3d> measured = transformed(T, model);
  measured[3] += Eigen::Vector3d(50, -40, 30);  // an outlier, weighted out
  std::vector<double> weights(8, 2.0);
  weights[3] = 0.0;
  const Eigen::Isometry3d found = registerPointSets(model, measured, weights);
  EXPECT_LT(rotationDistance(found.linear(), T.linear()), 1e-12);
  EXPECT_LT((found.translation() - T.translation()).norm(), 1e-9);
  EXPECT_GT((registerPointSets(model, measured).translation() - T.translation()).norm(), 1e-3);

  const std::vector<Eigen::Vector3d> two(model.begin(), model.begin() + 2);
  EXPECT_THROW(registerPointSets(two, two), InputError);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 5; ++i) line.emplace_back(10.0 * i, 20.0 * i, -5.0 * i);
  EXPECT_THROW(registerPointSets(line, transformed(T, line)), InputError);
  const std::vector<Eigen::Vector3d> same(5, Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(registerPointSets(same, same), InputError);
  EXPECT_THROW(registerPointSets(model, two), InputError);
  weights[0] = -1.0;
  EXPECT_THROW(registerPointSets(model, measured, weights), InputError);
  try {
    registerPointSets(line, line);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos);
  }
}

// A model whose base row turns in the order `a`, `b`, `c`.
KinematicModel withBaseOrder(Axis a, Axis b, Axis c) {
  KinematicModel model = builtinModel("irb140");
  const Axis axes[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) model.chain[static_cast<size_t>(3 + k)].axis = axes[k];
  return model;
}

TEST(WorldFrame, ComposesIntoTheBaseRowForEveryRotationOrder) {
  Random rng(4);
  const Axis orders[6][3] = {{Axis::kX, Axis::kY, Axis::kZ}, {Axis::kX, Axis::kZ, Axis::kY},
                             {Axis::kY, Axis::kX, Axis::kZ}, {Axis::kY, Axis::kZ, Axis::kX},
                             {Axis::kZ, Axis::kX, Axis::kY}, {Axis::kZ, Axis::kY, Axis::kX}};
  for (const auto& order : orders) {
    const KinematicModel model = withBaseOrder(order[0], order[1], order[2]);
    std::vector<Eigen::Matrix3d> rotations = {
        Eigen::Matrix3d(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ())),
        Eigen::Matrix3d::Identity()};
    for (int i = 0; i < 10; ++i) rotations.push_back(randomRotation(rng));
    // Gimbal lock: the middle rotation at +-90 deg.
    const Eigen::Vector3d middle_axis = Eigen::Vector3d::Unit(static_cast<int>(order[1]));
    rotations.push_back(Eigen::Matrix3d(Eigen::AngleAxisd(0.5 * kPi, middle_axis)));
    const Eigen::Vector3d first_axis = Eigen::Vector3d::Unit(static_cast<int>(order[0]));
    rotations.push_back(Eigen::Matrix3d(Eigen::AngleAxisd(0.3, first_axis) *
                                        Eigen::AngleAxisd(-0.5 * kPi, middle_axis)));
    for (const Eigen::Matrix3d& R : rotations) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = R;
      T.translation() = Eigen::Vector3d(6000, -1500, 250);
      const KinematicModel moved = withWorldFrame(model, T);
      EXPECT_LT((baseRowTransform(moved).matrix() - T.matrix()).norm(), 1e-9);
      EXPECT_LE(std::abs(moved.chain[4].nominal), 0.5 * kPi + 1e-12);
      // The rest of the chain is untouched: FK moves by T exactly.
      const Eigen::VectorXd q = Eigen::VectorXd::Constant(6, 0.3);
      const Eigen::Isometry3d before = forwardKinematics(model, q);
      const Eigen::Isometry3d after = forwardKinematics(moved, q);
      EXPECT_LT((after.matrix() - (T * before).matrix()).norm(), 1e-8);
    }
  }
}

TEST(WorldFrame, ChecksTheModelStructure) {
  KinematicModel model = builtinModel("irb140");
  const KinematicModel tooled = withToolOffset(model, Eigen::Vector3d(10, 20, 30));
  const int n = parameterCount(model);
  EXPECT_DOUBLE_EQ(tooled.chain[static_cast<size_t>(n - 3)].nominal, 10);
  EXPECT_DOUBLE_EQ(tooled.chain[static_cast<size_t>(n - 1)].nominal, 30);

  KinematicModel rotated_first = model;
  std::swap(rotated_first.chain[2], rotated_first.chain[3]);  // Tx Ty Rx Tz Ry Rz
  try {
    withWorldFrame(rotated_first, Eigen::Isometry3d::Identity());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("base row Tx Ty Tz Rx Ry Rz"), std::string::npos) << what;
    EXPECT_NE(what.find("base.rx"), std::string::npos) << what;
  }
  KinematicModel twice_x = withBaseOrder(Axis::kX, Axis::kX, Axis::kZ);
  EXPECT_THROW(withWorldFrame(twice_x, Eigen::Isometry3d::Identity()), InputError);
  KinematicModel no_tool = model;
  no_tool.chain.pop_back();  // ends ... j6, tool.x, tool.y
  try {
    estimateWorldAndTool(no_tool, MeasurementSet());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tool row Tx Ty Tz"), std::string::npos) << e.what();
  }
}

TEST(EstimateWorldAndTool, IsExactForTheNominalRobot) {
  const KinematicModel nominal = builtinModel("irb140");
  Random rng(5);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = randomRotation(rng);
  T.translation() = Eigen::Vector3d(4000, 3000, -800);
  const Eigen::Vector3d tool(-30, 80, 210);
  const KinematicModel truth = withToolOffset(withWorldFrame(nominal, T), tool);
  const MeasurementSet data =
      simulateMeasurements(truth, Eigen::VectorXd::Zero(parameterCount(truth)),
                           randomConfigurations(nominal, 12, rng), NoiseModel::none(), rng);
  const FrameEstimate frames = estimateWorldAndTool(nominal, data);
  ASSERT_EQ(frames.status, FrameStatus::kConverged) << frames.message;
  EXPECT_LT(rotationDistance(frames.T_world_base.linear(), T.linear()), 1e-11);
  EXPECT_LT((frames.T_world_base.translation() - T.translation()).norm(), 1e-7);
  EXPECT_LT((frames.tool_offset_mm - tool).norm(), 1e-7);
  EXPECT_GT(frames.initial.rms_mm, 1000.0);
  EXPECT_LT(frames.final.max_mm, 1e-7);
  EXPECT_TRUE(frames.tool_estimated);
  const KinematicModel registered = withFrames(nominal, frames);
  for (int k = 0; k < 6; ++k) {
    EXPECT_DOUBLE_EQ(frames.base_row_values[k], registered.chain[static_cast<size_t>(k)].nominal);
  }

  // Tool known: one registration gives the world frame.
  FrameRegistrationOptions world_only;
  world_only.estimate_tool = false;
  const FrameEstimate world = estimateWorldAndTool(withToolOffset(nominal, tool), data, world_only);
  ASSERT_EQ(world.status, FrameStatus::kConverged);
  EXPECT_EQ(world.iterations, 1);
  EXPECT_FALSE(world.tool_estimated);
  EXPECT_LT(rotationDistance(world.T_world_base.linear(), T.linear()), 1e-11);
  EXPECT_LT(world.final.max_mm, 1e-7);

  const nlohmann::json j = toJson(frames, nominal);
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["base_row"].size(), 6u);
  EXPECT_EQ(j["base_row"][3]["name"], "base.rx");
  EXPECT_NE(frames.briefReport().find("tool offset"), std::string::npos);
}

TEST(EstimateWorldAndTool, SaysWhenThePosesCannotDetermineTheFrames) {
  const KinematicModel nominal = builtinModel("irb140");
  Random rng(6);
  const std::vector<Eigen::VectorXd> qs = randomConfigurations(nominal, 5, rng);
  // One configuration measured five times: one orientation of the flange, one point.
  const std::vector<Eigen::VectorXd> same(5, qs[0]);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(nominal));
  const MeasurementSet repeated =
      simulateMeasurements(nominal, zero, same, NoiseModel::none(), rng);
  EXPECT_EQ(estimateWorldAndTool(nominal, repeated).status, FrameStatus::kDegenerate);
  FrameRegistrationOptions world_only;
  world_only.estimate_tool = false;
  const FrameEstimate point = estimateWorldAndTool(nominal, repeated, world_only);
  EXPECT_EQ(point.status, FrameStatus::kDegenerate);
  EXPECT_NE(point.message.find("collinear"), std::string::npos) << point.message;

  const MeasurementSet two =
      simulateMeasurements(nominal, zero, {qs[0], qs[1]}, NoiseModel::none(), rng);
  const FrameEstimate few = estimateWorldAndTool(nominal, two);
  EXPECT_EQ(few.status, FrameStatus::kInvalidProblem);
  EXPECT_FALSE(few.usable());
  FrameRegistrationOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(bad.validate(), InputError);
}

struct TrackerCell {
  KinematicModel nominal = builtinModel("irb140");
  KinematicModel truth_model;
  Eigen::VectorXd truth;
  MeasurementSet data, validation;
};

// The true robot: irb140 with random paper-sized errors (+-1 mm, +-0.0005 rad), its base 6 m
// from the tracker and turned by `R`, its TCP 130 mm (in a random direction) away from the
// nominal tool offset. Measured exactly at 30 poses, validated at 200 others.
TrackerCell trackerCell(std::uint64_t seed, bool random_rotation) {
  TrackerCell cell;
  Random rng(seed);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d direction =
      Eigen::Vector3d(rng.gaussian(), rng.gaussian(), 0.2 * rng.gaussian()).normalized();
  T.translation() = 6000.0 * direction;
  T.linear() = random_rotation ? randomRotation(rng)
                               : Eigen::Matrix3d(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()));
  const int n = parameterCount(cell.nominal);
  const Eigen::Vector3d tool_nominal(cell.nominal.chain[static_cast<size_t>(n - 3)].nominal,
                                     cell.nominal.chain[static_cast<size_t>(n - 2)].nominal,
                                     cell.nominal.chain[static_cast<size_t>(n - 1)].nominal);
  const Eigen::Vector3d tool_direction =
      Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
  cell.truth_model =
      withToolOffset(withWorldFrame(cell.nominal, T), tool_nominal + 130.0 * tool_direction);
  cell.truth = drawParameterErrors(cell.nominal, {}, rng);
  cell.data =
      simulateMeasurements(cell.truth_model, cell.truth,
                           randomConfigurations(cell.nominal, 30, rng), NoiseModel::none(), rng);
  cell.validation =
      simulateMeasurements(cell.truth_model, cell.truth,
                           randomConfigurations(cell.nominal, 200, rng), NoiseModel::none(), rng);
  return cell;
}

struct Outcome {
  SolverStatus status = SolverStatus::kInvalidProblem;
  ErrorStatistics fit;         // against the measurements
  ErrorStatistics validation;  // against the true robot

  // The solver stopped at the exact solution. On exact data it sometimes ends with kNoProgress
  // there instead of kConverged: |b| is at rounding level (1e-12 mm), no step can lower it,
  // and the damping runs up to its limit. That is counted as reaching the solution, separately.
  bool reachedSolution() const {
    return status == SolverStatus::kConverged ||
           (status == SolverStatus::kNoProgress && fit.rms_mm < 1e-9);
  }
};

Outcome calibrateFrom(const KinematicModel& start, const TrackerCell& cell) {
  const IdentifiabilityResult analysis =
      analyzeIdentifiability(start, identificationJacobian(start, configurations(cell.data)),
                             defaultFreeParameters(start), {});
  const CalibrationResult fit = calibrate(start, cell.data, analysis.identifiable, {});
  Outcome out;
  out.status = fit.status;
  out.fit = fit.final;
  out.validation = positionErrors(start, fit.error, cell.validation);
  return out;
}

// Measured (seeds 1..20): with the registration, 20 of 20 reach the true robot, validation error
// below 1e-11 mm, for both the 180 deg turn and a random rotation (19 of the 20 random-rotation
// runs end kConverged, one kNoProgress at |b| ~ 1e-12 mm); the registration takes 8-15
// alternations and leaves 0.9-2.2 mm RMS for Levenberg-Marquardt. Without it, from the identity
// frame and the nominal tool, 13 of 20 (180 deg about z) and 15 of 20 (random rotation) fail,
// with validation errors of 7.8 mm to 1.9 m; the others do converge: j1.theta and the base
// translations can swing the robot round when the poses happen to lead them there.
class TrackerSetUp : public ::testing::TestWithParam<bool> {};

TEST_P(TrackerSetUp, RegistrationMakesLevenbergMarquardtConvergeFromAnyFrame) {
  const bool random_rotation = GetParam();
  int with_solved = 0;
  int with_converged = 0;
  int without_failed = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const TrackerCell cell = trackerCell(seed, random_rotation);
    const FrameEstimate frames = estimateWorldAndTool(cell.nominal, cell.data);
    ASSERT_TRUE(frames.usable()) << "seed " << seed << ": " << frames.message;
    EXPECT_EQ(frames.status, FrameStatus::kConverged) << "seed " << seed;
    EXPECT_LT(frames.final.rms_mm, 5.0) << "seed " << seed;
    const Outcome with = calibrateFrom(withFrames(cell.nominal, frames), cell);
    EXPECT_TRUE(with.reachedSolution()) << "seed " << seed << ": " << statusName(with.status);
    EXPECT_LT(with.validation.max_mm, 1e-6) << "seed " << seed;
    if (with.reachedSolution() && with.validation.max_mm < 1e-6) ++with_solved;
    if (with.status == SolverStatus::kConverged) ++with_converged;
    const Outcome without = calibrateFrom(cell.nominal, cell);
    const bool failed = !without.reachedSolution() || without.validation.max_mm > 1e-6;
    if (failed) {
      ++without_failed;
      EXPECT_GT(without.validation.max_mm, 1.0) << "seed " << seed;
    }
  }
  RecordProperty("with_registration_solved", with_solved);
  RecordProperty("with_registration_status_converged", with_converged);
  RecordProperty("without_registration_failed", without_failed);
  EXPECT_EQ(with_solved, 20);
  EXPECT_GE(with_converged, 18);
  EXPECT_GE(without_failed, 10);
}

INSTANTIATE_TEST_SUITE_P(Rotations, TrackerSetUp, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& rotation) {
                           return std::string(rotation.param ? "RandomRotation" : "HalfTurnAboutZ");
                         });

}  // namespace
}  // namespace kincal
