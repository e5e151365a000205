// The default choice of joint error families over 50 simulated robots each of irb140, ur5 and
// iiwa14 (60 poses, 0.02 mm Gaussian noise per coordinate, geometric errors of 1 mm and 0.5
// mrad), its accuracy judged on 200 noise-free poses of the true robot that no fit saw:
//  - a rigid robot: the default keeps its held-out error within 2 % of the geometry alone
//    (the families must be able to say no);
//  - a robot whose joints give way under gravity by up to 2 mrad at the largest torque (random
//    link masses): the default, which must find the family by itself, comes within 10 % of a fit
//    with the true model form (the geometry and the gravity family, given). The fit that also
//    knows the true masses (one compliance per joint) is printed beside them: what knowing the
//    masses would add.
// Each robot's tally is printed. The Release build runs it (scripts/test.sh); the sanitizer run
// leaves it out (scripts/sanitize.sh): JointErrorSelection.* and the workflow tests run the
// same code there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "kincal/campaign/simulation.hpp"
#include "kincal/identify/calibration_workflow.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {
namespace {

constexpr int kSeeds = 50;
constexpr int kPoses = 60;
constexpr int kValidationPoses = 200;

/// RMS distance (mm) between the calibrated robot and the true one on `qs`.
double heldOutRms(const KinematicModel& calibrated, const KinematicModel& truth,
                  const Eigen::VectorXd& true_error, const std::vector<Eigen::VectorXd>& qs) {
  double sum = 0.0;
  for (const Eigen::VectorXd& q : qs) {
    sum += (forwardKinematics(calibrated, q).translation() -
            forwardKinematics(truth, q, true_error).translation())
               .squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(qs.size()));
}

/// The default workflow (no cross-validation: it does not change the fitted model) with the
/// joint errors set by `setting`.
KinematicModel calibrated(const KinematicModel& model, const MeasurementSet& data,
                          const JointErrorSetting& setting) {
  CalibrationWorkflowOptions options;
  options.cross_validation.kind = CrossValidationRequest::Kind::kNone;
  options.joint_errors = setting;
  const CalibrationWorkflowResult r = runCalibrationWorkflow(model, data, options);
  EXPECT_TRUE(r.usable()) << r.message;
  return r.usable() ? r.calibratedModel() : model;
}

JointErrorSetting none() {
  JointErrorSetting s;
  s.mode = JointErrorSetting::Mode::kNone;
  return s;
}

struct Tally {
  double rigid_default = 0.0, rigid_geometry = 0.0;
  double compliant_default = 0.0, compliant_true_form = 0.0, compliant_geometry = 0.0;
  double compliant_known_masses = 0.0;
  int gravity_kept_rigid = 0, gravity_kept_compliant = 0;
};

Tally runSeeds(const std::string& name) {
  const KinematicModel model = builtinModel(name);
  Tally t;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    Random rng(static_cast<std::uint64_t>(7000 + seed));
    Eigen::VectorXd truth = drawParameterErrors(model, {1.0, 5e-4}, rng);
    const std::vector<Eigen::VectorXd> qs = randomConfigurations(model, kPoses, rng);
    const std::vector<Eigen::VectorXd> validation =
        randomConfigurations(model, kValidationPoses, rng);
    const NoiseModel noise = NoiseModel::gaussian(0.02);
    // The rigid robot.
    const MeasurementSet rigid = simulateMeasurements(model, truth, qs, noise, rng);
    const KinematicModel rigid_default = calibrated(model, rigid, {});
    t.rigid_default += heldOutRms(rigid_default, model, truth, validation);
    t.rigid_geometry += heldOutRms(calibrated(model, rigid, none()), model, truth, validation);
    t.gravity_kept_rigid += hasJointErrors(rigid_default) ? 1 : 0;
    // The same robot, its joints elastic.
    SimulatedJointErrors elastic;
    elastic.deflection_rad = 2e-3;
    Eigen::VectorXd compliant_truth = truth;
    const KinematicModel compliant = withSimulatedJointErrors(model, elastic, rng, &compliant_truth);
    const MeasurementSet data = simulateMeasurements(compliant, compliant_truth, qs, noise, rng);
    const KinematicModel compliant_default = calibrated(model, data, {});
    t.compliant_default += heldOutRms(compliant_default, compliant, compliant_truth, validation);
    t.compliant_geometry +=
        heldOutRms(calibrated(model, data, none()), compliant, compliant_truth, validation);
    JointErrorSetting true_form;
    true_form.mode = JointErrorSetting::Mode::kGiven;
    true_form.families = {JointErrorFamily::kGravityRegressor};
    t.compliant_true_form +=
        heldOutRms(calibrated(model, data, true_form), compliant, compliant_truth, validation);
    JointErrorSetting known_masses;
    known_masses.mode = JointErrorSetting::Mode::kGiven;
    known_masses.families = {JointErrorFamily::kGravityKnownMasses};
    known_masses.request.masses = compliant.joint_errors.masses;
    t.compliant_known_masses +=
        heldOutRms(calibrated(model, data, known_masses), compliant, compliant_truth, validation);
    t.gravity_kept_compliant += hasJointErrors(compliant_default) ? 1 : 0;
  }
  std::printf(
      "%s, %d seeds, mean held-out rms (mm): rigid: default %.4f, geometry alone %.4f (ratio "
      "%.4f; joint errors kept on %d seeds); 2 mrad deflection: default %.4f, true model form "
      "%.4f (ratio %.4f), true masses known %.4f, geometry alone %.4f (joint errors kept on %d "
      "seeds)\n",
      name.c_str(), kSeeds, t.rigid_default / kSeeds, t.rigid_geometry / kSeeds,
      t.rigid_default / t.rigid_geometry, t.gravity_kept_rigid, t.compliant_default / kSeeds,
      t.compliant_true_form / kSeeds, t.compliant_default / t.compliant_true_form,
      t.compliant_known_masses / kSeeds, t.compliant_geometry / kSeeds, t.gravity_kept_compliant);
  return t;
}

class JointErrorsOverSeeds : public ::testing::TestWithParam<std::string> {};

TEST_P(JointErrorsOverSeeds, RigidKeepsItsAccuracyAndCompliantComesNearTheTrueForm) {
  const Tally t = runSeeds(GetParam());
  EXPECT_LE(t.rigid_default, 1.02 * t.rigid_geometry);
  EXPECT_LE(t.compliant_default, 1.10 * t.compliant_true_form);
  // The deflection is not noise: the geometry alone is far off, and the default sees it.
  EXPECT_GT(t.compliant_geometry, 3.0 * t.compliant_default);
}

INSTANTIATE_TEST_SUITE_P(Robots, JointErrorsOverSeeds,
                         ::testing::Values("irb140", "ur5", "iiwa14"));

}  // namespace
}  // namespace kincal
