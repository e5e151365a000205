#include "kincal/measure/robust_loss.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "kincal/input_error.hpp"

namespace kincal {

RobustLossSpec parseRobustLoss(const std::string& text) {
  const std::string expected = "expected none, huber, cauchy, huber:C or cauchy:C (C > 0, sigmas)";
  RobustLossSpec spec;
  const size_t colon = text.find(':');
  const std::string name = text.substr(0, colon);
  if (name == "none") {
    if (colon != std::string::npos) throw InputError("robust loss '" + text + "': " + expected);
    return spec;
  }
  if (name == "huber") {
    spec.loss = RobustLoss::kHuber;
  } else if (name == "cauchy") {
    spec.loss = RobustLoss::kCauchy;
  } else {
    throw InputError("unknown robust loss '" + text + "'; " + expected);
  }
  if (colon != std::string::npos) {
    const std::string number = text.substr(colon + 1);
    char* end = nullptr;
    const double c = std::strtod(number.c_str(), &end);
    if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(c) || c <= 0) {
      throw InputError("robust loss '" + text + "': the scale '" + number +
                       "' is not a positive number; " + expected);
    }
    spec.scale = c;
  }
  return spec;
}

std::string robustLossName(const RobustLossSpec& spec) {
  char scale[32];
  std::snprintf(scale, sizeof scale, "%g", spec.scale);
  switch (spec.loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return std::string("huber:") + scale;
    case RobustLoss::kCauchy:
      return std::string("cauchy:") + scale;
  }
  return "?";
}

double robustCost(const RobustLossSpec& spec, double s) {
  const double c2 = spec.scale * spec.scale;
  switch (spec.loss) {
    case RobustLoss::kNone:
      return s;
    case RobustLoss::kHuber:
      return s <= c2 ? s : 2.0 * spec.scale * std::sqrt(s) - c2;
    case RobustLoss::kCauchy:
      return c2 * std::log1p(s / c2);
  }
  return s;
}

double robustWeight(const RobustLossSpec& spec, double s) {
  const double c2 = spec.scale * spec.scale;
  switch (spec.loss) {
    case RobustLoss::kNone:
      return 1.0;
    case RobustLoss::kHuber:
      return s <= c2 ? 1.0 : spec.scale / std::sqrt(s);
    case RobustLoss::kCauchy:
      return 1.0 / (1.0 + s / c2);
  }
  return 1.0;
}

}  // namespace kincal
