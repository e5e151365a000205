// The choice of joint error families on known ground truth: a rigid robot keeps the geometry
// alone; gravity deflection is kept, and so are joint harmonics where the robot has them; a
// family the data cannot afford is not tried; a family asked for is kept whatever the data say;
// the calibrated model holds only the families kept, and the JSON says what each gained.
#include "kincal/identify/joint_error_selection.hpp"

#include <gtest/gtest.h>

#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {
namespace {

struct Simulated {
  KinematicModel robot;
  Eigen::VectorXd truth;
  MeasurementSet data;
};

Simulated simulate(const std::string& name, double deflection_rad, double harmonic_rad,
                   int poses, std::uint64_t seed) {
  Simulated s;
  const KinematicModel nominal = builtinModel(name);
  Random rng(seed);
  s.truth = drawParameterErrors(nominal, {1.0, 5e-4}, rng);
  SimulatedJointErrors errors;
  errors.deflection_rad = deflection_rad;
  errors.harmonic_rad = harmonic_rad;
  s.robot = withSimulatedJointErrors(nominal, errors, rng, &s.truth);
  s.data = simulateMeasurements(s.robot, s.truth, randomConfigurations(nominal, poses, rng),
                                NoiseModel::gaussian(0.02), rng);
  return s;
}

CalibrationWorkflowResult calibrateDefault(const MeasurementSet& data,
                                           const JointErrorSetting& setting = {}) {
  CalibrationWorkflowOptions options;
  options.cross_validation.kind = CrossValidationRequest::Kind::kNone;
  options.joint_errors = setting;
  return runCalibrationWorkflow(builtinModel("irb140"), data, options);
}

std::vector<JointErrorFamily> keptOf(const CalibrationWorkflowResult& r) {
  std::vector<JointErrorFamily> kept;
  for (const FamilyTrial& t : r.family_trials) {
    if (!t.geometry_only && t.kept) kept.push_back(t.added);
  }
  return kept;
}

TEST(JointErrorSelection, ARigidRobotKeepsTheGeometryAlone) {
  const Simulated s = simulate("irb140", 0.0, 0.0, 100, 11);
  const CalibrationWorkflowResult r = calibrateDefault(s.data);
  ASSERT_TRUE(r.usable()) << r.message;
  ASSERT_EQ(r.family_trials.size(), 3u);  // geometry, + gravity, + harmonic
  EXPECT_TRUE(keptOf(r).empty());
  EXPECT_FALSE(hasJointErrors(r.calibratedModel()));
}

TEST(JointErrorSelection, GravityDeflectionIsKeptAndHarmonicsWhereTheRobotHasThem) {
  const Simulated gravity = simulate("irb140", 2e-3, 0.0, 100, 12);
  const CalibrationWorkflowResult g = calibrateDefault(gravity.data);
  ASSERT_TRUE(g.usable()) << g.message;
  EXPECT_EQ(keptOf(g), std::vector<JointErrorFamily>{JointErrorFamily::kGravityRegressor});
  const KinematicModel calibrated = g.calibratedModel();
  EXPECT_EQ(jointErrorFamilies(calibrated),
            std::vector<JointErrorFamily>{JointErrorFamily::kGravityRegressor});
  const nlohmann::json doc = g.toJson();
  ASSERT_TRUE(doc.contains("joint_errors"));
  EXPECT_EQ(doc["joint_errors"]["families"].size(), 3u);
  EXPECT_TRUE(doc["joint_errors"]["families"][1]["kept"].get<bool>());

  const Simulated both = simulate("irb140", 2e-3, 0.5e-3, 100, 13);
  const CalibrationWorkflowResult b = calibrateDefault(both.data);
  ASSERT_TRUE(b.usable()) << b.message;
  EXPECT_EQ(keptOf(b), (std::vector<JointErrorFamily>{JointErrorFamily::kGravityRegressor,
                                                      JointErrorFamily::kHarmonic}));
}

TEST(JointErrorSelection, AFamilyTheDataCannotAffordIsNotTried) {
  const Simulated s = simulate("irb140", 2e-3, 0.0, 25, 14);  // 75 equations
  const CalibrationWorkflowResult r = calibrateDefault(s.data);
  ASSERT_TRUE(r.usable()) << r.message;
  EXPECT_FALSE(hasJointErrors(r.model));
  EXPECT_NE(r.fullReport().find("gravity not tried: 75 equations"), std::string::npos)
      << r.fullReport();
}

TEST(JointErrorSelection, AFamilyAskedForIsKeptWhateverTheDataSay) {
  const Simulated s = simulate("irb140", 0.0, 0.0, 100, 15);
  JointErrorSetting harmonics;
  harmonics.mode = JointErrorSetting::Mode::kGiven;
  harmonics.families = {JointErrorFamily::kHarmonic};
  const CalibrationWorkflowResult r = calibrateDefault(s.data, harmonics);
  ASSERT_TRUE(r.usable()) << r.message;
  EXPECT_TRUE(r.family_trials.empty());
  EXPECT_EQ(jointErrorFamilies(r.calibratedModel()),
            std::vector<JointErrorFamily>{JointErrorFamily::kHarmonic});
}

}  // namespace
}  // namespace kincal
