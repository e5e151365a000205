#include "kincal/model/units.hpp"

namespace kincal {

double millimetresPer(LengthUnit unit) { return unit == LengthUnit::kMetre ? 1000.0 : 1.0; }

double radiansPer(AngleUnit unit) { return unit == AngleUnit::kDegree ? kDegToRad : 1.0; }

std::optional<LengthUnit> parseLengthUnit(const std::string& text) {
  if (text == "mm") return LengthUnit::kMillimetre;
  if (text == "m") return LengthUnit::kMetre;
  return std::nullopt;
}

std::optional<AngleUnit> parseAngleUnit(const std::string& text) {
  if (text == "deg") return AngleUnit::kDegree;
  if (text == "rad") return AngleUnit::kRadian;
  return std::nullopt;
}

std::string unitName(LengthUnit unit) { return unit == LengthUnit::kMetre ? "m" : "mm"; }

std::string unitName(AngleUnit unit) { return unit == AngleUnit::kDegree ? "deg" : "rad"; }

}  // namespace kincal
