// Fuzzes the robot program CSV reader: any input either throws InputError or gives what the format
// promises: at least one target, every value finite, joint values for every joint or none. The
// targets are then taken as the compensation takes them. Each input is read without unit
// options, then with the options its length chooses (fuzz_options.hpp).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_options.hpp"
#include "kincal/io/builtin_models.hpp"
#include "kincal/input_error.hpp"
#include "kincal/io/program_csv.hpp"

namespace {

/// Reads `text` with `units`; checks what a successful read promises.
void check(const std::string& text, const kincal::CsvUnits& units) {
  static const kincal::KinematicModel model = kincal::builtinModel("irb140");
  std::vector<kincal::InputWarning> warnings;
  kincal::RobotProgram program;
  try {
    program = kincal::parseProgramCsv(text, "fuzz.csv", model, units, &warnings);
  } catch (const kincal::InputError&) {
    return;
  }
  if (program.targets.empty()) __builtin_trap();
  const long joints = program.has_joints ? kincal::jointCount(model) : 0;
  for (const kincal::ProgramTarget& t : program.targets) {
    if (t.q.size() != joints || t.source_line <= 0) __builtin_trap();
    if (!t.q.allFinite() || !t.position_mm.allFinite()) __builtin_trap();
    if (t.roll_pitch_yaw_rad.has_value() != program.has_orientation) __builtin_trap();
    if (t.roll_pitch_yaw_rad && !t.roll_pitch_yaw_rad->allFinite()) __builtin_trap();
  }
  try {
    if (program.cartesian()) {
      kincal::cartesianTargets(program);
    } else {
      kincal::jointTargets(program);
    }
  } catch (const kincal::InputError&) {
    __builtin_trap();  // a program that reads has targets of its kind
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
