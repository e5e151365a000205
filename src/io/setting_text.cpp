// Calibration settings given as text: parsed once for the program and the Python module.
#include "kincal/io/setting_text.hpp"

#include <fmt/core.h>

#include <cmath>
#include <exception>
#include <sstream>
#include <algorithm>

#include "kincal/input_error.hpp"

namespace kincal {

double positiveNumberSetting(const std::string& text, const std::string& what) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v) && v > 0) return v;
  } catch (const std::exception&) {
  }
  throw InputError(what + ": '" + text + "' is not a positive number");
}

std::optional<CrossValidationOptions> crossValidationSetting(const std::string& text,
                                                             int configurations,
                                                             const std::string& option) {
  std::string scheme = text;
  std::string argument;
  const size_t colon = text.find(':');
  if (colon != std::string::npos) {
    scheme = text.substr(0, colon);
    argument = text.substr(colon + 1);
  }
  if (scheme == "none") return std::nullopt;
  CrossValidationOptions cv;
  if (scheme == "auto") {
    if (configurations < 10) return std::nullopt;
    cv.scheme = CrossValidationScheme::kKFold;
    cv.folds = 5;
    return cv;
  }
  if (!parseCrossValidationScheme(scheme, &cv.scheme)) {
    throw InputError(option + " '" + text +
                     "' not understood; expected none, auto, holdout[:FRACTION], kfold[:K] or loo");
  }
  if (!argument.empty()) {
    if (cv.scheme == CrossValidationScheme::kKFold) {
      cv.folds = static_cast<int>(positiveNumberSetting(argument, option + " kfold"));
    } else if (cv.scheme == CrossValidationScheme::kHoldOut) {
      cv.holdout_fraction = positiveNumberSetting(argument, option + " holdout");
    } else {
      throw InputError(option + " loo takes no argument");
    }
  }
  cv.validate();
  return cv;
}

OrientationFrameMode orientationFrameSetting(const std::string& text, const std::string& option) {
  if (text == "auto") return OrientationFrameMode::kAuto;
  if (text == "none") return OrientationFrameMode::kNone;
  if (text == "estimate") return OrientationFrameMode::kEstimate;
  throw InputError(option + " '" + text + "' not understood; expected auto, none or estimate");
}

ParameterSelection parameterSelectionSetting(const std::string& text, const std::string& option) {
  ParameterSelection selection = ParameterSelection::kCrossValidation;
  if (!parseParameterSelection(text, &selection)) {
    throw InputError(option + " '" + text + "' not understood; expected cv, paper or prior");
  }
  return selection;
}

CrossValidationRequest crossValidationRequestSetting(const std::string& text,
                                                     const std::string& option) {
  CrossValidationRequest request;
  if (text == "auto") return request;
  // Any count of configurations resolves an explicit scheme the same way.
  const std::optional<CrossValidationOptions> given = crossValidationSetting(text, 0, option);
  request.kind = given ? CrossValidationRequest::Kind::kGiven : CrossValidationRequest::Kind::kNone;
  if (given) request.given = *given;
  return request;
}

FrameRegistrationMode frameRegistrationSetting(const std::string& text, const std::string& option) {
  if (text == "auto") return FrameRegistrationMode::kAuto;
  if (text == "none") return FrameRegistrationMode::kNone;
  if (text == "world") return FrameRegistrationMode::kWorld;
  if (text == "world+tool") return FrameRegistrationMode::kWorldAndTool;
  throw InputError(option + " '" + text +
                   "' not understood; expected auto, none, world or world+tool");
}

SolverChoice solverSetting(const std::string& text, const std::string& option) {
  if (text == "kincal") return SolverChoice::kKincal;
#ifdef KINCAL_HAVE_CERES
  if (text == "ceres") return SolverChoice::kCeres;
  throw InputError(option + " '" + text + "' not understood; expected kincal or ceres");
#else
  throw InputError(option + " '" + text +
                   "' not available; this kincal was built without Ceres; expected kincal");
#endif
}

WeightsMode weightsSetting(const std::string& text, const std::string& option) {
  if (text == "auto") return WeightsMode::kAuto;
  if (text == "stated") return WeightsMode::kStated;
  throw InputError(option + " '" + text + "' not understood; expected auto or stated");
}

ColumnScaling columnScalingSetting(const std::string& text, const std::string& option) {
  ColumnScaling scaling = ColumnScaling::kPaper;
  if (!parseColumnScaling(text, &scaling)) {
    throw InputError(option + " '" + text + "' not understood; expected paper, unit-norm or none");
  }
  return scaling;
}

RobustLossSpec robustLossSetting(const std::string& text, const std::string& /*option*/) {
  return parseRobustLoss(text);  // its errors name the loss as written
}

ConstraintCrossValidationRequest constraintCrossValidationSetting(const std::string& text,
                                                                  const std::string& option) {
  using Kind = ConstraintCrossValidationRequest::Kind;
  ConstraintCrossValidationRequest request;
  if (text == "auto") return request;
  if (text == "none") request.kind = Kind::kNone;
  if (text == "positions") request.kind = Kind::kPositions;
  if (text == "kfold") request.kind = Kind::kConfigurations;
  if (text.rfind("kfold:", 0) == 0) {
    request.kind = Kind::kConfigurations;
    request.folds = static_cast<int>(positiveNumberSetting(text.substr(6), option + " kfold:K"));
  }
  if (request.kind == Kind::kAuto) {
    throw InputError(option + " '" + text +
                     "' not understood with constraint rows; expected auto, none, positions or "
                     "kfold[:K]");
  }
  return request;
}

ConstraintRule constraintRuleSetting(const std::string& text, const std::string& option) {
  return parseConstraintRule(text, option);
}

std::vector<double> numberListSetting(const std::string& text, const std::string& what) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string field;
  while (std::getline(in, field, ',')) {
    size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || field.find_first_not_of(" \t", used) != std::string::npos ||
        !std::isfinite(value)) {
      throw InputError(fmt::format("{}: '{}' is not a number", what, field));
    }
    values.push_back(value);
  }
  return values;
}

JointErrorSetting jointErrorsSetting(const std::string& text, const std::string& option) {
  JointErrorSetting setting;
  if (text == "auto") return setting;
  if (text == "none") {
    setting.mode = JointErrorSetting::Mode::kNone;
    return setting;
  }
  setting.mode = JointErrorSetting::Mode::kGiven;
  std::stringstream in(text);
  std::string field;
  while (std::getline(in, field, ',')) {
    JointErrorFamily family = JointErrorFamily::kHarmonic;
    if (field == "gravity") {
      family = JointErrorFamily::kGravityRegressor;
    } else if (field == "harmonics" || field == "harmonic") {
      family = JointErrorFamily::kHarmonic;
    } else if (field == "known-masses") {
      family = JointErrorFamily::kGravityKnownMasses;
    } else {
      throw InputError(fmt::format("{} '{}': '{}' is not a joint error family; expected auto, "
                                   "none, or a list of gravity, harmonics and known-masses",
                                   option, text, field));
    }
    if (std::find(setting.families.begin(), setting.families.end(), family) !=
        setting.families.end()) {
      throw InputError(fmt::format("{} '{}': '{}' is given twice", option, text, field));
    }
    setting.families.push_back(family);
  }
  if (setting.families.empty()) {
    throw InputError(fmt::format("{} is empty; expected auto, none, or a list of gravity, "
                                 "harmonics and known-masses",
                                 option));
  }
  return setting;
}

Eigen::Vector3d gravitySetting(const std::string& text, const std::string& option) {
  const std::vector<double> v = numberListSetting(text, option);
  if (v.size() != 3) {
    throw InputError(fmt::format("{} '{}': expected x,y,z, the direction of gravity in the "
                                 "robot's base frame (0,0,-1 for an arm standing upright)",
                                 option, text));
  }
  const Eigen::Vector3d g(v[0], v[1], v[2]);
  if (!(g.norm() > 0.0)) throw InputError(fmt::format("{} '{}': the direction is zero", option, text));
  return kStandardGravity_m_s2 * g.normalized();
}

std::vector<int> harmonicOrdersSetting(const std::string& text, const std::string& option) {
  std::vector<int> orders;
  for (double v : numberListSetting(text, option)) {
    if (v != std::floor(v) || v < 1.0 || v > 1000.0) {
      throw InputError(fmt::format("{} '{}': {} is not an order; expected integers >= 1", option,
                                   text, v));
    }
    const int n = static_cast<int>(v);
    if (std::find(orders.begin(), orders.end(), n) != orders.end()) {
      throw InputError(fmt::format("{} '{}': order {} is given twice", option, text, n));
    }
    orders.push_back(n);
  }
  return orders;
}

}  // namespace kincal
