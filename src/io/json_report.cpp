#include "kincal/io/json_report.hpp"

namespace kincal {

nlohmann::json parametersToJson(const KinematicModel& model) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    out.push_back({{"index", k},
                   {"name", t.parameter_name},
                   {"transform", transformSymbol(t.motion, t.axis)},
                   {"unit", parameterUnit(t.motion)},
                   {"nominal", t.nominal},
                   {"joint", t.joint >= 0 ? nlohmann::json(model.joints[static_cast<size_t>(
                                                               t.joint)].name)
                                          : nlohmann::json(nullptr)},
                   {"free_by_default", t.identify}});
  }
  return out;
}

}  // namespace kincal
