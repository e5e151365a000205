#include "kincal/campaign/constraint_simulation.hpp"

#include <fmt/core.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "kincal/campaign/simulation.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/jacobian.hpp"

namespace kincal {
namespace {

constexpr int kNewtonIterations = 60;
constexpr double kReached_mm = 1e-11;
constexpr int kAttempts = 200;

Eigen::VectorXd clampToLimits(const KinematicModel& model, Eigen::VectorXd q) {
  for (int j = 0; j < jointCount(model); ++j) {
    q[j] = std::min(std::max(q[j], model.joints[j].lower), model.joints[j].upper);
  }
  return q;
}

/// Pulls the target onto `goal` (mm) from `q`; false when it does not converge within limits.
bool pullOnto(const KinematicModel& model, const Eigen::VectorXd& error, const Eigen::Vector3d& goal,
              Eigen::VectorXd* q) {
  for (int it = 0; it < kNewtonIterations; ++it) {
    Eigen::Vector3d p;
    const Eigen::Matrix3Xd Jq = jointPositionJacobian(model, *q, error, -1, &p);
    const Eigen::Vector3d miss = goal - p;
    if (miss.norm() < kReached_mm) return withinLimits(model, *q);
    Eigen::VectorXd step = Jq.completeOrthogonalDecomposition().solve(miss);
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > 0.3) step *= 0.3 / largest;
    *q += step;
  }
  return false;
}

/// Recorded joint values: the true ones with joint noise, backlash and quantisation.
Eigen::VectorXd recorded(const SocketSimulationOptions& o, const Eigen::VectorXd& q, Random& rng) {
  Eigen::VectorXd out = q;
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    out[j] += o.joint_noise_rad * rng.gaussian();
    if (o.backlash_rad > 0.0) out[j] += (rng.uniform() < 0.5 ? -1.0 : 1.0) * o.backlash_rad;
    if (o.encoder_resolution_rad > 0.0) {
      out[j] = o.encoder_resolution_rad * std::round(out[j] / o.encoder_resolution_rad);
    }
  }
  return out;
}

Eigen::Vector3d gaussian3(Random& rng, double sigma) {
  return sigma * Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian());
}

/// Configurations that put the target on each goal (one per goal), starting near `q_ref`.
bool fillGroup(const KinematicModel& model, const Eigen::VectorXd& error,
               const SocketSimulationOptions& o, const Eigen::VectorXd& q_ref,
               const std::vector<Eigen::Vector3d>& goals, Random& rng, ConstraintGroup* group) {
  for (const Eigen::Vector3d& goal : goals) {
    bool done = false;
    for (int attempt = 0; attempt < kAttempts && !done; ++attempt) {
      Eigen::VectorXd q = q_ref;
      for (Eigen::Index j = 0; j < q.size(); ++j) q[j] += o.reorientation_rad * rng.uniform(-1.0, 1.0);
      q = clampToLimits(model, q);
      if (!pullOnto(model, error, goal + gaussian3(rng, o.contact_noise_mm), &q)) continue;
      group->configurations.push_back(recorded(o, q, rng));
      done = true;
    }
    if (!done) return false;
  }
  return true;
}

Eigen::Vector3d randomUnit(Random& rng) {
  Eigen::Vector3d v(rng.gaussian(), rng.gaussian(), rng.gaussian());
  return v.normalized();
}

/// One tool position's sockets; false when the robot cannot reach them from this reference.
bool addPosition(const KinematicModel& model, const Eigen::VectorXd& error,
                 const SocketSimulationOptions& o, int index, Random& rng, ConstraintSet* set) {
  Eigen::VectorXd q_ref = randomConfigurations(model, 1, rng).front();
  Eigen::Vector3d centre;
  jointPositionJacobian(model, q_ref, error, -1, &centre);
  const double angle = rng.uniform(-3.14159265358979, 3.14159265358979);
  const Eigen::Vector3d along(std::cos(angle), std::sin(angle), 0.0);
  ConstraintSet local;
  for (int s = 0; s < o.sockets_per_position; ++s) {
    ConstraintGroup g;
    g.position = fmt::format("position_{}", index + 1);
    g.name = fmt::format("{}/hole_{}", g.position, s);
    g.sigma_mm = o.contact_sigma_mm;
    const Eigen::Vector3d c = centre + s * o.socket_distance_mm * along;
    const std::vector<Eigen::Vector3d> goals(o.configurations_per_socket, c);
    if (!fillGroup(model, error, o, q_ref, goals, rng, &g)) return false;
    local.groups.push_back(g);
  }
  const int first = static_cast<int>(set->groups.size());
  for (ConstraintGroup& g : local.groups) set->groups.push_back(std::move(g));
  for (int s = 1; s < o.sockets_per_position && o.socket_distance_mm > 0.0; ++s) {
    set->distances.push_back({first + s - 1, first + s, o.socket_distance_mm, o.distance_sigma_mm,
                              "simulated socket distance"});
  }
  return true;
}

bool addPlane(const KinematicModel& model, const Eigen::VectorXd& error,
              const SocketSimulationOptions& o, int index, Random& rng, ConstraintSet* set) {
  const Eigen::VectorXd q_ref = randomConfigurations(model, 1, rng).front();
  Eigen::Vector3d origin;
  jointPositionJacobian(model, q_ref, error, -1, &origin);
  const Eigen::Vector3d normal = randomUnit(rng);
  const Eigen::Vector3d u = normal.unitOrthogonal();
  const Eigen::Vector3d v = normal.cross(u);
  std::vector<Eigen::Vector3d> goals;
  for (int i = 0; i < o.configurations_per_plane; ++i) {
    goals.push_back(origin + o.plane_radius_mm * (rng.uniform(-1.0, 1.0) * u + rng.uniform(-1.0, 1.0) * v));
  }
  ConstraintGroup g;
  g.kind = ConstraintKind::kPlane;
  g.position = fmt::format("plane_{}", index + 1);
  g.name = g.position;
  g.sigma_mm = o.contact_sigma_mm;
  if (!fillGroup(model, error, o, q_ref, goals, rng, &g)) return false;
  set->groups.push_back(g);
  return true;
}

}  // namespace

void SocketSimulationOptions::validate() const {
  if (positions < 0 || sockets_per_position < 1 || configurations_per_socket < 2) {
    throw InputError("simulation: expected at least 1 socket per position and 2 configurations "
                     "per socket");
  }
  if (plane_groups < 0 || (plane_groups > 0 && configurations_per_plane < 4)) {
    throw InputError("simulation: a plane group needs at least 4 configurations");
  }
  if (positions == 0 && plane_groups == 0) throw InputError("simulation: no groups asked for");
  for (double v : {socket_distance_mm, reorientation_rad, contact_noise_mm, joint_noise_rad,
                   backlash_rad, encoder_resolution_rad, plane_radius_mm}) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      throw InputError("simulation: distances, spreads and noise must be finite and >= 0");
    }
  }
  if (!(contact_sigma_mm > 0.0) || !(distance_sigma_mm > 0.0)) {
    throw InputError("simulation: sigmas must be positive");
  }
}

Eigen::Matrix3Xd jointPositionJacobian(const KinematicModel& model, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& error, int target,
                                       Eigen::Vector3d* p_out) {
  Eigen::MatrixXd J(3, parameterCount(model));
  const Eigen::Isometry3d T = poseJacobian(model, q, error, Rows::kPosition, J, target);
  if (p_out) *p_out = T.translation();
  Eigen::Matrix3Xd Jq = Eigen::Matrix3Xd::Zero(3, jointCount(model));
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    if (t.joint >= 0 && t.onPathTo(target)) Jq.col(t.joint) += t.joint_sign * J.col(k);
  }
  return Jq;
}

ConstraintSet simulateConstraintData(const KinematicModel& model, const Eigen::VectorXd& true_error,
                                     const SocketSimulationOptions& options, Random& rng) {
  options.validate();
  ConstraintSet set;
  for (int p = 0; p < options.positions; ++p) {
    int attempt = 0;
    while (!addPosition(model, true_error, options, p, rng, &set)) {
      if (++attempt == kAttempts) {
        throw InputError(fmt::format("simulation: the robot '{}' reaches no set of {} sockets {} "
                                     "mm apart from {} reference configurations",
                                     model.name, options.sockets_per_position,
                                     options.socket_distance_mm, kAttempts));
      }
    }
  }
  for (int p = 0; p < options.plane_groups; ++p) {
    int attempt = 0;
    while (!addPlane(model, true_error, options, p, rng, &set)) {
      if (++attempt == kAttempts) {
        throw InputError("simulation: the robot reaches no plane of the size asked for");
      }
    }
  }
  return set;
}

}  // namespace kincal
