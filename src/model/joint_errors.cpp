#include "kincal/model/joint_errors.hpp"

#include <fmt/core.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>

#include "detail/joint_error_evaluator.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/joint_error_basis.hpp"

namespace kincal {
namespace {

/// A column whose largest value over the poses is below this (in its own units) vanishes.
constexpr double kVanishing = 1e-12;
/// Relative size of the pivot below which a scaled regressor column is a combination of the
/// columns before it.
constexpr double kDependentPivot = 1e-7;

std::string rowName(JointErrorFamily family) {
  return std::string("joint_errors.") + jointErrorFamilyName(family);
}

GravityModel gravityOf(const KinematicModel& model, const Eigen::Vector3d& gravity_base,
                       const std::vector<LinkMass>& masses, const Eigen::VectorXd& error) {
  GravityModel gravity;
  gravity.masses = masses;
  gravity.gravity_world_m_s2 = detail::rotationWorldFromBase(model, error) * gravity_base;
  return gravity;
}

/// Joint values drawn within the limits (within +-pi where a joint has none, +-1000 mm for a
/// prismatic one), the same every time.
std::vector<Eigen::VectorXd> samplePoses(const KinematicModel& model, int count) {
  std::mt19937 random(20261222u);
  std::vector<Eigen::VectorXd> poses;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd q(jointCount(model));
    for (int j = 0; j < jointCount(model); ++j) {
      const Joint& joint = model.joints[static_cast<size_t>(j)];
      const double span = joint.type == JointType::kRevolute ? M_PI : 1000.0;
      const double lo = std::max(joint.lower, -span), hi = std::min(joint.upper, span);
      q[j] = std::uniform_real_distribution<double>(lo, hi)(random);
    }
    poses.push_back(q);
  }
  return poses;
}

std::vector<JointErrorTerm> termsOf(const KinematicModel& model, JointErrorFamily family,
                                    const JointErrorRequest& request) {
  switch (family) {
    case JointErrorFamily::kHarmonic:
      return harmonicTerms(model, request.harmonic_orders);
    case JointErrorFamily::kGravityRegressor:
      return gravityRegressorTerms(model);
    case JointErrorFamily::kGravityKnownMasses:
      if (request.masses.empty() && model.joint_errors.masses.empty()) {
        throw InputError("joint errors: the known-mass family needs the links' masses (URDF "
                         "<inertial> or the model file's masses)");
      }
      return knownMassTerms(model);
  }
  return {};
}

/// The terms of one joint whose columns (scaled) are independent over the poses: a pivoted QR
/// of the basis matrix, the columns kept in their order.
std::vector<size_t> independentColumns(const Eigen::MatrixXd& B) {
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(B);
  qr.setThreshold(kDependentPivot);
  const Eigen::Index rank = qr.rank();
  std::vector<size_t> kept;
  for (Eigen::Index r = 0; r < rank; ++r) {
    kept.push_back(static_cast<size_t>(qr.colsPermutation().indices()[r]));
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

/// `terms` with their scales set, without those that vanish and, for the regressor, without the
/// columns of a joint that depend on its others.
std::vector<JointErrorTerm> scaledIndependentTerms(const KinematicModel& model,
                                                   std::vector<JointErrorTerm> terms,
                                                   const std::vector<Eigen::VectorXd>& poses,
                                                   const GravityModel& gravity) {
  Eigen::MatrixXd B(static_cast<Eigen::Index>(poses.size()),
                    static_cast<Eigen::Index>(terms.size()));
  for (size_t i = 0; i < poses.size(); ++i) {
    B.row(static_cast<Eigen::Index>(i)) = jointErrorBasis(model, terms, poses[i], gravity);
  }
  std::vector<JointErrorTerm> out;
  for (int j = 0; j < jointCount(model); ++j) {
    std::vector<size_t> of_joint;
    for (size_t k = 0; k < terms.size(); ++k) {
      const double scale = B.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff();
      if (terms[k].joint != j || !(scale > kVanishing)) continue;
      terms[k].scale = scale;
      of_joint.push_back(k);
    }
    if (of_joint.empty()) continue;
    Eigen::MatrixXd Bj(B.rows(), static_cast<Eigen::Index>(of_joint.size()));
    for (size_t c = 0; c < of_joint.size(); ++c) {
      Bj.col(static_cast<Eigen::Index>(c)) =
          B.col(static_cast<Eigen::Index>(of_joint[c])) / terms[of_joint[c]].scale;
    }
    for (size_t c : independentColumns(Bj)) out.push_back(terms[of_joint[c]]);
  }
  return out;
}

double priorOf(const KinematicModel& model, const JointErrorTerm& term,
               const JointErrorRequest& request) {
  if (term.family == JointErrorFamily::kHarmonic) return request.harmonic_prior_rad;
  const bool prismatic = model.joints[static_cast<size_t>(term.joint)].type == JointType::kPrismatic;
  return prismatic ? request.prismatic_gravity_prior_mm : request.gravity_prior_rad;
}

/// The chain index of the transform joint `j` drives.
int jointTransform(const KinematicModel& model, int j) {
  for (size_t k = 0; k < model.chain.size(); ++k) {
    if (model.chain[k].joint == j) return static_cast<int>(k);
  }
  return -1;
}

/// Appends the coefficient transforms of `terms` (already in model.joint_errors.terms from
/// index `first`) as the row of `family`.
void appendCoefficientRow(KinematicModel& out, JointErrorFamily family, size_t first,
                          const JointErrorRequest& request) {
  ChainRow row{rowName(family), RowConvention::kElementary, parameterCount(out), 0};
  for (size_t k = first; k < out.joint_errors.terms.size(); ++k) {
    const JointErrorTerm& term = out.joint_errors.terms[k];
    const ElementaryTransform& joint_transform =
        out.chain[static_cast<size_t>(jointTransform(out, term.joint))];
    ElementaryTransform t;
    t.motion = joint_transform.motion;
    t.axis = joint_transform.axis;
    t.parameter_name = term.name;
    t.prior_sigma = priorOf(out, term, request);
    t.term = static_cast<int>(k);
    out.chain.push_back(t);
    ++row.count;
  }
  if (row.count > 0) out.rows.push_back(row);
}

}  // namespace

const char* jointErrorFamilyName(JointErrorFamily family) {
  switch (family) {
    case JointErrorFamily::kHarmonic:
      return "harmonic";
    case JointErrorFamily::kGravityRegressor:
      return "gravity";
    case JointErrorFamily::kGravityKnownMasses:
      return "known-masses";
  }
  return "?";
}

std::vector<int> jointErrorParameters(const KinematicModel& model) {
  std::vector<int> out(model.joint_errors.terms.size(), -1);
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const int term = model.chain[k].term;
    if (term >= 0 && term < static_cast<int>(out.size())) {
      out[static_cast<size_t>(term)] = static_cast<int>(k);
    }
  }
  return out;
}

std::vector<int> jointErrorParameters(const KinematicModel& model, JointErrorFamily family) {
  std::vector<int> out;
  const std::vector<int> all = jointErrorParameters(model);
  for (size_t k = 0; k < all.size(); ++k) {
    if (model.joint_errors.terms[k].family == family) out.push_back(all[k]);
  }
  return out;
}

std::vector<int> geometryCandidates(const KinematicModel& model,
                                    const std::vector<int>& candidates) {
  std::vector<int> out;
  for (int k : candidates) {
    if (!model.chain[static_cast<size_t>(k)].isJointErrorTerm()) out.push_back(k);
  }
  return out;
}

std::vector<JointErrorFamily> jointErrorFamilies(const KinematicModel& model) {
  std::vector<JointErrorFamily> out;
  for (const JointErrorTerm& term : model.joint_errors.terms) {
    if (std::find(out.begin(), out.end(), term.family) == out.end()) out.push_back(term.family);
  }
  return out;
}

KinematicModel withJointErrorTerms(const KinematicModel& model, const JointErrorRequest& request,
                                   const std::vector<Eigen::VectorXd>& configurations) {
  const std::vector<JointErrorFamily> present = jointErrorFamilies(model);
  KinematicModel out = model;
  if (hasJointErrors(model) && model.joint_errors.gravity_base_m_s2 != request.gravity_base_m_s2) {
    throw InputError("joint errors: the model's terms are in another gravity than the one asked");
  }
  out.joint_errors.gravity_base_m_s2 = request.gravity_base_m_s2;
  if (!request.masses.empty()) out.joint_errors.masses = request.masses;
  std::vector<Eigen::VectorXd> poses = samplePoses(model, request.sample_poses);
  poses.insert(poses.end(), configurations.begin(), configurations.end());
  const GravityModel gravity =
      gravityOf(model, request.gravity_base_m_s2, out.joint_errors.masses, Eigen::VectorXd());
  for (JointErrorFamily family : request.families) {
    if (std::find(present.begin(), present.end(), family) != present.end()) {
      throw InputError(fmt::format("joint errors: the model has {} terms already",
                                   jointErrorFamilyName(family)));
    }
    const std::vector<JointErrorTerm> terms =
        scaledIndependentTerms(model, termsOf(model, family, request), poses, gravity);
    const size_t first = out.joint_errors.terms.size();
    out.joint_errors.terms.insert(out.joint_errors.terms.end(), terms.begin(), terms.end());
    appendCoefficientRow(out, family, first, request);
  }
  validateModel(out);
  return out;
}

KinematicModel withoutJointErrorTerms(const KinematicModel& model, Eigen::VectorXd* error) {
  KinematicModel out = model;
  out.chain.clear();
  out.joint_errors = JointErrorModel();
  std::vector<int> kept;
  for (size_t k = 0; k < model.chain.size(); ++k) {
    if (model.chain[k].isJointErrorTerm()) continue;
    kept.push_back(static_cast<int>(k));
    out.chain.push_back(model.chain[k]);
  }
  out.rows.clear();
  for (const ChainRow& row : model.rows) {
    if (row.name.rfind("joint_errors.", 0) != 0) out.rows.push_back(row);
  }
  if (error != nullptr && error->size() == parameterCount(model)) {
    Eigen::VectorXd cut(static_cast<Eigen::Index>(kept.size()));
    for (size_t i = 0; i < kept.size(); ++i) cut[static_cast<Eigen::Index>(i)] = (*error)[kept[i]];
    *error = cut;
  }
  return out;
}

KinematicModel withoutJointErrorFamilies(const KinematicModel& model,
                                         const std::vector<JointErrorFamily>& families) {
  const auto dropped = [&](JointErrorFamily f) {
    return std::find(families.begin(), families.end(), f) != families.end();
  };
  KinematicModel out = model;
  out.chain.clear();
  out.rows.clear();
  out.joint_errors.terms.clear();
  std::vector<int> new_term(model.joint_errors.terms.size(), -1);
  for (size_t k = 0; k < model.joint_errors.terms.size(); ++k) {
    if (dropped(model.joint_errors.terms[k].family)) continue;
    new_term[k] = static_cast<int>(out.joint_errors.terms.size());
    out.joint_errors.terms.push_back(model.joint_errors.terms[k]);
  }
  std::vector<int> new_index(model.chain.size(), -1);
  for (size_t k = 0; k < model.chain.size(); ++k) {
    ElementaryTransform t = model.chain[k];
    if (t.term >= 0) {
      t.term = new_term[static_cast<size_t>(t.term)];
      if (t.term < 0) continue;
    }
    new_index[k] = static_cast<int>(out.chain.size());
    out.chain.push_back(t);
  }
  for (const ChainRow& row : model.rows) {
    ChainRow kept = row;
    kept.count = 0;
    kept.first = -1;
    for (int k = row.first; k < row.first + row.count; ++k) {
      if (new_index[static_cast<size_t>(k)] < 0) continue;
      if (kept.first < 0) kept.first = new_index[static_cast<size_t>(k)];
      ++kept.count;
    }
    if (kept.count > 0) out.rows.push_back(kept);
  }
  if (out.joint_errors.terms.empty()) out.joint_errors = JointErrorModel();
  validateModel(out);
  return out;
}

Eigen::VectorXd scaledJointErrorBasis(const KinematicModel& model, const Eigen::VectorXd& q,
                                      const Eigen::VectorXd& error) {
  const JointErrorModel& je = model.joint_errors;
  const GravityModel gravity = gravityOf(model, je.gravity_base_m_s2, je.masses, error);
  Eigen::VectorXd b = jointErrorBasis(model, je.terms, q, gravity, nullptr, error);
  for (size_t k = 0; k < je.terms.size(); ++k) b[static_cast<Eigen::Index>(k)] /= je.terms[k].scale;
  return b;
}

Eigen::VectorXd jointErrorsAt(const KinematicModel& model, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& error, Eigen::MatrixXd* d_delta_dq,
                              Eigen::VectorXd* scaled_basis) {
  const int n = jointCount(model);
  if (d_delta_dq == nullptr) {
    // Without the derivative: the evaluator of calibrations, which agrees to rounding.
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
    if (!hasJointErrors(model)) {
      if (scaled_basis != nullptr) scaled_basis->resize(0);
      return delta;
    }
    const detail::JointErrorEvaluator evaluator(model, error);
    if (evaluator.zero() && scaled_basis == nullptr) return delta;
    Eigen::VectorXd b(evaluator.termCount());
    std::vector<detail::Frame> frames;
    evaluator.evaluate(q, delta.data(), b.data(), frames);
    if (scaled_basis != nullptr) *scaled_basis = std::move(b);
    return delta;
  }
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
  if (d_delta_dq != nullptr) d_delta_dq->setZero(n, n);
  const JointErrorModel& je = model.joint_errors;
  const std::vector<int> parameters = jointErrorParameters(model);
  Eigen::VectorXd beta(static_cast<Eigen::Index>(parameters.size()));
  for (size_t k = 0; k < parameters.size(); ++k) {
    const int p = parameters[k];
    beta[static_cast<Eigen::Index>(k)] =
        model.chain[static_cast<size_t>(p)].nominal + (error.size() == 0 ? 0.0 : error[p]);
  }
  const bool zero = beta.size() == 0 || beta.cwiseAbs().maxCoeff() == 0.0;
  if (zero && scaled_basis == nullptr) return delta;
  const GravityModel gravity = gravityOf(model, je.gravity_base_m_s2, je.masses, error);
  Eigen::MatrixXd J_basis;
  Eigen::VectorXd b = jointErrorBasis(model, je.terms, q, gravity,
                                      d_delta_dq != nullptr && !zero ? &J_basis : nullptr, error);
  for (size_t k = 0; k < je.terms.size(); ++k) b[static_cast<Eigen::Index>(k)] /= je.terms[k].scale;
  if (!zero) {
    for (size_t k = 0; k < je.terms.size(); ++k) {
      const Eigen::Index i = static_cast<Eigen::Index>(k);
      delta[je.terms[k].joint] += beta[i] * b[i];
      if (d_delta_dq != nullptr) {
        d_delta_dq->row(je.terms[k].joint) += (beta[i] / je.terms[k].scale) * J_basis.row(i);
      }
    }
  }
  if (scaled_basis != nullptr) *scaled_basis = std::move(b);
  return delta;
}

Eigen::VectorXd effectiveJointValues(const KinematicModel& model, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& error) {
  if (!hasJointErrors(model)) return q;
  return q + jointErrorsAt(model, q, error);
}

void validateJointErrors(const KinematicModel& model) {
  const JointErrorModel& je = model.joint_errors;
  const std::string where = "model '" + model.name + "'";
  validateJointErrorTerms(model, je.terms);
  std::vector<int> count(je.terms.size(), 0);
  for (const ElementaryTransform& t : model.chain) {
    if (t.term < 0) continue;
    if (t.term >= static_cast<int>(je.terms.size())) {
      throw InputError(fmt::format("{}: parameter '{}' is the coefficient of joint error term {}, "
                                   "the model has {}",
                                   where, t.parameter_name, t.term, je.terms.size()));
    }
    if (t.joint >= 0 || t.target >= 0) {
      throw InputError(fmt::format("{}: joint error coefficient '{}' carries a joint or a target",
                                   where, t.parameter_name));
    }
    const JointErrorTerm& term = je.terms[static_cast<size_t>(t.term)];
    const bool revolute = model.joints[static_cast<size_t>(term.joint)].type == JointType::kRevolute;
    if (revolute != t.isRotation()) {
      throw InputError(fmt::format("{}: joint error coefficient '{}' is not of its joint's motion",
                                   where, t.parameter_name));
    }
    ++count[static_cast<size_t>(t.term)];
  }
  for (size_t k = 0; k < je.terms.size(); ++k) {
    const JointErrorTerm& term = je.terms[k];
    if (count[k] != 1) {
      throw InputError(fmt::format("{}: joint error term '{}' has {} coefficients, expected one",
                                   where, term.name, count[k]));
    }
    if (!(term.scale > 0.0 && std::isfinite(term.scale))) {
      throw InputError(fmt::format("{}: joint error term '{}' has scale {}, expected a positive "
                                   "number",
                                   where, term.name, term.scale));
    }
    if (term.family == JointErrorFamily::kGravityKnownMasses && je.masses.empty()) {
      throw InputError(fmt::format("{}: joint error term '{}' needs the links' masses", where,
                                   term.name));
    }
  }
  if (!je.gravity_base_m_s2.allFinite()) {
    throw InputError(where + ": the gravity of the joint errors is not finite");
  }
}

}  // namespace kincal
