// What the CSV harnesses share: unit options chosen by the length of the input, so that a crashing
// input reproduces with the same options. (The harnesses also read every input without options.)
#pragma once

#include <cstddef>

#include "kincal/io/measurement_csv.hpp"
#include "kincal/model/units.hpp"

namespace kincal::fuzz {

/// `--angle-unit` none, deg or rad and `--length-unit` none, mm or m: one of the nine pairs.
inline CsvUnits unitsFor(std::size_t size) {
  CsvUnits units;
  const std::size_t choice = size % 9;
  if (choice % 3 == 1) units.angle = AngleUnit::kDegree;
  if (choice % 3 == 2) units.angle = AngleUnit::kRadian;
  if (choice / 3 == 1) units.length = LengthUnit::kMillimetre;
  if (choice / 3 == 2) units.length = LengthUnit::kMetre;
  return units;
}

}  // namespace kincal::fuzz
