#include "kincal/model/forward_kinematics.hpp"

#include <cmath>

#include "detail/chain_kernel.hpp"
#include "kincal/model/joint_errors.hpp"

namespace kincal {

double transformValue(const ElementaryTransform& transform, const Eigen::VectorXd& q,
                      double error) {
  if (transform.isJointErrorTerm()) return 0.0;  // a coefficient: the identity in the chain
  double value = transform.nominal + error;
  if (transform.joint >= 0) value += transform.joint_sign * q[transform.joint];
  return value;
}

Eigen::Isometry3d forwardKinematics(const KinematicModel& model, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& error) {
  return forwardKinematics(model, q, error, -1);
}

Eigen::Isometry3d forwardKinematics(const KinematicModel& model, const Eigen::VectorXd& q,
                                    const Eigen::VectorXd& error, int target) {
  // The frame is carried as (R, o) and each elementary transform touches only the columns it
  // changes: a third of the work of multiplying 4x4 transforms.
  // A rigid model reads the joints as given (no copy on this path).
  Eigen::VectorXd with_errors;
  if (hasJointErrors(model)) with_errors = effectiveJointValues(model, q, error);
  const Eigen::VectorXd& q_actual = hasJointErrors(model) ? with_errors : q;
  detail::Frame frame;
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    if (!t.onPathTo(target)) continue;
    const double e = error.size() == 0 ? 0.0 : error[static_cast<Eigen::Index>(k)];
    frame.apply(t, transformValue(t, q_actual, e));
  }
  Eigen::Isometry3d T_world_tcp = Eigen::Isometry3d::Identity();
  T_world_tcp.linear() = frame.R;
  T_world_tcp.translation() = frame.o;
  return T_world_tcp;
}

Eigen::Isometry3d forwardKinematics(const KinematicModel& model, const Eigen::VectorXd& q) {
  return forwardKinematics(model, q, Eigen::VectorXd());
}

}  // namespace kincal
