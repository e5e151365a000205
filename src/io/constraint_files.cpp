#include "kincal/io/constraint_files.hpp"

#include <fmt/core.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"

namespace kincal {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

std::vector<std::string> splitCells(const std::string& text) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(text);
  while (std::getline(in, cell, ',')) {
    const size_t a = cell.find_first_not_of(" \t");
    const size_t b = cell.find_last_not_of(" \t\r");
    cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  if (!text.empty() && text.back() == ',') cells.emplace_back();
  return cells;
}

double number(const std::string& text, const std::string& column, const std::string& file,
              int line) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) {
    throw InputError(file, line, fmt::format("column '{}': '{}' is not a finite number", column, text));
  }
  return v;
}

/// Lines of a file without blank lines, with their numbers; the first is the header.
std::vector<std::pair<int, std::string>> lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot read the file");
  std::vector<std::pair<int, std::string>> out;
  std::string text;
  for (int n = 1; std::getline(in, text); ++n) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find_first_not_of(" \t") != std::string::npos) out.emplace_back(n, text);
  }
  if (out.empty()) throw InputError(path, 1, "the file has no header line");
  if (out.size() == 1) throw InputError(path, out[0].first + 1, "no rows after the header");
  return out;
}

struct GroupColumns {
  int group = -1, kind = -1, position = -1;
  std::vector<int> joint;          ///< column of each joint
  std::vector<double> joint_scale;  ///< to rad (revolute) or mm
};

GroupColumns groupColumns(const std::vector<std::string>& header, const KinematicModel& model,
                          const std::string& path, int line) {
  GroupColumns c;
  c.joint.assign(jointCount(model), -1);
  c.joint_scale.assign(jointCount(model), 1.0);
  for (int i = 0; i < static_cast<int>(header.size()); ++i) {
    const std::string& h = header[i];
    if (h == "group") c.group = i;
    else if (h == "kind") c.kind = i;
    else if (h == "position") c.position = i;
    else {
      bool known = false;
      for (int j = 0; j < jointCount(model) && !known; ++j) {
        const std::string stem = fmt::format("j{}_", j + 1);
        if (h == stem + "rad" || h == stem + "mm") known = true;
        if (h == stem + "deg") c.joint_scale[j] = kRadPerDeg, known = true;
        if (known) c.joint[j] = i;
      }
      if (!known) throw InputError(path, line, fmt::format("unknown column '{}'", h));
    }
  }
  if (c.group < 0) throw InputError(path, line, "missing column 'group'");
  for (int j = 0; j < jointCount(model); ++j) {
    if (c.joint[j] < 0) {
      throw InputError(path, line, fmt::format("missing column 'j{}_deg' or 'j{}_rad'", j + 1, j + 1));
    }
  }
  return c;
}

}  // namespace

ConstraintSet readGroupCsv(const std::string& path, const KinematicModel& model,
                           double contact_sigma_mm) {
  const auto rows = lines(path);
  const std::vector<std::string> header = splitCells(rows[0].second);
  const GroupColumns c = groupColumns(header, model, path, rows[0].first);
  ConstraintSet set;
  for (size_t r = 1; r < rows.size(); ++r) {
    const int line = rows[r].first;
    const std::vector<std::string> cells = splitCells(rows[r].second);
    if (cells.size() != header.size()) {
      throw InputError(path, line, fmt::format("the row has {} fields, the header has {} columns",
                                               cells.size(), header.size()));
    }
    const std::string& name = cells[c.group];
    if (name.empty()) throw InputError(path, line, "column 'group' is empty");
    const std::string kind = c.kind >= 0 ? cells[c.kind] : "point";
    if (kind != "point" && kind != "plane") {
      throw InputError(path, line, fmt::format("kind '{}' not understood; expected point or plane", kind));
    }
    int g = findGroup(set, name);
    if (g < 0) {
      ConstraintGroup group;
      group.name = name;
      group.kind = kind == "plane" ? ConstraintKind::kPlane : ConstraintKind::kFixedPoint;
      group.position = c.position >= 0 && !cells[c.position].empty() ? cells[c.position] : name;
      group.sigma_mm = contact_sigma_mm;
      set.groups.push_back(group);
      g = static_cast<int>(set.groups.size()) - 1;
    } else if (constraintKindName(set.groups[g].kind) != kind) {
      throw InputError(path, line, fmt::format("group '{}' is a {} group above; this row says {}",
                                               name, constraintKindName(set.groups[g].kind), kind));
    }
    Eigen::VectorXd q(jointCount(model));
    for (int j = 0; j < jointCount(model); ++j) {
      q[j] = c.joint_scale[j] * number(cells[c.joint[j]], header[c.joint[j]], path, line);
    }
    set.groups[g].configurations.push_back(q);
    set.groups[g].sources.push_back(fmt::format("{}:{}", path, line));
  }
  return set;
}

void addDistancesCsv(const std::string& path, ConstraintSet* set) {
  const auto rows = lines(path);
  const std::vector<std::string> header = splitCells(rows[0].second);
  const bool angles = header.size() >= 3 && header[2] == "angle_deg";
  const std::string sigma_column = angles ? "sigma_deg" : "sigma_mm";
  const bool with_sigma = header.size() == 4 && header[3] == sigma_column;
  if (header.size() < 3 || header[0] != "group_a" || header[1] != "group_b" ||
      (header[2] != "distance_mm" && !angles) || (header.size() == 4 && !with_sigma) ||
      header.size() > 4) {
    throw InputError(path, rows[0].first,
                     "header not understood; expected group_a,group_b,distance_mm[,sigma_mm] or "
                     "group_a,group_b,angle_deg[,sigma_deg]");
  }
  for (size_t r = 1; r < rows.size(); ++r) {
    const int line = rows[r].first;
    const std::vector<std::string> cells = splitCells(rows[r].second);
    if (cells.size() != header.size()) {
      throw InputError(path, line, fmt::format("the row has {} fields, the header has {} columns",
                                               cells.size(), header.size()));
    }
    KnownDistance d;
    for (int k = 0; k < 2; ++k) {
      const int g = findGroup(*set, cells[k]);
      if (g < 0) {
        throw InputError(path, line, fmt::format("distance to group '{}', which is not in the "
                                                 "groups file; expected a group's name",
                                                 cells[k]));
      }
      (k == 0 ? d.group_a : d.group_b) = g;
    }
    d.distance_mm = number(cells[2], header[2], path, line);
    if (with_sigma) d.sigma_mm = number(cells[3], sigma_column, path, line);
    d.source = fmt::format("{}:{}", path, line);
    const bool planes = set->groups[d.group_a].kind == ConstraintKind::kPlane &&
                        set->groups[d.group_b].kind == ConstraintKind::kPlane;
    if (angles && !planes) {
      throw InputError(path, line, "an angle joins two plane groups; these are not both planes");
    }
    if (!planes) {
      set->distances.push_back(d);
      continue;
    }
    PlaneRelation relation;
    relation.kind = angles ? PlaneRelation::Kind::kAngle : PlaneRelation::Kind::kDistance;
    relation.plane_a = d.group_a;
    relation.plane_b = d.group_b;
    relation.value = angles ? d.distance_mm * kRadPerDeg : d.distance_mm;
    relation.sigma = with_sigma ? (angles ? d.sigma_mm * kRadPerDeg : d.sigma_mm)
                                : (angles ? 0.01 * kRadPerDeg : 0.1);
    relation.source = d.source;
    set->plane_relations.push_back(relation);
  }
}

void writeGroupCsv(const ConstraintSet& set, const KinematicModel& model, const std::string& path) {
  std::string text = "group,kind,position";
  for (int j = 0; j < jointCount(model); ++j) {
    text += fmt::format(",j{}_{}", j + 1, model.joints[j].type == JointType::kRevolute ? "rad" : "mm");
  }
  text += "\n";
  for (const ConstraintGroup& g : set.groups) {
    for (const Eigen::VectorXd& q : g.configurations) {
      text += fmt::format("{},{},{}", g.name, constraintKindName(g.kind), g.position);
      for (int j = 0; j < jointCount(model); ++j) text += fmt::format(",{:.17g}", q[j]);
      text += "\n";
    }
  }
  writeFileAtomically(path, text);
}

void writeDistancesCsv(const ConstraintSet& set, const std::string& path) {
  std::string text = "group_a,group_b,distance_mm,sigma_mm\n";
  for (const KnownDistance& d : set.distances) {
    text += fmt::format("{},{},{:.17g},{:.17g}\n", set.groups[d.group_a].name,
                        set.groups[d.group_b].name, d.distance_mm, d.sigma_mm);
  }
  writeFileAtomically(path, text);
}

}  // namespace kincal
