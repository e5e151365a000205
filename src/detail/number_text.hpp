// kincal (private): numbers as text for summaries and figure captions. Below every stage.
#pragma once

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace kincal::detail {

/// `x` with `digits` decimals; "n/a" for NaN, "inf" for infinity.
inline std::string fixed(double x, int digits) {
  if (std::isnan(x)) return "n/a";
  if (std::isinf(x)) return "inf";
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << x;
  return out.str();
}

/// `x` with `digits` significant digits; "n/a" for NaN, "inf" for infinity.
inline std::string general(double x, int digits = 3) {
  if (std::isnan(x)) return "n/a";
  if (std::isinf(x)) return "inf";
  std::ostringstream out;
  out << std::setprecision(digits) << x;
  return out.str();
}

}  // namespace kincal::detail
