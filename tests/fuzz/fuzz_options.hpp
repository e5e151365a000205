// What the harnesses share: the reader options chosen by the first byte of the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "kincal/io/measurement_csv.hpp"
#include "kincal/units.hpp"

namespace kincal::fuzz {

/// `--angle-unit` / `--length-unit` as the first byte's low four bits choose them (none, one or
/// the other unit each); the rest of the input is the file.
inline CsvUnits unitsFrom(const std::uint8_t* data, std::size_t size, std::string* text) {
  CsvUnits units;
  if (size == 0) {
    text->clear();
    return units;
  }
  const std::uint8_t choice = data[0];
  if ((choice & 3) == 1) units.angle = AngleUnit::kDegree;
  if ((choice & 3) == 2) units.angle = AngleUnit::kRadian;
  if (((choice >> 2) & 3) == 1) units.length = LengthUnit::kMillimetre;
  if (((choice >> 2) & 3) == 2) units.length = LengthUnit::kMetre;
  text->assign(reinterpret_cast<const char*>(data) + 1, size - 1);
  return units;
}

}  // namespace kincal::fuzz
