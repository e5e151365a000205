// Observability indices must be the stated functions of the singular values: checked on
// matrices built with known singular values, and against the identifiability analysis.
#include "kincal/identify/observability.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <limits>

#include "kincal/io/builtin_models.hpp"
#include "kincal/identify/identifiability.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/campaign/simulation.hpp"

namespace kincal {
namespace {

// A rows x n matrix U diag(s) V^T with random orthonormal U (rows x n) and V (n x n).
Eigen::MatrixXd withSingularValues(const Eigen::VectorXd& s, int rows, Random& rng) {
  const Eigen::Index n = s.size();
  Eigen::MatrixXd a(rows, n), b(n, n);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = rng.gaussian();
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = rng.gaussian();
  const Eigen::MatrixXd U =
      Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ() * Eigen::MatrixXd::Identity(rows, n);
  const Eigen::MatrixXd V = Eigen::HouseholderQR<Eigen::MatrixXd>(b).householderQ();
  return U * s.asDiagonal() * V.transpose();
}

TEST(Observability, IndicesOfKnownSingularValues) {
  Random rng(7);
  Eigen::VectorXd s(5);
  s << 5.0, 3.0, 2.0, 1.0, 0.5;
  const int poses = 4;
  const Eigen::MatrixXd J = withSingularValues(s, 3 * poses, rng);
  const ObservabilityIndices o = observabilityIndices(J);
  ASSERT_EQ(o.singular_values.size(), 5);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(o.singular_values[i], s[i], 1e-12);
  EXPECT_EQ(o.poses, poses);
  EXPECT_EQ(o.equations, 12);
  EXPECT_EQ(o.parameters, 5);
  EXPECT_TRUE(o.full_rank);
  const double product = 5.0 * 3.0 * 2.0 * 1.0 * 0.5;  // 15
  EXPECT_NEAR(o.o1, std::pow(product, 1.0 / 5.0) / std::sqrt(4.0), 1e-12);
  EXPECT_NEAR(o.o2, 0.5 / 5.0, 1e-12);
  EXPECT_NEAR(o.o3, 0.5, 1e-12);
  EXPECT_NEAR(o.o4, 0.25 / 5.0, 1e-12);
  EXPECT_NEAR(o.o5, 1.0 / 5.0, 1e-12);
  EXPECT_NEAR(o.log_det, std::log(product * product), 1e-11);
  EXPECT_NEAR(o.condition, 10.0, 1e-10);
}

TEST(Observability, RowsPerPoseSetsTheNumberOfPosesOfO1) {
  Random rng(8);
  Eigen::VectorXd s(3);
  s << 4.0, 2.0, 1.0;
  const Eigen::MatrixXd J = withSingularValues(s, 12, rng);
  const ObservabilityIndices by_position = observabilityIndices(J, 3);
  const ObservabilityIndices by_pose = observabilityIndices(J, 6);
  EXPECT_EQ(by_position.poses, 4);
  EXPECT_EQ(by_pose.poses, 2);
  EXPECT_NEAR(by_position.o1, 2.0 / std::sqrt(4.0), 1e-12);  // (4*2*1)^(1/3) = 2
  EXPECT_NEAR(by_pose.o1, 2.0 / std::sqrt(2.0), 1e-12);
}

TEST(Observability, O1DoesNotRewardMeasuringTheSamePosesTwice) {
  // Stacking the same poses twice multiplies every singular value by sqrt(2) and doubles m:
  // O1 is unchanged, while O3, O4 and D grow.
  Random rng(9);
  Eigen::VectorXd s(4);
  s << 6.0, 2.0, 1.5, 0.3;
  const Eigen::MatrixXd J = withSingularValues(s, 9, rng);
  Eigen::MatrixXd twice(18, 4);
  twice << J, J;
  const ObservabilityIndices once = observabilityIndices(J);
  const ObservabilityIndices doubled = observabilityIndices(twice);
  EXPECT_NEAR(doubled.o1, once.o1, 1e-12);
  EXPECT_NEAR(doubled.o2, once.o2, 1e-12);
  EXPECT_NEAR(doubled.o3, std::sqrt(2.0) * once.o3, 1e-12);
  EXPECT_NEAR(doubled.o4, std::sqrt(2.0) * once.o4, 1e-12);
  EXPECT_NEAR(doubled.log_det, once.log_det + 4 * std::log(2.0), 1e-11);
}

TEST(Observability, RankDeficientMatricesScoreZero) {
  Random rng(10);
  Eigen::VectorXd s(4);
  s << 3.0, 2.0, 1.0, 0.0;
  const ObservabilityIndices singular = observabilityIndices(withSingularValues(s, 12, rng));
  EXPECT_FALSE(singular.full_rank);
  EXPECT_EQ(singular.o1, 0.0);
  EXPECT_EQ(singular.o2, 0.0);
  EXPECT_EQ(singular.o3, 0.0);
  EXPECT_EQ(singular.o4, 0.0);
  EXPECT_NEAR(singular.o5, 1.0 / 3.0, 1e-12);
  EXPECT_EQ(singular.log_det, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(singular.condition, std::numeric_limits<double>::infinity());

  // Fewer equations than parameters: the missing singular values are zeros.
  const Eigen::MatrixXd wide = Eigen::MatrixXd::Random(3, 5);
  const ObservabilityIndices short_of_rows = observabilityIndices(wide);
  EXPECT_FALSE(short_of_rows.full_rank);
  EXPECT_EQ(short_of_rows.singular_values.size(), 5);
  EXPECT_EQ(short_of_rows.singular_values[4], 0.0);
  EXPECT_EQ(short_of_rows.o3, 0.0);

  const nlohmann::json j = toJson(singular);
  EXPECT_TRUE(j["log_det"].is_null());
  EXPECT_TRUE(j["condition"].is_null());
  EXPECT_EQ(j["singular_values"].size(), 4u);
}

TEST(Observability, PredictionVarianceOfTheDesignItselfIsParametersOverPoses) {
  // The leverages of a least-squares fit sum to the number of parameters, whatever the matrix,
  // and no column scaling changes the prediction variance.
  Random rng(11);
  Eigen::MatrixXd J(30, 7);
  for (Eigen::Index i = 0; i < J.size(); ++i) J.data()[i] = rng.gaussian();
  EXPECT_NEAR(meanPredictionVariance(J, J, 3), 7.0 / 10.0, 1e-12);
  Eigen::VectorXd scales(7);
  scales << 1e-3, 1.0, 10.0, 0.2, 5.0, 1e2, 3.0;
  const Eigen::MatrixXd J_scaled = J * scales.asDiagonal();
  Eigen::MatrixXd reference(12, 7);
  for (Eigen::Index i = 0; i < reference.size(); ++i) reference.data()[i] = rng.gaussian();
  EXPECT_NEAR(meanPredictionVariance(J_scaled, reference * scales.asDiagonal(), 3),
              meanPredictionVariance(J, reference, 3), 1e-10);
  EXPECT_EQ(meanPredictionVariance(J.topRows(6), reference, 3),
            std::numeric_limits<double>::infinity());
}

TEST(Observability, InverseConditionNumberMatchesTheIdentifiabilityAnalysis) {
  const KinematicModel model = builtinModel("irb140");
  Random rng(12);
  const auto qs = randomConfigurations(model, 40, rng);
  const Eigen::MatrixXd J = identificationJacobian(model, qs, Rows::kPosition);
  const IdentifiabilityResult r =
      analyzeIdentifiability(model, J, defaultFreeParameters(model), {});
  const ObservabilityIndices o = observabilityOfPoses(model, qs, r.identifiable);
  EXPECT_EQ(o.parameters, static_cast<int>(r.identifiable.size()));
  EXPECT_EQ(o.poses, 40);
  EXPECT_TRUE(o.full_rank);
  EXPECT_NEAR(o.condition, r.condition_final, 1e-9 * r.condition_final);
  EXPECT_NEAR(o.o2, 1.0 / r.condition_final, 1e-9);
  // On all candidates the model's redundancies make the scaled Jacobian singular.
  const ObservabilityIndices all = observabilityOfPoses(model, qs, defaultFreeParameters(model));
  EXPECT_LT(all.o2, 1e-12);
}

}  // namespace
}  // namespace kincal
