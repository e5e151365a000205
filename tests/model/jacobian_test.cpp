// The analytic identification Jacobian against central finite differences.
#include "kincal/model/jacobian.hpp"

#include <gtest/gtest.h>

#include "kincal/model/forward_kinematics.hpp"
#include "test_support.hpp"

namespace kincal {
namespace {

using testing::numericalJacobian;
using testing::randomModel;

void expectJacobiansAgree(const KinematicModel& model, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& error, Rows rows) {
  Eigen::MatrixXd J(rowsPerPose(rows), parameterCount(model));
  const Eigen::Isometry3d T = poseJacobian(model, q, error, rows, J);
  EXPECT_TRUE(T.isApprox(forwardKinematics(model, q, error), 1e-12));
  const Eigen::MatrixXd J_numeric = numericalJacobian(model, q, error, rows, 1e-6);
  for (int k = 0; k < parameterCount(model); ++k) {
    const double scale = std::max(1.0, J_numeric.col(k).norm());
    EXPECT_LT((J.col(k) - J_numeric.col(k)).norm(), 1e-6 * scale)
        << "parameter " << model.chain[static_cast<size_t>(k)].parameter_name << "\nanalytic "
        << J.col(k).transpose() << "\nnumeric  " << J_numeric.col(k).transpose();
  }
}

// Every elementary transform kind, with and without a joint variable, alone behind a lever arm.
TEST(Jacobian, EveryElementaryTransformAndJointType) {
  for (int motion = 0; motion < 2; ++motion) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int with_joint = 0; with_joint < 2; ++with_joint) {
        KinematicModel model;
        const Motion m = motion == 0 ? Motion::kTranslation : Motion::kRotation;
        model.chain.push_back({Motion::kRotation, Axis::kX, 0.3, -1, 1.0, "pre.rx", true});
        model.chain.push_back({m, static_cast<Axis>(axis), 0.2, with_joint ? 0 : -1,
                               with_joint ? -1.0 : 1.0, "under.test", true});
        model.chain.push_back({Motion::kTranslation, Axis::kX, 300, -1, 1.0, "arm.x", true});
        model.chain.push_back({Motion::kTranslation, Axis::kZ, -120, -1, 1.0, "arm.z", true});
        Eigen::VectorXd q(with_joint ? 1 : 0);
        if (with_joint) {
          model.joints.push_back({"j1", m == Motion::kRotation ? JointType::kRevolute
                                                                : JointType::kPrismatic,
                                  -10, 10});
          q[0] = 0.8;
        }
        const Eigen::VectorXd error = Eigen::VectorXd::Constant(4, 0.01);
        SCOPED_TRACE(transformSymbol(m, static_cast<Axis>(axis)) +
                     (with_joint ? " with joint" : ""));
        expectJacobiansAgree(model, q, error, Rows::kPosition);
        expectJacobiansAgree(model, q, error, Rows::kPose);
      }
    }
  }
}

TEST(Jacobian, RandomModelsRandomConfigurations) {
  Random rng(7);
  for (int trial = 0; trial < 25; ++trial) {
    const KinematicModel model = randomModel(rng, 3 + trial % 5, true);
    ASSERT_NO_THROW(validateModel(model));
    const Eigen::VectorXd q = randomConfigurations(model, 1, rng).front();
    Eigen::VectorXd error(parameterCount(model));
    for (int k = 0; k < error.size(); ++k) error[k] = rng.uniform(-0.01, 0.01);
    SCOPED_TRACE("trial " + std::to_string(trial));
    expectJacobiansAgree(model, q, error, Rows::kPose);
  }
}

TEST(Jacobian, StackedRowsBelongToTheirPoses) {
  Random rng(3);
  const KinematicModel model = randomModel(rng, 6, false);
  const auto qs = randomConfigurations(model, 4, rng);
  const Eigen::MatrixXd J = identificationJacobian(model, qs, Rows::kPosition);
  ASSERT_EQ(J.rows(), 12);
  ASSERT_EQ(J.cols(), parameterCount(model));
  for (size_t i = 0; i < qs.size(); ++i) {
    Eigen::MatrixXd Ji(3, parameterCount(model));
    poseJacobian(model, qs[i], Eigen::VectorXd::Zero(parameterCount(model)), Rows::kPosition, Ji);
    EXPECT_TRUE(J.middleRows(3 * static_cast<Eigen::Index>(i), 3).isApprox(Ji, 0.0));
  }
}

}  // namespace
}  // namespace kincal
