// kincal (private): numbers as text at the file boundary, read strictly and written so that
// reading them back gives the same double.
//
//   double v = 0;
//   if (!parseDecimal(" -90 ", &v)) ...;                        // v == -90
//   std::string s = formatInUnit(angle_rad, radiansPer(AngleUnit::kDegree));  // "-90"
#pragma once

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace kincal::detail {

/// Parses the whole of `text` (surrounding blanks allowed) as a decimal number. Returns false for
/// anything else, including an empty text. The result may be NaN or infinite ("nan", "inf",
/// "1e999"): the caller says why that is wrong.
inline bool parseDecimal(const std::string& text, double* value) {
  size_t begin = 0;
  size_t end = text.size();
  while (begin < end && (text[begin] == ' ' || text[begin] == '\t')) ++begin;
  while (end > begin && (text[end - 1] == ' ' || text[end - 1] == '\t')) --end;
  if (begin == end) return false;
  const std::string trimmed = text.substr(begin, end - begin);
  // strtod also reads hexadecimal floats, which no instrument writes; refuse them as a typo.
  if (trimmed.find_first_of("xX") != std::string::npos) return false;
  char* stop = nullptr;
  errno = 0;
  const double parsed = std::strtod(trimmed.c_str(), &stop);
  if (stop != trimmed.c_str() + trimmed.size()) return false;
  *value = parsed;
  return true;
}

/// Shortest text that reads back as exactly `value`.
inline std::string formatDecimal(double value) { return fmt::format("{}", value); }

/// `internal` (mm or rad) written in a file unit of which one is `internal_per_unit` internal
/// units: the shortest decimal d with d * internal_per_unit == internal, which is how readers
/// convert, so that writing and reading back gives the same double. When no such d exists (a
/// value that no file in that unit can state exactly), the nearest 17-digit one.
inline std::string formatInUnit(double internal, double internal_per_unit) {
  if (internal_per_unit == 1.0 || !std::isfinite(internal)) return formatDecimal(internal);
  const double quotient = internal / internal_per_unit;
  std::string best;
  auto consider = [&](double candidate) {
    if (candidate * internal_per_unit != internal) return;
    std::string text = formatDecimal(candidate);
    if (best.empty() || text.size() < best.size()) best = std::move(text);
  };
  // Rounding the quotient to fewer digits often finds a shorter decimal that converts to the
  // same double ("0.1" rather than "0.10000000000000002").
  for (int digits = 6; digits <= 17; ++digits) {
    double rounded = 0.0;
    if (parseDecimal(fmt::format("{:.{}g}", quotient, digits), &rounded)) consider(rounded);
  }
  consider(quotient);
  consider(std::nextafter(quotient, -HUGE_VAL));
  consider(std::nextafter(quotient, HUGE_VAL));
  return best.empty() ? formatDecimal(quotient) : best;
}

}  // namespace kincal::detail
