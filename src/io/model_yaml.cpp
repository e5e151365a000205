#include "kincal/io/model_yaml.hpp"

#include <fmt/format.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/detail/chain_rows.hpp"
#include "kincal/model/joint_errors.hpp"
#include "io/detail/decimal_text.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/atomic_file.hpp"
#include "kincal/model/units.hpp"

namespace kincal {
namespace {

/// Joint limits beyond this magnitude mean "none" (Joint's defaults are +-1e300).
constexpr double kNoLimit = 1e300;

const std::vector<std::string> kSymbols = {"tx", "ty", "tz", "rx", "ry", "rz"};

/// "a, b or c".
std::string listText(const std::vector<std::string>& items, const std::string& last = "or") {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += (i + 1 == items.size()) ? " " + last + " " : ", ";
    out += items[i];
  }
  return out;
}

/// "a, b, c".
std::string joinText(const std::vector<std::string>& items) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i > 0 ? ", " : "") + items[i];
  return out;
}

bool contains(const std::vector<std::string>& items, const std::string& item) {
  for (const std::string& candidate : items) {
    if (candidate == item) return true;
  }
  return false;
}

/// The elementary transform a symbol stands for; false when `symbol` is none of kSymbols.
bool parseSymbol(const std::string& symbol, Motion* motion, Axis* axis) {
  if (symbol.size() != 2 || (symbol[0] != 't' && symbol[0] != 'r')) return false;
  if (symbol[1] < 'x' || symbol[1] > 'z') return false;
  *motion = symbol[0] == 't' ? Motion::kTranslation : Motion::kRotation;
  *axis = static_cast<Axis>(symbol[1] - 'x');
  return true;
}

/// Suffix of an elementary row's parameter: x, y, z for translations, rx, ry, rz for rotations;
/// theta or d when the transform carries a joint.
std::string elementarySuffix(Motion motion, Axis axis, bool has_joint) {
  if (has_joint) return motion == Motion::kRotation ? "theta" : "d";
  const std::string axis_name(1, static_cast<char>('x' + static_cast<int>(axis)));
  return motion == Motion::kRotation ? "r" + axis_name : axis_name;
}

using detail::RowSlot;
using detail::rowSlots;

/// Parameter names of a convention's slots, in the order the file documents them.
std::vector<std::string> slotNames(RowConvention convention) {
  std::vector<std::string> names;
  for (const RowSlot& slot : rowSlots(convention)) names.emplace_back(slot.parameter);
  return names;
}

/// One key of a YAML map with the nodes that locate it in the file.
struct Entry {
  std::string key;
  YAML::Node key_node;
  YAML::Node value;
};

const Entry* findEntry(const std::vector<Entry>& entries, const std::string& key) {
  for (const Entry& entry : entries) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

/// YAML's spellings of infinity and not-a-number (".inf", "-.Inf", ".NaN"...).
bool isYamlNonFinite(const std::string& text) {
  std::string lower;
  for (const char c : text) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == ".nan" || lower == ".inf" || lower == "+.inf" || lower == "-.inf";
}

/// "robot" from "path/to/robot.yaml" or "builtin:robot".
std::string stemOf(const std::string& source) {
  std::string stem = source.substr(source.find_last_of("/:") + 1);
  const size_t dot = stem.find_last_of('.');
  if (dot != std::string::npos && dot > 0) stem.resize(dot);
  return stem;
}

/// Reads model text into a KinematicModel, remembering the line of everything it made so that
/// checks on the whole model can still point into the file.
class ModelParser {
 public:
  explicit ModelParser(std::string source) : source_(std::move(source)) {}

  KinematicModel parse(const std::string& text) {
    refuseXml(text);
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::DeepRecursion& e) {
      fail(e.mark.is_null() ? 0 : e.mark.line + 1,
           fmt::format("YAML syntax error: the document is nested too deeply ({} levels of lists "
                       "or maps); a kincal model needs only a few",
                       e.depth()));
    } catch (const YAML::Exception& e) {
      const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
      fail(line, "YAML syntax error: " + e.msg + tabHint(text, line));
    }
    try {
      parseRoot(root);
    } catch (const YAML::Exception& e) {
      fail(e.mark.is_null() ? context_line_ : e.mark.line + 1, "cannot read the model: " + e.msg);
    }
    try {
      validateModel(model_);
    } catch (const InputError& e) {
      // The checks above already catch what validateModel does, with lines; this is a backstop.
      fail(0, e.message());
    }
    return model_;
  }

 private:
  // --- Locations and errors ---

  int lineOf(const YAML::Node& node) const {
    if (!node.IsDefined()) return context_line_;
    const YAML::Mark mark = node.Mark();
    return mark.is_null() ? context_line_ : mark.line + 1;
  }

  [[noreturn]] void fail(int line, const std::string& message) const {
    throw InputError(source_, line, message);
  }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    fail(lineOf(node), message);
  }

  /// A URDF (or other XML) given as a model: say so, rather than report a YAML error.
  void refuseXml(const std::string& text) const {
    size_t at = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
    at = text.find_first_not_of(" \t\r\n", at);
    if (at == std::string::npos || text[at] != '<') return;
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
    const bool urdf = text.find("<robot") != std::string::npos;
    fail(line, fmt::format("the file is XML{}, not a kincal model; a model file is YAML beginning "
                           "with 'kincal_model: 1' (docs/model-format.md){}",
                           urdf ? " (a URDF robot description?)" : "",
                           urdf ? "; a URDF is read from a file whose name ends in .urdf "
                                  "(docs/urdf.md)"
                                : ""));
  }

  /// "; line 4 is indented with a tab, which YAML does not allow" when it is.
  static std::string tabHint(const std::string& text, int line) {
    if (line <= 0) return "";
    size_t begin = 0;
    for (int n = 1; n < line && begin != std::string::npos; ++n) {
      begin = text.find('\n', begin);
      if (begin != std::string::npos) ++begin;
    }
    if (begin == std::string::npos) return "";
    const size_t indent_end = text.find_first_not_of(" \t", begin);
    const size_t end = indent_end == std::string::npos ? text.size() : indent_end;
    if (text.find('\t', begin) >= end) return "";
    return fmt::format(
        "; line {} is indented with a tab, which YAML does not allow: indent with "
        "spaces",
        line);
  }

  // --- Scalars and maps ---

  std::vector<Entry> mapEntries(const YAML::Node& node, const std::string& where,
                                const std::string& example) const {
    if (!node.IsMap()) fail(node, where + ": expected a map, e.g. " + example);
    std::vector<Entry> entries;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) fail(key, where + ": a key must be a plain name");
      if (const Entry* earlier = findEntry(entries, key.Scalar())) {
        fail(key, fmt::format("{}: key '{}' is given twice (first at line {})", where, key.Scalar(),
                              lineOf(earlier->key_node)));
      }
      entries.push_back({key.Scalar(), key, it->second});
    }
    return entries;
  }

  void checkKeys(const std::vector<Entry>& entries, const std::vector<std::string>& allowed,
                 const std::string& where) const {
    for (const Entry& entry : entries) {
      if (!contains(allowed, entry.key)) {
        fail(entry.key_node, fmt::format("unknown key '{}' in {}; expected {}", entry.key, where,
                                         listText(allowed)));
      }
    }
  }

  std::string text(const YAML::Node& node, const std::string& what) const {
    if (node.IsNull() || (node.IsScalar() && node.Scalar().empty())) {
      fail(node, what + " is empty; expected a name");
    }
    if (!node.IsScalar()) fail(node, what + ": expected a name (a plain text)");
    return node.Scalar();
  }

  /// A number in the file's units; `expected` says which ("a length in mm").
  double number(const YAML::Node& node, const std::string& what,
                const std::string& expected) const {
    if (node.IsNull()) fail(node, what + " has no value; expected " + expected);
    if (!node.IsScalar()) fail(node, what + ": expected " + expected);
    double value = std::nan("");
    if (!isYamlNonFinite(node.Scalar()) && !detail::parseDecimal(node.Scalar(), &value)) {
      fail(node,
           fmt::format("{}: '{}' is not a number; expected {}", what, node.Scalar(), expected));
    }
    if (!std::isfinite(value)) {
      fail(node, fmt::format("{}: '{}' is not a finite number; expected {}", what, node.Scalar(),
                             expected));
    }
    return value;
  }

  bool boolean(const YAML::Node& node, const std::string& what) const {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      fail(node, fmt::format("{}: '{}' is not true or false", what,
                             node.IsScalar() ? node.Scalar() : std::string("(not a scalar)")));
    }
    return value;
  }

  double lengthValue(const YAML::Node& node, const std::string& what) const {
    const double value = number(node, what, "a length in " + unitName(length_unit_));
    const double mm = value * millimetresPer(length_unit_);
    if (!std::isfinite(mm)) {
      fail(node, fmt::format("{}: '{}' {} is not a finite length in mm; expected a length in {}",
                             what, node.Scalar(), unitName(length_unit_), unitName(length_unit_)));
    }
    return mm;
  }
  double angleValue(const YAML::Node& node, const std::string& what) const {
    return number(node, what, "an angle in " + unitName(angle_unit_)) * radiansPer(angle_unit_);
  }
  double motionValue(Motion motion, const YAML::Node& node, const std::string& what) const {
    return motion == Motion::kRotation ? angleValue(node, what) : lengthValue(node, what);
  }
  // A prior standard deviation: a positive length or angle in the file's units.
  double priorSigma(Motion motion, const YAML::Node& node, const std::string& what) const {
    const double value = motionValue(motion, node, what);
    if (!(value > 0.0) || !std::isfinite(value)) {
      fail(node,
           fmt::format("{}: '{}' is not a positive standard deviation; expected a {} above 0", what,
                       node.Scalar(), motion == Motion::kRotation ? "angle" : "length"));
    }
    return value;
  }

  // --- The document ---

  void parseRoot(const YAML::Node& root) {
    if (!root.IsDefined() || root.IsNull()) {
      fail(1, "the file is empty; expected a kincal model beginning with 'kincal_model: 1'");
    }
    context_line_ = lineOf(root);
    if (!root.IsMap()) {
      fail(root,
           "expected a kincal model: a map with the keys kincal_model, name, units, joints, chain");
    }
    const std::vector<Entry> top =
        mapEntries(root, "the model", "kincal_model: 1, units: ..., joints: ..., chain: ...");
    const Entry* version = findEntry(top, "kincal_model");
    if (version == nullptr) {
      fail(root,
           "missing key 'kincal_model'; a kincal model file begins with 'kincal_model: 1' "
           "(is this a kincal model?)");
    }
    if (!version->value.IsScalar() || version->value.Scalar() != "1") {
      fail(version->value,
           fmt::format("kincal_model version '{}' is not supported; expected 1",
                       version->value.IsScalar() ? version->value.Scalar() : std::string("?")));
    }
    checkKeys(top,
              {"kincal_model", "name", "description", "units", "joints", "chain", "joint_errors",
               "fixed"},
              "the model");

    const Entry* name = findEntry(top, "name");
    model_.name = name != nullptr ? text(name->value, "name") : stemOf(source_);
    if (const Entry* description = findEntry(top, "description")) {
      if (!description->value.IsNull()) {
        if (!description->value.IsScalar()) fail(description->value, "description: expected text");
        model_.description = description->value.Scalar();
      }
    }

    const Entry* units = findEntry(top, "units");
    if (units == nullptr) {
      fail(root,
           "missing key 'units'; state the units of the file's lengths and angles, e.g. "
           "units: {length: mm, angle: deg}");
    }
    parseUnits(units->value);

    const Entry* joints = findEntry(top, "joints");
    if (joints == nullptr) {
      fail(root,
           "missing key 'joints'; expected the list of joints, e.g. joints: "
           "[{name: j1, type: revolute, lower: -180, upper: 180}]");
    }
    parseJoints(joints->value);

    const Entry* chain = findEntry(top, "chain");
    if (chain == nullptr) {
      fail(root, "missing key 'chain'; expected the list of rows from the world frame to the TCP");
    }
    parseChain(chain->value);
    if (const Entry* joint_errors = findEntry(top, "joint_errors")) {
      parseJointErrors(joint_errors->value);
    }

    if (const Entry* fixed = findEntry(top, "fixed")) parseFixed(fixed->value);

    for (size_t j = 0; j < model_.joints.size(); ++j) {
      if (joint_users_[j].empty()) {
        fail(joint_lines_[j],
             fmt::format("joint '{}' is defined but drives no transform; use it in a row "
                         "(e.g. dh: {{joint: {}, ...}}) or remove it",
                         model_.joints[j].name, model_.joints[j].name));
      }
    }
  }

  void parseUnits(const YAML::Node& node) {
    const std::vector<Entry> entries = mapEntries(node, "units", "units: {length: mm, angle: deg}");
    checkKeys(entries, {"length", "angle"}, "units");
    const Entry* length = findEntry(entries, "length");
    const Entry* angle = findEntry(entries, "angle");
    if (length == nullptr) fail(node, "missing units.length; expected mm, m, cm or in");
    if (angle == nullptr) fail(node, "missing units.angle; expected deg or rad");
    const std::string length_text = length->value.IsScalar() ? length->value.Scalar() : "";
    const std::optional<LengthUnit> length_unit = parseLengthUnit(length_text);
    if (!length_unit) {
      fail(length->value,
           fmt::format("units.length '{}' is not a length unit; expected mm, m, cm or in",
                       length_text));
    }
    const std::string angle_text = angle->value.IsScalar() ? angle->value.Scalar() : "";
    const std::optional<AngleUnit> angle_unit = parseAngleUnit(angle_text);
    if (!angle_unit) {
      fail(angle->value,
           fmt::format("units.angle '{}' is not an angle unit; expected deg or rad", angle_text));
    }
    length_unit_ = *length_unit;
    angle_unit_ = *angle_unit;
  }

  void parseJoints(const YAML::Node& node) {
    if (!node.IsSequence()) {
      fail(node,
           "joints: expected a list, e.g. [{name: j1, type: revolute, lower: -180, upper: 180}]");
    }
    for (const YAML::Node& item : node) {
      context_line_ = lineOf(item);
      const std::vector<Entry> entries =
          mapEntries(item, "joint", "{name: j1, type: revolute, lower: -180, upper: 180}");
      const Entry* name_entry = findEntry(entries, "name");
      if (name_entry == nullptr) fail(item, "a joint has no name; expected name: NAME");
      Joint joint;
      joint.name = text(name_entry->value, "joint name");
      const std::string where = "joint '" + joint.name + "'";
      checkKeys(entries, {"name", "type", "lower", "upper"}, where);
      const auto known = joint_index_.find(joint.name);
      if (known != joint_index_.end()) {
        fail(name_entry->value, fmt::format("{} is defined twice (first at line {})", where,
                                            joint_lines_[static_cast<size_t>(known->second)]));
      }
      const Entry* type = findEntry(entries, "type");
      if (type == nullptr) fail(item, where + " has no type; expected type: revolute or prismatic");
      const std::string type_text = type->value.IsScalar() ? type->value.Scalar() : "";
      if (type_text == "revolute") {
        joint.type = JointType::kRevolute;
      } else if (type_text == "prismatic") {
        joint.type = JointType::kPrismatic;
      } else {
        fail(type->value, fmt::format("{}: type '{}' is not a joint type; expected revolute or "
                                      "prismatic",
                                      where, type_text));
      }
      const Motion motion =
          joint.type == JointType::kRevolute ? Motion::kRotation : Motion::kTranslation;
      if (const Entry* lower = findEntry(entries, "lower")) {
        joint.lower = motionValue(motion, lower->value, where + " lower limit");
      }
      if (const Entry* upper = findEntry(entries, "upper")) {
        joint.upper = motionValue(motion, upper->value, where + " upper limit");
      }
      if (!(joint.lower < joint.upper)) {
        fail(item, fmt::format("{}: the lower limit is not below the upper limit", where));
      }
      joint_index_[joint.name] = static_cast<int>(model_.joints.size());
      joint_lines_.push_back(lineOf(name_entry->value));
      joint_users_.emplace_back();
      model_.joints.push_back(joint);
    }
  }

  void parseChain(const YAML::Node& node) {
    if (!node.IsSequence()) {
      fail(node, "chain: expected a list of rows (row, dh, mdh or hayati entries)");
    }
    if (node.size() == 0) fail(node, "the chain is empty; expected at least one row");
    for (const YAML::Node& item : node) {
      context_line_ = lineOf(item);
      const std::vector<Entry> entries =
          mapEntries(item, "chain entry", "{dh: {joint: j1, theta: 0, d: 352, a: 70, alpha: -90}}");
      const Entry* kind = nullptr;
      for (const Entry& entry : entries) {
        if (!contains({"row", "dh", "mdh", "hayati"}, entry.key)) continue;
        if (kind != nullptr) {
          fail(entry.key_node, fmt::format("a chain entry has both '{}' and '{}'; write one row "
                                           "per entry",
                                           kind->key, entry.key));
        }
        kind = &entry;
      }
      if (kind == nullptr) {
        fail(entries.empty() ? item : entries.front().key_node,
             fmt::format("unknown chain entry '{}'; expected row, dh, mdh or hayati",
                         entries.empty() ? std::string() : entries.front().key));
      }
      if (kind->key == "row") {
        parseElementaryRow(entries);
      } else {
        const RowConvention convention = kind->key == "dh" ? RowConvention::kDenavitHartenberg
                                         : kind->key == "mdh"
                                             ? RowConvention::kModifiedDenavitHartenberg
                                             : RowConvention::kHayati;
        checkKeys(entries, {kind->key}, kind->key + " entry (its values go inside the map)");
        parseConventionRow(convention, *kind);
      }
    }
  }

  /// The joint named by `node`, checked against the transform it is to drive.
  int useJoint(const YAML::Node& node, Motion motion, const std::string& parameter_name) {
    const std::string name = text(node, "joint");
    const auto found = joint_index_.find(name);
    if (found == joint_index_.end()) {
      std::vector<std::string> names;
      for (const Joint& joint : model_.joints) names.push_back("'" + joint.name + "'");
      fail(node, fmt::format("unknown joint '{}'; {}", name,
                             names.empty() ? "the model defines no joints (list them under joints:)"
                                           : "expected one of " + listText(names)));
    }
    const int index = found->second;
    const Joint& joint = model_.joints[static_cast<size_t>(index)];
    const bool revolute = joint.type == JointType::kRevolute;
    if (revolute != (motion == Motion::kRotation)) {
      fail(node,
           fmt::format(
               "joint '{}' is {} and cannot drive the {} '{}'; a {} joint needs {}", name,
               revolute ? "revolute" : "prismatic", revolute ? "translation" : "rotation",
               parameter_name, revolute ? "revolute" : "prismatic",
               revolute ? "a rotation (rx, ry, rz or theta)" : "a translation (tx, ty, tz or d)"));
    }
    std::string& user = joint_users_[static_cast<size_t>(index)];
    if (!user.empty()) {
      fail(node, fmt::format("joint '{}' already drives '{}' (line {}); each joint drives exactly "
                             "one transform",
                             name, user, joint_use_lines_.at(name)));
    }
    user = parameter_name;
    joint_use_lines_[name] = lineOf(node);
    return index;
  }

  double jointSign(const YAML::Node& node, const std::string& where) const {
    const double sign = number(node, where + " sign", "1 or -1");
    if (sign != 1.0 && sign != -1.0) {
      fail(node, fmt::format("{} sign '{}' must be 1 or -1", where, node.Scalar()));
    }
    return sign;
  }

  void addTransform(const ElementaryTransform& transform, int line) {
    const auto earlier = parameter_lines_.find(transform.parameter_name);
    if (earlier != parameter_lines_.end()) {
      fail(line, fmt::format("duplicate parameter name '{}' (first at line {}); give the row or "
                             "the transform another name",
                             transform.parameter_name, earlier->second));
    }
    parameter_lines_[transform.parameter_name] = line;
    model_.chain.push_back(transform);
  }

  void parseElementaryRow(const std::vector<Entry>& entries) {
    const Entry* row_entry = findEntry(entries, "row");
    const std::string row_name = text(row_entry->value, "row name");
    const std::string where = "row '" + row_name + "'";
    checkKeys(entries, {"row", "target", "transforms"}, where);
    int target = -1;
    if (const Entry* target_entry = findEntry(entries, "target")) {
      // A target fixed to the flange beyond the TCP (an SMR of a nest): the row's transforms
      // are on the path to that target alone.
      const std::string target_name = text(target_entry->value, "target name");
      target = findTarget(model_, target_name);
      if (target < 0) {
        model_.targets.push_back(target_name);
        target = static_cast<int>(model_.targets.size()) - 1;
      }
    }
    const Entry* transforms = findEntry(entries, "transforms");
    if (transforms == nullptr) {
      fail(row_entry->key_node,
           where + " has no transforms; expected transforms: [{tx: 0}, {rz: 0, joint: j1}, ...]");
    }
    if (!transforms->value.IsSequence() || transforms->value.size() == 0) {
      fail(transforms->value,
           where + ": transforms must be a non-empty list, e.g. [{tx: 0}, {rz: 0, joint: j1}]");
    }
    ChainRow row{row_name, RowConvention::kElementary, parameterCount(model_), 0};
    for (const YAML::Node& item : transforms->value) {
      context_line_ = lineOf(item);
      parseElementaryTransform(item, row_name, where);
      model_.chain.back().target = target;
      ++row.count;
    }
    model_.rows.push_back(row);
  }

  void parseElementaryTransform(const YAML::Node& item, const std::string& row_name,
                                const std::string& where) {
    const std::vector<Entry> entries = mapEntries(item, "a transform of " + where, "{tx: 0}");
    static const std::vector<std::string> kOptions = {"joint", "name", "fixed", "sign",
                                                      "prior_sigma"};
    const Entry* symbol = nullptr;
    for (const Entry& entry : entries) {
      if (contains(kSymbols, entry.key) && symbol != nullptr) {
        fail(entry.key_node, fmt::format("a transform of {} has both '{}' and '{}'; write one "
                                         "transform per entry: [{{{}: ...}}, {{{}: ...}}]",
                                         where, symbol->key, entry.key, symbol->key, entry.key));
      }
      if (contains(kSymbols, entry.key)) symbol = &entry;
    }
    for (const Entry& entry : entries) {
      if (contains(kSymbols, entry.key) || contains(kOptions, entry.key)) continue;
      const bool looks_like_transform =
          symbol == nullptr ||
          (entry.key.size() == 2 && (entry.key[0] == 't' || entry.key[0] == 'r'));
      if (looks_like_transform) {
        fail(entry.key_node, fmt::format("unknown transform '{}'; expected one of {}", entry.key,
                                         joinText(kSymbols)));
      }
      fail(entry.key_node, fmt::format("unknown key '{}' in a transform of {}; expected one of {}, "
                                       "or joint, name, fixed, sign, prior_sigma",
                                       entry.key, where, joinText(kSymbols)));
    }
    if (symbol == nullptr) {
      fail(item, fmt::format("a transform of {} names no transform; expected one of {}", where,
                             joinText(kSymbols)));
    }
    ElementaryTransform transform;
    parseSymbol(symbol->key, &transform.motion, &transform.axis);
    const Entry* joint = findEntry(entries, "joint");
    const Entry* name = findEntry(entries, "name");
    transform.parameter_name =
        name != nullptr
            ? text(name->value, "parameter name")
            : row_name + "." + elementarySuffix(transform.motion, transform.axis, joint != nullptr);
    const std::string what = fmt::format("{} of {}", symbol->key, where);
    transform.nominal = motionValue(transform.motion, symbol->value, what);
    if (joint != nullptr) {
      transform.joint = useJoint(joint->value, transform.motion, transform.parameter_name);
    }
    if (const Entry* sign = findEntry(entries, "sign")) {
      if (joint == nullptr) fail(sign->key_node, what + ": a sign needs a joint (joint: NAME)");
      transform.joint_sign = jointSign(sign->value, what);
    }
    if (const Entry* fixed = findEntry(entries, "fixed")) {
      transform.identify = !boolean(fixed->value, what + " fixed");
    }
    if (const Entry* prior = findEntry(entries, "prior_sigma")) {
      transform.prior_sigma = priorSigma(transform.motion, prior->value, what + " prior_sigma");
    }
    addTransform(transform, lineOf(symbol->key_node));
  }

  void parseConventionRow(RowConvention convention, const Entry& kind) {
    const std::string key = kind.key;
    const std::vector<Entry> entries = mapEntries(
        kind.value, key + " row", "{joint: j1, " + joinText(slotNames(convention)) + "}");
    const std::vector<std::string> parameters = slotNames(convention);
    std::vector<std::string> allowed = {"joint", "name"};
    allowed.insert(allowed.end(), parameters.begin(), parameters.end());
    allowed.insert(allowed.end(), {"fixed", "sign", "prior_sigma"});

    const Entry* joint = findEntry(entries, "joint");
    const Entry* name = findEntry(entries, "name");
    std::string row_name;
    if (name != nullptr) {
      row_name = text(name->value, key + " row name");
    } else if (joint != nullptr) {
      row_name = text(joint->value, key + " row joint");
    } else {
      fail(kind.key_node, key + " row without a joint needs a name (name: NAME)");
    }
    const std::string where = key + " row '" + row_name + "'";
    checkKeys(entries, allowed, where);
    for (const std::string& parameter : parameters) {
      if (findEntry(entries, parameter) == nullptr) {
        fail(kind.value, fmt::format("{}: missing '{}'; a {} row needs {}", where, parameter, key,
                                     listText(parameters, "and")));
      }
    }

    // A revolute joint adds to theta, a prismatic one to d; Hayati rows have no d.
    std::string joint_parameter;
    if (joint != nullptr) {
      const std::string joint_name = text(joint->value, where + " joint");
      const auto found = joint_index_.find(joint_name);
      const bool prismatic =
          found != joint_index_.end() &&
          model_.joints[static_cast<size_t>(found->second)].type == JointType::kPrismatic;
      if (prismatic && convention == RowConvention::kHayati) {
        fail(joint->value, fmt::format("{}: joint '{}' is prismatic, but a hayati row has no d to "
                                       "drive; use a dh or mdh row",
                                       where, joint_name));
      }
      joint_parameter = prismatic ? "d" : "theta";
    }

    ChainRow row{row_name, convention, parameterCount(model_), 0};
    for (const RowSlot& slot : rowSlots(convention)) {
      const Entry* value = findEntry(entries, slot.parameter);
      ElementaryTransform transform;
      transform.motion = slot.motion;
      transform.axis = slot.axis;
      transform.parameter_name = row_name + "." + slot.parameter;
      transform.nominal =
          motionValue(slot.motion, value->value, fmt::format("{} {}", where, slot.parameter));
      if (joint_parameter == slot.parameter) {
        transform.joint = useJoint(joint->value, slot.motion, transform.parameter_name);
        if (const Entry* sign = findEntry(entries, "sign")) {
          transform.joint_sign = jointSign(sign->value, where);
        }
      }
      addTransform(transform, lineOf(value->key_node));
      ++row.count;
    }
    if (joint == nullptr) {
      if (const Entry* sign = findEntry(entries, "sign")) {
        fail(sign->key_node, where + ": a sign needs a joint (joint: NAME)");
      }
    }
    if (const Entry* fixed = findEntry(entries, "fixed")) {
      if (!fixed->value.IsSequence()) {
        fail(fixed->value, fmt::format("{}: fixed must be a list of its parameters, e.g. "
                                       "fixed: [{}]",
                                       where, parameters.front()));
      }
      for (const YAML::Node& item : fixed->value) {
        const std::string parameter = text(item, where + " fixed parameter");
        if (!contains(parameters, parameter)) {
          fail(item, fmt::format("{}: '{}' is not one of its parameters; expected {}", where,
                                 parameter, listText(parameters)));
        }
        model_.chain[static_cast<size_t>(findParameter(model_, row_name + "." + parameter))]
            .identify = false;
      }
    }
    if (const Entry* prior = findEntry(entries, "prior_sigma")) {
      parseRowPriors(*prior, row, parameters, where);
    }
    model_.rows.push_back(row);
  }

  // prior_sigma: {theta: 0.05, d: 0.5}: the prior standard deviation of some of the row's
  // parameters, in the file's units.
  void parseRowPriors(const Entry& prior, const ChainRow& row,
                      const std::vector<std::string>& parameters, const std::string& where) {
    const std::string example = "prior_sigma: {" + parameters.front() + ": 0.1}";
    const std::vector<Entry> entries = mapEntries(prior.value, where + " prior_sigma", example);
    checkKeys(entries, parameters, where + " prior_sigma");
    for (const Entry& entry : entries) {
      ElementaryTransform& t =
          model_.chain[static_cast<size_t>(findParameter(model_, row.name + "." + entry.key))];
      t.prior_sigma = priorSigma(t.motion, entry.value, where + " prior_sigma " + entry.key);
    }
  }

  // --- Pose-dependent joint errors (joint_errors.hpp) ---

  void parseJointErrors(const YAML::Node& node) {
    const std::string where = "joint_errors";
    const std::vector<Entry> entries =
        mapEntries(node, where, "{gravity: [0, 0, -9.80665], terms: [...]}");
    checkKeys(entries, {"gravity", "masses", "terms"}, where);
    JointErrorModel& je = model_.joint_errors;
    if (const Entry* gravity = findEntry(entries, "gravity")) {
      je.gravity_base_m_s2 = vector3(gravity->value, "joint_errors gravity (m/s^2)", 1.0);
    }
    if (const Entry* masses = findEntry(entries, "masses")) parseMasses(masses->value);
    const Entry* terms = findEntry(entries, "terms");
    if (terms == nullptr && !je.masses.empty()) return;  // masses alone, for known-masses terms
    if (terms == nullptr || !terms->value.IsSequence() || terms->value.size() == 0) {
      fail(node, "joint_errors: expected terms: [{name: j2.h1s, joint: j2, family: harmonic, "
                 "order: 1, function: sin, scale: 1, value: 0}, ...]");
    }
    std::vector<ElementaryTransform> coefficients;
    for (const YAML::Node& item : terms->value) {
      context_line_ = lineOf(item);
      coefficients.push_back(parseTerm(item));
    }
    ChainRow row{"joint_errors", RowConvention::kElementary, parameterCount(model_), 0};
    for (ElementaryTransform& t : coefficients) {
      const std::string family =
          jointErrorFamilyName(je.terms[static_cast<size_t>(t.term)].family);
      if (row.count == 0 || row.name != "joint_errors." + family) {
        if (row.count > 0) model_.rows.push_back(row);
        row = ChainRow{"joint_errors." + family, RowConvention::kElementary,
                       parameterCount(model_), 0};
      }
      model_.chain.push_back(t);
      ++row.count;
    }
    model_.rows.push_back(row);
    try {
      validateJointErrors(model_);
    } catch (const InputError& e) {
      fail(node, e.what());
    }
  }

  Eigen::Vector3d vector3(const YAML::Node& node, const std::string& what,
                          double per_unit) const {
    if (!node.IsSequence() || node.size() != 3) fail(node, what + ": expected [x, y, z]");
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) v[a] = per_unit * number(node[a], what, "a number");
    return v;
  }

  void parseMasses(const YAML::Node& node) {
    if (!node.IsSequence()) {
      fail(node, "joint_errors masses: expected [{link: l3, after: j3.alpha, mass: 2.5, com: "
                 "[0, 10, 50]}, ...]");
    }
    for (const YAML::Node& item : node) {
      context_line_ = lineOf(item);
      const std::vector<Entry> entries =
          mapEntries(item, "joint_errors mass", "{link: l3, after: j3.alpha, mass: 2.5, com: [0, "
                                                "10, 50]}");
      checkKeys(entries, {"link", "after", "mass", "com"}, "joint_errors mass");
      LinkMass m;
      const Entry* link = findEntry(entries, "link");
      m.link = link != nullptr ? text(link->value, "joint_errors mass link") : "";
      const Entry* after = findEntry(entries, "after");
      const Entry* mass = findEntry(entries, "mass");
      if (after == nullptr || mass == nullptr) {
        fail(item, "joint_errors mass: expected after: PARAMETER (the transform the body is "
                   "fixed after) and mass: KG");
      }
      const std::string name = text(after->value, "joint_errors mass after");
      m.frame = findParameter(model_, name);
      if (m.frame < 0) {
        fail(after->value, fmt::format("joint_errors mass: unknown parameter '{}'", name));
      }
      m.mass_kg = number(mass->value, "joint_errors mass", "a mass in kg");
      if (!(m.mass_kg >= 0.0)) fail(mass->value, "joint_errors mass: expected a mass >= 0 kg");
      if (const Entry* com = findEntry(entries, "com")) {
        m.com_mm = vector3(com->value, "joint_errors mass com", millimetresPer(length_unit_));
      }
      model_.joint_errors.masses.push_back(m);
    }
  }

  /// One term: the basis function in model_.joint_errors, its coefficient returned.
  ElementaryTransform parseTerm(const YAML::Node& item) {
    const std::vector<Entry> entries = mapEntries(
        item, "joint error term",
        "{name: j2.h1s, joint: j2, family: harmonic, order: 1, function: sin, scale: 1, value: 0}");
    const Entry* name = findEntry(entries, "name");
    if (name == nullptr) fail(item, "a joint error term has no name; expected name: NAME");
    JointErrorTerm term;
    term.name = text(name->value, "joint error term name");
    const std::string where = "joint error term '" + term.name + "'";
    checkKeys(entries,
              {"name", "joint", "family", "order", "function", "body", "moment", "scale", "value",
               "prior_sigma", "fixed"},
              where);
    term.joint = jointOf(entries, item, where);
    const Motion motion = model_.joints[static_cast<size_t>(term.joint)].type ==
                                  JointType::kRevolute
                              ? Motion::kRotation
                              : Motion::kTranslation;
    parseFamily(entries, item, where, &term);
    if (const Entry* scale = findEntry(entries, "scale")) {
      term.scale = number(scale->value, where + " scale", "a positive number");
    }
    ElementaryTransform t;
    t.motion = motion;
    for (const ElementaryTransform& joint_transform : model_.chain) {
      if (joint_transform.joint == term.joint) t.axis = joint_transform.axis;
    }
    t.parameter_name = term.name;
    t.term = static_cast<int>(model_.joint_errors.terms.size());
    if (const Entry* value = findEntry(entries, "value")) {
      t.nominal = motionValue(motion, value->value, where + " value");
    }
    if (const Entry* prior = findEntry(entries, "prior_sigma")) {
      t.prior_sigma = priorSigma(motion, prior->value, where + " prior_sigma");
    }
    if (const Entry* fixed = findEntry(entries, "fixed")) {
      t.identify = !boolean(fixed->value, where + " fixed");
    }
    if (findParameter(model_, term.name) >= 0) {
      fail(name->value, where + ": the name is a parameter of the chain already");
    }
    model_.joint_errors.terms.push_back(term);
    return t;
  }

  int jointOf(const std::vector<Entry>& entries, const YAML::Node& item,
              const std::string& where) const {
    const Entry* joint = findEntry(entries, "joint");
    if (joint == nullptr) fail(item, where + " has no joint; expected joint: NAME");
    const std::string joint_name = text(joint->value, where + " joint");
    const auto known = joint_index_.find(joint_name);
    if (known == joint_index_.end()) {
      fail(joint->value, fmt::format("{}: unknown joint '{}'", where, joint_name));
    }
    return known->second;
  }

  void parseFamily(const std::vector<Entry>& entries, const YAML::Node& item,
                   const std::string& where, JointErrorTerm* term) const {
    const Entry* family = findEntry(entries, "family");
    const std::string name = family != nullptr && family->value.IsScalar()
                                 ? family->value.Scalar()
                                 : std::string();
    if (name == "harmonic") {
      term->family = JointErrorFamily::kHarmonic;
      if (const Entry* order = findEntry(entries, "order")) {
        term->order = static_cast<int>(number(order->value, where + " order", "an integer >= 1"));
      }
      const Entry* function = findEntry(entries, "function");
      const std::string f = function != nullptr && function->value.IsScalar()
                                ? function->value.Scalar()
                                : std::string();
      if (f != "sin" && f != "cos") fail(item, where + ": expected function: sin or cos");
      term->sine = f == "sin";
    } else if (name == "gravity") {
      term->family = JointErrorFamily::kGravityRegressor;
      const Entry* body = findEntry(entries, "body");
      const Entry* moment = findEntry(entries, "moment");
      if (body == nullptr || moment == nullptr) {
        fail(item, where + ": expected body: JOINT (the body after that joint) and moment: m, "
                           "mcx, mcy or mcz");
      }
      const int body_joint = jointOf({{"joint", body->key_node, body->value}}, item, where);
      for (size_t k = 0; k < model_.chain.size(); ++k) {
        if (model_.chain[k].joint == body_joint) term->link = static_cast<int>(k);
      }
      static const std::vector<std::string> kMoments = {"m", "mcx", "mcy", "mcz"};
      const std::string m = moment->value.IsScalar() ? moment->value.Scalar() : std::string();
      const auto it = std::find(kMoments.begin(), kMoments.end(), m);
      if (it == kMoments.end()) fail(moment->value, where + ": moment: expected m, mcx, mcy or mcz");
      term->moment = static_cast<int>(it - kMoments.begin());
    } else if (name == "known-masses") {
      term->family = JointErrorFamily::kGravityKnownMasses;
    } else {
      fail(family != nullptr ? family->value : item,
           fmt::format("{}: family '{}' is not a joint error family; expected harmonic, gravity "
                       "or known-masses",
                       where, name));
    }
  }

  void parseFixed(const YAML::Node& node) {
    if (node.IsNull()) return;
    if (!node.IsSequence()) fail(node, "fixed: expected a list of parameter names, e.g. [base.rz]");
    for (const YAML::Node& item : node) {
      const std::string name = text(item, "fixed parameter");
      const int index = findParameter(model_, name);
      if (index < 0) {
        fail(item, fmt::format("fixed: unknown parameter '{}'; the model's parameters are {}", name,
                               listText(parameterNames(model_), "and")));
      }
      model_.chain[static_cast<size_t>(index)].identify = false;
    }
  }

  std::string source_;
  int context_line_ = 0;  ///< line of the entry being read, for nodes that carry none
  LengthUnit length_unit_ = LengthUnit::kMillimetre;
  AngleUnit angle_unit_ = AngleUnit::kDegree;
  KinematicModel model_;
  std::map<std::string, int> joint_index_;
  std::vector<int> joint_lines_;                ///< per joint: line of its definition
  std::vector<std::string> joint_users_;        ///< per joint: the parameter it drives
  std::map<std::string, int> joint_use_lines_;  ///< joint name -> line where it is used
  std::map<std::string, int> parameter_lines_;  ///< parameter name -> line of its transform
};

// --- Writing ---

/// Any text as a double-quoted YAML scalar.
std::string quotedText(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// A name as YAML: plain when it cannot be mistaken for anything else, else double-quoted.
std::string yamlText(const std::string& text) {
  bool plain =
      !text.empty() && (std::isalpha(static_cast<unsigned char>(text[0])) != 0 || text[0] == '_');
  for (const char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_' && c != '-' && c != '.') {
      plain = false;
    }
  }
  static const std::vector<std::string> kReserved = {
      "true", "false", "yes", "no", "on",  "off", "null", "y",    "n",
      "True", "False", "Yes", "No", "On",  "Off", "Null", "TRUE", "FALSE",
      "NULL", "YES",   "NO",  "ON", "OFF", "Y",   "N"};
  return plain && !contains(kReserved, text) ? text : quotedText(text);
}

/// A transform's value as written: mm for translations, deg for rotations.
std::string valueText(Motion motion, double value) {
  return motion == Motion::kRotation ? detail::formatInUnit(value, kDegToRad)
                                     : detail::formatDecimal(value);
}

void writeConventionRow(const KinematicModel& model, const ChainRow& row, std::string* out) {
  std::vector<std::string> items;
  const ElementaryTransform* driven = nullptr;
  for (int k = row.first; k < row.first + row.count; ++k) {
    if (model.chain[static_cast<size_t>(k)].joint >= 0)
      driven = &model.chain[static_cast<size_t>(k)];
  }
  const std::string joint_name =
      driven != nullptr ? model.joints[static_cast<size_t>(driven->joint)].name : "";
  if (driven != nullptr) items.push_back("joint: " + yamlText(joint_name));
  if (driven == nullptr || joint_name != row.name) items.push_back("name: " + yamlText(row.name));
  // Parameters in the order the format documents them (theta, d, a, alpha / beta).
  std::vector<std::string> order = {"theta", "d", "a", "alpha", "beta"};
  const std::vector<RowSlot>& slots = rowSlots(row.convention);
  for (const std::string& parameter : order) {
    for (size_t s = 0; s < slots.size(); ++s) {
      if (parameter != slots[s].parameter) continue;
      const ElementaryTransform& t = model.chain[static_cast<size_t>(row.first) + s];
      items.push_back(parameter + ": " + valueText(t.motion, t.nominal));
    }
  }
  if (driven != nullptr && driven->joint_sign < 0) items.emplace_back("sign: -1");
  std::vector<std::string> priors;
  for (const std::string& parameter : order) {
    for (size_t s = 0; s < slots.size(); ++s) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(row.first) + s];
      if (parameter != slots[s].parameter || !(t.prior_sigma > 0.0)) continue;
      priors.push_back(parameter + ": " + valueText(t.motion, t.prior_sigma));
    }
  }
  if (!priors.empty()) items.push_back("prior_sigma: {" + joinText(priors) + "}");
  *out +=
      fmt::format("  - {}: {{{}}}\n", detail::rowConventionKey(row.convention), joinText(items));
}

void writeElementaryRow(const KinematicModel& model, const ChainRow& row, std::string* out) {
  *out += "  - row: " + yamlText(row.name) + "\n";
  const int target = row.count > 0 ? model.chain[static_cast<size_t>(row.first)].target : -1;
  if (target >= 0) {
    *out += "    target: " + yamlText(model.targets[static_cast<size_t>(target)]) + "\n";
  }
  *out += "    transforms:\n";
  for (int k = row.first; k < row.first + row.count; ++k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    std::string item = transformSymbol(t.motion, t.axis) + ": " + valueText(t.motion, t.nominal);
    if (t.joint >= 0)
      item += ", joint: " + yamlText(model.joints[static_cast<size_t>(t.joint)].name);
    if (t.joint >= 0 && t.joint_sign < 0) item += ", sign: -1";
    const std::string default_name =
        row.name + "." + elementarySuffix(t.motion, t.axis, t.joint >= 0);
    if (t.parameter_name != default_name) item += ", name: " + yamlText(t.parameter_name);
    if (t.prior_sigma > 0.0) item += ", prior_sigma: " + valueText(t.motion, t.prior_sigma);
    *out += "      - {" + item + "}\n";
  }
}

std::string vectorText(const Eigen::Vector3d& v) {
  return fmt::format("[{}, {}, {}]", detail::formatDecimal(v[0]), detail::formatDecimal(v[1]),
                     detail::formatDecimal(v[2]));
}

std::string termText(const KinematicModel& model, const ElementaryTransform& t) {
  static const char* const kMoments[] = {"m", "mcx", "mcy", "mcz"};
  const JointErrorTerm& term = model.joint_errors.terms[static_cast<size_t>(t.term)];
  std::string item = fmt::format("name: {}, joint: {}, family: {}", yamlText(term.name),
                                 yamlText(model.joints[static_cast<size_t>(term.joint)].name),
                                 jointErrorFamilyName(term.family));
  if (term.family == JointErrorFamily::kHarmonic) {
    item += fmt::format(", order: {}, function: {}", term.order, term.sine ? "sin" : "cos");
  } else if (term.family == JointErrorFamily::kGravityRegressor) {
    const int body = model.chain[static_cast<size_t>(term.link)].joint;
    item += fmt::format(", body: {}, moment: {}",
                        yamlText(model.joints[static_cast<size_t>(body)].name),
                        kMoments[term.moment]);
  }
  item += ", scale: " + detail::formatDecimal(term.scale);
  item += ", value: " + valueText(t.motion, t.nominal);
  if (t.prior_sigma > 0.0) item += ", prior_sigma: " + valueText(t.motion, t.prior_sigma);
  if (!t.identify) item += ", fixed: true";
  return item;
}

/// The joint_errors section: gravity (m/s^2, base frame), the known masses, and each term with
/// its coefficient (value) in the file's units, deg or mm.
void writeJointErrors(const KinematicModel& model, std::string* out) {
  const JointErrorModel& je = model.joint_errors;
  *out += "joint_errors:  # q_j + sum of value * b(q) / scale over the joint's terms\n";
  *out += "  gravity: " + vectorText(je.gravity_base_m_s2) + "  # m/s^2, robot base frame\n";
  if (!je.masses.empty()) {
    *out += "  masses:  # kg; com in mm, in the frame after the transform named by after\n";
    for (const LinkMass& m : je.masses) {
      if (m.frame < 0) continue;  // fixed to the world: it loads no joint
      *out += fmt::format(
          "    - {{link: {}, after: {}, mass: {}, com: {}}}\n", yamlText(m.link),
          yamlText(model.chain[static_cast<size_t>(std::max(m.frame, 0))].parameter_name),
          detail::formatDecimal(m.mass_kg), vectorText(m.com_mm));
    }
  }
  if (je.terms.empty()) return;
  *out += "  terms:\n";
  for (const ElementaryTransform& t : model.chain) {
    if (t.isJointErrorTerm()) *out += "    - {" + termText(model, t) + "}\n";
  }
}

}  // namespace

KinematicModel parseModelYaml(const std::string& text, const std::string& source_name) {
  return ModelParser(source_name).parse(text);
}

KinematicModel readModelYaml(const std::string& path) {
  return parseModelYaml(readFile(path), path);
}

std::string modelToYaml(const KinematicModel& model) {
  std::string out = "# kincal robot model: lengths in mm, angles in deg.\n";
  out += "kincal_model: 1\n";
  out += "name: " + yamlText(model.name.empty() ? std::string("robot") : model.name) + "\n";
  if (!model.description.empty()) {
    out += "description: " + quotedText(model.description) + "\n";  // free text: always quoted
  }
  out += "units: {length: mm, angle: deg}\n";
  out += model.joints.empty() ? "joints: []\n" : "joints:\n";
  for (const Joint& joint : model.joints) {
    const bool revolute = joint.type == JointType::kRevolute;
    const double per_unit = revolute ? kDegToRad : 1.0;
    std::string item = fmt::format("name: {}, type: {}", yamlText(joint.name),
                                   revolute ? "revolute" : "prismatic");
    if (joint.lower > -kNoLimit) item += ", lower: " + detail::formatInUnit(joint.lower, per_unit);
    if (joint.upper < kNoLimit) item += ", upper: " + detail::formatInUnit(joint.upper, per_unit);
    out += "  - {" + item + "}\n";
  }
  out += "chain:\n";
  for (const ChainRow& row : detail::chainRows(model)) {
    if (model.chain[static_cast<size_t>(row.first)].isJointErrorTerm()) continue;
    if (row.convention != RowConvention::kElementary && detail::readsAsConvention(model, row)) {
      writeConventionRow(model, row, &out);
    } else {
      writeElementaryRow(model, row, &out);
    }
  }
  if (hasJointErrors(model) || !model.joint_errors.masses.empty()) writeJointErrors(model, &out);
  std::vector<std::string> fixed;
  for (const ElementaryTransform& t : model.chain) {
    if (!t.identify && !t.isJointErrorTerm()) fixed.push_back(yamlText(t.parameter_name));
  }
  if (!fixed.empty()) out += "fixed: [" + joinText(fixed) + "]\n";
  return out;
}

void writeModelYaml(const KinematicModel& model, const std::string& path) {
  writeFileAtomically(path, modelToYaml(model));
}

}  // namespace kincal
