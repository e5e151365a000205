// Simulated socket and plane recordings: every configuration puts the true robot's TCP on its
// socket (or plane) within the limits, the sockets are the distance apart asked for, joint noise
// is applied to the recorded values only; and planned configurations beat random ones on the
// D-criterion.
#include <gtest/gtest.h>

#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/campaign/socket_planning.hpp"
#include "kincal/identify/constraint_identifiability.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/constraint_metrics.hpp"
#include "kincal/measure/constraint_residuals.hpp"

namespace kincal {
namespace {

TEST(ConstraintSimulation, RecordsLieOnTheirSocketsAndPlanes) {
  const KinematicModel model = builtinModel("ur5");
  Random rng(12);
  const Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 0.001}, rng);
  SocketSimulationOptions o;
  o.positions = 2;
  o.sockets_per_position = 3;
  o.configurations_per_socket = 6;
  o.plane_groups = 1;
  const ConstraintSet set = simulateConstraintData(model, truth, o, rng);
  ASSERT_EQ(set.groups.size(), 7u);
  ASSERT_EQ(set.distances.size(), 4u);
  validateConstraintSet(set, model);
  const ConsistencyReport r = constraintConsistency(model, set, truth);
  EXPECT_LT(r.mean_mm, 1e-9);
  EXPECT_LT(r.max_flatness_mm, 1e-9);
  for (const DistanceCheck& d : r.distances) EXPECT_NEAR(d.predicted_mm, 50.0, 1e-9);
  for (const ConstraintGroup& g : set.groups) {
    for (const Eigen::VectorXd& q : g.configurations) EXPECT_TRUE(withinLimits(model, q));
  }
  // The plane's contacts spread over the plane.
  const Eigen::Matrix3Xd P = groupPoints(model, set.groups.back(), truth);
  EXPECT_GT((P.colwise() - P.rowwise().mean()).colwise().norm().maxCoeff(), 10.0);
}

TEST(ConstraintSimulation, JointNoiseAndQuantisationReachTheRecordedValues) {
  const KinematicModel model = builtinModel("panda");
  const Eigen::VectorXd truth = Eigen::VectorXd::Zero(parameterCount(model));
  SocketSimulationOptions o;
  o.positions = 1;
  o.configurations_per_socket = 8;
  o.encoder_resolution_rad = 1e-3;
  Random rng(1);
  const ConstraintSet quantised = simulateConstraintData(model, truth, o, rng);
  for (const Eigen::VectorXd& q : quantised.groups[0].configurations) {
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      EXPECT_NEAR(q[j] / 1e-3, std::round(q[j] / 1e-3), 1e-6);
    }
  }
  const double cloud_mm = constraintConsistency(model, quantised, truth).mean_mm;
  EXPECT_GT(cloud_mm, 0.01);  // 0.5 mrad steps over a 1 m arm
  EXPECT_LT(cloud_mm, 2.0);
}

TEST(SocketPlanning, ChosenConfigurationsBeatRandomOnesOnTheDCriterion) {
  const KinematicModel model = builtinModel("panda");
  SocketSimulationOptions pool;
  pool.positions = 2;
  pool.configurations_per_socket = 40;
  Random analysis_rng(3);
  const ConstraintSet all = simulateConstraintData(model, Eigen::VectorXd(), pool, analysis_rng);
  IdentifiabilityOptions io;
  io.scaling = ColumnScaling::kUnitNorm;
  const std::vector<int> parameters =
      analyzeConstraintIdentifiability(model, all, defaultFreeParameters(model), io)
          .analysis.identifiable;
  Random rng(3);
  const SocketPlan plan = planSocketConfigurations(model, pool, 10, parameters, rng);
  ASSERT_EQ(plan.selected.groups.size(), 4u);
  for (const ConstraintGroup& g : plan.selected.groups) EXPECT_EQ(g.configurations.size(), 10u);
  EXPECT_GT(plan.log_det_selected, plan.log_det_random + 1.0);
}

}  // namespace
}  // namespace kincal
