#include "kincal/identify/constraint_identifiability.hpp"

#include <fmt/core.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "kincal/measure/constraint_residuals.hpp"

namespace kincal {
namespace {

/// A column at most this fraction of the largest is zero but for rounding.
constexpr double kZeroColumn = 1e-9;
/// |J d_scale| below this fraction of sum |d_k| |J_k|: the scale direction is a null direction.
constexpr double kScaleNull = 1e-7;

std::string absorber(const ConstraintSet& set) {
  bool points = false, planes = false;
  for (const ConstraintGroup& g : set.groups) {
    (g.kind == ConstraintKind::kPlane ? planes : points) = true;
  }
  if (points && planes) return "the socket centres and the planes";
  return planes ? "the planes" : "the socket centres";
}

EliminationStep zeroColumnStep(const KinematicModel& model, int k, int before,
                               const std::string& absorbed_by) {
  EliminationStep s;
  s.parameter = k;
  s.name = model.chain[k].parameter_name;
  s.parameters_before = before;
  s.exactly_redundant = true;
  s.explanation = fmt::format(
      "{} acts like {}: it moves every point of a group alike, and fixed points and planes "
      "cannot tell where the set-up stands",
      s.name, absorbed_by);
  return s;
}

/// Direction of a uniform scale of the robot: every candidate translation by its current value.
bool scaleObservable(const KinematicModel& model, const Eigen::MatrixXd& J,
                     const std::vector<int>& candidates, const Eigen::VectorXd& error) {
  Eigen::VectorXd direction = Eigen::VectorXd::Zero(J.rows());
  double magnitude = 0.0;
  for (int k : candidates) {
    const ElementaryTransform& t = model.chain[k];
    if (t.isRotation() || t.joint >= 0) continue;
    const double length_mm = t.nominal + (error.size() == 0 ? 0.0 : error[k]);
    direction += length_mm * J.col(k);
    magnitude += std::abs(length_mm) * J.col(k).norm();
  }
  return magnitude > 0.0 && direction.norm() > kScaleNull * magnitude;
}

/// The Jacobian with the three directions of a rotation of the whole set-up projected out. Such
/// a rotation turns every fixed-point residual r_i into w x r_i and changes no distance and no
/// plane residual: the cost does not change, and at the solution (r = 0) the directions vanish.
/// Projecting them out shows every parameter that acts like one (the base rotations, j1.theta)
/// as the exact zero column it is at the solution.
///
/// Without a known distance, a uniform scale of the robot is such a direction too: it turns
/// every residual r into (1 + s) r, so r itself is projected out as well.
Eigen::MatrixXd withoutGauge(const ConstraintSet& set, const ConstraintResiduals& r) {
  // Tracker rows see the whole set-up: no motion of it is free then.
  if (!set.tracker.measurements.empty()) return r.jacobian;
  bool plane_distance = false;
  for (const PlaneRelation& p : set.plane_relations) {
    plane_distance = plane_distance || p.kind == PlaneRelation::Kind::kDistance;
  }
  const bool scale = set.distances.empty() && !plane_distance;  // (no tracker rows: above)
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(r.values.size(), scale ? 4 : 3);
  if (scale) {
    // Only the group rows scale with the robot; an angle between planes does not change.
    int group_rows = 0;
    for (const ConstraintGroup& g : set.groups) {
      const int n = static_cast<int>(g.configurations.size());
      group_rows += g.kind == ConstraintKind::kPlane ? n : 3 * n;
    }
    W.col(3).head(group_rows) = r.values.head(group_rows);
  }
  int row = 0;
  for (const ConstraintGroup& g : set.groups) {
    const int n = static_cast<int>(g.configurations.size());
    if (g.kind == ConstraintKind::kPlane) {
      row += n;
      continue;
    }
    for (int i = 0; i < n; ++i, row += 3) {
      const Eigen::Vector3d ri = r.values.segment<3>(row);
      for (int a = 0; a < 3; ++a) W.block<3, 1>(row, a) = Eigen::Vector3d::Unit(a).cross(ri);
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(W, Eigen::ComputeThinU);
  Eigen::MatrixXd J = r.jacobian;
  const double largest = svd.singularValues()(0);
  for (Eigen::Index a = 0; a < W.cols(); ++a) {
    if (largest <= 0.0 || svd.singularValues()(a) <= 1e-12 * largest) break;
    const Eigen::VectorXd u = svd.matrixU().col(a);
    J -= u * (u.transpose() * J);
  }
  return J;
}

int independentEquations(const ConstraintSet& set) {
  int equations = static_cast<int>(set.distances.size()) +
                  static_cast<int>(set.plane_relations.size()) + residualRows(set.tracker);
  for (const ConstraintGroup& g : set.groups) {
    const int n = static_cast<int>(g.configurations.size());
    equations += g.kind == ConstraintKind::kPlane ? n - 3 : 3 * (n - 1);
  }
  return equations;
}

}  // namespace

ConstraintIdentifiability analyzeConstraintIdentifiability(const KinematicModel& model,
                                                           const ConstraintSet& set,
                                                           const std::vector<int>& candidates,
                                                           const IdentifiabilityOptions& options,
                                                           const Eigen::VectorXd& error) {
  options.validate();
  ConstraintIdentifiability out;
  const Eigen::MatrixXd J = withoutGauge(set, constraintResiduals(model, set, error, true));
  double largest = 0.0;
  for (int k : candidates) largest = std::max(largest, J.col(k).norm());
  std::vector<int> observable;
  std::vector<EliminationStep> zero_steps;
  const std::string absorbed_by = absorber(set);
  for (int k : candidates) {
    if (J.col(k).norm() <= kZeroColumn * largest) {
      out.unobservable.push_back(k);
      zero_steps.push_back(zeroColumnStep(model, k,
                                          static_cast<int>(candidates.size() - zero_steps.size()),
                                          absorbed_by));
    } else {
      observable.push_back(k);
    }
  }
  bool plane_distance = false;
  for (const PlaneRelation& r : set.plane_relations) {
    plane_distance = plane_distance || r.kind == PlaneRelation::Kind::kDistance;
  }
  out.length_reference = !set.distances.empty() || !set.tracker.measurements.empty() ||
                         plane_distance ||
                         scaleObservable(model, J, observable, error);
  out.equations = independentEquations(set);
  out.analysis = analyzeIdentifiability(model, J, observable, options, 3);
  out.analysis.candidates = candidates;
  out.analysis.steps.insert(out.analysis.steps.begin(), zero_steps.begin(), zero_steps.end());
  out.analysis.removed.insert(out.analysis.removed.begin(), out.unobservable.begin(),
                              out.unobservable.end());
  if (!out.unobservable.empty()) {
    out.warnings.push_back(fmt::format(
        "{} parameter{} of the base pose (or acting like it) removed: {} acts like {}",
        out.unobservable.size(), out.unobservable.size() == 1 ? "" : "s",
        model.chain[out.unobservable.front()].parameter_name, absorbed_by));
  }
  if (!out.length_reference) {
    out.warnings.push_back(
        "no length reference: add a known distance (--socket-distance, a ball bar); without "
        "one the robot's scale is not observable from fixed points and planes");
  }
  out.warnings.push_back(fmt::format(
      "{} configurations in {} groups give {} independent equations: each fixed point's "
      "unknown centre takes 3, each plane 3",
      configurationCount(set), set.groups.size(), out.equations));
  return out;
}

nlohmann::json toJson(const ConstraintIdentifiability& result) {
  nlohmann::json j = toJson(result.analysis);
  nlohmann::json unobservable = nlohmann::json::array();
  for (int k : result.unobservable) unobservable.push_back(result.analysis.names[k]);
  j["unobservable"] = unobservable;
  j["length_reference"] = result.length_reference;
  j["independent_equations"] = result.equations;
  j["warnings"] = result.warnings;
  return j;
}

}  // namespace kincal
