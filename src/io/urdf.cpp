#include "kincal/io/urdf.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "io/detail/decimal_text.hpp"
#include "io/detail/urdf_text.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

using detail::metresText;
using detail::numberText;
using detail::rollPitchYaw;
using detail::xmlText;

/// Joint limits of this magnitude or more mean "none" (Joint's defaults are +-1e300).
constexpr double kNoLimit = 1e300;
/// How far (after normalising) a joint axis may be from +-x, +-y or +-z.
constexpr double kAxisTolerance = 1e-9;
/// URDF lengths are in metres, kincal's in millimetres.
constexpr double kMillimetresPerMetre = 1000.0;

const char* const kJointTypes = "revolute, continuous, prismatic, fixed, floating or planar";

std::string quoted(const std::string& name) { return "'" + name + "'"; }

/// "'a', 'b', 'c'", at most `max` of them.
std::string nameList(const std::vector<std::string>& names, size_t max = 40) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < max; ++i)
    out += (i > 0 ? ", " : "") + quoted(names[i]);
  if (names.size() > max) out += fmt::format(", ... ({} in all)", names.size());
  return out;
}

/// Offset of the first byte of `text` that is not valid UTF-8 or is a control character (tab,
/// line feed and carriage return allowed when `allow_line_breaks`), or npos.
size_t firstBadByte(const std::string& text, bool allow_line_breaks) {
  for (size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    const bool line_break = byte == '\t' || byte == '\n' || byte == '\r';
    if ((byte < 0x20 && !(allow_line_breaks && line_break)) || byte == 0x7F) return i;
    size_t length = 1;
    std::uint32_t code = byte;
    if (byte >= 0xF0 && byte <= 0xF4) {
      length = 4;
      code = byte & 0x07U;
    } else if (byte >= 0xE0) {
      length = byte <= 0xEF ? 3 : 0;
      code = byte & 0x0FU;
    } else if (byte >= 0xC2) {
      length = 2;
      code = byte & 0x1FU;
    } else if (byte >= 0x80) {
      length = 0;  // a continuation byte first, or an overlong C0/C1
    }
    if (length == 0 || i + length > text.size()) return i;
    for (size_t k = 1; k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next & 0xC0U) != 0x80U) return i;
      code = (code << 6) | (next & 0x3FU);
    }
    const std::uint32_t smallest = length == 2 ? 0x80 : length == 3 ? 0x800 : 0x10000;
    if (length > 1 && (code < smallest || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))) {
      return i;
    }
    i += length;
  }
  return std::string::npos;
}

/// True for valid UTF-8 without control characters: a name that an XML writer can write and a
/// reader read back unchanged.
bool isCleanText(const std::string& text) {
  return firstBadByte(text, false) == std::string::npos;
}

/// `text` with bytes that are not printable ASCII written as \xNN, for a message.
std::string shownText(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    out += byte >= 0x20 && byte < 0x7F ? std::string(1, c) : fmt::format("\\x{:02X}", byte);
  }
  return out;
}

std::string trimmed(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

/// "robot" from "path/to/robot.urdf".
std::string stemOf(const std::string& source) {
  std::string stem = source.substr(source.find_last_of('/') + 1);
  const size_t dot = stem.find_last_of('.');
  if (dot != std::string::npos && dot > 0) stem.resize(dot);
  return stem;
}

/// `base` if no name in `taken` is equal to it, else the first free `base_frame`, `base_frame_2`...
std::string freeName(const std::string& base, const std::set<std::string>& taken,
                     const std::string& suffix) {
  if (taken.count(base) == 0) return base;
  std::string name = base + "_" + suffix;
  for (int n = 2; taken.count(name) != 0; ++n) name = base + "_" + suffix + "_" + std::to_string(n);
  return name;
}

// --- urdfdom, with its console messages captured instead of printed ---

/// Collects what urdfdom reports through console_bridge while it parses.
class LogCapture : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(trimmed(text));
  }
  std::vector<std::string> errors;
};

/// urdf::parseURDF with its error messages returned in `errors` rather than printed.
/// console_bridge's output handler is process-wide, hence the lock.
urdf::ModelInterfaceSharedPtr parseWithUrdfdom(const std::string& text,
                                               std::vector<std::string>* errors) {
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  LogCapture capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    capture.errors.emplace_back(e.what());
    model.reset();
  }
  console_bridge::restorePreviousOutputHandler();
  *errors = capture.errors;
  return model;
}

// --- Reading ---

struct XmlLink {
  std::string name;
  int line = 0;
};

struct XmlJoint {
  std::string name;
  std::string type;
  std::string parent;
  std::string child;
  int line = 0;
  int parent_line = 0;
  int child_line = 0;
  const TiXmlElement* element = nullptr;
};

/// The line of `child` in `element`, or of `element` when it has no such child.
int childLine(const TiXmlElement* element, const char* child) {
  const TiXmlElement* found = element->FirstChildElement(child);
  return found != nullptr ? found->Row() : element->Row();
}

/// Reads a URDF: TinyXML (which urdfdom itself uses) for the structure with line numbers, so that
/// every error can point into the file, then urdfdom for the joints themselves.
class UrdfReader {
 public:
  UrdfReader(std::string source, UrdfImportOptions options)
      : source_(std::move(source)), options_(std::move(options)) {}

  KinematicModel read(const std::string& text) {
    checkEncoding(text);
    indexXml(text);
    checkTree();
    std::vector<std::string> errors;
    urdf_ = parseWithUrdfdom(text, &errors);
    if (!urdf_) failUrdfdom(errors);
    buildModel();
    try {
      validateModel(model_);
    } catch (const InputError& e) {
      fail(0, e.message());  // the checks above should have caught it: a backstop
    }
    return model_;
  }

  /// The masses of the links on the chain (after read): each link's <inertial> mass at its
  /// centre of mass, in the frame of the link.
  GravityModel gravity() const {
    GravityModel out;
    for (const auto& [link, frame] : link_frame_) {
      const urdf::LinkConstSharedPtr l = urdf_->getLink(link);
      if (!l || !l->inertial) continue;
      const urdf::Inertial& inertial = *l->inertial;
      const urdf::Vector3& c = inertial.origin.position;
      LinkMass m;
      m.link = link;
      m.frame = frame;
      m.mass_kg = inertial.mass;
      m.com_mm = Eigen::Vector3d(c.x, c.y, c.z) * kMillimetresPerMetre;
      const int line = links_[static_cast<size_t>(link_index_.at(link))].line;
      if (!std::isfinite(m.mass_kg) || m.mass_kg < 0.0) {
        fail(line, fmt::format("link '{}': mass {} is not a finite non-negative number", link,
                               detail::formatDecimal(inertial.mass)));
      }
      if (!m.com_mm.allFinite()) {
        fail(line, fmt::format("link '{}': the <inertial> origin is not finite", link));
      }
      if (m.mass_kg > 0.0) out.masses.push_back(m);
    }
    if (out.masses.empty()) {
      fail(0, fmt::format("no link on the chain from '{}' to '{}' has an <inertial> mass: the "
                          "gravity torques (joint compliance) need the link masses and centres "
                          "of mass",
                          base_, tip_));
    }
    return out;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(source_, line, message);
  }

  // --- The XML structure ---

  /// XML text is UTF-8 here (what URDF files are); anything else is refused before TinyXML sees
  /// it, whose UTF-8 handling reads past the end of the text on a truncated multi-byte sequence.
  void checkEncoding(const std::string& text) const {
    const size_t bad = firstBadByte(text, true);
    if (bad == std::string::npos) return;
    const size_t line_start = bad == 0 ? std::string::npos : text.rfind('\n', bad - 1);
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + bad, '\n'));
    const size_t column = bad - (line_start == std::string::npos ? 0 : line_start + 1) + 1;
    const auto byte = static_cast<unsigned char>(text[bad]);
    fail(line, fmt::format("{} (byte 0x{:02X} in column {}); a URDF is XML text in UTF-8",
                           byte < 0x80 ? "a control character that XML does not allow"
                                       : "the text is not valid UTF-8",
                           byte, column));
  }

  void indexXml(const std::string& text) {
    document_.Parse(text.c_str(), nullptr, TIXML_ENCODING_UTF8);
    if (document_.Error()) {
      fail(document_.ErrorRow(), fmt::format("malformed XML: {} (column {})", document_.ErrorDesc(),
                                             document_.ErrorCol()));
    }
    robot_ = document_.FirstChildElement("robot");
    if (robot_ == nullptr) {
      const TiXmlElement* root = document_.RootElement();
      fail(
          root != nullptr ? root->Row() : 1,
          fmt::format("no <robot> element{}; a URDF is <robot name=\"...\"> with <link> and "
                      "<joint> elements",
                      root != nullptr ? fmt::format(" (the document's root is <{}>)", root->Value())
                                      : std::string()));
    }
    if (const char* name = robot_->Attribute("name")) robot_name_ = name;
    checkName(robot_name_, "the robot's name", robot_->Row());

    for (const TiXmlElement* e = robot_->FirstChildElement("link"); e != nullptr;
         e = e->NextSiblingElement("link")) {
      const char* name = e->Attribute("name");
      if (name == nullptr || *name == '\0') fail(e->Row(), "a <link> has no name attribute");
      checkName(name, "a link name", e->Row());
      const auto earlier = link_index_.find(name);
      if (earlier != link_index_.end()) {
        fail(e->Row(), fmt::format("link '{}' is defined twice (first at line {})", name,
                                   links_[static_cast<size_t>(earlier->second)].line));
      }
      link_index_[name] = static_cast<int>(links_.size());
      links_.push_back({name, e->Row()});
    }

    for (const TiXmlElement* e = robot_->FirstChildElement("joint"); e != nullptr;
         e = e->NextSiblingElement("joint")) {
      XmlJoint joint;
      joint.element = e;
      joint.line = e->Row();
      const char* name = e->Attribute("name");
      if (name == nullptr || *name == '\0') fail(joint.line, "a <joint> has no name attribute");
      joint.name = name;
      checkName(joint.name, "a joint name", joint.line);
      const auto earlier = joint_index_.find(joint.name);
      if (earlier != joint_index_.end()) {
        fail(joint.line, fmt::format("joint '{}' is defined twice (first at line {})", joint.name,
                                     joints_[static_cast<size_t>(earlier->second)].line));
      }
      const char* type = e->Attribute("type");
      if (type == nullptr) {
        fail(joint.line,
             fmt::format("joint '{}' has no type; expected {}", joint.name, kJointTypes));
      }
      joint.type = type;
      static const std::set<std::string> kKnown = {"revolute", "continuous", "prismatic",
                                                   "fixed",    "floating",   "planar"};
      if (kKnown.count(joint.type) == 0) {
        fail(joint.line, fmt::format("joint '{}' has the unknown type '{}'; expected {}",
                                     joint.name, joint.type, kJointTypes));
      }
      joint.parent = linkOf(joint, "parent", &joint.parent_line);
      joint.child = linkOf(joint, "child", &joint.child_line);
      joint_index_[joint.name] = static_cast<int>(joints_.size());
      joints_.push_back(joint);
    }
  }

  /// Names become the model's joint and row names and are written back into URDF and YAML files:
  /// they must be text.
  void checkName(const std::string& name, const char* what, int line) const {
    if (isCleanText(name)) return;
    fail(line, fmt::format("{} '{}' is not valid UTF-8 text without control characters "
                           "(line breaks, tabs); expected a plain name",
                           what, shownText(name)));
  }

  /// The link named by the joint's <parent link="..."/> or <child link="..."/>.
  std::string linkOf(const XmlJoint& joint, const char* which, int* line) const {
    const TiXmlElement* element = joint.element->FirstChildElement(which);
    const char* link = element != nullptr ? element->Attribute("link") : nullptr;
    if (link == nullptr || *link == '\0') {
      fail(element != nullptr ? element->Row() : joint.line,
           fmt::format("joint '{}' has no <{} link=\"...\"/>", joint.name, which));
    }
    *line = element->Row();
    return link;
  }

  std::vector<std::string> linkNames() const {
    std::vector<std::string> names;
    for (const XmlLink& link : links_) names.push_back(link.name);
    return names;
  }

  /// Every joint joins two defined links, every link has at most one parent, there is no cycle
  /// and one root: the links and joints form one tree.
  void checkTree() {
    if (links_.empty()) fail(robot_->Row(), "the robot has no <link> elements");
    for (size_t j = 0; j < joints_.size(); ++j) {
      const XmlJoint& joint = joints_[j];
      for (const auto& [link, line, role] :
           {std::make_tuple(joint.parent, joint.parent_line, "parent"),
            std::make_tuple(joint.child, joint.child_line, "child")}) {
        if (link_index_.count(link) == 0) {
          fail(line, fmt::format("joint '{}' names the {} link '{}', which is not defined; the "
                                 "links are {}",
                                 joint.name, role, link, nameList(linkNames())));
        }
      }
      if (joint.parent == joint.child) {
        fail(joint.line,
             fmt::format("joint '{}' joins link '{}' to itself", joint.name, joint.parent));
      }
      const auto earlier = parent_joint_.find(joint.child);
      if (earlier != parent_joint_.end()) {
        const XmlJoint& other = joints_[static_cast<size_t>(earlier->second)];
        fail(joint.child_line,
             fmt::format("link '{}' has two parents: it is the child of joint '{}' (line {}) and "
                         "of joint '{}'; in a URDF tree every link has at most one parent joint",
                         joint.child, other.name, other.line, joint.name));
      }
      parent_joint_[joint.child] = static_cast<int>(j);
      child_joints_[joint.parent].push_back(static_cast<int>(j));
    }

    // With one parent per link, following the parents from any link either ends at a root or
    // runs into a cycle.
    std::map<std::string, int> state;  // 1: on the current walk, 2: leads to a root
    for (const XmlLink& start : links_) {
      std::vector<std::string> walk;
      std::string link = start.name;
      while (state[link] == 0) {
        state[link] = 1;
        walk.push_back(link);
        const auto parent = parent_joint_.find(link);
        if (parent == parent_joint_.end()) break;
        link = joints_[static_cast<size_t>(parent->second)].parent;
      }
      if (state[link] == 1 && parent_joint_.count(link) != 0) failCycle(link);
      for (const std::string& visited : walk) state[visited] = 2;
    }

    for (const XmlLink& link : links_) {
      if (parent_joint_.count(link.name) == 0) roots_.push_back(link.name);
    }
    if (roots_.size() > 1) {
      fail(links_[static_cast<size_t>(link_index_.at(roots_[1]))].line,
           fmt::format("the links form {} separate trees, with the roots {}; a URDF joins all its "
                       "links in one tree",
                       roots_.size(), nameList(roots_)));
    }
  }

  [[noreturn]] void failCycle(const std::string& on_cycle) const {
    std::vector<std::string> cycle_joints;
    std::string path;
    std::string link = on_cycle;
    int first_line = 0;
    do {
      const XmlJoint& joint = joints_[static_cast<size_t>(parent_joint_.at(link))];
      cycle_joints.push_back(joint.name);
      path = " -> " + joint.child + path;
      if (first_line == 0 || joint.line < first_line) first_line = joint.line;
      link = joint.parent;
    } while (link != on_cycle);
    std::reverse(cycle_joints.begin(), cycle_joints.end());
    fail(first_line, fmt::format("the joints {} form a cycle ({}{}); a URDF is a tree",
                                 nameList(cycle_joints), on_cycle, path));
  }

  /// The line of the element of `joint` that urdfdom's messages complain about ("Malformed parent
  /// origin element for joint [j1]"), else of the joint itself.
  static int lineOfJointPart(const XmlJoint& joint, const std::vector<std::string>& errors) {
    static const char* const kParts[] = {"origin", "axis",     "limit",      "mimic",
                                         "safety", "dynamics", "calibration"};
    for (const std::string& error : errors) {
      for (const char* part : kParts) {
        if (error.find(part) == std::string::npos) continue;
        const std::string element = std::string(part) == "safety" ? "safety_controller" : part;
        return childLine(joint.element, element.c_str());
      }
    }
    return joint.line;
  }

  /// urdfdom refused the file although its structure is sound: report what it said, at the line
  /// of the first joint or link its messages name ("[name]").
  [[noreturn]] void failUrdfdom(const std::vector<std::string>& errors) const {
    int line = 0;
    std::string said;
    for (const std::string& error : errors) {
      said += (said.empty() ? "" : "; ") + error;
      for (size_t open = error.find('['); line == 0 && open != std::string::npos;
           open = error.find('[', open + 1)) {
        const size_t close = error.find(']', open);
        if (close == std::string::npos) break;
        const std::string name = error.substr(open + 1, close - open - 1);
        if (joint_index_.count(name) != 0) {
          line = lineOfJointPart(joints_[static_cast<size_t>(joint_index_.at(name))], errors);
        } else if (link_index_.count(name) != 0) {
          line = links_[static_cast<size_t>(link_index_.at(name))].line;
        }
      }
    }
    fail(line, "urdfdom cannot read the robot: " + (said.empty() ? "no reason given" : said));
  }

  // --- The chain ---

  /// The joints from the base link down to the tip link, in that order.
  std::vector<int> chainJoints() {
    base_ = options_.base_link.empty() ? roots_.front() : options_.base_link;
    if (link_index_.count(base_) == 0) {
      fail(0, fmt::format("the base link '{}' is not in the file; its links are {}", base_,
                          nameList(linkNames())));
    }
    tip_ = options_.tip_link;
    if (tip_.empty()) {
      std::vector<std::string> leaves;
      std::vector<std::string> stack = {base_};
      while (!stack.empty()) {
        const std::string link = stack.back();
        stack.pop_back();
        const auto children = child_joints_.find(link);
        if (children == child_joints_.end()) {
          leaves.push_back(link);
          continue;
        }
        for (auto it = children->second.rbegin(); it != children->second.rend(); ++it) {
          stack.push_back(joints_[static_cast<size_t>(*it)].child);
        }
      }
      if (leaves.size() != 1) {
        fail(0, fmt::format("the tree branches below the base link '{}': choose the tip link "
                            "among its {} leaves {}",
                            base_, leaves.size(), nameList(leaves)));
      }
      tip_ = leaves.front();
    } else if (link_index_.count(tip_) == 0) {
      fail(0, fmt::format("the tip link '{}' is not in the file; its links are {}", tip_,
                          nameList(linkNames())));
    }
    std::vector<int> chain;
    std::vector<std::string> ancestors;
    for (std::string link = tip_; link != base_;) {
      const auto parent = parent_joint_.find(link);
      if (parent == parent_joint_.end()) {
        fail(0, fmt::format("there is no chain from the base link '{}' down to the tip link "
                            "'{}': '{}' is not below '{}' (the links above it are {})",
                            base_, tip_, tip_, base_,
                            ancestors.empty() ? std::string("none") : nameList(ancestors)));
      }
      chain.push_back(parent->second);
      link = joints_[static_cast<size_t>(parent->second)].parent;
      ancestors.push_back(link);
    }
    std::reverse(chain.begin(), chain.end());
    return chain;
  }

  void addTransform(Motion motion, Axis axis, double nominal, const std::string& name) {
    ElementaryTransform t;
    t.motion = motion;
    t.axis = axis;
    t.nominal = nominal;
    t.parameter_name = name;
    model_.chain.push_back(t);
  }

  void buildModel() {
    const std::vector<int> chain = chainJoints();
    std::set<std::string> row_names;
    for (const int j : chain) row_names.insert(joints_[static_cast<size_t>(j)].name);
    const std::string base_row = freeName("base", row_names, "frame");
    row_names.insert(base_row);
    const std::string tool_row = freeName("tool", row_names, "frame");

    model_.name = robot_name_.empty() ? stemOf(source_) : robot_name_;
    model_.description =
        fmt::format("URDF robot '{}', links '{}' to '{}'", model_.name, base_, tip_);

    // The world -> base frame, to be identified.
    model_.rows.push_back({base_row, RowConvention::kElementary, 0, 6});
    addTransform(Motion::kTranslation, Axis::kX, 0.0, base_row + ".x");
    addTransform(Motion::kTranslation, Axis::kY, 0.0, base_row + ".y");
    addTransform(Motion::kTranslation, Axis::kZ, 0.0, base_row + ".z");
    addTransform(Motion::kRotation, Axis::kX, 0.0, base_row + ".rx");
    addTransform(Motion::kRotation, Axis::kY, 0.0, base_row + ".ry");
    addTransform(Motion::kRotation, Axis::kZ, 0.0, base_row + ".rz");
    link_frame_[base_] = parameterCount(model_) - 1;

    for (const int j : chain) addJointRow(joints_[static_cast<size_t>(j)]);

    // The tip link -> TCP offset.
    model_.rows.push_back({tool_row, RowConvention::kElementary, parameterCount(model_), 3});
    addTransform(Motion::kTranslation, Axis::kX, options_.tcp_offset_mm.x(), tool_row + ".x");
    addTransform(Motion::kTranslation, Axis::kY, options_.tcp_offset_mm.y(), tool_row + ".y");
    addTransform(Motion::kTranslation, Axis::kZ, options_.tcp_offset_mm.z(), tool_row + ".z");
  }

  /// The origin's roll, pitch and yaw as the file writes them. urdfdom keeps only a quaternion,
  /// whose conversion back would change the numbers in the last digits and fold large angles.
  Eigen::Vector3d originRpy(const XmlJoint& joint) const {
    const TiXmlElement* origin = joint.element->FirstChildElement("origin");
    const char* text = origin != nullptr ? origin->Attribute("rpy") : nullptr;
    if (text == nullptr) return Eigen::Vector3d::Zero();
    std::vector<double> values;
    const std::string rpy = text;
    size_t at = 0;
    while (at < rpy.size()) {
      const size_t begin = rpy.find_first_not_of(" \t\r\n", at);
      if (begin == std::string::npos) break;
      size_t end = rpy.find_first_of(" \t\r\n", begin);
      if (end == std::string::npos) end = rpy.size();
      double value = 0.0;
      if (!detail::parseDecimal(rpy.substr(begin, end - begin), &value) || !std::isfinite(value)) {
        values.clear();
        break;
      }
      values.push_back(value);
      at = end;
    }
    if (values.size() != 3) {
      fail(origin->Row(), fmt::format("joint '{}': origin rpy=\"{}\" is not three finite numbers",
                                      joint.name, rpy));
    }
    return {values[0], values[1], values[2]};
  }

  void addJointRow(const XmlJoint& xml) {
    const urdf::JointConstSharedPtr joint = urdf_->getJoint(xml.name);
    if (!joint) fail(xml.line, fmt::format("urdfdom did not read joint '{}'", xml.name));
    bool moves = true;
    bool revolute = true;
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        break;
      case urdf::Joint::PRISMATIC:
        revolute = false;
        break;
      case urdf::Joint::FIXED:
        moves = false;
        break;
      case urdf::Joint::FLOATING:
      case urdf::Joint::PLANAR:
      case urdf::Joint::UNKNOWN:
        fail(xml.line, fmt::format("joint '{}' is {}: kincal models serial chains of revolute, "
                                   "continuous, prismatic and fixed joints",
                                   xml.name, xml.type));
    }
    if (moves && joint->mimic) {
      fail(childLine(xml.element, "mimic"),
           fmt::format("joint '{}' mimics joint '{}': kincal cannot model coupled joints (each "
                       "joint variable drives one transform)",
                       xml.name, joint->mimic->joint_name));
    }

    ChainRow row{xml.name, RowConvention::kElementary, parameterCount(model_), 0};
    const urdf::Vector3& xyz = joint->parent_to_joint_origin_transform.position;
    const Eigen::Vector3d rpy = originRpy(xml);
    for (const double value : {xyz.x, xyz.y, xyz.z}) {
      if (!std::isfinite(value)) {
        fail(childLine(xml.element, "origin"),
             fmt::format("joint '{}': origin xyz is not finite", xml.name));
      }
    }
    addTransform(Motion::kTranslation, Axis::kX, xyz.x * kMillimetresPerMetre, xml.name + ".x");
    addTransform(Motion::kTranslation, Axis::kY, xyz.y * kMillimetresPerMetre, xml.name + ".y");
    addTransform(Motion::kTranslation, Axis::kZ, xyz.z * kMillimetresPerMetre, xml.name + ".z");
    addTransform(Motion::kRotation, Axis::kZ, rpy.z(), xml.name + ".rz");
    addTransform(Motion::kRotation, Axis::kY, rpy.y(), xml.name + ".ry");
    addTransform(Motion::kRotation, Axis::kX, rpy.x(), xml.name + ".rx");
    row.count = 6;

    if (moves) {
      const Motion motion = revolute ? Motion::kRotation : Motion::kTranslation;
      double sign = 1.0;
      const Axis axis = jointAxis(xml, *joint, revolute, &sign);
      Joint variable;
      variable.name = xml.name;
      variable.type = revolute ? JointType::kRevolute : JointType::kPrismatic;
      if (joint->type != urdf::Joint::CONTINUOUS) setLimits(xml, *joint, revolute, &variable);
      addTransform(motion, axis, 0.0, xml.name + (revolute ? ".theta" : ".d"));
      model_.chain.back().joint = jointCount(model_);
      model_.chain.back().joint_sign = sign;
      model_.joints.push_back(variable);
      ++row.count;
    }
    model_.rows.push_back(row);
    link_frame_[xml.child] = parameterCount(model_) - 1;
  }

  /// The coordinate axis the joint turns about or moves along, and the direction on it.
  Axis jointAxis(const XmlJoint& xml, const urdf::Joint& joint, bool revolute, double* sign) const {
    const Eigen::Vector3d given(joint.axis.x, joint.axis.y, joint.axis.z);
    const int line = childLine(xml.element, "axis");
    const std::string text =
        fmt::format("({} {} {})", detail::formatDecimal(given.x()),
                    detail::formatDecimal(given.y()), detail::formatDecimal(given.z()));
    const double norm = given.norm();
    if (!std::isfinite(norm) || norm == 0.0) {
      fail(line, fmt::format("joint '{}' has the axis {}, which has no direction", xml.name, text));
    }
    const Eigen::Vector3d unit = given / norm;
    for (int k = 0; k < 3; ++k) {
      for (const double direction : {1.0, -1.0}) {
        if ((unit - direction * Eigen::Vector3d::Unit(k)).norm() <= kAxisTolerance) {
          *sign = direction;
          return static_cast<Axis>(k);
        }
      }
    }
    fail(line,
         fmt::format("joint '{}' {} the axis {} of its frame; kincal needs the joint axis "
                     "to be +-x, +-y or +-z of the joint frame (within {}): turn the joint's "
                     "origin so that the axis is a coordinate axis",
                     xml.name, revolute ? "turns about" : "moves along", text, kAxisTolerance));
  }

  /// Travel limits in rad or mm. A limit of zero width, which is what a <limit> without lower and
  /// upper gives, means none; +-1e300 or beyond means none on that side.
  void setLimits(const XmlJoint& xml, const urdf::Joint& joint, bool revolute,
                 Joint* variable) const {
    if (!joint.limits) return;
    const int line = childLine(xml.element, "limit");
    const double scale = revolute ? 1.0 : kMillimetresPerMetre;
    const double lower = joint.limits->lower * scale;
    const double upper = joint.limits->upper * scale;
    if (std::isnan(lower) || std::isnan(upper)) {
      fail(line, fmt::format("joint '{}': a limit is not a number", xml.name));
    }
    if (lower > upper) {
      fail(line, fmt::format("joint '{}': the lower limit {} is above the upper limit {}", xml.name,
                             detail::formatDecimal(joint.limits->lower),
                             detail::formatDecimal(joint.limits->upper)));
    }
    if (lower == upper) {
      if (lower == 0.0) return;
      fail(line, fmt::format("joint '{}': the lower and upper limits are both {}, so the joint "
                             "cannot move; make it a fixed joint",
                             xml.name, detail::formatDecimal(joint.limits->lower)));
    }
    variable->lower = std::max(lower, -kNoLimit);
    variable->upper = std::min(upper, kNoLimit);
  }

  std::string source_;
  UrdfImportOptions options_;
  TiXmlDocument document_;
  const TiXmlElement* robot_ = nullptr;
  std::string robot_name_;
  std::vector<XmlLink> links_;
  std::map<std::string, int> link_index_;
  std::vector<XmlJoint> joints_;
  std::map<std::string, int> joint_index_;
  std::map<std::string, int> parent_joint_;               ///< child link -> its joint
  std::map<std::string, std::vector<int>> child_joints_;  ///< parent link -> its joints
  std::vector<std::string> roots_;
  std::string base_;
  std::string tip_;
  urdf::ModelInterfaceSharedPtr urdf_;
  KinematicModel model_;
  std::map<std::string, int> link_frame_;  ///< link on the chain -> chain index of its frame
};

// --- Writing ---

/// Text for an XML comment: no "--", no control characters.
std::string commentText(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else if (c == '-' && !out.empty() && out.back() == '-') {
      out += " -";
    } else {
      out += c;
    }
  }
  if (!out.empty() && out.back() == '-') out += ' ';
  return out;
}

std::string originText(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector3d rpy = rollPitchYaw(T.linear());
  return fmt::format("<origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>", metresText(p.x()),
                     metresText(p.y()), metresText(p.z()), numberText(rpy.x()), numberText(rpy.y()),
                     numberText(rpy.z()));
}

/// One URDF joint: the fixed transform since the previous joint variable, then the variable.
struct UrdfSegment {
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  int joint = -1;  ///< model joint index; -1 for the final fixed joint to the TCP
  Axis axis = Axis::kZ;
  double sign = 1.0;
};

std::string limitValue(double value, double scale) {
  if (value <= -kNoLimit) return "-1e300";
  if (value >= kNoLimit) return "1e300";
  return scale == 1.0 ? numberText(value) : metresText(value);
}

}  // namespace

KinematicModel parseUrdf(const std::string& text, const std::string& source_name,
                         const UrdfImportOptions& options) {
  return UrdfReader(source_name, options).read(text);
}

KinematicModel readUrdf(const std::string& path, const UrdfImportOptions& options) {
  return parseUrdf(readFile(path), path, options);
}

GravityModel parseUrdfGravity(const std::string& text, const std::string& source_name,
                              const UrdfImportOptions& options) {
  UrdfReader reader(source_name, options);
  reader.read(text);
  return reader.gravity();
}

GravityModel readUrdfGravity(const std::string& path, const UrdfImportOptions& options) {
  return parseUrdfGravity(readFile(path), path, options);
}

std::string modelToUrdf(const KinematicModel& model, const UrdfExportOptions& options) {
  validateModel(model);

  // Fold every fixed transform into the next joint's origin: with the joint transform
  // T(nominal + s q) = T(nominal) T(s q), the joint's own nominal value goes there too.
  std::vector<UrdfSegment> segments(1);
  for (const ElementaryTransform& t : model.chain) {
    // The targets branch off the TCP link, below; joint error coefficients have no place in a
    // URDF (the identity in the chain).
    if (t.target >= 0 || t.isJointErrorTerm()) continue;
    segments.back().origin =
        segments.back().origin * elementaryTransform(t.motion, t.axis, t.nominal);
    if (t.joint < 0) continue;
    segments.back().joint = t.joint;
    segments.back().axis = t.axis;
    segments.back().sign = t.joint_sign;
    segments.emplace_back();
  }

  std::set<std::string> link_names;
  auto newLink = [&](const std::string& wanted) {
    std::string name = wanted;
    for (int n = 2; link_names.count(name) != 0; ++n) name = wanted + "_" + std::to_string(n);
    link_names.insert(name);
    return name;
  };
  std::set<std::string> joint_names;
  for (const Joint& joint : model.joints) joint_names.insert(joint.name);

  const std::string robot_name = !options.robot_name.empty() ? options.robot_name
                                 : !model.name.empty()       ? model.name
                                                             : "robot";
  std::string out = "<?xml version=\"1.0\"?>\n";
  out += "<!-- kincal model '" + commentText(robot_name) + "'" +
         (model.description.empty() ? "" : ": " + commentText(model.description)) + " -->\n";
  out +=
      "<!-- The geometry, corrections included, is in the joint origins (m, rad); the forward\n"
      "     kinematics of this file are the model's. Effort and velocity limits are placeholders. "
      "-->\n";
  out += "<robot name=\"" + xmlText(robot_name) + "\">\n";
  std::string parent = newLink(options.root_link.empty() ? "world" : options.root_link);
  out += "  <link name=\"" + xmlText(parent) + "\"/>\n";
  // The TCP link's name is taken before the joints' links, so that none of them can take it.
  const std::string tcp_link = newLink(options.tcp_link.empty() ? "tcp" : options.tcp_link);

  for (const UrdfSegment& segment : segments) {
    std::string name;
    std::string child;
    std::string type = "fixed";
    const Joint* joint = nullptr;
    if (segment.joint >= 0) {
      joint = &model.joints[static_cast<size_t>(segment.joint)];
      name = joint->name;
      child = newLink(joint->name + "_link");
      const bool revolute = joint->type == JointType::kRevolute;
      const bool limited = joint->lower > -kNoLimit || joint->upper < kNoLimit;
      type = revolute ? (limited ? "revolute" : "continuous") : "prismatic";
    } else {
      name = freeName("tcp_joint", joint_names, "fixed");
      child = tcp_link;
    }
    out += fmt::format("  <joint name=\"{}\" type=\"{}\">\n", xmlText(name), type);
    out += "    <parent link=\"" + xmlText(parent) + "\"/>\n";
    out += "    <child link=\"" + xmlText(child) + "\"/>\n";
    out += "    " + originText(segment.origin) + "\n";
    if (joint != nullptr) {
      Eigen::Vector3d axis = Eigen::Vector3d::Zero();
      axis[static_cast<int>(segment.axis)] = segment.sign;
      out += fmt::format("    <axis xyz=\"{} {} {}\"/>\n", numberText(axis.x()),
                         numberText(axis.y()), numberText(axis.z()));
      const double scale = joint->type == JointType::kRevolute ? 1.0 : kMillimetresPerMetre;
      if (type == "continuous") {
        out += fmt::format("    <limit effort=\"{}\" velocity=\"{}\"/>\n",
                           numberText(options.effort), numberText(options.velocity));
      } else {
        out += fmt::format("    <limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"{}\"/>\n",
                           limitValue(joint->lower, scale), limitValue(joint->upper, scale),
                           numberText(options.effort), numberText(options.velocity));
      }
    }
    out += "  </joint>\n";
    out += "  <link name=\"" + xmlText(child) + "\"/>\n";
    parent = child;
  }
  // Each target (an SMR of a nest) is a fixed link off the TCP link.
  for (size_t k = 0; k < model.targets.size(); ++k) {
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    for (const ElementaryTransform& t : model.chain) {
      if (t.target == static_cast<int>(k)) {
        origin = origin * elementaryTransform(t.motion, t.axis, t.nominal);
      }
    }
    const std::string child = newLink(model.targets[k]);
    out += fmt::format("  <joint name=\"{}\" type=\"fixed\">\n",
                       xmlText(freeName(model.targets[k] + "_joint", joint_names, "fixed")));
    out += "    <parent link=\"" + xmlText(tcp_link) + "\"/>\n";
    out += "    <child link=\"" + xmlText(child) + "\"/>\n";
    out += "    " + originText(origin) + "\n";
    out += "  </joint>\n";
    out += "  <link name=\"" + xmlText(child) + "\"/>\n";
  }
  out += "</robot>\n";
  return out;
}

void writeUrdf(const KinematicModel& model, const std::string& path,
               const UrdfExportOptions& options) {
  writeFileAtomically(path, modelToUrdf(model, options));
}

}  // namespace kincal
