// The residuals of constraint rows: their Jacobian against central finite differences (centres
// and planes eliminated, so their own dependence on the parameters is part of it), and what the
// residuals are on data of a known robot.
#include <gtest/gtest.h>

#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/constraint_metrics.hpp"
#include "kincal/measure/constraint_residuals.hpp"
#include "kincal/model/forward_kinematics.hpp"

namespace kincal {
namespace {

/// Sockets, distances and two planes of the Panda, with contact and joint noise so that no
/// group is consistent and the centre terms of the Jacobian matter.
ConstraintSet noisySet(const KinematicModel& model, const Eigen::VectorXd& true_error) {
  Random rng(7);
  SocketSimulationOptions o;
  o.positions = 2;
  o.configurations_per_socket = 6;
  o.plane_groups = 2;
  o.configurations_per_plane = 6;
  o.contact_noise_mm = 0.5;
  o.joint_noise_rad = 1e-3;
  return simulateConstraintData(model, true_error, o, rng);
}

TEST(ConstraintResiduals, JacobianMatchesCentralDifferences) {
  const KinematicModel model = builtinModel("panda");
  Random rng(3);
  const Eigen::VectorXd true_error = drawParameterErrors(model, {1.0, 0.001}, rng);
  ConstraintSet set = noisySet(model, true_error);
  // An angle and a distance between the two (random) planes, then tracker rows: the last rows.
  const int planes_first = static_cast<int>(set.groups.size()) - 2;
  set.plane_relations.push_back({PlaneRelation::Kind::kAngle, planes_first, planes_first + 1, 0.7, 0.001, ""});
  set.plane_relations.push_back({PlaneRelation::Kind::kDistance, planes_first, planes_first + 1, 30.0, 0.1, ""});
  // Tracker rows in the same fit: the last rows.
  set.tracker = simulateMeasurements(model, true_error, randomConfigurations(model, 3, rng),
                                     NoiseModel::gaussian(0.1), rng);
  validateConstraintSet(set, model);
  const Eigen::VectorXd at = drawParameterErrors(model, {0.5, 0.0005}, rng);
  const ConstraintResiduals r = constraintResiduals(model, set, at, true);
  ASSERT_EQ(r.values.size(), constraintRowCount(set));
  ASSERT_EQ(r.jacobian.cols(), parameterCount(model));
  Eigen::MatrixXd numeric(r.values.size(), parameterCount(model));
  for (int k = 0; k < parameterCount(model); ++k) {
    const double h = model.chain[k].isRotation() ? 1e-6 : 1e-4;
    Eigen::VectorXd plus = at, minus = at;
    plus[k] += h;
    minus[k] -= h;
    numeric.col(k) = (constraintResiduals(model, set, plus, false).values -
                      constraintResiduals(model, set, minus, false).values) / (2 * h);
  }
  const double scale = numeric.cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 1.0);
  EXPECT_LT((r.jacobian - numeric).cwiseAbs().maxCoeff(), 1e-6 * scale);
  // Each kind of row on its own: the plane rows are the last groups, then the distances, then
  // the tracker's 9 rows.
  const int distance_rows = static_cast<int>(set.distances.size());
  const int tracker_rows = 9;
  const Eigen::Index tracker_first = r.values.size() - tracker_rows;
  EXPECT_LT((r.jacobian.bottomRows(tracker_rows) - numeric.bottomRows(tracker_rows)).cwiseAbs().maxCoeff(),
            1e-6 * numeric.bottomRows(tracker_rows).cwiseAbs().maxCoeff());
  EXPECT_NEAR(r.values[tracker_first],
              (forwardKinematics(model, set.tracker.measurements[0].q, at).translation().x() -
               set.tracker.measurements[0].p_world_tcp_mm.x()) / set.tracker.measurements[0].sigma_position_mm.x(),
              1e-9);
  ASSERT_GT(distance_rows, 0);
  const Eigen::Index relation_first = tracker_first - 2;
  EXPECT_LT((r.jacobian.middleRows(relation_first, 2) - numeric.middleRows(relation_first, 2))
                .cwiseAbs().maxCoeff(),
            1e-6 * numeric.middleRows(relation_first, 2).cwiseAbs().maxCoeff());
  EXPECT_GT(numeric.middleRows(relation_first, 2).cwiseAbs().maxCoeff(), 1.0);
  const Eigen::Index distance_first = relation_first - distance_rows;
  EXPECT_LT((r.jacobian.middleRows(distance_first, distance_rows) -
             numeric.middleRows(distance_first, distance_rows)).cwiseAbs().maxCoeff(),
            1e-6 * std::max(1.0, numeric.middleRows(distance_first, distance_rows).cwiseAbs().maxCoeff()));
  const int plane_rows = 12;
  const Eigen::MatrixXd plane_exact = r.jacobian.middleRows(distance_first - plane_rows, plane_rows);
  const Eigen::MatrixXd plane_numeric = numeric.middleRows(distance_first - plane_rows, plane_rows);
  EXPECT_GT(plane_numeric.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_LT((plane_exact - plane_numeric).cwiseAbs().maxCoeff(),
            1e-6 * plane_numeric.cwiseAbs().maxCoeff());
}

TEST(ConstraintResiduals, ZeroOnNoiseFreeDataOfTheTrueRobotOnly) {
  const KinematicModel model = builtinModel("irb140");
  Random rng(11);
  const Eigen::VectorXd true_error = drawParameterErrors(model, {1.0, 0.001}, rng);
  SocketSimulationOptions o;
  o.positions = 2;
  o.configurations_per_socket = 8;
  o.plane_groups = 1;
  const ConstraintSet set = simulateConstraintData(model, true_error, o, rng);
  EXPECT_LT(constraintResiduals(model, set, true_error, false).values.cwiseAbs().maxCoeff(), 1e-6);
  const ConsistencyReport truth = constraintConsistency(model, set, true_error);
  EXPECT_LT(truth.mean_mm, 1e-9);
  EXPECT_LT(truth.max_distance_error_mm, 1e-9);
  EXPECT_LT(truth.max_flatness_mm, 1e-9);
  const ConsistencyReport nominal = constraintConsistency(model, set, Eigen::VectorXd());
  EXPECT_GT(nominal.mean_mm, 0.1);
  ASSERT_EQ(nominal.positions.size(), 2u);  // the socket positions (the plane has none)
  EXPECT_EQ(nominal.positions[0].configurations, 16);
}

TEST(ConstraintResiduals, ConsistencyIsTheMeanDistanceToTheCentroid) {
  // A model whose TCP is the joint value itself along x: points at q = -1, 0, 1, 2 mm.
  KinematicModel model;
  model.name = "slide";
  model.joints = {{"j1", JointType::kPrismatic, -10, 10}};
  model.chain = {{Motion::kTranslation, Axis::kX, 0.0, 0, 1.0, "j1.d"}};
  ConstraintSet set;
  ConstraintGroup g;
  g.name = "s";
  for (double q : {-1.0, 0.0, 1.0, 2.0}) g.configurations.push_back(Eigen::VectorXd::Constant(1, q));
  set.groups.push_back(g);
  const ConsistencyReport r = constraintConsistency(model, set, Eigen::VectorXd());
  EXPECT_NEAR(r.groups[0].mean_mm, (1.5 + 0.5 + 0.5 + 1.5) / 4, 1e-12);
  EXPECT_NEAR(r.groups[0].centroid_mm.x(), 0.5, 1e-12);
  EXPECT_NEAR(r.mean_mm, 1.0, 1e-12);
}

}  // namespace
}  // namespace kincal
