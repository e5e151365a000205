#include "kincal/io/urdf_patch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "io/detail/urdf_text.hpp"
#include "io/detail/xml_spans.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"
#include "kincal/model/forward_kinematics.hpp"

namespace kincal {
namespace {

using detail::metresText;
using detail::numberText;
using detail::XmlElementSpan;

/// How far (mm, rad) the patched file's forward kinematics may be from the model's before the
/// patch is refused as a bug: far above rounding, far below anything a robot notices.
constexpr double kSelfCheckMm = 1e-6;
constexpr double kSelfCheckRad = 1e-9;

/// A joint origin as URDF writes it: xyz (mm here, metres in the file) and roll, pitch, yaw.
struct Origin {
  Eigen::Vector3d xyz_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();

  Eigen::Isometry3d transform() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = xyz_mm;
    T.linear() = detail::rotationOfRpy(rpy_rad);
    return T;
  }
};

/// The origin whose transform is T: its angles those nearest to `keep`'s, or `keep`'s exactly
/// when `same_rotation` (a TCP that only translates leaves the file's angles as written).
Origin originOf(const Eigen::Isometry3d& T, const Origin& keep, bool same_rotation) {
  Origin out;
  out.xyz_mm = T.translation();
  out.rpy_rad = same_rotation ? keep.rpy_rad : detail::rollPitchYawNear(T.linear(), keep.rpy_rad);
  return out;
}

/// The product of the transforms of `row` at their nominal values (joint variables at zero).
Eigen::Isometry3d rowTransform(const KinematicModel& model, const ChainRow& row) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int k = row.first; k < row.first + row.count; ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    T = T * elementaryTransform(t.motion, t.axis, t.nominal);
  }
  return T;
}

std::string xyzText(const Eigen::Vector3d& mm) {
  return metresText(mm.x()) + " " + metresText(mm.y()) + " " + metresText(mm.z());
}

std::string rpyText(const Eigen::Vector3d& rad) {
  return numberText(rad.x()) + " " + numberText(rad.y()) + " " + numberText(rad.z());
}

/// A replacement of the bytes [begin, end) of the text.
struct TextEdit {
  size_t begin = 0;
  size_t end = 0;
  std::string text;
};

/// What the calibration made of one joint of the chain.
struct JointOrigin {
  std::string joint;
  bool fixed = true;
  Origin file;     ///< as the file has it (the nominal model)
  Origin written;  ///< calibrated
};

class UrdfPatcher {
 public:
  UrdfPatcher(const std::string& text, std::string source, const KinematicModel& calibrated,
              UrdfPatchOptions options)
      : text_(text),
        source_(std::move(source)),
        calibrated_(calibrated),
        options_(std::move(options)) {}

  UrdfPatch run() {
    UrdfImportOptions chain = options_.chain;
    chain.tcp_offset_mm.setZero();
    nominal_ = parseUrdf(text_, source_, chain);
    elements_ = detail::scanXmlElements(text_, source_);
    indexElements();
    checkRows();
    for (size_t r = 1; r + 1 < nominal_.rows.size(); ++r) origins_.push_back(jointOrigin(r));
    if (origins_.empty()) fail(0, "the chain has no joint, so there is no origin to correct");
    patch_.base_link = linkOf(origins_.front().joint, "parent");
    patch_.tip_link = linkOf(origins_.back().joint, "child");
    patch_.T_world_base_mm = rowTransform(calibrated_, calibratedRow(nominal_.rows.front().name));
    patch_.T_tip_tcp_mm = tipToTcp();
    placeTcp();
    for (const JointOrigin& o : origins_) editOrigin(o);
    std::string added;
    if (!options_.world_link.empty()) added += worldElements();
    patch_.world_link = options_.world_link;
    if (!options_.tcp_joint.empty()) added += tcpElements();
    if (!added.empty()) insertBeforeRobotEnd(added);
    patch_.text = applyEdits();
    selfCheck();
    return patch_;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(source_, line, message);
  }

  void indexElements() {
    for (size_t k = 0; k < elements_.size(); ++k) {
      if (elements_[k].parent < 0 && elements_[k].name == "robot") robot_ = static_cast<int>(k);
    }
    for (const int j : detail::childElements(elements_, robot_, "joint")) {
      const auto* name = detail::findAttribute(elements_[static_cast<size_t>(j)], "name");
      if (name != nullptr) joint_element_[name->value] = j;
      if (name != nullptr) names_.insert(name->value);
    }
    for (const int l : detail::childElements(elements_, robot_, "link")) {
      const auto* name = detail::findAttribute(elements_[static_cast<size_t>(l)], "name");
      if (name != nullptr) links_.insert(name->value);
    }
  }

  const ChainRow& calibratedRow(const std::string& name) const {
    for (const ChainRow& row : calibrated_.rows) {
      if (row.name == name) return row;
    }
    fail(0, fmt::format("the calibrated model '{}' has no row '{}': it is not the chain of this "
                        "URDF",
                        calibrated_.name, name));
  }

  /// The calibrated model must be the file's chain, transform for transform, with only the
  /// tool rotation and targets added after the last joint.
  void checkRows() const {
    for (size_t r = 0; r + 1 < nominal_.rows.size(); ++r) {
      const ChainRow& want = nominal_.rows[r];
      const ChainRow& have = calibratedRow(want.name);
      bool same = have.count == want.count;
      for (int k = 0; same && k < want.count; ++k) {
        const ElementaryTransform& a = nominal_.chain[static_cast<size_t>(want.first + k)];
        const ElementaryTransform& b = calibrated_.chain[static_cast<size_t>(have.first + k)];
        same = a.motion == b.motion && a.axis == b.axis && a.parameter_name == b.parameter_name &&
               (a.joint < 0) == (b.joint < 0) && a.joint_sign == b.joint_sign;
      }
      if (!same) {
        fail(0, fmt::format("row '{}' of the calibrated model '{}' is not the one this URDF "
                            "gives (other transforms): the model was not read from this file",
                            want.name, calibrated_.name));
      }
    }
    const ChainRow& last_joint = calibratedRow(nominal_.rows[nominal_.rows.size() - 2].name);
    for (const ChainRow& row : calibrated_.rows) {
      if (row.first < last_joint.first + last_joint.count) continue;
      for (int k = row.first; k < row.first + row.count; ++k) {
        if (calibrated_.chain[static_cast<size_t>(k)].joint >= 0) {
          fail(0, fmt::format("row '{}' of the calibrated model moves a joint after the tip "
                              "link: the model was not read from this file",
                              row.name));
        }
      }
    }
    if (jointCount(calibrated_) != jointCount(nominal_)) {
      fail(0, fmt::format("the calibrated model has {} joints, the URDF's chain {}",
                          jointCount(calibrated_), jointCount(nominal_)));
    }
  }

  const XmlElementSpan& jointElement(const std::string& joint) const {
    return elements_[static_cast<size_t>(joint_element_.at(joint))];
  }

  /// The link named by <parent link> or <child link> of a joint.
  std::string linkOf(const std::string& joint, const char* role) const {
    for (const int e : detail::childElements(elements_, joint_element_.at(joint), role)) {
      const auto* link = detail::findAttribute(elements_[static_cast<size_t>(e)], "link");
      if (link != nullptr) return link->value;
    }
    fail(jointElement(joint).line, fmt::format("joint '{}' has no <{} link>", joint, role));
  }

  /// The origin of a chain joint: the row's x y z rz ry rx, then the joint's zero offset folded
  /// in after them (Rot(axis, offset + s q) = Rot(axis, offset) Rot(axis, s q)).
  JointOrigin jointOrigin(size_t r) const {
    const ChainRow& row = nominal_.rows[r];
    const ChainRow& cal = calibratedRow(row.name);
    auto value = [](const KinematicModel& m, const ChainRow& at, int k) {
      return m.chain[static_cast<size_t>(at.first + k)].nominal;
    };
    JointOrigin o;
    o.joint = row.name;
    o.file.xyz_mm = {value(nominal_, row, 0), value(nominal_, row, 1), value(nominal_, row, 2)};
    o.file.rpy_rad = {value(nominal_, row, 5), value(nominal_, row, 4), value(nominal_, row, 3)};
    o.written.xyz_mm = {value(calibrated_, cal, 0), value(calibrated_, cal, 1),
                        value(calibrated_, cal, 2)};
    o.written.rpy_rad = {value(calibrated_, cal, 5), value(calibrated_, cal, 4),
                         value(calibrated_, cal, 3)};
    if (cal.count == 7) {
      o.fixed = false;
      const ElementaryTransform& t = calibrated_.chain[static_cast<size_t>(cal.first + 6)];
      if (t.nominal != 0.0) {
        const Eigen::Isometry3d T =
            o.written.transform() * elementaryTransform(t.motion, t.axis, t.nominal);
        o.written = originOf(T, o.written, t.motion == Motion::kTranslation);
      }
    }
    return o;
  }

  /// The tip link -> TCP: every transform after the last joint row that is not a target's.
  Eigen::Isometry3d tipToTcp() const {
    const ChainRow& last = calibratedRow(origins_.back().joint);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (size_t k = static_cast<size_t>(last.first + last.count); k < calibrated_.chain.size();
         ++k) {
      const ElementaryTransform& t = calibrated_.chain[k];
      if (t.target < 0 && !t.isJointErrorTerm()) {
        T = T * elementaryTransform(t.motion, t.axis, t.nominal);
      }
    }
    return T;
  }

  void placeTcp() {
    if (!options_.tcp_joint.empty()) {
      patch_.tcp_in_joint = options_.tcp_joint;
      return;
    }
    const Eigen::Isometry3d& T = patch_.T_tip_tcp_mm;
    if (T.matrix() == Eigen::Matrix4d::Identity()) return;
    JointOrigin& tip = origins_.back();
    if (!tip.fixed) {
      const Eigen::Vector3d p = T.translation();
      fail(jointElement(tip.joint).line,
           fmt::format("the TCP is at ({} {} {}) mm from the tip link '{}', whose joint '{}' "
                       "moves, so its origin cannot hold the TCP: name a new fixed joint for it "
                       "(--urdf-tcp-joint NAME), or end the chain at a fixed link",
                       numberText(p.x()), numberText(p.y()), numberText(p.z()), patch_.tip_link,
                       tip.joint));
    }
    tip.written = originOf(tip.written.transform() * T, tip.written, T.linear().isIdentity(0.0));
    patch_.tcp_in_joint = tip.joint;
  }

  void editOrigin(const JointOrigin& o) {
    const bool xyz = o.written.xyz_mm != o.file.xyz_mm;
    const bool rpy = o.written.rpy_rad != o.file.rpy_rad;
    if (!xyz && !rpy) return;
    patch_.changed_joints.push_back(o.joint);
    const int joint = joint_element_.at(o.joint);
    const XmlElementSpan& j = elements_[static_cast<size_t>(joint)];
    const std::vector<int> origins = detail::childElements(elements_, joint, "origin");
    if (origins.empty()) {
      const std::string indent = detail::indentationAt(text_, j.begin) + "  ";
      edits_.push_back({j.tag_end, j.tag_end,
                        fmt::format("\n{}<origin xyz=\"{}\" rpy=\"{}\"/>", indent,
                                    xyzText(o.written.xyz_mm), rpyText(o.written.rpy_rad))});
      return;
    }
    const XmlElementSpan& origin = elements_[static_cast<size_t>(origins.front())];
    auto set = [&](const char* attribute, const std::string& value) {
      const auto* span = detail::findAttribute(origin, attribute);
      if (span != nullptr) {
        edits_.push_back({span->value_begin, span->value_end, value});
      } else {
        edits_.push_back(
            {origin.tag_close, origin.tag_close, fmt::format(" {}=\"{}\"", attribute, value)});
      }
    };
    if (xyz) set("xyz", xyzText(o.written.xyz_mm));
    if (rpy) set("rpy", rpyText(o.written.rpy_rad));
  }

  /// A name for a new link or joint, refused when the file has it already.
  std::string newName(const std::string& name, const std::set<std::string>& taken,
                      const char* what) {
    if (taken.count(name) != 0 || added_.count(name) != 0) {
      fail(0, fmt::format("the file has a {} named '{}' already; choose another name", what, name));
    }
    added_.insert(name);
    return name;
  }

  std::string fixedJoint(const std::string& name, const std::string& parent,
                         const std::string& child, const Eigen::Isometry3d& T) const {
    const Origin o = originOf(T, Origin(), false);
    const std::string in = indent_ + indent_;
    return fmt::format(
        "{0}<joint name=\"{1}\" type=\"fixed\">\n{2}<parent link=\"{3}\"/>\n{2}<child "
        "link=\"{4}\"/>\n{2}<origin xyz=\"{5}\" rpy=\"{6}\"/>\n{0}</joint>\n",
        indent_, detail::xmlText(name), in, detail::xmlText(parent), detail::xmlText(child),
        xyzText(o.xyz_mm), rpyText(o.rpy_rad));
  }

  std::string linkElement(const std::string& name) const {
    return indent_ + "<link name=\"" + detail::xmlText(name) + "\"/>\n";
  }

  std::string worldElements() {
    const auto parent = std::find_if(names_.begin(), names_.end(), [&](const std::string& j) {
      return linkOf(j, "child") == patch_.base_link;
    });
    if (parent != names_.end()) {
      fail(jointElement(*parent).line,
           fmt::format("the base link '{}' is not the root (joint '{}' is its parent), so a new "
                       "link '{}' cannot be put above it",
                       patch_.base_link, *parent, options_.world_link));
    }
    const std::string link = newName(options_.world_link, links_, "link");
    const std::string joint = newName(options_.world_link + "_joint", names_, "joint");
    return linkElement(link) + fixedJoint(joint, link, patch_.base_link, patch_.T_world_base_mm);
  }

  std::string tcpElements() {
    const std::string joint = newName(options_.tcp_joint, names_, "joint");
    const std::string link = newName(options_.tcp_link, links_, "link");
    std::string out =
        fixedJoint(joint, patch_.tip_link, link, patch_.T_tip_tcp_mm) + linkElement(link);
    for (size_t k = 0; k < calibrated_.targets.size(); ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      for (const ElementaryTransform& t : calibrated_.chain) {
        if (t.target == static_cast<int>(k)) {
          T = T * elementaryTransform(t.motion, t.axis, t.nominal);
        }
      }
      const std::string target = newName(calibrated_.targets[k], links_, "link");
      out += fixedJoint(newName(target + "_joint", names_, "joint"), link, target, T) +
             linkElement(target);
    }
    return out;
  }

  void insertBeforeRobotEnd(const std::string& lines) {
    const XmlElementSpan& robot = elements_[static_cast<size_t>(robot_)];
    const size_t at = robot.end_begin;
    const std::string before = detail::indentationAt(text_, at);
    const size_t line_start = at - before.size();
    const bool own_line = line_start == 0 || text_[line_start - 1] == '\n';
    if (own_line) {
      edits_.push_back({line_start, line_start, lines});
    } else {
      edits_.push_back({at, at, "\n" + lines});
    }
  }

  std::string applyEdits() {
    std::stable_sort(edits_.begin(), edits_.end(),
                     [](const TextEdit& a, const TextEdit& b) { return a.begin > b.begin; });
    std::string out = text_;
    for (const TextEdit& e : edits_) out.replace(e.begin, e.end - e.begin, e.text);
    return out;
  }

  /// The patched file read back gives the calibrated model's forward kinematics, or the patch
  /// is refused: a backstop against writing a wrong robot.
  void selfCheck() const {
    UrdfImportOptions chain;
    chain.base_link = options_.world_link.empty() ? patch_.base_link : options_.world_link;
    chain.tip_link = options_.tcp_joint.empty() ? patch_.tip_link : options_.tcp_link;
    const KinematicModel patched = parseUrdf(patch_.text, source_ + " (patched)", chain);
    const Eigen::Isometry3d T_frame = options_.world_link.empty() ? patch_.T_world_base_mm.inverse()
                                                                  : Eigen::Isometry3d::Identity();
    const int n = jointCount(calibrated_);
    for (int trial = 0; trial < 4; ++trial) {
      Eigen::VectorXd q(n);
      for (int j = 0; j < n; ++j) q[j] = trial == 0 ? 0.0 : 0.37 * trial * (j + 1) - 0.9;
      const Eigen::Isometry3d want = T_frame * forwardKinematics(calibrated_, q);
      const Eigen::Isometry3d got = forwardKinematics(patched, q);
      const double mm = (want.translation() - got.translation()).norm();
      const double rad = Eigen::AngleAxisd(want.linear().transpose() * got.linear()).angle();
      if (!(mm <= kSelfCheckMm && rad <= kSelfCheckRad)) {
        fail(0, fmt::format("the patched URDF is {} mm and {} rad off the calibrated model "
                            "(a bug: nothing was written)",
                            mm, rad));
      }
    }
  }

  const std::string& text_;
  std::string source_;
  const KinematicModel& calibrated_;
  UrdfPatchOptions options_;
  KinematicModel nominal_;
  std::vector<XmlElementSpan> elements_;
  int robot_ = -1;
  std::map<std::string, int> joint_element_;
  std::set<std::string> names_;  ///< the file's joints
  std::set<std::string> links_;  ///< the file's links
  std::set<std::string> added_;
  std::string indent_ = "  ";
  std::vector<JointOrigin> origins_;
  std::vector<TextEdit> edits_;
  UrdfPatch patch_;
};

nlohmann::json originJson(const Eigen::Isometry3d& T_mm) {
  const Eigen::Vector3d xyz = T_mm.translation() / detail::kUrdfMillimetresPerMetre;
  const Eigen::Vector3d rpy = detail::rollPitchYaw(T_mm.linear());
  return {{"xyz_m", {xyz.x(), xyz.y(), xyz.z()}}, {"rpy_rad", {rpy.x(), rpy.y(), rpy.z()}}};
}

std::string poseText(const Eigen::Isometry3d& T_mm) {
  const Eigen::Vector3d xyz = T_mm.translation();
  const Eigen::Vector3d rpy = detail::rollPitchYaw(T_mm.linear());
  return fmt::format("xyz {} m, rpy {} rad", xyzText(xyz), rpyText(rpy));
}

}  // namespace

std::string urdfPatchSummary(const UrdfPatch& patch) {
  std::string names;
  for (const std::string& joint : patch.changed_joints)
    names += (names.empty() ? "" : ", ") + joint;
  std::string out = fmt::format("URDF: the origins of {} joints changed{}{}\n",
                                patch.changed_joints.size(), names.empty() ? "" : ": ", names);
  if (patch.world_link.empty()) {
    out += fmt::format(
        "URDF: the base link '{}' stays the root; the instrument's world frame -> "
        "'{}' (not in the URDF): {}\n",
        patch.base_link, patch.base_link, poseText(patch.T_world_base_mm));
  } else {
    out += fmt::format("URDF: the new root link '{}' -> '{}': {}\n", patch.world_link,
                       patch.base_link, poseText(patch.T_world_base_mm));
  }
  if (patch.tcp_in_joint.empty()) {
    out += fmt::format("URDF: the TCP is the origin of the tip link '{}'\n", patch.tip_link);
  } else {
    out += fmt::format("URDF: the TCP, '{}' -> TCP {}, is in joint '{}'\n", patch.tip_link,
                       poseText(patch.T_tip_tcp_mm), patch.tcp_in_joint);
  }
  return out;
}

void checkTcpHasAPlace(const KinematicModel& model, const UrdfPatchOptions& options) {
  if (!options.tcp_joint.empty() || model.rows.size() < 2) return;
  const ChainRow& tip = model.rows[model.rows.size() - 2];
  const ElementaryTransform& last = model.chain[static_cast<size_t>(tip.first + tip.count - 1)];
  if (last.joint < 0) return;
  throw InputError(
      fmt::format("the chain ends at a link whose joint '{}' moves, so the TCP "
                  "cannot go into its origin: name a new fixed joint for it "
                  "(--urdf-tcp-joint NAME), or end the chain at a fixed link",
                  tip.name));
}

UrdfPatch patchUrdf(const std::string& text, const std::string& source_name,
                    const KinematicModel& calibrated, const UrdfPatchOptions& options) {
  return UrdfPatcher(text, source_name, calibrated, options).run();
}

UrdfPatch writePatchedUrdf(const std::string& input_path, const KinematicModel& calibrated,
                           const std::string& output_path, const UrdfPatchOptions& options) {
  UrdfPatch patch = patchUrdf(readFile(input_path), input_path, calibrated, options);
  writeFileAtomically(output_path, patch.text);
  return patch;
}

nlohmann::json toJson(const UrdfPatch& patch, const std::string& file) {
  nlohmann::json world = originJson(patch.T_world_base_mm);
  world["link"] = patch.world_link;
  nlohmann::json tcp = originJson(patch.T_tip_tcp_mm);
  tcp["joint"] = patch.tcp_in_joint;
  return {{"file", file},
          {"base_link", patch.base_link},
          {"tip_link", patch.tip_link},
          {"changed_joints", patch.changed_joints},
          {"T_world_base", world},
          {"T_tip_tcp", tcp}};
}

}  // namespace kincal
