#include "kincal/campaign/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kincal/model/forward_kinematics.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

TEST(Simulation, SameSeedSameNumbers) {
  Random a(123), b(123), c(124);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    if (i == 0) {
      EXPECT_NE(x, c.next());
    }
  }
}

TEST(Simulation, UniformAndGaussianHaveTheirMoments) {
  Random rng(1);
  const int n = 200000;
  double sum = 0, sum2 = 0, gsum = 0, gsum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    const double g = rng.gaussian();
    gsum += g;
    gsum2 += g * g;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  EXPECT_NEAR(sum2 / n - 0.25, 1.0 / 12.0, 0.002);
  EXPECT_NEAR(gsum / n, 0.0, 0.01);
  EXPECT_NEAR(gsum2 / n, 1.0, 0.01);
}

TEST(Simulation, ErrorsConfigurationsAndNoiseStayInTheirBounds) {
  Random rng(5);
  const KinematicModel model = testing::randomModel(rng, 6, true);
  const Eigen::VectorXd e = drawParameterErrors(model, {2.0, 0.001}, rng);
  for (int k = 0; k < e.size(); ++k) {
    const double bound = model.chain[static_cast<size_t>(k)].isRotation() ? 0.001 : 2.0;
    EXPECT_LE(std::abs(e[k]), bound);
  }
  const auto qs = randomConfigurations(model, 50, rng);
  for (const auto& q : qs) EXPECT_TRUE(withinLimits(model, q));
  const MeasurementSet data = simulateMeasurements(model, e, qs, NoiseModel::uniform(0, 1), rng);
  ASSERT_EQ(data.size(), 50);
  for (int i = 0; i < data.size(); ++i) {
    const Eigen::Vector3d exact = forwardKinematics(model, qs[static_cast<size_t>(i)], e).translation();
    const Eigen::Vector3d noise = data.measurements[static_cast<size_t>(i)].p_world_tcp_mm - exact;
    EXPECT_GE(noise.minCoeff(), 0.0);
    EXPECT_LE(noise.maxCoeff(), 1.0);
  }
}

TEST(Simulation, NoiseModelsParse) {
  EXPECT_EQ(NoiseModel::parse("none").kind, NoiseModel::Kind::kNone);
  const NoiseModel u = NoiseModel::parse("uniform:0:1");
  EXPECT_EQ(u.kind, NoiseModel::Kind::kUniform);
  EXPECT_EQ(u.b, 1.0);
  EXPECT_EQ(NoiseModel::parse("gaussian:0.05").a, 0.05);
  EXPECT_THROW(NoiseModel::parse("gaussian:x"), std::exception);
  EXPECT_THROW(NoiseModel::parse("uniform:2:1"), std::exception);
  EXPECT_THROW(NoiseModel::parse("laplace:1"), std::exception);
}

}  // namespace
}  // namespace kincal
