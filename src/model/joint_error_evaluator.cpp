#include "detail/joint_error_evaluator.hpp"

#include <Eigen/Geometry>

namespace kincal::detail {
namespace {

constexpr double kMetresPerMillimetre = 1e-3;

/// The body a mass on chain frame `frame` belongs to: the last joint transform at or before it on
/// the common chain, or -1.
int bodyOfFrame(const KinematicModel& model, int frame) {
  for (int k = frame; k >= 0; --k) {
    const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
    if (t.joint >= 0 && t.target < 0) return k;
  }
  return -1;
}

double errorOf(const Eigen::VectorXd& error, size_t k) {
  return error.size() == 0 ? 0.0 : error[static_cast<Eigen::Index>(k)];
}

/// The world frame after every transform of the common chain at q = 0, nominal + error.
std::vector<Frame> framesAtZero(const KinematicModel& model, const Eigen::VectorXd& error) {
  std::vector<Frame> frames(model.chain.size());
  Frame frame;
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    if (t.target < 0 && !t.isJointErrorTerm()) frame.apply(t, t.nominal + errorOf(error, k));
    frames[k] = frame;
  }
  return frames;
}

}  // namespace

Eigen::Matrix3d rotationWorldFromBase(const KinematicModel& model, const Eigen::VectorXd& error) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (const ChainRow& row : model.rows) {
    if (row.name != "base") continue;
    for (int k = row.first; k < row.first + row.count; ++k) {
      const ElementaryTransform& t = model.chain[static_cast<size_t>(k)];
      if (!t.isRotation()) continue;
      R = R * elementaryTransform(t.motion, t.axis, t.nominal + errorOf(error, static_cast<size_t>(k)))
                  .linear();
    }
  }
  return R;
}

JointErrorEvaluator::JointErrorEvaluator(const KinematicModel& model,
                                         const Eigen::VectorXd& error)
    : joints_(kincal::jointCount(model)) {
  std::vector<int> slot_of(model.chain.size(), -1);
  std::vector<int> link_of_slot;
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    if (t.target >= 0 || t.isJointErrorTerm()) continue;
    Link link;
    link.axis = static_cast<int>(t.axis);
    link.rotation = t.isRotation();
    link.joint = t.joint;
    link.joint_sign = t.joint_sign;
    const double value = t.nominal + errorOf(error, k);
    link.c0 = link.rotation ? std::cos(value) : value;
    link.s0 = link.rotation ? std::sin(value) : 0.0;
    if (t.joint >= 0) {
      link.frame_slot = static_cast<int>(slot_prismatic_.size());
      slot_of[k] = link.frame_slot;
      slot_prismatic_.push_back(!link.rotation);
      link_of_slot.push_back(static_cast<int>(links_.size()));
    }
    links_.push_back(link);
  }
  std::vector<int> joint_slot(static_cast<size_t>(joints_), -1);
  for (size_t k = 0; k < model.chain.size(); ++k) {
    if (slot_of[k] >= 0) joint_slot[static_cast<size_t>(model.chain[k].joint)] = slot_of[k];
  }
  const JointErrorModel& je = model.joint_errors;
  g_world_ = rotationWorldFromBase(model, error) * je.gravity_base_m_s2;
  terms_.resize(je.terms.size());
  for (size_t k = 0; k < model.chain.size(); ++k) {
    const ElementaryTransform& t = model.chain[k];
    if (t.term < 0) continue;
    const JointErrorTerm& source = je.terms[static_cast<size_t>(t.term)];
    Term& term = terms_[static_cast<size_t>(t.term)];
    term.joint = source.joint;
    term.family = source.family;
    term.order = source.order;
    term.sine = source.sine;
    term.moment = source.moment;
    term.joint_slot = joint_slot[static_cast<size_t>(source.joint)];
    const Link& joint_link = links_[static_cast<size_t>(link_of_slot[static_cast<size_t>(
        term.joint_slot)])];
    term.joint_axis = joint_link.axis;
    term.joint_sign = joint_link.joint_sign;
    term.joint_rotation = joint_link.rotation;
    if (source.link >= 0) term.body_slot = slot_of[static_cast<size_t>(source.link)];
    term.beta = t.nominal + errorOf(error, k);
    term.inverse_scale = 1.0 / source.scale;
    zero_ = zero_ && term.beta == 0.0;
  }
  body_moments_.assign(slot_prismatic_.size(), Eigen::Vector4d::Zero());
  if (je.masses.empty()) return;
  const std::vector<Frame> zero = framesAtZero(model, error);
  for (const LinkMass& m : je.masses) {
    if (m.frame < 0) continue;
    const int body = bodyOfFrame(model, m.frame);
    if (body < 0) continue;
    const Frame& f = zero[static_cast<size_t>(m.frame)];
    const Frame& b = zero[static_cast<size_t>(body)];
    const Eigen::Vector3d c_body_mm = b.R.transpose() * (f.R * m.com_mm + f.o - b.o);
    Eigen::Vector4d& sum = body_moments_[static_cast<size_t>(slot_of[static_cast<size_t>(body)])];
    sum[0] += m.mass_kg;
    sum.tail<3>() += m.mass_kg * kMetresPerMillimetre * c_body_mm;
  }
}

double JointErrorEvaluator::regressorValue(const Term& t, const std::vector<Frame>& frames) const {
  const Frame& fj = frames[static_cast<size_t>(t.joint_slot)];
  const Eigen::Vector3d zj = t.joint_sign * fj.R.col(t.joint_axis);
  if (!t.joint_rotation) return g_world_.dot(zj);
  const Eigen::Vector3d w = g_world_.cross(zj);
  const Frame& fi = frames[static_cast<size_t>(t.body_slot)];
  if (t.moment == 0) return kMetresPerMillimetre * (fi.o - fj.o).dot(w);
  return fi.R.col(t.moment - 1).dot(w);
}

double JointErrorEvaluator::knownMassTorque(const Term& t, const std::vector<Frame>& frames) const {
  const Frame& fj = frames[static_cast<size_t>(t.joint_slot)];
  const Eigen::Vector3d zj = t.joint_sign * fj.R.col(t.joint_axis);
  double tau = 0.0;
  if (!t.joint_rotation) {
    for (size_t i = static_cast<size_t>(t.joint_slot); i < body_moments_.size(); ++i) {
      tau += body_moments_[i][0];
    }
    return tau * g_world_.dot(zj);
  }
  const Eigen::Vector3d w = g_world_.cross(zj);
  for (size_t i = static_cast<size_t>(t.joint_slot); i < body_moments_.size(); ++i) {
    const Eigen::Vector4d& moment = body_moments_[i];
    if (moment.isZero()) continue;
    const Frame& fi = frames[i];
    tau += moment[0] * kMetresPerMillimetre * (fi.o - fj.o).dot(w) +
           moment.tail<3>().dot(fi.R.transpose() * w);
  }
  return tau;
}

void JointErrorEvaluator::evaluate(const Eigen::VectorXd& q, double* delta, double* scaled_basis,
                                   std::vector<Frame>& frames) const {
  frames.resize(slot_prismatic_.size());
  cos_q_.resize(static_cast<size_t>(joints_));
  sin_q_.resize(static_cast<size_t>(joints_));
  for (int j = 0; j < joints_; ++j) {
    cos_q_[static_cast<size_t>(j)] = std::cos(q[j]);
    sin_q_[static_cast<size_t>(j)] = std::sin(q[j]);
  }
  Frame frame;
  for (const Link& link : links_) {
    if (link.rotation) {
      double c = link.c0, s = link.s0;
      if (link.joint >= 0) {
        // cos and sin of joint_sign * q, joint_sign = +-1.
        const double cq = cos_q_[static_cast<size_t>(link.joint)];
        const double sq = link.joint_sign * sin_q_[static_cast<size_t>(link.joint)];
        c = link.c0 * cq - link.s0 * sq;
        s = link.s0 * cq + link.c0 * sq;
      }
      frame.rotate(link.axis, c, s);
    } else {
      frame.translate(link.axis, link.c0 + (link.joint >= 0 ? link.joint_sign * q[link.joint] : 0));
    }
    if (link.frame_slot >= 0) frames[static_cast<size_t>(link.frame_slot)] = frame;
  }
  for (int j = 0; j < joints_; ++j) delta[j] = 0.0;
  for (size_t k = 0; k < terms_.size(); ++k) {
    const Term& t = terms_[k];
    double b = 0.0;
    switch (t.family) {
      case JointErrorFamily::kHarmonic:
        b = harmonic(t);
        break;
      case JointErrorFamily::kGravityRegressor:
        b = regressorValue(t, frames);
        break;
      case JointErrorFamily::kGravityKnownMasses:
        b = knownMassTorque(t, frames);
        break;
    }
    scaled_basis[k] = b * t.inverse_scale;
    delta[t.joint] += t.beta * scaled_basis[k];
  }
}

double JointErrorEvaluator::harmonic(const Term& t) const {
  const double c1 = cos_q_[static_cast<size_t>(t.joint)];
  const double s1 = sin_q_[static_cast<size_t>(t.joint)];
  if (t.order == 1) return t.sine ? s1 : c1;
  if (t.order == 2) return t.sine ? 2.0 * s1 * c1 : c1 * c1 - s1 * s1;
  const double angle = t.order * std::atan2(s1, c1);
  return t.sine ? std::sin(angle) : std::cos(angle);
}

}  // namespace kincal::detail
