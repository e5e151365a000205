#include "kincal/measure/constraint_measurement.hpp"

#include <fmt/core.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "kincal/input_error.hpp"
#include "kincal/model/forward_kinematics.hpp"

namespace kincal {
namespace {

/// Joint values closer than this (rad or mm) are the same configuration.
constexpr double kSameConfiguration = 1e-12;
/// A plane group whose points spread less than this (mm) across their best line is collinear.
constexpr double kCollinearSpread_mm = 1e-3;

std::string where(const ConstraintGroup& group, int row) {
  if (row >= 0 && row < static_cast<int>(group.sources.size())) return group.sources[row] + ": ";
  if (!group.sources.empty()) return group.sources.front() + ": ";
  return "";
}

[[noreturn]] void fail(const ConstraintGroup& group, int row, const std::string& message) {
  throw InputError(where(group, row) + "group '" + group.name + "': " + message);
}

void checkRows(const ConstraintGroup& group, const KinematicModel& model) {
  const int minimum = group.kind == ConstraintKind::kPlane ? 3 : 2;
  const int rows = static_cast<int>(group.configurations.size());
  if (rows < minimum) {
    fail(group, 0,
         fmt::format("{} configuration{}; a {} group needs at least {} (its {} is unknown)", rows,
                     rows == 1 ? "" : "s", constraintKindName(group.kind), minimum,
                     group.kind == ConstraintKind::kPlane ? "plane" : "centre"));
  }
  for (int i = 0; i < rows; ++i) {
    const Eigen::VectorXd& q = group.configurations[i];
    if (q.size() != jointCount(model)) {
      fail(group, i, fmt::format("{} joint values, the model '{}' has {} joints", q.size(),
                                 model.name, jointCount(model)));
    }
    if (!q.allFinite()) fail(group, i, "a joint value is not finite");
  }
  if (!(group.sigma_mm > 0.0) || !std::isfinite(group.sigma_mm)) {
    fail(group, 0, fmt::format("contact sigma {} mm; expected a positive number", group.sigma_mm));
  }
  double spread = 0.0;
  for (int i = 1; i < rows; ++i) {
    spread = std::max(spread, (group.configurations[i] - group.configurations[0]).cwiseAbs().maxCoeff());
  }
  if (spread <= kSameConfiguration) {
    fail(group, 0,
         fmt::format("all {} configurations are identical; the group constrains nothing: move "
                     "the arm between records (null-space and re-orientation moves)",
                     rows));
  }
}

void checkPlaneNotCollinear(const ConstraintGroup& group, const KinematicModel& model) {
  const int rows = static_cast<int>(group.configurations.size());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(parameterCount(model));
  Eigen::MatrixXd points(3, rows);
  for (int i = 0; i < rows; ++i) {
    points.col(i) = forwardKinematics(model, group.configurations[i], zero, group.target).translation();
  }
  const Eigen::MatrixXd centred = points.colwise() - points.rowwise().mean();
  const Eigen::Matrix3d covariance = centred * centred.transpose() / rows;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  const double second_mm = std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
  if (second_mm < kCollinearSpread_mm) {
    fail(group, 0,
         fmt::format("the {} contact points are collinear (spread {:.3g} mm across their line); "
                     "a plane needs points that span two directions",
                     rows, second_mm));
  }
}

void checkDistance(const ConstraintSet& set, const KnownDistance& d) {
  const std::string at = d.source.empty() ? "" : d.source + ": ";
  const int groups = static_cast<int>(set.groups.size());
  for (int g : {d.group_a, d.group_b}) {
    if (g < 0 || g >= groups) {
      throw InputError(at + fmt::format("distance between groups {} and {}: group {} does not "
                                        "exist ({} groups)",
                                        d.group_a, d.group_b, g, groups));
    }
    if (set.groups[g].kind != ConstraintKind::kFixedPoint) {
      throw InputError(at + "distance to group '" + set.groups[g].name +
                       "': it is a plane group; a distance joins two fixed points");
    }
  }
  if (d.group_a == d.group_b) {
    throw InputError(at + "distance from group '" + set.groups[d.group_a].name +
                     "' to itself; expected two different groups");
  }
  if (!(d.distance_mm > 0.0) || !std::isfinite(d.distance_mm)) {
    throw InputError(at + fmt::format("distance {} mm; expected a positive number", d.distance_mm));
  }
  if (!(d.sigma_mm > 0.0) || !std::isfinite(d.sigma_mm)) {
    throw InputError(at + fmt::format("distance sigma {} mm; expected a positive number", d.sigma_mm));
  }
}

void checkPlaneRelation(const ConstraintSet& set, const PlaneRelation& r) {
  const std::string at = r.source.empty() ? "" : r.source + ": ";
  const int groups = static_cast<int>(set.groups.size());
  for (int g : {r.plane_a, r.plane_b}) {
    if (g < 0 || g >= groups || set.groups[g].kind != ConstraintKind::kPlane) {
      throw InputError(at + fmt::format("plane relation: group {} is not a plane group", g));
    }
  }
  if (r.plane_a == r.plane_b) throw InputError(at + "plane relation of a plane with itself");
  const bool angle = r.kind == PlaneRelation::Kind::kAngle;
  if (!std::isfinite(r.value) || r.value < 0.0 || (angle && r.value > 1.5707963267948966 + 1e-12)) {
    throw InputError(at + (angle ? "angle between planes outside [0, 90] deg"
                                 : "distance between planes: expected a number >= 0 (mm)"));
  }
  if (!(r.sigma > 0.0) || !std::isfinite(r.sigma)) {
    throw InputError(at + "plane relation sigma: expected a positive number");
  }
}

}  // namespace

std::string constraintKindName(ConstraintKind kind) {
  return kind == ConstraintKind::kPlane ? "plane" : "point";
}

int findGroup(const ConstraintSet& set, const std::string& name) {
  for (size_t g = 0; g < set.groups.size(); ++g) {
    if (set.groups[g].name == name) return static_cast<int>(g);
  }
  return -1;
}

int configurationCount(const ConstraintSet& set) {
  int n = 0;
  for (const ConstraintGroup& g : set.groups) n += static_cast<int>(g.configurations.size());
  return n;
}

std::vector<std::string> toolPositions(const ConstraintSet& set) {
  std::vector<std::string> out;
  for (const ConstraintGroup& g : set.groups) {
    if (std::find(out.begin(), out.end(), g.position) == out.end()) out.push_back(g.position);
  }
  return out;
}

namespace {

void requireKnownPositions(const ConstraintSet& set, const std::vector<std::string>& names,
                           const std::string& setting) {
  const std::vector<std::string> known = toolPositions(set);
  for (const std::string& name : names) {
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw InputError(fmt::format("{}: no tool position '{}'; the data have {}", setting, name, list));
  }
}

}  // namespace

PositionSplit splitByPosition(const ConstraintSet& set, const std::vector<std::string>& train,
                              const std::vector<std::string>& test,
                              const std::string& train_setting, const std::string& test_setting) {
  requireKnownPositions(set, train, train_setting);
  requireKnownPositions(set, test, test_setting);
  if (!test.empty() && train.empty()) {
    throw InputError(fmt::format("{} needs {}: without it every tool position is fitted",
                                 test_setting, train_setting));
  }
  for (const std::string& name : test) {
    if (std::find(train.begin(), train.end(), name) != train.end()) {
      throw InputError(fmt::format("{}: tool position '{}' is also trained on ({})", test_setting,
                                   name, train_setting));
    }
  }
  PositionSplit split;
  split.train = train.empty() ? set : selectPositions(set, train, true);
  if (!train.empty()) {
    split.test = test.empty() ? selectPositions(set, train, false) : selectPositions(set, test, true);
  }
  return split;
}

ConstraintSet selectPositions(const ConstraintSet& set, const std::vector<std::string>& positions,
                              bool keep) {
  ConstraintSet out;
  std::vector<int> new_index(set.groups.size(), -1);
  for (size_t g = 0; g < set.groups.size(); ++g) {
    const bool listed = std::find(positions.begin(), positions.end(), set.groups[g].position) !=
                        positions.end();
    if (listed == keep) {
      new_index[g] = static_cast<int>(out.groups.size());
      out.groups.push_back(set.groups[g]);
    }
  }
  for (const KnownDistance& d : set.distances) {
    if (d.group_a < 0 || d.group_b < 0 || d.group_a >= static_cast<int>(new_index.size()) ||
        d.group_b >= static_cast<int>(new_index.size())) {
      continue;
    }
    if (new_index[d.group_a] >= 0 && new_index[d.group_b] >= 0) {
      KnownDistance kept = d;
      kept.group_a = new_index[d.group_a];
      kept.group_b = new_index[d.group_b];
      out.distances.push_back(kept);
    }
  }
  for (const PlaneRelation& r : set.plane_relations) {
    const int size = static_cast<int>(new_index.size());
    if (r.plane_a < 0 || r.plane_b < 0 || r.plane_a >= size || r.plane_b >= size) continue;
    if (new_index[r.plane_a] >= 0 && new_index[r.plane_b] >= 0) {
      PlaneRelation kept = r;
      kept.plane_a = new_index[r.plane_a];
      kept.plane_b = new_index[r.plane_b];
      out.plane_relations.push_back(kept);
    }
  }
  if (keep) out.tracker = set.tracker;
  return out;
}

void validateConstraintSet(const ConstraintSet& set, const KinematicModel& model) {
  if (set.groups.empty() && set.tracker.measurements.empty()) {
    throw InputError("no constraint groups: nothing to calibrate from");
  }
  for (const Measurement& m : set.tracker.measurements) {
    if (m.q.size() != jointCount(model)) {
      throw InputError(set.tracker.source, m.source_line,
                       fmt::format("{} joint values, the model '{}' has {} joints", m.q.size(),
                                   model.name, jointCount(model)));
    }
  }
  for (size_t g = 0; g < set.groups.size(); ++g) {
    const ConstraintGroup& group = set.groups[g];
    if (group.name.empty()) throw InputError(fmt::format("constraint group {} has no name", g));
    if (findGroup(set, group.name) != static_cast<int>(g)) {
      fail(group, 0, "the name is used by two groups");
    }
    if (group.target >= static_cast<int>(model.targets.size())) {
      fail(group, 0, fmt::format("target {} does not exist in the model", group.target));
    }
    checkRows(group, model);
    if (group.kind == ConstraintKind::kPlane) checkPlaneNotCollinear(group, model);
  }
  for (const KnownDistance& d : set.distances) checkDistance(set, d);
  for (const PlaneRelation& r : set.plane_relations) checkPlaneRelation(set, r);
}

}  // namespace kincal
