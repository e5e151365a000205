// Fuzzes the measurement CSV reader: any input either throws InputError or gives what the format
// promises: at least one pose, every joint and coordinate finite, each pose with its line.
// Each input is read without unit options, then with the options its length chooses
// (fuzz_options.hpp).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_options.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/measurement_csv.hpp"

namespace {

/// Reads `text` with `units`; checks what a successful read promises.
void check(const std::string& text, const kincal::CsvUnits& units) {
  static const kincal::KinematicModel model = kincal::builtinModel("irb140");
  std::vector<kincal::InputWarning> warnings;
  kincal::MeasurementSet set;
  try {
    set = kincal::parseMeasurementCsv(text, "fuzz.csv", model, units, &warnings);
  } catch (const kincal::InputError&) {
    return;
  }
  if (set.measurements.empty()) __builtin_trap();
  for (const kincal::Measurement& m : set.measurements) {
    if (m.q.size() != kincal::jointCount(model) || m.source_line <= 0) __builtin_trap();
    if (!m.q.allFinite() || !m.p_world_tcp_mm.allFinite()) __builtin_trap();  // "not finite"
  }
  for (const kincal::InputWarning& w : warnings) {
    if (w.format().empty()) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  check(text, {});  // the file as it is, without options
  const kincal::CsvUnits units = kincal::fuzz::unitsFor(size);
  if (units.angle || units.length) check(text, units);
  return 0;
}
