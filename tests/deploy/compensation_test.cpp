// Compensation in simulation: a true robot with known parameter errors, a program written for the
// nominal model, and the joint values that make the true robot reach what the program meant.
#include "kincal/deploy/compensation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/error_statistics.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/campaign/simulation.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

/// A double as text that reads back as the same double.
std::string exactText(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

/// Smallest singular value of the joint Jacobian, position rows only or with the orientation
/// rows weighted as the solver weighs them (mm per rad).
double smallestSingularValue(const KinematicModel& model, const Eigen::VectorXd& q,
                             bool with_orientation) {
  Eigen::MatrixXd J;
  jointJacobian(model, q, Eigen::VectorXd(), with_orientation, &J);
  if (with_orientation) J.bottomRows<3>() *= IkOptions{}.orientation_weight_mm_per_rad;
  return Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues().minCoeff();
}

/// A robot program: random configurations such as a programmer picks, at least 5 deg from every
/// joint limit and away from singular configurations (the arm stretched, the wrist axes
/// aligned), where no compensation can be small.
std::vector<Eigen::VectorXd> programTargets(const KinematicModel& model, int count, Random& rng) {
  std::vector<Eigen::VectorXd> targets;
  while (static_cast<int>(targets.size()) < count) {
    const Eigen::VectorXd q = randomConfigurations(model, 1, rng).front();
    bool clear = true;
    for (int j = 0; j < q.size(); ++j) {
      const Joint& joint = model.joints[static_cast<size_t>(j)];
      clear = clear && q[j] > joint.lower + 5 * kDegToRad && q[j] < joint.upper - 5 * kDegToRad;
    }
    if (!clear) continue;
    if (smallestSingularValue(model, q, false) < 150.0) continue;
    if (smallestSingularValue(model, q, true) < 30.0) continue;
    targets.push_back(q);
  }
  return targets;
}

/// Where the true robot's TCP ends up at each commanded configuration, against what the program
/// meant (the nominal model at the program's joint values).
struct TrueErrors {
  std::vector<double> position_mm;  ///< per target
  double max_orientation_rad = 0.0;
};

TrueErrors trueErrors(const KinematicModel& truth, const CompensationResult& r, bool commanded) {
  TrueErrors e;
  for (const CompensatedTarget& t : r.targets) {
    const Eigen::Isometry3d T = forwardKinematics(truth, commanded ? t.q_command : t.q_nominal);
    e.position_mm.push_back((T.translation() - t.intended_position_mm).norm());
    e.max_orientation_rad = std::max(e.max_orientation_rad,
                                     orientationError(t.intended_orientation, T.linear()).norm());
  }
  return e;
}

class TrueModel : public ::testing::TestWithParam<std::string> {};

// The true robot itself as the calibrated model: compensation must be exact.
TEST_P(TrueModel, CompensatedTrueRobotReachesTheIntendedPoints) {
  const KinematicModel model = builtinModel(GetParam());
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Random rng(seed);
    const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
    const KinematicModel truth = withCorrections(model, true_error);
    const std::vector<Eigen::VectorXd> program = programTargets(model, 100, rng);
    for (const CompensationMode mode : {CompensationMode::kAuto, CompensationMode::kPositionOnly}) {
      CompensationOptions options;
      options.mode = mode;
      const CompensationResult r = compensateJointTargets(model, truth, program, options);
      ASSERT_TRUE(r.ok()) << GetParam() << " seed " << seed << ": "
                          << r.targets[static_cast<size_t>(r.failed.front())].message;
      EXPECT_EQ(r.full_pose, mode == CompensationMode::kAuto);
      const ErrorStatistics before = statisticsOf(trueErrors(truth, r, false).position_mm);
      const TrueErrors after = trueErrors(truth, r, true);
      const ErrorStatistics after_stats = statisticsOf(after.position_mm);
      // Measured: uncompensated mean 1.8-2.7 mm, max 3.6-5.6 mm; compensated max below 1e-10 mm.
      EXPECT_GT(before.mean_mm, 1.0);
      EXPECT_GT(before.max_mm, 2.5);
      EXPECT_LT(after_stats.max_mm, 1e-6) << GetParam() << " seed " << seed;
      if (r.full_pose) {
        EXPECT_LT(after.max_orientation_rad, 1e-9);
      }
      EXPECT_NEAR(r.max_uncompensated_position_error_mm, before.max_mm, 1e-9);
      EXPECT_LT(r.max_position_residual_mm, 1e-9);
      // The joint changes are what calibration errors of 1 mm and 0.03 deg call for.
      EXPECT_LT(r.max_revolute_change_rad, 10 * kDegToRad);
      EXPECT_GT(r.max_revolute_change_rad, 0.0);
    }
  }
}

// Cartesian targets: the nominal inverse kinematics from a seed near the programmed joints, then
// the compensation, with and without a programmed orientation.
TEST_P(TrueModel, CartesianTargetsAreCompensatedFromTheirSeeds) {
  const KinematicModel model = builtinModel(GetParam());
  Random rng(17);
  const KinematicModel truth = withCorrections(model, drawParameterErrors(model, {}, rng));
  const std::vector<Eigen::VectorXd> program = programTargets(model, 50, rng);
  for (const bool with_orientation : {true, false}) {
    std::vector<CartesianTarget> targets;
    for (const Eigen::VectorXd& q : program) {
      const Eigen::Isometry3d T = forwardKinematics(model, q);
      CartesianTarget c;
      c.position_mm = T.translation();
      if (with_orientation) c.orientation = T.linear();
      c.seed = q;
      for (int j = 0; j < c.seed.size(); ++j) c.seed[j] += rng.uniform(-0.05, 0.05);
      targets.push_back(c);
    }
    const CompensationResult r =
        compensateCartesianTargets(model, truth, targets, Eigen::VectorXd(), {});
    ASSERT_TRUE(r.ok()) << r.targets[static_cast<size_t>(r.failed.front())].message;
    for (size_t i = 0; i < targets.size(); ++i) {
      const CompensatedTarget& t = r.targets[i];
      ASSERT_TRUE(t.nominal_ik.has_value());
      EXPECT_TRUE(t.nominal_ik->converged());
      // The nominal solution reaches the programmed point; with the orientation given on a
      // 6-axis robot it is the programmed configuration itself.
      EXPECT_LT((t.intended_position_mm - targets[i].position_mm).norm(), 1e-9);
      if (with_orientation && jointCount(model) == 6) {
        EXPECT_LT((t.q_nominal - program[i]).norm(), 1e-8);
      }
      const Eigen::Isometry3d T = forwardKinematics(truth, t.q_command);
      EXPECT_LT((T.translation() - targets[i].position_mm).norm(), 1e-6);
      // Without a programmed orientation the nominal solution's is kept (full pose, >= 6 axes).
      EXPECT_LT(orientationError(t.intended_orientation, T.linear()).norm(), 1e-9);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, TrueModel, ::testing::Values("irb140-paper", "irb140", "iiwa14"),
                         [](const auto& param_info) {
                           std::string name = param_info.param;
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

/// A calibration as a user runs it: 30 poses of the true robot measured with Gaussian noise,
/// the identifiable parameters, Levenberg-Marquardt.
struct Calibrated {
  KinematicModel truth;
  KinematicModel calibrated;
  CalibrationResult calibration;
};

Calibrated calibrateOnNoisyData(const KinematicModel& model, std::uint64_t seed) {
  Random rng(seed);
  const Eigen::VectorXd true_error = drawParameterErrors(model, {}, rng);
  const MeasurementSet fit = simulateMeasurements(
      model, true_error, randomConfigurations(model, 30, rng), NoiseModel::gaussian(0.05), rng);
  const Eigen::MatrixXd J = identificationJacobian(model, configurations(fit), Rows::kPosition);
  const IdentifiabilityResult analysis =
      analyzeIdentifiability(model, J, defaultFreeParameters(model), {});
  Calibrated c;
  c.calibration = calibrate(model, fit, analysis.identifiable, {});
  c.truth = withCorrections(model, true_error);
  c.calibrated = withCorrections(model, c.calibration.error);
  return c;
}

struct NoisyCase {
  const char* model;
  CompensationMode mode;
};

class CalibratedModel : public ::testing::TestWithParam<NoisyCase> {};

// With a calibrated model, compensation can be as good as the model: the true robot's error after
// compensation is the calibrated model's own prediction error on the same targets (its
// validation accuracy), not the nominal model's.
//
// Only irb140 (TCP off the flange axis) is compensated in full pose here: on irb140-paper and
// iiwa14 the TCP lies on the last axis, position measurements say nothing of that axis' angle
// offset, and the calibrations of this test leave it at values of order 1e11 rad, so those
// models' tool orientation is meaningless (and at that magnitude a joint cannot be resolved
// finer than about 1e-4 rad). Their position-only compensation is unaffected.
TEST_P(CalibratedModel, CompensatedErrorFallsToTheCalibrationAccuracy) {
  const NoisyCase c = GetParam();
  const KinematicModel model = builtinModel(c.model);
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 10 && compared < 3; ++seed) {
    const Calibrated cal = calibrateOnNoisyData(model, seed);
    // Some of these calibrations end without a usable result (the runaway last-axis offset);
    // compare on the first three that give one.
    if (!cal.calibration.usable()) continue;
    ++compared;
    Random rng(100 + seed);
    const std::vector<Eigen::VectorXd> program = programTargets(model, 100, rng);
    CompensationOptions options;
    options.mode = c.mode;
    const CompensationResult r = compensateJointTargets(model, cal.calibrated, program, options);
    ASSERT_TRUE(r.ok()) << c.model << " seed " << seed << ": "
                        << r.targets[static_cast<size_t>(r.failed.front())].message;

    // The calibrated model's validation accuracy on the program's own configurations.
    MeasurementSet true_positions;
    for (const Eigen::VectorXd& q : program) {
      Measurement m;
      m.q = q;
      m.p_world_tcp_mm = forwardKinematics(cal.truth, q).translation();
      true_positions.measurements.push_back(m);
    }
    const ErrorStatistics accuracy = positionErrors(model, cal.calibration.error, true_positions);
    const ErrorStatistics uncompensated = statisticsOf(trueErrors(cal.truth, r, false).position_mm);
    const ErrorStatistics compensated = statisticsOf(trueErrors(cal.truth, r, true).position_mm);
    std::cout << c.model << (r.full_pose ? " full pose" : " position only") << " seed " << seed
              << ": uncompensated mean " << uncompensated.mean_mm << " max " << uncompensated.max_mm
              << " mm; compensated mean " << compensated.mean_mm << " max " << compensated.max_mm
              << " mm; calibrated model accuracy mean " << accuracy.mean_mm << " max "
              << accuracy.max_mm << " mm\n";
    // Measured (seeds 1-3 and the first usable ones): uncompensated mean 2.0-2.4 mm; compensated
    // mean 0.044-0.070 mm, within 0.2 % of the calibrated model's own accuracy (mean and max).
    EXPECT_GT(uncompensated.mean_mm, 1.0);
    EXPECT_LT(compensated.mean_mm, 0.1);
    EXPECT_NEAR(compensated.mean_mm / accuracy.mean_mm, 1.0, 0.1);
    EXPECT_NEAR(compensated.rms_mm / accuracy.rms_mm, 1.0, 0.1);
    EXPECT_NEAR(compensated.max_mm / accuracy.max_mm, 1.0, 0.1);
  }
  EXPECT_EQ(compared, 3) << "fewer than 3 of 10 calibrations were usable";
}

INSTANTIATE_TEST_SUITE_P(
    Noisy, CalibratedModel,
    ::testing::Values(NoisyCase{"irb140", CompensationMode::kAuto},
                      NoisyCase{"irb140", CompensationMode::kPositionOnly},
                      NoisyCase{"irb140-paper", CompensationMode::kPositionOnly},
                      NoisyCase{"iiwa14", CompensationMode::kPositionOnly}),
    [](const auto& param_info) {
      std::string name = param_info.param.model;
      for (char& ch : name) {
        if (ch == '-') ch = '_';
      }
      return name + (param_info.param.mode == CompensationMode::kAuto ? "_auto" : "_position");
    });

// A calibrated model that differs from the nominal one only by an offset of j2: the commanded
// j2 is the programmed one minus that offset, and nothing else moves.
class SingleOffset : public ::testing::Test {
 protected:
  SingleOffset() : model(builtinModel("irb140")), calibrated(model) {
    const int k = findParameter(model, "j2.theta");
    Eigen::VectorXd error = Eigen::VectorXd::Zero(parameterCount(model));
    error[k] = 0.01;
    calibrated = withCorrections(model, error);
  }
  KinematicModel model;
  KinematicModel calibrated;
};

TEST_F(SingleOffset, TheCommandTakesTheOffsetOff) {
  Eigen::VectorXd q(6);
  q << 0.3, 0.4, -0.9, 0.5, 0.7, -0.2;
  const CompensationResult r = compensateJointTargets(model, calibrated, {q}, {});
  ASSERT_TRUE(r.ok()) << r.targets[0].message;
  Eigen::VectorXd expected = q;
  expected[1] -= 0.01;
  EXPECT_LT((r.targets[0].q_command - expected).norm(), 1e-10);
  EXPECT_NEAR(r.targets[0].joint_change[1], -0.01, 1e-10);
  EXPECT_NEAR(r.max_revolute_change_rad, 0.01, 1e-10);
  EXPECT_GT(r.targets[0].uncompensated_position_error_mm, 1.0);
  EXPECT_EQ(statusName(r.targets[0].status), "compensated");
}

TEST_F(SingleOffset, ACommandBeyondAJointLimitFailsAndSaysSo) {
  Eigen::VectorXd q(6);
  q << 0.3, -90.0 * kDegToRad, -0.9, 0.5, 0.7, -0.2;  // j2 on its lower limit
  Eigen::VectorXd fine = q;
  fine[1] = 0.4;
  const CompensationResult r = compensateJointTargets(model, calibrated, {fine, q}, {});
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.failed, std::vector<int>{1});
  const CompensatedTarget& t = r.targets[1];
  EXPECT_EQ(t.status, TargetStatus::kJointLimit);
  EXPECT_NE(t.message.find("j2"), std::string::npos) << t.message;
  EXPECT_TRUE(withinLimits(model, t.q_command));
  EXPECT_TRUE(r.targets[0].ok());
  // The summary covers the targets that are ok.
  EXPECT_NEAR(r.max_revolute_change_rad, 0.01, 1e-9);
}

TEST_F(SingleOffset, PositionOnlyMayUseTheOtherJoints) {
  Eigen::VectorXd q(6);
  q << 0.3, -90.0 * kDegToRad, -0.9, 0.5, 0.7, -0.2;
  CompensationOptions options;
  options.mode = CompensationMode::kPositionOnly;
  const CompensationResult r = compensateJointTargets(model, calibrated, {q}, options);
  ASSERT_TRUE(r.ok()) << r.targets[0].message;
  EXPECT_FALSE(r.full_pose);
  EXPECT_LT(r.targets[0].position_residual_mm, 1e-9);
  EXPECT_GT(r.targets[0].orientation_residual_rad, 1e-4);  // the tool tilts a little instead
}

TEST(Compensation, ALargeChangeIsRefusedUnlessAllowed) {
  const KinematicModel model = builtinModel("irb140");
  Eigen::VectorXd error = Eigen::VectorXd::Zero(parameterCount(model));
  error[findParameter(model, "j1.theta")] = 0.3;  // 17 deg: not a calibration result
  const KinematicModel other = withCorrections(model, error);
  Eigen::VectorXd q(6);
  q << 0.3, 0.4, -0.9, 0.5, 0.7, -0.2;
  CompensationResult r = compensateJointTargets(model, other, {q}, {});
  ASSERT_EQ(r.failed, std::vector<int>{0});
  EXPECT_EQ(r.targets[0].status, TargetStatus::kLargeChange);
  EXPECT_NE(r.targets[0].message.find("j1 -17.19 deg"), std::string::npos) << r.targets[0].message;
  CompensationOptions options;
  options.max_revolute_change_rad = 20 * kDegToRad;
  r = compensateJointTargets(model, other, {q}, options);
  EXPECT_TRUE(r.ok()) << r.targets[0].message;
  EXPECT_NEAR(r.targets[0].joint_change[0], -0.3, 1e-9);
}

TEST(Compensation, NearTheWristSingularityFullPoseNeedsLargeWristMotions) {
  const KinematicModel model = builtinModel("irb140");
  Random rng(2);
  const KinematicModel truth = withCorrections(model, drawParameterErrors(model, {}, rng));
  Eigen::VectorXd q(6);
  q << 0.3, 0.4, -0.9, 0.5, 0.0005, -0.2;  // j5 = 0.03 deg: axes 4 and 6 aligned
  const CompensationResult full = compensateJointTargets(model, truth, {q}, {});
  EXPECT_EQ(full.targets[0].status, TargetStatus::kLargeChange) << full.targets[0].message;
  EXPECT_NE(full.targets[0].message.find("position-only"), std::string::npos);
  CompensationOptions options;
  options.mode = CompensationMode::kPositionOnly;
  const CompensationResult position = compensateJointTargets(model, truth, {q}, options);
  ASSERT_TRUE(position.ok()) << position.targets[0].message;
  EXPECT_LT(position.max_revolute_change_rad, 2 * kDegToRad);
}

TEST(Compensation, AnUnreachableCartesianTargetFailsOnTheNominalModel) {
  const KinematicModel model = builtinModel("irb140");
  CartesianTarget far;
  far.position_mm = Eigen::Vector3d(5000, 0, 0);
  CartesianTarget near_target;
  Eigen::VectorXd seed(6);
  seed << 0.3, 0.4, -0.9, 0.5, 0.7, -0.2;
  near_target.position_mm = forwardKinematics(model, seed).translation();
  const CompensationResult r =
      compensateCartesianTargets(model, model, {near_target, far}, seed, {});
  ASSERT_EQ(r.failed, std::vector<int>{1});
  EXPECT_EQ(r.targets[1].status, TargetStatus::kNominalUnreachable);
  EXPECT_NE(r.targets[1].message.find("nominal model"), std::string::npos);
  // The same model on both sides: nothing to compensate.
  EXPECT_LT(r.targets[0].joint_change.norm(), 1e-9);
}

TEST(Compensation, ModesFollowTheNumberOfJoints) {
  EXPECT_TRUE(compensatesOrientation(CompensationMode::kAuto, 6));
  EXPECT_TRUE(compensatesOrientation(CompensationMode::kAuto, 7));
  EXPECT_FALSE(compensatesOrientation(CompensationMode::kAuto, 5));
  EXPECT_FALSE(compensatesOrientation(CompensationMode::kPositionOnly, 7));
  EXPECT_TRUE(compensatesOrientation(CompensationMode::kFullPose, 3));
  // A 5-axis robot in auto mode compensates the position.
  Random rng(9);
  const KinematicModel five = testing::randomModel(rng, 5, false);
  const Eigen::VectorXd error = drawParameterErrors(five, {0.1, 0.0001}, rng);
  const Eigen::VectorXd q = randomConfigurations(five, 1, rng).front();
  CompensationOptions options;
  options.ik.limits = JointLimitPolicy::kIgnore;
  const CompensationResult r =
      compensateJointTargets(five, withCorrections(five, error), {q}, options);
  EXPECT_FALSE(r.full_pose);
  EXPECT_TRUE(r.ok()) << r.targets[0].message;
}

TEST(Compensation, BadArgumentsAreInputErrors) {
  const KinematicModel irb = builtinModel("irb140");
  const KinematicModel iiwa = builtinModel("iiwa14");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  EXPECT_THROW(compensateJointTargets(irb, iiwa, {q}, {}), InputError);
  KinematicModel renamed = irb;
  renamed.joints[2].name = "axis3";
  EXPECT_THROW(compensateJointTargets(irb, renamed, {q}, {}), InputError);
  EXPECT_THROW(compensateJointTargets(irb, irb, {Eigen::VectorXd::Zero(5)}, {}), InputError);
  Eigen::VectorXd nan = q;
  nan[0] = std::nan("");
  EXPECT_THROW(compensateJointTargets(irb, irb, {nan}, {}), InputError);
  CartesianTarget unseeded;
  unseeded.position_mm = Eigen::Vector3d(500, 0, 500);
  EXPECT_THROW(compensateCartesianTargets(irb, irb, {unseeded}, Eigen::VectorXd(), {}), InputError);
  EXPECT_NO_THROW(compensateCartesianTargets(irb, irb, {unseeded}, q, {}));
  CompensationOptions options;
  options.max_revolute_change_rad = 0.0;
  EXPECT_THROW(options.validate(), InputError);
  EXPECT_TRUE(compensateJointTargets(irb, irb, {}, {}).targets.empty());
}

// ---- The kincal program -------------------------------------------------------------------

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// The data rows of a CSV (comments and the header skipped), split at commas.
std::vector<std::vector<std::string>> dataRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> fields;
    std::istringstream fields_in(line);
    std::string field;
    while (std::getline(fields_in, field, ',')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

/// A joint program for `model` in deg, with labels t1, t2, ...
std::string jointProgram(const std::vector<Eigen::VectorXd>& qs) {
  std::string text = "# program\ntarget,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\n";
  for (size_t i = 0; i < qs.size(); ++i) {
    text += "t" + std::to_string(i + 1);
    for (int j = 0; j < qs[i].size(); ++j) text += "," + exactText(qs[i][j] * kRadToDeg);
    text += "\n";
  }
  return text;
}

class CompensateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = testing::makeTempDir("kincal-compensate");
    // simulate writes the true robot beside the measurements; it stands for the calibrated
    // model here, so that the commanded joints must bring the true robot onto the program.
    const testing::CliRun run =
        testing::runCli({"simulate", "--model", "irb140", "--poses", "30", "--seed", "7", "--noise",
                         "none", "-o", dir + "/meas.csv"});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    truth_path = dir + "/meas.true.yaml";
    truth = readModelYaml(truth_path);
    Random rng(21);
    program = programTargets(builtinModel("irb140"), 20, rng);
    program_path = dir + "/program.csv";
    writeText(program_path, jointProgram(program));
  }
  std::string dir, truth_path, program_path;
  KinematicModel truth;
  std::vector<Eigen::VectorXd> program;
};

TEST_F(CompensateCli, CommandedJointsBringTheTrueRobotOntoTheProgram) {
  const KinematicModel nominal = builtinModel("irb140");
  const std::string out = dir + "/commanded.csv";
  const testing::CliRun run =
      testing::runCli({"compensate", "--nominal", "irb140", "--calibrated", truth_path, "--targets",
                       program_path, "-o", out, "--json", dir + "/report.json"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("full pose"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("error without compensation"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("largest joint change"), std::string::npos) << run.out;
  const auto rows = dataRows(testing::slurp(out));
  ASSERT_EQ(rows.size(), program.size());
  double worst_before = 0.0;
  double worst_after = 0.0;
  for (size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 16u);
    EXPECT_EQ(rows[i][0], "t" + std::to_string(i + 1));
    EXPECT_EQ(rows[i].back(), "compensated");
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = std::stod(rows[i][static_cast<size_t>(1 + j)]) * kDegToRad;
    const Eigen::Vector3d intended = forwardKinematics(nominal, program[i]).translation();
    worst_after =
        std::max(worst_after, (forwardKinematics(truth, q).translation() - intended).norm());
    worst_before = std::max(worst_before,
                            (forwardKinematics(truth, program[i]).translation() - intended).norm());
  }
  EXPECT_GT(worst_before, 1.0);
  EXPECT_LT(worst_after, 1e-6);
  const nlohmann::json report = nlohmann::json::parse(testing::slurp(dir + "/report.json"));
  EXPECT_EQ(report["command"], "compensate");
  EXPECT_EQ(report["mode"], "full_pose");
  EXPECT_EQ(report["targets"].size(), program.size());
  EXPECT_EQ(report["targets"][0]["status"], "compensated");
  EXPECT_NEAR(report["summary"]["max_uncompensated_position_error_mm"].get<double>(), worst_before,
              1e-9);
  EXPECT_LT(report["summary"]["max_position_residual_mm"].get<double>(), 1e-9);
}

TEST_F(CompensateCli, PositionOnlyAndCartesianTargetsWithASeed) {
  const KinematicModel nominal = builtinModel("irb140");
  std::string text = "target,x_m,y_m,z_m\n";
  for (size_t i = 0; i < 5; ++i) {
    const Eigen::Vector3d p = forwardKinematics(nominal, program[i]).translation() / 1000.0;
    text += "p" + std::to_string(i) + "," + exactText(p.x()) + "," + exactText(p.y()) + "," +
            exactText(p.z()) + "\n";
  }
  const std::string cartesian = dir + "/cartesian.csv";
  writeText(cartesian, text);
  const std::string out = dir + "/cartesian.commanded.csv";
  testing::CliRun run = testing::runCli({"compensate", "--nominal", "irb140", "--calibrated",
                                         truth_path, "--targets", cartesian, "-o", out});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--seed"), std::string::npos) << run.err;
  EXPECT_TRUE(testing::slurp(out).empty());
  // Seeds near the programmed joints, and position only: the tool orientation is left free.
  std::string seed;
  for (int j = 0; j < 6; ++j) seed += (j ? "," : "") + exactText(program[0][j] * kRadToDeg + 2.0);
  run = testing::runCli({"compensate", "--nominal", "irb140", "--calibrated", truth_path,
                         "--targets", cartesian, "-o", out, "--seed", seed, "--position-only"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_NE(run.out.find("position only"), std::string::npos);
  const auto rows = dataRows(testing::slurp(out));
  ASSERT_EQ(rows.size(), 5u);
  for (size_t i = 0; i < rows.size(); ++i) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q[j] = std::stod(rows[i][static_cast<size_t>(1 + j)]) * kDegToRad;
    const Eigen::Vector3d target = forwardKinematics(nominal, program[i]).translation();
    EXPECT_LT((forwardKinematics(truth, q).translation() - target).norm(), 1e-6) << "row " << i;
  }
}

TEST_F(CompensateCli, FailedTargetsAreNamedAndNothingIsWritten) {
  // A "calibrated" model 17 deg off in j1 is no calibration of this robot.
  KinematicModel other = builtinModel("irb140");
  Eigen::VectorXd error = Eigen::VectorXd::Zero(parameterCount(other));
  error[findParameter(other, "j1.theta")] = 0.3;
  other = withCorrections(other, error);
  const std::string other_path = dir + "/other.yaml";
  writeModelYaml(other, other_path);
  // Three targets with j1 well inside its limits, so that 17 deg more or less stays within them.
  std::vector<Eigen::VectorXd> three(program.begin(), program.begin() + 3);
  for (size_t i = 0; i < three.size(); ++i) three[i][0] = 0.2 * (static_cast<double>(i) - 1.0);
  const std::string offset_program = dir + "/offset.csv";
  writeText(offset_program, jointProgram(three));
  const std::string out = dir + "/commanded.csv";
  const std::string json = dir + "/report.json";
  const testing::CliRun run =
      testing::runCli({"compensate", "--nominal", "irb140", "--calibrated", other_path, "--targets",
                       offset_program, "-o", out, "--json", json});
  EXPECT_EQ(run.exit_code, 3) << run.out << run.err;
  EXPECT_NE(run.err.find("offset.csv:3: target 't1': large_change: the compensation changes j1 "
                         "-17.19 deg"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("3 of 3 targets could not be compensated ('t1', 't2', 't3')"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("nothing written"), std::string::npos);
  EXPECT_TRUE(testing::slurp(out).empty());
  EXPECT_TRUE(testing::slurp(json).empty());
  // Allowed a larger change, the same models work.
  const testing::CliRun allowed =
      testing::runCli({"compensate", "--nominal", "irb140", "--calibrated", other_path, "--targets",
                       offset_program, "-o", out, "--max-joint-change", "20"});
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
}

TEST_F(CompensateCli, BadInputIsAnInputErrorWithFileAndLine) {
  const std::string bad = dir + "/bad.csv";
  writeText(bad,
            "target,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg\na,1,2,3,4,5,6\nb,1,2,x,4,5,6\n");
  testing::CliRun run = testing::runCli({"compensate", "--nominal", "irb140", "--calibrated",
                                         truth_path, "--targets", bad, "-o", dir + "/o.csv"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("bad.csv:3: column 'j3_deg': 'x' is not a number"), std::string::npos)
      << run.err;
  // The program is never overwritten.
  const std::string before = testing::slurp(program_path);
  run = testing::runCli({"compensate", "--nominal", "irb140", "--calibrated", truth_path,
                         "--targets", program_path, "-o", program_path});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("refusing to overwrite"), std::string::npos) << run.err;
  EXPECT_EQ(testing::slurp(program_path), before);
  // Models of different robots.
  run = testing::runCli({"compensate", "--nominal", "irb140", "--calibrated", "iiwa14", "--targets",
                         program_path, "-o", dir + "/o.csv"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("7"), std::string::npos) << run.err;
  run = testing::runCli({"compensate", "--help"});
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("--position-only"), std::string::npos);
}

}  // namespace
}  // namespace kincal
