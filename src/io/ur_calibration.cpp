#include "kincal/io/ur_calibration.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <utility>

#include "io/detail/decimal_text.hpp"
#include "io/detail/urdf_text.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"

namespace kincal {
namespace {

using detail::metresText;
using detail::numberText;

const char* const kOriginFields[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

/// The shape of a UR-form row: its parameters' suffixes, motions and axes in chain order.
struct Slot {
  const char* suffix;
  Motion motion;
  Axis axis;
};
const Slot kUrRow[7] = {
    {"x", Motion::kTranslation, Axis::kX}, {"y", Motion::kTranslation, Axis::kY},
    {"z", Motion::kTranslation, Axis::kZ}, {"rz", Motion::kRotation, Axis::kZ},
    {"ry", Motion::kRotation, Axis::kY},   {"rx", Motion::kRotation, Axis::kX},
    {"theta", Motion::kRotation, Axis::kZ}};

// --- Reading ---

class UrCalibrationReader {
 public:
  UrCalibrationReader(const std::string& text, std::string source)
      : text_(text), source_(std::move(source)) {}

  UrCalibration read() {
    YAML::Node root;
    try {
      root = YAML::Load(text_);
    } catch (const YAML::Exception& e) {
      throw InputError(source_, e.mark.line + 1, "malformed YAML: " + e.msg);
    }
    if (!root.IsMap() || !root["kinematics"]) {
      fail(root,
           "no 'kinematics:' map; a UR calibration file is kinematics: with shoulder, "
           "upper_arm, forearm, wrist_1, wrist_2, wrist_3 (x y z roll pitch yaw) and hash");
    }
    const YAML::Node kinematics = root["kinematics"];
    if (!kinematics.IsMap()) fail(kinematics, "'kinematics' must be a map");
    for (const auto& entry : kinematics) {
      if (!entry.first.IsScalar()) fail(entry.first, "a key of 'kinematics' must be a name");
      const std::string key = entry.first.Scalar();
      bool known = key == "hash";
      for (const std::string& k : kUrKinematicsKeys) known = known || key == k;
      if (!known) {
        fail(entry.first, fmt::format("unknown key '{}' in kinematics; expected shoulder, "
                                      "upper_arm, forearm, wrist_1, wrist_2, wrist_3 and hash",
                                      key));
      }
    }
    UrCalibration out;
    for (size_t k = 0; k < kUrKinematicsKeys.size(); ++k) {
      const YAML::Node origin = kinematics[kUrKinematicsKeys[k]];
      if (!origin) fail(kinematics, "kinematics has no '" + kUrKinematicsKeys[k] + "'");
      out.origins[k] = jointOrigin(origin, kUrKinematicsKeys[k]);
    }
    const YAML::Node hash = kinematics["hash"];
    if (!hash || !hash.IsScalar() || hash.Scalar().empty()) {
      fail(hash ? hash : kinematics,
           "kinematics has no hash; the driver compares it with the robot's calibration "
           "checksum (hash: calib_...)");
    }
    out.hash = hash.Scalar();
    return out;
  }

 private:
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    const int line = node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
    throw InputError(source_, line, message);
  }

  UrJointOrigin jointOrigin(const YAML::Node& node, const std::string& key) const {
    if (!node.IsMap()) fail(node, "'" + key + "' must be a map of x y z roll pitch yaw");
    for (const auto& entry : node) {
      if (!entry.first.IsScalar()) fail(entry.first, "a key of '" + key + "' must be a name");
      const std::string field = entry.first.Scalar();
      bool known = false;
      for (const char* f : kOriginFields) known = known || field == f;
      if (!known) {
        fail(entry.first,
             fmt::format("unknown key '{}' in '{}'; expected x y z roll pitch yaw", field, key));
      }
    }
    double values[6] = {};
    for (int f = 0; f < 6; ++f) {
      const YAML::Node value = node[kOriginFields[f]];
      if (!value) fail(node, fmt::format("'{}' has no '{}'", key, kOriginFields[f]));
      if (!value.IsScalar() || !detail::parseDecimal(value.Scalar(), &values[f]) ||
          !std::isfinite(values[f])) {
        fail(value, fmt::format("{}.{}: '{}' is not a finite number ({})", key, kOriginFields[f],
                                value.IsScalar() ? value.Scalar() : std::string("not a scalar"),
                                f < 3 ? "metres" : "radians"));
      }
    }
    UrJointOrigin o;
    o.xyz_mm = Eigen::Vector3d(values[0], values[1], values[2]) * detail::kUrdfMillimetresPerMetre;
    o.rpy_rad = Eigen::Vector3d(values[3], values[4], values[5]);
    return o;
  }

  const std::string& text_;
  std::string source_;
};

// --- The model in UR form ---

/// True when `row` of `model` has the UR-form transforms, named after the row.
bool isUrRow(const KinematicModel& model, const ChainRow& row) {
  if (row.count != 7) return false;
  for (int s = 0; s < 7; ++s) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(row.first + s)];
    const bool joint = s == 6;
    if (t.motion != kUrRow[s].motion || t.axis != kUrRow[s].axis || (t.joint >= 0) != joint ||
        t.parameter_name != row.name + "." + kUrRow[s].suffix || t.joint_sign != 1.0) {
      return false;
    }
  }
  return true;
}

/// The index in model.rows of each UR joint's row, or -1 when the model has no such row. A
/// row's name may carry a prefix (a URDF's tf_prefix: "left_shoulder_pan_joint").
std::array<int, 6> urRows(const KinematicModel& model) {
  std::array<int, 6> out;
  out.fill(-1);
  for (size_t j = 0; j < kUrJointNames.size(); ++j) {
    const std::string& name = kUrJointNames[j];
    for (size_t r = 0; r < model.rows.size(); ++r) {
      const std::string& row = model.rows[r].name;
      if (row.size() >= name.size() &&
          row.compare(row.size() - name.size(), name.size(), name) == 0) {
        out[j] = static_cast<int>(r);
        break;
      }
    }
  }
  return out;
}

bool complete(const std::array<int, 6>& rows) {
  for (const int r : rows) {
    if (r < 0) return false;
  }
  return true;
}

/// Throws unless the model is in UR form: the six rows, in order, each of the UR shape.
std::array<int, 6> requireUrForm(const KinematicModel& model) {
  const std::array<int, 6> rows = urRows(model);
  for (size_t j = 0; j < rows.size(); ++j) {
    if (rows[j] < 0) {
      throw InputError(fmt::format(
          "model '{}' is not in UR form: it has no row '{}' (UR's joints shoulder_pan_joint .. "
          "wrist_3_joint, each x y z rz ry rx theta); use a UR built-in (ur5e, ...), a UR URDF or "
          "a UR calibration file (--ur-calibration)",
          model.name, kUrJointNames[j]));
    }
    const ChainRow& row = model.rows[static_cast<size_t>(rows[j])];
    if (!isUrRow(model, row)) {
      throw InputError(
          fmt::format("model '{}': row '{}' is not a UR joint origin (x y z rz ry rx "
                      "and the joint's rotation about +z)",
                      model.name, row.name));
    }
    if (j > 0 && rows[j] < rows[j - 1]) {
      throw InputError(fmt::format("model '{}': row '{}' comes before '{}'", model.name, row.name,
                                   model.rows[static_cast<size_t>(rows[j - 1])].name));
    }
  }
  return rows;
}

void setRow(KinematicModel* model, const ChainRow& row, const UrJointOrigin& origin) {
  const double values[7] = {origin.xyz_mm.x(),
                            origin.xyz_mm.y(),
                            origin.xyz_mm.z(),
                            origin.rpy_rad.z(),
                            origin.rpy_rad.y(),
                            origin.rpy_rad.x(),
                            0.0};
  for (int s = 0; s < 7; ++s) model->chain[static_cast<size_t>(row.first + s)].nominal = values[s];
}

/// A six-joint model rebuilt in UR form around its base row and its trailing frame rows.
KinematicModel rebuiltInUrForm(const KinematicModel& model, const UrCalibration& calibration) {
  const bool six_revolute =
      jointCount(model) == 6 &&
      std::all_of(model.joints.begin(), model.joints.end(),
                  [](const Joint& j) { return j.type == JointType::kRevolute; });
  const bool base_first = !model.rows.empty() && model.rows.front().first == 0 &&
                          model.rows.front().count == 6 && isFrameParameter(model, 0);
  if (!six_revolute || !base_first) {
    throw InputError(
        fmt::format("model '{}' cannot take a UR calibration file: it is not a UR "
                    "model (six revolute joints after a base row)",
                    model.name));
  }
  int last_joint = -1;
  for (size_t k = 0; k < model.chain.size(); ++k) {
    if (model.chain[k].joint >= 0) last_joint = static_cast<int>(k);
  }
  KinematicModel out;
  out.name = model.name;
  out.description =
      model.description + "; geometry of a UR calibration file (" + calibration.hash + ")";
  out.targets = model.targets;
  const ChainRow& base = model.rows.front();
  out.rows.push_back(base);
  out.chain.assign(model.chain.begin(), model.chain.begin() + base.count);
  for (size_t j = 0; j < 6; ++j) {
    Joint joint = model.joints[j];
    joint.name = kUrJointNames[j];
    out.joints.push_back(joint);
    ChainRow row{kUrJointNames[j], RowConvention::kElementary, parameterCount(out), 7};
    for (int s = 0; s < 7; ++s) {
      ElementaryTransform t;
      t.motion = kUrRow[s].motion;
      t.axis = kUrRow[s].axis;
      t.parameter_name = row.name + "." + kUrRow[s].suffix;
      if (s == 6) t.joint = static_cast<int>(j);
      out.chain.push_back(t);
    }
    out.rows.push_back(row);
    setRow(&out, row, calibration.origins[j]);
  }
  for (const ChainRow& row : model.rows) {
    if (row.first <= last_joint) continue;
    bool frame = true;
    for (int k = row.first; k < row.first + row.count; ++k)
      frame = frame && isFrameParameter(model, k);
    if (!frame) {
      throw InputError(
          fmt::format("model '{}': row '{}' after the last joint is not a tool or "
                      "target row, and a UR calibration file has no place for it",
                      model.name, row.name));
    }
    ChainRow moved = row;
    moved.first = parameterCount(out);
    out.chain.insert(out.chain.end(), model.chain.begin() + row.first,
                     model.chain.begin() + row.first + row.count);
    out.rows.push_back(moved);
  }
  validateModel(out);
  return out;
}

Eigen::Isometry3d transformOf(const KinematicModel& model, int first, int end) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int k = first; k < end; ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    if (t.target < 0 && !t.isJointErrorTerm()) {
      T = T * elementaryTransform(t.motion, t.axis, t.nominal);
    }
  }
  return T;
}

bool sameValues(const KinematicModel& a, const KinematicModel& b, int first, int end) {
  for (int k = first; k < end; ++k) {
    if (a.chain[static_cast<size_t>(k)].nominal != b.chain[static_cast<size_t>(k)].nominal) {
      return false;
    }
  }
  return true;
}

}  // namespace

UrCalibration parseUrCalibration(const std::string& text, const std::string& source_name) {
  return UrCalibrationReader(text, source_name).read();
}

UrCalibration readUrCalibration(const std::string& path) {
  return parseUrCalibration(readFile(path), path);
}

std::string urCalibrationText(const UrCalibration& calibration) {
  std::string out = "kinematics:\n";
  for (size_t k = 0; k < kUrKinematicsKeys.size(); ++k) {
    const UrJointOrigin& o = calibration.origins[k];
    out += "  " + kUrKinematicsKeys[k] + ":\n";
    out += "    x: " + metresText(o.xyz_mm.x()) + "\n";
    out += "    y: " + metresText(o.xyz_mm.y()) + "\n";
    out += "    z: " + metresText(o.xyz_mm.z()) + "\n";
    out += "    roll: " + numberText(o.rpy_rad.x()) + "\n";
    out += "    pitch: " + numberText(o.rpy_rad.y()) + "\n";
    out += "    yaw: " + numberText(o.rpy_rad.z()) + "\n";
  }
  // A plain YAML scalar when the hash is one (calib_123...), else quoted.
  const bool plain = !calibration.hash.empty() &&
                     calibration.hash.find_first_not_of(
                         "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-.") ==
                         std::string::npos &&
                     std::isalpha(static_cast<unsigned char>(calibration.hash.front()));
  std::string quoted = "\"";
  for (const char c : calibration.hash) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  out += "  hash: " + (plain ? calibration.hash : quoted + "\"") + "\n";
  return out;
}

void writeUrCalibration(const UrCalibration& calibration, const std::string& path) {
  writeFileAtomically(path, urCalibrationText(calibration));
}

KinematicModel withUrCalibration(const KinematicModel& model, const UrCalibration& calibration) {
  if (!complete(urRows(model))) return rebuiltInUrForm(model, calibration);
  const std::array<int, 6> rows = requireUrForm(model);
  KinematicModel out = model;
  for (size_t j = 0; j < rows.size(); ++j) {
    setRow(&out, model.rows[static_cast<size_t>(rows[j])], calibration.origins[j]);
  }
  out.description =
      model.description + "; geometry of a UR calibration file (" + calibration.hash + ")";
  return out;
}

UrCalibration urCalibrationOf(const KinematicModel& nominal, const KinematicModel& calibrated,
                              const std::string& hash) {
  const std::array<int, 6> rows = requireUrForm(calibrated);
  if (nominal.chain.size() != calibrated.chain.size() || urRows(nominal) != rows) {
    throw InputError(fmt::format("model '{}' is not model '{}' with corrections (other rows)",
                                 calibrated.name, nominal.name));
  }
  const ChainRow& shoulder = calibrated.rows[static_cast<size_t>(rows[0])];
  const ChainRow& wrist_3 = calibrated.rows[static_cast<size_t>(rows[5])];
  // Rows between two UR joints have no place in the file.
  for (size_t j = 1; j < rows.size(); ++j) {
    const ChainRow& before = calibrated.rows[static_cast<size_t>(rows[j - 1])];
    const ChainRow& row = calibrated.rows[static_cast<size_t>(rows[j])];
    if (before.first + before.count != row.first) {
      throw InputError(
          fmt::format("model '{}' has transforms between '{}' and '{}', which a UR "
                      "calibration file cannot hold",
                      calibrated.name, before.name, row.name));
    }
  }
  // After wrist_3: the description's own flange and tool0 (unchanged), then the tool.
  for (int k = wrist_3.first + wrist_3.count; k < parameterCount(calibrated); ++k) {
    if (isFrameParameter(calibrated, k) || sameValues(nominal, calibrated, k, k + 1)) continue;
    throw InputError(fmt::format(
        "the calibration changed '{}', after wrist_3_joint, which a UR calibration file cannot "
        "hold (the TCP is set on the robot); hold it at nominal (--fix {})",
        calibrated.chain[static_cast<size_t>(k)].parameter_name,
        calibrated.chain[static_cast<size_t>(k)].parameter_name));
  }
  // Before the shoulder, after the base row: kept nominal by the description, so the
  // correction moves into the shoulder's origin.
  const int base_end = calibrated.rows.front().first + calibrated.rows.front().count;
  const bool base_row = isFrameParameter(calibrated, 0);
  const int pre_first = base_row ? base_end : 0;
  const Eigen::Isometry3d T_pre_correction =
      transformOf(nominal, pre_first, shoulder.first).inverse() *
      transformOf(calibrated, pre_first, shoulder.first);

  UrCalibration out;
  out.hash = hash;
  for (size_t j = 0; j < rows.size(); ++j) {
    const ChainRow& row = calibrated.rows[static_cast<size_t>(rows[j])];
    auto value = [&](int s) {
      return calibrated.chain[static_cast<size_t>(row.first + s)].nominal;
    };
    UrJointOrigin& o = out.origins[j];
    o.xyz_mm = {value(0), value(1), value(2)};
    o.rpy_rad = {value(5), value(4), value(3)};
    const bool pre_changed = j == 0 && !sameValues(nominal, calibrated, pre_first, shoulder.first);
    if (value(6) == 0.0 && !pre_changed) continue;
    Eigen::Isometry3d T = transformOf(calibrated, row.first, row.first + 7);
    if (pre_changed) T = T_pre_correction * T;
    o.xyz_mm = T.translation();
    o.rpy_rad = detail::rollPitchYawNear(T.linear(), o.rpy_rad);
  }
  return out;
}

}  // namespace kincal
