// Fuzzes the measurement CSV reader: any input either throws InputError or gives what the format
// promises: at least one pose, every joint and coordinate finite, each pose with its line.
// The unit options (--angle-unit, --length-unit) follow the input's length (fuzz_options.hpp).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_options.hpp"
#include "kincal/builtin_models.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/measurement_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const kincal::KinematicModel model = kincal::builtinModel("irb140");
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<kincal::InputWarning> warnings;
  kincal::MeasurementSet set;
  try {
    set = kincal::parseMeasurementCsv(text, "fuzz.csv", model, kincal::fuzz::unitsFor(size),
                                      &warnings);
  } catch (const kincal::InputError&) {
    return 0;
  }
  if (set.measurements.empty()) __builtin_trap();
  for (const kincal::Measurement& m : set.measurements) {
    if (m.q.size() != kincal::jointCount(model) || m.source_line <= 0) __builtin_trap();
    if (!m.q.allFinite() || !m.p_world_tcp_mm.allFinite()) __builtin_trap();  // "not finite"
  }
  for (const kincal::InputWarning& w : warnings) {
    if (w.format().empty()) __builtin_trap();
  }
  return 0;
}
