#include "kincal/io/socket_data.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"

namespace kincal {
namespace {

namespace fs = std::filesystem;

/// The hole files of one folder, by hole number.
std::map<int, fs::path> holeFiles(const fs::path& folder) {
  static const std::regex pattern("hole_([0-9]+)\\.csv");
  std::map<int, fs::path> out;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && std::regex_match(name, m, pattern)) {
      out[std::stoi(m[1].str())] = entry.path();
    }
  }
  return out;
}

double parseValue(const std::string& text, const std::string& file, int line, int column) {
  const char* begin = text.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  while (end && (*end == ' ' || *end == '\t' || *end == '\r')) ++end;
  if (end == begin || (end && *end != '\0') || !std::isfinite(v)) {
    throw InputError(file, line,
                     fmt::format("value {} '{}' is not a finite number; expected joint values", column,
                                 text));
  }
  return v;
}

Eigen::VectorXd parseLine(const std::string& text, const KinematicModel& model,
                          const SocketReadOptions& options, const std::string& file, int line) {
  std::vector<std::string> cells;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    cells.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  const int joints = jointCount(model);
  if (static_cast<int>(cells.size()) != joints) {
    throw InputError(file, line,
                     fmt::format("{} values; expected {} joint values for the model '{}'",
                                 cells.size(), joints, model.name));
  }
  Eigen::VectorXd q(joints);
  for (int j = 0; j < joints; ++j) {
    const double scale =
        model.joints[j].type == JointType::kRevolute ? options.angle_scale : 1.0;
    q[j] = scale * parseValue(cells[j], file, line, j + 1);
  }
  return q;
}

ConstraintGroup readHole(const fs::path& file, const std::string& position, int hole,
                         const KinematicModel& model, const SocketReadOptions& options) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), 0, "cannot read the file");
  ConstraintGroup g;
  g.name = position + "/hole_" + std::to_string(hole);
  g.position = position;
  g.kind = ConstraintKind::kFixedPoint;
  g.sigma_mm = options.contact_sigma_mm;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos) continue;
    g.configurations.push_back(parseLine(text, model, options, file.string(), line));
    g.sources.push_back(fmt::format("{}:{}", file.string(), line));
  }
  if (g.configurations.empty()) throw InputError(file.string(), 0, "no configurations");
  return g;
}

void addPosition(const fs::path& folder, const std::string& position, const KinematicModel& model,
                 const SocketReadOptions& options, ConstraintSet* set) {
  const std::map<int, fs::path> holes = holeFiles(folder);
  int expected = 0;
  int previous = -1;
  for (const auto& [hole, file] : holes) {
    if (hole != expected) {
      throw InputError(file.string(), 0,
                       fmt::format("hole {} follows hole {}; expected hole_{}.csv (the holes are "
                                   "numbered from 0 without gaps)",
                                   hole, expected - 1, expected));
    }
    set->groups.push_back(readHole(file, position, hole, model, options));
    const int index = static_cast<int>(set->groups.size()) - 1;
    if (previous >= 0 && options.socket_distance_mm > 0.0) {
      set->distances.push_back({previous, index, options.socket_distance_mm,
                                options.distance_sigma_mm,
                                fmt::format("socket distance {} mm", options.socket_distance_mm)});
    }
    previous = index;
    ++expected;
  }
  if (options.socket_distance_mm > 0.0 && holes.size() == 1) {
    throw InputError(holes.begin()->second.string(), 0,
                     fmt::format("a socket distance of {} mm is given, but tool position '{}' has "
                                 "only this socket; a distance needs hole_0.csv and hole_1.csv",
                                 options.socket_distance_mm, position));
  }
}

}  // namespace

void SocketReadOptions::validate() const {
  if (!(angle_scale > 0.0)) throw InputError("angle scale must be positive");
  if (!(socket_distance_mm >= 0.0) || !std::isfinite(socket_distance_mm)) {
    throw InputError(fmt::format("socket distance {} mm; expected a positive number",
                                 socket_distance_mm));
  }
  if (!(distance_sigma_mm > 0.0) || !(contact_sigma_mm > 0.0)) {
    throw InputError("sigma of the socket distance and of the contact must be positive (mm)");
  }
}

ConstraintSet readSocketFolder(const std::string& path, const KinematicModel& model,
                               const SocketReadOptions& options) {
  options.validate();
  const fs::path root(path);
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw InputError(path, 0, "not a folder of socket recordings");
  ConstraintSet set;
  if (!holeFiles(root).empty()) {
    fs::path normal = fs::absolute(root).lexically_normal();
    if (normal.filename().empty()) normal = normal.parent_path();
    addPosition(root, normal.filename().string(), model, options, &set);
    return set;
  }
  std::vector<fs::path> folders;
  for (const fs::directory_entry& entry : fs::directory_iterator(root)) {
    if (entry.is_directory() && !holeFiles(entry.path()).empty()) folders.push_back(entry.path());
  }
  std::sort(folders.begin(), folders.end());
  if (folders.empty()) {
    throw InputError(path, 0,
                     "no hole_<k>.csv files, in the folder or in its sub-folders (one per tool "
                     "position)");
  }
  for (const fs::path& folder : folders) {
    addPosition(folder, folder.filename().string(), model, options, &set);
  }
  return set;
}

void writeSocketFolder(const ConstraintSet& set, const KinematicModel& model,
                       const std::string& path) {
  std::map<std::string, int> holes;
  std::vector<std::pair<fs::path, std::string>> files;
  for (const ConstraintGroup& g : set.groups) {
    if (g.kind != ConstraintKind::kFixedPoint) {
      throw InputError(path, 0, "group '" + g.name + "' is a plane; a socket folder holds fixed "
                                "points only (write a grouped CSV instead)");
    }
    std::string text;
    for (const Eigen::VectorXd& q : g.configurations) {
      for (int j = 0; j < jointCount(model); ++j) {
        text += fmt::format("{}{:.17g}", j == 0 ? "" : ",", q[j]);
      }
      text += "\n";
    }
    const int hole = holes[g.position]++;
    files.emplace_back(fs::path(path) / g.position / fmt::format("hole_{}.csv", hole), text);
  }
  for (const auto& [file, text] : files) {
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    if (ec) throw InputError(file.parent_path().string(), 0, "cannot create the folder: " + ec.message());
    writeFileAtomically(file.string(), text);
  }
}

}  // namespace kincal
