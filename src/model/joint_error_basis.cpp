#include "kincal/model/joint_error_basis.hpp"

#include <fmt/core.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "detail/chain_kernel.hpp"
#include "kincal/input_error.hpp"
#include "kincal/model/forward_kinematics.hpp"

namespace kincal {
namespace {

constexpr double kMetresPerMillimetre = 1e-3;

/// The chain index of each joint's transform (size jointCount; -1 when none drives it).
std::vector<int> jointTransforms(const KinematicModel& model) {
  std::vector<int> index(model.joints.size(), -1);
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    if (t.joint >= 0 && t.target < 0 && t.joint < jointCount(model)) {
      index[static_cast<size_t>(t.joint)] = static_cast<int>(k);
    }
  }
  return index;
}

/// The world frame after every transform of the common chain at the rigid geometry nominal +
/// `error` (empty: nominal), joint values `q` as read.
std::vector<detail::Frame> rigidFrames(const KinematicModel& model, const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& error) {
  std::vector<detail::Frame> frames(model.chain.size());
  detail::Frame frame;
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    const double e = error.size() == 0 ? 0.0 : error[static_cast<Eigen::Index>(k)];
    if (t.target < 0) frame.apply(t, transformValue(t, q, e));
    frames[k] = frame;
  }
  return frames;
}

/// The body whose frame is chain index `frame`: the last joint transform at or before it on the
/// common chain, or -1 (fixed to the world).
int bodyOfFrame(const KinematicModel& model, int frame) {
  for (int k = frame; k >= 0; --k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    if (t.joint >= 0 && t.target < 0) return k;
  }
  return -1;
}

/// Everything the regressor needs at one pose.
struct Pose {
  const KinematicModel& model;
  std::vector<detail::Frame> frames;
  std::vector<int> joint_transform;
  Eigen::Vector3d g;

  Eigen::Vector3d axis(int k) const {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    return t.joint_sign * frames[static_cast<size_t>(k)].R.col(static_cast<int>(t.axis));
  }
  const Eigen::Vector3d& origin(int k) const { return frames[static_cast<size_t>(k)].o; }
};

/// Regressor column `moment` of joint `j` on the body of frame `ki`, and, when `grad` is not
/// null, its derivative w.r.t. every joint value (size jointCount).
double regressorColumn(const Pose& pose, int j, int ki, int moment, Eigen::RowVectorXd* grad) {
  const KinematicModel& model = pose.model;
  const int kj = pose.joint_transform[static_cast<size_t>(j)];
  const bool revolute = model.chain[static_cast<size_t>(kj)].isRotation();
  const Eigen::Vector3d zj = pose.axis(kj);
  const Eigen::Vector3d& g = pose.g;
  const Eigen::Vector3d w = g.cross(zj);
  const Eigen::Vector3d r_mm = pose.origin(ki) - pose.origin(kj);
  const Eigen::Vector3d column = moment >= 1
                                     ? pose.frames[static_cast<size_t>(ki)].R.col(moment - 1).eval()
                                     : Eigen::Vector3d::Zero().eval();
  double value = 0.0;
  if (!revolute) {
    value = g.dot(zj);
  } else if (moment == 0) {
    value = kMetresPerMillimetre * r_mm.dot(w);
  } else {
    value = column.dot(w);
  }
  if (grad == nullptr) return value;
  grad->setZero(jointCount(model));
  for (int l = 0; l < jointCount(model); ++l) {
    const int kl = pose.joint_transform[static_cast<size_t>(l)];
    if (kl < 0 || kl > ki) continue;  // joint l does not move body i, nor joint j
    const bool l_revolute = model.chain[static_cast<size_t>(kl)].isRotation();
    const Eigen::Vector3d zl = pose.axis(kl);
    // Joint l turns (or shifts) every frame from its own on: z_j moves when kl <= kj.
    const Eigen::Vector3d dzj =
        (l_revolute && kl <= kj) ? zl.cross(zj).eval() : Eigen::Vector3d::Zero().eval();
    double d = 0.0;
    if (!revolute) {
      d = g.dot(dzj);
    } else {
      const Eigen::Vector3d dw = g.cross(dzj);
      if (moment == 0) {
        Eigen::Vector3d dr = Eigen::Vector3d::Zero();
        if (l_revolute) {
          dr = kl <= kj ? zl.cross(r_mm) : zl.cross(pose.origin(ki) - pose.origin(kl));
        } else if (kl > kj) {
          dr = zl;
        }
        d = kMetresPerMillimetre * (dr.dot(w) + r_mm.dot(dw));
      } else {
        const Eigen::Vector3d dcolumn =
            l_revolute ? zl.cross(column).eval() : Eigen::Vector3d::Zero().eval();
        d = dcolumn.dot(w) + column.dot(dw);
      }
    }
    (*grad)[l] = d;
  }
  return value;
}

/// The mass moments (m kg, m c kg m in the body's frame) of every body, indexed by the chain
/// index of its frame (zero where no body or no mass). Masses on the world are left out.
std::vector<Eigen::Vector4d> bodyMoments(const KinematicModel& model, const GravityModel& gravity,
                                         const std::vector<detail::Frame>& frames) {
  std::vector<Eigen::Vector4d> moments(model.chain.size(), Eigen::Vector4d::Zero());
  for (const LinkMass& m : gravity.masses) {
    if (m.frame < 0) continue;
    const int body = bodyOfFrame(model, m.frame);
    if (body < 0) continue;
    const detail::Frame& f = frames[static_cast<size_t>(m.frame)];
    const detail::Frame& b = frames[static_cast<size_t>(body)];
    const Eigen::Vector3d c_body_mm = b.R.transpose() * (f.R * m.com_mm + f.o - b.o);
    Eigen::Vector4d& sum = moments[static_cast<size_t>(body)];
    sum[0] += m.mass_kg;
    sum.tail<3>() += m.mass_kg * kMetresPerMillimetre * c_body_mm;
  }
  return moments;
}

/// The mass moment a regressor term multiplies, from the body moments.
double termMoment(const Pose& pose, const std::vector<Eigen::Vector4d>& moments,
                  const JointErrorTerm& term) {
  const int kj = pose.joint_transform[static_cast<size_t>(term.joint)];
  if (pose.model.chain[static_cast<size_t>(kj)].isRotation()) {
    return moments[static_cast<size_t>(term.link)][term.moment];
  }
  double total_kg = 0.0;
  for (size_t k = static_cast<size_t>(kj); k < moments.size(); ++k) total_kg += moments[k][0];
  return total_kg;
}

/// The regressor terms of joint `j`, in the order gravityRegressorTerms lists them.
std::vector<JointErrorTerm> regressorTermsOf(const KinematicModel& model,
                                             const std::vector<int>& joint_transform, int j) {
  static const char* const kMomentNames[] = {"m", "mcx", "mcy", "mcz"};
  std::vector<JointErrorTerm> terms;
  const int kj = joint_transform[static_cast<size_t>(j)];
  if (kj < 0) return terms;
  const ElementaryTransform& tj = model.chain[static_cast<size_t>(kj)];
  const std::string& name = model.joints[static_cast<size_t>(j)].name;
  auto add = [&](int body_joint, int moment) {
    JointErrorTerm term;
    term.joint = j;
    term.family = JointErrorFamily::kGravityRegressor;
    term.link = joint_transform[static_cast<size_t>(body_joint)];
    term.moment = moment;
    term.name = fmt::format("{}.g.{}.{}", name, model.joints[static_cast<size_t>(body_joint)].name,
                            kMomentNames[moment]);
    terms.push_back(term);
  };
  if (!tj.isRotation()) {
    add(j, 0);
    return terms;
  }
  // Bodies in chain order: the joints whose transform is at or beyond j's.
  std::vector<std::pair<int, int>> bodies;  // (chain index, joint)
  for (int i = 0; i < jointCount(model); ++i) {
    const int ki = joint_transform[static_cast<size_t>(i)];
    if (ki >= kj) bodies.emplace_back(ki, i);
  }
  std::sort(bodies.begin(), bodies.end());
  for (const auto& [ki, i] : bodies) {
    for (int moment = 0; moment < 4; ++moment) {
      // j's own body: its origin is on the axis, and its moment along the axis has no lever.
      if (i == j && (moment == 0 || moment == 1 + static_cast<int>(tj.axis))) continue;
      add(i, moment);
    }
  }
  return terms;
}

Pose makePose(const KinematicModel& model, const Eigen::VectorXd& q, const GravityModel& gravity,
              const Eigen::VectorXd& error = Eigen::VectorXd()) {
  return Pose{model, rigidFrames(model, q, error), jointTransforms(model),
              gravity.gravity_world_m_s2};
}

}  // namespace

std::vector<JointErrorTerm> harmonicTerms(const KinematicModel& model,
                                          const std::vector<int>& orders) {
  std::set<int> seen;
  for (int n : orders) {
    if (n < 1) throw InputError(fmt::format("harmonic order {}: expected an integer >= 1", n));
    if (!seen.insert(n).second) throw InputError(fmt::format("harmonic order {} is repeated", n));
  }
  std::vector<JointErrorTerm> terms;
  for (int j = 0; j < jointCount(model); ++j) {
    const Joint& joint = model.joints[static_cast<size_t>(j)];
    if (joint.type != JointType::kRevolute) continue;
    for (int n : orders) {
      for (bool sine : {true, false}) {
        JointErrorTerm term;
        term.joint = j;
        term.family = JointErrorFamily::kHarmonic;
        term.order = n;
        term.sine = sine;
        term.name = fmt::format("{}.h{}{}", joint.name, n, sine ? "s" : "c");
        terms.push_back(term);
      }
    }
  }
  return terms;
}

std::vector<JointErrorTerm> gravityRegressorTerms(const KinematicModel& model) {
  const std::vector<int> joint_transform = jointTransforms(model);
  std::vector<JointErrorTerm> terms;
  for (int j = 0; j < jointCount(model); ++j) {
    const std::vector<JointErrorTerm> of_j = regressorTermsOf(model, joint_transform, j);
    terms.insert(terms.end(), of_j.begin(), of_j.end());
  }
  return terms;
}

std::vector<JointErrorTerm> knownMassTerms(const KinematicModel& model) {
  std::vector<JointErrorTerm> terms;
  for (int j = 0; j < jointCount(model); ++j) {
    JointErrorTerm term;
    term.joint = j;
    term.family = JointErrorFamily::kGravityKnownMasses;
    term.name = model.joints[static_cast<size_t>(j)].name + ".g";
    terms.push_back(term);
  }
  return terms;
}

void validateJointErrorTerms(const KinematicModel& model,
                             const std::vector<JointErrorTerm>& terms) {
  const std::vector<int> joint_transform = jointTransforms(model);
  std::set<std::string> names;
  for (const JointErrorTerm& term : terms) {
    const std::string where = fmt::format("joint error term '{}'", term.name);
    if (!names.insert(term.name).second) throw InputError(where + ": the name is used twice");
    if (term.joint < 0 || term.joint >= jointCount(model)) {
      throw InputError(fmt::format("{}: joint {} is not a joint of the model (0..{})", where,
                                   term.joint, jointCount(model) - 1));
    }
    const int kj = joint_transform[static_cast<size_t>(term.joint)];
    if (kj < 0) throw InputError(where + ": no transform of the chain carries its joint");
    const bool revolute = model.chain[static_cast<size_t>(kj)].isRotation();
    switch (term.family) {
      case JointErrorFamily::kHarmonic:
        if (!revolute) throw InputError(where + ": a harmonic of a prismatic joint");
        if (term.order < 1) {
          throw InputError(fmt::format("{}: order {}, expected >= 1", where, term.order));
        }
        break;
      case JointErrorFamily::kGravityRegressor: {
        const bool is_body = term.link >= 0 && term.link < parameterCount(model) &&
                             bodyOfFrame(model, term.link) == term.link;
        if (!is_body || term.link < kj) {
          throw InputError(fmt::format(
              "{}: link {} is not the frame of a joint transform at or beyond the joint's ({})",
              where, term.link, kj));
        }
        if (term.moment < 0 || term.moment > 3 || (!revolute && term.moment != 0)) {
          throw InputError(fmt::format("{}: moment {}, expected 0..3 (0 for a prismatic joint)",
                                       where, term.moment));
        }
        break;
      }
      case JointErrorFamily::kGravityKnownMasses:
        break;
    }
  }
}

Eigen::VectorXd jointErrorBasis(const KinematicModel& model,
                                const std::vector<JointErrorTerm>& terms, const Eigen::VectorXd& q,
                                const GravityModel& gravity, Eigen::MatrixXd* J_basis_q,
                                const Eigen::VectorXd& error) {
  const int n = jointCount(model);
  if (q.size() != n) {
    throw InputError(fmt::format("joint error basis: {} joint values for {} joints", q.size(), n));
  }
  const Pose pose = makePose(model, q, gravity, error);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(terms.size()));
  if (J_basis_q != nullptr) J_basis_q->setZero(static_cast<Eigen::Index>(terms.size()), n);
  bool need_masses = false;
  for (const JointErrorTerm& term : terms) {
    need_masses = need_masses || term.family == JointErrorFamily::kGravityKnownMasses;
  }
  Eigen::VectorXd tau;
  std::vector<Eigen::Vector4d> moments;
  if (need_masses) {
    tau = gravityJointTorques(model, gravity, q, error);
    moments = bodyMoments(model, gravity, pose.frames);
  }
  Eigen::RowVectorXd grad;
  for (size_t t = 0; t < terms.size(); ++t) {
    const JointErrorTerm& term = terms[t];
    const Eigen::Index row = static_cast<Eigen::Index>(t);
    switch (term.family) {
      case JointErrorFamily::kHarmonic: {
        const double angle = term.order * q[term.joint];
        b[row] = term.sine ? std::sin(angle) : std::cos(angle);
        if (J_basis_q != nullptr) {
          (*J_basis_q)(row, term.joint) =
              term.order * (term.sine ? std::cos(angle) : -std::sin(angle));
        }
        break;
      }
      case JointErrorFamily::kGravityRegressor:
        b[row] = regressorColumn(pose, term.joint, term.link, term.moment,
                                 J_basis_q != nullptr ? &grad : nullptr);
        if (J_basis_q != nullptr) J_basis_q->row(row) = grad;
        break;
      case JointErrorFamily::kGravityKnownMasses:
        b[row] = tau[term.joint];
        if (J_basis_q != nullptr) {
          // The torque's derivative: the regressor's, times the masses' moments.
          for (const JointErrorTerm& column :
               regressorTermsOf(model, pose.joint_transform, term.joint)) {
            const double moment = termMoment(pose, moments, column);
            if (moment == 0.0) continue;
            regressorColumn(pose, column.joint, column.link, column.moment, &grad);
            J_basis_q->row(row) += moment * grad;
          }
        }
        break;
    }
  }
  return b;
}

Eigen::VectorXd jointErrorDeflection(const KinematicModel& model,
                                     const std::vector<JointErrorTerm>& terms,
                                     const Eigen::VectorXd& beta, const Eigen::VectorXd& q,
                                     const GravityModel& gravity) {
  if (beta.size() != static_cast<Eigen::Index>(terms.size())) {
    throw InputError(fmt::format("joint error deflection: {} coefficients for {} terms",
                                 beta.size(), terms.size()));
  }
  const Eigen::VectorXd b = jointErrorBasis(model, terms, q, gravity);
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(jointCount(model));
  for (size_t t = 0; t < terms.size(); ++t) {
    const Eigen::Index k = static_cast<Eigen::Index>(t);
    dq[terms[t].joint] += beta[k] * b[k];
  }
  return dq;
}

Eigen::VectorXd termScales(const KinematicModel& model, const std::vector<JointErrorTerm>& terms,
                           const std::vector<Eigen::VectorXd>& configurations,
                           const GravityModel& gravity) {
  Eigen::VectorXd scale = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(terms.size()));
  for (const Eigen::VectorXd& q : configurations) {
    scale = scale.cwiseMax(jointErrorBasis(model, terms, q, gravity).cwiseAbs());
  }
  return scale;
}

Eigen::VectorXd regressorMassMoments(const KinematicModel& model,
                                     const std::vector<JointErrorTerm>& terms,
                                     const GravityModel& gravity) {
  const Pose pose = makePose(model, Eigen::VectorXd::Zero(jointCount(model)), gravity);
  const std::vector<Eigen::Vector4d> moments = bodyMoments(model, gravity, pose.frames);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(terms.size()));
  for (size_t t = 0; t < terms.size(); ++t) {
    if (terms[t].family != JointErrorFamily::kGravityRegressor) continue;
    out[static_cast<Eigen::Index>(t)] = termMoment(pose, moments, terms[t]);
  }
  return out;
}

}  // namespace kincal
