#include "io/detail/chain_rows.hpp"

#include <string>

namespace kincal::detail {

const std::vector<RowSlot>& rowSlots(RowConvention convention) {
  using M = Motion;
  static const std::vector<RowSlot> kDh = {{M::kRotation, Axis::kZ, "theta"},
                                           {M::kTranslation, Axis::kZ, "d"},
                                           {M::kTranslation, Axis::kX, "a"},
                                           {M::kRotation, Axis::kX, "alpha"}};
  static const std::vector<RowSlot> kMdh = {{M::kRotation, Axis::kX, "alpha"},
                                            {M::kTranslation, Axis::kX, "a"},
                                            {M::kRotation, Axis::kZ, "theta"},
                                            {M::kTranslation, Axis::kZ, "d"}};
  static const std::vector<RowSlot> kHayati = {{M::kRotation, Axis::kZ, "theta"},
                                               {M::kTranslation, Axis::kX, "a"},
                                               {M::kRotation, Axis::kX, "alpha"},
                                               {M::kRotation, Axis::kY, "beta"}};
  static const std::vector<RowSlot> kNone;
  switch (convention) {
    case RowConvention::kDenavitHartenberg:
      return kDh;
    case RowConvention::kModifiedDenavitHartenberg:
      return kMdh;
    case RowConvention::kHayati:
      return kHayati;
    case RowConvention::kElementary:
      break;
  }
  return kNone;
}

const char* rowConventionKey(RowConvention convention) {
  switch (convention) {
    case RowConvention::kDenavitHartenberg:
      return "dh";
    case RowConvention::kModifiedDenavitHartenberg:
      return "mdh";
    case RowConvention::kHayati:
      return "hayati";
    case RowConvention::kElementary:
      break;
  }
  return "elementary";
}

std::vector<ChainRow> chainRows(const KinematicModel& model) {
  int next = 0;
  bool usable = !model.rows.empty();
  for (const ChainRow& row : model.rows) {
    if (row.first != next || row.count <= 0) usable = false;
    next += row.count;
  }
  if (usable && next == parameterCount(model)) return model.rows;
  std::vector<ChainRow> rows;
  for (int k = 0; k < parameterCount(model); ++k) {
    const std::string& name = model.chain[static_cast<size_t>(k)].parameter_name;
    const size_t dot = name.rfind('.');
    const std::string prefix = dot == std::string::npos ? name : name.substr(0, dot);
    if (rows.empty() || rows.back().name != prefix) {
      rows.push_back({prefix, RowConvention::kElementary, k, 0});
    }
    ++rows.back().count;
  }
  return rows;
}

bool readsAsConvention(const KinematicModel& model, const ChainRow& row) {
  const std::vector<RowSlot>& slots = rowSlots(row.convention);
  if (slots.empty() || row.count != static_cast<int>(slots.size()) || row.name.empty()) {
    return false;
  }
  int joints = 0;
  for (size_t s = 0; s < slots.size(); ++s) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(row.first) + s];
    if (t.motion != slots[s].motion || t.axis != slots[s].axis) return false;
    if (t.parameter_name != row.name + "." + slots[s].parameter) return false;
    if (t.joint < 0) continue;
    ++joints;
    const std::string parameter = slots[s].parameter;
    const bool revolute = model.joints[static_cast<size_t>(t.joint)].type == JointType::kRevolute;
    if (parameter != (revolute ? "theta" : "d")) return false;
  }
  return joints <= 1;
}

}  // namespace kincal::detail
