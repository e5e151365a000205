// Fuzzes the model YAML reader: any input either throws InputError or gives a valid model, which
// the lint accepts and which, written and read back, is the same robot.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "kincal/input_error.hpp"
#include "kincal/io/model_yaml.hpp"
#include "kincal/model/model_lint.hpp"

namespace {

/// Equal, or both no limit, or within the rounding of writing an angle in degrees and reading it
/// back (formatInUnit: exact, or 17 digits that come back within an ulp or so).
bool same(double a, double b) {
  if (a == b) return true;
  if (std::abs(a) >= 1e300 && std::abs(b) >= 1e300 && (a < 0) == (b < 0)) return true;
  return std::abs(a - b) <= 1e-14 * std::max(std::abs(a), std::abs(b));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  kincal::KinematicModel model;
  try {
    model = kincal::parseModelYaml(text, "fuzz.yaml");
  } catch (const kincal::InputError&) {
    return 0;
  }
  kincal::lintModel(model);
  kincal::KinematicModel back;
  try {
    back = kincal::parseModelYaml(kincal::modelToYaml(model), "round-trip.yaml");
  } catch (const kincal::InputError&) {
    __builtin_trap();  // kincal wrote a model it cannot read
  }
  if (back.joints.size() != model.joints.size() || back.chain.size() != model.chain.size()) {
    __builtin_trap();
  }
  for (size_t j = 0; j < model.joints.size(); ++j) {
    const kincal::Joint& a = model.joints[j];
    const kincal::Joint& b = back.joints[j];
    if (a.name != b.name || a.type != b.type || !same(a.lower, b.lower) ||
        !same(a.upper, b.upper)) {
      __builtin_trap();
    }
  }
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const kincal::ElementaryTransform& a = model.chain[k];
    const kincal::ElementaryTransform& b = back.chain[k];
    if (a.motion != b.motion || a.axis != b.axis || a.joint != b.joint ||
        a.joint_sign != b.joint_sign || a.parameter_name != b.parameter_name ||
        a.identify != b.identify || !same(a.nominal, b.nominal)) {
      __builtin_trap();
    }
  }
  return 0;
}
