// Does a constraint fit explain its rows? A simulated Panda's sockets fitted by its true model
// leave about 1 sigma; the same recordings read in degrees instead of radians (the robot barely
// moves, every socket shrinks to a point) miss the known distance by tens of millimetres, which
// is a poor fit whatever the consistency.
#include <gtest/gtest.h>

#include "kincal/campaign/constraint_simulation.hpp"
#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/constraint_calibration.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/measure/constraint_fit_quality.hpp"

namespace kincal {
namespace {

struct Recording {
  KinematicModel model = builtinModel("panda");
  Eigen::VectorXd truth;
  ConstraintSet set;
};

Recording recording() {
  Recording r;
  Random rng(61);
  r.truth = drawParameterErrors(r.model, {1.0, 1e-3}, rng);
  SocketSimulationOptions o;
  o.positions = 2;
  o.configurations_per_socket = 20;
  o.contact_noise_mm = 0.05;  // the sets' contact sigma: the ratios should be about 1
  r.set = simulateConstraintData(r.model, r.truth, o, rng);
  return r;
}

TEST(ConstraintFitQuality, TheTrueRobotExplainsItsRowsToAboutOneSigma) {
  const Recording r = recording();
  const ConstraintFitQuality q =
      assessConstraintFitQuality(r.set, constraintConsistency(r.model, r.set, r.truth));
  EXPECT_FALSE(q.poor) << q.message;
  EXPECT_GT(q.contact_ratio, 0.7);
  EXPECT_LT(q.contact_ratio, 1.4);
  EXPECT_LT(q.distance_ratio, 3.0);
}

TEST(ConstraintFitQuality, JointsReadInTheWrongUnitAreAPoorFitThoughTheyConverge) {
  Recording r = recording();
  for (ConstraintGroup& g : r.set.groups) {
    for (Eigen::VectorXd& q : g.configurations) q *= 3.14159265358979323846 / 180.0;
  }
  const Eigen::VectorXd start = constraintClosedFormStart(r.model, r.set);
  const std::vector<int> parameters = {findParameter(r.model, "tool.x"),
                                       findParameter(r.model, "tool.y"),
                                       findParameter(r.model, "tool.z")};
  const ConstraintCalibrationResult fit = calibrateConstraints(r.model, r.set, parameters, {}, start);
  ASSERT_TRUE(fit.usable()) << fit.message;
  const ConstraintFitQuality q =
      assessConstraintFitQuality(r.set, constraintConsistency(r.model, r.set, fit.error));
  EXPECT_TRUE(q.poor);
  EXPECT_GT(q.distance_error_mm, 10.0);
  EXPECT_GT(q.distance_ratio, 20.0);
  EXPECT_NE(q.message.find("the known distances are missed by"), std::string::npos) << q.message;
}

TEST(ConstraintFitQuality, ContactsFarFromTheirPointsArePoorToo) {
  const Recording r = recording();
  Eigen::VectorXd wrong = r.truth;
  wrong[findParameter(r.model, "j2.theta")] += 0.1;  // 100 mrad: millimetres at the ball
  const ConstraintFitQuality q =
      assessConstraintFitQuality(r.set, constraintConsistency(r.model, r.set, wrong));
  EXPECT_TRUE(q.poor);
  EXPECT_GT(q.contact_ratio, 20.0);
  EXPECT_NE(q.message.find("the contacts sit"), std::string::npos) << q.message;
}

}  // namespace
}  // namespace kincal
