// Pose-dependent joint errors as model parameters, against ground truth: the joint is read at
// q + delta_q(q) by forward kinematics (and a model with its corrections applied gives the same
// pose), the identification Jacobian's columns of every family against central differences,
// the joint Jacobian of the inverse kinematics through the errors, the model file round trip,
// noise-free measurements of a robot with gravity deflection and harmonics recovered exactly,
// and the removal of regressor columns that are combinations of the others.
#include "kincal/model/joint_errors.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kincal/campaign/simulation.hpp"
#include "kincal/deploy/inverse_kinematics.hpp"
#include "kincal/identify/calibration_pipeline.hpp"
#include "kincal/identify/frame_registration.hpp"
#include "kincal/identify/levenberg_marquardt.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/model/forward_kinematics.hpp"
#include "kincal/model/gravity_torque.hpp"
#include "kincal/model/jacobian.hpp"
#include "kincal/model/joint_error_basis.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

const std::vector<JointErrorFamily> kAllFamilies = {JointErrorFamily::kGravityRegressor,
                                                    JointErrorFamily::kHarmonic};

/// The model with gravity and harmonic terms, scaled on random poses.
KinematicModel withTerms(const KinematicModel& model, std::vector<JointErrorFamily> families,
                         Random& rng) {
  JointErrorRequest request;
  request.families = std::move(families);
  return withJointErrorTerms(model, request, randomConfigurations(model, 20, rng));
}

/// Geometric errors of the paper's size and joint error coefficients up to `size_rad`.
Eigen::VectorXd randomErrors(const KinematicModel& model, double size_rad, Random& rng) {
  Eigen::VectorXd error = drawParameterErrors(model, {}, rng);
  for (int k : jointErrorParameters(model)) error[k] = rng.uniform(-size_rad, size_rad);
  return error;
}

TEST(JointErrors, ForwardKinematicsReadsTheJointAtItsErrorAndCorrectionsAgree) {
  Random rng(1);
  const KinematicModel model = withTerms(builtinModel("irb140-paper"), kAllFamilies, rng);
  ASSERT_TRUE(hasJointErrors(model));
  const KinematicModel rigid = withoutJointErrorTerms(model);
  EXPECT_EQ(parameterCount(rigid), parameterCount(builtinModel("irb140-paper")));
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = randomConfigurations(model, 1, rng)[0];
    Eigen::VectorXd error = randomErrors(model, 2e-3, rng);
    // The rigid chain at q + delta_q, with the same geometric errors, is the same pose.
    const Eigen::VectorXd delta = jointErrorsAt(model, q, error);
    EXPECT_GT(delta.cwiseAbs().maxCoeff(), 1e-5);
    Eigen::VectorXd geometric = error;
    const KinematicModel cut = withoutJointErrorTerms(model, &geometric);
    const Eigen::Isometry3d T = forwardKinematics(model, q, error);
    const Eigen::Isometry3d T_rigid = forwardKinematics(cut, q + delta, geometric);
    EXPECT_LT((T.matrix() - T_rigid.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    // withCorrections keeps the same pose: the basis is evaluated at nominal + error.
    const Eigen::Isometry3d T_corrected = forwardKinematics(withCorrections(model, error), q);
    EXPECT_LT((T.matrix() - T_corrected.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(JointErrors, TheCalibrationEvaluatorAgreesWithTheBasisDefinition) {
  Random rng(9);
  for (const std::string name : {"irb140-paper", "iiwa14"}) {
    SCOPED_TRACE(name);
    KinematicModel model = builtinModel(name);
    model = withWorldFrame(model, [&] {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
      T.translation() = Eigen::Vector3d(100, -200, 300);
      return T;
    }());
    JointErrorRequest request;
    request.families = {JointErrorFamily::kGravityRegressor, JointErrorFamily::kHarmonic,
                        JointErrorFamily::kGravityKnownMasses};
    request.gravity_base_m_s2 = Eigen::Vector3d(0.3, -0.2, -1.0).normalized() * 9.80665;
    for (size_t k = 0; k < model.chain.size(); ++k) {
      if (model.chain[k].joint < 0) continue;
      request.masses.push_back({"body", static_cast<int>(k), rng.uniform(1, 20),
                                Eigen::Vector3d(rng.uniform(-100, 100), rng.uniform(-100, 100),
                                                rng.uniform(-100, 100))});
    }
    model = withJointErrorTerms(model, request, randomConfigurations(model, 10, rng));
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = randomConfigurations(model, 1, rng)[0];
      const Eigen::VectorXd error = randomErrors(model, 2e-3, rng);
      Eigen::VectorXd fast_basis;
      Eigen::MatrixXd d_delta_dq;
      const Eigen::VectorXd fast = jointErrorsAt(model, q, error, nullptr, &fast_basis);
      const Eigen::VectorXd definition = jointErrorsAt(model, q, error, &d_delta_dq);
      EXPECT_LT((fast - definition).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((fast_basis - scaledJointErrorBasis(model, q, error)).cwiseAbs().maxCoeff(),
                1e-10);
    }
  }
}

TEST(JointErrors, ZeroCoefficientsAreTheRigidRobot) {
  Random rng(2);
  const KinematicModel rigid = builtinModel("ur5");
  const KinematicModel model = withTerms(rigid, kAllFamilies, rng);
  const Eigen::VectorXd q = randomConfigurations(model, 1, rng)[0];
  EXPECT_LT((forwardKinematics(model, q).matrix() - forwardKinematics(rigid, q).matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

TEST(JointErrors, JacobianColumnsOfEveryFamilyMatchFiniteDifferences) {
  Random rng(3);
  for (const std::string name : {"irb140-paper", "ur5", "iiwa14"}) {
    SCOPED_TRACE(name);
    const KinematicModel rigid = builtinModel(name);
    JointErrorRequest request;
    request.families = {JointErrorFamily::kGravityRegressor, JointErrorFamily::kHarmonic,
                        JointErrorFamily::kGravityKnownMasses};
    for (size_t k = 0; k < rigid.chain.size(); ++k) {
      if (rigid.chain[k].joint < 0) continue;
      request.masses.push_back({"body", static_cast<int>(k), rng.uniform(1, 20),
                                Eigen::Vector3d(rng.uniform(-100, 100), rng.uniform(-100, 100),
                                                rng.uniform(-100, 100))});
    }
    const KinematicModel model =
        withJointErrorTerms(rigid, request, randomConfigurations(rigid, 20, rng));
    ASSERT_FALSE(jointErrorParameters(model, JointErrorFamily::kGravityKnownMasses).empty());
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd q = randomConfigurations(model, 1, rng)[0];
      // At zero coefficients every column is exact; with coefficients, the coefficients' own.
      for (const double size : {0.0, 2e-3}) {
        const Eigen::VectorXd error = randomErrors(model, size, rng);
        Eigen::MatrixXd J(6, parameterCount(model));
        poseJacobian(model, q, error, Rows::kPose, J);
        const Eigen::MatrixXd J_fd = testing::numericalJacobian(model, q, error, Rows::kPose, 1e-6);
        const std::vector<int> checked =
            size == 0.0 ? defaultFreeParameters(model) : jointErrorParameters(model);
        for (int k : checked) {
          EXPECT_LT((J.col(k) - J_fd.col(k)).cwiseAbs().maxCoeff(), 2e-5)
              << model.chain[static_cast<size_t>(k)].parameter_name;
        }
      }
    }
  }
}

TEST(JointErrors, JointJacobianCarriesTheDerivativeOfTheErrors) {
  Random rng(4);
  const KinematicModel model = withTerms(builtinModel("irb140-paper"), kAllFamilies, rng);
  const Eigen::VectorXd error = randomErrors(model, 5e-3, rng);
  const Eigen::VectorXd q = randomConfigurations(model, 1, rng)[0];
  Eigen::MatrixXd J;
  jointJacobian(model, q, error, true, &J);
  const double h = 1e-6;
  for (int j = 0; j < jointCount(model); ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const Eigen::Vector3d dp = (forwardKinematics(model, qp, error).translation() -
                                forwardKinematics(model, qm, error).translation()) /
                               (2 * h);
    EXPECT_LT((J.block<3, 1>(0, j) - dp).cwiseAbs().maxCoeff(), 1e-5) << "joint " << j;
  }
}

TEST(JointErrors, ModelFileKeepsTermsScalesAndCoefficients) {
  Random rng(5);
  const KinematicModel model = withTerms(builtinModel("ur5"), kAllFamilies, rng);
  const KinematicModel calibrated = withCorrections(model, randomErrors(model, 1e-3, rng));
  const KinematicModel read = parseModelYaml(modelToYaml(calibrated), "round-trip.yaml");
  ASSERT_EQ(read.joint_errors.terms.size(), calibrated.joint_errors.terms.size());
  EXPECT_EQ(parameterNames(read), parameterNames(calibrated));
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = randomConfigurations(model, 1, rng)[0];
    EXPECT_LT((forwardKinematics(read, q).translation() -
               forwardKinematics(calibrated, q).translation())
                  .norm(),
              1e-9);
  }
  EXPECT_EQ(modelToYaml(read), modelToYaml(calibrated));
}

TEST(JointErrors, TheModelFilesOfTheRepositoryHoldTheirFamilies) {
  // A calibrated model (the gravity regressor) and a simulated true robot (known masses and
  // harmonics), as kincal wrote them; also seeds of the model file fuzzer.
  const KinematicModel calibrated =
      readModelYaml(testing::sourcePath("tests/data/joint_errors/irb140-calibrated-gravity.yaml"));
  EXPECT_EQ(jointErrorFamilies(calibrated),
            std::vector<JointErrorFamily>{JointErrorFamily::kGravityRegressor});
  const KinematicModel truth =
      readModelYaml(testing::sourcePath("tests/data/joint_errors/irb140-true-compliant.yaml"));
  EXPECT_EQ(jointErrorFamilies(truth),
            (std::vector<JointErrorFamily>{JointErrorFamily::kGravityKnownMasses,
                                           JointErrorFamily::kHarmonic}));
  EXPECT_EQ(truth.joint_errors.masses.size(), 6u);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(6, 0.3);
  EXPECT_GT(jointErrorsAt(truth, q).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(JointErrors, ModelFileErrorsNameTheLine) {
  const std::string text =
      "kincal_model: 1\nunits: {length: mm, angle: deg}\n"
      "joints: [{name: j1, type: revolute}]\n"
      "chain:\n  - row: base\n    transforms: [{rz: 0, joint: j1}, {tx: 100}]\n"
      "joint_errors:\n  terms:\n"
      "    - {name: j1.h1s, joint: j1, family: wobble, scale: 1, value: 0}\n";
  try {
    parseModelYaml(text, "bad.yaml");
    FAIL() << "accepted an unknown family";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml:9"), std::string::npos) << what;
    EXPECT_NE(what.find("family 'wobble'"), std::string::npos) << what;
  }
}

TEST(JointErrors, NoiseFreeCompliantRobotIsRecovered) {
  Random rng(6);
  for (const std::string name : {"irb140-paper", "ur5"}) {
    SCOPED_TRACE(name);
    const KinematicModel model = withTerms(builtinModel(name), kAllFamilies, rng);
    Eigen::VectorXd truth = randomErrors(model, 2e-3, rng);
    const std::vector<Eigen::VectorXd> qs = randomConfigurations(model, 120, rng);
    const MeasurementSet data = simulateMeasurements(model, truth, qs, NoiseModel::none(), rng);
    // Geometry and joint errors together, the exact redundancies (the own body's gravity
    // columns of a joint are its first harmonic, j1 and the base turn alike) removed.
    CalibrationRunOptions options;
    options.analysis.condition_threshold = 1e6;
    options.solver.max_iterations = 200;
    const CalibrationRun run =
        runCalibration(model, data, defaultFreeParameters(model), options);
    ASSERT_TRUE(run.result.usable()) << run.result.message;
    EXPECT_LT(run.result.final.rms_mm, 1e-6);
    EXPECT_GT(run.analysis.identifiable.size(), 40u);
  }
}

TEST(JointErrors, RegressorColumnsThatAreCombinationsAreLeftOut) {
  Random rng(7);
  const KinematicModel rigid = builtinModel("irb140-paper");
  const KinematicModel model = withTerms(rigid, {JointErrorFamily::kGravityRegressor}, rng);
  const size_t all = gravityRegressorTerms(rigid).size();
  EXPECT_LT(model.joint_errors.terms.size(), all);
  // The first axis is vertical: it holds no gravity torque and gets no term.
  for (const JointErrorTerm& term : model.joint_errors.terms) EXPECT_NE(term.joint, 0);
  // The torque of any masses is still in the span of the terms kept, at every pose.
  GravityModel gravity;
  for (int k = 0; k < parameterCount(rigid); ++k) {
    if (rng.uniform() < 0.5) continue;
    gravity.masses.push_back({"m" + std::to_string(k), k, rng.uniform(1, 10),
                              Eigen::Vector3d(rng.uniform(-200, 200), rng.uniform(-200, 200),
                                              rng.uniform(-200, 200))});
  }
  const std::vector<Eigen::VectorXd> qs = randomConfigurations(rigid, 80, rng);
  for (int j = 1; j < jointCount(rigid); ++j) {
    Eigen::MatrixXd B(static_cast<Eigen::Index>(qs.size()), 0);
    std::vector<JointErrorTerm> of_j;
    for (const JointErrorTerm& term : model.joint_errors.terms) {
      if (term.joint == j) of_j.push_back(term);
    }
    if (of_j.empty()) continue;
    B.resize(static_cast<Eigen::Index>(qs.size()), static_cast<Eigen::Index>(of_j.size()));
    Eigen::VectorXd tau(static_cast<Eigen::Index>(qs.size()));
    for (size_t i = 0; i < qs.size(); ++i) {
      B.row(static_cast<Eigen::Index>(i)) = jointErrorBasis(rigid, of_j, qs[i]);
      tau[static_cast<Eigen::Index>(i)] = gravityJointTorques(rigid, gravity, qs[i])[j];
    }
    const Eigen::VectorXd fit = B.colPivHouseholderQr().solve(tau);
    EXPECT_LT((B * fit - tau).norm(), 1e-8 * std::max(1.0, tau.norm())) << "joint " << j;
  }
}

TEST(JointErrors, WithoutFamiliesKeepsTheOthers) {
  Random rng(8);
  const KinematicModel model = withTerms(builtinModel("ur5"), kAllFamilies, rng);
  const KinematicModel harmonics =
      withoutJointErrorFamilies(model, {JointErrorFamily::kGravityRegressor});
  ASSERT_EQ(jointErrorFamilies(harmonics),
            std::vector<JointErrorFamily>{JointErrorFamily::kHarmonic});
  EXPECT_EQ(jointErrorParameters(harmonics).size(),
            jointErrorParameters(model, JointErrorFamily::kHarmonic).size());
  EXPECT_THROW(withJointErrorTerms(harmonics, [] {
                 JointErrorRequest r;
                 r.families = {JointErrorFamily::kHarmonic};
                 return r;
               }(), {}),
               InputError);
}

}  // namespace
}  // namespace kincal
