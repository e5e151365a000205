#include "kincal/io/program_csv.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "io/detail/decimal_text.hpp"
#include "kincal/input_error.hpp"
#include "kincal/deploy/inverse_kinematics.hpp"
#include "kincal/io/atomic_file.hpp"

namespace kincal {
namespace {

/// Revolute joint values stated in deg whose magnitudes all stay below this (about 2 pi) look
/// like radians.
constexpr double kSmallestPlausibleJoint_deg = 6.3;
/// Revolute joint values stated in rad with a magnitude above this (two turns) look like degrees.
constexpr double kLargestPlausibleJoint_rad = 4.0 * kPi;
/// TCP positions stated in mm whose magnitudes all stay below this look like metres.
constexpr double kSmallestPlausiblePosition_mm = 5.0;
/// TCP positions stated in m with a magnitude above this look like millimetres.
constexpr double kLargestPlausiblePosition_m = 50.0;

/// What a column holds.
enum class ColumnKind { kTarget, kJoint, kX, kY, kZ, kRoll, kPitch, kYaw };

/// One header column, resolved against the model.
struct Column {
  std::string header;  ///< as written
  ColumnKind kind = ColumnKind::kTarget;
  int joint = -1;                  ///< for kJoint
  bool angle = false;              ///< a revolute joint or orientation column (else a length)
  std::string unit;                ///< "deg", "rad", "mm" or "m"
  double internal_per_unit = 1.0;  ///< rad or mm per one file unit
};

std::string trim(const std::string& text) {
  size_t begin = 0;
  size_t end = text.size();
  while (begin < end && (text[begin] == ' ' || text[begin] == '\t')) ++begin;
  while (end > begin && (text[end - 1] == ' ' || text[end - 1] == '\t')) --end;
  return text.substr(begin, end - begin);
}

/// Splits one CSV line at commas. A field may be double-quoted ("a, b"), with "" for a quote.
std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"' && trim(field).empty()) {
      quoted = true;
      field.clear();
    } else if (c == ',') {
      fields.push_back(trim(field));
      field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(trim(field));
  return fields;
}

/// A CSV field as written: quoted when it holds a comma, a quote or surrounding blanks.
std::string csvField(const std::string& text) {
  const bool plain = text.find_first_of(",\"\r\n") == std::string::npos && trim(text) == text;
  if (plain) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

/// A line of the file with its 1-based number.
struct Line {
  int number = 0;
  std::string text;
};

/// The lines that carry content: without a byte-order mark, line ends (LF or CRLF), blank lines
/// and `#` comments.
std::vector<Line> contentLines(const std::string& text) {
  std::vector<Line> lines;
  size_t start = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int number = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++number;
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string trimmed = trim(line);
    if (!trimmed.empty() && trimmed[0] != '#') lines.push_back({number, line});
    if (end == text.size()) break;
    start = end + 1;
  }
  return lines;
}

bool isRevolute(const KinematicModel& model, int joint) {
  return model.joints[static_cast<size_t>(joint)].type == JointType::kRevolute;
}

/// Reads a program for one model; holds what the header said while the rows are read.
class ProgramParser {
 public:
  ProgramParser(std::string source, const KinematicModel& model, const CsvUnits& units,
                std::vector<InputWarning>* warnings)
      : source_(std::move(source)), model_(model), units_(units), warnings_(warnings) {}

  RobotProgram parse(const std::string& text) {
    const std::vector<Line> lines = contentLines(text);
    if (lines.empty()) {
      fail(1, fmt::format("the file has no header line; expected a header such as '{}' (joint "
                          "targets) or 'target,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg' "
                          "(Cartesian targets) followed by one row per target",
                          exampleJointHeader()));
    }
    RobotProgram program;
    program.source = source_;
    parseHeader(lines.front(), &program);
    if (lines.size() == 1) {
      fail(lines.front().number,
           "no targets: the file has a header but no data rows; expected one row per target");
    }
    for (size_t i = 1; i < lines.size(); ++i) {
      program.targets.push_back(parseRow(lines[i], static_cast<int>(i), program));
    }
    warnAboutUnits(lines.front().number);
    return program;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(source_, line, message);
  }

  void warn(int line, const std::string& message) const {
    if (warnings_ != nullptr) warnings_->push_back({source_, line, message});
  }

  std::string exampleJointHeader() const {
    std::string header = "target";
    for (int j = 0; j < jointCount(model_); ++j) {
      header += "," + model_.joints[static_cast<size_t>(j)].name +
                (isRevolute(model_, j) ? "_deg" : "_mm");
    }
    return header;
  }

  std::string expectedColumns() const {
    const int n = jointCount(model_);
    std::string joints;
    for (int j = 0; j < n; ++j) {
      joints += (j > 0 ? ", " : "") + model_.joints[static_cast<size_t>(j)].name;
    }
    return fmt::format(
        "expected target, the joints {} (or q1..q{}), and/or x, y, z with optional roll, pitch, "
        "yaw, each with a unit suffix (_deg or _rad for revolute joints and roll, pitch, yaw; _mm "
        "or _m for prismatic joints and x, y, z)",
        joints, n);
  }

  /// What a header name without its unit suffix stands for; false when nothing.
  bool resolveName(const std::string& name, Column* column) const {
    static const std::map<std::string, ColumnKind> kCartesian = {
        {"x", ColumnKind::kX},       {"y", ColumnKind::kY},         {"z", ColumnKind::kZ},
        {"roll", ColumnKind::kRoll}, {"pitch", ColumnKind::kPitch}, {"yaw", ColumnKind::kYaw}};
    const auto found = kCartesian.find(name);
    if (found != kCartesian.end()) {
      column->kind = found->second;
      return true;
    }
    for (int j = 0; j < jointCount(model_); ++j) {
      if (model_.joints[static_cast<size_t>(j)].name == name) {
        column->kind = ColumnKind::kJoint;
        column->joint = j;
        return true;
      }
    }
    if (name.size() >= 2 && name.size() <= 4 && name[0] == 'q' &&
        name.find_first_not_of("0123456789", 1) == std::string::npos && name[1] != '0') {
      const int index = std::stoi(name.substr(1)) - 1;
      if (index < jointCount(model_)) {
        column->kind = ColumnKind::kJoint;
        column->joint = index;
        return true;
      }
    }
    return false;
  }

  static bool isOrientation(ColumnKind kind) {
    return kind == ColumnKind::kRoll || kind == ColumnKind::kPitch || kind == ColumnKind::kYaw;
  }

  static bool isPosition(ColumnKind kind) {
    return kind == ColumnKind::kX || kind == ColumnKind::kY || kind == ColumnKind::kZ;
  }

  std::string quantity(const Column& column) const {
    if (column.kind == ColumnKind::kJoint) {
      return fmt::format("joint {} is {}", model_.joints[static_cast<size_t>(column.joint)].name,
                         column.angle ? "revolute" : "prismatic");
    }
    if (isOrientation(column.kind)) return "roll, pitch and yaw are angles";
    return "x, y and z are positions";
  }

  /// The column a header field names, with its unit settled from the suffix and the options.
  Column resolveColumn(const std::string& header, int line) const {
    Column column;
    column.header = header;
    if (header == "target") return column;
    std::string unit;
    if (!resolveName(header, &column)) {
      const size_t underscore = header.rfind('_');
      if (underscore == std::string::npos || !resolveName(header.substr(0, underscore), &column)) {
        fail(line, fmt::format("unknown column '{}'; {}", header, expectedColumns()));
      }
      unit = header.substr(underscore + 1);
    }
    column.angle = (column.kind == ColumnKind::kJoint && isRevolute(model_, column.joint)) ||
                   isOrientation(column.kind);
    const std::string base = header.substr(0, header.size() - (unit.empty() ? 0 : unit.size() + 1));
    if (!unit.empty()) {
      const bool known =
          column.angle ? parseAngleUnit(unit).has_value() : parseLengthUnit(unit).has_value();
      if (!known) {
        fail(line,
             fmt::format("column '{}': '{}' is not a unit for it; {}, so expected {}{} or {}{}",
                         header, unit, quantity(column), base, column.angle ? "_deg" : "_mm", base,
                         column.angle ? "_rad" : "_m"));
      }
    }
    const std::optional<std::string> option =
        column.angle
            ? (units_.angle ? std::optional<std::string>(unitName(*units_.angle)) : std::nullopt)
            : (units_.length ? std::optional<std::string>(unitName(*units_.length)) : std::nullopt);
    if (!unit.empty() && option && *option != unit) {
      fail(line, fmt::format("column '{}': contradictory units: the header says {} but the {} "
                             "unit given as an option is {} (--{}-unit {})",
                             header, unit, column.angle ? "angle" : "length", *option,
                             column.angle ? "angle" : "length", *option));
    }
    if (unit.empty() && !option) {
      fail(line,
           fmt::format("column '{}' states no unit; name it {}{} or {}{}, or give the {} unit "
                       "of columns without a suffix as an option (--{}-unit {})",
                       header, base, column.angle ? "_deg" : "_mm", base,
                       column.angle ? "_rad" : "_m", column.angle ? "angle" : "length",
                       column.angle ? "angle" : "length", column.angle ? "deg|rad" : "mm|m"));
    }
    column.unit = unit.empty() ? *option : unit;
    column.internal_per_unit = column.angle ? radiansPer(*parseAngleUnit(column.unit))
                                            : millimetresPer(*parseLengthUnit(column.unit));
    return column;
  }

  std::string what(const Column& column) const {
    static const std::map<ColumnKind, const char*> kNames = {
        {ColumnKind::kX, "x"},       {ColumnKind::kY, "y"},         {ColumnKind::kZ, "z"},
        {ColumnKind::kRoll, "roll"}, {ColumnKind::kPitch, "pitch"}, {ColumnKind::kYaw, "yaw"}};
    if (column.kind == ColumnKind::kTarget) return "the target label";
    if (column.kind == ColumnKind::kJoint) {
      return "joint " + model_.joints[static_cast<size_t>(column.joint)].name;
    }
    return kNames.at(column.kind);
  }

  bool hasColumn(ColumnKind kind, int joint = -1) const {
    for (const Column& column : columns_) {
      if (column.kind == kind && column.joint == joint) return true;
    }
    return false;
  }

  /// "'y' (y_mm or y_m), 'z' (z_mm or z_m)" for the names of `group` the header lacks.
  std::string missingOf(const std::vector<std::pair<ColumnKind, const char*>>& group,
                        const char* unit_a, const char* unit_b) const {
    std::string list;
    for (const auto& [kind, name] : group) {
      if (hasColumn(kind)) continue;
      list += fmt::format("{}'{}' ({}_{} or {}_{})", list.empty() ? "" : ", ", name, name, unit_a,
                          name, unit_b);
    }
    return list;
  }

  void parseHeader(const Line& line, RobotProgram* program) {
    const std::vector<std::string> fields = splitFields(line.text);
    for (size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].empty()) {
        fail(line.number,
             fmt::format("column {} of the header has no name; {}", i + 1, expectedColumns()));
      }
      const Column column = resolveColumn(fields[i], line.number);
      for (const Column& earlier : columns_) {
        if (earlier.kind != column.kind || earlier.joint != column.joint) continue;
        if (earlier.header == column.header) {
          fail(line.number, fmt::format("duplicate column '{}'", column.header));
        }
        fail(line.number, fmt::format("column '{}' duplicates column '{}' (both are {})",
                                      column.header, earlier.header, what(column)));
      }
      columns_.push_back(column);
    }
    const int n = jointCount(model_);
    int joint_columns = 0;
    for (int j = 0; j < n; ++j) joint_columns += hasColumn(ColumnKind::kJoint, j) ? 1 : 0;
    const bool any_position =
        hasColumn(ColumnKind::kX) || hasColumn(ColumnKind::kY) || hasColumn(ColumnKind::kZ);
    const bool any_orientation = hasColumn(ColumnKind::kRoll) || hasColumn(ColumnKind::kPitch) ||
                                 hasColumn(ColumnKind::kYaw);
    if (any_orientation && !any_position) {
      fail(line.number, "roll, pitch, yaw columns need the position columns x, y, z too");
    }
    if (joint_columns == 0 && !any_position) {
      fail(line.number, fmt::format("the header names neither joint columns nor a position; {}",
                                    expectedColumns()));
    }
    if (joint_columns > 0 && joint_columns < n) {
      std::string list;
      for (int j = 0; j < n; ++j) {
        if (hasColumn(ColumnKind::kJoint, j)) continue;
        const std::string& name = model_.joints[static_cast<size_t>(j)].name;
        const char* suffixes = isRevolute(model_, j) ? "_deg/_rad" : "_mm/_m";
        list += fmt::format("{}'{}' (joint {}: {}{} or q{}{})", list.empty() ? "" : ", ", name,
                            j + 1, name, suffixes, j + 1, suffixes);
      }
      fail(line.number,
           fmt::format("missing joint column{} {}; a program gives every joint of the model '{}' "
                       "or none",
                       n - joint_columns > 1 ? "s" : "", list, model_.name));
    }
    if (any_position) {
      const std::string missing = missingOf(
          {{ColumnKind::kX, "x"}, {ColumnKind::kY, "y"}, {ColumnKind::kZ, "z"}}, "mm", "m");
      if (!missing.empty()) fail(line.number, "missing position column(s) " + missing);
    }
    if (any_orientation) {
      const std::string missing = missingOf(
          {{ColumnKind::kRoll, "roll"}, {ColumnKind::kPitch, "pitch"}, {ColumnKind::kYaw, "yaw"}},
          "deg", "rad");
      if (!missing.empty()) fail(line.number, "missing orientation column(s) " + missing);
    }
    program->has_joints = joint_columns == n;
    program->has_position = any_position;
    program->has_orientation = any_orientation;
    if (program->has_joints) {
      program->joint_units.assign(static_cast<size_t>(n), "");
      for (const Column& column : columns_) {
        if (column.kind == ColumnKind::kJoint) {
          program->joint_units[static_cast<size_t>(column.joint)] = column.unit;
        }
      }
    }
  }

  ProgramTarget parseRow(const Line& line, int index, const RobotProgram& program) {
    const std::vector<std::string> fields = splitFields(line.text);
    if (fields.size() != columns_.size()) {
      fail(line.number, fmt::format("the row has {} fields, the header has {} columns",
                                    fields.size(), columns_.size()));
    }
    ProgramTarget t;
    t.source_line = line.number;
    t.label = std::to_string(index);
    if (program.has_joints) t.q = Eigen::VectorXd::Zero(jointCount(model_));
    Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < fields.size(); ++i) {
      const Column& column = columns_[i];
      const std::string& field = fields[i];
      if (column.kind == ColumnKind::kTarget) {
        if (!field.empty()) t.label = field;
        continue;
      }
      double value = 0.0;
      if (field.empty()) {
        fail(line.number, fmt::format("column '{}' is empty; expected a number", column.header));
      }
      if (!detail::parseDecimal(field, &value)) {
        fail(line.number, fmt::format("column '{}': '{}' is not a number", column.header, field));
      }
      if (!std::isfinite(value)) {
        fail(line.number,
             fmt::format("column '{}': '{}' is not a finite number", column.header, field));
      }
      const double internal = value * column.internal_per_unit;
      if (!std::isfinite(internal)) {
        fail(line.number, fmt::format("column '{}': '{}' {} is not a finite {} in {}",
                                      column.header, field, column.unit,
                                      column.angle ? "angle" : "length",
                                      column.angle ? "rad" : "mm"));
      }
      if (isPosition(column.kind)) {
        double& largest = largest_position_[column.unit];
        largest = std::max(largest, std::abs(value));
      }
      switch (column.kind) {
        case ColumnKind::kJoint:
          t.q[column.joint] = internal;
          if (column.angle) {
            double& largest = largest_joint_[column.unit];
            largest = std::max(largest, std::abs(value));
          }
          checkLimit(column, value, internal, line.number, program.cartesian());
          break;
        case ColumnKind::kX:
        case ColumnKind::kY:
        case ColumnKind::kZ:
          t.position_mm[static_cast<int>(column.kind) - static_cast<int>(ColumnKind::kX)] =
              internal;
          break;
        case ColumnKind::kRoll:
        case ColumnKind::kPitch:
        case ColumnKind::kYaw:
          rpy[static_cast<int>(column.kind) - static_cast<int>(ColumnKind::kRoll)] = internal;
          break;
        case ColumnKind::kTarget:
          break;
      }
    }
    if (program.has_orientation) t.roll_pitch_yaw_rad = rpy;
    const auto earlier = labels_.find(t.label);
    if (earlier != labels_.end()) {
      warn(line.number, fmt::format("target '{}' was already named on line {}; the output will "
                                    "hold both",
                                    t.label, earlier->second));
    } else {
      labels_.emplace(t.label, line.number);
    }
    return t;
  }

  void checkLimit(const Column& column, double value, double internal, int line, bool seed) const {
    const Joint& joint = model_.joints[static_cast<size_t>(column.joint)];
    if (internal >= joint.lower && internal <= joint.upper) return;
    const auto limit = [&](double bound) {
      return std::abs(bound) >= 1e300 ? std::string(bound < 0 ? "-inf" : "inf")
                                      : detail::formatInUnit(bound, column.internal_per_unit);
    };
    warn(line, fmt::format("{}joint {} = {} {} is beyond its limits [{}, {}] {}",
                           seed ? "seed: " : "", joint.name, detail::formatDecimal(value),
                           column.unit, limit(joint.lower), limit(joint.upper), column.unit));
  }

  void warnAboutUnits(int header_line) const {
    const auto largest = [&](const char* unit) {
      const auto found = largest_joint_.find(unit);
      return found == largest_joint_.end() ? -1.0 : found->second;
    };
    const auto largest_position = [&](const char* unit) {
      const auto found = largest_position_.find(unit);
      return found == largest_position_.end() ? -1.0 : found->second;
    };
    const double position_mm = largest_position("mm");
    if (position_mm > 0.0 && position_mm < kSmallestPlausiblePosition_mm) {
      warn(header_line,
           fmt::format("every x, y, z value is below {} in magnitude although the columns say mm; "
                       "were the positions written in metres? (then name the columns x_m, y_m, "
                       "z_m)",
                       kSmallestPlausiblePosition_mm));
    }
    const double position_m = largest_position("m");
    if (position_m > kLargestPlausiblePosition_m) {
      warn(header_line,
           fmt::format("x, y, z values reach {} although the columns say m; were the positions "
                       "written in millimetres? (then name the columns x_mm, y_mm, z_mm)",
                       detail::formatDecimal(position_m)));
    }
    const double deg = largest("deg");
    if (deg > 0.0 && deg < kSmallestPlausibleJoint_deg) {
      warn(header_line,
           fmt::format("every revolute joint value is below {} in magnitude although the columns "
                       "say deg; were they written in radians? (then use the suffix _rad)",
                       kSmallestPlausibleJoint_deg));
    }
    const double rad = largest("rad");
    if (rad > kLargestPlausibleJoint_rad) {
      warn(header_line,
           fmt::format("revolute joint values reach {} although the columns say rad (more than "
                       "two turns); were they written in degrees? (then use the suffix _deg)",
                       detail::formatDecimal(rad)));
    }
  }

  std::string source_;
  const KinematicModel& model_;
  CsvUnits units_;
  std::vector<InputWarning>* warnings_;
  std::vector<Column> columns_;
  std::map<std::string, int> labels_;            ///< target label -> first line with it
  std::map<std::string, double> largest_joint_;  ///< largest revolute joint magnitude per unit
  std::map<std::string, double> largest_position_;  ///< largest x, y, z magnitude per unit
};

/// The unit each joint is written in: the program's, else the options', else deg / mm.
std::vector<std::string> outputJointUnits(const RobotProgram& program, const KinematicModel& model,
                                          const CsvUnits& units) {
  if (program.has_joints && static_cast<int>(program.joint_units.size()) == jointCount(model)) {
    return program.joint_units;
  }
  std::vector<std::string> out;
  for (int j = 0; j < jointCount(model); ++j) {
    out.push_back(isRevolute(model, j) ? unitName(units.angle.value_or(AngleUnit::kDegree))
                                       : unitName(units.length.value_or(LengthUnit::kMillimetre)));
  }
  return out;
}

double internalPerUnit(const std::string& unit) {
  if (const auto angle = parseAngleUnit(unit)) return radiansPer(*angle);
  if (const auto length = parseLengthUnit(unit)) return millimetresPer(*length);
  throw InputError("program CSV: '" + unit + "' is not a unit");
}

}  // namespace

RobotProgram parseProgramCsv(const std::string& text, const std::string& source_name,
                             const KinematicModel& model, const CsvUnits& units,
                             std::vector<InputWarning>* warnings) {
  return ProgramParser(source_name, model, units, warnings).parse(text);
}

RobotProgram readProgramCsv(const std::string& path, const KinematicModel& model,
                            const CsvUnits& units, std::vector<InputWarning>* warnings) {
  return parseProgramCsv(readFile(path), path, model, units, warnings);
}

std::vector<Eigen::VectorXd> jointTargets(const RobotProgram& program) {
  if (!program.has_joints) {
    throw InputError(program.source, 0, "the program has no joint columns: no joint targets");
  }
  std::vector<Eigen::VectorXd> qs;
  qs.reserve(program.targets.size());
  for (const ProgramTarget& t : program.targets) qs.push_back(t.q);
  return qs;
}

std::vector<CartesianTarget> cartesianTargets(const RobotProgram& program) {
  if (!program.has_position) {
    throw InputError(program.source, 0, "the program has no x, y, z columns: no Cartesian targets");
  }
  std::vector<CartesianTarget> targets;
  targets.reserve(program.targets.size());
  for (const ProgramTarget& t : program.targets) {
    CartesianTarget c;
    c.position_mm = t.position_mm;
    if (t.roll_pitch_yaw_rad) {
      const Eigen::Vector3d& rpy = *t.roll_pitch_yaw_rad;
      c.orientation = rotationFromRollPitchYaw(rpy[0], rpy[1], rpy[2]);
    }
    c.seed = t.q;
    targets.push_back(std::move(c));
  }
  return targets;
}

std::string commandedProgramToCsv(const RobotProgram& program, const CompensationResult& result,
                                  const KinematicModel& model, const CsvUnits& units) {
  if (result.targets.size() != program.targets.size()) {
    throw InputError(
        fmt::format("commandedProgramToCsv: {} compensated targets for the {} "
                    "targets of {}",
                    result.targets.size(), program.targets.size(), program.source));
  }
  const std::vector<std::string> joint_units = outputJointUnits(program, model, units);
  const int n = jointCount(model);
  std::string out = fmt::format("# kincal commanded joints for {} ({}: {})\ntarget", program.source,
                                model.name, result.full_pose ? "full pose" : "position only");
  for (int j = 0; j < n; ++j) {
    out +=
        "," + model.joints[static_cast<size_t>(j)].name + "_" + joint_units[static_cast<size_t>(j)];
  }
  for (int j = 0; j < n; ++j) {
    out += ",d_" + model.joints[static_cast<size_t>(j)].name + "_" +
           joint_units[static_cast<size_t>(j)];
  }
  out += ",position_residual_mm,orientation_residual_deg,status\n";
  for (size_t i = 0; i < program.targets.size(); ++i) {
    const CompensatedTarget& t = result.targets[i];
    if (t.q_command.size() != n || t.joint_change.size() != n) {
      throw InputError(
          fmt::format("commandedProgramToCsv: target {} has {} joint values, the "
                      "model '{}' has {} joints",
                      i + 1, t.q_command.size(), model.name, n));
    }
    out += csvField(program.targets[i].label);
    for (int j = 0; j < n; ++j) {
      out += "," + detail::formatInUnit(t.q_command[j],
                                        internalPerUnit(joint_units[static_cast<size_t>(j)]));
    }
    for (int j = 0; j < n; ++j) {
      out += "," + detail::formatInUnit(t.joint_change[j],
                                        internalPerUnit(joint_units[static_cast<size_t>(j)]));
    }
    out += fmt::format(",{},{},{}\n", detail::formatDecimal(t.position_residual_mm),
                       detail::formatDecimal(t.orientation_residual_rad * kRadToDeg),
                       statusName(t.status));
  }
  return out;
}

void writeCommandedProgramCsv(const RobotProgram& program, const CompensationResult& result,
                              const KinematicModel& model, const std::string& path,
                              const CsvUnits& units) {
  struct stat out_stat {};
  struct stat in_stat {};
  if (!program.source.empty() && stat(path.c_str(), &out_stat) == 0 &&
      stat(program.source.c_str(), &in_stat) == 0 && out_stat.st_dev == in_stat.st_dev &&
      out_stat.st_ino == in_stat.st_ino) {
    throw InputError(path + ": is the program being compensated; refusing to overwrite it");
  }
  writeFileAtomically(path, commandedProgramToCsv(program, result, model, units));
}

}  // namespace kincal
