// Inverse kinematics against ground truth: targets made by forward kinematics of known joint
// values, on the built-in robots and random chains.
#include "kincal/deploy/inverse_kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "kincal/io/builtin_models.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/campaign/simulation.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

IkTarget poseOf(const KinematicModel& model, const Eigen::VectorXd& q, bool with_orientation) {
  const Eigen::Isometry3d T = forwardKinematics(model, q);
  IkTarget target;
  target.position_mm = T.translation();
  if (with_orientation) target.orientation = T.linear();
  return target;
}

Eigen::VectorXd clampToLimits(const KinematicModel& model, Eigen::VectorXd q) {
  for (int j = 0; j < q.size(); ++j) {
    q[j] = std::clamp(q[j], model.joints[static_cast<size_t>(j)].lower,
                      model.joints[static_cast<size_t>(j)].upper);
  }
  return q;
}

/// Residuals measured here, independently of the solver's own report.
void expectReaches(const KinematicModel& model, const IkTarget& target, const IkResult& r,
                   double tolerance_mm, double tolerance_rad) {
  const Eigen::Isometry3d T = forwardKinematics(model, r.q);
  EXPECT_LT((T.translation() - target.position_mm).norm(), tolerance_mm) << r.message;
  EXPECT_NEAR(r.position_residual_mm, (T.translation() - target.position_mm).norm(), 1e-12);
  if (target.orientation) {
    EXPECT_LT(orientationError(*target.orientation, T.linear()).norm(), tolerance_rad) << r.message;
  } else {
    EXPECT_EQ(r.orientation_residual_rad, 0.0);
  }
}

class BuiltinIk : public ::testing::TestWithParam<std::string> {};

// Start within 0.3 rad per joint of a random configuration: the solver must land on the target.
TEST_P(BuiltinIk, RandomReachableFullPoseTargetsConvergeBelowANanometre) {
  const KinematicModel model = builtinModel(GetParam());
  Random rng(2024);
  const std::vector<Eigen::VectorXd> goals = randomConfigurations(model, 200, rng);
  int worst_iterations = 0;
  for (const Eigen::VectorXd& goal : goals) {
    Eigen::VectorXd start = goal;
    for (int j = 0; j < start.size(); ++j) start[j] += rng.uniform(-0.3, 0.3);
    start = clampToLimits(model, start);
    const IkTarget target = poseOf(model, goal, true);
    const IkResult r = solveInverseKinematics(model, target, start);
    ASSERT_EQ(r.status, IkStatus::kConverged) << r.message;
    expectReaches(model, target, r, 1e-9, 1e-11);
    EXPECT_TRUE(withinLimits(model, r.q));
    worst_iterations = std::max(worst_iterations, r.iterations);
  }
  EXPECT_LT(worst_iterations, 60);
}

TEST_P(BuiltinIk, RandomReachablePositionTargetsConvergeBelowANanometre) {
  const KinematicModel model = builtinModel(GetParam());
  Random rng(77);
  for (const Eigen::VectorXd& goal : randomConfigurations(model, 200, rng)) {
    Eigen::VectorXd start = goal;
    for (int j = 0; j < start.size(); ++j) start[j] += rng.uniform(-0.3, 0.3);
    start = clampToLimits(model, start);
    const IkTarget target = poseOf(model, goal, false);
    const IkResult r = solveInverseKinematics(model, target, start);
    ASSERT_EQ(r.status, IkStatus::kConverged) << r.message;
    expectReaches(model, target, r, 1e-9, 0.0);
  }
}

// From an unrelated start the solver may find another branch or give up, but whatever it says
// must be true: converged means on target, anything else has a message.
TEST_P(BuiltinIk, FromAnUnrelatedStartTheStatusTellsTheTruth) {
  const KinematicModel model = builtinModel(GetParam());
  Random rng(5);
  const std::vector<Eigen::VectorXd> goals = randomConfigurations(model, 100, rng);
  const std::vector<Eigen::VectorXd> starts = randomConfigurations(model, 100, rng);
  int converged = 0;
  for (size_t i = 0; i < goals.size(); ++i) {
    const IkTarget target = poseOf(model, goals[i], true);
    const IkResult r = solveInverseKinematics(model, target, starts[i]);
    EXPECT_TRUE(r.q.allFinite());
    EXPECT_TRUE(withinLimits(model, r.q));
    EXPECT_FALSE(r.message.empty());
    if (r.converged()) {
      ++converged;
      expectReaches(model, target, r, 1e-9, 1e-11);
    } else {
      EXPECT_TRUE(r.position_residual_mm > 1e-10 || r.orientation_residual_rad > 1e-12)
          << r.message;
    }
  }
  // Measured: 78, 75 and 88 of 100 for irb140-paper, irb140 and iiwa14 (within joint limits).
  EXPECT_GE(converged, 65) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Models, BuiltinIk, ::testing::Values("irb140-paper", "irb140", "iiwa14"),
                         [](const auto& param_info) {
                           std::string name = param_info.param;
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

TEST(InverseKinematics, WorksOnRandomChainsWithPrismaticJoints) {
  Random rng(31);
  int tried = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const KinematicModel model = testing::randomModel(rng, 6, true);
    const Eigen::VectorXd goal = randomConfigurations(model, 1, rng).front();
    Eigen::VectorXd start = goal;
    for (int j = 0; j < start.size(); ++j) {
      const bool rev = model.joints[static_cast<size_t>(j)].type == JointType::kRevolute;
      start[j] += rev ? rng.uniform(-0.1, 0.1) : rng.uniform(-10.0, 10.0);
    }
    IkOptions options;
    options.limits = JointLimitPolicy::kIgnore;
    const IkTarget target = poseOf(model, goal, false);
    const IkResult r = solveInverseKinematics(model, target, start, options);
    ++tried;
    ASSERT_EQ(r.status, IkStatus::kConverged) << r.message;
    expectReaches(model, target, r, 1e-9, 0.0);
  }
  EXPECT_EQ(tried, 20);
}

TEST(InverseKinematics, AStartOnTheTargetNeedsNoIteration) {
  const KinematicModel model = builtinModel("irb140");
  Eigen::VectorXd q(6);
  q << 0.1, 0.2, -0.3, 0.4, 0.5, -0.6;
  const IkResult r = solveInverseKinematics(model, poseOf(model, q, true), q);
  EXPECT_EQ(r.status, IkStatus::kConverged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.q, q);
}

// A redundant problem has many solutions; damped least-squares steps take the one nearest the
// start. The start moved by `delta` is a solution, so the one found is no farther.
TEST(InverseKinematics, RedundantSolutionsStayNearTheStart) {
  struct Case {
    const char* model;
    bool orientation;
  };
  for (const Case c : {Case{"iiwa14", true}, Case{"iiwa14", false}, Case{"irb140", false}}) {
    const KinematicModel model = builtinModel(c.model);
    Random rng(8);
    for (const Eigen::VectorXd& start : randomConfigurations(model, 50, rng)) {
      Eigen::VectorXd delta(start.size());
      for (int j = 0; j < delta.size(); ++j) delta[j] = rng.uniform(-0.01, 0.01);
      const Eigen::VectorXd goal = clampToLimits(model, start + delta);
      const IkTarget target = poseOf(model, goal, c.orientation);
      const IkResult r = solveInverseKinematics(model, target, start);
      ASSERT_EQ(r.status, IkStatus::kConverged) << c.model << ": " << r.message;
      EXPECT_LE((r.q - start).norm(), (goal - start).norm() * 1.001 + 1e-12)
          << c.model << (c.orientation ? " pose" : " position");
    }
  }
}

// The iiwa's elbow can swing about the shoulder-wrist line without moving the flange: starts
// that differ only in the elbow stay different.
TEST(InverseKinematics, TheIiwaElbowStaysWhereItStarted) {
  const KinematicModel model = builtinModel("iiwa14");
  Eigen::VectorXd goal(7);
  goal << 0.3, 0.6, 0.0, -1.2, 0.2, 0.8, 0.1;
  const IkTarget target = poseOf(model, goal, true);
  Eigen::VectorXd start_a = goal;
  start_a[2] += 0.02;
  Eigen::VectorXd start_b = goal;
  start_b[2] -= 0.02;
  const IkResult a = solveInverseKinematics(model, target, start_a);
  const IkResult b = solveInverseKinematics(model, target, start_b);
  ASSERT_TRUE(a.converged() && b.converged()) << a.message << " / " << b.message;
  EXPECT_GT(a.q[2] - b.q[2], 0.01);
  EXPECT_LT((a.q - start_a).norm(), 0.02);
  EXPECT_LT((b.q - start_b).norm(), 0.02);
}

// irb140: j2 has the upper limit 110 deg. A pose reached only with j2 = 115 deg.
class JointLimits : public ::testing::Test {
 protected:
  JointLimits() : model(builtinModel("irb140")), goal(6), start(6) {
    goal << 0.2, 115.0 * kDegToRad, -0.5, 0.3, 0.6, 0.1;
    start = goal;
    start[1] = 105.0 * kDegToRad;
    start[0] += 0.02;
  }
  KinematicModel model;
  Eigen::VectorXd goal, start;
};

TEST_F(JointLimits, ClampStopsAtTheLimitAndSaysWhich) {
  const IkResult r = solveInverseKinematics(model, poseOf(model, goal, true), start);
  EXPECT_EQ(r.status, IkStatus::kJointLimit) << r.message;
  EXPECT_TRUE(withinLimits(model, r.q));
  EXPECT_NEAR(r.q[1], 110.0 * kDegToRad, 1e-9);
  EXPECT_NE(r.message.find("upper limit of j2"), std::string::npos) << r.message;
  EXPECT_GT(r.position_residual_mm, 1e-3);
}

TEST_F(JointLimits, ReportFindsTheSolutionAndFlagsIt) {
  IkOptions options;
  options.limits = JointLimitPolicy::kReport;
  const IkResult r = solveInverseKinematics(model, poseOf(model, goal, true), start, options);
  EXPECT_EQ(r.status, IkStatus::kJointLimit) << r.message;
  EXPECT_LT(r.position_residual_mm, 1e-9);
  EXPECT_NEAR(r.q[1], goal[1], 1e-9);
  EXPECT_NE(r.message.find("j2 = 115 deg, beyond its upper limit 110 deg"), std::string::npos)
      << r.message;
}

TEST_F(JointLimits, IgnoreConverges) {
  IkOptions options;
  options.limits = JointLimitPolicy::kIgnore;
  const IkResult r = solveInverseKinematics(model, poseOf(model, goal, true), start, options);
  EXPECT_EQ(r.status, IkStatus::kConverged) << r.message;
  EXPECT_LT(r.position_residual_mm, 1e-9);
}

TEST_F(JointLimits, AStartBeyondALimitIsMovedOntoIt) {
  Eigen::VectorXd q = goal;
  q[1] = 100.0 * kDegToRad;
  Eigen::VectorXd beyond = q;
  beyond[1] = 112.0 * kDegToRad;
  const IkResult r = solveInverseKinematics(model, poseOf(model, q, true), beyond);
  EXPECT_EQ(r.status, IkStatus::kConverged) << r.message;
  EXPECT_NEAR(r.q[1], q[1], 1e-9);
  EXPECT_NE(r.message.find("moved onto them"), std::string::npos) << r.message;
}

TEST(InverseKinematics, AnUnreachableTargetIsNotConvergedWithAMessage) {
  const KinematicModel model = builtinModel("irb140");
  IkTarget target;
  target.position_mm = Eigen::Vector3d(3000.0, 0.0, 500.0);
  const IkResult r = solveInverseKinematics(model, target, Eigen::VectorXd::Zero(6));
  EXPECT_NE(r.status, IkStatus::kConverged);
  EXPECT_GT(r.position_residual_mm, 1000.0);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_NE(r.message.find("residual"), std::string::npos) << r.message;
  EXPECT_LE(r.iterations, IkOptions{}.max_iterations);
}

TEST(InverseKinematics, ParameterErrorsActLikeACorrectedModel) {
  const KinematicModel model = builtinModel("irb140");
  Random rng(3);
  const Eigen::VectorXd error = drawParameterErrors(model, {}, rng);
  const KinematicModel corrected = withCorrections(model, error);
  const Eigen::VectorXd q = randomConfigurations(model, 1, rng).front();
  const IkTarget target = poseOf(model, q, true);
  const IkResult a = solveInverseKinematics(model, target, q, {}, error);
  const IkResult b = solveInverseKinematics(corrected, target, q);
  ASSERT_TRUE(a.converged() && b.converged());
  EXPECT_LT((a.q - b.q).norm(), 1e-9);
  EXPECT_LT((forwardKinematics(model, a.q, error).translation() - target.position_mm).norm(), 1e-9);
}

TEST(InverseKinematics, JointJacobianMatchesFiniteDifferences) {
  for (const char* name : {"irb140", "iiwa14"}) {
    const KinematicModel model = builtinModel(name);
    Random rng(12);
    const Eigen::VectorXd error = drawParameterErrors(model, {}, rng);
    const Eigen::VectorXd q = randomConfigurations(model, 1, rng).front();
    Eigen::MatrixXd J;
    const Eigen::Isometry3d T = jointJacobian(model, q, error, true, &J);
    ASSERT_EQ(J.rows(), 6);
    ASSERT_EQ(J.cols(), jointCount(model));
    const double h = 1e-6;
    for (int j = 0; j < jointCount(model); ++j) {
      Eigen::VectorXd plus = q, minus = q;
      plus[j] += h;
      minus[j] -= h;
      const Eigen::Isometry3d Tp = forwardKinematics(model, plus, error);
      const Eigen::Isometry3d Tm = forwardKinematics(model, minus, error);
      const Eigen::Vector3d dp = (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::Vector3d dw = orientationError(Tp.linear(), Tm.linear()) / (2 * h);
      EXPECT_LT((dp - J.block<3, 1>(0, j)).norm(), 1e-5) << name << " joint " << j;
      EXPECT_LT((dw - J.block<3, 1>(3, j)).norm(), 1e-8) << name << " joint " << j;
    }
    EXPECT_LT((T.translation() - forwardKinematics(model, q, error).translation()).norm(), 1e-12);
    Eigen::MatrixXd Jp;
    jointJacobian(model, q, error, false, &Jp);
    EXPECT_EQ(Jp.rows(), 3);
    EXPECT_LT((Jp - J.topRows<3>()).norm(), 1e-12);
  }
}

TEST(Orientation, RollPitchYawRoundTripsAndFollowsTheConvention) {
  const Eigen::Matrix3d R = rotationFromRollPitchYaw(0.3, -0.4, 2.5);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_LT((R - expected).norm(), 1e-15);
  Random rng(4);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d rpy(rng.uniform(-kPi, kPi), rng.uniform(-kPi / 2, kPi / 2),
                              rng.uniform(-kPi, kPi));
    const Eigen::Vector3d back =
        rollPitchYawFromRotation(rotationFromRollPitchYaw(rpy[0], rpy[1], rpy[2]));
    EXPECT_LT((back - rpy).norm(), 1e-9);
  }
  // Gimbal lock: the angles differ, the rotation does not.
  const Eigen::Matrix3d locked = rotationFromRollPitchYaw(0.2, kPi / 2, 0.7);
  const Eigen::Vector3d a = rollPitchYawFromRotation(locked);
  EXPECT_LT((rotationFromRollPitchYaw(a[0], a[1], a[2]) - locked).norm(), 1e-9);
}

TEST(Orientation, ErrorIsTheRotationStillToMake) {
  const Eigen::Matrix3d R = rotationFromRollPitchYaw(0.1, 0.2, 0.3);
  const Eigen::Vector3d w(0.01, -0.02, 0.03);
  const Eigen::Matrix3d target = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * R;
  EXPECT_LT((orientationError(target, R) - w).norm(), 1e-15);
  EXPECT_LT(orientationError(R, R).norm(), 1e-15);
  // Near a half turn the angle is still right.
  const Eigen::Matrix3d half =
      Eigen::AngleAxisd(kPi - 1e-9, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(orientationError(half, Eigen::Matrix3d::Identity()).norm(), kPi - 1e-9, 1e-9);
}

TEST(InverseKinematics, BadArgumentsAreInputErrors) {
  const KinematicModel model = builtinModel("irb140");
  IkTarget target;
  target.position_mm = Eigen::Vector3d(500, 0, 500);
  EXPECT_THROW(solveInverseKinematics(model, target, Eigen::VectorXd::Zero(5)), InputError);
  EXPECT_THROW(
      solveInverseKinematics(model, target, Eigen::VectorXd::Zero(6), {}, Eigen::VectorXd::Zero(3)),
      InputError);
  Eigen::VectorXd nan_start = Eigen::VectorXd::Zero(6);
  nan_start[2] = std::nan("");
  EXPECT_THROW(solveInverseKinematics(model, target, nan_start), InputError);
  IkTarget bad_rotation = target;
  bad_rotation.orientation = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_THROW(solveInverseKinematics(model, bad_rotation, Eigen::VectorXd::Zero(6)), InputError);
  IkOptions options;
  options.mu0 = 0.0;
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.orientation_weight_mm_per_rad = -1;
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.max_iterations = 0;
  EXPECT_THROW(options.validate(), InputError);
  EXPECT_NO_THROW(IkOptions{}.validate());
  EXPECT_EQ(statusName(IkStatus::kJointLimit), "joint_limit");
}

}  // namespace
}  // namespace kincal
