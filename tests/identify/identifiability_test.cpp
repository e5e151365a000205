// Redundant parameters must be found, and named with what they are redundant with.
#include "kincal/identify/identifiability.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "kincal/model/jacobian.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

using testing::randomModel;

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// Inserts a copy of transform `k` right after it: the two parameters then act identically.
KinematicModel withDuplicate(KinematicModel model, int k, const std::string& name) {
  ElementaryTransform copy = model.chain[static_cast<size_t>(k)];
  copy.joint = -1;
  copy.nominal = 0.0;
  copy.parameter_name = name;
  model.chain.insert(model.chain.begin() + k + 1, copy);
  return model;
}

IdentifiabilityResult analyze(const KinematicModel& model, int poses, std::uint64_t seed) {
  Random rng(seed);
  const Eigen::MatrixXd J =
      identificationJacobian(model, randomConfigurations(model, poses, rng), Rows::kPosition);
  return analyzeIdentifiability(model, J, defaultFreeParameters(model), {});
}

TEST(Identifiability, DuplicatedTranslationIsFoundAndNamed) {
  Random rng(11);
  int checked = 0;
  for (int trial = 0; trial < 20 && checked < 8; ++trial) {
    const KinematicModel base_model = randomModel(rng, 6, false);
    // Pick a translation after the first joint whose column is independent of all others, so
    // that its twin is redundant with it alone.
    Random pose_rng(500 + trial);
    const auto qs = randomConfigurations(base_model, 40, pose_rng);
    const Eigen::MatrixXd J0 = identificationJacobian(base_model, qs, Rows::kPosition);
    const auto rank = [](const Eigen::MatrixXd& A) {
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
      svd.setThreshold(1e-9);
      return static_cast<int>(svd.rank());
    };
    const int full_rank = rank(J0);
    int k = -1;
    for (int c = 8; c < J0.cols(); ++c) {
      if (base_model.chain[static_cast<size_t>(c)].isRotation()) continue;
      Eigen::MatrixXd without(J0.rows(), J0.cols() - 1);
      without << J0.leftCols(c), J0.rightCols(J0.cols() - c - 1);
      if (rank(without) == full_rank - 1) {
        k = c;
        break;
      }
    }
    if (k < 0) continue;
    ++checked;
    const std::string original = base_model.chain[static_cast<size_t>(k)].parameter_name;
    const KinematicModel model = withDuplicate(base_model, k, "twin");
    const Eigen::MatrixXd J = identificationJacobian(model, qs, Rows::kPosition);
    const IdentifiabilityResult r =
        analyzeIdentifiability(model, J, defaultFreeParameters(model), {});
    const int a = findParameter(model, original);
    const int b = findParameter(model, "twin");
    // At most one of the pair survives; the first of them removed is an exact redundancy named
    // after the other, with ratio 1 (a millimetre of either moves the TCP alike).
    ASSERT_FALSE(contains(r.identifiable, a) && contains(r.identifiable, b)) << r.briefReport();
    const auto step = std::find_if(r.steps.begin(), r.steps.end(), [&](const EliminationStep& s) {
      return s.parameter == a || s.parameter == b;
    });
    ASSERT_NE(step, r.steps.end());
    const int kept = step->parameter == a ? b : a;
    EXPECT_TRUE(step->exactly_redundant) << step->explanation;
    EXPECT_LT(step->alias_fit_residual, 1e-9);
    const auto alias = std::find_if(step->aliases.begin(), step->aliases.end(),
                                    [&](const Alias& x) { return x.parameter == kept; });
    ASSERT_NE(alias, step->aliases.end()) << step->explanation;
    EXPECT_NEAR(alias->ratio, 1.0, 1e-6) << step->explanation;
    EXPECT_NE(step->explanation.find("acts like"), std::string::npos) << step->explanation;
    EXPECT_LE(r.condition_final, 100.0);
  }
  EXPECT_GE(checked, 5);
}

TEST(Identifiability, BaseRotationAndFirstJointOffsetAreOneParameter) {
  // base.rz followed directly by the first joint's Rz(theta): position measurements cannot
  // separate them.
  KinematicModel model;
  model.joints = {{"j1", JointType::kRevolute, -3, 3}, {"j2", JointType::kRevolute, -3, 3}};
  model.chain = {
      {Motion::kTranslation, Axis::kX, 0, -1, 1, "base.x", true},
      {Motion::kTranslation, Axis::kY, 0, -1, 1, "base.y", true},
      {Motion::kRotation, Axis::kZ, 0, -1, 1, "base.rz", true},
      {Motion::kRotation, Axis::kZ, 0, 0, 1, "j1.theta", true},
      {Motion::kTranslation, Axis::kZ, 400, -1, 1, "j1.d", true},
      {Motion::kTranslation, Axis::kX, 100, -1, 1, "j1.a", true},
      {Motion::kRotation, Axis::kX, -1.5707963, -1, 1, "j1.alpha", true},
      {Motion::kRotation, Axis::kZ, 0.1, 1, 1, "j2.theta", true},
      {Motion::kTranslation, Axis::kX, 300, -1, 1, "j2.a", true},
  };
  const IdentifiabilityResult r = analyze(model, 30, 5);
  const int base_rz = findParameter(model, "base.rz");
  const int theta1 = findParameter(model, "j1.theta");
  ASSERT_NE(contains(r.removed, base_rz), contains(r.removed, theta1)) << r.briefReport();
  const EliminationStep& step = r.steps.front();
  EXPECT_TRUE(step.exactly_redundant);
  EXPECT_NE(step.explanation.find("acts like"), std::string::npos) << step.explanation;
  EXPECT_EQ(r.numerical_rank, static_cast<int>(r.candidates.size()) - 1) << r.briefReport();
}

TEST(Identifiability, ParameterWithoutEffectIsRemovedFirst) {
  Random rng(2);
  KinematicModel model = randomModel(rng, 5, false);
  // A rotation after the last translation turns the TCP frame but never moves the TCP point.
  model.chain.push_back({Motion::kRotation, Axis::kZ, 0.0, -1, 1, "tool.rz", true});
  const IdentifiabilityResult r = analyze(model, 30, 9);
  ASSERT_FALSE(r.steps.empty());
  EXPECT_EQ(r.steps.front().name, "tool.rz");
  EXPECT_TRUE(r.steps.front().aliases.empty());
  EXPECT_NE(r.steps.front().explanation.find("no effect"), std::string::npos);
}

TEST(Identifiability, StepsChainTheirConditionNumbers) {
  Random rng(4);
  const KinematicModel model = randomModel(rng, 6, true);
  const IdentifiabilityResult r = analyze(model, 30, 1);
  ASSERT_FALSE(r.steps.empty());
  EXPECT_EQ(r.steps.front().condition_before, r.condition_initial);
  for (size_t i = 1; i < r.steps.size(); ++i) {
    EXPECT_EQ(r.steps[i].condition_before, r.steps[i - 1].condition_after);
    EXPECT_EQ(r.steps[i].parameters_before, r.steps[i - 1].parameters_before - 1);
  }
  EXPECT_EQ(r.steps.back().condition_after, r.condition_final);
  EXPECT_EQ(r.identifiable.size() + r.removed.size(), r.candidates.size());
  EXPECT_LE(r.condition_final, 100.0);
}

TEST(Identifiability, PaperAndUnitNormScalingDifferByAConstant) {
  Random rng(8);
  const KinematicModel model = testing::randomDhModel(rng, 6);
  const int poses = 25;
  const Eigen::MatrixXd J =
      identificationJacobian(model, randomConfigurations(model, poses, rng), Rows::kPosition);
  IdentifiabilityOptions paper, unit;
  unit.scaling = ColumnScaling::kUnitNorm;
  const auto a = analyzeIdentifiability(model, J, defaultFreeParameters(model), paper);
  const auto b = analyzeIdentifiability(model, J, defaultFreeParameters(model), unit);
  for (int i = 0; i < a.numerical_rank; ++i) {
    EXPECT_NEAR(a.singular_values[i], std::sqrt(poses) * b.singular_values[i],
                1e-9 * a.singular_values[0]);
  }
  EXPECT_EQ(a.numerical_rank, b.numerical_rank);
  EXPECT_EQ(a.identifiable.size(), b.identifiable.size());
}

TEST(Identifiability, ConditionNumberOfKnownMatrix) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 2);
  A(0, 0) = 10.0;
  A(1, 1) = 0.5;
  EXPECT_DOUBLE_EQ(conditionNumber(A), 20.0);
  A(1, 1) = 0.0;
  EXPECT_TRUE(std::isinf(conditionNumber(A)));
}

TEST(Identifiability, BadOptionsAreRejected) {
  IdentifiabilityOptions o;
  o.condition_threshold = 0.5;
  EXPECT_THROW(o.validate(), std::exception);
}

}  // namespace
}  // namespace kincal
