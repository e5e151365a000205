#include "kincal/identify/joint_error_summary.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace kincal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The identified coefficients: those of the covariance, or, without one, those not zero.
std::vector<int> identifiedTerms(const KinematicModel& model, const Eigen::VectorXd& error,
                                 const ParameterUncertainty& u) {
  std::vector<int> out;
  for (int k : jointErrorParameters(model)) {
    const bool in_covariance =
        u.usable() && std::find(u.parameters.begin(), u.parameters.end(), k) != u.parameters.end();
    if (in_covariance || (!u.usable() && error[k] != 0.0)) out.push_back(k);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Position of parameter k in the covariance, or -1.
int covarianceIndex(const ParameterUncertainty& u, int k) {
  if (!u.usable()) return -1;
  const auto it = std::find(u.parameters.begin(), u.parameters.end(), k);
  return it == u.parameters.end() ? -1 : static_cast<int>(it - u.parameters.begin());
}

double rmsOf(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x * x;
  return v.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(v.size()));
}

/// The standard error of delta_q_j at one configuration: sqrt(g^T C g), g the scaled basis of
/// the joint's identified terms.
double deflectionStandardError(const KinematicModel& model, const ParameterUncertainty& u,
                               const std::vector<int>& terms, int joint,
                               const Eigen::VectorXd& basis) {
  if (!u.usable()) return kNaN;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(u.parameters.size()));
  for (int k : terms) {
    const int term = model.chain[static_cast<size_t>(k)].term;
    if (model.joint_errors.terms[static_cast<size_t>(term)].joint != joint) continue;
    const int i = covarianceIndex(u, k);
    if (i >= 0) g[i] = basis[term];
  }
  return std::sqrt(std::max(0.0, g.dot(u.covariance * g)));
}

/// The per-term figures, and each configuration's scaled basis (rows) for the joints'.
std::vector<JointErrorTermSize> termSizes(const KinematicModel& model, const Eigen::VectorXd& error,
                                          const ParameterUncertainty& u,
                                          const std::vector<int>& terms,
                                          const std::vector<Eigen::VectorXd>& bases) {
  std::vector<JointErrorTermSize> out;
  for (int k : terms) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    const JointErrorTerm& term = model.joint_errors.terms[static_cast<size_t>(t.term)];
    JointErrorTermSize size;
    size.name = term.name;
    size.family = term.family;
    size.joint = term.joint;
    size.coefficient = t.nominal + error[k];
    const int i = covarianceIndex(u, k);
    size.standard_error = i >= 0 ? std::sqrt(u.covariance(i, i)) : kNaN;
    std::vector<double> parts;
    for (const Eigen::VectorXd& b : bases) parts.push_back(size.coefficient * b[t.term]);
    size.rms = rmsOf(parts);
    out.push_back(size);
  }
  return out;
}

}  // namespace

JointErrorSummary summarizeJointErrors(const KinematicModel& model, const Eigen::VectorXd& error,
                                       const ParameterUncertainty& uncertainty,
                                       const MeasurementSet& data,
                                       const std::vector<FamilyTrial>& trials) {
  JointErrorSummary s;
  s.trials = trials;
  if (!hasJointErrors(model)) return s;
  const std::vector<int> terms = identifiedTerms(model, error, uncertainty);
  std::vector<Eigen::VectorXd> bases, deltas;
  for (const Measurement& m : data.measurements) {
    Eigen::VectorXd b;
    deltas.push_back(jointErrorsAt(model, m.q, error, nullptr, &b));
    bases.push_back(b);
  }
  s.configurations = static_cast<int>(bases.size());
  s.terms = termSizes(model, error, uncertainty, terms, bases);
  for (int j = 0; j < jointCount(model); ++j) {
    JointErrorSize size;
    size.joint = j;
    size.name = model.joints[static_cast<size_t>(j)].name;
    size.prismatic = model.joints[static_cast<size_t>(j)].type == JointType::kPrismatic;
    for (const JointErrorTermSize& t : s.terms) size.terms += t.joint == j ? 1 : 0;
    if (size.terms == 0) continue;
    std::vector<double> values;
    size_t at = 0;
    for (size_t i = 0; i < deltas.size(); ++i) {
      values.push_back(deltas[i][j]);
      if (std::abs(values[i]) > std::abs(values[at])) at = i;
    }
    size.rms = rmsOf(values);
    size.largest = values.empty() ? 0.0 : std::abs(values[at]);
    size.largest_standard_error =
        values.empty() ? kNaN : deflectionStandardError(model, uncertainty, terms, j, bases[at]);
    s.joints.push_back(size);
  }
  return s;
}

double JointErrorSummary::geometryOnlyPressRms() const {
  for (const FamilyTrial& t : trials) {
    if (t.geometry_only && t.ok) return t.press_rms_mm;
  }
  return kNaN;
}

std::string JointErrorSummary::text() const { return jointsText() + familiesText(); }

std::string JointErrorSummary::familiesText() const {
  return trials.empty() ? "" : familyTrialsText(trials);
}

std::string JointErrorSummary::jointsText() const {
  std::string out;
  if (!joints.empty()) {
    out += fmt::format("joint errors over the {} measured configurations (mrad; mm for a "
                       "prismatic joint):\n",
                       configurations);
    for (const JointErrorSize& j : joints) {
      const double unit = j.prismatic ? 1.0 : 1e3;
      out += fmt::format("  {:<10} rms {:.4f}, largest {:.4f} +- {:.2g} ({} terms)\n", j.name,
                         unit * j.rms, unit * j.largest, unit * j.largest_standard_error, j.terms);
    }
  }
  return out;
}

nlohmann::json JointErrorSummary::toJson() const {
  const auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
  nlohmann::json doc;
  doc["configurations"] = configurations;
  doc["joints"] = nlohmann::json::array();
  for (const JointErrorSize& j : joints) {
    doc["joints"].push_back({{"joint", j.name},
                             {"unit", j.prismatic ? "mm" : "rad"},
                             {"rms", j.rms},
                             {"largest", j.largest},
                             {"largest_standard_error", finite(j.largest_standard_error)},
                             {"terms", j.terms}});
  }
  doc["terms"] = nlohmann::json::array();
  for (const JointErrorTermSize& t : terms) {
    doc["terms"].push_back({{"name", t.name},
                            {"family", jointErrorFamilyName(t.family)},
                            {"coefficient", t.coefficient},
                            {"standard_error", finite(t.standard_error)},
                            {"rms", t.rms}});
  }
  doc["families"] = nlohmann::json::array();
  for (const FamilyTrial& t : trials) {
    nlohmann::json families = nlohmann::json::array();
    for (JointErrorFamily f : t.families) families.push_back(jointErrorFamilyName(f));
    doc["families"].push_back({{"families", families},
                               {"added", t.geometry_only ? nlohmann::json(nullptr)
                                                         : nlohmann::json(jointErrorFamilyName(
                                                               t.added))},
                               {"ok", t.ok},
                               {"press_rms_mm", finite(t.press_rms_mm)},
                               {"criterion", finite(t.criterion)},
                               {"gain", t.gain},
                               {"gain_standard_error", finite(t.gain_standard_error)},
                               {"kept", t.kept},
                               {"parameters", t.parameters}});
  }
  return doc;
}

}  // namespace kincal
