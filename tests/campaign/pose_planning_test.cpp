// The planner must choose better pose sets than chance, end where no single exchange helps,
// respect every constraint, and say which constraint cannot be met.
#include "kincal/campaign/pose_planning.hpp"
#include "kincal/io/plan_csv.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "kincal/io/builtin_models.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/measurement_csv.hpp"
#include "kincal/model/jacobian.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

const KinematicModel& irb140() {
  static const KinematicModel model = builtinModel("irb140");
  return model;
}

CandidatePool drawPool(int count, std::uint64_t seed, const PoseConstraints& constraints = {}) {
  Random rng(seed);
  return drawCandidatePool(irb140(), constraints, count, 200 * count, rng);
}

// The position Jacobian of `qs`, columns `parameters`, unscaled.
Eigen::MatrixXd freeColumns(const std::vector<Eigen::VectorXd>& qs,
                            const std::vector<int>& parameters) {
  const Eigen::MatrixXd J = identificationJacobian(irb140(), qs, Rows::kPosition);
  Eigen::MatrixXd J_free(J.rows(), static_cast<Eigen::Index>(parameters.size()));
  for (size_t c = 0; c < parameters.size(); ++c) {
    J_free.col(static_cast<Eigen::Index>(c)) = J.col(parameters[c]);
  }
  return J_free;
}

// The planner's yardstick, computed here from scratch: the indices of the subset's Jacobian,
// columns `parameters` scaled by `scales`.
ObservabilityIndices indicesOf(const CandidatePool& pool, const std::vector<int>& subset,
                               const std::vector<int>& parameters, const Eigen::VectorXd& scales) {
  std::vector<Eigen::VectorXd> qs;
  for (int c : subset) qs.push_back(pool.configurations[static_cast<size_t>(c)]);
  return observabilityIndices(freeColumns(qs, parameters) * scales.asDiagonal());
}

TEST(PosePlanning, DOptimalPlanBeatsManyRandomSubsets) {
  const CandidatePool pool = drawPool(600, 21);
  PlanOptions options;
  options.poses = 12;
  options.candidates = 600;
  const PlanResult plan = planPoses(irb140(), options, pool);
  ASSERT_TRUE(plan.usable()) << plan.message;
  ASSERT_EQ(plan.chosen.size(), 12u);
  EXPECT_EQ(std::set<int>(plan.chosen.begin(), plan.chosen.end()).size(), 12u);
  // The reported value is the D of the chosen poses, recomputed here.
  const double d_plan = indicesOf(pool, plan.chosen, plan.parameters, plan.scales).log_det;
  EXPECT_NEAR(plan.criterion_value, d_plan, 1e-8 * std::abs(d_plan));
  Random rng(5);
  double best_random = -std::numeric_limits<double>::infinity();
  for (int trial = 0; trial < 2000; ++trial) {
    best_random = std::max(
        best_random,
        indicesOf(pool, randomSubset(pool.size(), 12, rng), plan.parameters, plan.scales).log_det);
  }
  EXPECT_GT(plan.criterion_value, best_random);
  // The exchange only ever improves on its start.
  for (size_t i = 1; i < plan.history.size(); ++i) {
    EXPECT_GT(plan.history[i].criterion, plan.history[i - 1].criterion);
  }
  EXPECT_GE(plan.criterion_value, plan.initial_criterion_value - 1e-9);
}

TEST(PosePlanning, NoSingleExchangeImprovesTheResult) {
  // DETMAX stops at a design no one-for-one exchange improves: check every exchange.
  const CandidatePool pool = drawPool(150, 22);
  PlanOptions options;
  options.poses = 10;
  options.candidates = 150;
  options.random_restarts = 0;
  const PlanResult plan = planPoses(irb140(), options, pool);
  ASSERT_EQ(plan.status, PlanStatus::kConverged) << plan.message;
  const std::set<int> chosen(plan.chosen.begin(), plan.chosen.end());
  const double tolerance = 1e-7 * std::max(1.0, std::abs(plan.criterion_value));
  for (size_t out = 0; out < plan.chosen.size(); ++out) {
    for (int in = 0; in < pool.size(); ++in) {
      if (chosen.count(in) != 0) continue;
      std::vector<int> swapped = plan.chosen;
      swapped[out] = in;
      ASSERT_LE(indicesOf(pool, swapped, plan.parameters, plan.scales).log_det,
                plan.criterion_value + tolerance)
          << "exchanging pose " << plan.chosen[out] << " for candidate " << in << " improves D";
    }
  }
}

TEST(PosePlanning, EveryCriterionBeatsRandomSubsetsOnItsOwnTerms) {
  const CandidatePool pool = drawPool(400, 23);
  for (PlanCriterion criterion :
       {PlanCriterion::kO1, PlanCriterion::kO3, PlanCriterion::kO4, PlanCriterion::kI}) {
    PlanOptions options;
    options.poses = 12;
    options.candidates = 400;
    options.criterion = criterion;
    options.random_restarts = 1;
    const PlanResult plan = planPoses(irb140(), options, pool);
    ASSERT_TRUE(plan.usable()) << planCriterionName(criterion) << ": " << plan.message;
    const Eigen::MatrixXd J_pool = freeColumns(pool.configurations, plan.parameters);
    // The value of a subset, read so that larger is better (I is a variance, minimised).
    const auto score = [&](const std::vector<int>& subset) {
      if (criterion != PlanCriterion::kI) {
        return criterionValue(indicesOf(pool, subset, plan.parameters, plan.scales), criterion);
      }
      std::vector<Eigen::VectorXd> qs;
      for (int c : subset) qs.push_back(pool.configurations[static_cast<size_t>(c)]);
      return -meanPredictionVariance(freeColumns(qs, plan.parameters), J_pool);
    };
    const double planned = score(plan.chosen);
    const double reported =
        criterion == PlanCriterion::kI ? -plan.criterion_value : plan.criterion_value;
    EXPECT_NEAR(reported, planned, 1e-8 * std::abs(planned)) << planCriterionName(criterion);
    Random rng(6);
    double best_random = -std::numeric_limits<double>::infinity();
    for (int trial = 0; trial < 300; ++trial) {
      best_random = std::max(best_random, score(randomSubset(pool.size(), 12, rng)));
    }
    EXPECT_GT(planned, best_random) << planCriterionName(criterion);
  }
}

TEST(PosePlanning, ConstraintsHoldForEveryChosenPose) {
  PlanOptions options;
  options.poses = 14;
  options.candidates = 500;
  options.seed = 4;
  TcpBox box;
  box.min_mm = {-200.0, -600.0, 100.0};
  box.max_mm = {700.0, 600.0, 900.0};
  options.constraints.tcp_box = box;
  TrackerConstraint tracker;
  tracker.position_mm = {2000.0, 0.0, 500.0};
  tracker.reach_mm = 2500.0;
  tracker.cone_axis = {-1.0, 0.0, 0.0};
  tracker.cone_half_angle_rad = 25.0 * kDegToRad;
  options.constraints.tracker = tracker;
  options.constraints.min_joint_distance_rad = 40.0 * kDegToRad;
  const PlanResult plan = planPoses(irb140(), options);
  ASSERT_TRUE(plan.usable()) << plan.message;
  ASSERT_EQ(plan.targets.size(), 14);
  for (int i = 0; i < plan.targets.size(); ++i) {
    const Measurement& m = plan.targets.measurements[static_cast<size_t>(i)];
    EXPECT_TRUE(withinLimits(irb140(), m.q));
    const Eigen::Vector3d p = forwardKinematics(irb140(), m.q).translation();
    EXPECT_LT((p - m.p_world_tcp_mm).norm(), 1e-9);  // the written position is the nominal one
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(p[k], box.min_mm[k]);
      EXPECT_LE(p[k], box.max_mm[k]);
    }
    const Eigen::Vector3d ray = p - tracker.position_mm;
    EXPECT_LE(ray.norm(), tracker.reach_mm);
    EXPECT_LE(std::acos(ray.normalized().dot(tracker.cone_axis.normalized())),
              tracker.cone_half_angle_rad + 1e-12);
    for (int j = 0; j < i; ++j) {
      const Eigen::VectorXd& other = plan.targets.measurements[static_cast<size_t>(j)].q;
      double sum = 0.0;
      for (int a = 0; a < jointCount(irb140()); ++a)
        sum += (m.q[a] - other[a]) * (m.q[a] - other[a]);
      EXPECT_GE(std::sqrt(sum), options.constraints.min_joint_distance_rad)
          << "poses " << j + 1 << " and " << i + 1;
    }
  }
}

TEST(PosePlanning, TheSameSeedGivesTheSamePlan) {
  PlanOptions options;
  options.poses = 10;
  options.candidates = 300;
  options.seed = 17;
  const PlanResult a = planPoses(irb140(), options);
  const PlanResult b = planPoses(irb140(), options);
  ASSERT_TRUE(a.usable());
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(planToCsv(a, irb140()), planToCsv(b, irb140()));
  options.seed = 18;
  const PlanResult c = planPoses(irb140(), options);
  EXPECT_NE(planToCsv(a, irb140()), planToCsv(c, irb140()));
}

TEST(PosePlanning, InfeasibleConstraintsAreNamed) {
  PlanOptions options;
  options.poses = 10;
  options.candidates = 50;
  options.max_draws = 2000;
  TcpBox far_away;
  far_away.min_mm = {5000.0, 5000.0, 5000.0};
  far_away.max_mm = {5100.0, 5100.0, 5100.0};
  options.constraints.tcp_box = far_away;
  PlanResult r = planPoses(irb140(), options);
  EXPECT_EQ(r.status, PlanStatus::kInfeasible);
  EXPECT_NE(r.message.find("TCP box"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("never satisfied"), std::string::npos) << r.message;

  options.constraints = {};
  TrackerConstraint tracker;
  tracker.position_mm = {3000.0, 0.0, 0.0};
  tracker.reach_mm = 500.0;  // the IRB 140 reaches 810 mm: never within 500 mm of x = 3 m
  options.constraints.tracker = tracker;
  r = planPoses(irb140(), options);
  EXPECT_EQ(r.status, PlanStatus::kInfeasible);
  EXPECT_NE(r.message.find("reach"), std::string::npos) << r.message;

  options.constraints = {};
  options.constraints.min_joint_distance_rad = 1000.0 * kDegToRad;
  options.max_draws = 0;
  r = planPoses(irb140(), options);
  EXPECT_EQ(r.status, PlanStatus::kInfeasible);
  EXPECT_NE(r.message.find("joint distance"), std::string::npos) << r.message;
}

TEST(PosePlanning, TooFewPosesForTheParametersIsAnInvalidProblem) {
  PlanOptions options;
  options.poses = 5;  // 15 equations for the 27 identifiable parameters
  options.candidates = 300;
  const PlanResult r = planPoses(irb140(), options);
  EXPECT_EQ(r.status, PlanStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("at least 9 poses"), std::string::npos) << r.message;
  EXPECT_FALSE(r.usable());
}

TEST(PosePlanning, SettingsThatCannotWorkAreInputErrors) {
  PlanOptions options;
  options.poses = 0;
  EXPECT_THROW(options.validate(), InputError);
  options.poses = 20;
  options.candidates = 10;
  EXPECT_THROW(options.validate(), InputError);
  PoseConstraints c;
  c.tcp_box = TcpBox{{0.0, 0.0, 0.0}, {100.0, -1.0, 100.0}};
  EXPECT_THROW(c.validate(), InputError);
  c = {};
  TrackerConstraint t;
  t.cone_half_angle_rad = 0.3;  // a cone without an axis
  c.tracker = t;
  EXPECT_THROW(c.validate(), InputError);
  c.tracker->cone_axis = {0.0, 0.0, 1.0};
  c.tracker->reach_mm = -5.0;
  EXPECT_THROW(c.validate(), InputError);
  c = {};
  c.min_joint_distance_rad = -0.1;
  EXPECT_THROW(c.validate(), InputError);
  PlanCriterion criterion;
  EXPECT_TRUE(parsePlanCriterion("o4", &criterion));
  EXPECT_EQ(criterion, PlanCriterion::kO4);
  EXPECT_FALSE(parsePlanCriterion("e", &criterion));
}

TEST(PosePlanning, TheCsvIsAMeasurementFileWithNominalPositions) {
  PlanOptions options;
  options.poses = 10;
  options.candidates = 200;
  const PlanResult plan = planPoses(irb140(), options);
  ASSERT_TRUE(plan.usable());
  const std::string csv = planToCsv(plan, irb140());
  EXPECT_NE(csv.find("NOMINAL"), std::string::npos);
  EXPECT_NE(csv.find("pose,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,x_mm,y_mm,z_mm"),
            std::string::npos);
  const MeasurementSet read = parseMeasurementCsv(csv, "plan.csv", irb140());
  ASSERT_EQ(read.size(), 10);
  for (int i = 0; i < 10; ++i) {
    const Measurement& m = read.measurements[static_cast<size_t>(i)];
    EXPECT_LT((m.q - plan.targets.measurements[static_cast<size_t>(i)].q).norm(), 1e-12);
    EXPECT_LT((m.p_world_tcp_mm - forwardKinematics(irb140(), m.q).translation()).norm(), 1e-9);
  }
  const nlohmann::json j = toJson(plan);
  EXPECT_EQ(j["targets"].size(), 10u);
  EXPECT_EQ(j["status"], "converged");
}

TEST(PlanCommand, WritesTheTargetsAsAMeasurementFile) {
  const std::string dir = testing::makeTempDir("kincal-plan");
  const testing::CliRun run =
      testing::runCli({"plan", "--model", "irb140", "--poses", "10", "--seed", "3", "--candidates",
                       "300", "-o", dir + "/poses.csv", "--json", dir + "/plan.json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("NOMINAL"), std::string::npos) << run.out;
  const MeasurementSet read = readMeasurementCsv(dir + "/poses.csv", irb140());
  EXPECT_EQ(read.size(), 10);
  const nlohmann::json report = nlohmann::json::parse(testing::slurp(dir + "/plan.json"));
  EXPECT_EQ(report["plan"]["status"], "converged");
  EXPECT_EQ(report["plan"]["targets"].size(), 10u);
  std::filesystem::remove_all(dir);
}

TEST(PlanCommand, CompareWritesTheRowsOfPlannedAgainstRandomPoses) {
  const std::string dir = testing::makeTempDir("kincal-plan");
  const testing::CliRun run =
      testing::runCli({"plan", "--model", "irb140", "--seed", "2", "--compare", "--out",
                       dir + "/cmp", "--trials", "1", "--pose-counts", "10,12", "--candidates",
                       "200", "--validation-poses", "20", "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string csv = testing::slurp(dir + "/cmp/planned_vs_random.csv");
  EXPECT_NE(csv.find("\n10,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n12,"), std::string::npos) << csv;
  const nlohmann::json j =
      nlohmann::json::parse(testing::slurp(dir + "/cmp/planned_vs_random.json"));
  EXPECT_EQ(j["rows"].size(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(PlanCommand, BadArgumentsAndInfeasibleConstraintsFailWithOneLine) {
  const std::string dir = testing::makeTempDir("kincal-plan");
  const std::string out = dir + "/poses.csv";
  const auto expectInputError = [&](const std::vector<std::string>& args,
                                    const std::string& expected) {
    std::vector<std::string> all = {"plan", "--model", "irb140", "--candidates", "100", "-o", out};
    all.insert(all.end(), args.begin(), args.end());
    const testing::CliRun run = testing::runCli(all);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find(expected), std::string::npos) << run.err;
  };
  expectInputError({"--box", "0,100,0,100"}, "--box needs 6 numbers");
  expectInputError({"--box", "5000,5100,0,100,0,100"}, "the TCP box x [5000, 5100]");
  expectInputError({"--reach-mm", "500"}, "--reach-mm needs --tracker");
  expectInputError({"--tracker", "3000,0,0", "--reach-mm", "500"}, "tracker reach of 500 mm");
  expectInputError({"--criterion", "e"}, "--criterion 'e' not understood");
  expectInputError({"--poses", "5"}, "plan at least 9 poses");
  expectInputError({"--min-joint-distance-deg", "500"}, "lower the minimum joint distance");
  EXPECT_TRUE(testing::slurp(out).empty());  // nothing written by a failed plan
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kincal
